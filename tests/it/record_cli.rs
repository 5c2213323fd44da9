//! Recording, replaying and watching end to end through the program:
//! `run --record` then `replay` gives the live run's verdicts; a recording
//! cut at 60 % replays and says where it was cut; what is not a recording
//! is refused; `run --live` serves a Foxglove client and ends; `lms200
//! dump|record --record` keeps the device's scans and raw telegrams.

use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Output, Stdio};
use std::sync::OnceLock;
use std::sync::mpsc;
use std::time::Duration;

use crate::common::{cowcatcher, json_of, stderr};
use lms200::{Baud, DeviceSettings, Telegram};
use lms200_serial::{RoomSource, VirtualOptions, spawn};
use record::{RawReplay, Replay};
use scan::{Scan, ScanSource, Units, Variant};
use serde_json::{Value, json};
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};

const WARD: &str = "tests/data/record_ward.toml";
const HALLWAY: &str = "tests/data/record_hallway.toml";

/// A fresh path for `name`, in a directory of this process's own (test
/// runners that run each test in a process of its own would otherwise
/// record and replay the same file at once).
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("record_cli")
        .join(std::process::id().to_string());
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let _ = std::fs::remove_dir_all(&path);
    let _ = std::fs::remove_file(&path);
    path
}

/// The ward scenario run once with `--record`: the recording and the live
/// run's JSON report.
fn recorded_ward() -> &'static (PathBuf, Value) {
    static RUN: OnceLock<(PathBuf, Value)> = OnceLock::new();
    RUN.get_or_init(|| {
        let path = scratch("ward.mcap");
        let out = cowcatcher()
            .args(["run", WARD, "--json", "-", "--record"])
            .arg(&path)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        let says = stderr(&out);
        assert!(
            says.contains("recorded ") && says.contains("ward.mcap"),
            "{says}"
        );
        (path, json_of(&out))
    })
}

fn replay(path: &Path) -> Output {
    cowcatcher()
        .args(["replay", "--json", "-"])
        .arg(path)
        .output()
        .unwrap()
}

/// Each obstacle's (id, status, first detection, warning distance).
fn verdicts(report: &Value) -> Vec<(Value, Value, Value, Value)> {
    report["obstacles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| {
            let f = |k: &str| o[k].clone();
            (
                f("id"),
                f("status"),
                f("first_detected_s"),
                f("warning_distance_m"),
            )
        })
        .collect()
}

#[test]
fn a_recorded_run_replays_to_the_verdicts_of_the_live_run() {
    let (path, live) = recorded_ward();
    let out = replay(path);
    assert!(out.status.success(), "{}", stderr(&out));
    let replayed = json_of(&out);
    let (live, again) = (&live["scenarios"][0], &replayed["scenarios"][0]);
    assert_eq!(verdicts(again), verdicts(live));
    assert!(
        verdicts(live).iter().any(|v| v.1 == "detected"),
        "the run detected something: {live}"
    );
    // The orderly walks across the corridor during the run: its verdict
    // holds only if replay moved him as the simulator did.
    let orderly = verdicts(live).into_iter().find(|v| v.0 == "orderly");
    assert!(orderly.is_some_and(|v| v.1 == "detected"), "{live}");
    // Everything else the judge counts, too: scans, false positives, ghosts.
    assert_eq!(again, live);
    assert_eq!(replayed["truncated"], Value::Null);
    assert_eq!(replayed["recording"]["matches_recorded_report"], true);
    assert!(stderr(&out).contains("the verdicts are those the run recorded"));
}

#[test]
fn a_replayed_run_draws_its_three_figures() {
    let (path, _) = recorded_ward();
    let dir = scratch("ward-figures");
    replay_renders(path, &dir, "ward");
}

#[test]
fn a_recording_cut_at_60_percent_replays_and_says_where_it_was_cut() {
    let (path, live) = recorded_ward();
    let bytes = std::fs::read(path).unwrap();
    let cut_len = bytes.len() * 6 / 10;
    let cut = scratch("ward-cut.mcap");
    std::fs::write(&cut, &bytes[..cut_len]).unwrap();
    let out = replay(&cut);
    let says = stderr(&out);
    assert!(!says.contains("panicked"), "{says}");
    let report = json_of(&out);
    let at_byte = report["truncated"]["at_byte"].as_u64().unwrap();
    assert_eq!(report["truncated"]["file_len"], cut_len as u64);
    assert!(at_byte <= cut_len as u64 && at_byte > 0);
    assert!(
        says.contains(&format!("truncated at byte {at_byte} of {cut_len}")),
        "{says}"
    );
    let scans = report["scenarios"][0]["scans"].as_u64().unwrap();
    let all = live["scenarios"][0]["scans"].as_u64().unwrap();
    assert!(scans > 0 && scans < all, "{scans} of {all} scans");
    assert_eq!(report["recording"]["matches_recorded_report"], Value::Null);
    // It says how much of the run the verdicts cover.
    let (to, of) = (
        report["recording"]["replayed_to_s"].as_f64().unwrap(),
        report["recording"]["path_duration_s"].as_f64().unwrap(),
    );
    assert!(to > 0.0 && to < of, "replayed to {to} s of {of} s");
    assert!(
        says.contains(&format!(
            "the replay ends {to:.1} s into the run's {of:.1} s path"
        )),
        "{says}"
    );
}

