//! A laser message as a [`Scan`] in this project's conventions.

use std::f64::consts::FRAC_PI_2;

use scan::{Beam, Motion, Pose2, Reading, Scan, Units, Variant};

use crate::message::LaserMessage;

/// The units scans from a CARMEN log are labelled with: centimetre mode
/// (10 mm steps, up to 81.83 m) is the one whose meaning fits, as CARMEN
/// logs of LMS scanners hold metres to the centimetre and ranges beyond the
/// 8.183 m of millimetre mode. Ranges are passed on as logged, not
/// re-quantised.
pub const CARMEN_UNITS: Units = Units::Cm;

impl LaserMessage {
    /// The variant this message's scan is labelled with.
    pub(crate) fn variant(&self) -> Variant {
        Variant::nearest(self.ranges.len(), self.step_rad)
    }

    /// Fills `scan` with this message as scan number `index`, the laser at
    /// `laser_pose` (the message's own pose when it has one).
    pub(crate) fn fill(&self, index: u64, laser_pose: Pose2, scan: &mut Scan) {
        scan.reset(index, self.variant(), CARMEN_UNITS, self.t_s);
        scan.motion = Motion::stationary(laser_pose, self.t_s);
        let beams = self.ranges.iter().enumerate().map(|(i, &r)| Beam {
            angle_rad: self.start_rad + i as f64 * self.step_rad + FRAC_PI_2,
            t_s: self.t_s,
            reading: self.reading(r),
        });
        scan.beams.extend(beams);
        if self.step_rad < 0.0 {
            scan.beams.reverse();
        }
    }

    fn reading(&self, range_m: f64) -> Reading {
        if range_m >= self.no_echo_from_m {
            Reading::NoEcho
        } else {
            Reading::Range(range_m)
        }
    }
}
