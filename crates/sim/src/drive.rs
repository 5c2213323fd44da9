//! The vehicle's motion: along a path of waypoints at a speed, turning on
//! the spot at the corners, and the odometry it reports, which may drift.

use scan::{Pose2, wrap_angle};

use crate::rng::Purpose;

/// A path the vehicle cannot drive.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DriveError {
    /// No waypoint at all.
    #[error("a path needs at least one waypoint")]
    Empty,
    /// A speed or turn rate that is not a positive number.
    #[error("the {what} must be a positive number, not {value}")]
    NotPositive {
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A waypoint that is not a finite point.
    #[error("waypoint {index} is not a finite point")]
    NotFinite {
        /// Its position in the path.
        index: usize,
    },
}

#[derive(Copy, Clone, Debug, PartialEq)]
enum Leg {
    /// Turning on the spot at (x, y) from one heading to another.
    Turn { x: f64, y: f64, from: f64, by: f64 },
    /// Driving straight from one point to another, from standing to
    /// standing: speeding up at `accel`, cruising at `top`, braking at `accel`.
    Straight {
        from: [f64; 2],
        to: [f64; 2],
        yaw: f64,
        profile: SpeedProfile,
    },
}

/// How far along a straight leg the vehicle is when, from standing to
/// standing: a trapezoid of speed (a triangle when the leg is too short to
/// reach the top speed), or constant speed with an infinite acceleration.
#[derive(Copy, Clone, Debug, PartialEq)]
struct SpeedProfile {
    length_m: f64,
    top_mps: f64,
    accel_mps2: f64,
    /// How long the speeding up (and the braking) lasts.
    ramp_s: f64,
    duration_s: f64,
}

impl SpeedProfile {
    fn new(length_m: f64, speed_mps: f64, accel_mps2: f64) -> SpeedProfile {
        if !accel_mps2.is_finite() {
            return SpeedProfile {
                length_m,
                top_mps: speed_mps,
                accel_mps2,
                ramp_s: 0.0,
                duration_s: length_m / speed_mps,
            };
        }
        let top_mps = speed_mps.min((accel_mps2 * length_m).sqrt());
        let ramp_s = top_mps / accel_mps2;
        let cruise_m = length_m - top_mps * ramp_s;
        SpeedProfile {
            length_m,
            top_mps,
            accel_mps2,
            ramp_s,
            duration_s: 2.0 * ramp_s + cruise_m.max(0.0) / top_mps,
        }
    }

    /// The distance covered `t_s` into the leg.
    fn distance_at(&self, t_s: f64) -> f64 {
        let t = t_s.clamp(0.0, self.duration_s);
        let a = self.accel_mps2;
        if t < self.ramp_s {
            0.5 * a * t * t
        } else if t <= self.duration_s - self.ramp_s {
            0.5 * self.top_mps * self.ramp_s + self.top_mps * (t - self.ramp_s)
        } else {
            let left = self.duration_s - t;
            self.length_m - 0.5 * a * left * left
        }
    }

    /// The acceleration `t_s` into the leg (negative when braking).
    fn accel_at(&self, t_s: f64) -> f64 {
        if self.ramp_s <= 0.0 || !(0.0..=self.duration_s).contains(&t_s) {
            0.0
        } else if t_s < self.ramp_s {
            self.accel_mps2
        } else if t_s > self.duration_s - self.ramp_s {
            -self.accel_mps2
        } else {
            0.0
        }
    }

    fn speed_at(&self, t_s: f64) -> f64 {
        if !(0.0..=self.duration_s).contains(&t_s) {
            return 0.0;
        }
        if self.ramp_s <= 0.0 {
            return self.top_mps;
        }
        let edge = t_s.min(self.duration_s - t_s);
        (self.accel_mps2 * edge).min(self.top_mps)
    }
}

/// Timed motion along waypoints: straight legs at `speed_mps`, turns on the
/// spot at `turn_rate_rad_s`. The vehicle starts at the first waypoint facing
/// the second (or `start_yaw` when given) and stops at the last. Built with
/// [`Drive::along`] it changes speed at once; [`Drive::along_accelerating`]
/// speeds up from standing and brakes to standing on every straight leg.
#[derive(Clone, Debug, PartialEq)]
pub struct Drive {
    legs: Vec<(f64, f64, Leg)>,
    start: Pose2,
    end: Pose2,
    duration_s: f64,
    length_m: f64,
}

