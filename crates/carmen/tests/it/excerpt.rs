//! The real Radish excerpt (ACES building), checked against what its README
//! and its own text say.

use std::f64::consts::PI;

use carmen::{CARMEN_UNITS, CarmenError, CarmenLog};
use scan::{Reading, ScanSource, Variant};

use crate::common::{close, excerpt_bytes, excerpt_path, excerpt_text, read_all};

/// The FLASER lines of the excerpt, split into fields, by plain string work.
fn flaser_lines() -> Vec<Vec<String>> {
    excerpt_text()
        .lines()
        .filter(|l| l.starts_with("FLASER "))
        .map(|l| l.split(' ').map(str::to_string).collect())
        .collect()
}

#[test]
fn the_excerpt_gives_300_scans_of_180_beams() {
    let mut log = CarmenLog::open(excerpt_path()).unwrap();
    assert_eq!(log.format(), (Variant::FOV180_RES1, CARMEN_UNITS));
    let (scans, error) = read_all(&mut log);
    assert!(error.is_none(), "{error:?}");
    assert_eq!(scans.len(), 300);
    for (i, scan) in scans.iter().enumerate() {
        assert_eq!(scan.index, i as u64);
        assert_eq!(scan.beams.len(), 180);
        assert_eq!(scan.variant, Variant::FOV180_RES1);
        assert!(scan.truth.is_empty());
    }
}

#[test]
fn scans_take_the_flaser_times_and_poses() {
    let lines = flaser_lines();
    let mut log = CarmenLog::open(excerpt_path()).unwrap();
    let (scans, _) = read_all(&mut log);
    assert_eq!(scans.len(), lines.len());
    for (scan, fields) in scans.iter().zip(&lines) {
        let n = fields.len();
        let t: f64 = fields[n - 3].parse().unwrap();
        let x: f64 = fields[n - 9].parse().unwrap();
        let y: f64 = fields[n - 8].parse().unwrap();
        let yaw: f64 = fields[n - 7].parse().unwrap();
        assert_eq!(scan.t_s, t);
        assert!(scan.beams.iter().all(|b| b.t_s == t));
        let pose = scan.motion.start.pose;
        assert_eq!((pose.x, pose.y, pose.yaw), (x, y, yaw));
        assert!(pose.is_finite() && scan.motion.end.pose.is_finite());
        assert_eq!(scan.motion.start, scan.motion.end);
    }
    // The README's first and last times.
    assert!(close(scans[0].t_s, 21.0199, 1e-9));
    assert!(close(scans[299].t_s, 962.73, 0.01));
}

#[test]
fn the_first_beam_points_right_and_reads_the_first_range() {
    let first = &flaser_lines()[0];
    assert_eq!(first[..3], ["FLASER", "180", "6.66"]);
    let mut log = CarmenLog::open(excerpt_path()).unwrap();
    let (scans, _) = read_all(&mut log);
    let beams = &scans[0].beams;
    assert_eq!(beams[0].angle_rad, 0.0);
    assert_eq!(beams[0].reading, Reading::Range(6.66));
    assert!(close(beams[90].angle_rad, PI / 2.0, 1e-12));
    assert!(close(beams[179].angle_rad, 179f64.to_radians(), 1e-12));
    assert!(beams.windows(2).all(|w| w[0].angle_rad < w[1].angle_rad));
}

#[test]
fn clipped_ranges_are_no_echo_and_the_rest_span_the_readme_range() {
    let mut log = CarmenLog::open(excerpt_path()).unwrap();
    let (scans, _) = read_all(&mut log);
    let readings: Vec<Reading> = scans
        .iter()
        .flat_map(|s| s.beams.iter().map(|b| b.reading))
        .collect();
    assert_eq!(readings.len(), 54_000);
    let no_echo = readings.iter().filter(|r| **r == Reading::NoEcho).count();
    assert_eq!(no_echo, 439);
    let ranges: Vec<f64> = readings.iter().filter_map(|r| r.range_m()).collect();
    assert_eq!(ranges.len(), 54_000 - 439);
    let min = ranges.iter().copied().fold(f64::INFINITY, f64::min);
    let max = ranges.iter().copied().fold(0.0, f64::max);
    assert_eq!(min, 0.32);
    assert_eq!(max, 49.91);
}

#[test]
fn untimed_odometry_is_not_taken_for_time_zero() {
    let mut log = CarmenLog::open(excerpt_path()).unwrap();
    let (scans, _) = read_all(&mut log);
    assert!(scans.iter().all(|s| s.t_s > 21.0));
    assert!(scans.windows(2).all(|w| w[0].t_s < w[1].t_s));
    assert_eq!(log.time_steps_back(), 0);
}

#[test]
fn every_line_is_counted_and_the_params_kept() {
    let mut log = CarmenLog::open(excerpt_path()).unwrap();
    read_all(&mut log);
    assert_eq!(log.name(), excerpt_path().display().to_string());
    assert_eq!(log.count_of("FLASER"), 300);
    assert_eq!(log.count_of("ODOM"), 5141);
    assert_eq!(log.count_of("PARAM"), 4);
    assert_eq!(log.count_of("#"), 2);
    assert_eq!(log.skipped_unknown().get("NEFF"), Some(&300));
    assert_eq!(log.skipped_unknown_total(), 300);
    assert_eq!(log.lines_read(), 5747);
    assert_eq!(log.front_laser_offset_m(), Some(0.0));
    assert_eq!(log.rear_laser_offset_m(), Some(0.0));
    assert_eq!(
        log.params()
            .get("simulator_num_readings")
            .map(String::as_str),
        Some("180")
    );
}

#[test]
fn the_text_reads_as_the_gzip_does() {
    let text = excerpt_text();
    let mut plain = CarmenLog::from_reader("aces.log", std::io::Cursor::new(text)).unwrap();
    let mut gz =
        CarmenLog::from_reader("aces.log.gz", std::io::Cursor::new(excerpt_bytes())).unwrap();
    assert_eq!(read_all(&mut plain).0, read_all(&mut gz).0);
}

#[test]
fn a_truncated_gzip_delivers_its_scans_then_names_the_offset() {
    let whole = excerpt_bytes();
    let cut = whole[..whole.len() * 6 / 10].to_vec();
    let mut full = CarmenLog::from_reader("whole.log.gz", std::io::Cursor::new(whole)).unwrap();
    let expected = read_all(&mut full).0;
    let mut log = CarmenLog::from_reader("cut.log.gz", std::io::Cursor::new(cut)).unwrap();
    let (scans, error) = read_all(&mut log);
    assert!(scans.len() > 50 && scans.len() < 300, "{}", scans.len());
    assert_eq!(scans[..], expected[..scans.len()]);
    let error = error.expect("a cut stream is an error");
    let CarmenError::Read { offset, line, .. } = &error else {
        panic!("not a read error: {error}");
    };
    let text_len = excerpt_text().len() as u64;
    assert!(*offset > 0 && *offset < text_len, "{offset}");
    assert!(*line > 1);
    let message = error.to_string();
    assert!(message.starts_with("cut.log.gz:"), "{message}");
    assert!(message.contains(&format!("byte {offset}")), "{message}");
    // The stream is over after the error.
    let mut scan = scans[0].clone();
    assert!(!log.next_scan(&mut scan).unwrap());
}
