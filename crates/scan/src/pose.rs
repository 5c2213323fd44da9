//! Planar vehicle poses and their interpolation over a scan.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// A vehicle pose on the floor: position in metres, heading (yaw) in radians
/// counter-clockwise from the x axis (REP 103: x forward, y left, z up).
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
    /// Heading in radians.
    pub yaw: f64,
}

impl Pose2 {
    /// A pose at (x, y) heading `yaw` radians.
    pub const fn new(x: f64, y: f64, yaw: f64) -> Pose2 {
        Pose2 { x, y, yaw }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.yaw.is_finite()
    }

    /// `self ∘ other`: `other` expressed in this pose's frame, taken to the parent frame.
    pub fn compose(&self, other: &Pose2) -> Pose2 {
        let (s, c) = self.yaw.sin_cos();
        Pose2 {
            x: self.x + c * other.x - s * other.y,
            y: self.y + s * other.x + c * other.y,
            yaw: wrap_angle(self.yaw + other.yaw),
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Pose2 {
        let (s, c) = self.yaw.sin_cos();
        Pose2 {
            x: -(c * self.x + s * self.y),
            y: s * self.x - c * self.y,
            yaw: wrap_angle(-self.yaw),
        }
    }

    /// Takes a point in this pose's frame to the parent frame.
    pub fn transform_point(&self, x: f64, y: f64) -> (f64, f64) {
        let (s, c) = self.yaw.sin_cos();
        (self.x + c * x - s * y, self.y + s * x + c * y)
    }

    /// The pose a fraction `f` of the way from `self` to `to` (0 gives `self`,
    /// 1 gives `to`), turning the short way round.
    pub fn lerp(&self, to: &Pose2, f: f64) -> Pose2 {
        Pose2 {
            x: self.x + (to.x - self.x) * f,
            y: self.y + (to.y - self.y) * f,
            yaw: wrap_angle(self.yaw + wrap_angle(to.yaw - self.yaw) * f),
        }
    }

    /// The pose as a 3D isometry on the floor (z = 0).
    pub fn to_isometry3(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x, self.y, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.yaw),
        )
    }

    /// The distance between the positions of two poses.
    pub fn distance_to(&self, other: &Pose2) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

/// The vehicle body's pitch and roll (REP 103: pitch about y, positive
/// nose down; roll about x, positive left side up), as an inclinometer or
/// IMU measures them.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Attitude {
    /// Pitch, radians (positive nose down).
    pub pitch_rad: f64,
    /// Roll, radians (positive left side up).
    pub roll_rad: f64,
}

impl Attitude {
    /// Level.
    pub const LEVEL: Attitude = Attitude {
        pitch_rad: 0.0,
        roll_rad: 0.0,
    };

    /// The body's rotation relative to a level vehicle frame: roll about x,
    /// then pitch about y.
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_euler_angles(self.roll_rad, self.pitch_rad, 0.0)
    }

    /// True when both angles are finite.
    pub fn is_finite(&self) -> bool {
        self.pitch_rad.is_finite() && self.roll_rad.is_finite()
    }
}

impl Pose2 {
    /// The pose of a vehicle standing here with `attitude`: yaw about z,
    /// then the body's pitch and roll about its reference point on the floor.
    pub fn to_isometry3_with(&self, attitude: &Attitude) -> Isometry3<f64> {
        let mut iso = self.to_isometry3();
        iso.rotation *= attitude.rotation();
        iso
    }
}

/// An angle brought into (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // Already there (the remainder below would give it back unchanged):
    // no division, which a mapper's per-beam poses would pay for.
    if (0.0..=PI).contains(&a) || !a.is_finite() {
        return a;
    }
    let mut r = a.rem_euclid(TAU);
    if r > PI {
        r -= TAU;
    }
    r
}

/// A pose at a time.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StampedPose {
    /// Seconds on the source's clock.
    pub t_s: f64,
    /// The vehicle's pose then.
    pub pose: Pose2,
}

