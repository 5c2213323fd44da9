//! The simulated LMS 200: one ray per value, at the value's own time and
//! sensor pose, through glass and off mirrors, quantised and noised as the
//! datasheet says.

use nalgebra::{Isometry3, Point3, Vector3};
use scan::{Beam, BeamTruth, HitTruth, Mount, Pose2, Reading, Scan, Units, Variant};

use crate::attitude::Stance;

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

/// How a beam meets what it hits: its spot and the device's echo logic.
///
/// The LMS 200's beam is a narrow cone, not a line: its spot grows with
/// the beam's divergence (4.4 mrad: 2.2 cm across at 5 m, half the 4.4 cm
/// between 0.5° beams there). The spot is sampled by [`SPOT_RAYS`]
/// sub-rays, the centre and four on its rim (in and across the scan
/// plane), weighted as a coarse quadrature of a round Gaussian spot. Each
/// sub-ray's echo is its share of the light times what its surface
/// returns towards the sensor over the range squared. The device reads the
/// first echo strong enough: echoes whose depths lie within one pulse
/// length of each other merge into one pulse, which reads at their
/// strength-weighted mean range (a *mixed* range where they come from two
/// surfaces); a merged echo too weak is passed over for the next.
///
/// What a surface returns: its remission times `(1 − s) cos φ + s ·
/// exp(−(φ / 5°)²)` at incidence φ, for a specular share `s` (a matt
/// surface follows Lambert's cosine law; a glossy one sends its specular
/// part back only near the normal, so at grazing incidence a polished
/// floor answers with its diffuse part alone).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct EchoModel {
    /// Sample the beam's spot with sub-rays; off: one thin ray per value.
    pub footprint: bool,
    /// The beam's full divergence, radians.
    pub divergence_rad: f64,
    /// Echoes nearer each other than this (in range) merge into one, metres.
    pub pulse_depth_m: f64,
    /// The echo falls with the angle of incidence; off: every surface
    /// answers as at normal incidence.
    pub incidence: bool,
}

/// The LMS 200's divergence, radians (0.25°: SICK's LMS 200 technical
/// description gives a spot of about 2.2 cm at 5 m, growing linearly).
pub const LMS200_DIVERGENCE_RAD: f64 = 0.0044;

/// How far apart in range two echoes may be and still merge, metres: half
/// the light's travel during the device's pulse (about 3.3 ns, an estimate:
/// SICK publishes no pulse length for the LMS 200).
pub const LMS200_PULSE_DEPTH_M: f64 = 0.5;

/// Sub-rays per beam when the footprint is on: the spot's centre and four
/// points on its rim.
pub const SPOT_RAYS: usize = 5;

/// The weight of the centre sub-ray; each rim sub-ray has a quarter of the rest.
const SPOT_CENTRE_WEIGHT: f64 = 0.4;

/// The specular lobe's angular width, radians (5°).
const SPECULAR_WIDTH_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// The echo strength (remission over range squared) of a 10 % surface at
/// 10 m: the weakest echo the device detects.
const WEAKEST_ECHO: f64 = 0.1 / (RANGE_AT_10_PERCENT_M * RANGE_AT_10_PERCENT_M);

/// A merged echo counts as mixing two surfaces when its members' ranges
/// spread over more than this, metres.
const MIXED_SPREAD_M: f64 = 0.01;

/// How much of a glass pane's answer is drawn afresh per shot; the rest is
/// fixed by where on the pane and at what angle the beam meets it.
const GLASS_SHOT_SHARE: f64 = 0.1;

/// The size of the cells of a pane that answer alike, metres.
const GLASS_CELL_M: f64 = 0.05;

/// How near its normal a mirror must be met to flash the beam straight
/// back to the sensor, radians: half the beam's divergence (the spot's
/// own spread) and a little for the mirror's flatness, 0.5°.
pub const MIRROR_HEAD_ON_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// What a mirror met head on returns, as a remission per unit of its
/// reflectance: the beam comes back whole, like a retro-reflector's.
const MIRROR_HEAD_ON_REMISSION: f64 = 2.5;

