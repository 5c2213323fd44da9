//! A scenario's `[errors]`: how the real mount and robot differ from what
//! the mapper is told, drawn per trial.

use draw::Key;
use scan::Mount;
use sim::{AttitudeModel, EchoModel, ImuModel, LMS200_DIVERGENCE_RAD, TYPICAL_PITCH_DEG_PER_MPS2};
use tomlread::{Check, Table, Value};

/// One error of the mount: a fixed offset, or drawn per trial uniformly
/// within ±`max` or from a Gaussian of σ `sigma` (SI units: radians or metres).
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Offset {
    /// The same offset in every trial.
    Fixed(f64),
    /// Uniform within ±this, drawn per trial.
    Within(f64),
    /// Gaussian with this σ, drawn per trial.
    Sigma(f64),
}

impl Offset {
    /// No error.
    pub const NONE: Offset = Offset::Fixed(0.0);

    /// The offset of trial `trial` (its draws keyed by `key`).
    pub fn draw(&self, key: Key) -> f64 {
        match *self {
            Offset::Fixed(v) => v,
            Offset::Within(max) => (2.0 * key.uniform(0) - 1.0) * max,
            Offset::Sigma(sigma) => sigma * key.gaussian(),
        }
    }

    /// The largest offset it can give in absolute value (3σ for a Gaussian).
    pub fn bound(&self) -> f64 {
        match *self {
            Offset::Fixed(v) => v.abs(),
            Offset::Within(max) => max,
            Offset::Sigma(sigma) => 3.0 * sigma,
        }
    }
}

/// How the true mount differs from the nominal one the mapper is told.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MountErrors {
    /// Extra downward tilt, radians.
    pub tilt: Offset,
    /// Extra roll, radians.
    pub roll: Offset,
    /// Extra yaw, radians.
    pub yaw: Offset,
    /// Extra height, metres.
    pub height: Offset,
    /// Extra forward offset, metres.
    pub forward: Offset,
}

impl MountErrors {
    /// None: the scanner sits where the mapper believes.
    pub const NONE: MountErrors = MountErrors {
        tilt: Offset::NONE,
        roll: Offset::NONE,
        yaw: Offset::NONE,
        height: Offset::NONE,
        forward: Offset::NONE,
    };
}

/// The true mount's offsets from the nominal one in one trial.
#[derive(Copy, Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MountOffsets {
    /// Extra downward tilt, degrees.
    pub tilt_deg: f64,
    /// Extra roll, degrees.
    pub roll_deg: f64,
    /// Extra yaw, degrees.
    pub yaw_deg: f64,
    /// Extra height, metres.
    pub height_m: f64,
    /// Extra forward offset, metres.
    pub forward_m: f64,
}

impl MountOffsets {
    /// `nominal` moved by these offsets.
    pub fn moved(&self, nominal: &Mount) -> Mount {
        Mount {
            tilt_rad: nominal.tilt_rad + self.tilt_deg.to_radians(),
            roll_rad: nominal.roll_rad + self.roll_deg.to_radians(),
            yaw_rad: nominal.yaw_rad + self.yaw_deg.to_radians(),
            height_m: nominal.height_m + self.height_m,
            forward_m: nominal.forward_m + self.forward_m,
            lateral_m: nominal.lateral_m,
        }
    }
}

/// A scenario's errors: the mount's calibration, the body's attitude, the
/// IMU, the beam.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ErrorSpec {
    /// No errors at all: the true mount is the nominal one, the body never
    /// leans, and the beams are thin rays answered as at normal incidence.
    pub ideal: bool,
    /// The mount's offsets.
    pub mount: MountErrors,
    /// How the body leans with the vehicle's accelerations.
    pub attitude: AttitudeModel,
    /// An IMU the mapper uses, if any.
    pub imu: Option<ImuModel>,
    /// The beam's full divergence, radians.
    pub divergence_rad: f64,
    /// Which trial this run is: the per-trial draws are keyed by it.
    pub trial: u64,
}

/// The default IMU error, degrees (σ): an estimate for a MEMS IMU's
/// pitch and roll at standstill and slow driving.
pub const DEFAULT_IMU_SIGMA_DEG: f64 = 0.1;

/// How long the default IMU's error takes to change, seconds: the time
/// constant over which a complementary or Kalman attitude filter lets
/// its accelerometer correct its gyro (about a second in common
/// configurations), so that scans a fraction of it apart share their
/// error.
pub const DEFAULT_IMU_CORRELATION_S: f64 = 1.0;

impl ErrorSpec {
    /// Realistic defaults: the mount as calibrated (no offsets), the body
    /// leaning [`TYPICAL_PITCH_DEG_PER_MPS2`], no IMU, the LMS 200's beam.
    pub fn realistic() -> ErrorSpec {
        ErrorSpec {
            ideal: false,
            mount: MountErrors::NONE,
            attitude: AttitudeModel::typical(),
            imu: None,
            divergence_rad: LMS200_DIVERGENCE_RAD,
            trial: 0,
        }
    }

    /// The seed of the simulated device in this trial: the scenario's own
    /// in trial 0, another for each later trial (each trial a device of
    /// its own: its systematic error and its noise drawn afresh).
    pub fn device_seed(&self, seed: u64) -> u64 {
        if self.trial == 0 {
            seed
        } else {
            Key::new(seed, (self.trial, 0), PURPOSE_DEVICE).bits(0)
        }
    }

