//! The recording read by another language's public readers: Python's
//! `mcap` and `mcap-protobuf-support` (Foxglove's protobuf decoding), none
//! of this project's code. Skipped, loudly, where they are not installed;
//! a failure under CI (`CI` set), where they must be
//! (`python3 -m pip install mcap mcap-protobuf-support`).

use std::process::Command;

use crate::common::{record_drive, scratch};
use record::RecordOptions;

fn python_with_mcap() -> Option<&'static str> {
    ["python3", "python"].into_iter().find(|python| {
        Command::new(python)
            .args(["-c", "import mcap, mcap_protobuf"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

#[test]
fn python_s_mcap_reader_finds_foxglove_s_schemas_counts_order_and_grid_layout() {
    let Some(python) = python_with_mcap() else {
        let message = "python3 with the `mcap` and `mcap-protobuf-support` packages is not installed \
                       (python3 -m pip install mcap mcap-protobuf-support)";
        assert!(std::env::var_os("CI").is_none(), "{message}");
        eprintln!("SKIPPED the independent reader check: {message}");
        return;
    };
    let path = scratch("python");
    let scans = 40;
    let (_, totals) = record_drive(&path, scans, RecordOptions::default());
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/independent_reader.py");
    let output = Command::new(python)
        .arg(script)
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "the Python reader refused the file: {stderr}"
    );
    let seen: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    for topic in ["/scan", "/tf", "/points", "/lms200/scan", "/truth"] {
        assert_eq!(seen["counts"][topic], scans, "{topic}");
        assert_eq!(seen["statistics"][topic], scans, "{topic}");
    }
    assert_eq!(seen["counts"]["/map"], totals.map_frames);
    assert_eq!(seen["schemas"]["/map"][0], "foxglove.Grid");
    assert_eq!(seen["schemas"]["/lms200/scan"][1], "jsonschema");
    // Foxglove's NumericType: FLOAT32 = 7, UINT8 = 1.
    let fields = &seen["grid_fields"];
    for (name, offset, ty) in [
        ("elevation", 0, 7),
        ("min", 4, 7),
        ("max", 8, 7),
        ("confidence", 12, 7),
        ("clearance", 16, 7),
        ("class", 20, 1),
        ("cost", 21, 1),
    ] {
        assert_eq!(fields[name], serde_json::json!([offset, ty]), "{name}");
    }
    assert_eq!(seen["grid_rows"], 320);
    assert_eq!(seen["grid_columns"], 320);
    assert_eq!(
        seen["attachments"],
        serde_json::json!(["report.json", "scenario.toml", "world.toml"])
    );
    assert_eq!(seen["metadata"]["cowcatcher.run"]["variant"], "180/0.5");
    assert_eq!(
        seen["metadata"]["cowcatcher.recording"]["scans"],
        scans.to_string()
    );
}