/// The width of the incidence bins that answer alike, radians (1°).
const GLASS_ANGLE_BIN_RAD: f64 = std::f64::consts::PI / 180.0;

impl EchoModel {
    /// The real device: a spot of 4.4 mrad, echoes merging within half a
    /// metre, falling with incidence.
    pub const LMS200: EchoModel = EchoModel {
        footprint: true,
        divergence_rad: LMS200_DIVERGENCE_RAD,
        pulse_depth_m: LMS200_PULSE_DEPTH_M,
        incidence: true,
    };

    /// Thin rays that every surface answers as at normal incidence.
    pub const IDEAL: EchoModel = EchoModel {
        footprint: false,
        divergence_rad: 0.0,
        pulse_depth_m: 0.0,
        incidence: false,
    };

    /// Thin rays when `ideal`, else the LMS 200's beam with a divergence of
    /// `divergence_rad`.
    pub fn chosen(ideal: bool, divergence_rad: f64) -> EchoModel {
        if ideal {
            EchoModel::IDEAL
        } else {
            EchoModel {
                divergence_rad,
                ..EchoModel::LMS200
            }
        }
    }

    /// What a surface of specular share `specular` returns at incidence
    /// cosine `cos_incidence`, as a share of its remission.
    pub fn surface_return(&self, specular: f64, cos_incidence: f64) -> f64 {
        if !self.incidence {
            return 1.0;
        }
        let cos = cos_incidence.clamp(0.0, 1.0);
        let phi = cos.acos();
        (1.0 - specular) * cos + specular * (-(phi / SPECULAR_WIDTH_RAD).powi(2)).exp()
    }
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
    /// Simulate glass (return, pass-through, mirror) and mirrors; off treats
    /// panes and mirrors as opaque.
    pub glass: bool,
    /// Limit the range on dark surfaces.
    pub remission_limit: bool,
    /// Sunlight, if any.
    pub sun: Option<Sun>,
    /// The beam's spot and the echo logic.
    pub echo: EchoModel,
}

impl LaserConfig {
    /// A datasheet device at `mount`: noise on, glass on, the real beam
    /// ([`EchoModel::LMS200`]), no sun.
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
            echo: EchoModel::LMS200,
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

/// The light's path for one (sub-)ray, before the device turns it into a
/// reading: how far it went, what returned it, and the echo's strength
/// (remission, the surface's return at its incidence and the panes' losses
/// on the way, over the range squared, times the sub-ray's share).
#[derive(Copy, Clone, Debug, PartialEq)]
struct Path<K> {
    range_m: f64,
    truth: HitTruth,
    strength: f64,
    key: K,
}

/// What the device makes of a beam's echoes: the range it reads (noise
/// free), what returned the strongest part, whether two surfaces mixed,
/// and the strength relative to the weakest detected.
#[derive(Copy, Clone, Debug, PartialEq)]
struct Echo {
    range_m: f64,
    truth: HitTruth,
    mixed: bool,
    relative: f64,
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
    /// pose given by `pose_at(t)`, level. Every value is measured at its own
    /// time: the interlaced turns one after another, moving things moved to
    /// each turn's start. Fills `scan` in place (beams, truth, header); the
    /// caller sets `scan.motion`.
    pub fn measure<C: Caster>(
        &self,
        caster: &mut C,
        index: u64,
        t_start_s: f64,
        pose_at: &impl Fn(f64) -> Pose2,
        scan: &mut Scan,
    ) {
        self.measure_tilted(
            caster,
            index,
            t_start_s,
            &|t| Stance::level(pose_at(t)),
            scan,
        );
    }