/// The default turn rate on the spot: 90° a second.
pub const DEFAULT_TURN_RATE_RAD_S: f64 = std::f64::consts::FRAC_PI_2;

impl Drive {
    /// A vehicle standing still at `pose` for ever.
    pub fn stationary(pose: Pose2) -> Drive {
        Drive {
            legs: Vec::new(),
            start: pose,
            end: pose,
            duration_s: 0.0,
            length_m: 0.0,
        }
    }

    /// Motion along `waypoints`, changing speed at once.
    pub fn along(
        waypoints: &[[f64; 2]],
        speed_mps: f64,
        turn_rate_rad_s: f64,
        start_yaw: Option<f64>,
    ) -> Result<Drive, DriveError> {
        Drive::along_accelerating(
            waypoints,
            speed_mps,
            turn_rate_rad_s,
            start_yaw,
            f64::INFINITY,
        )
    }

    /// Motion along `waypoints`, each straight leg from standing to standing
    /// at `accel_mps2` (speeding up and braking alike; infinite: at once).
    pub fn along_accelerating(
        waypoints: &[[f64; 2]],
        speed_mps: f64,
        turn_rate_rad_s: f64,
        start_yaw: Option<f64>,
        accel_mps2: f64,
    ) -> Result<Drive, DriveError> {
        check_positive("speed", speed_mps)?;
        if accel_mps2 != f64::INFINITY {
            check_positive("acceleration", accel_mps2)?;
        }
        check_positive("turn rate", turn_rate_rad_s)?;
        let first = *waypoints.first().ok_or(DriveError::Empty)?;
        if let Some(index) = waypoints
            .iter()
            .position(|p| !p[0].is_finite() || !p[1].is_finite())
        {
            return Err(DriveError::NotFinite { index });
        }
        let mut yaw = start_yaw.unwrap_or_else(|| first_heading(waypoints));
        let start = Pose2::new(first[0], first[1], yaw);
        let (mut t, mut length_m) = (0.0, 0.0);
        let mut legs = Vec::new();
        for pair in waypoints.windows(2) {
            let (from, to) = (pair[0], pair[1]);
            let dist = (to[0] - from[0]).hypot(to[1] - from[1]);
            if dist < 1e-9 {
                continue;
            }
            let heading = (to[1] - from[1]).atan2(to[0] - from[0]);
            let by = wrap_angle(heading - yaw);
            if by.abs() > 1e-9 {
                let dt = by.abs() / turn_rate_rad_s;
                legs.push((
                    t,
                    t + dt,
                    Leg::Turn {
                        x: from[0],
                        y: from[1],
                        from: yaw,
                        by,
                    },
                ));
                t += dt;
            }
            let profile = SpeedProfile::new(dist, speed_mps, accel_mps2);
            let dt = profile.duration_s;
            legs.push((
                t,
                t + dt,
                Leg::Straight {
                    from,
                    to,
                    yaw: heading,
                    profile,
                },
            ));
            t += dt;
            length_m += dist;
            yaw = heading;
        }
        let last = waypoints[waypoints.len() - 1];
        Ok(Drive {
            legs,
            start,
            end: Pose2::new(last[0], last[1], yaw),
            duration_s: t,
            length_m,
        })
    }

    /// The leg under way at `t_s`, with its start and end times.
    fn leg_at(&self, t_s: f64) -> Option<(f64, f64, Leg)> {
        if t_s.is_nan() || t_s <= 0.0 {
            return None;
        }
        let i = self.legs.partition_point(|(_, end, _)| *end < t_s);
        self.legs.get(i).copied()
    }