#[test]
fn what_is_not_a_recording_is_refused_with_exit_code_1() {
    let text = scratch("notes.mcap");
    std::fs::write(&text, "these are notes, not a recording\n").unwrap();
    let out = replay(&text);
    assert_eq!(out.status.code(), Some(1));
    let says = stderr(&out);
    assert!(says.contains("is not an MCAP file"), "{says}");
    assert!(says.contains("notes.mcap"), "{says}");
    assert!(!says.contains("panicked"), "{says}");

    // The start of a recording, before its first scan: MCAP, but no scans.
    let (path, _) = recorded_ward();
    let bytes = std::fs::read(path).unwrap();
    let head = scratch("ward-head.mcap");
    std::fs::write(&head, &bytes[..200.min(bytes.len())]).unwrap();
    let out = replay(&head);
    assert_eq!(out.status.code(), Some(1));
    let says = stderr(&out);
    assert!(says.contains("holds no LMS 200 scans"), "{says}");
    assert!(!says.contains("panicked"), "{says}");
}

#[test]
fn several_scenarios_record_one_file_each_and_inputs_are_never_overwritten() {
    let dir = scratch("runs");
    let out = cowcatcher()
        .args(["run", WARD, HALLWAY, "--quiet", "--record"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("created the folder"),
        "{}",
        stderr(&out)
    );
    for name in ["record_ward", "record_hallway"] {
        let file = dir.join(format!("{name}.mcap"));
        let replay = Replay::open(&file).unwrap();
        assert!(replay.has_truth());
        assert!(replay.info().scenario.as_ref().unwrap().path.contains(name));
    }

    let before = std::fs::read(HALLWAY).unwrap();
    let out = cowcatcher()
        .args(["run", HALLWAY, "--record", HALLWAY])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("it is the input"), "{}", stderr(&out));
    assert_eq!(std::fs::read(HALLWAY).unwrap(), before);

    let precious = scratch("precious.txt");
    std::fs::write(&precious, "keep me").unwrap();
    let out = cowcatcher()
        .args(["run", HALLWAY, "--record"])
        .arg(&precious)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("not an MCAP recording"),
        "{}",
        stderr(&out)
    );
    assert_eq!(std::fs::read_to_string(&precious).unwrap(), "keep me");
}

/// Kills the child if the test fails before it ends.
struct Running(Child);

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Reads the child's standard error line by line on a thread.
fn lines_of(child: &mut Child) -> mpsc::Receiver<String> {
    let (tx, rx) = mpsc::channel();
    let stderr = child.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    rx
}

fn foxglove_client(port: u16) -> WebSocket<TcpStream> {
    let stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    // A guard against a server that never answers, not a measurement.
    stream
        .set_read_timeout(Some(Duration::from_secs(60)))
        .unwrap();
    let mut request = format!("ws://127.0.0.1:{port}")
        .into_client_request()
        .unwrap();
    request
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    tungstenite::client(request, stream).unwrap().0
}

