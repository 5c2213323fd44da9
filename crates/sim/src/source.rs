//! The simulator as a scan source: a device on a vehicle driving through a
//! scene, one full scan after another at the mirror's rate.

use std::convert::Infallible;

use scan::{Motion, Pose2, Scan, ScanSource, StampedPose, Units, Variant};

use crate::attitude::{AttitudeModel, Ground, ImuModel, Stance};
use crate::caster::Caster;
use crate::course::Course;
use crate::drive::{Odometry, OdometryModel};
use crate::laser::{LaserConfig, Lms200Sim};
use crate::steer::Command;

/// Scans of a simulated LMS 200 on a vehicle following a [`Course`]: a
/// [`Drive`](crate::Drive) planned beforehand or a [`Steered`](crate::Steered)
/// vehicle commanded as it goes ([`SimSource::command`]).
///
/// Scan k starts at k times the scan duration (26.64 ms at 0.5°): the device
/// streams every scan, as in its continuous mode. The stream ends with the
/// last scan that starts before the end time (by default when the drive
/// ends). Each scan's `motion` is the vehicle's odometry at the scan's start
/// and end; the true pose is [`SimSource::true_pose_at`]. The body leans
/// as its [`AttitudeModel`] says (rigid unless set with
/// [`SimSource::with_attitude`]), and with an IMU
/// ([`SimSource::with_imu`]) each scan carries the attitude it measured.
#[derive(Clone, Debug)]
pub struct SimSource<C> {
    caster: C,
    laser: Lms200Sim,
    course: Course,
    odometry: Odometry,
    odometry_at_next: StampedPose,
    next_index: u64,
    end_s: f64,
    attitude: AttitudeModel,
    imu: Option<ImuModel>,
    ground: Option<Ground>,
}

impl<C: Caster> SimSource<C> {
    /// A device configured by `laser` riding along `course` (a
    /// [`Drive`](crate::Drive) or a [`Steered`](crate::Steered) vehicle)
    /// through `caster`'s scene, with odometry erring as `odometry` says
    /// (seeded by the laser's seed), streaming until `end_s` (default: a
    /// drive's end; a steered vehicle's start, so give one).
    pub fn new(
        caster: C,
        laser: LaserConfig,
        course: impl Into<Course>,
        odometry: OdometryModel,
        end_s: Option<f64>,
    ) -> SimSource<C> {
        let course = course.into();
        let start = course.pose_at(0.0);
        let planned_end = match &course {
            Course::Planned(d) => d.duration_s(),
            Course::Steered(_) => 0.0,
        };
        SimSource {
            caster,
            end_s: end_s.unwrap_or(planned_end),
            odometry: Odometry::new(odometry, laser.seed, start),
            odometry_at_next: StampedPose {
                t_s: 0.0,
                pose: start,
            },
            laser: Lms200Sim::new(laser),
            course,
            next_index: 0,
            attitude: AttitudeModel::RIGID,
            imu: None,
            ground: None,
        }
    }

    /// The same source on a floor that may slope and step: the body's
    /// height, pitch and roll follow the floor under its wheels (`None`:
    /// a flat floor at z = 0).
    pub fn with_ground(mut self, ground: Option<Ground>) -> SimSource<C> {
        self.ground = ground;
        self
    }

    /// The body's true stance at `t_s`: on the floor under its wheels,
    /// leaning with its acceleration.
    pub fn true_stance_at(&self, t_s: f64) -> Stance {
        stance_at(&self.course, self.ground.as_ref(), &self.attitude, t_s)
    }

    /// The same source with a body that leans as `model` says.
    pub fn with_attitude(mut self, model: AttitudeModel) -> SimSource<C> {
        self.attitude = model;
        self
    }

    /// The same source with an IMU that reports the body's pitch and roll
    /// in every scan (`None`: none, the mapper takes the body as level).
    pub fn with_imu(mut self, imu: Option<ImuModel>) -> SimSource<C> {
        self.imu = imu;
        self
    }

    /// The body's true attitude at `t_s`: the floor's under its wheels
    /// and its lean with its acceleration.
    pub fn true_attitude_at(&self, t_s: f64) -> scan::Attitude {
        self.true_stance_at(t_s).attitude
    }

