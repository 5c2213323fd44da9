//! `cowcatcher run` end to end: the table, the JSON report, the exit code.

use crate::common::cowcatcher;

#[test]
fn a_passing_scenario_prints_its_table_and_writes_the_report() {
    let out = cowcatcher()
        .args(["run", "tests/data/short_hallway.toml", "--json", "-"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stderr);
    assert!(table.contains("wastebasket"), "{table}");
    assert!(table.contains("verdict: PASS"), "{table}");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &report["scenarios"][0];
    assert_eq!(s["name"], "short_hallway");
    assert_eq!(s["passed"], true);
    assert!(s["world"].as_str().unwrap().ends_with("nist_hallway.toml"));
    assert_eq!(s["mount"]["tilt_deg"], 12.0);
    assert_eq!(s["mount"]["height_m"], 1.1);
    assert!(s["observed_cells"].as_u64().unwrap() > 1000);
    assert!(s["false_positive_cells"].is_u64());
    assert!(s["elevation_rmse_m"].as_f64().unwrap() < 0.5);
    let basket = s["obstacles"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["id"] == "wastebasket")
        .unwrap();
    assert_eq!(basket["kind"], "wastebasket");
    assert_eq!(basket["status"], "detected");
    // The scan plane runs through the basket (0.4 m high, 0.15 m radius)
    // wherever it is between 0 and 0.4 m high: from the floor line
    // 1.1 / tan 12° = 5.175 m ahead of the sensor back to 3.29 m. So the
    // basket is first seen as its near side crosses the floor line, about
    // 5 m ahead of the footprint's front (the sensor is on it).
    let warning = basket["warning_distance_m"].as_f64().unwrap();
    assert!((4.3..5.2).contains(&warning), "{warning}");
    assert!(basket["first_detected_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_failed_expectation_exits_non_zero_and_says_why() {
    let out = cowcatcher()
        .args(["run", "tests/data/short_hallway_wrong.toml", "--quiet"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("short_hallway_wrong: FAIL"), "{text}");
}

#[test]
fn a_bad_scenario_file_is_named_with_its_line_and_column() {
    let dir = std::env::temp_dir().join(format!("cowcatcher-run-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "world = \"w.toml\"\n[mount]\ntilt_deg = 12\nheigth_m = 1\n",
    )
    .unwrap();
    let out = cowcatcher().arg("run").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml:4:1: unknown key `heigth_m`"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}
