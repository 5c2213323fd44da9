//! `--record OUT --profile ros2`: the bags the program writes, read whole
//! by an independent ROS 2 bag reader (`tests/data/read_ros2_bag.py`, the
//! `rosbags` package: its own metadata.yaml, MCAP and CDR code), every
//! message decoded from the bag's own schemas and, for the standard
//! types, checked against the reader's ROS 2 Humble definitions; each
//! topic's first and last message decoded again by the MCAP project's
//! ROS 2 decoder (`mcap-ros2-support`). What the
//! bags hold is checked against the scenario file, the CARMEN log's own
//! lines, and grid_map's and map_server's documented layouts. Skipped,
//! loudly, where those are not installed; a failure under CI.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

use crate::common::{cowcatcher, json_of, lms200_record, python_with, scratch_dir, stderr};

/// The Python modules `tests/data/read_ros2_bag.py` reads with, and
/// their pip packages.
pub const ROS2_READERS: (&str, &str) = ("rosbags, mcap_ros2", "rosbags mcap-ros2-support");

/// What the independent reader says of the bag at `bag`.
pub fn read_bag(python: &str, bag: &Path) -> Value {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/read_ros2_bag.py");
    let out = Command::new(python).arg(script).arg(bag).output().unwrap();
    assert!(
        out.status.success(),
        "reading {}: {}",
        bag.display(),
        stderr(&out)
    );
    json_of(&out)
}

/// The scans a finished recording says it holds (`recorded N scans, …`).
fn recorded_scans(out: &Output) -> u64 {
    let err = stderr(out);
    let line = err
        .lines()
        .find_map(|l| l.strip_prefix("recorded "))
        .unwrap_or_else(|| panic!("no `recorded` line in\n{err}"));
    line.split(' ').next().unwrap().parse().unwrap()
}

