//! The reader against hand-written files: values, positions, and messages.

use proptest::prelude::*;
use tomlread::{Check, Document, Errors};

/// Reads `text` with `read` and returns the errors as `line:col: message` strings.
fn errors_of(text: &str, read: impl FnOnce(&tomlread::Reader<'_>)) -> Vec<String> {
    let doc = Document::new("t.toml", text);
    let reader = match doc.reader() {
        Ok(reader) => reader,
        Err(errors) => return lines(&errors),
    };
    read(&reader);
    match reader.finish() {
        Ok(()) => Vec::new(),
        Err(errors) => lines(&errors),
    }
}

fn lines(errors: &Errors) -> Vec<String> {
    errors
        .iter()
        .map(|e| format!("{}:{}: {}", e.line, e.column, e.message))
        .collect()
}

#[test]
fn numbers_in_every_toml_spelling_read_as_f64() {
    let text = "a = 1_000.5\nb = 0x1F\nc = -17\nd = 0b101\ne = 0o17\nf = 3.0E-2\ng = +inf\n";
    let doc = Document::new("n.toml", text);
    let reader = doc.reader().unwrap();
    let top = reader.root();
    assert_eq!(top.opt_f64("a", Check::FINITE), Some(1000.5));
    assert_eq!(top.opt_f64("b", Check::FINITE), Some(31.0));
    assert_eq!(top.opt_f64("c", Check::FINITE), Some(-17.0));
    assert_eq!(top.opt_f64("d", Check::FINITE), Some(5.0));
    assert_eq!(top.opt_f64("e", Check::FINITE), Some(15.0));
    assert_eq!(top.opt_f64("f", Check::FINITE), Some(0.03));
    // inf parses, and no check lets it through.
    assert_eq!(top.opt_f64("g", Check::FINITE), None);
    top.finish();
    let errors = reader.finish().unwrap_err();
    assert_eq!(
        lines(&errors),
        ["7:5: `g` must be a finite number, found +inf"]
    );
}

#[test]
fn nan_negative_and_out_of_range_values_are_reported_at_the_value() {
    let text = "h = nan\nw = -1\nn = 1e400\nk = 7\ns = \"x\"\n";
    let got = errors_of(text, |reader| {
        let top = reader.root();
        assert_eq!(top.opt_f64("h", Check::POSITIVE), None);
        assert_eq!(top.opt_f64("w", Check::POSITIVE), None);
        assert_eq!(top.opt_f64("n", Check::FINITE), None);
        assert_eq!(top.opt_f64("k", Check::range(0.0, 5.0)), None);
        assert_eq!(top.opt_f64("s", Check::FINITE), None);
        top.finish();
    });
    assert_eq!(
        got,
        [
            "1:5: `h` must be a finite number, found nan",
            "2:5: `w` must be greater than 0, found -1",
            "3:5: `n` 1e400 is too large for a 64-bit float",
            "4:5: `k` must be between 0 and 5, found 7",
            "5:5: `s` must be a number, found string",
        ]
    );
}

#[test]
fn integers_are_integers() {
    let got = errors_of("a = 2\nb = 2.0\nc = 99\n", |reader| {
        let top = reader.root();
        assert_eq!(top.req_i64("a", 0, 10), Some(2));
        assert_eq!(top.req_i64("b", 0, 10), None);
        assert_eq!(top.i64_or("c", 3, 0, 10), 3);
        top.finish();
    });
    assert_eq!(
        got,
        [
            "2:5: `b` must be an integer, found a float",
            "3:5: `c` must be an integer from 0 to 10, found 99",
        ]
    );
}

#[test]
fn a_missing_key_is_reported_at_its_table() {
    let text = "top = 1\n\n[[item]]\nid = \"a\"\n\n[[item]]\nid = \"b\"\nsize = 2\n";
    let got = errors_of(text, |reader| {
        let top = reader.root();
        let _ = top.get("top");
        for mut item in top.tables("item") {
            let id = item.req_str("id").unwrap_or("?");
            item.set_context(format!("item `{id}`"));
            let _ = item.req_f64("size", Check::POSITIVE);
            item.finish();
        }
        top.finish();
    });
    assert_eq!(got, ["3:1: missing key `size` in item `a`"]);
}

#[test]
fn unknown_keys_are_named_with_a_suggestion_and_the_known_keys() {
    let text = "[[obstacle]]\nid = \"t1\"\nheigth_m = 0.7\ncolour = 3\n";
    let got = errors_of(text, |reader| {
        let top = reader.root();
        for mut t in top.tables("obstacle") {
            t.set_context("obstacle `t1`");
            let _ = t.req_str("id");
            let _ = t.f64_or("height_m", 0.75, Check::POSITIVE);
            t.finish();
        }
        top.finish();
    });
    assert_eq!(
        got,
        [
            "3:1: unknown key `heigth_m` in obstacle `t1` (did you mean `height_m`?); \
             expected one of: `id`, `height_m`",
            "4:1: unknown key `colour` in obstacle `t1`; expected one of: `id`, `height_m`",
        ]
    );
}

#[test]
fn unknown_keys_in_nested_and_inline_tables_are_found_too() {
    let text = "[walk]\npath = [[0, 0], [1, 0]]\nspeed = { value = 1, unit = \"m\" }\n";
    let got = errors_of(text, |reader| {
        let top = reader.root();
        let walk = top.req_table("walk", "`walk`").unwrap();
        let _ = walk.req_points2("path", 2, Check::FINITE);
        let speed = walk.req_table("speed", "`walk.speed`").unwrap();
        let _ = speed.req_f64("value", Check::POSITIVE);
        speed.finish();
        walk.finish();
        top.finish();
    });
    assert_eq!(
        got,
        ["3:22: unknown key `unit` in `walk.speed`; expected one of: `value`"]
    );
}

#[test]
fn points_must_have_the_right_number_of_numbers() {
    let text = "a = [1, 2]\nb = [1, 2, 3]\nc = [[0, 0], [1, \"x\"]]\nd = [[0, 0]]\ne = 5\n";
    let got = errors_of(text, |reader| {
        let top = reader.root();
        assert_eq!(top.req_point2("a", Check::FINITE), Some([1.0, 2.0]));
        assert_eq!(top.req_point2("b", Check::FINITE), None);
        assert_eq!(top.req_points2("c", 2, Check::FINITE), None);
        assert_eq!(top.req_points2("d", 2, Check::FINITE), None);
        assert_eq!(top.req_point3("e", Check::FINITE), None);
        top.finish();
    });
    assert_eq!(
        got,
        [
            "2:5: `b` must be an array of 2 numbers [x, y], found [1, 2, 3]",
            "3:18: `c[1][1]` must be a number, found string",
            "4:5: `d` must hold at least 2 points [x, y], found [[0, 0]]",
            "5:5: `e` must be an array of 3 numbers [x, y, z], found 5",
        ]
    );
}

#[test]
fn choices_and_booleans() {
    let text = "mode = \"circle\"\nflag = 1\nok = \"loop\"\n";
    let got = errors_of(text, |reader| {
        let top = reader.root();
        let choices = &["loop", "back_and_forth"];
        assert_eq!(top.choice_or("mode", choices, "loop"), "loop");
        assert!(top.bool_or("flag", true));
        assert_eq!(top.req_choice("ok", choices), Some("loop"));
        top.finish();
    });
    assert_eq!(
        got,
        [
            "1:8: `mode` must be one of \"loop\", \"back_and_forth\", found \"circle\"",
            "2:8: `flag` must be true or false, found integer",
        ]
    );
}

#[test]
fn entries_come_in_file_order_and_count_as_known() {
    let text = "[materials.zinc]\nr = 1\n[materials.amber]\nr = 2\n";
    let doc = Document::new("m.toml", text);
    let reader = doc.reader().unwrap();
    let top = reader.root();
    let materials = top.req_table("materials", "`materials`").unwrap();
    let names: Vec<&str> = materials.entries().iter().map(|(k, _)| k.name).collect();
    assert_eq!(names, ["zinc", "amber"]);
    materials.finish();
    top.finish();
    // entries() marks the user-chosen names as known: nothing is reported.
    assert!(reader.finish().is_ok());
}

#[test]
fn errors_display_as_path_line_column_message() {
    let doc = Document::new("dir/w.toml", "x = -2\n");
    let reader = doc.reader().unwrap();
    let top = reader.root();
    let _ = top.req_f64("x", Check::NON_NEGATIVE);
    top.finish();
    let errors = reader.finish().unwrap_err();
    assert_eq!(
        errors.to_string(),
        "dir/w.toml:1:5: `x` must be at least 0, found -2"
    );
}

/// A reader that walks any document the way a real schema would, trying
/// every getter on every key, so the fuzz tests reach them all.
fn read_everything(reader: &tomlread::Reader<'_>) {
    fn walk(table: &tomlread::Table<'_>, depth: usize) {
        for (key, value) in table.entries() {
            let _ = value.f64(Check::POSITIVE);
            let _ = value.i64(-5, 5);
            let _ = value.str();
            let _ = value.bool();
            let _ = value.point2(Check::FINITE);
            let _ = value.point3(Check::range(-1.0, 1.0));
            let _ = value.points2(2, Check::FINITE);
            let _ = value.choice(&["a", "b"]);
            if depth < 8 {
                if let Some(items) = value.array() {
                    for item in items {
                        if let Some(sub) = item.table(key.name.to_string()) {
                            walk(&sub, depth + 1);
                            sub.finish();
                        }
                    }
                }
                if let Some(sub) = value.table(key.name.to_string()) {
                    walk(&sub, depth + 1);
                    let _ = sub.req("required");
                    sub.finish();
                }
            }
        }
    }
    let top = reader.root();
    walk(&top, 0);
    let _ = top.req_str("name");
    top.finish();
}

const VALID: &str = r#"
name = "ward"
[floor]
bounds = { min = [-5, -5], max = [30, 5.5] }
[[obstacle]]
id = "t1"
kind = "table"
at = [3.0, 0.5]
height_m = 0.75
[[obstacle]]
id = "p1"
kind = "person"
walk = { path = [[0, 0], [4, 0]], speed_mps = 1.2, mode = "loop" }
"#;

fn no_panic_on(bytes: Vec<u8>) {
    if let Ok(doc) = Document::from_bytes("fuzz.toml", bytes)
        && let Ok(reader) = doc.reader()
    {
        read_everything(&reader);
        if let Err(errors) = reader.finish() {
            for e in &errors {
                assert!(e.line >= 1 && e.column >= 1, "{e}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        no_panic_on(bytes);
    }

    #[test]
    fn random_toml_like_text_never_panics(text in "[a-z_=\\[\\]{}\",.0-9 \n#+-]{0,300}") {
        no_panic_on(text.into_bytes());
    }

    #[test]
    fn mutations_of_a_valid_file_never_panic(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..3), 1..6)
    ) {
        let mut bytes = VALID.as_bytes().to_vec();
        for (at, byte, op) in edits {
            let i = at.index(bytes.len() + 1);
            match op {
                0 => bytes.insert(i, byte),
                1 if i < bytes.len() => { bytes.remove(i); }
                _ if i < bytes.len() => bytes[i] = byte,
                _ => bytes.push(byte),
            }
        }
        no_panic_on(bytes);
    }

    #[test]
    fn truncations_of_a_valid_file_never_panic(len in 0..VALID.len()) {
        no_panic_on(VALID.as_bytes()[..len].to_vec());
    }
}