    /// The true pose at time `t_s` (held at the ends outside the motion).
    pub fn pose_at(&self, t_s: f64) -> Pose2 {
        if self.legs.is_empty() || t_s <= 0.0 || t_s.is_nan() {
            return self.start;
        }
        let Some((t0, t1, leg)) = self.leg_at(t_s) else {
            return self.end;
        };
        match leg {
            Leg::Turn { x, y, from, by } => {
                let f = if t1 > t0 {
                    ((t_s - t0) / (t1 - t0)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                Pose2::new(x, y, wrap_angle(from + by * f))
            }
            Leg::Straight {
                from,
                to,
                yaw,
                profile,
            } => {
                let f = (profile.distance_at(t_s - t0) / profile.length_m).clamp(0.0, 1.0);
                Pose2::new(
                    from[0] + (to[0] - from[0]) * f,
                    from[1] + (to[1] - from[1]) * f,
                    yaw,
                )
            }
        }
    }

    /// The vehicle's acceleration along its heading at `t_s`, m/s²
    /// (negative when braking; zero when it changes speed at once, turns
    /// on the spot or stands).
    pub fn accel_at(&self, t_s: f64) -> f64 {
        match self.leg_at(t_s) {
            Some((t0, _, Leg::Straight { profile, .. })) => profile.accel_at(t_s - t0),
            _ => 0.0,
        }
    }

    /// The vehicle's speed along its heading at `t_s`, m/s.
    pub fn speed_at(&self, t_s: f64) -> f64 {
        match self.leg_at(t_s) {
            Some((t0, _, Leg::Straight { profile, .. })) => profile.speed_at(t_s - t0),
            _ => 0.0,
        }
    }

    /// How long the motion takes, seconds.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// The path's length, metres.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Where the motion ends.
    pub fn end(&self) -> Pose2 {
        self.end
    }
}

fn check_positive(what: &'static str, value: f64) -> Result<(), DriveError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DriveError::NotPositive { what, value })
    }
}

fn first_heading(waypoints: &[[f64; 2]]) -> f64 {
    let first = waypoints[0];
    waypoints
        .iter()
        .find(|p| (p[0] - first[0]).hypot(p[1] - first[1]) > 1e-9)
        .map_or(0.0, |p| (p[1] - first[1]).atan2(p[0] - first[0]))
}

/// How the odometry errs.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct OdometryModel {
    /// Relative error of the distance travelled (0.01 = 1 % too long).
    pub scale_error: f64,
    /// Heading drift per metre travelled, radians.
    pub yaw_drift_rad_per_m: f64,
    /// Random heading error per metre, σ in radians (a random walk).
    pub yaw_noise_rad_per_sqrt_m: f64,
}

impl OdometryModel {
    /// True when the odometry is exact.
    pub fn is_exact(&self) -> bool {
        *self == OdometryModel::default()
    }
}

/// Odometry integrated from the true motion with the model's errors; the
/// noise is drawn per update from the seed, so a run is reproducible.
#[derive(Clone, Debug, PartialEq)]
pub struct Odometry {
    model: OdometryModel,
    seed: u64,
    step: u64,
    last_true: Pose2,
    pose: Pose2,
}

impl Odometry {
    /// Odometry that starts where the vehicle truly is.
    pub fn new(model: OdometryModel, seed: u64, start: Pose2) -> Odometry {
        Odometry {
            model,
            seed,
            step: 0,
            last_true: start,
            pose: start,
        }
    }

    /// Advances to the vehicle's new true pose and returns the odometry's.
    pub fn advance(&mut self, true_pose: Pose2) -> Pose2 {
        if self.model.is_exact() {
            self.last_true = true_pose;
            self.pose = true_pose;
            return true_pose;
        }
        let delta = self.last_true.inverse().compose(&true_pose);
        let dist = delta.x.hypot(delta.y);
        let noise = Purpose::Odometry.key(self.seed, self.step, 0).gaussian();
        let scale = 1.0 + self.model.scale_error;
        let yaw_error = self.model.yaw_drift_rad_per_m * dist
            + self.model.yaw_noise_rad_per_sqrt_m * dist.sqrt() * noise;
        let measured = Pose2::new(delta.x * scale, delta.y * scale, delta.yaw + yaw_error);
        self.pose = self.pose.compose(&measured);
        self.last_true = true_pose;
        self.step += 1;
        self.pose
    }

