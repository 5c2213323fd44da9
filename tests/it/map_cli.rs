//! `cowcatcher map` end to end through a pseudo-terminal: a virtual LMS 200
//! served by the program, odometry from the virtual robot or from plain
//! sockets written here, and the faults a robot meets (a pulled feed, a
//! closed line, a device gone silent).

use std::io::Write;
use std::net::{TcpListener, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use serde_json::Value;

use super::lms200_cli::Served;
use crate::common::{json_of, stderr};

const BIN: &str = env!("CARGO_BIN_EXE_cowcatcher");
const SHORT_HALLWAY: &str = "tests/data/short_hallway.toml";

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cowcatcher-map-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn free_tcp_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn wall_now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_secs_f64()
}

/// Runs `cowcatcher map` on a device at 500 kBd (no probing) with `args`.
fn map(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(["map", "--baud", "500000"])
        .args(args)
        .output()
        .unwrap()
}

/// Maps `scans` scans of `served` posed by `odom`; the session's summary.
fn map_scans(served: &Served, odom: &str, scans: u64) -> Value {
    let scans = scans.to_string();
    let out = map(&[
        "--port",
        served.port(),
        "--odom",
        odom,
        "--scans",
        &scans,
        "--json",
        "-",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    json_of(&out)
}

/// One good odometry line at wall time `t`: a robot creeping along x.
fn good_line(t: f64, start: f64) -> String {
    format!(
        r#"{{"t_s": {t:.6}, "x_m": {:.6}, "y_m": 0.0, "yaw_deg": 0.0, "v_mps": 0.2}}"#,
        0.2 * (t - start)
    )
}

/// What a sender sent, by kind.
#[derive(Default, Debug)]
struct Sent {
    good: u64,
    malformed: u64,
    out_of_order: u64,
    duplicate: u64,
    non_finite: u64,
}

/// Odometry lines at 50 Hz for `seconds`, or until `stop` is set; with
/// `trouble`, every 10th is followed by a malformed line, every 15th by an
/// out-of-order one, every 20th by a duplicate and every 25th by a NaN.
fn odometry_lines(
    seconds: f64,
    trouble: bool,
    stop: &AtomicBool,
    mut send: impl FnMut(&str),
) -> Sent {
    let start = wall_now();
    let mut sent = Sent::default();
    let mut k = 0u64;
    while wall_now() < start + seconds && !stop.load(Ordering::Relaxed) {
        let t = wall_now();
        send(&good_line(t, start));
        sent.good += 1;
        if trouble {
            if k % 10 == 3 {
                send(r#"{"t_s": oops"#);
                sent.malformed += 1;
            }
            if k % 15 == 7 {
                send(&good_line(t - 1.0, start));
                sent.out_of_order += 1;
            }
            if k % 20 == 11 {
                send(&good_line(t, start));
                sent.duplicate += 1;
            }
            if k % 25 == 13 {
                send(r#"{"t_s": 1.0, "x_m": NaN, "y_m": 0, "yaw_deg": 0}"#);
                sent.non_finite += 1;
            }
        }
        k += 1;
        std::thread::sleep(Duration::from_millis(20));
    }
    sent
}

/// Sends odometry datagrams to `port` on a thread for `seconds`.
fn udp_sender(port: u16, seconds: f64, trouble: bool) -> UdpSender {
    let stop = Arc::new(AtomicBool::new(false));
    let stopped = Arc::clone(&stop);
    let thread = std::thread::spawn(move || {
        let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
        odometry_lines(seconds, trouble, &stopped, |line| {
            let _ = socket.send_to(line.as_bytes(), ("127.0.0.1", port));
        })
    });
    UdpSender { stop, thread }
}

/// A [`udp_sender`] at work.
struct UdpSender {
    stop: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<Sent>,
}

impl UdpSender {
    /// Stops sending (the mapper it fed has ended) and says what was sent.
    fn finish(self) -> Sent {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap()
    }
}

/// The statuses and warning distances of a report's one scenario.
fn verdicts(report: &Value) -> Vec<(String, String, Option<f64>)> {
    report["scenarios"][0]["obstacles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| {
            (
                o["id"].as_str().unwrap().to_string(),
                o["status"].as_str().unwrap().to_string(),
                o["warning_distance_m"].as_f64(),
            )
        })
        .collect()
}

/// The short hallway's virtual robot at 500 kBd, its odometry out to `odom`.
fn serve_short_hallway(name: &str, odom: &str) -> Served {
    Served::spawn(
        name,
        &[
            "--scenario",
            SHORT_HALLWAY,
            "--baud",
            "500000",
            "--odom-out",
            odom,
        ],
    )
}

#[test]
fn judged_through_the_pty_the_live_map_gets_the_simulations_verdicts() {
    let port = free_tcp_port();
    let odom = format!("tcp://127.0.0.1:{port}");
    let served = serve_short_hallway("judged", &odom);
    let recording = dir("judged").join("judged.mcap");
    let out = map(&[
        "--port",
        served.port(),
        "--odom",
        &odom,
        "--judge",
        SHORT_HALLWAY,
        "--json",
        "-",
        "--record",
        recording.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let live = json_of(&out);
    let simulated = Command::new(BIN)
        .args(["run", SHORT_HALLWAY, "--json", "-"])
        .output()
        .unwrap();
    let simulated = json_of(&simulated);
    let (live, simulated) = (verdicts(&live), verdicts(&simulated));
    assert_eq!(live.len(), simulated.len());
    for ((id, status, warning), (sid, sstatus, swarning)) in live.iter().zip(&simulated) {
        assert_eq!((id, status), (sid, sstatus));
        if let (Some(a), Some(b)) = (warning, swarning) {
            assert!((a - b).abs() <= 0.15, "{id}: {a} m live, {b} m simulated");
        } else {
            assert_eq!(warning.is_some(), swarning.is_some(), "{id}");
        }
    }
    assert!(simulated.iter().any(|v| v.1 == "detected"));
    // The recording replays to the same verdicts.
    let replayed = Command::new(BIN)
        .args(["replay", recording.to_str().unwrap(), "--json", "-"])
        .output()
        .unwrap();
    assert!(replayed.status.success(), "{}", stderr(&replayed));
    let replayed = json_of(&replayed);
    let statuses = |v: &[(String, String, Option<f64>)]| -> Vec<String> {
        v.iter().map(|x| x.1.clone()).collect()
    };
    assert_eq!(statuses(&verdicts(&replayed)), statuses(&live));
    served.interrupt();
}

#[test]
fn odometry_over_udp_with_bad_lines_mixed_in_is_counted_and_mapped() {
    let served = Served::start("map-udp", &["--baud", "500000"]);
    let port = free_udp_port();
    let sender = udp_sender(port, 4.0, true);
    let summary = map_scans(&served, &format!("udp://127.0.0.1:{port}"), 60);
    let sent = sender.finish();
    let session = &summary["session"];
    let odometry = &summary["odometry"];
    assert_eq!(session["scans_read"], 60);
    assert!(session["scans_mapped"].as_u64().unwrap() >= 50, "{summary}");
    for (field, sent) in [
        ("malformed", sent.malformed),
        ("out_of_order", sent.out_of_order),
        ("duplicate", sent.duplicate),
        ("non_finite", sent.non_finite),
        ("accepted", sent.good),
    ] {
        let got = odometry[field].as_u64().unwrap();
        assert!(
            got >= 1 && got <= sent,
            "{field}: {got} of {sent} sent: {summary}"
        );
    }
    assert!(summary["map"]["known_cells"].as_u64().unwrap() > 0);
    served.interrupt();
}

/// A plain TCP odometry server: one client gets `seconds` of odometry,
/// then the connection closes (the feed is pulled).
fn pulled_tcp_feed(seconds: f64) -> (u16, std::thread::JoinHandle<()>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let thread = std::thread::spawn(move || {
        let (mut client, _) = listener.accept().unwrap();
        odometry_lines(seconds, false, &AtomicBool::new(false), |line| {
            let _ = client.write_all(format!("{line}\n").as_bytes());
        });
    });
    (port, thread)
}

/// Replays a recording and checks it was finished (not cut short) and
/// holds `at_least` scans.
fn assert_finished_recording(path: &Path, at_least: u64) {
    let out = Command::new(BIN)
        .args(["replay", path.to_str().unwrap(), "--json", "-"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stderr(&out);
    assert!(!text.contains("cut"), "{text}");
    let replay = json_of(&out);
    let scans = replay["scans"].as_u64().unwrap_or(0);
    assert!(scans >= at_least, "{scans} scans: {replay}");
}

/// A session on the virtual device `name` over 2 s of a TCP odometry
/// feed that is then pulled, recorded to `record` with `extra` options.
fn session_on_a_pulled_feed(name: &str, record: &Path, extra: &[&str]) -> Output {
    let served = Served::start(name, &["--baud", "500000"]);
    let (port, feed) = pulled_tcp_feed(2.0);
    let odom = format!("tcp://127.0.0.1:{port}");
    let mut args = vec![
        "--port",
        served.port(),
        "--odom",
        &odom,
        "--record",
        record.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = map(&args);
    feed.join().unwrap();
    served.interrupt();
    out
}

#[test]
fn a_pulled_odometry_feed_ends_the_session_with_a_finished_recording() {
    let recording = dir("pulled").join("pulled.mcap");
    let out = session_on_a_pulled_feed("map-pulled", &recording, &[]);
    assert!(!out.status.success());
    let text = stderr(&out);
    assert!(
        text.contains("error: the odometry feed tcp://") && text.contains("closed"),
        "{text}"
    );
    assert_finished_recording(&recording, 20);
}

#[test]
fn a_session_recorded_as_a_ros2_bag_is_posed_by_the_feed() {
    let (modules, packages) = crate::ros2_out_cli::ROS2_READERS;
    let Some(python) = crate::common::python_with(modules, packages) else {
        return;
    };
    let bag = dir("ros2").join("session");
    let started = wall_now();
    let out = session_on_a_pulled_feed("map-ros2", &bag, &["--profile", "ros2"]);
    assert!(stderr(&out).contains("recorded "), "{}", stderr(&out));
    let read = crate::ros2_out_cli::read_bag(python, &bag);
    let scans = read["topics"]["/scan"]["count"].as_u64().unwrap();
    assert!(scans > 20, "{scans} scans");
    assert_eq!(read["topics"]["/odom"]["count"].as_u64(), Some(scans));
    // Stamped on this host's clock, posed by the feed: 0.2 m/s along x.
    let odom = read["odom"].as_array().unwrap();
    let (first, last) = (&odom[0], &odom[odom.len() - 1]);
    let t = |o: &Value| o["stamp_s"].as_f64().unwrap();
    let x = |o: &Value| o["x"].as_f64().unwrap();
    assert!(
        (t(first) - started).abs() < 10.0,
        "{} against {started}",
        t(first)
    );
    let speed = (x(last) - x(first)) / (t(last) - t(first));
    assert!((speed - 0.2).abs() < 0.02, "{speed} m/s");
}

/// Who gets the signal in a fault case.
#[derive(Clone, Copy)]
enum Target {
    Device,
    Mapper,
}

/// Maps a served room with odometry over UDP, sends `signal` to the device
/// or the mapper after 2 s, and checks that the mapper ends saying `says`
/// (successfully when `succeeds`) with a finished recording.
fn fault_case(case: &str, target: Target, signal: &str, says: &str, succeeds: bool) {
    let served = Served::start(&format!("map-{case}"), &["--baud", "500000"]);
    let port = free_udp_port();
    let sender = udp_sender(port, 8.0, false);
    let recording = dir(case).join(format!("{case}.mcap"));
    let mut child = Command::new(BIN)
        .args(["map", "--baud", "500000", "--port", served.port(), "--odom"])
        .arg(format!("udp://127.0.0.1:{port}"))
        .arg("--record")
        .arg(&recording)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(2000));
    match target {
        Target::Device => served.signal(signal),
        Target::Mapper => {
            let pid = child.id().to_string();
            Command::new("kill").args([signal, &pid]).status().unwrap();
        }
    }
    let until = Instant::now() + Duration::from_secs(15);
    while child.try_wait().unwrap().is_none() {
        assert!(Instant::now() < until, "{case}: map did not end");
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.success(), succeeds, "{case}");
    let text = stderr(&out);
    assert!(text.contains(says), "{case}: {text}");
    sender.finish();
    assert_finished_recording(&recording, 10);
}

#[test]
fn a_closed_serial_line_ends_the_session_with_a_finished_recording() {
    fault_case("closed", Target::Device, "-KILL", "the line is gone", false);
}

#[test]
fn a_device_that_stops_streaming_ends_the_session_with_a_finished_recording() {
    fault_case("silent", Target::Device, "-STOP", "no scan", false);
}

#[test]
fn ctrl_c_ends_the_session_with_a_finished_recording() {
    fault_case("interrupted", Target::Mapper, "-INT", "interrupted", true);
}

#[test]
fn odometry_on_stdin_until_it_closes() {
    let served = Served::start("map-stdin", &["--baud", "500000"]);
    let figures = dir("stdin").join("figures");
    let mut child = Command::new(BIN)
        .args([
            "map",
            "--baud",
            "500000",
            "--port",
            served.port(),
            "--odom",
            "-",
            "--json",
            "-",
        ])
        .arg("--figures")
        .arg(&figures)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let sent = odometry_lines(2.0, false, &AtomicBool::new(false), |line| {
        let _ = writeln!(stdin, "{line}");
    });
    drop(stdin);
    let out = child.wait_with_output().unwrap();
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("the odometry feed stdin closed"),
        "{}",
        stderr(&out)
    );
    let summary = json_of(&out);
    let taken = summary["odometry"]["accepted"].as_u64().unwrap();
    assert!(taken > 0 && taken <= sent.good, "{summary}");
    assert!(
        summary["session"]["scans_mapped"].as_u64().unwrap() > 20,
        "{summary}"
    );
    // The figures of the map as it ended, though the session ended on an error.
    for view in ["top", "3d", "scan"] {
        let png = figures.join(format!("map-{view}.png"));
        let image = raster::read_png(&png).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((image.width(), image.height()), (1600, 900));
    }
    served.interrupt();
}

#[test]
fn the_virtual_robot_publishes_its_odometry_over_udp() {
    let port = free_udp_port();
    let odom = format!("udp://127.0.0.1:{port}");
    let served = serve_short_hallway("robot-udp", &odom);
    let summary = map_scans(&served, &odom, 60);
    assert!(
        summary["session"]["scans_mapped"].as_u64().unwrap() >= 55,
        "{summary}"
    );
    assert_eq!(summary["odometry"]["malformed"], 0);
    // The robot drove (1 m/s down the hallway): the map reaches past the start.
    let extent = summary["map"]["extent_m"].as_array().unwrap();
    assert!(extent[2].as_f64().unwrap() > 3.0, "{summary}");
    served.interrupt();
}
