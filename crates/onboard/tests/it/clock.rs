//! Clock alignment: scans on the driver's clock, odometry on the wall
//! clock with a known latency; every beam's pose must be where the robot
//! truly was at the beam's time.

use std::convert::Infallible;
use std::io::Write;

use odom::{FeedSpec, OdomFeed, OdomSample, TrackOptions};
use onboard::{Ending, Limits, Next, Session};
use scan::{Beam, Pose2, Reading, Scan, ScanSource, Units, Variant};

/// The robot drives along x at this speed, from x = 0 at wall time T0.
const SPEED_MPS: f64 = 0.8;
const T0: f64 = 1_734_451_200.0;
/// The driver opened its port 0.3 s after T0: its clock's 0.
const EPOCH: f64 = T0 + 0.3;
/// The robot stamps each pose this late.
const LATENCY_S: f64 = 0.12;

fn true_x(wall: f64) -> f64 {
    (wall - T0) * SPEED_MPS
}

/// A device whose scan k starts at k scan durations on the driver's clock.
struct Clocked {
    next: u64,
}

impl ScanSource for Clocked {
    type Error = Infallible;
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Infallible> {
        let variant = Variant::FOV180_RES1;
        let t0 = self.next as f64 * variant.scan_duration_s();
        scan.reset(self.next, variant, Units::Mm, t0);
        for i in 0..variant.values() {
            scan.beams.push(Beam {
                angle_rad: variant.angle_rad(i),
                t_s: t0 + variant.beam_time_offset_s(i),
                reading: Reading::Range(2.0),
            });
        }
        self.next += 1;
        Ok(true)
    }
    fn format(&self) -> (Variant, Units) {
        (Variant::FOV180_RES1, Units::Mm)
    }
}

/// Odometry at 20 Hz for `seconds`, each pose stamped LATENCY_S late,
/// written to a file the feed follows.
fn odometry_file(name: &str, seconds: f64) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("onboard-{name}-{}.jsonl", std::process::id()));
    let mut file = std::fs::File::create(&path).unwrap();
    let mut k = 0;
    loop {
        let measured = T0 + f64::from(k) * 0.05;
        if measured > T0 + seconds {
            break;
        }
        let sample = OdomSample::new(measured + LATENCY_S, Pose2::new(true_x(measured), 0.0, 0.0));
        writeln!(file, "{}", sample.to_line()).unwrap();
        k += 1;
    }
    path
}

fn session(path: &std::path::Path, latency_s: f64, scans: u64) -> Session<Clocked> {
    let feed = OdomFeed::open(&FeedSpec::File(path.to_path_buf())).unwrap();
    let options = TrackOptions {
        latency_s,
        ..TrackOptions::default()
    };
    Session::new(Clocked { next: 0 }, EPOCH, feed, options).with_limits(Limits {
        scans: Some(scans),
        ..Limits::default()
    })
}

#[test]
fn poses_meet_the_scans_on_the_wall_clock_with_the_latency_taken_off() {
    let path = odometry_file("aligned", 3.0);
    let mut session = session(&path, LATENCY_S, 60);
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
    let mut mapped = 0;
    loop {
        match session.next(&mut scan) {
            Next::Scan => {
                mapped += 1;
                for end in [scan.motion.start, scan.motion.end] {
                    let truth = true_x(EPOCH + end.t_s);
                    assert!(
                        (end.pose.x - truth).abs() < 1e-6,
                        "{} vs {truth}",
                        end.pose.x
                    );
                }
            }
            Next::Paused(pause, _) => panic!("paused: {pause} {:?}", session.snapshot().feed),
            Next::Ended(ending) => {
                assert_eq!(ending, Ending::Limit);
                break;
            }
        }
    }
    assert_eq!(mapped, 60);
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn without_the_latency_the_poses_are_late_by_it() {
    let path = odometry_file("unaligned", 3.0);
    let mut session = session(&path, 0.0, 10);
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
    assert_eq!(session.next(&mut scan), Next::Scan);
    let error = true_x(EPOCH + scan.motion.start.t_s) - scan.motion.start.pose.x;
    assert!((error - LATENCY_S * SPEED_MPS).abs() < 1e-6, "{error}");
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn scans_past_the_odometry_pause_mapping_instead_of_guessing() {
    // Odometry for only 0.5 s: later scans cannot be posed.
    let path = odometry_file("short", 0.5);
    let mut session = session(&path, LATENCY_S, 40);
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
    let (mut mapped, mut paused, mut messages) = (0, 0, 0);
    while let n = session.next(&mut scan)
        && !matches!(n, Next::Ended(_))
    {
        match n {
            Next::Scan => mapped += 1,
            Next::Paused(_, message) => {
                paused += 1;
                messages += usize::from(message.is_some());
            }
            Next::Ended(_) => unreachable!(),
        }
    }
    // The driver's clock starts 0.3 s into the odometry: 0.2 s of scans
    // (15 at 13.32 ms) can be posed.
    assert!((13..=15).contains(&mapped), "{mapped}");
    assert_eq!(mapped + paused, 40);
    assert_eq!(messages, 1);
    assert_eq!(session.stats().pauses, 1);
    std::fs::remove_file(&path).unwrap();
}