#[test]
fn live_serves_the_run_to_a_foxglove_client_and_ends_when_it_leaves() {
    let mut child = cowcatcher()
        .args([
            "run",
            HALLWAY,
            "--live",
            "--live-port",
            "0",
            "--live-speed",
            "0",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let lines = lines_of(&mut child);
    let mut running = Running(child);
    let url_line = lines
        .iter()
        .find(|l| l.contains("ws://127.0.0.1:"))
        .expect("the program names its URL");
    let port: u16 = url_line
        .split("ws://127.0.0.1:")
        .nth(1)
        .and_then(|rest| rest.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("{url_line}"));

    let mut client = foxglove_client(port);
    let mut channels = std::collections::BTreeMap::new();
    while channels.len() < 5 {
        if let Message::Text(text) = client.read().unwrap() {
            let m: Value = serde_json::from_str(&text).unwrap();
            for c in m["channels"].as_array().into_iter().flatten() {
                let topic = c["topic"].as_str().unwrap().to_string();
                channels.insert(topic, (c["id"].clone(), c["schemaName"].clone()));
            }
        }
    }
    let names: Vec<(&str, &str)> = channels
        .iter()
        .map(|(t, (_, s))| (t.as_str(), s.as_str().unwrap()))
        .collect();
    assert_eq!(
        names,
        [
            ("/map", "foxglove.Grid"),
            ("/points", "foxglove.PointCloud"),
            ("/scan", "foxglove.LaserScan"),
            ("/tf", "foxglove.FrameTransforms"),
            ("/world", "foxglove.SceneUpdate"),
        ]
    );
    let subscribe = json!({
        "op": "subscribe",
        "subscriptions": [{ "id": 3, "channelId": channels["/scan"].0 }],
    });
    client
        .send(Message::Text(subscribe.to_string().into()))
        .unwrap();
    // Scans arrive once the run starts: 0x01, subscription 3, time, payload.
    let data = loop {
        if let Message::Binary(data) = client.read().unwrap()
            && data[0] == 0x01
        {
            break data;
        }
    };
    assert_eq!(u32::from_le_bytes(data[1..5].try_into().unwrap()), 3);
    client.close(None).unwrap();
    drop(client);

    // A guard against a program that never ends, not a measurement.
    let give_up = std::time::Instant::now() + Duration::from_secs(600);
    let status = loop {
        match running.0.try_wait().unwrap() {
            Some(status) => break status,
            None if std::time::Instant::now() > give_up => {
                panic!("the program did not end after its client left")
            }
            None => std::thread::sleep(Duration::from_millis(50)),
        }
    };
    let said: Vec<String> = lines.iter().collect();
    assert!(status.success(), "{said:?}");
    let mut table = String::new();
    std::io::Read::read_to_string(&mut running.0.stdout.take().unwrap(), &mut table).unwrap();
    assert!(table.contains("verdict: PASS"), "{table}");
}

/// A virtual LMS 200 at 500 kBd serving the synthetic room.
fn device() -> lms200_serial::RunningDevice {
    let options = VirtualOptions {
        settings: DeviceSettings {
            baud: Baud::B500000,
            ..DeviceSettings::default()
        },
        ..VirtualOptions::default()
    };
    spawn(
        RoomSource::new(11, Variant::FOV180_RES05, Units::Mm),
        options,
    )
    .unwrap()
}

#[test]
fn a_device_recording_keeps_the_scans_it_printed_and_the_raw_telegrams() {
    let device = device();
    let path = scratch("device.mcap");
    let out = cowcatcher()
        .args([
            "lms200", "dump", "--baud", "500000", "--scans", "4", "--jsonl", "--port",
        ])
        .arg(device.path())
        .arg("--record")
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let printed: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(printed.len(), 4);

    let mut recorded = Replay::open(&path).unwrap();
    assert!(!recorded.has_truth());
    assert_eq!(recorded.info().source.as_deref(), Some("lms200"));
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    for p in &printed {
        assert!(recorded.next_scan(&mut scan).unwrap());
        assert_eq!(json!(scan.index), p["index"]);
        let ranges: Vec<Value> = scan
            .beams
            .iter()
            .map(|b| json!(b.reading.range_m()))
            .collect();
        assert_eq!(Value::from(ranges), p["ranges_m"]);
    }
    assert!(!recorded.next_scan(&mut scan).unwrap());

    let mut raw = RawReplay::open(&path).unwrap();
    let mut measured = 0;
    while let Some(t) = raw.next_telegram().unwrap() {
        let telegram = Telegram::parse(&t.bytes).expect("a whole telegram, CRC good");
        measured += usize::from(telegram.code() == 0xB0);
    }
    assert!(measured >= 4, "{measured} measured-value telegrams");

    let out = replay(&path);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = json_of(&out);
    assert_eq!(summary["scans"], 4);
    assert_eq!(summary["recording"]["judged"], false);
    assert!(summary["map"]["known_cells"].as_u64().unwrap() > 0);

    // Without truth the map still gets its figures.
    let dir = scratch("device-figures");
    replay_renders(&path, &dir, "device");

    exports_a_map_server_map_that_holds_the_census(&path);
}

/// `replay --export-grid OUT.yaml --window-m 8` of a recording without
/// truth: map_server's YAML keys, and a PGM whose pixels count the known
/// and lethal cells the JSON report counts (black lethal, white free, grey
/// unknown), cropped to the known extent.
fn exports_a_map_server_map_that_holds_the_census(recording: &Path) {
    let yaml_path = scratch("device-map.yaml");
    let out = cowcatcher()
        .args(["replay", "--json", "-", "--window-m", "8", "--export-grid"])
        .arg(&yaml_path)
        .arg(recording)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = json_of(&out);
    let map = &summary["map"];
    let yaml = std::fs::read_to_string(&yaml_path).unwrap();
    let value = |key: &str| -> String {
        let line = yaml.lines().find(|l| l.starts_with(&format!("{key}: ")));
        line.unwrap_or_else(|| panic!("no {key} in\n{yaml}"))[key.len() + 2..].to_string()
    };
    assert_eq!(value("image"), "device-map.pgm");
    assert_eq!(value("negate"), "0");
    assert_eq!(value("occupied_thresh"), "0.65");
    assert_eq!(value("free_thresh"), "0.196");
    let resolution: f64 = value("resolution").parse().unwrap();
    assert_eq!(resolution, map["resolution_m"].as_f64().unwrap());
    let extent = &map["extent"];
    let origin = format!(
        "[{:?}, {:?}, 0.0]",
        extent["min_x_m"].as_f64().unwrap(),
        extent["min_y_m"].as_f64().unwrap()
    );
    assert_eq!(value("origin"), origin);

    let pgm = std::fs::read(yaml_path.with_extension("pgm")).unwrap();
    let header: Vec<&[u8]> = pgm.splitn(5, |&b| b == b'\n').collect();
    assert_eq!(header[0], b"P5");
    assert!(header[1].starts_with(b"#"));
    let size = String::from_utf8_lossy(header[2]);
    let (width, height) = size.split_once(' ').unwrap();
    let (width, height): (f64, f64) = (width.parse().unwrap(), height.parse().unwrap());
    assert_eq!(header[3], b"255");
    let pixels = header[4];
    assert_eq!(pixels.len() as f64, width * height);
    // The extent's sides are whole cells.
    let cells = |lo: &str, hi: &str| {
        ((extent[hi].as_f64().unwrap() - extent[lo].as_f64().unwrap()) / resolution).round()
    };
    assert_eq!(
        (width, height),
        (cells("min_x_m", "max_x_m"), cells("min_y_m", "max_y_m"))
    );
    let count = |p: u8| pixels.iter().filter(|&&q| q == p).count() as u64;
    assert_eq!(count(0), map["lethal_cells"].as_u64().unwrap());
    assert_eq!(count(0) + count(254), map["known_cells"].as_u64().unwrap());
    assert_eq!(count(0) + count(254) + count(205), pixels.len() as u64);

    // The image's own path is refused: the YAML would overwrite it.
    let out = cowcatcher()
        .args(["replay", "--export-grid", "map.pgm"])
        .arg(recording)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("give the YAML's path"),
        "{}",
        stderr(&out)
    );
}

/// `replay --render DIR` of a recording writes its three figures as
/// `DIR/<stem>-top.png`, `-3d.png` and `-scan.png`: pictures of the
/// default size. Without a wgpu adapter outside CI it says so and checks
/// nothing more.
fn replay_renders(recording: &Path, dir: &Path, stem: &str) {
    let out = cowcatcher()
        .args(["replay", "--quiet", "--render"])
        .arg(dir)
        .arg(recording)
        .output()
        .unwrap();
    let says = stderr(&out);
    if !out.status.success() && says.contains("no wgpu adapter") {
        assert!(std::env::var_os("CI").is_none(), "CI is set: {says}");
        eprintln!("SKIPPED the replay figures: no wgpu adapter ({says})");
        return;
    }
    assert!(out.status.success(), "{says}");
    for view in ["top", "3d", "scan"] {
        let png = dir.join(format!("{stem}-{view}.png"));
        let image = raster::read_png(&png).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(image.dimensions(), (1600, 900), "{view}");
        assert!(is_a_picture(&image), "{view} is one colour");
    }
}

/// Several colours, none filling more than 80 % of the frame.
fn is_a_picture(image: &raster::RgbaImage) -> bool {
    let mut counts = std::collections::HashMap::new();
    for p in image.pixels() {
        *counts.entry(p.0).or_insert(0usize) += 1;
    }
    let most = counts.values().copied().max().unwrap_or(0);
    counts.len() >= 4 && most * 10 < image.pixels().len() * 8
}

#[test]
fn lms200_record_writes_the_scans_without_printing_them() {
    let device = device();
    let path = scratch("device-record.mcap");
    let out = cowcatcher()
        .args([
            "lms200", "record", "--baud", "500000", "--scans", "3", "--port",
        ])
        .arg(device.path())
        .arg("--record")
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    assert!(
        stderr(&out).contains("recorded 3 scans"),
        "{}",
        stderr(&out)
    );
    let replay = Replay::open(&path).unwrap();
    assert_eq!(replay.counts().scans, 3);
    assert!(replay.counts().raw_telegrams >= 3);

    let out = cowcatcher()
        .args([
            "lms200", "record", "--baud", "500000", "--scans", "3", "--port",
        ])
        .arg(device.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("--record OUT.mcap"),
        "{}",
        stderr(&out)
    );
}
