//! The simulator as a scan source: a device on a vehicle driving through a
//! scene, one full scan after another at the mirror's rate.

use std::convert::Infallible;

use scan::{Motion, Pose2, Scan, ScanSource, StampedPose, Units, Variant};

use crate::attitude::{AttitudeModel, Ground, ImuModel, Stance};
use crate::caster::Caster;
use crate::drive::{Drive, Odometry, OdometryModel};
use crate::laser::{LaserConfig, Lms200Sim};

/// Scans of a simulated LMS 200 on a vehicle following a [`Drive`].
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
    drive: Drive,
    odometry: Odometry,
    odometry_at_next: StampedPose,
    next_index: u64,
    end_s: f64,
    attitude: AttitudeModel,
    imu: Option<ImuModel>,
    ground: Option<Ground>,
}

impl<C: Caster> SimSource<C> {
    /// A device configured by `laser` riding along `drive` through `caster`'s
    /// scene, with odometry erring as `odometry` says (seeded by the laser's
    /// seed), streaming until `end_s` (default: the drive's end).
    pub fn new(
        caster: C,
        laser: LaserConfig,
        drive: Drive,
        odometry: OdometryModel,
        end_s: Option<f64>,
    ) -> SimSource<C> {
        let start = drive.pose_at(0.0);
        SimSource {
            caster,
            end_s: end_s.unwrap_or(drive.duration_s()),
            odometry: Odometry::new(odometry, laser.seed, start),
            odometry_at_next: StampedPose {
                t_s: 0.0,
                pose: start,
            },
            laser: Lms200Sim::new(laser),
            drive,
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
        stance_at(&self.drive, self.ground.as_ref(), &self.attitude, t_s)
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
    pub fn drive(&self) -> &Drive {
        &self.drive
    }

    /// Where the vehicle truly is at `t_s`.
    pub fn true_pose_at(&self, t_s: f64) -> Pose2 {
        self.drive.pose_at(t_s)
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
        let pose = self.odometry.advance(self.drive.pose_at(t_s));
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
        let (drive, ground, attitude) = (&self.drive, self.ground.as_ref(), &self.attitude);
        self.laser.measure_tilted(
            &mut self.caster,
            self.next_index,
            t_start,
            &|t| stance_at(drive, ground, attitude, t),
            scan,
        );
        let t_end = t_start + self.laser.config().variant.scan_duration_s();
        scan.attitude = self.imu.map(|imu| {
            let t_mid = 0.5 * (t_start + t_end);
            let truth = self.true_attitude_at(t_mid);
            imu.measure(truth, self.laser.config().seed, (self.next_index, t_mid))
        });
        let end = StampedPose {
            t_s: t_end,
            pose: self.odometry.advance(self.drive.pose_at(t_end)),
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

/// The body's stance at `t_s` on `drive`: on `ground` (level at z = 0 when
/// none), its pitch and roll there plus its lean with its acceleration.
fn stance_at(drive: &Drive, ground: Option<&Ground>, lean: &AttitudeModel, t_s: f64) -> Stance {
    let pose = drive.pose_at(t_s);
    let mut stance = ground.map_or_else(|| Stance::level(pose), |g| g.stance(pose));
    let leaning = lean.at(drive, t_s);
    stance.attitude.pitch_rad += leaning.pitch_rad;
    stance.attitude.roll_rad += leaning.roll_rad;
    stance
}