    /// The true mount's offsets in this trial (none when ideal).
    pub fn offsets(&self, seed: u64) -> MountOffsets {
        if self.ideal {
            return MountOffsets::default();
        }
        let key = |field: u64| Key::new(seed, (self.trial, field), PURPOSE_MOUNT);
        let m = &self.mount;
        MountOffsets {
            tilt_deg: m.tilt.draw(key(0)).to_degrees(),
            roll_deg: m.roll.draw(key(1)).to_degrees(),
            yaw_deg: m.yaw.draw(key(2)).to_degrees(),
            height_m: m.height.draw(key(3)),
            forward_m: m.forward.draw(key(4)),
        }
    }

    /// The true mount in this trial: `nominal` moved by [`ErrorSpec::offsets`]
    /// (kept at least a millimetre above the floor).
    pub fn true_mount(&self, nominal: &Mount, seed: u64) -> Mount {
        let mount = self.offsets(seed).moved(nominal);
        Mount {
            height_m: mount.height_m.max(1e-3),
            ..mount
        }
    }

    /// The beam the device has.
    pub fn echo_model(&self) -> EchoModel {
        EchoModel::chosen(self.ideal, self.divergence_rad)
    }

    /// How the body leans (rigid when ideal).
    pub fn attitude_model(&self) -> AttitudeModel {
        if self.ideal {
            AttitudeModel::RIGID
        } else {
            self.attitude
        }
    }

    /// What the report says of these errors.
    pub fn report(&self, seed: u64) -> crate::report::ErrorsReport {
        crate::report::ErrorsReport {
            ideal: self.ideal,
            trial: self.trial,
            device_seed: self.device_seed(seed),
            mount_offset: self.offsets(seed),
            pitch_deg_per_mps2: self.attitude_model().pitch_rad_per_mps2.to_degrees(),
            imu: self.imu_model().is_some(),
            divergence_mrad: self.echo_model().divergence_rad * 1e3,
        }
    }

    /// The IMU the mapper uses (none when ideal: the body is level).
    pub fn imu_model(&self) -> Option<ImuModel> {
        if self.ideal { None } else { self.imu }
    }
}

/// The draw purpose of mount errors (apart from the simulator's).
const PURPOSE_MOUNT: u64 = 101;
/// The draw purpose of a later trial's device seed.
const PURPOSE_DEVICE: u64 = 102;

/// Reads `[errors]` (all keys optional).
pub(crate) fn read_errors(top: &Table) -> Option<ErrorSpec> {
    let mut spec = ErrorSpec::realistic();
    let Some(t) = top.opt_table("errors", "[errors]") else {
        return Some(spec);
    };
    spec.ideal = t.bool_or("ideal", false);
    let degrees = |key: &str, bound: f64| read_offset(&t, key, bound, true);
    let metres = |key: &str, bound: f64| read_offset(&t, key, bound, false);
    spec.mount = MountErrors {
        tilt: degrees("tilt_deg", 30.0),
        roll: degrees("roll_deg", 30.0),
        yaw: degrees("yaw_deg", 30.0),
        height: metres("height_m", 1.0),
        forward: metres("forward_m", 1.0),
    };
    let per_accel = Check::range(0.0, 10.0);
    spec.attitude = AttitudeModel {
        pitch_rad_per_mps2: t
            .f64_or("pitch_deg_per_mps2", TYPICAL_PITCH_DEG_PER_MPS2, per_accel)
            .to_radians(),
        roll_rad_per_mps2: t
            .f64_or("roll_deg_per_mps2", TYPICAL_PITCH_DEG_PER_MPS2, per_accel)
            .to_radians(),
    };
    let imu = t.bool_or("imu", false);
    let imu_sigma = t.f64_or(
        "imu_sigma_deg",
        DEFAULT_IMU_SIGMA_DEG,
        Check::range(0.0, 10.0),
    );
    let imu_correlation = t.f64_or(
        "imu_correlation_s",
        DEFAULT_IMU_CORRELATION_S,
        Check::range(0.0, 3600.0),
    );
    spec.imu = imu.then(|| ImuModel {
        sigma_rad: imu_sigma.to_radians(),
        correlation_s: imu_correlation,
    });
    spec.divergence_rad = t.f64_or("divergence_mrad", 4.4, Check::range(0.0, 100.0)) * 1e-3;
    t.finish();
    Some(spec)
}

/// One offset: a number (fixed), `{ max = .. }` or `{ sigma = .. }`,
/// within ±`bound` (degrees when `angle`, converted to radians).
fn read_offset(t: &Table, key: &str, bound: f64, angle: bool) -> Offset {
    let unit = |v: f64| if angle { v.to_radians() } else { v };
    let Some(value) = t.get(key) else {
        return Offset::NONE;
    };
    if value.type_name() != "table" {
        return value
            .f64(Check::range(-bound, bound))
            .map_or(Offset::NONE, |v| Offset::Fixed(unit(v)));
    }
    read_drawn(&value, key, bound).map_or(Offset::NONE, |(sigma, v)| {
        if sigma {
            Offset::Sigma(unit(v))
        } else {
            Offset::Within(unit(v))
        }
    })
}

/// `{ max = .. }` or `{ sigma = .. }`: (is σ, value).
fn read_drawn(value: &Value, key: &str, bound: f64) -> Option<(bool, f64)> {
    let table = value.table(format!("`{key}` of [errors]"))?;
    let check = Check::range(0.0, bound);
    let max = table.opt_f64("max", check);
    let sigma = table.opt_f64("sigma", check);
    let drawn = match (max, sigma) {
        (Some(m), None) => Some((false, m)),
        (None, Some(s)) => Some((true, s)),
        (Some(_), Some(_)) => {
            table.error(format!("`{key}` takes `max` or `sigma`, not both"));
            None
        }
        (None, None) => {
            table.error(format!(
                "`{key}` needs `max` (uniform within ±max) or `sigma`"
            ));
            None
        }
    };
    table.finish();
    drawn
}
