//! Beam angles and REP 117 readings.

use std::f64::consts::FRAC_PI_2;

use ros2bag::Ros2Bag;
use scan::{Reading, Scan, ScanSource, Units, Variant};

use crate::common::*;

fn odd_ranges() -> Vec<f32> {
    vec![
        1.0,
        f32::INFINITY,
        f32::NAN,
        0.01, // below range_min 0.05
        90.0, // above range_max 80
        f32::NEG_INFINITY,
        80.0, // exactly range_max
        0.05, // exactly range_min
    ]
}

fn expected() -> Vec<Reading> {
    vec![
        Reading::Range(1.0),
        Reading::NoEcho,
        Reading::Invalid,
        Reading::Invalid,
        Reading::NoEcho,
        Reading::Invalid,
        Reading::Range(80.0),
        Reading::Range(f64::from(0.05f32)),
    ]
}

/// The one scan of a bag without poses (the laser is its own fixed frame).
fn one_scan(name: &str, msg: ScanMsg) -> Scan {
    let dir = temp_dir(name);
    let path = write_bare(&dir, "scan.mcap", vec![scan_msg("/scan", &msg)]);
    let options = laser_only_options();
    let mut bag = Ros2Bag::open(&path, &options).unwrap();
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Cm);
    assert!(bag.next_scan(&mut scan).unwrap());
    let mut after = scan.clone();
    assert!(!bag.next_scan(&mut after).unwrap());
    scan
}

fn odd_scan(angle_min: f32, angle_increment: f32) -> ScanMsg {
    ScanMsg {
        angle_min,
        angle_increment,
        ranges: odd_ranges(),
        ..ScanMsg::lms200(4.25)
    }
}

#[test]
fn readings_follow_rep_117() {
    let scan = one_scan("rep117", odd_scan(-std::f32::consts::FRAC_PI_2, 0.25));
    let readings: Vec<Reading> = scan.beams.iter().map(|b| b.reading).collect();
    assert_eq!(readings, expected());
}

#[test]
fn angles_are_ros_angles_plus_a_quarter_turn_and_beams_are_timed() {
    let scan = one_scan("angles", odd_scan(-std::f32::consts::FRAC_PI_2, 0.25));
    for (i, beam) in scan.beams.iter().enumerate() {
        let ros = f64::from(-std::f32::consts::FRAC_PI_2) + i as f64 * 0.25;
        assert!((beam.angle_rad - (ros + FRAC_PI_2)).abs() < 1e-12);
        let t = 4.25 + i as f64 * f64::from(1e-4f32);
        assert!((beam.t_s - t).abs() < 1e-12);
    }
    // The first beam, straight to the right, is this project's 0.
    assert!(scan.beams[0].angle_rad.abs() < 1e-7);
}

#[test]
fn a_clockwise_scan_is_delivered_in_ascending_angle() {
    // From ROS +1.0 rad down in steps of 0.25.
    let scan = one_scan("clockwise", odd_scan(1.0, -0.25));
    let angles: Vec<f64> = scan.beams.iter().map(|b| b.angle_rad).collect();
    assert!(angles.windows(2).all(|w| w[0] < w[1]), "{angles:?}");
    assert!((angles[7] - (1.0 + FRAC_PI_2)).abs() < 1e-12);
    let mut readings: Vec<Reading> = scan.beams.iter().map(|b| b.reading).collect();
    readings.reverse();
    assert_eq!(readings, expected());
    // The motion spans the beams' times, whichever order they were in.
    assert!(scan.motion.start.t_s <= scan.motion.end.t_s);
}

#[test]
fn variants_and_units_follow_the_beams() {
    let lms = one_scan("lms", ScanMsg::lms200(1.0));
    assert_eq!((lms.variant, lms.units), (Variant::FOV180_RES1, Units::Cm));
    let fine = ScanMsg {
        angle_min: -50f32.to_radians(),
        angle_increment: 0.25f32.to_radians(),
        ranges: vec![2.0; 401],
        range_max: 8.0,
        ..ScanMsg::lms200(1.0)
    };
    let fine = one_scan("fine", fine);
    assert_eq!(
        (fine.variant, fine.units),
        (Variant::FOV100_RES025, Units::Mm)
    );
    // A 270° lidar at 0.25°: labelled, its beams kept at their own angles.
    let wide = ScanMsg {
        angle_min: -135f32.to_radians(),
        angle_increment: 0.25f32.to_radians(),
        ranges: vec![2.0; 1081],
        ..ScanMsg::lms200(1.0)
    };
    let wide = one_scan("wide", wide);
    assert_eq!(wide.variant, Variant::FOV180_RES05);
    assert_eq!(wide.beams.len(), 1081);
    assert!((wide.beams[0].angle_rad - (-135f64.to_radians() + FRAC_PI_2)).abs() < 1e-6);
}
