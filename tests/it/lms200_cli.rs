//! `cowcatcher lms200 serve | status | dump` end to end: a virtual LMS 200
//! served by the program, read by the program, checked against the room
//! it serves (computed here from the same seed).

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use lms200::MeasuringMode;
use lms200_serial::RoomSource;
use scan::{Reading, Scan, Units, Variant};

const BIN: &str = env!("CARGO_BIN_EXE_cowcatcher");
const SEED: u64 = 3;

/// A `cowcatcher lms200 serve` running as its own process, with a link to
/// its terminal.
pub struct Served {
    child: Child,
    link: PathBuf,
}

impl Served {
    /// Serves the synthetic room of [`SEED`], with `extra` arguments.
    pub fn start(name: &str, extra: &[&str]) -> Served {
        let seed = SEED.to_string();
        Served::spawn(name, &[&["--room", "--seed", &seed], extra].concat())
    }

    /// Serves with `args` after `lms200 serve --link LINK`.
    pub fn spawn(name: &str, args: &[&str]) -> Served {
        let dir =
            std::env::temp_dir().join(format!("cowcatcher-lms200-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let link = dir.join("lms");
        let mut child = Command::new(BIN)
            .args(["lms200", "serve", "--link"])
            .arg(&link)
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let path = PathBuf::from(line.trim());
        assert!(path.exists(), "serve printed {line:?}");
        assert_eq!(std::fs::read_link(&link).unwrap(), path);
        Served { child, link }
    }

    /// The terminal's link, for `--port`.
    pub fn port(&self) -> &str {
        self.link.to_str().unwrap()
    }

    /// Sends the server a signal (`-STOP`, `-KILL`, ...).
    pub fn signal(&self, signal: &str) {
        let pid = self.child.id().to_string();
        Command::new("kill").args([signal, &pid]).status().unwrap();
    }

    /// Interrupts the server as Ctrl-C would and waits for it.
    pub fn interrupt(mut self) -> std::process::ExitStatus {
        let pid = self.child.id().to_string();
        Command::new("kill").args(["-INT", &pid]).status().unwrap();
        let until = Instant::now() + Duration::from_secs(20);
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                return status;
            }
            assert!(Instant::now() < until, "serve did not stop on SIGINT");
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

fn run(args: &[&str]) -> String {
    let out = Command::new(BIN).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The room's scan `index` quantised as the device sends it.
fn room_ranges(index: u64, variant: Variant, units: Units) -> Vec<Option<f64>> {
    let mut scan = Scan::with_variant(variant, units);
    RoomSource::new(SEED, variant, units).scan(index, variant, units, 0.0, &mut scan);
    scan.beams
        .iter()
        .map(|b| match b.reading {
            Reading::Range(r) => MeasuringMode::DEFAULT
                .code_of(units, r)
                .map(|c| f64::from(c) / units.steps_per_m()),
            _ => None,
        })
        .collect()
}

#[test]
fn status_then_dump_as_jsonl_then_interrupt() {
    let served = Served::start("jsonl", &["--baud", "38400"]);
    let status = run(&["lms200", "status", "--port", served.port()]);
    for expected in [
        "type:             LMS200;30106",
        "software version: V02.10",
        "variant:          180/0.5",
        "units:            mm",
        "rate:             38400 Bd",
        "operating mode:   on request (0x25)",
        "errors:           none",
    ] {
        assert!(
            status.contains(expected),
            "{expected:?} missing from\n{status}"
        );
    }
    let dump = run(&[
        "lms200",
        "dump",
        "--port",
        served.port(),
        "--session-baud",
        "500000",
        "--variant",
        "100/1",
        "--units",
        "cm",
        "--scans",
        "3",
        "--jsonl",
    ]);
    let lines: Vec<serde_json::Value> = dump
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    let v = Variant::FOV100_RES1;
    let mut last_index = None;
    for line in &lines {
        let angles: Vec<f64> = serde_json::from_value(line["angles_deg"].clone()).unwrap();
        let ranges: Vec<Option<f64>> = serde_json::from_value(line["ranges_m"].clone()).unwrap();
        let status: Vec<String> = serde_json::from_value(line["status"].clone()).unwrap();
        let times: Vec<f64> = serde_json::from_value(line["t_s"].clone()).unwrap();
        assert_eq!(angles.len(), 101);
        assert_eq!(angles[0], 40.0);
        assert_eq!(angles[100], 140.0);
        assert!(angles.windows(2).all(|w| w[1] > w[0]));
        for (i, t) in times.iter().enumerate() {
            assert!(
                (t - times[0] - v.beam_time_offset_s(i) + v.beam_time_offset_s(0)).abs() < 2e-6
            );
        }
        for (r, s) in ranges.iter().zip(&status) {
            assert_eq!(r.is_some(), s == "ok", "{r:?} {s}");
        }
        // Through the doorway the far wall, 12 m: a range in cm (unless
        // the room made this beam one of its rare invalid ones).
        if let Some(ahead) = ranges[50] {
            assert!((ahead - 12.0).abs() < 0.01, "{ahead}");
        }
        let index = line["index"].as_u64().unwrap();
        let room = (0..5000)
            .find(|&k| room_ranges(k, v, Units::Cm) == ranges)
            .expect("every dumped scan is one of the room's");
        if let Some(last) = last_index {
            assert!(room > last && index > 0);
        }
        last_index = Some(room);
    }
    let link = served.link.clone();
    assert!(served.interrupt().success());
    assert!(
        std::fs::symlink_metadata(&link).is_err(),
        "the link was removed"
    );
}

#[test]
fn dump_prints_a_summary_per_scan() {
    let served = Served::start("summary", &["--baud", "500000", "--variant", "180/1"]);
    let out = run(&[
        "lms200",
        "dump",
        "--port",
        served.port(),
        "--baud",
        "500000",
        "--scans",
        "2",
    ]);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2);
    for line in lines {
        assert!(line.starts_with("scan "), "{line}");
        assert!(line.contains("180/1 mm  181 beams:"), "{line}");
        // Through the doorway in mm: no echo (or one of the room's rare
        // invalid beams).
        assert!(
            line.contains("ahead no_echo") || line.contains("ahead invalid"),
            "the doorway: {line}"
        );
    }
}

#[test]
fn dump_streams_a_subrange_and_means() {
    let served = Served::start("subrange", &["--baud", "500000", "--variant", "180/1"]);
    let v = Variant::FOV180_RES1;
    let jsonl = |extra: &[&str]| -> Vec<serde_json::Value> {
        let args = [
            &[
                "lms200",
                "dump",
                "--port",
                served.port(),
                "--baud",
                "500000",
                "--scans",
                "3",
                "--jsonl",
            ],
            extra,
        ]
        .concat();
        run(&args)
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect()
    };
    // Values 10 to 20 (1-based) are the beams at 9° to 19°.
    for line in jsonl(&["--subrange", "10:20"]) {
        let angles: Vec<f64> = serde_json::from_value(line["angles_deg"].clone()).unwrap();
        let expected: Vec<f64> = (9..20).map(|i| v.angle_deg(i)).collect();
        assert_eq!(angles, expected);
        // Each value is the room's value of that beam in some scan.
        let ranges: Vec<Option<f64>> = serde_json::from_value(line["ranges_m"].clone()).unwrap();
        assert!(
            (0..5000).any(|k| room_ranges(k, v, Units::Mm)[9..20] == ranges[..]),
            "{ranges:?}"
        );
    }
    // Means over 4 scans: one scan every 4, numbered 4 apart, all 181 values.
    let means = jsonl(&["--mean", "4"]);
    let indices: Vec<u64> = means.iter().map(|l| l["index"].as_u64().unwrap()).collect();
    assert!(indices.windows(2).all(|w| w[1] - w[0] == 4), "{indices:?}");
    assert!(
        means
            .iter()
            .all(|l| l["angles_deg"].as_array().unwrap().len() == 181)
    );
    // Both: means of a subrange.
    for line in jsonl(&["--mean", "3", "--subrange", "1:5"]) {
        assert_eq!(
            line["angles_deg"],
            serde_json::json!([0.0, 1.0, 2.0, 3.0, 4.0])
        );
    }
    // A bad request says why.
    let bad = Command::new(BIN)
        .args([
            "lms200",
            "dump",
            "--port",
            served.port(),
            "--scans",
            "1",
            "--subrange",
            "5:2",
        ])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("must not come before"));
    assert!(served.interrupt().success());
}

#[test]
fn serve_finds_its_default_scenario_from_any_folder() {
    let elsewhere = std::env::temp_dir();
    let mut child = Command::new(BIN)
        .args(["lms200", "serve"])
        .current_dir(&elsewhere)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let _ = child.kill();
    let _ = child.wait();
    assert!(
        line.starts_with("serving the simulated scans of")
            && line.trim_end().ends_with("scenarios/nist_hallway.toml"),
        "{line}"
    );
}
