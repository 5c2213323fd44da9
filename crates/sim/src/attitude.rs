//! The vehicle body's pitch and roll: how it dips when it brakes and lifts
//! its nose when it speeds up, and the IMU that may measure it.

use scan::Attitude;

use crate::drive::Drive;
use crate::rng::Purpose;

/// How the body pitches and rolls with the vehicle's accelerations: a body
/// on springy wheels and castors leans against the acceleration, in
/// proportion to it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct AttitudeModel {
    /// Pitch per longitudinal acceleration, radians per m/s²: braking
    /// (negative acceleration) pitches the nose down (positive pitch).
    pub pitch_rad_per_mps2: f64,
    /// Roll per lateral acceleration (speed times turn rate), radians per
    /// m/s²: a turn to the left rolls the body to the right.
    pub roll_rad_per_mps2: f64,
}

/// The default pitch per acceleration, degrees per m/s²: an estimate for
/// a small indoor robot on solid tyres and castors (no published figure;
/// 0.25° at the 0.5 m/s² bundled robots brake at). Set it from a
/// measurement of your own robot: an inclinometer on the base while it
/// brakes.
pub const TYPICAL_PITCH_DEG_PER_MPS2: f64 = 0.5;

impl AttitudeModel {
    /// A body that never leans.
    pub const RIGID: AttitudeModel = AttitudeModel {
        pitch_rad_per_mps2: 0.0,
        roll_rad_per_mps2: 0.0,
    };

    /// The default: [`TYPICAL_PITCH_DEG_PER_MPS2`] in pitch and in roll.
    pub fn typical() -> AttitudeModel {
        let k = TYPICAL_PITCH_DEG_PER_MPS2.to_radians();
        AttitudeModel {
            pitch_rad_per_mps2: k,
            roll_rad_per_mps2: k,
        }
    }

    /// The body's attitude at `t_s` on `drive`. The drive turns on the
    /// spot, so the lateral acceleration (speed times turn rate) is nil
    /// and the body rolls only on drives that curve.
    pub fn at(&self, drive: &Drive, t_s: f64) -> Attitude {
        if *self == AttitudeModel::RIGID {
            return Attitude::LEVEL;
        }
        Attitude {
            pitch_rad: -self.pitch_rad_per_mps2 * drive.accel_at(t_s),
            roll_rad: 0.0,
        }
    }
}

/// An IMU that reports the body's pitch and roll once per scan, each with
/// a Gaussian error of `sigma_rad`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ImuModel {
    /// The error of each angle, radians (σ).
    pub sigma_rad: f64,
}

impl ImuModel {
    /// What the IMU reports for scan `scan` when the body's attitude is
    /// `truth`, its errors drawn from `seed`.
    pub fn measure(&self, truth: Attitude, seed: u64, scan: u64) -> Attitude {
        let key = Purpose::Imu.key(seed, scan, 0);
        let (a, b) = (key.gaussian(), Purpose::Imu.key(seed, scan, 1).gaussian());
        Attitude {
            pitch_rad: truth.pitch_rad + self.sigma_rad * a,
            roll_rad: truth.roll_rad + self.sigma_rad * b,
        }
    }
}
