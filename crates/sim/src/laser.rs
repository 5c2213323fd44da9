//! The simulated LMS 200: one ray per value, at the value's own time and
//! sensor pose, through glass and off mirrors, quantised and noised as the
//! datasheet says.

use nalgebra::{Isometry3, Point3, Vector3};
use scan::{Beam, BeamTruth, HitTruth, Mount, Pose2, Reading, Scan, Units, Variant};

use crate::caster::{CastHit, Caster, Fan, GlassOutcome, schlick_reflectance};
use crate::rng::Purpose;

/// The range at which a surface of 10 % remission still returns an echo
/// (SICK: about 10 m). Weaker echoes reach shorter: the received power
/// falls with the remission over the range squared, so the limit is
/// `10 m · sqrt(remission / 0.1)`.
pub const RANGE_AT_10_PERCENT_M: f64 = 10.0;

/// How many times a beam may pass through or bounce off glass before it is
/// given up as lost.
pub const MAX_GLASS_EVENTS: u32 = 4;

/// The most values a scan holds (100° at 0.25°): their rays fit on the stack.
const MAX_VALUES: usize = 401;

/// The device's range errors.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct NoiseModel {
    /// Draw noise at all; off gives the quantised true range.
    pub enabled: bool,
    /// Statistical error of one shot (σ), metres.
    pub sigma_m: f64,
    /// Bound of the device's systematic error, metres. The error is fixed for
    /// a device (its seed) and varies smoothly with range, so it does not
    /// average out over shots of the same target.
    pub bias_max_m: f64,
}

impl NoiseModel {
    /// The datasheet's figures: mm mode σ = 5 mm with a systematic error
    /// within ±15 mm; cm mode σ = 10 mm within ±40 mm.
    pub fn datasheet(units: Units) -> NoiseModel {
        match units {
            Units::Mm => NoiseModel {
                enabled: true,
                sigma_m: 0.005,
                bias_max_m: 0.015,
            },
            Units::Cm => NoiseModel {
                enabled: true,
                sigma_m: 0.010,
                bias_max_m: 0.040,
            },
        }
    }

    /// No noise at all.
    pub fn off() -> NoiseModel {
        NoiseModel {
            enabled: false,
            sigma_m: 0.0,
            bias_max_m: 0.0,
        }
    }
}

/// Sunlight that dazzles the receiver when a beam looks into it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Sun {
    /// Direction to the sun in the world, unit length.
    pub direction: Vector3<f64>,
    /// Half-width of the dazzling cone around it, radians.
    pub half_width_rad: f64,
    /// Probability that a beam inside the cone reads dazzled (0x1FFE).
    pub probability: f64,
}

/// Everything that defines one simulated device on its mount.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct LaserConfig {
    /// Field and resolution.
    pub variant: Variant,
    /// Range units.
    pub units: Units,
    /// Where it sits on the vehicle.
    pub mount: Mount,
    /// The device's seed: its systematic error and every random draw.
    pub seed: u64,
    /// Range errors.
    pub noise: NoiseModel,
    /// Simulate glass (return, pass-through, mirror); off treats panes as opaque.
    pub glass: bool,
    /// Limit the range on dark surfaces.
    pub remission_limit: bool,
    /// Sunlight, if any.
    pub sun: Option<Sun>,
}

impl LaserConfig {
    /// A datasheet device at `mount`: noise on, glass on, no sun.
    pub fn new(variant: Variant, units: Units, mount: Mount, seed: u64) -> LaserConfig {
        LaserConfig {
            variant,
            units,
            mount,
            seed,
            noise: NoiseModel::datasheet(units),
            glass: true,
            remission_limit: true,
            sun: None,
        }
    }
}

/// The systematic error of one device: an offset plus a gentle ripple over
/// range, both drawn once from the device's seed and kept within the bound.
#[derive(Copy, Clone, Debug, PartialEq)]
struct DeviceBias {
    offset_m: f64,
    ripple_m: f64,
    phase_rad: f64,
}

/// The ripple's period over range.
const BIAS_RIPPLE_PERIOD_M: f64 = 2.7;

impl DeviceBias {
    fn draw(seed: u64, bound_m: f64) -> DeviceBias {
        let u = |sub| Purpose::Bias.key(seed, 0, 0).uniform(sub);
        DeviceBias {
            offset_m: (2.0 * u(0) - 1.0) * 0.75 * bound_m,
            ripple_m: u(1) * 0.2 * bound_m,
            phase_rad: u(2) * std::f64::consts::TAU,
        }
    }