fn count(read: &Value, topic: &str) -> u64 {
    read["topics"][topic]["count"].as_u64().unwrap_or(0)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

/// Runs the short hallway recorded as a bag at `bag`.
fn record_short_hallway(bag: &Path) -> Output {
    let out = cowcatcher()
        .args(["run", "tests/data/short_hallway.toml", "-q", "--record"])
        .arg(bag)
        .args(["--profile", "ros2"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    out
}

#[test]
fn a_run_recorded_as_a_ros2_bag_is_read_whole_by_an_independent_reader() {
    let Some(python) = python_with(ROS2_READERS.0, ROS2_READERS.1) else {
        return;
    };
    let bag = scratch_dir("ros2_out_cli", "run").join("short");
    let scans = recorded_scans(&record_short_hallway(&bag));
    assert!(bag.join("metadata.yaml").is_file());
    assert!(bag.join("short_0.mcap").is_file());
    let read = read_bag(python, &bag);

    let topics: Vec<(&str, &str)> = read["topics"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| (k.as_str(), v["type"].as_str().unwrap()))
        .collect();
    for expected in [
        ("/scan", "sensor_msgs/msg/LaserScan"),
        ("/points", "sensor_msgs/msg/PointCloud2"),
        ("/tf", "tf2_msgs/msg/TFMessage"),
        ("/tf_static", "tf2_msgs/msg/TFMessage"),
        ("/odom", "nav_msgs/msg/Odometry"),
        ("/map", "nav_msgs/msg/OccupancyGrid"),
        ("/elevation", "grid_map_msgs/msg/GridMap"),
    ] {
        assert!(topics.contains(&expected), "{expected:?} in {topics:?}");
    }
    assert_eq!(topics.len(), 7, "{topics:?}");
    for topic in ["/scan", "/points", "/tf", "/odom"] {
        assert_eq!(count(&read, topic), scans, "{topic}");
    }
    assert_eq!(count(&read, "/tf_static"), 1);
    assert!(count(&read, "/map") >= 4 && count(&read, "/map") == count(&read, "/elevation"));
    let qos = |t: &str| read["topics"][t]["qos"].as_str().unwrap().to_string();
    // As the reader parsed the QoS profiles metadata.yaml stores.
    for (topic, durability) in [
        ("/tf_static", "TRANSIENT_LOCAL"),
        ("/map", "TRANSIENT_LOCAL"),
        ("/scan", "VOLATILE"),
    ] {
        assert!(qos(topic).contains(durability), "{topic}: {}", qos(topic));
    }

    // The scenario's [mount]: 0.3 m ahead, 1.1 m up, 12° down (a pitch
    // about +y: quaternion (0, sin 6°, 0, cos 6°)).
    let mount = &read["tf_static"][0];
    assert_eq!(
        (mount["parent"].as_str(), mount["child"].as_str()),
        (Some("base_link"), Some("laser"))
    );
    let half = 6f64.to_radians();
    let expected = [0.3, 0.0, 1.1, 0.0, half.sin(), 0.0, half.cos()];
    let got: Vec<f64> = mount["translation"]
        .as_array()
        .unwrap()
        .iter()
        .chain(mount["rotation"].as_array().unwrap())
        .map(f)
        .collect();
    for (g, e) in got.iter().zip(expected) {
        assert!((g - e).abs() < 1e-9, "{got:?} against {expected:?}");
    }

    // 180°/0.5° in millimetres: 361 beams from −90° to 90°, 8.183 m at most.
    let mut last_stamp = f64::NEG_INFINITY;
    for scan in read["scans"].as_array().unwrap() {
        assert_eq!(scan["frame"], "laser");
        assert_eq!(scan["beams"], 361);
        assert!((f(&scan["angle_min"]) + 90f64.to_radians()).abs() < 1e-6);
        assert!((f(&scan["angle_max"]) - 90f64.to_radians()).abs() < 1e-6);
        assert!((f(&scan["angle_increment"]) - 0.5f64.to_radians()).abs() < 1e-7);
        assert!((f(&scan["range_max"]) - 8.183).abs() < 1e-5);
        let stamp = f(&scan["stamp_s"]);
        assert!(
            stamp > last_stamp,
            "stamps rise: {stamp} after {last_stamp}"
        );
        assert!((scan["log_time_ns"].as_f64().unwrap() - stamp * 1e9).abs() < 2.0);
        last_stamp = stamp;
    }

    // The path: from (0.5, 0) along x at 1 m/s.
    let odom = read["odom"].as_array().unwrap();
    let (first, last) = (&odom[0], &odom[odom.len() - 1]);
    assert_eq!(
        (first["frame"].as_str(), first["child"].as_str()),
        (Some("odom"), Some("base_link"))
    );
    assert!(
        (f(&first["x"]) - 0.5).abs() < 0.05 && f(&first["y"]).abs() < 1e-9,
        "{first}"
    );
    // Cruising at 1 m/s between speeding up and braking (2 s each at the
    // robot's 0.5 m/s²).
    let (t0, t1) = (f(&first["stamp_s"]) + 2.5, f(&last["stamp_s"]) - 2.5);
    let cruise: Vec<&Value> = odom
        .iter()
        .filter(|o| (t0..=t1).contains(&f(&o["stamp_s"])))
        .collect();
    let (a, b) = (cruise[0], cruise[cruise.len() - 1]);
    let speed = (f(&b["x"]) - f(&a["x"])) / (f(&b["stamp_s"]) - f(&a["stamp_s"]));
    assert!((speed - 1.0).abs() < 0.02, "{speed} m/s");
    for (tf, odom) in read["tf"].as_array().unwrap().iter().zip(odom) {
        assert_eq!(
            (tf["parent"].as_str(), tf["child"].as_str()),
            (Some("odom"), Some("base_link"))
        );
        assert_eq!(f(&tf["translation"][0]), f(&odom["x"]));
    }
    assert!(read["points"].as_u64().unwrap() > 100 * scans);
    check_maps_agree(&read);
}

/// The last /map (map_server's layout: row-major from the lowest corner)
/// and the last /elevation (grid_map's: column-major, index (0, 0) at the
/// highest x and y) describe the same window: a cell is unknown in one
/// exactly where it is in the other.
fn check_maps_agree(read: &Value) {
    let map = &read["map"];
    let (w, h) = (
        map["width"].as_u64().unwrap() as usize,
        map["height"].as_u64().unwrap() as usize,
    );
    let data: Vec<i64> = map["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_i64().unwrap())
        .collect();
    assert_eq!(map["frame"], "odom");
    assert_eq!(data.len(), w * h);
    assert!(map["occupied"].as_u64().unwrap() > 0 && map["free"].as_u64().unwrap() > 0);
    let res = f(&map["resolution"]);
    assert!((res - 0.05).abs() < 1e-7);

    let grid = &read["elevation"];
    assert_eq!(grid["frame"], "odom");
    assert_eq!(grid["basic_layers"], serde_json::json!(["elevation"]));
    let dims = serde_json::json!([["column_index", h, w * h], ["row_index", w, w]]);
    for layer_dims in grid["dims"].as_array().unwrap() {
        assert_eq!(layer_dims, &dims);
    }
    let (lx, ly) = (f(&grid["length"][0]), f(&grid["length"][1]));
    assert!((lx - w as f64 * res).abs() < 1e-6 && (ly - h as f64 * res).abs() < 1e-6);
    for (axis, length) in [(0, lx), (1, ly)] {
        let centre = f(&map["origin"][axis]) + length / 2.0;
        assert!(
            (f(&grid["centre"][axis]) - centre).abs() < 1e-6,
            "axis {axis}"
        );
    }
    let class: Vec<f64> = grid["class"].as_array().unwrap().iter().map(f).collect();
    let mut known = 0;
    for r in 0..h {
        for c in 0..w {
            let unknown_here = data[r * w + c] == -1;
            let class_here = class[(h - 1 - r) * w + (w - 1 - c)];
            assert_eq!(unknown_here, class_here == 0.0, "cell column {c}, row {r}");
            known += usize::from(!unknown_here);
        }
    }
    assert!(known > 1000, "{known} known cells");
}

#[test]
fn a_bag_the_run_wrote_replays_to_the_map_it_made() {
    let bag = scratch_dir("ros2_out_cli", "replayed").join("short");
    let scans = recorded_scans(&record_short_hallway(&bag));
    let out = cowcatcher()
        .arg("replay")
        .arg(&bag)
        .args(["--json", "-"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let replayed = json_of(&out);
    assert_eq!(replayed["scans"].as_u64(), Some(scans));
    assert_eq!(replayed["log"]["format"], "ros2");
    assert_eq!(replayed["log"]["mount_from_tf_static"], true);
    assert_eq!(replayed["log"]["poses"], "odometry /odom");
    assert_eq!(replayed["recording"]["variant"], "180/0.5");
    assert_eq!(replayed["recording"]["units"], "mm");
    // The wastebasket and the walls are in the replayed map.
    assert!(
        replayed["map"]["lethal_cells"].as_u64().unwrap() > 50,
        "{replayed}"
    );
}

/// The excerpt's FLASER lines and the beams of the first.
fn excerpt_scans() -> (u64, u64) {
    let text = crate::replay_log_cli::excerpt_text();
    let lines = text.lines().filter(|l| l.starts_with("FLASER "));
    let beams = lines
        .clone()
        .next()
        .and_then(|l| l.split(' ').nth(1))
        .and_then(|n| n.parse().ok())
        .unwrap();
    (lines.count() as u64, beams)
}

#[test]
fn a_carmen_log_replayed_becomes_a_ros2_bag() {
    let Some(python) = python_with(ROS2_READERS.0, ROS2_READERS.1) else {
        return;
    };
    let bag = scratch_dir("ros2_out_cli", "carmen").join("aces");
    let out = cowcatcher()
        .args(["replay", crate::replay_log_cli::EXCERPT, "-q", "--record"])
        .arg(&bag)
        .args(["--profile", "ros2"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let (lines, beams) = excerpt_scans();
    assert_eq!(recorded_scans(&out), lines);
    let read = read_bag(python, &bag);
    assert_eq!(count(&read, "/scan"), lines);
    assert_eq!(count(&read, "/odom"), lines);
    assert!(count(&read, "/map") >= 1);
    let scan = &read["scans"][0];
    assert_eq!(scan["beams"].as_u64(), Some(beams));
    // A horizontal laser (no tilt) at the height a log is mapped at.
    let mount = &read["tf_static"][0];
    assert_eq!(mount["rotation"], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
}

#[test]
fn a_recording_replayed_is_recorded_again_as_a_ros2_bag() {
    let Some(python) = python_with(ROS2_READERS.0, ROS2_READERS.1) else {
        return;
    };
    let dir = scratch_dir("ros2_out_cli", "again");
    let mcap = dir.join("short.mcap");
    let out = cowcatcher()
        .args(["run", "tests/data/short_hallway.toml", "-q", "--record"])
        .arg(&mcap)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let scans = recorded_scans(&out);
    let bag = dir.join("short_bag");
    let out = cowcatcher()
        .arg("replay")
        .arg(&mcap)
        .args(["-q", "--record"])
        .arg(&bag)
        .args(["--profile", "ros2"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(recorded_scans(&out), scans);
    let read = read_bag(python, &bag);
    assert_eq!(count(&read, "/scan"), scans);
    assert_eq!(count(&read, "/tf_static"), 1);
}

#[test]
fn a_bag_is_never_written_over_a_file_or_into_a_folder_of_other_things() {
    let dir = scratch_dir("ros2_out_cli", "refused");
    let file = dir.join("notes.txt");
    std::fs::write(&file, "keep me").unwrap();
    // A folder holds one bag per scenario, each named after it: here the
    // scenario's bag would go where something else already is.
    let folder: PathBuf = dir.join("photos");
    std::fs::create_dir_all(folder.join("short_hallway")).unwrap();
    let photo = folder.join("short_hallway").join("a.jpg");
    std::fs::write(&photo, "keep me too").unwrap();
    for (target, says) in [
        (&file, "is a file, not a bag folder"),
        (&folder, "holds other files and no metadata.yaml"),
    ] {
        let out = cowcatcher()
            .args(["run", "tests/data/short_hallway.toml", "-q", "--record"])
            .arg(target)
            .args(["--profile", "ros2"])
            .output()
            .unwrap();
        assert!(!out.status.success());
        assert!(stderr(&out).contains(says), "{}", stderr(&out));
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
    assert_eq!(std::fs::read_to_string(&photo).unwrap(), "keep me too");

    let out = cowcatcher()
        .args(["run", "tests/data/short_hallway.toml", "--profile", "ros2"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(stderr(&out).contains("--record"), "{}", stderr(&out));
    let out = cowcatcher()
        .args(["run", "tests/data/short_hallway.toml", "--record"])
        .arg(dir.join("x"))
        .args(["--profile", "ros1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("foxglove") && stderr(&out).contains("ros2"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn an_earlier_bag_is_replaced_whole() {
    let bag = scratch_dir("ros2_out_cli", "replaced").join("short");
    record_short_hallway(&bag);
    let out = record_short_hallway(&bag);
    assert!(
        stderr(&out).contains("replacing the earlier recording"),
        "{}",
        stderr(&out)
    );
    let mut names: Vec<String> = std::fs::read_dir(&bag)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["metadata.yaml", "short_0.mcap"]);
}

#[test]
fn a_device_recorded_as_a_ros2_bag_holds_every_scan_it_read() {
    let Some(python) = python_with(ROS2_READERS.0, ROS2_READERS.1) else {
        return;
    };
    let bag = scratch_dir("ros2_out_cli", "device").join("lms200");
    let served = crate::lms200_cli::Served::start("ros2_device", &["--baud", "500000"]);
    let bag_arg = bag.to_str().unwrap();
    let out = lms200_record(
        served.port(),
        20,
        &[
            "--tilt-deg",
            "10",
            "--height-m",
            "0.8",
            "--record",
            bag_arg,
            "--profile",
            "ros2",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(recorded_scans(&out), 20);
    let read = read_bag(python, &bag);
    assert_eq!(count(&read, "/scan"), 20);
    assert_eq!(count(&read, "/odom"), 20);
    let mount = &read["tf_static"][0];
    assert!((f(&mount["translation"][2]) - 0.8).abs() < 1e-12, "{mount}");
    let pitch = 2.0 * f(&mount["rotation"][1]).asin();
    assert!((pitch - 10f64.to_radians()).abs() < 1e-9, "{pitch}");
}

#[test]
fn several_scenarios_record_one_bag_each_in_a_folder() {
    let dir = scratch_dir("ros2_out_cli", "several").join("bags");
    let out = cowcatcher()
        .args([
            "run",
            "tests/data/short_hallway.toml",
            "tests/data/record_hallway.toml",
            "-q",
            "--record",
        ])
        .arg(&dir)
        .args(["--profile", "ros2"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    for name in ["short_hallway", "record_hallway"] {
        let bag = dir.join(name);
        assert!(bag.join("metadata.yaml").is_file(), "{}", bag.display());
        assert!(bag.join(format!("{name}_0.mcap")).is_file());
    }
}

#[test]
fn a_recording_replayed_with_the_default_profile_is_judged_again_alike() {
    let dir = scratch_dir("ros2_out_cli", "again_foxglove");
    let (first, second) = (dir.join("first.mcap"), dir.join("second.mcap"));
    let out = cowcatcher()
        .args(["run", "tests/data/short_hallway.toml", "-q", "--record"])
        .arg(&first)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let replayed = |file: &Path, record: Option<&Path>| {
        let mut command = cowcatcher();
        command.arg("replay").arg(file).args(["--json", "-"]);
        if let Some(out) = record {
            command.arg("--record").arg(out);
        }
        let out = command.output().unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        json_of(&out)
    };
    let once = replayed(&first, Some(&second));
    let twice = replayed(&second, None);
    assert_eq!(twice["recording"]["judged"], true);
    assert_eq!(twice["recording"]["scans"], once["recording"]["scans"]);
    assert_eq!(twice["scenarios"], once["scenarios"]);
}
