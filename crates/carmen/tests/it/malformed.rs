//! Malformed lines: errors that name the file, line and field, never panics.

use carmen::CarmenLog;

use crate::common::{error_of, read_all};

const TAIL: &str = "0 0 0 0 0 0 1.0 host 1.0";

#[test]
fn a_word_where_a_range_should_be_names_line_and_field() {
    let log = format!("# header\nPARAM a b host 0\nFLASER 3 1.0 abc 2.0 {TAIL}\n");
    assert_eq!(
        error_of(&log),
        "bad.log:3: field 4 of FLASER: \"abc\" is not a number"
    );
}

#[test]
fn too_few_fields_says_how_many_it_has_and_needs() {
    assert_eq!(
        error_of("FLASER 3 1.0 2.0\n"),
        "bad.log:1: FLASER has 4 fields, needs 14"
    );
    assert_eq!(
        error_of("ODOM 1 2\n"),
        "bad.log:1: ODOM has 3 fields, needs 8"
    );
    // A count far beyond the line does not allocate for it.
    let e = error_of("FLASER 99999999999999999 1 2\n");
    assert!(e.contains("FLASER has 4 fields, needs"), "{e}");
}

#[test]
fn nan_infinite_and_negative_ranges_are_errors() {
    for bad in ["NaN", "inf", "-1.5"] {
        let e = error_of(&format!("FLASER 3 1.0 {bad} 2.0 {TAIL}\n"));
        assert!(e.starts_with("bad.log:1: field 4 of FLASER: range"), "{e}");
        assert!(e.contains(bad), "{e}");
    }
}

#[test]
fn a_non_finite_pose_or_time_is_an_error() {
    let e = error_of("FLASER 1 1.0 nan 0 0 0 0 0 1.0 host 1.0\n");
    assert_eq!(
        e,
        "bad.log:1: field 4 of FLASER: \"nan\" is not a finite number"
    );
    let e = error_of("ODOM 0 0 0 0 0 0 soon host 1\n");
    assert_eq!(e, "bad.log:1: field 8 of ODOM: \"soon\" is not a number");
}

#[test]
fn a_bad_count_is_an_error() {
    let e = error_of("ROBOTLASER1 0 -1 2 1 20 0.01 0 three 1 2 3\n");
    assert_eq!(
        e,
        "bad.log:1: field 9 of ROBOTLASER1: \"three\" is not a count"
    );
}

#[test]
fn non_utf8_names_the_byte_column() {
    let bytes = b"FLASER 1 \xff 0 0 0 0 0 0 1 h 1\n".to_vec();
    let e = CarmenLog::from_reader("bin.log", std::io::Cursor::new(bytes)).err();
    assert_eq!(
        e.map(|e| e.to_string()).as_deref(),
        Some("bin.log:1: byte column 10 is not UTF-8 text")
    );
}

#[test]
fn scans_before_a_bad_line_are_delivered_first() {
    let log = format!("FLASER 1 1.0 {TAIL}\nFLASER 1 1.0 {TAIL}\nFLASER 1 x {TAIL}\n");
    let mut log = CarmenLog::from_reader("late.log", std::io::Cursor::new(log)).unwrap();
    let (scans, error) = read_all(&mut log);
    assert_eq!(scans.len(), 2);
    let e = error.expect("the third line is bad").to_string();
    assert_eq!(e, "late.log:3: field 3 of FLASER: \"x\" is not a number");
}

#[test]
fn unknown_types_are_skipped_and_counted() {
    let log = format!("NEFF 30\nFOO 1 2\n\nSYNC x\nFLASER 1 1.0 {TAIL}\nNEFF 31\n");
    let mut log = CarmenLog::from_reader("u.log", std::io::Cursor::new(log)).unwrap();
    let (scans, error) = read_all(&mut log);
    assert!(error.is_none());
    assert_eq!(scans.len(), 1);
    assert_eq!(log.skipped_unknown().get("NEFF"), Some(&2));
    assert_eq!(log.skipped_unknown().get("FOO"), Some(&1));
    assert_eq!(log.skipped_unknown_total(), 3);
    assert_eq!(log.count_of("SYNC"), 1);
}

#[test]
fn an_empty_log_has_no_scans() {
    let mut log = CarmenLog::from_reader("empty.log", &b""[..]).unwrap();
    assert!(read_all(&mut log).0.is_empty());
}

#[test]
fn a_missing_file_names_its_path() {
    let e = CarmenLog::open("no/such/file.log")
        .err()
        .expect("no such file");
    assert!(
        e.to_string().starts_with("no/such/file.log: cannot open"),
        "{e}"
    );
}