/// The vehicle's motion during one scan: its pose when the scan started and
/// when it ended. Beams in between take the pose interpolated at their own
/// time. A stationary sensor has the same pose at both ends.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    /// The pose at the first beam's time, or earlier.
    pub start: StampedPose,
    /// The pose at the last beam's time, or later.
    pub end: StampedPose,
}

impl Motion {
    /// A vehicle standing at `pose` for the whole scan.
    pub fn stationary(pose: Pose2, t_s: f64) -> Motion {
        let stamped = StampedPose { t_s, pose };
        Motion {
            start: stamped,
            end: stamped,
        }
    }

    /// The pose at time `t_s`, interpolated between the two ends (and held
    /// constant outside them).
    pub fn pose_at(&self, t_s: f64) -> Pose2 {
        let span = self.end.t_s - self.start.t_s;
        if span.abs() < 1e-12 || !span.is_finite() {
            return self.start.pose;
        }
        let f = ((t_s - self.start.t_s) / span).clamp(0.0, 1.0);
        self.start.pose.lerp(&self.end.pose, f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn close(a: Pose2, b: Pose2) -> bool {
        (a.x - b.x).abs() < 1e-12
            && (a.y - b.y).abs() < 1e-12
            && wrap_angle(a.yaw - b.yaw).abs() < 1e-12
    }

    #[test]
    fn compose_with_inverse_is_identity() {
        let p = Pose2::new(3.0, -2.0, 0.7);
        assert!(close(p.compose(&p.inverse()), Pose2::default()));
        assert!(close(p.inverse().compose(&p), Pose2::default()));
    }

    #[test]
    fn a_point_ahead_of_a_vehicle_facing_left_lies_to_the_left() {
        let p = Pose2::new(1.0, 1.0, FRAC_PI_2);
        let (x, y) = p.transform_point(2.0, 0.0);
        assert!((x - 1.0).abs() < 1e-12 && (y - 3.0).abs() < 1e-12);
    }

    #[test]
    fn angles_already_in_range_come_back_unchanged() {
        use std::f64::consts::TAU;
        // What the shortcut in wrap_angle relies on.
        let mut a = 0.0f64;
        while a <= PI {
            assert_eq!(a.rem_euclid(TAU).to_bits(), a.to_bits(), "{a}");
            a = f64::from_bits(a.to_bits() + 0x0000_1234_5678_9abd);
        }
        for a in [-0.0, f64::MIN_POSITIVE, 1e-300, PI, FRAC_PI_2] {
            assert_eq!(wrap_angle(a).to_bits(), a.to_bits());
        }
        assert_eq!(wrap_angle(-0.5), -0.5);
        assert!((wrap_angle(PI + 0.5) - (0.5 - PI)).abs() < 1e-12);
    }

    #[test]
    fn lerp_turns_the_short_way() {
        let a = Pose2::new(0.0, 0.0, PI - 0.1);
        let b = Pose2::new(2.0, 0.0, -PI + 0.1);
        let m = a.lerp(&b, 0.5);
        assert!((m.x - 1.0).abs() < 1e-12);
        assert!((m.yaw.abs() - PI).abs() < 1e-9);
    }

    #[test]
    fn motion_interpolates_by_time() {
        let m = Motion {
            start: StampedPose {
                t_s: 1.0,
                pose: Pose2::new(0.0, 0.0, 0.0),
            },
            end: StampedPose {
                t_s: 2.0,
                pose: Pose2::new(1.0, 0.0, 0.0),
            },
        };
        assert!((m.pose_at(1.25).x - 0.25).abs() < 1e-12);
        assert_eq!(m.pose_at(5.0).x, 1.0);
        assert_eq!(
            Motion::stationary(Pose2::new(4.0, 0.0, 0.0), 3.0)
                .pose_at(9.0)
                .x,
            4.0
        );
    }
}
