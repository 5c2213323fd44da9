//! A device scan posed by odometry: the vehicle's pose at its first and
//! last beam, looked up on the wall clock.

use odom::{Coverage, OdomTrack};
use scan::{Motion, Scan, StampedPose};

/// Why a scan could not be posed: mapping pauses for it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Pause {
    /// No odometry has come yet.
    NoOdometry,
    /// The odometry has not reached the scan's time (it is late, or it stopped).
    Behind {
        /// How far behind the scan's last beam the newest sample is, seconds.
        by_s: f64,
    },
    /// The odometry has a gap longer than the timeout around the scan.
    Gap {
        /// How long the gap is, seconds.
        length_s: f64,
    },
    /// The scan is older than the odometry kept.
    TooOld,
}

impl std::fmt::Display for Pause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Pause::NoOdometry => write!(f, "no odometry yet"),
            Pause::Behind { by_s } => write!(f, "the odometry is {by_s:.2} s behind the scans"),
            Pause::Gap { length_s } => write!(f, "a gap of {length_s:.2} s in the odometry"),
            Pause::TooOld => write!(f, "the scan is older than the odometry kept"),
        }
    }
}

/// Sets `scan.motion` from the odometry: the vehicle's pose at the scan's
/// first and last beam, each interpolated between the samples around it.
/// The mapper takes each beam's pose between these two, linearly at the
/// beam's time; over one scan (26.64 ms at 0.5°) that differs from
/// interpolating every beam in the odometry only where the robot changes
/// speed or turn rate within the scan. `epoch_unix_s` is the wall-clock
/// time of the scans' 0 (the driver's `opened_at`), so that scan times and
/// odometry stamps meet on the wall clock.
pub fn pose_scan(track: &OdomTrack, scan: &mut Scan, epoch_unix_s: f64) -> Result<(), Pause> {
    let (t0, t1) = scan_span(scan);
    let pose = |t: f64| match track.pose_at(epoch_unix_s + t) {
        Coverage::Pose(p) => Ok(p),
        Coverage::Ahead { newest_s: None } => Err(Pause::NoOdometry),
        Coverage::Ahead {
            newest_s: Some(newest),
        } => Err(Pause::Behind {
            by_s: epoch_unix_s + t1 - newest,
        }),
        Coverage::Gap { from_s, to_s } => Err(Pause::Gap {
            length_s: to_s - from_s,
        }),
        Coverage::Before { .. } => Err(Pause::TooOld),
    };
    let end = pose(t1)?;
    let start = pose(t0)?;
    scan.motion = Motion {
        start: StampedPose {
            t_s: t0,
            pose: start,
        },
        end: StampedPose { t_s: t1, pose: end },
    };
    Ok(())
}

/// When the scan starts and ends: its start and one scan duration later
/// (the interlaced turns of a 0.5° or 0.25° scan do not measure the
/// beams in the order of their angles), widened to every beam's time.
fn scan_span(scan: &Scan) -> (f64, f64) {
    let times = scan.beams.iter().map(|b| b.t_s);
    let t0 = times.clone().fold(scan.t_s, f64::min);
    let t1 = times.fold(scan.t_s + scan.variant.scan_duration_s(), f64::max);
    (t0, t1)
}

/// Moves every time of `scan` (header, beams, motion) by `by_s`.
pub fn shift_times(scan: &mut Scan, by_s: f64) {
    scan.t_s += by_s;
    for b in &mut scan.beams {
        b.t_s += by_s;
    }
    scan.motion.start.t_s += by_s;
    scan.motion.end.t_s += by_s;
}

#[cfg(test)]
mod tests {
    use super::*;
    use odom::{OdomSample, TrackOptions};
    use scan::{Beam, Pose2, Reading, Units, Variant};

    fn scan_at(t0: f64) -> Scan {
        let variant = Variant::FOV180_RES1;
        let mut scan = Scan::with_variant(variant, Units::Mm);
        scan.reset(0, variant, Units::Mm, t0);
        for i in 0..variant.values() {
            scan.beams.push(Beam {
                angle_rad: variant.angle_rad(i),
                t_s: t0 + variant.beam_time_offset_s(i),
                reading: Reading::Range(1.0),
            });
        }
        scan
    }

    #[test]
    fn an_interlaced_scan_is_posed_over_its_whole_duration() {
        let mut track = OdomTrack::new(TrackOptions::default());
        for k in 0..20 {
            let t = f64::from(k) * 0.01;
            track
                .push(OdomSample::new(t, Pose2::new(t, 0.0, 0.0)))
                .unwrap();
        }
        // At 0.5° the last value (180°) is measured in the first turn, half
        // way through it; the scan ends two turns after it starts.
        let variant = Variant::FOV180_RES05;
        let mut scan = Scan::with_variant(variant, Units::Mm);
        scan.reset(0, variant, Units::Mm, 0.01);
        for i in 0..variant.values() {
            scan.beams.push(Beam {
                angle_rad: variant.angle_rad(i),
                t_s: 0.01 + variant.beam_time_offset_s(i),
                reading: Reading::Range(1.0),
            });
        }
        pose_scan(&track, &mut scan, 0.0).unwrap();
        assert!((scan.motion.end.t_s - (0.01 + 2.0 * scan::MIRROR_TURN_S)).abs() < 1e-12);
        assert!((scan.motion.end.pose.x - scan.motion.end.t_s).abs() < 1e-9);
        // Every beam lies within the motion's span.
        assert!(scan.beams.iter().all(|b| b.t_s <= scan.motion.end.t_s));
    }

    #[test]
    fn the_pose_at_each_end_comes_from_the_wall_clock() {
        let mut track = OdomTrack::new(TrackOptions::default());
        // The robot drives along x at 1 m/s, sampled at 50 Hz from 1000 s.
        for k in 0..50 {
            let t = 1000.0 + f64::from(k) * 0.02;
            track
                .push(OdomSample::new(t, Pose2::new(t - 1000.0, 0.0, 0.0)))
                .unwrap();
        }
        // Scans on a clock that started at 1000.25 s.
        let mut scan = scan_at(0.1);
        pose_scan(&track, &mut scan, 1000.25).unwrap();
        let end = 0.1 + scan.variant.scan_duration_s();
        assert!((scan.motion.start.pose.x - 0.35).abs() < 1e-9);
        assert!((scan.motion.end.pose.x - (0.25 + end)).abs() < 1e-9);
        assert_eq!(scan.motion.start.t_s, 0.1);
    }

    #[test]
    fn pauses_rather_than_guess() {
        let mut track = OdomTrack::new(TrackOptions::default());
        let mut scan = scan_at(0.0);
        assert_eq!(pose_scan(&track, &mut scan, 10.0), Err(Pause::NoOdometry));
        track.push(OdomSample::new(9.0, Pose2::default())).unwrap();
        track
            .push(OdomSample::new(10.005, Pose2::default()))
            .unwrap();
        let Err(Pause::Behind { by_s }) = pose_scan(&track, &mut scan, 10.0) else {
            panic!()
        };
        assert!(by_s > 0.0 && by_s < 0.02);
        track.push(OdomSample::new(12.0, Pose2::default())).unwrap();
        assert!(matches!(
            pose_scan(&track, &mut scan, 10.0),
            Err(Pause::Gap { length_s }) if (length_s - 1.995).abs() < 1e-9
        ));
    }
}
