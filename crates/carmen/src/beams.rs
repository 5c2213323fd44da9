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

/// The LMS 200 variant nearest to a scan of `n` beams `step_rad` apart:
/// the field (100° or 180°) nearest to the scan's width, then the nearest
/// resolution that field offers. Only a label: the beams keep their own
/// angles.
pub fn nearest_variant(n: usize, step_rad: f64) -> Variant {
    let step_deg = step_rad.abs().to_degrees();
    let width_deg = step_deg * n.saturating_sub(1) as f64;
    let wide = (width_deg - 180.0).abs() <= (width_deg - 100.0).abs();
    let candidates: &[Variant] = if wide {
        &[Variant::FOV180_RES1, Variant::FOV180_RES05]
    } else {
        &[
            Variant::FOV100_RES1,
            Variant::FOV100_RES05,
            Variant::FOV100_RES025,
        ]
    };
    let distance = |v: &Variant| (v.resolution().degrees() - step_deg).abs();
    candidates
        .iter()
        .copied()
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
        .unwrap_or(Variant::FOV180_RES1)
}

impl LaserMessage {
    /// The variant this message's scan is labelled with.
    pub(crate) fn variant(&self) -> Variant {
        nearest_variant(self.ranges.len(), self.step_rad)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lms_beam_counts_get_their_variants() {
        let one = 1f64.to_radians();
        assert_eq!(nearest_variant(180, one), Variant::FOV180_RES1);
        assert_eq!(nearest_variant(181, one), Variant::FOV180_RES1);
        assert_eq!(
            nearest_variant(361, 0.5f64.to_radians()),
            Variant::FOV180_RES05
        );
        assert_eq!(nearest_variant(101, one), Variant::FOV100_RES1);
        assert_eq!(
            nearest_variant(201, 0.5f64.to_radians()),
            Variant::FOV100_RES05
        );
        assert_eq!(
            nearest_variant(401, 0.25f64.to_radians()),
            Variant::FOV100_RES025
        );
    }

    #[test]
    fn odd_scans_get_the_nearest_label() {
        // A Hokuyo-like 240° at 0.36°: the wide field, the finer step.
        assert_eq!(
            nearest_variant(667, 0.36f64.to_radians()),
            Variant::FOV180_RES05
        );
        assert_eq!(nearest_variant(0, 0.0), Variant::FOV100_RES025);
    }
}
