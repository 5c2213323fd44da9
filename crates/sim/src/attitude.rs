//! The vehicle body's pitch and roll: how it dips when it brakes and lifts
//! its nose when it speeds up, and the IMU that may measure it.

use nalgebra::Isometry3;
use scan::{Attitude, Pose2};
use world::Floor;

use crate::course::Course;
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

    /// The body's attitude at `t_s` on `course`: pitched by its
    /// acceleration along its heading and rolled by its acceleration across
    /// it. A plan turns on the spot, so the lateral acceleration (speed
    /// times turn rate) is nil and the body rolls only when steered round
    /// curves.
    pub fn at(&self, course: &Course, t_s: f64) -> Attitude {
        if *self == AttitudeModel::RIGID {
            return Attitude::LEVEL;
        }
        Attitude {
            pitch_rad: -self.pitch_rad_per_mps2 * course.accel_at(t_s),
            roll_rad: self.roll_rad_per_mps2 * course.lateral_accel_at(t_s),
        }
    }
}

/// An IMU that reports the body's pitch and roll once per scan, each with
/// an error of `sigma_rad` (σ) that wanders over `correlation_s`: an
/// attitude filter's estimate errs slowly (its gyro integrates, its
/// accelerometer corrects over a time constant), so the scans of one
/// second share their error. With `correlation_s` = 0 each scan's error
/// is drawn afresh.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ImuModel {
    /// The error of each angle, radians (σ).
    pub sigma_rad: f64,
    /// How long the error takes to change, seconds: it passes through an
    /// independent Gaussian draw every `correlation_s` and turns from one
    /// to the next between (as cos and sin of a quarter turn, so its σ is
    /// the same at every instant); 0 for an error afresh each scan.
    pub correlation_s: f64,
}

impl ImuModel {
    /// What the IMU reports for scan `scan`, measured at `t_s`, when the
    /// body's attitude is `truth`, its errors drawn from `seed`.
    pub fn measure(&self, truth: Attitude, seed: u64, (scan, t_s): (u64, f64)) -> Attitude {
        let [pitch, roll] =
            [0, 1].map(|axis| self.sigma_rad * self.unit_error(seed, (scan, t_s), axis));
        Attitude {
            pitch_rad: truth.pitch_rad + pitch,
            roll_rad: truth.roll_rad + roll,
        }
    }

    /// The error of one angle in units of σ.
    fn unit_error(&self, seed: u64, (scan, t_s): (u64, f64), axis: u64) -> f64 {
        let knots = t_s / self.correlation_s;
        if !(self.correlation_s > 0.0 && knots.is_finite()) {
            return Purpose::Imu.key(seed, scan, axis).gaussian();
        }
        let (k, u) = (knots.floor(), knots - knots.floor());
        // Knot k's draw: keyed by k (the scans' keys are for the white error).
        let knot = |k: f64| Purpose::Imu.key(seed, k as i64 as u64, 2 + axis).gaussian();
        let turn = std::f64::consts::FRAC_PI_2 * u;
        turn.cos() * knot(k) + turn.sin() * knot(k + 1.0)
    }
}

/// Where the vehicle body is: its pose in plan, the height of its
/// reference point above z = 0 (on a ramp, a landing), and its pitch and
/// roll.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Stance {
    /// Position and heading in plan.
    pub pose: Pose2,
    /// Height of the reference point, metres (0 on the ground floor).
    pub z_m: f64,
    /// Pitch and roll.
    pub attitude: Attitude,
}

impl Stance {
    /// Standing level on the ground floor at `pose`.
    pub fn level(pose: Pose2) -> Stance {
        Stance {
            pose,
            z_m: 0.0,
            attitude: Attitude::LEVEL,
        }
    }

    /// The body's frame in the world: raised by `z_m`, turned by the yaw,
    /// then pitched and rolled about its reference point.
    pub fn to_isometry3(&self) -> Isometry3<f64> {
        Isometry3::translation(0.0, 0.0, self.z_m) * self.pose.to_isometry3_with(&self.attitude)
    }
}

