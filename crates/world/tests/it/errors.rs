//! Bad world files: every error names the file, line and column; nothing panics.

use std::path::Path;

use proptest::prelude::*;
use world::World;

/// The errors of a file as "line:column: message".
fn errors(text: &str) -> Vec<String> {
    match World::parse(text, Path::new("bad.toml")) {
        Ok(_) => Vec::new(),
        Err(err) => err
            .errors()
            .iter()
            .map(|e| {
                assert_eq!(e.path, Path::new("bad.toml"));
                format!("{}:{}: {}", e.line, e.column, e.message)
            })
            .collect(),
    }
}

/// Asserts exactly one error, at `line:column`, whose message contains `text`.
fn assert_one(file: &str, at: &str, text: &str) {
    let got = errors(file);
    assert_eq!(got.len(), 1, "expected one error, got {got:#?}");
    assert!(
        got[0].starts_with(&format!("{at}: ")),
        "expected {at}, got {}",
        got[0]
    );
    assert!(got[0].contains(text), "expected {text:?} in {}", got[0]);
}

const WALL: &str = "[[obstacle]]\nid = \"w1\"\nkind = \"wall\"\npoints = [[0, 1], [10, 1]]\n";

#[test]
fn a_syntax_error_is_placed() {
    assert_one("[[obstacle]\nid = \"a\"\n", "1:12", "TOML syntax");
    // The parser may report echoes of one mistake; the first is where it is.
    let got = errors("name = \"x\"\nid = = 3\n");
    assert!(got[0].starts_with("2:6: TOML syntax"), "{got:?}");
}

#[test]
fn an_unknown_key_is_named_with_a_suggestion() {
    let file = format!("{WALL}heigth_m = 2.5\n");
    assert_one(
        &file,
        "5:1",
        "unknown key `heigth_m` in obstacle `w1` (did you mean `height_m`?); expected one of:",
    );
    assert_one(
        "titel = \"x\"\n",
        "1:1",
        "unknown key `titel` in the top level",
    );
    assert_one(
        "[floor]\nmaterial = \"carpet\"\nbound = 3\n",
        "3:1",
        "unknown key `bound` in `floor`",
    );
}

#[test]
fn negative_sizes_and_nan_are_reported_at_the_value() {
    assert_one(
        &format!("{WALL}height_m = -1\n"),
        "5:12",
        "`height_m` must be greater than 0 and at most 20, found -1",
    );
    assert_one(
        &format!("{WALL}thickness_m = nan\n"),
        "5:15",
        "`thickness_m` must be a finite number, found nan",
    );
    assert_one(
        &format!("{WALL}thickness_m = \"thin\"\n"),
        "5:15",
        "`thickness_m` must be a number, found string",
    );
    assert_one(
        "[[obstacle]]\nid = \"b\"\nkind = \"box\"\nat = [0, inf]\n",
        "4:10",
        "`at[1]` must be a finite number, found inf",
    );
}

#[test]
fn a_door_needs_its_wall_and_doorway() {
    let door =
        "[[obstacle]]\nid = \"d1\"\nkind = \"door\"\nwall = \"nowhere\"\ndoorway = \"lab\"\n";
    assert_one(
        door,
        "4:8",
        "door `d1` is in wall `nowhere`, but there is no wall with that id",
    );
    let file = format!(
        "{WALL}doorways = [{{ name = \"lab\", at_m = 5 }}]\n{}",
        door.replace("nowhere", "w1").replace("\"lab\"", "\"lba\"")
    );
    assert_one(
        &file,
        "10:11",
        "wall `w1` has no doorway `lba`; it has: lab",
    );
    let file = format!(
        "{WALL}\n[[obstacle]]\nid = \"t\"\nkind = \"table\"\nat = [1, 1]\n\n{}",
        door.replace("nowhere", "t")
    );
    assert_one(&file, "14:8", "door `d1` is in `t`, which is not a wall");
}

#[test]
fn a_doorway_holds_one_door() {
    let door = |id: &str| {
        format!("[[obstacle]]\nid = \"{id}\"\nkind = \"door\"\nwall = \"w1\"\ndoorway = \"a\"\n")
    };
    let file = format!(
        "{WALL}doorways = [{{ name = \"a\", at_m = 3 }}]\n{}{}",
        door("d1"),
        door("d2")
    );
    assert_one(
        &file,
        "15:11",
        "door `d2` is in doorway `a` of `w1`, which already holds door `d1`",
    );
}

