//! `cowcatcher replay` of files from other tools, written by the MCAP
//! project's own Python writer (none of this project's code): a ROS 2 bag
//! with CDR laid out by hand (`tests/data/write_ros2_bag.py`: a robot
//! driving 1 m along x, posed by /tf, its laser on /tf_static 0.2 m ahead,
//! 0.5 m up and 10° down, every beam ending on a flat floor), and a
//! recording stripped to its Foxglove channels
//! (`tests/data/strip_to_foxglove.py`). Skipped, loudly, where Python's
//! `mcap` is not installed; a failure under CI (`CI` set), where it must be.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

use crate::common::{cowcatcher, json_of, lms200_record, python_with, scratch_dir, stderr};

/// A bag folder written by the script with `extra` arguments; `None`
/// (skipped) without Python's `mcap` outside CI.
fn written_bag(name: &str, extra: &[&str]) -> Option<PathBuf> {
    let python = python_with("mcap", "mcap")?;
    let dir = scratch_dir("replay_foreign_cli", name);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/write_ros2_bag.py");
    let out = Command::new(python)
        .arg(script)
        .arg(&dir)
        .args(extra)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    Some(dir)
}

fn replay(args: &[&str], bag: &Path) -> Output {
    cowcatcher()
        .arg("replay")
        .arg(bag)
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn a_ros2_bag_maps_its_floor_where_the_tf_tree_puts_the_laser() {
    let Some(bag) = written_bag("drive", &[]) else {
        return;
    };
    let elevation = bag.with_file_name("drive-elevation.yaml");
    let out = replay(
        &[
            "--json",
            "-",
            "--export-elevation",
            elevation.to_str().unwrap(),
        ],
        &bag,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let report = json_of(&out);
    assert_eq!(report["scans"], 37);
    let log = &report["log"];
    assert_eq!(log["format"], "ros2");
    assert_eq!(log["scan_topic"], "/scan");
    assert_eq!(log["poses"], "/tf, base_link in odom");
    assert_eq!(log["mount_from_tf_static"], true);
    assert!(
        stderr(&out).contains("mount 10.00° at 0.50 m"),
        "{}",
        stderr(&out)
    );

    // The scan plane meets the floor 0.5 / tan 10° = 2.836 m ahead of the
    // laser, 3.036 m ahead of base_link, which drives from x = 0.01 to
    // 0.968 m while scanning: the floor is known from 3.05 to 4.00 m (to a
    // cell: a cell needs two hits).
    let extent = &report["map"]["extent"];
    let x = |key: &str| extent[key].as_f64().unwrap();
    assert!((3.0..=3.1).contains(&x("min_x_m")), "{extent}");
    assert!((3.95..=4.05).contains(&x("max_x_m")), "{extent}");
    assert_eq!(report["map"]["lethal_cells"], 0);
    // And it is the floor: every height within a millimetre of z = 0.
    let yaml = std::fs::read_to_string(&elevation).unwrap();
    for key in ["min_m", "max_m"] {
        let line = yaml.lines().find(|l| l.starts_with(key)).unwrap();
        let z: f64 = line[key.len() + 2..].parse().unwrap();
        assert!(z.abs() < 1e-3, "{line}");
    }

    // The bare MCAP file of the bag reads the same.
    let bare = replay(&["--json", "-"], &bag.join("drive_0.mcap"));
    assert!(bare.status.success(), "{}", stderr(&bare));
    assert_eq!(json_of(&bare)["map"], report["map"]);

    // The bag says how its laser is mounted: a mount given as well is refused.
    let both = replay(&["--tilt-deg", "12", "--height-m", "1.1"], &bag);
    assert!(!both.status.success());
    assert!(
        stderr(&both).contains("says how its laser is mounted"),
        "{}",
        stderr(&both)
    );
}

#[test]
fn a_270_degree_lidar_of_1081_beams_maps_as_it_comes() {
    let Some(bag) = written_bag("wide", &["--wide"]) else {
        return;
    };
    let out = replay(&["--json", "-"], &bag);
    assert!(out.status.success(), "{}", stderr(&out));
    let report = json_of(&out);
    assert_eq!(report["scans"], 37);
    // The beams past ±90° point up and back at a downward pitch and meet
    // nothing; the rest meet the floor in the band 3.04 to 4.00 m ahead
    // of base_link, now with more beams in it (to a cell either way).
    let extent = &report["map"]["extent"];
    let x = |key: &str| extent[key].as_f64().unwrap();
    assert!((2.95..=3.1).contains(&x("min_x_m")), "{extent}");
    assert!((3.95..=4.1).contains(&x("max_x_m")), "{extent}");
    let narrow = replay(&["--json", "-"], &written_bag("narrow", &[]).unwrap());
    let known = |r: &Value| r["map"]["known_cells"].as_u64().unwrap();
    assert!(known(&report) > known(&json_of(&narrow)), "{report}");
    assert_eq!(report["map"]["lethal_cells"], 0);
}

#[test]
fn a_bag_with_two_scan_topics_asks_which_one() {
    let Some(bag) = written_bag("two-topics", &["--second-scan-topic"]) else {
        return;
    };
    let out = replay(&[], &bag);
    assert!(!out.status.success());
    let text = stderr(&out);
    assert!(
        text.contains("/scan") && text.contains("/scan_rear") && text.contains("--scan-topic"),
        "{text}"
    );
    let chosen = replay(&["--scan-topic", "/scan_rear", "--json", "-"], &bag);
    assert!(chosen.status.success(), "{}", stderr(&chosen));
    let report = json_of(&chosen);
    assert_eq!(report["log"]["scan_topic"], "/scan_rear");
    assert_eq!(report["scans"], 37);
}

#[test]
fn a_recording_stripped_to_its_foxglove_channels_maps_as_the_whole_one_does() {
    let Some(python) = python_with("mcap", "mcap") else {
        return;
    };
    let dir = scratch_dir("replay_foreign_cli", "stripped");
    let whole = dir.join("device.mcap");
    // A device recording from the virtual LMS 200 (no truth, so the whole
    // recording is mapped, not judged).
    let served = crate::lms200_cli::Served::start("stripped", &["--baud", "500000"]);
    let recorded = lms200_record(
        served.port(),
        30,
        &[
            "--tilt-deg",
            "12",
            "--height-m",
            "1.1",
            "--record",
            whole.to_str().unwrap(),
        ],
    );
    assert!(recorded.status.success(), "{}", stderr(&recorded));
    let stripped = dir.join("foreign.mcap");
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/strip_to_foxglove.py"
    );
    let out = Command::new(python)
        .arg(script)
        .arg(&whole)
        .arg(&stripped)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));

    let foreign = replay(&["--json", "-"], &stripped);
    assert!(foreign.status.success(), "{}", stderr(&foreign));
    let foreign = json_of(&foreign);
    assert_eq!(foreign["log"]["format"], "foxglove");
    assert_eq!(foreign["log"]["scan_topic"], "/scan");
    assert_eq!(foreign["log"]["mount_from_transforms"], true);
    let own = replay(&["--json", "-"], &whole);
    assert!(own.status.success(), "{}", stderr(&own));
    let own = json_of(&own);
    assert_eq!(foreign["scans"], own["scans"]);
    // The same scans from the same poses (the Foxglove scan is stamped at
    // the scan's start and its beams all then, the project's own carries
    // each beam's time): maps within a few cells of each other.
    let known = |r: &Value| r["map"]["known_cells"].as_f64().unwrap();
    let (a, b) = (known(&foreign), known(&own));
    assert!(
        b > 100.0 && (a - b).abs() < 0.1 * b,
        "{a} against {b} known cells"
    );
    served.interrupt();
}