    /// The odometry's pose now.
    pub fn pose(&self) -> Pose2 {
        self.pose
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn a_straight_drive_is_at_speed_times_time() {
        let d = Drive::along(&[[0.0, 0.0], [10.0, 0.0]], 0.5, 1.0, None).unwrap();
        assert_eq!(d.duration_s(), 20.0);
        let p = d.pose_at(3.0);
        assert!((p.x - 1.5).abs() < 1e-12 && p.y == 0.0 && p.yaw == 0.0);
        assert_eq!(d.pose_at(99.0), Pose2::new(10.0, 0.0, 0.0));
    }

    #[test]
    fn corners_are_turned_on_the_spot() {
        let d = Drive::along(&[[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]], 1.0, FRAC_PI_2, None).unwrap();
        // 1 s straight, 1 s turning 90°, 2 s straight.
        assert!((d.duration_s() - 4.0).abs() < 1e-12);
        let mid_turn = d.pose_at(1.5);
        assert!((mid_turn.x - 1.0).abs() < 1e-12 && (mid_turn.yaw - FRAC_PI_2 / 2.0).abs() < 1e-12);
        let p = d.pose_at(3.0);
        assert!((p.x - 1.0).abs() < 1e-12 && (p.y - 1.0).abs() < 1e-12);
        assert!((d.length_m() - 3.0).abs() < 1e-12);
    }

    #[test]
    fn bad_paths_are_refused() {
        assert_eq!(Drive::along(&[], 1.0, 1.0, None), Err(DriveError::Empty));
        assert!(matches!(
            Drive::along(&[[0.0, 0.0]], 0.0, 1.0, None),
            Err(DriveError::NotPositive { .. })
        ));
        assert!(matches!(
            Drive::along(&[[0.0, 0.0], [f64::NAN, 1.0]], 1.0, 1.0, None),
            Err(DriveError::NotFinite { index: 1 })
        ));
    }

    #[test]
    fn exact_odometry_follows_the_truth_and_drift_accumulates() {
        let d = Drive::along(&[[0.0, 0.0], [10.0, 0.0]], 1.0, 1.0, None).unwrap();
        let mut exact = Odometry::new(OdometryModel::default(), 1, d.pose_at(0.0));
        let model = OdometryModel {
            scale_error: 0.02,
            yaw_drift_rad_per_m: 0.0,
            yaw_noise_rad_per_sqrt_m: 0.0,
        };
        let mut long = Odometry::new(model, 1, d.pose_at(0.0));
        for k in 1..=100 {
            let truth = d.pose_at(k as f64 * 0.1);
            assert_eq!(exact.advance(truth), truth);
            long.advance(truth);
        }
        // 2 % long over 10 m.
        assert!((long.pose().x - 10.2).abs() < 1e-9, "{:?}", long.pose());
    }

    #[test]
    fn an_accelerating_drive_follows_a_trapezoid_of_speed_and_a_short_leg_a_triangle() {
        // 10 m at 0.5 m/s, 0.5 m/s²: 1 s and 0.25 m to speed up, the same
        // to brake, 9.5 m cruising in 19 s: 21 s in all.
        let d = Drive::along_accelerating(&[[0.0, 0.0], [10.0, 0.0]], 0.5, 1.0, None, 0.5).unwrap();
        assert!((d.duration_s() - 21.0).abs() < 1e-12);
        assert!((d.pose_at(0.5).x - 0.0625).abs() < 1e-12);
        assert!((d.pose_at(1.0).x - 0.25).abs() < 1e-12);
        assert!((d.pose_at(11.0).x - 5.25).abs() < 1e-12);
        assert!((d.pose_at(20.5).x - (10.0 - 0.0625)).abs() < 1e-12);
        assert_eq!(d.accel_at(0.5), 0.5);
        assert_eq!(d.accel_at(10.0), 0.0);
        assert_eq!(d.accel_at(20.5), -0.5);
        assert!((d.speed_at(0.5) - 0.25).abs() < 1e-12);
        assert!((d.speed_at(10.0) - 0.5).abs() < 1e-12);
        // 0.2 m never reaches 0.5 m/s: the top is √(0.5 · 0.2) = 0.316 m/s,
        // reached after 0.632 s, the leg done in twice that.
        let short =
            Drive::along_accelerating(&[[0.0, 0.0], [0.2, 0.0]], 0.5, 1.0, None, 0.5).unwrap();
        let top = 0.1f64.sqrt();
        assert!((short.duration_s() - 2.0 * top / 0.5).abs() < 1e-12);
        assert!((short.pose_at(top / 0.5).x - 0.1).abs() < 1e-12);
        assert!(Drive::along_accelerating(&[[0.0, 0.0], [1.0, 0.0]], 0.5, 1.0, None, 0.0).is_err());
    }
}
