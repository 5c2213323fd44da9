//! ROBOTLASER and RAWLASER messages, laser choice and time stepping back, on
//! small hand-written logs whose answers are worked out by hand.

use std::f64::consts::FRAC_PI_2;

use carmen::{CarmenLog, CarmenOptions, LaserChoice, LaserKind};
use scan::{Reading, Variant};

use crate::common::{close, read_all, scans_of};

#[test]
fn robotlaser_takes_its_angles_maximum_and_laser_pose() {
    // start −0.5 rad, step 0.5 rad, maximum 8 m; laser pose (1, 2, 0.5),
    // robot pose (0.9, 2, 0.5), IPC time 10.
    let log = "ROBOTLASER1 0 -0.5 1.0 0.5 8.0 0.01 0 3 1.0 8.0 2.0 0 \
               1 2 0.5 0.9 2 0.5 0 0 0 0 0 10.0 host 10.0\n";
    let scans = scans_of(log);
    assert_eq!(scans.len(), 1);
    let s = &scans[0];
    assert_eq!(s.t_s, 10.0);
    let angles: Vec<f64> = s.beams.iter().map(|b| b.angle_rad).collect();
    let expected = [FRAC_PI_2 - 0.5, FRAC_PI_2, FRAC_PI_2 + 0.5];
    assert!(
        angles
            .iter()
            .zip(expected)
            .all(|(a, e)| close(*a, e, 1e-12))
    );
    let readings: Vec<Reading> = s.beams.iter().map(|b| b.reading).collect();
    assert_eq!(
        readings,
        [Reading::Range(1.0), Reading::NoEcho, Reading::Range(2.0)]
    );
    let pose = s.motion.start.pose;
    assert_eq!((pose.x, pose.y, pose.yaw), (1.0, 2.0, 0.5));
}

#[test]
fn robotlaser_skips_its_remissions() {
    let log = "ROBOTLASER1 0 -1.5707963 3.1415926 1.5707963 20 0.01 0 3 1 2 3 3 7 8 9 \
               4 5 0.25 4 5 0.25 0 0 0 0 0 3.5 host 3.5\n";
    let s = &scans_of(log)[0];
    assert_eq!(s.t_s, 3.5);
    assert_eq!(s.beams.len(), 3);
    assert_eq!(s.beams[2].reading, Reading::Range(3.0));
    assert_eq!(s.motion.start.pose.x, 4.0);
}

const RAW_BETWEEN_ODOMS: &str = "\
ODOM 0 0 0 0 0 0 1.0 host 1.0
ODOM 100 100 1 0 0 0 0 host 0
RAWLASER1 0 -1.5707963 3.1415926 1.5707963 20 0.01 0 3 1 25 3 0 1.25 host 1.25
ODOM 2 4 0.4 0 0 0 2.0 host 2.0
RAWLASER1 0 -1.5707963 3.1415926 1.5707963 20 0.01 0 3 1 2 3 0 2.5 host 2.5
";

#[test]
fn rawlaser_is_posed_between_the_odometry_around_it() {
    let scans = scans_of(RAW_BETWEEN_ODOMS);
    assert_eq!(scans.len(), 2);
    // A quarter of the way from (0, 0, 0) at 1 s to (2, 4, 0.4) at 2 s; the
    // untimed ODOM at (100, 100) plays no part.
    let p = scans[0].motion.start.pose;
    assert!(close(p.x, 0.5, 1e-12) && close(p.y, 1.0, 1e-12) && close(p.yaw, 0.1, 1e-12));
    assert_eq!(scans[0].t_s, 1.25);
    assert_eq!(scans[0].beams[1].reading, Reading::NoEcho);
    // After the last ODOM: its pose.
    let q = scans[1].motion.start.pose;
    assert_eq!((q.x, q.y, q.yaw), (2.0, 4.0, 0.4));
    assert_eq!((scans[0].index, scans[1].index), (0, 1));
}

#[test]
fn rawlaser1_sits_at_the_front_laser_offset() {
    let log = "\
PARAM robot_frontlaser_offset 0.5 host 0
ODOM 1 1 1.5707963267948966 0 0 0 1.0 host 1.0
RAWLASER1 0 -1.5707963 3.1415926 1.5707963 20 0.01 0 3 1 2 3 0 1.0 host 1.0
";
    let p = scans_of(log)[0].motion.start.pose;
    assert!(close(p.x, 1.0, 1e-12) && close(p.y, 1.5, 1e-12), "{p:?}");
}