#[test]
fn knobs_and_elements_must_make_sense() {
    let door = |extra: &str| {
        format!(
            "{WALL}doorways = [{{ name = \"a\", at_m = 3 }}]\n[[obstacle]]\nid = \"d\"\nkind = \"door\"\n\
             wall = \"w1\"\ndoorway = \"a\"\n{extra}"
        )
    };
    assert_one(
        &door("knob = true\n"),
        "11:8",
        "`knob = true` is the default",
    );
    assert_one(
        &door("knob = { radius_m = 0.05, proud_m = 0.06 }\n"),
        "6:1",
        "is 0.1 m across but stands only 0.06 m proud",
    );
    let low_doorway =
        door("knob = { height_m = 1.6 }\n").replace("at_m = 3 }", "at_m = 3, height_m = 1.6 }");
    assert_one(
        &low_doorway,
        "6:1",
        "door `d`: its knob (1.6 m up) does not fit a leaf 1.597 m high",
    );
    assert_one(
        &door("leaves = 2\nhinge = \"end\"\n"),
        "6:1",
        "has two leaves, hinged at both jambs: remove `hinge`",
    );
    let element =
        |kind: &str, keys: &str| format!("[[obstacle]]\nid = \"e\"\nkind = \"{kind}\"\n{keys}");
    assert_one(
        &element("table", "at = [0, 0]\nsize_m = [0.1, 0.5]\n"),
        "1:1",
        "is too small for legs 0.05 m thick",
    );
    assert_one(
        &element("water_fountain", "at = [0, 0]\nunderside_m = 0.85\n"),
        "1:1",
        "must be at least 9 cm below `top_m`",
    );
    assert_one(
        &element(
            "glass_wall",
            "from = [0, 0]\nto = [5, 0]\npillar_spacing_m = 0.2\n",
        ),
        "1:1",
        "leave no room for glass",
    );
    assert_one(
        &element(
            "capsule",
            "center = [0, 0, 1]\nradius_m = 0.5\nheight_m = 0.8\n",
        ),
        "1:1",
        "must be at least twice `radius_m`",
    );
    assert_one(
        &element("cart", "at = [0, 0]\nbottom_shelf_m = 1.2\n"),
        "1:1",
        "must lie between its castors",
    );
    assert_one(
        &element("iv_pole", "at = [0, 0]\nbase_height_m = 0.3\n"),
        "5:17",
        "`base_height_m` must be between 0.03 and 0.15",
    );
    assert_one(
        &element("cuboid", "parts = []\n"),
        "1:1",
        "`parts` of obstacle `e` holds no parts",
    );
}

#[test]
fn doorways_must_fit_their_wall() {
    let file = format!("{WALL}doorways = [{{ name = \"big\", at_m = 9.8, width_m = 0.9 }}]\n");
    assert_one(
        &file,
        "5:13",
        "doorway `big` (0.9 m wide centred 9.8 m along segment 0) does not fit",
    );
    let file = format!(
        "{WALL}doorways = [{{ name = \"a\", at_m = 3 }}, {{ name = \"b\", at_m = 3.5 }}]\n"
    );
    assert_one(&file, "5:39", "doorway `b` overlaps doorway `a`");
    let file = format!("{WALL}doorways = [{{ name = \"a\", at_m = 3, segment = 1 }}]\n");
    assert_one(
        &file,
        "5:13",
        "doorway `a` is on segment 1, but the wall has 1 segment(s)",
    );
    let file = format!("{WALL}height_m = 2.0\ndoorways = [{{ name = \"a\", at_m = 3 }}]\n");
    assert_one(
        &file,
        "6:13",
        "doorway `a` is 2.1 m high, higher than its wall (2 m)",
    );
}

#[test]
fn duplicate_ids_name_the_first() {
    let file = format!("{WALL}\n[[obstacle]]\nid = \"w1\"\nkind = \"box\"\nat = [3, 3]\n");
    assert_one(
        &file,
        "7:6",
        "duplicate id `w1`: it is already used on line 2",
    );
    // A door's derived knob id collides with an obstacle declared earlier.
    let file = format!(
        "{WALL}doorways = [{{ name = \"a\", at_m = 3 }}]\n\n[[obstacle]]\nid = \"d.knob\"\nkind = \"box\"\nat = [3, 3]\n\n\
         [[obstacle]]\nid = \"d\"\nkind = \"door\"\nwall = \"w1\"\ndoorway = \"a\"\n"
    );
    assert_one(
        &file,
        "12:1",
        "duplicate id `d.knob`: it is already used on line 8",
    );
}

