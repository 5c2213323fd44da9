//! `cowcatcher scan` end to end, against geometry worked out by hand: on a
//! bare floor a scanner tilted θ down at height H reads H / (sin α · sin θ)
//! on the beam at angle α, up to mm mode's 8.183 m.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

fn scan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cowcatcher"))
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")))
        .arg("scan")
        .args(args)
        .output()
        .unwrap()
}

fn scan_json(args: &[&str]) -> Value {
    let out = scan(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

const EMPTY_12_DEG: [&str; 6] = [
    "worlds/empty.toml",
    "--tilt-deg",
    "12",
    "--height-m",
    "1.1",
    "--json",
];

/// (angle, expected range or None for no echo, reading or None) per beam.
fn floor_beams(scan: &Value) -> Vec<(f64, Option<f64>, Option<f64>)> {
    let (theta, h) = (12f64.to_radians(), 1.1);
    let angles = scan["angles_deg"].as_array().unwrap();
    let ranges = scan["ranges_m"].as_array().unwrap();
    angles
        .iter()
        .zip(ranges)
        .map(|(a, r)| {
            let alpha = a.as_f64().unwrap().to_radians();
            let expected = h / (alpha.sin() * theta.sin());
            let expected = (alpha.sin() > 1e-9 && expected < 8.183).then_some(expected);
            (a.as_f64().unwrap(), expected, r.as_f64())
        })
        .collect()
}

#[test]
fn without_noise_every_ideal_beam_reads_the_hand_worked_floor_range() {
    let mut args = EMPTY_12_DEG.to_vec();
    args.extend(["--noise", "off", "--ideal"]);
    let s = scan_json(&args);
    assert_eq!(s["variant"], "180/0.5");
    let beams = floor_beams(&s);
    assert_eq!(beams.len(), 361);
    assert_eq!(beams[0].0, 0.0);
    assert_eq!(beams[180].0, 90.0);
    assert_eq!(beams[360].0, 180.0);
    // The centre beam: 1.1 / sin 12° = 5.2907 m, read as 5.291 m.
    assert_eq!(beams[180].2, Some(5.291));
    for (angle, expected, reading) in &beams {
        match (expected, reading) {
            (Some(e), Some(r)) => assert!((r - e).abs() <= 0.0005 + 1e-9, "{angle}°: {r} vs {e}"),
            // Within half a millimetre of the limit either reading is right.
            (Some(e), None) => assert!(*e > 8.1825, "{angle}°: no echo at {e}"),
            (None, Some(r)) => panic!("{angle}°: {r} where the floor is out of range"),
            (None, None) => {}
        }
    }
    let status = s["status"].as_array().unwrap();
    assert_eq!(status[0], "no_echo");
    assert_eq!(status[180], "ok");
    assert!(s["hit"].as_array().unwrap().iter().all(Value::is_null));
    assert_eq!(s["hit_kind"][180], "floor");
    // Each value at its own time: 0.5° interlaces two turns of 13.32 ms.
    let t = s["t_s"].as_array().unwrap();
    assert_eq!(t[0].as_f64(), Some(0.0));
    assert!((t[1].as_f64().unwrap() - 0.01332 * (1.0 + 0.5 / 360.0)).abs() < 1e-6);
}

#[test]
fn with_noise_the_mean_error_is_within_15_mm_and_the_spread_about_5_mm() {
    let mut spreads = Vec::new();
    for seed in ["1", "2", "3"] {
        let mut args = EMPTY_12_DEG.to_vec();
        args.extend(["--seed", seed]);
        let errors: Vec<f64> = floor_beams(&scan_json(&args))
            .into_iter()
            .filter_map(|(_, e, r)| Some(r? - e?))
            .collect();
        let n = errors.len() as f64;
        let mean = errors.iter().sum::<f64>() / n;
        let sd = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
        assert!(mean.abs() <= 0.015, "seed {seed}: mean {mean}");
        spreads.push(sd);
    }
    let sd = spreads.iter().sum::<f64>() / spreads.len() as f64;
    assert!((0.0035..0.0075).contains(&sd), "{spreads:?}");
}

#[test]
fn the_same_seed_gives_the_same_scan_and_another_seed_another() {
    let with_seed = |seed| {
        let mut args = EMPTY_12_DEG.to_vec();
        args.extend(["--seed", seed]);
        scan(&args).stdout
    };
    assert_eq!(with_seed("5"), with_seed("5"));
    assert_ne!(with_seed("5"), with_seed("6"));
}

#[test]
fn a_wall_ahead_reads_its_distance_and_names_itself() {
    // The NIST hallway's far wall (centre line x = 25, 0.12 m thick) has its
    // face at x = 24.94: from x = 20 a horizontal scanner at 1.5 m looks
    // through the open double door at x = 22 (2.1 m high) and its centre
    // beam meets the wall 4.94 m ahead.
    let s = scan_json(&[
        "worlds/nist_hallway.toml",
        "--pose",
        "20,0,0",
        "--tilt-deg",
        "0",
        "--height-m",
        "1.5",
        "--noise",
        "off",
        "--json",
    ]);
    let r = s["ranges_m"][180].as_f64().unwrap();
    assert!((r - 4.94).abs() <= 0.0015, "{r}");
    assert_eq!(s["hit"][180], "far_wall");
}

#[test]
fn nonsensical_mounts_and_missing_worlds_are_refused_clearly() {
    let steep = scan(&["worlds/empty.toml", "--tilt-deg", "95", "--height-m", "1.1"]);
    assert!(!steep.status.success());
    let err = String::from_utf8_lossy(&steep.stderr);
    assert!(err.contains("tilt 95° is not a mount"), "{err}");
    let low = scan(&["worlds/empty.toml", "--tilt-deg", "10", "--height-m", "0"]);
    assert!(String::from_utf8_lossy(&low.stderr).contains("height 0 m is not a mount"));
    let variant = scan(&[
        "worlds/empty.toml",
        "--tilt-deg",
        "10",
        "--height-m",
        "1",
        "--res-deg",
        "0.25",
    ]);
    assert!(String::from_utf8_lossy(&variant.stderr).contains("is not an LMS 200 variant"));
    let missing = scan(&["worlds/nowhere.toml", "--tilt-deg", "10", "--height-m", "1"]);
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(err.contains("worlds/nowhere.toml"), "{err}");
    for out in [steep, low, variant, missing] {
        assert_eq!(out.status.code(), Some(1));
        assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    }
}

#[test]
fn the_real_beam_loses_the_grazed_floor_where_its_echo_falls_below_the_devices_threshold() {
    // The empty world's vinyl floor: remission 0.45, specular share 0.2.
    // At range r from a height H the beam meets the floor at incidence
    // cos φ = H / r, so its echo, relative to a 10 % surface at 10 m
    // (the weakest detected), is 0.45 · 0.8 · (H / r) / r² / 0.001 (the
    // specular lobe is nil this far from the normal): 1 at
    // r = (360 · 1.1)^(1/3) = 7.35 m, short of mm mode's 8.183 m.
    let mut args = EMPTY_12_DEG.to_vec();
    args.extend(["--noise", "off"]);
    let s = scan_json(&args);
    let echo = s["echo"].as_array().unwrap();
    let mixed = s["mixed"].as_array().unwrap();
    let h = 1.1;
    let relative = |r: f64| 0.45 * 0.8 * (h / r) / (r * r) / 0.001;
    let (mut lost, mut kept) = (0, 0);
    for (i, (angle, expected, reading)) in floor_beams(&s).into_iter().enumerate() {
        assert_eq!(mixed[i], false, "{angle}°: one surface only");
        let Some(e) = expected else { continue };
        if e < 7.30 {
            let r = reading.unwrap_or_else(|| panic!("{angle}°: no echo at {e}"));
            assert!((r - e).abs() <= 0.002, "{angle}°: {r} vs {e}");
            let got = echo[i].as_f64().unwrap();
            assert!(
                (got / relative(e) - 1.0).abs() < 0.01,
                "{angle}°: echo {got}"
            );
            kept += 1;
        } else if e > 7.40 {
            assert_eq!(reading, None, "{angle}°: an echo at {e}");
            lost += 1;
        }
    }
    // The centre beam's echo, worked out: 0.45 · 0.8 · sin 12° / 5.2907² / 0.001.
    let centre = echo[180].as_f64().unwrap();
    assert!((centre - 2.674).abs() < 0.02, "{centre}");
    assert!(kept > 150 && lost > 15, "{kept} kept, {lost} lost");
    // --ideal reaches the floor out to the geometric limit.
    args.push("--ideal");
    let ideal = scan_json(&args);
    assert_eq!(ideal["ideal"], true);
    let far = floor_beams(&ideal)
        .into_iter()
        .filter(|(_, e, r)| e.is_some_and(|e| e > 7.40 && e < 8.18) && r.is_some())
        .count();
    assert!(far > 15, "{far}");
}

#[test]
fn a_tilt_error_puts_every_floor_return_at_the_height_worked_out_by_hand() {
    // Truly 12.5° down, stated 12°: the stated mount puts a floor return at
    // H (1 − sin 12° / sin 12.5°) = 4.33 cm on every beam.
    let mut args = EMPTY_12_DEG.to_vec();
    args.extend(["--noise", "off", "--tilt-error-deg", "0.5"]);
    let s = scan_json(&args);
    assert_eq!(s["mount_error"]["tilt_deg"], 0.5);
    let predicted = 1.1 * (1.0 - 12f64.to_radians().sin() / 12.5f64.to_radians().sin());
    let points = s["points_m"].as_array().unwrap();
    let kinds = s["hit_kind"].as_array().unwrap();
    let floor: Vec<f64> = points
        .iter()
        .zip(kinds)
        .filter(|(p, k)| !p.is_null() && *k == "floor")
        .map(|(p, _)| p[2].as_f64().unwrap())
        .collect();
    assert!(floor.len() > 150, "{}", floor.len());
    for z in floor {
        assert!((z - predicted).abs() < 0.0006, "{z} vs {predicted}");
    }
    // A height error of 2 cm puts the floor 2 cm low.
    let mut args = EMPTY_12_DEG.to_vec();
    args.extend(["--noise", "off", "--height-error-m", "0.02"]);
    let s = scan_json(&args);
    for p in s["points_m"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| !p.is_null())
    {
        assert!((p[2].as_f64().unwrap() + 0.02).abs() < 0.0006, "{p}");
    }
}