const TWO_LASERS: &str = "\
FLASER 3 1 2 3 0 0 0 0 0 0 1.0 host 1.0
RLASER 3 4 5 6 0 0 3.14 0 0 0 1.1 host 1.1
RAWLASER2 0 -1.5707963 3.1415926 1.5707963 20 0.01 0 3 7 8 9 0 1.2 host 1.2
FLASER 3 1 2 3 0 0 0 0 0 0 2.0 host 2.0
";

fn with_choice(laser: LaserChoice) -> (Option<LaserKind>, Vec<f64>) {
    let options = CarmenOptions {
        laser,
        ..CarmenOptions::default()
    };
    let mut log = CarmenLog::from_reader_with("two.log", TWO_LASERS.as_bytes(), options).unwrap();
    let (scans, error) = read_all(&mut log);
    assert!(error.is_none());
    let firsts = scans
        .iter()
        .filter_map(|s| s.beams[0].reading.range_m())
        .collect();
    (log.laser(), firsts)
}

#[test]
fn the_laser_can_be_chosen() {
    assert_eq!(
        with_choice(LaserChoice::Front),
        (Some(LaserKind::Flaser), vec![1.0, 1.0])
    );
    assert_eq!(
        with_choice(LaserChoice::Rear),
        (Some(LaserKind::Rlaser), vec![4.0])
    );
    assert_eq!(
        with_choice(LaserChoice::Raw(2)),
        (Some(LaserKind::RawLaser(2)), vec![7.0])
    );
    assert_eq!(with_choice(LaserChoice::Raw(3)), (None, vec![]));
}

#[test]
fn time_stepping_back_is_delivered_and_counted() {
    let log = "\
FLASER 3 1 2 3 0 0 0 0 0 0 5.0 host 5.0
FLASER 3 1 2 3 0 0 0 0 0 0 3.0 host 3.0
FLASER 3 1 2 3 0 0 0 0 0 0 4.0 host 4.0
";
    let mut log = CarmenLog::from_reader("back.log", log.as_bytes()).unwrap();
    let (scans, _) = read_all(&mut log);
    let times: Vec<f64> = scans.iter().map(|s| s.t_s).collect();
    assert_eq!(times, [5.0, 3.0, 4.0]);
    assert_eq!(log.time_steps_back(), 1);
}

#[test]
fn flaser_clips_at_the_configured_maximum_and_at_the_lms_no_echo_code() {
    let log = "FLASER 4 49.99 50 81.83 60 0 0 0 0 0 0 1.0 host 1.0\n";
    let options = CarmenOptions {
        max_range_m: 100.0,
        ..CarmenOptions::default()
    };
    let mut wide = CarmenLog::from_reader_with("w.log", log.as_bytes(), options).unwrap();
    let readings: Vec<Reading> = read_all(&mut wide).0[0]
        .beams
        .iter()
        .map(|b| b.reading)
        .collect();
    assert_eq!(
        readings,
        [
            Reading::Range(49.99),
            Reading::Range(50.0),
            Reading::NoEcho,
            Reading::Range(60.0)
        ]
    );
    let default: Vec<Reading> = scans_of(log)[0].beams.iter().map(|b| b.reading).collect();
    assert_eq!(default[..2], [Reading::Range(49.99), Reading::NoEcho]);
}

#[test]
fn flaser_beam_counts_give_their_steps() {
    let line = |n: usize| {
        let ranges = vec!["1"; n].join(" ");
        format!("FLASER {n} {ranges} 0 0 0 0 0 0 1.0 host 1.0\n")
    };
    let s181 = &scans_of(&line(181))[0];
    assert_eq!(s181.variant, Variant::FOV180_RES1);
    assert!(close(
        s181.beams[180].angle_rad,
        std::f64::consts::PI,
        1e-12
    ));
    let s361 = &scans_of(&line(361))[0];
    assert_eq!(s361.variant, Variant::FOV180_RES05);
    assert!(close(s361.beams[1].angle_rad, 0.5f64.to_radians(), 1e-12));
}