#[test]
fn a_walk_needs_two_points_and_a_positive_speed() {
    let person =
        |walk: &str| format!("[[obstacle]]\nid = \"p\"\nkind = \"person\"\nwalk = {walk}\n");
    assert_one(
        &person("{ path = [[0, 0]] }"),
        "4:17",
        "`path` must hold at least 2 points [x, y], found [[0, 0]]",
    );
    assert_one(
        &person("{ path = [[0, 0], [1, 0]], speed_mps = 0 }"),
        "4:47",
        "`speed_mps` must be greater than 0 and at most 5, found 0",
    );
    assert_one(
        &person("{ path = [[0, 0], [1, 0]], speed_mps = -1.2 }"),
        "4:47",
        "found -1.2",
    );
    assert_one(
        &person("{ path = [[0, 0], [0, 0]] }"),
        "4:8",
        "`path[1]` of `walk` of obstacle `p` repeats the point before it",
    );
    assert_one(
        &person("{ path = [[0, 0], [1, 0]], mode = \"circle\" }"),
        "4:42",
        "`mode` must be one of \"loop\", \"back_and_forth\"",
    );
    let file = format!("{}at = [1, 1]\n", person("{ path = [[0, 0], [1, 0]] }"));
    assert_one(&file, "1:1", "obstacle `p` walks: it starts on its path");
}

#[test]
fn kinds_ids_and_materials_must_exist() {
    assert_one(
        "[[obstacle]]\nid = \"t\"\nkind = \"tabel\"\nat = [0, 0]\n",
        "3:8",
        "`kind` must be one of \"wall\", \"door\"",
    );
    assert_one(
        "[[obstacle]]\nkind = \"box\"\nat = [0, 0]\n",
        "1:1",
        "missing key `id` in obstacle #1",
    );
    assert_one(
        "[[obstacle]]\nid = \"a b\"\nkind = \"box\"\nat = [0, 0]\n",
        "2:6",
        "id \"a b\" may only hold letters",
    );
    assert_one(
        "[[obstacle]]\nid = \"b\"\nkind = \"box\"\nat = [0, 0]\nmaterial = \"jelly\"\n",
        "5:12",
        "unknown material `jelly`",
    );
    assert_one(
        "[[obstacle]]\nid = \"k\"\nkind = \"doorknob\"\n",
        "1:1",
        "doorknobs come with their doors",
    );
    assert_one(
        "[materials.mud]\nremission = 1.5e3\n",
        "2:13",
        "`remission` must be greater than 0 and at most 100",
    );
}

#[test]
fn drop_offs_must_be_holes_in_the_floor() {
    let hole = "[[obstacle]]\nid = \"h\"\nkind = \"drop_off\"\nmin = [2, 2]\nmax = [1, 3]\n";
    assert_one(hole, "1:1", "`max` must exceed `min` in x and y");
    let file = format!(
        "[floor]\nbounds = {{ min = [-5, -5], max = [5, 5] }}\n\n{}",
        hole.replace("[1, 3]", "[6, 3]")
    );
    assert_one(
        &file,
        "4:1",
        "the hole of obstacle `h` reaches outside the floor's bounds",
    );
}

#[test]
fn several_errors_are_reported_at_once_in_file_order() {
    let file = "[[obstacle]]\nid = \"a\"\nkind = \"table\"\nat = [0, 0]\nheight_m = -1\n\n\
                [[obstacle]]\nid = \"a\"\nkind = \"box\"\nat = [1, 1]\ncolor = \"red\"\n";
    let got = errors(file);
    assert_eq!(got.len(), 3, "{got:#?}");
    assert!(got[0].starts_with("5:12: `height_m`"));
    assert!(got[1].starts_with("8:6: duplicate id `a`"));
    assert!(got[2].starts_with("11:1: unknown key `color`"));
}

#[test]
fn unreadable_files_are_errors_for_the_whole_file() {
    let err = World::load(Path::new("/no/such/world.toml")).unwrap_err();
    assert_eq!(err.errors()[0].line, 0);
    assert!(
        err.to_string()
            .starts_with("/no/such/world.toml: cannot read the file")
    );
}

const VALID: &str = r#"
name = "fuzz"
[floor]
bounds = { min = [-10, -10], max = [20, 10] }

[materials.tinted]
remission = 0.04
glass = { return_at_normal = 0.8 }

[[obstacle]]
id = "w"
kind = "wall"
points = [[0, 1], [10, 1], [10, -1]]
doorways = [{ name = "a", at_m = 5 }]

[[obstacle]]
id = "d"
kind = "door"
wall = "w"
doorway = "a"
open_deg = 30
knob = { height_m = 0.9 }

[[obstacle]]
id = "g"
kind = "glass_wall"
from = [0, -1]
to = [9, -1]
pillar_spacing_m = 1.5
gap_below_m = 0.1
material = "tinted"

[[obstacle]]
id = "p"
kind = "person"
walk = { path = [[1, 0], [8, 0]], speed_mps = 1.1, mode = "back_and_forth" }

[[obstacle]]
id = "h"
kind = "drop_off"
min = [12, -2]
max = [14, 2]