    /// The scene.
    pub fn caster(&self) -> &C {
        &self.caster
    }

    /// The scene, taken back.
    pub fn into_caster(self) -> C {
        self.caster
    }

    /// The simulated device.
    pub fn laser(&self) -> &Lms200Sim {
        &self.laser
    }

    /// The vehicle's motion.
    pub fn course(&self) -> &Course {
        &self.course
    }

    /// Where the vehicle truly is at `t_s` (steered: as far as it drove).
    pub fn true_pose_at(&self, t_s: f64) -> Pose2 {
        self.course.pose_at(t_s)
    }

    /// Sets how walking person `o` has made way for the robot, from the
    /// next scan on (see [`Caster::set_detour`]).
    pub fn set_detour(&mut self, o: world::ObstacleIndex, detour: world::Detour) {
        self.caster.set_detour(o, detour);
    }

    /// Commands a steered vehicle from now (the end of the last scan), as
    /// a controller that has just read the map would; a planned drive
    /// takes no command (`false`).
    pub fn command(&mut self, command: Command) -> bool {
        let now = self.next_start_s();
        self.course.advance_to(now);
        self.course.command(command)
    }

    /// When the stream ends.
    pub fn end_s(&self) -> f64 {
        self.end_s
    }

    /// Changes the device's variant and units from the next scan on, as a
    /// host's configuration command would.
    pub fn set_format(&mut self, variant: Variant, units: Units) {
        let mut config = *self.laser.config();
        config.variant = variant;
        config.units = units;
        self.laser = Lms200Sim::new(config);
    }

    /// Moves the stream on to `t_s` without scanning: the next scan starts
    /// then (the odometry follows the vehicle there).
    pub fn skip_to(&mut self, t_s: f64) {
        self.course.advance_to(t_s);
        let pose = self.odometry.advance(self.course.pose_at(t_s));
        self.odometry_at_next = StampedPose { t_s, pose };
    }

    /// The number of scans streamed so far.
    pub fn scans_done(&self) -> u64 {
        self.next_index
    }

    /// When the next scan starts. Scans follow each other without a gap, so
    /// after a change of variant the next one starts where the last ended.
    fn next_start_s(&self) -> f64 {
        self.odometry_at_next.t_s
    }
}

impl<C: Caster> ScanSource for SimSource<C> {
    type Error = Infallible;

    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Infallible> {
        let t_start = self.next_start_s();
        if t_start > self.end_s + 1e-9 {
            let (variant, units) = self.format();
            scan.reset(self.next_index, variant, units, t_start);
            return Ok(false);
        }
        let t_end = t_start + self.laser.config().variant.scan_duration_s();
        self.course.advance_to(t_end);
        let (course, ground, attitude) = (&self.course, self.ground.as_ref(), &self.attitude);
        self.laser.measure_tilted(
            &mut self.caster,
            self.next_index,
            t_start,
            &|t| stance_at(course, ground, attitude, t),
            scan,
        );
        scan.attitude = self.imu.map(|imu| {
            let t_mid = 0.5 * (t_start + t_end);
            let truth = self.true_attitude_at(t_mid);
            imu.measure(truth, self.laser.config().seed, (self.next_index, t_mid))
        });
        let end = StampedPose {
            t_s: t_end,
            pose: self.odometry.advance(self.course.pose_at(t_end)),
        };
        scan.motion = Motion {
            start: self.odometry_at_next,
            end,
        };
        self.odometry_at_next = end;
        self.next_index += 1;
        Ok(true)
    }

    fn format(&self) -> (Variant, Units) {
        let config = self.laser.config();
        (config.variant, config.units)
    }
}

/// The body's stance at `t_s` on `course`: on `ground` (level at z = 0
/// when none), its pitch and roll there plus its lean with its acceleration.
fn stance_at(course: &Course, ground: Option<&Ground>, lean: &AttitudeModel, t_s: f64) -> Stance {
    let pose = course.pose_at(t_s);
    let mut stance = ground.map_or_else(|| Stance::level(pose), |g| g.stance(pose));
    let leaning = lean.at(course, t_s);
    stance.attitude.pitch_rad += leaning.pitch_rad;
    stance.attitude.roll_rad += leaning.roll_rad;
    stance
}