    /// [`Lms200Sim::measure`] from a vehicle whose body also rises, pitches
    /// and rolls: `pose_at(t)` gives its [`Stance`].
    pub fn measure_tilted<C: Caster>(
        &self,
        caster: &mut C,
        index: u64,
        t_start_s: f64,
        pose_at: &impl Fn(f64) -> Stance,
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
        if let Some(mut fan) = Fan::covering(rays, normal, self.config.units.max_range_m()) {
            // The spot's rim rays leave the plane by half the divergence.
            if self.config.echo.footprint {
                fan.out_of_plane += (0.5 * self.config.echo.divergence_rad).sin();
            }
            caster.prepare_fan(&fan);
        }
        let turns = variant.resolution().turns();
        for turn in 0..turns {
            caster.set_time(t_start_s + variant.turn_start_offset_s(turn));
            for i in (turn..n).step_by(turns) {
                let (reading, truth) = self.measure_beam(caster, &rays[i], &normal, index, i);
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
        pose_at: &impl Fn(f64) -> Stance,
        rays: &mut [(Point3<f64>, Vector3<f64>)],
    ) -> Vector3<f64> {
        let variant = self.config.variant;
        let mut last: Option<(Stance, Isometry3<f64>)> = None;
        let mut normal = Vector3::z();
        for (i, ray) in rays.iter_mut().enumerate() {
            let pose = pose_at(t_start_s + variant.beam_time_offset_s(i));
            let sensor = match last {
                Some((p, sensor)) if p == pose => sensor,
                _ => {
                    let sensor = pose.to_isometry3() * self.sensor_to_vehicle;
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

    /// One value: the beam's spot through the scene, the echo the device
    /// makes of it, then the device's limits, noise and quantisation.
    fn measure_beam<C: Caster>(
        &self,
        caster: &C,
        ray: &(Point3<f64>, Vector3<f64>),
        plane_normal: &Vector3<f64>,
        index: u64,
        beam: usize,
    ) -> (Reading, BeamTruth) {
        let (origin, dir) = *ray;
        let max_range = self.config.units.max_range_m();
        let mut paths = [None; SPOT_RAYS];
        let spot = self.spot(&dir, plane_normal);
        for (sub, (sub_dir, weight)) in spot.iter().enumerate() {
            paths[sub] = self.trace(caster, origin, *sub_dir, max_range, index, beam, sub);
            if let Some(path) = &mut paths[sub] {
                path.strength *= weight;
            }
        }
        let spot_paths = &mut paths[..spot.len()];
        let centre = spot_paths[0];
        let echo = self.echo_of(spot_paths);
        let mut truth = match (echo, centre) {
            (Some(e), _) => BeamTruth {
                hit: e.truth,
                range_m: Some(e.range_m),
                mixed: e.mixed,
                echo: e.relative,
            },
            (None, centre) => BeamTruth {
                hit: centre.map_or(HitTruth::Nothing, |p| p.truth),
                range_m: centre.map(|p| p.range_m),
                ..BeamTruth::default()
            },
        };
        if self.dazzled(&dir, index, beam) {
            truth.echo = 0.0;
            return (Reading::Dazzled, truth);
        }
        let Some(echo) = echo else {
            return (Reading::NoEcho, truth);
        };
        let sensed = echo.range_m + self.range_error_m(echo.range_m, index, beam);
        let reading = self
            .config
            .units
            .quantise(sensed)
            .map_or(Reading::NoEcho, Reading::Range);
        (reading, truth)
    }

    /// The sub-rays of a beam along `dir` (unit) in the scan plane of
    /// `plane_normal`, each with its share of the light: the centre and,
    /// with the footprint on, four on the spot's rim.
    fn spot(&self, dir: &Vector3<f64>, plane_normal: &Vector3<f64>) -> SpotRays {
        let model = &self.config.echo;
        if !model.footprint {
            return SpotRays::thin(*dir);
        }
        let across = plane_normal.cross(dir).normalize();
        let out = dir.cross(&across);
        let t = (0.5 * model.divergence_rad).tan();
        let rim = (1.0 - SPOT_CENTRE_WEIGHT) / 4.0;
        let tilted = |v: Vector3<f64>| ((dir + v * t).normalize(), rim);
        SpotRays {
            rays: [
                (*dir, SPOT_CENTRE_WEIGHT),
                tilted(across),
                tilted(-across),
                tilted(out),
                tilted(-out),
            ],
            len: SPOT_RAYS,
        }
    }

    /// The first echo strong enough among a spot's paths: the paths in
    /// range order, merged while they lie within a pulse's depth of the
    /// first of their group; a group too weak is passed over. Sorts `paths`.
    fn echo_of<K: Copy + Eq>(&self, paths: &mut [Option<Path<K>>]) -> Option<Echo> {
        // In range order, the misses last (a stable sort: equal ranges keep
        // the sub-rays' order).
        paths.sort_by(|a, b| {
            let range = |p: &Option<Path<K>>| p.map_or(f64::INFINITY, |p| p.range_m);
            range(a).total_cmp(&range(b))
        });
        let n = paths.iter().flatten().count();
        let hits = &paths[..n];
        let needed = if self.config.remission_limit {
            1.0
        } else {
            0.0
        };
        let mut first = 0;
        while first < n {
            let near = hits[first]?.range_m;
            let depth = self.config.echo.pulse_depth_m;
            let end = first
                + hits[first..]
                    .iter()
                    .take_while(|p| p.is_some_and(|p| p.range_m - near <= depth))
                    .count();
            let group = &hits[first..end];
            first = end.max(first + 1);
            let total: f64 = group.iter().flatten().map(|p| p.strength).sum();
            if total >= needed {
                return Some(merged(group, total));
            }
        }
        None
    }

    /// Follows the light of sub-ray `sub` from the sensor until a surface
    /// returns it (or it is lost): glass may return it, let it through or
    /// mirror it.
    #[allow(clippy::too_many_arguments)]
    fn trace<C: Caster>(
        &self,
        caster: &C,
        mut origin: Point3<f64>,
        mut dir: Vector3<f64>,
        max_range: f64,
        index: u64,
        beam: usize,
        sub: usize,
    ) -> Option<Path<C::Key>> {
        let mut travelled = 0.0;
        let mut exclude = None;
        // The echo comes back the way the light went: through each pane
        // again (a share 1 − R passes) or off it again (a share R returns).
        let mut echo_share = 1.0;
        for event in 0..=MAX_GLASS_EVENTS {
            let hit: CastHit<C::Key> =
                caster.cast(&origin, &dir, max_range - travelled, exclude)?;
            let range_m = travelled + hit.range_m;
            let cos_incidence = -dir.dot(&hit.normal);
            let (outcome, share) =
                self.what_the_surface_does(&hit, cos_incidence, index, beam, sub, event);
            match outcome {
                GlassOutcome::Return => {
                    // A mirror met head on flashes the beam straight back.
                    let remission = if hit.optics.mirror > 0.0 && share > 0.0 {
                        MIRROR_HEAD_ON_REMISSION * hit.optics.mirror
                    } else {
                        let surface = self
                            .config
                            .echo
                            .surface_return(hit.optics.specular, cos_incidence);
                        hit.optics.remission * surface
                    };
                    return Some(Path {
                        range_m,
                        truth: hit.truth,
                        strength: remission * echo_share
                            / (range_m * range_m).max(1e-12)
                            / WEAKEST_ECHO,
                        key: hit.key,
                    });
                }
                GlassOutcome::Transmit => echo_share *= share,
                GlassOutcome::Mirror => {
                    echo_share *= share;
                    dir -= 2.0 * dir.dot(&hit.normal) * hit.normal;
                }
            }
            travelled = range_m;
            origin = hit.point;
            exclude = Some(hit.key);
        }
        None
    }

    /// What the surface a ray met does with it, and the share of the light
    /// that goes on (through a pane, or mirrored; for a return, 1 when a
    /// mirror flashes it back head on, else 0): glass returns, lets through
    /// or mirrors as its optics say; a mirror mirrors what meets it
    /// obliquely and flashes back what meets it within
    /// [`MIRROR_HEAD_ON_RAD`] of its normal; anything else returns. With
    /// glass off, panes and mirrors return like any surface.
    fn what_the_surface_does<K>(
        &self,
        hit: &CastHit<K>,
        cos_incidence: f64,
        index: u64,
        beam: usize,
        sub: usize,
        event: u32,
    ) -> (GlassOutcome, f64) {
        if !self.config.glass || event >= MAX_GLASS_EVENTS {
            return (GlassOutcome::Return, 0.0);
        }
        let incidence = cos_incidence.clamp(-1.0, 1.0).acos();
        if hit.optics.mirror > 0.0 {
            return if incidence <= MIRROR_HEAD_ON_RAD {
                (GlassOutcome::Return, 1.0)
            } else {
                (GlassOutcome::Mirror, hit.optics.mirror)
            };
        }
        let Some(glass) = hit.optics.glass else {
            return (GlassOutcome::Return, 0.0);
        };
        let u = self.glass_draw(&hit.point, incidence, index, beam, sub, event);
        match glass.outcome(incidence, u) {
            GlassOutcome::Return => (GlassOutcome::Return, 0.0),
            GlassOutcome::Transmit => {
                (GlassOutcome::Transmit, 1.0 - schlick_reflectance(incidence))
            }
            GlassOutcome::Mirror => (GlassOutcome::Mirror, schlick_reflectance(incidence)),
        }
    }

    /// The uniform draw that decides what a pane does with a beam: mostly
    /// fixed by where on the pane (cells of [`GLASS_CELL_M`]) and at what
    /// angle (bins of 1°) the beam meets it, so the same pane seen the same
    /// way answers alike scan after scan, turned round by a small part
    /// (a tenth) drawn per shot.
    fn glass_draw(
        &self,
        point: &Point3<f64>,
        incidence_rad: f64,
        index: u64,
        beam: usize,
        sub: usize,
        event: u32,
    ) -> f64 {
        let cell = |v: f64| ((v / GLASS_CELL_M).floor() as i64) as u64;
        let place = cell(point.x)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(cell(point.y).wrapping_mul(0xC2B2_AE3D_27D4_EB4F))
            .wrapping_add(cell(point.z).wrapping_mul(0x1656_67B1_9E37_79F9));
        let angle = (incidence_rad / GLASS_ANGLE_BIN_RAD) as u64;
        let fixed = Purpose::GlassSpot
            .key(self.config.seed, place, angle)
            .uniform(0);
        let shot = Purpose::Glass
            .key(self.config.seed, index, beam as u64)
            .uniform(u64::from(event) * SPOT_RAYS as u64 + sub as u64);
        // Turning a uniform draw round the unit interval by any amount
        // leaves it uniform: the probabilities stay the optics' own.
        (fixed + GLASS_SHOT_SHARE * shot).fract()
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

/// A beam's sub-rays (unit directions) and their shares of the light.
struct SpotRays {
    rays: [(Vector3<f64>, f64); SPOT_RAYS],
    len: usize,
}

impl SpotRays {
    /// One thin ray carrying all the light.
    fn thin(dir: Vector3<f64>) -> SpotRays {
        SpotRays {
            rays: [(dir, 1.0); SPOT_RAYS],
            len: 1,
        }
    }

    fn iter(&self) -> impl Iterator<Item = &(Vector3<f64>, f64)> {
        self.rays[..self.len].iter()
    }

    fn len(&self) -> usize {
        self.len
    }
}

/// One echo from a group of sub-ray paths within a pulse's depth (in
/// range order, at least one): the strength-weighted mean range, the
/// strongest member's truth, mixed when the members come from different
/// surfaces spread over more than [`MIXED_SPREAD_M`].
fn merged<K: Copy + Eq>(group: &[Option<Path<K>>], total: f64) -> Echo {
    let mut members = group.iter().flatten();
    let first = *members.next().expect("a group holds a path");
    let (mut strongest, mut last, mut weighted) = (first, first, first.range_m * first.strength);
    for p in members {
        if p.strength > strongest.strength {
            strongest = *p;
        }
        last = *p;
        weighted += p.range_m * p.strength;
    }
    let range_m = if total > 0.0 {
        weighted / total
    } else {
        strongest.range_m
    };
    let mixed = last.range_m - first.range_m > MIXED_SPREAD_M
        && group.iter().flatten().any(|p| p.key != strongest.key);
    Echo {
        range_m,
        truth: strongest.truth,
        mixed,
        relative: total,
    }
}