/// The floor under the vehicle's wheels: at each pose, the floor's height
/// at four contact points (the corners of the robot's footprint) sets the
/// body's height, pitch and roll, as a rigid base on its wheels takes them.
#[derive(Clone, Debug)]
pub struct Ground {
    floor: Floor,
    /// Front and rear contact x, left and right contact y, in the vehicle
    /// frame, metres.
    front_x: f64,
    rear_x: f64,
    half_track: f64,
}

impl Ground {
    /// The floor under a robot whose footprint is `length_m` by `width_m`,
    /// its centre `offset_m` ahead of the reference point.
    pub fn new(floor: Floor, length_m: f64, width_m: f64, offset_m: f64) -> Ground {
        Ground {
            floor,
            front_x: offset_m + length_m / 2.0,
            rear_x: offset_m - length_m / 2.0,
            half_track: width_m / 2.0,
        }
    }

    /// The stance of a vehicle at `pose`. A wheel over no floor (a hole,
    /// past the floor's edge) rests at the others' mean height: the body
    /// does not fall with it.
    pub fn stance(&self, pose: Pose2) -> Stance {
        let iso = pose.to_isometry3();
        let at = |x: f64, y: f64| {
            let p = iso * nalgebra::Point3::new(x, y, 0.0);
            self.floor.at(p.x, p.y).map(|f| f.z_m)
        };
        let (f, r, h) = (self.front_x, self.rear_x, self.half_track);
        let heights = [at(f, h), at(f, -h), at(r, h), at(r, -h)];
        let known: Vec<f64> = heights.iter().flatten().copied().collect();
        if known.is_empty() {
            return Stance::level(pose);
        }
        let mean = known.iter().sum::<f64>() / known.len() as f64;
        let [fl, fr, rl, rr] = heights.map(|z| z.unwrap_or(mean));
        let length = self.front_x - self.rear_x;
        let rise_x = ((fl + fr) - (rl + rr)) / (2.0 * length);
        let rise_y = ((fl + rl) - (fr + rr)) / (4.0 * self.half_track);
        let centre_x = 0.5 * (self.front_x + self.rear_x);
        Stance {
            pose,
            z_m: mean - centre_x * rise_x,
            attitude: Attitude {
                pitch_rad: -rise_x.atan(),
                roll_rad: rise_y.atan(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pitch errors, in units of σ, of an IMU of `correlation_s`
    /// measured at 37.5 Hz (the LMS 200's scans) for `seconds`.
    fn pitch_errors(correlation_s: f64, seconds: f64) -> Vec<f64> {
        let imu = ImuModel {
            sigma_rad: 1.0,
            correlation_s,
        };
        let period = 1.0 / 37.5;
        (0..(seconds / period) as u64)
            .map(|k| {
                imu.measure(Attitude::LEVEL, 9, (k, k as f64 * period))
                    .pitch_rad
            })
            .collect()
    }

    fn rms(v: impl Iterator<Item = f64>) -> f64 {
        let (sum, n) = v.fold((0.0, 0.0), |(s, n), x| (s + x * x, n + 1.0));
        (sum / n).sqrt()
    }

    #[test]
    fn a_wandering_error_keeps_its_sigma_and_changes_little_from_scan_to_scan() {
        let wander = pitch_errors(1.0, 4000.0);
        let sigma = rms(wander.iter().copied());
        assert!((sigma - 1.0).abs() < 0.05, "σ {sigma}");
        // Between scans 26.7 ms apart it turns by at most (π/2)·(0.0267/1 s)
        // of the two draws it turns between: a few hundredths of σ on
        // average; an error drawn afresh each scan differs by √2 σ (rms).
        let step = rms(wander.windows(2).map(|w| w[1] - w[0]));
        assert!(step < 0.1, "{step}");
        let white = pitch_errors(0.0, 400.0);
        let white_step = rms(white.windows(2).map(|w| w[1] - w[0]));
        assert!((white_step - 2f64.sqrt()).abs() < 0.1, "{white_step}");
        // Five correlation times apart the errors are independent.
        let lag = (5.0 * 37.5) as usize;
        let n = (wander.len() - lag) as f64;
        let corr: f64 = wander
            .iter()
            .zip(&wander[lag..])
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / n;
        assert!(corr.abs() < 0.1, "{corr}");
    }
}