[[obstacle]]
id = "c"
kind = "cuboid"
parts = [{ center = [3, 3, 0.5], size_m = [1, 1, 1] }]

[[obstacle]]
id = "t1"
kind = "table"
at = [4, -3]
base = "pedestal"
size_m = [0.8, 0.8]
height_m = 0.72

[[obstacle]]
id = "t2"
kind = "table"
at = [6, -3]
base = "cantilever"
yaw_deg = 30

[[obstacle]]
id = "iv"
kind = "iv_pole"
at = [2, -4]
legs = 5
base_height_m = 0.1

[[obstacle]]
id = "cart"
kind = "cart"
at = [8, -4]
shelves = 2

[[obstacle]]
id = "fountain"
kind = "water_fountain"
at = [3, 0.94]
yaw_deg = -90

[[obstacle]]
id = "bin"
kind = "wastebasket"
at = [1, -5]

[[obstacle]]
id = "b"
kind = "box"
at = [9, 5]
size_m = [0.5, 0.4, 0.3]

[[obstacle]]
id = "col"
kind = "pillar"
at = [11, 5]
shape = "round"

[[obstacle]]
id = "rail"
kind = "handrail"
from = [0, 5]
to = [6, 5]

[[obstacle]]
id = "cap"
kind = "capsule"
center = [5, 6, 1]
radius_m = 0.1
height_m = 1.2
roll_deg = 45

[[obstacle]]
id = "cyl"
kind = "cylinder"
center = [7, 6, 1]
radius_m = 0.2
height_m = 2

[[obstacle]]
id = "ball"
kind = "sphere"
center = [8, 7, 1]
radius_m = 0.3
"#;

#[test]
fn the_fuzz_seed_file_is_valid() {
    assert_eq!(errors(VALID), Vec::<String>::new());
}

fn no_panic_on(text: &str) {
    if let Err(err) = World::parse(text, Path::new("fuzz.toml")) {
        for e in err.errors() {
            assert!(e.line >= 1 && e.column >= 1, "{e}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn mutated_files_never_panic(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), "[-0-9a-z_=\\[\\]{},.\" \n]", 0u8..3), 1..8)
    ) {
        let mut text: Vec<char> = VALID.chars().collect();
        for (at, s, op) in edits {
            let i = at.index(text.len() + 1);
            let c = s.chars().next().unwrap_or(' ');
            match op {
                0 => text.insert(i, c),
                1 if i < text.len() => { text.remove(i); }
                _ if i < text.len() => text[i] = c,
                _ => text.push(c),
            }
        }
        no_panic_on(&text.into_iter().collect::<String>());
    }

    #[test]
    fn numbers_anywhere_never_panic(value in prop_oneof![
        Just("nan".to_string()), Just("-inf".to_string()), Just("1e308".to_string()),
        Just("-0.0".to_string()), Just("0".to_string()), Just("1e-300".to_string()),
        any::<f64>().prop_map(|v| format!("{v:?}")),
    ], which in 0usize..120) {
        // Replace the `which`-th number in the file with `value`.
        let mut count = 0;
        let mut out = String::new();
        let mut chars = VALID.chars().peekable();
        while let Some(c) = chars.next() {
            if c.is_ascii_digit() {
                let mut literal = c.to_string();
                while let Some(&d) = chars.peek() {
                    if d.is_ascii_digit() || d == '.' { literal.push(d); chars.next(); } else { break; }
                }
                out.push_str(if count == which { &value } else { &literal });
                count += 1;
            } else {
                out.push(c);
            }
        }
        no_panic_on(&out);
    }

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        no_panic_on(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn truncated_files_never_panic(len in 0..VALID.len()) {
        no_panic_on(&VALID[..len]);
    }
}

#[test]
fn overlapping_holes_are_refused_naming_both() {
    let text = "[[obstacle]]\nid = \"pit_a\"\nkind = \"drop_off\"\nmin = [0, 0]\nmax = [2, 2]\n\n\
                [[obstacle]]\nid = \"pit_b\"\nkind = \"drop_off\"\nmin = [1, 1]\nmax = [3, 3]\n\n\
                [[obstacle]]\nid = \"pit_c\"\nkind = \"drop_off\"\nmin = [2, 0]\nmax = [4, 1]\n";
    let err = World::parse(text, Path::new("holes.toml"))
        .unwrap_err()
        .to_string();
    // pit_b (declared on line 7) overlaps pit_a (line 1); pit_c only
    // touches pit_a's edge at x = 2, which is allowed.
    assert!(err.contains("holes.toml:7:"), "{err}");
    assert!(
        err.contains("overlaps the hole of drop-off `pit_a` (line 1, column 1)"),
        "{err}"
    );
    assert!(!err.contains("pit_c"), "{err}");
}
