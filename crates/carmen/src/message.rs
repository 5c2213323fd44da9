//! The laser and odometry messages, parsed from their fields.

use std::f64::consts::PI;

use scan::{Pose2, StampedPose};

use crate::error::CarmenError;
use crate::fields::Fields;

/// The largest range an LMS 200 in its 80 m mode reports: 0x1FF7 cm, its
/// "no echo" code. CARMEN logs of LMS scanners write it for no return.
pub const LMS_NO_ECHO_M: f64 = 81.83;

/// Which message a laser scan came in.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum LaserKind {
    /// `FLASER`: the old front-laser message.
    Flaser,
    /// `RLASER`: the old rear-laser message.
    Rlaser,
    /// `ROBOTLASERn` (1 front, 2 rear): a scan with the laser's and robot's pose.
    RobotLaser(u8),
    /// `RAWLASERn` (1 to 4): a scan without a pose.
    RawLaser(u8),
}

impl LaserKind {
    /// The kind of a message word, if it is a laser message.
    pub fn from_word(word: &str) -> Option<LaserKind> {
        match word {
            "FLASER" => Some(LaserKind::Flaser),
            "RLASER" => Some(LaserKind::Rlaser),
            "ROBOTLASER1" => Some(LaserKind::RobotLaser(1)),
            "ROBOTLASER2" => Some(LaserKind::RobotLaser(2)),
            "RAWLASER1" => Some(LaserKind::RawLaser(1)),
            "RAWLASER2" => Some(LaserKind::RawLaser(2)),
            "RAWLASER3" => Some(LaserKind::RawLaser(3)),
            "RAWLASER4" => Some(LaserKind::RawLaser(4)),
            _ => None,
        }
    }
}

/// One laser scan as the log holds it, ranges checked.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LaserMessage {
    /// The IPC timestamp, seconds.
    pub t_s: f64,
    /// The first beam's bearing, radians counter-clockwise from the robot's heading.
    pub start_rad: f64,
    /// The step between beams, radians.
    pub step_rad: f64,
    /// Ranges at or beyond this are no echo.
    pub no_echo_from_m: f64,
    /// The ranges, metres, in the log's order (ascending bearing).
    pub ranges: Vec<f64>,
    /// The laser's pose, when the message carries one.
    pub laser_pose: Option<Pose2>,
}

/// Fields of an `FLASER`/`RLASER` line after its ranges: x y theta odom_x
/// odom_y odom_theta ipc_timestamp hostname logger_timestamp.
const FLASER_TAIL: usize = 9;
/// Fields of a `ROBOTLASER` line after its remissions: laser pose (3), robot
/// pose (3), tv rv forward_safety_dist side_safety_dist turn_axis, ipc
/// timestamp, hostname, logger timestamp.
const ROBOTLASER_TAIL: usize = 14;
/// Fields of a `RAWLASER` line after its remissions: ipc timestamp, hostname,
/// logger timestamp.
const RAWLASER_TAIL: usize = 3;

/// The angular step of an old-style `FLASER`/`RLASER` scan of `n` beams over
/// 180°: 181, 361 or 721 beams include both ends (1°, 0.5°, 0.25°), any
/// other count covers 180° without the last end (180 beams: 1°).
fn flaser_step_rad(n: usize) -> f64 {
    match n {
        181 | 361 | 721 => PI / (n - 1) as f64,
        0 => 0.0,
        _ => PI / n as f64,
    }
}

/// Parses an `FLASER` or `RLASER` line.
pub(crate) fn parse_flaser(f: &Fields, max_range_m: f64) -> Result<LaserMessage, CarmenError> {
    let n = f.count(1)?;
    f.need(n.saturating_add(2 + FLASER_TAIL))?;
    let ranges = f.ranges(2, n)?;
    let tail = 2 + n;
    let laser_pose = pose_at(f, tail)?;
    Ok(LaserMessage {
        t_s: f.number(tail + 6)?,
        start_rad: -PI / 2.0,
        step_rad: flaser_step_rad(n),
        no_echo_from_m: max_range_m.min(LMS_NO_ECHO_M),
        ranges,
        laser_pose: Some(laser_pose),
    })
}

/// Parses a `ROBOTLASERn` (`with_pose`) or `RAWLASERn` line; `fallback_max_m`
/// stands in for a maximum range that is not positive.
pub(crate) fn parse_new_laser(
    f: &Fields,
    with_pose: bool,
    fallback_max_m: f64,
) -> Result<LaserMessage, CarmenError> {
    let start_rad = f.number(2)?;
    f.number(3)?; // field of view: the beams' count and step already say it
    let step_rad = f.number(4)?;
    let maximum_range = f.number(5)?;
    let n = f.count(8)?;
    let remissions_at = n.saturating_add(9);
    let m = f.count(remissions_at)?;
    let tail = remissions_at.saturating_add(1).saturating_add(m);
    let tail_len = if with_pose {
        ROBOTLASER_TAIL
    } else {
        RAWLASER_TAIL
    };
    f.need(tail.saturating_add(tail_len))?;
    let ranges = f.ranges(9, n)?;
    let (laser_pose, t_at) = if with_pose {
        (Some(pose_at(f, tail)?), tail + 11)
    } else {
        (None, tail)
    };
    Ok(LaserMessage {
        t_s: f.number(t_at)?,
        start_rad,
        step_rad,
        no_echo_from_m: if maximum_range > 0.0 {
            maximum_range
        } else {
            fallback_max_m
        },
        ranges,
        laser_pose,
    })
}

/// Parses an `ODOM` line (x y theta tv rv accel timestamp hostname
/// logger_timestamp).
pub(crate) fn parse_odom(f: &Fields) -> Result<StampedPose, CarmenError> {
    f.need(8)?;
    Ok(StampedPose {
        t_s: f.number(7)?,
        pose: pose_at(f, 1)?,
    })
}

/// The pose in fields `i`, `i + 1`, `i + 2` (x, y, theta).
fn pose_at(f: &Fields, i: usize) -> Result<Pose2, CarmenError> {
    Ok(Pose2::new(f.number(i)?, f.number(i + 1)?, f.number(i + 2)?))
}