    fn at(&self, range_m: f64) -> f64 {
        let ripple =
            (std::f64::consts::TAU * range_m / BIAS_RIPPLE_PERIOD_M + self.phase_rad).sin();
        self.offset_m + self.ripple_m * ripple
    }
}

/// The simulated LMS 200.
#[derive(Clone, Debug)]
pub struct Lms200Sim {
    config: LaserConfig,
    sensor_to_vehicle: Isometry3<f64>,
    bias: DeviceBias,
    directions: Vec<Vector3<f64>>,
}

/// The light's path for one beam, before the device turns it into a reading.
#[derive(Copy, Clone, Debug, PartialEq)]
struct Path {
    range_m: f64,
    truth: HitTruth,
    remission: f64,
}

impl Lms200Sim {
    /// A device with this configuration.
    pub fn new(config: LaserConfig) -> Lms200Sim {
        let variant = config.variant;
        Lms200Sim {
            sensor_to_vehicle: config.mount.sensor_to_vehicle(),
            bias: DeviceBias::draw(config.seed, config.noise.bias_max_m),
            directions: (0..variant.values())
                .map(|i| scan::beam_direction_sensor(variant.angle_rad(i)))
                .collect(),
            config,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &LaserConfig {
        &self.config
    }

    /// The device's systematic range error at `range_m` (zero with noise off).
    pub fn systematic_error_m(&self, range_m: f64) -> f64 {
        if self.config.noise.enabled {
            self.bias.at(range_m)
        } else {
            0.0
        }
    }

    /// The sensor's pose in the world for a vehicle at `vehicle`.
    pub fn sensor_pose(&self, vehicle: &Pose2) -> Isometry3<f64> {
        vehicle.to_isometry3() * self.sensor_to_vehicle
    }

    /// Measures scan `index`, starting at `t_start_s`, with the vehicle's true
    /// pose given by `pose_at(t)`. Every value is measured at its own time:
    /// the interlaced turns one after another, moving things moved to each
    /// turn's start. Fills `scan` in place (beams, truth, header); the
    /// caller sets `scan.motion`.
    pub fn measure<C: Caster>(
        &self,
        caster: &mut C,
        index: u64,
        t_start_s: f64,
        pose_at: &impl Fn(f64) -> Pose2,
        scan: &mut Scan,
    ) {
        let variant = self.config.variant;
        let n = variant.values();
        scan.reset(index, variant, self.config.units, t_start_s);
        scan.beams.resize(
            n,
            Beam {
                angle_rad: 0.0,
                t_s: t_start_s,
                reading: Reading::Invalid,
            },
        );
        scan.truth.resize(n, BeamTruth::default());
        let mut stack = [(Point3::origin(), Vector3::zeros()); MAX_VALUES];
        let mut heap = Vec::new();
        let rays = if n <= MAX_VALUES {
            &mut stack[..n]
        } else {
            heap.resize(n, (Point3::origin(), Vector3::zeros()));
            &mut heap[..]
        };
        let normal = self.beam_rays(t_start_s, pose_at, rays);
        if let Some(fan) = Fan::covering(rays, normal, self.config.units.max_range_m()) {
            caster.prepare_fan(&fan);
        }
        let turns = variant.resolution().turns();
        for turn in 0..turns {
            caster.set_time(t_start_s + variant.turn_start_offset_s(turn));
            for i in (turn..n).step_by(turns) {
                let (reading, truth) = self.measure_beam(caster, &rays[i], index, i);
                scan.beams[i] = Beam {
                    angle_rad: variant.angle_rad(i),
                    t_s: t_start_s + variant.beam_time_offset_s(i),
                    reading,
                };
                scan.truth[i] = truth;
            }
        }
    }

    /// Every beam's ray in the world (origin, unit direction), each from the
    /// sensor's pose at the beam's own time; returns the scan plane's normal
    /// at the first beam. A pose repeated from one beam to the next is
    /// turned into the sensor's pose once.
    fn beam_rays(
        &self,
        t_start_s: f64,
        pose_at: &impl Fn(f64) -> Pose2,
        rays: &mut [(Point3<f64>, Vector3<f64>)],
    ) -> Vector3<f64> {
        let variant = self.config.variant;
        let mut last: Option<(Pose2, Isometry3<f64>)> = None;
        let mut normal = Vector3::z();
        for (i, ray) in rays.iter_mut().enumerate() {
            let pose = pose_at(t_start_s + variant.beam_time_offset_s(i));
            let sensor = match last {
                Some((p, sensor)) if p == pose => sensor,
                _ => {
                    let sensor = self.sensor_pose(&pose);
                    if last.is_none() {
                        normal = sensor * Vector3::z();
                    }
                    last = Some((pose, sensor));
                    sensor
                }
            };
            *ray = (sensor * Point3::origin(), sensor * self.directions[i]);
        }
        normal
    }

    /// One value: the beam's path through the scene, then the device's
    /// limits, noise and quantisation.
    fn measure_beam<C: Caster>(
        &self,
        caster: &C,
        ray: &(Point3<f64>, Vector3<f64>),
        index: u64,
        beam: usize,
    ) -> (Reading, BeamTruth) {
        let (origin, dir) = *ray;
        let max_range = self.config.units.max_range_m();
        let path = self.trace(caster, origin, dir, max_range, index, beam);
        let truth = BeamTruth {
            hit: path.map_or(HitTruth::Nothing, |p| p.truth),
            range_m: path.map(|p| p.range_m),
        };
        if self.dazzled(&dir, index, beam) {
            return (Reading::Dazzled, truth);
        }
        let Some(path) = path.filter(|p| self.echoes(p)) else {
            return (Reading::NoEcho, truth);
        };
        let sensed = path.range_m + self.range_error_m(path.range_m, index, beam);
        let reading = self
            .config
            .units
            .quantise(sensed)
            .map_or(Reading::NoEcho, Reading::Range);
        (reading, truth)
    }

    /// Follows the light from the sensor until a surface returns it (or it is
    /// lost): glass may return it, let it through or mirror it.
    fn trace<C: Caster>(
        &self,
        caster: &C,
        mut origin: Point3<f64>,
        mut dir: Vector3<f64>,
        max_range: f64,
        index: u64,
        beam: usize,
    ) -> Option<Path> {
        let mut travelled = 0.0;
        let mut exclude = None;
        // The echo comes back the way the light went: through each pane
        // again (a share 1 − R passes) or off it again (a share R returns).
        let mut echo_share = 1.0;
        for event in 0..=MAX_GLASS_EVENTS {
            let hit: CastHit<C::Key> =
                caster.cast(&origin, &dir, max_range - travelled, exclude)?;
            let range_m = travelled + hit.range_m;
            // The angle of incidence matters only to glass (worked out there
            // alone: an acos per beam is a tenth of a beam's cost).
            let (outcome, incidence) = match hit.optics.glass {
                Some(glass) if self.config.glass && event < MAX_GLASS_EVENTS => {
                    let incidence = (-dir.dot(&hit.normal)).clamp(-1.0, 1.0).acos();
                    let u = Purpose::Glass
                        .key(self.config.seed, index, beam as u64)
                        .uniform(u64::from(event));
                    (glass.outcome(incidence, u), incidence)
                }
                _ => (GlassOutcome::Return, 0.0),
            };
            match outcome {
                GlassOutcome::Return => {
                    return Some(Path {
                        range_m,
                        truth: hit.truth,
                        remission: hit.optics.remission * echo_share,
                    });
                }
                GlassOutcome::Transmit => echo_share *= 1.0 - schlick_reflectance(incidence),
                GlassOutcome::Mirror => {
                    echo_share *= schlick_reflectance(incidence);
                    dir -= 2.0 * dir.dot(&hit.normal) * hit.normal;
                }
            }
            travelled = range_m;
            origin = hit.point;
            exclude = Some(hit.key);
        }
        None
    }

    /// Whether the echo is strong enough to be seen: dark surfaces return
    /// only from nearer, and an echo seen through glass or in it is weakened
    /// by the pane on its way back (the path's remission carries that).
    fn echoes(&self, path: &Path) -> bool {
        if !self.config.remission_limit {
            return true;
        }
        let limit = RANGE_AT_10_PERCENT_M * (path.remission.max(0.0) / 0.1).sqrt();
        path.range_m <= limit
    }

    fn dazzled(&self, dir: &Vector3<f64>, index: u64, beam: usize) -> bool {
        let Some(sun) = self.config.sun else {
            return false;
        };
        let cos = dir.dot(&sun.direction) / sun.direction.norm().max(1e-12);
        cos >= sun.half_width_rad.cos()
            && Purpose::Dazzle
                .key(self.config.seed, index, beam as u64)
                .uniform(0)
                < sun.probability
    }

    fn range_error_m(&self, range_m: f64, index: u64, beam: usize) -> f64 {
        let noise = &self.config.noise;
        if !noise.enabled {
            return 0.0;
        }
        let shot = noise.sigma_m
            * Purpose::RangeNoise
                .key(self.config.seed, index, beam as u64)
                .gaussian();
        self.bias.at(range_m) + shot
    }
}
