//! `cowcatcher calibrate`, end to end: the constants it writes are the
//! ones it scored, `--map-config` loads them into `run`, and each fold
//! holds one scenario out.

use serde_json::Value;

use crate::common::{cowcatcher, scratch_dir, stderr};

const SLOW: &str = "tests/data/calibrate_crate_slow.toml";
const FAST: &str = "tests/data/calibrate_crate_fast.toml";

/// A run's cost as the calibration's objective counts it, from its JSON
/// report (the module's formula, worked out here from the fields).
fn cost_of(report: &Value) -> f64 {
    let obstacles = report["obstacles"].as_array().unwrap();
    let failed = obstacles.iter().filter(|o| o["ok"] == false).count() as f64;
    let warnings: Vec<f64> = obstacles
        .iter()
        .filter(|o| o["status"] == "detected")
        .filter_map(|o| o["warning_distance_m"].as_f64())
        .collect();
    let mean = warnings.iter().sum::<f64>() / warnings.len().max(1) as f64;
    let wrong = (report["false_positive_cells"].as_f64().unwrap()
        + report["ghost_cells_in_path"].as_f64().unwrap())
        / report["observed_cells"].as_f64().unwrap().max(1.0);
    10.0 * failed + 100.0 * wrong - 0.1 * mean
}

#[test]
fn calibrate_writes_the_constants_it_scored_and_cross_validates_by_fold() {
    let dir = scratch_dir("calibrate", "fit");
    let (out, json) = (dir.join("map.toml"), dir.join("fit.json"));
    let run = cowcatcher()
        .args([
            "calibrate",
            SLOW,
            FAST,
            "--rounds",
            "1",
            "--vary",
            "hit_rise",
        ])
        .args(["--folds", "2", "--out"])
        .arg(&out)
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", stderr(&run));
    let fit: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    // One round over one constant: the defaults and four multiples of it.
    assert_eq!(fit["evaluated"], 5);
    let (defaults, fitted) = (&fit["defaults"], &fit["fitted"]);
    assert!(
        fitted["cost"].as_f64() <= defaults["cost"].as_f64(),
        "{fit}"
    );
    assert_eq!(defaults["constants"]["hit_rise"], 0.3);
    // Only hit_rise moves.
    for key in [
        "pass_fall",
        "pass_under_fall",
        "max_confidence",
        "occupied_threshold",
    ] {
        assert_eq!(
            fitted["constants"][key], defaults["constants"][key],
            "{key}"
        );
    }
    // Run with the file, each scenario costs what the fit said.
    for (i, scenario) in [SLOW, FAST].into_iter().enumerate() {
        let report = cowcatcher()
            .args(["run", "-q", "--json", "-", "--map-config"])
            .arg(&out)
            .arg(scenario)
            .output()
            .unwrap();
        let report: Value = serde_json::from_slice(&report.stdout).unwrap();
        let cost = cost_of(&report["scenarios"][0]);
        let scored = fitted["costs"][i].as_f64().unwrap();
        assert!(
            (cost - scored).abs() < 1e-9,
            "{scenario}: {cost} against {scored}"
        );
    }
    // Two folds, each holding one scenario out of its fit.
    let folds = fit["folds"].as_array().unwrap();
    let held: Vec<&str> = folds
        .iter()
        .map(|f| f["held_out"][0].as_str().unwrap())
        .collect();
    assert_eq!(held, ["calibrate_crate_slow", "calibrate_crate_fast"]);
    let file = std::fs::read_to_string(&out).unwrap();
    assert!(file.starts_with("# The map's fusion constants, fitted by `cowcatcher calibrate` on\n# calibrate_crate_slow, calibrate_crate_fast:\n"), "{file}");
}

#[test]
fn a_bad_map_config_is_refused_naming_its_line_and_column() {
    let dir = scratch_dir("calibrate", "bad");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[sensor]\nhit_rise = 0.3\npass_fall = \"lots\"\n").unwrap();
    let run = cowcatcher()
        .args(["run", "-q", "--map-config"])
        .arg(&bad)
        .arg(SLOW)
        .output()
        .unwrap();
    assert!(!run.status.success());
    let message = stderr(&run);
    assert!(message.contains("bad.toml:3:13:"), "{message}");
    let vary = cowcatcher()
        .args(["calibrate", SLOW, "--vary", "hit_rise,speed", "--out"])
        .arg(dir.join("x.toml"))
        .output()
        .unwrap();
    assert!(!vary.status.success());
    assert!(
        stderr(&vary).contains("--vary: `speed` is not one of hit_rise"),
        "{}",
        stderr(&vary)
    );
}
