//! The mapper: scans in, evidence into the scrolling grid.

use scan::{Beam, BeamRay, Motion, Mount, Pose2, Reading, Scan};

use crate::cell::{Cell, EvidenceKind, Observation, Provenance, Rules};
use crate::config::{MapConfig, MapConfigError};
use crate::grid::{CellIndex, CellStore, Grid, MARKED_BEAMS, settle_floors};
use crate::transform::{BeamDirections, SensorRig, Tabled, tabled_direction};

/// Vehicle positions further than this from the origin (metres) are taken
/// for garbage: a scan whose poses lie out there is not fused.
pub const MAX_POSITION_M: f64 = 1.0e9;

/// How far before its end (in plan) a beam may be grazing the surface it
/// ends on, metres: within it a pass must run clearly below a span's top to
/// contradict it (see the crate doc).
pub const GRAZE_DISTANCE_M: f64 = 0.15;

/// What one [`Mapper::integrate`] call did.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct IntegrateStats {
    /// Beams in the scan.
    pub beams: usize,
    /// Beams with a range that were fused.
    pub returns: usize,
    /// No-echo beams that were fused (as free space, and as a missing floor
    /// when the floor should have returned).
    pub no_echo: usize,
    /// Beams that told nothing: dazzled, invalid, a range that is not a
    /// positive finite number, or a time, angle or pose that is not usable.
    pub rejected: usize,
    /// Cells that beams passed over.
    pub cells_traversed: usize,
    /// Passes that lowered the confidence of something recorded in a cell.
    pub contradictions: usize,
    /// Cells marked where the floor should have been and was not.
    pub floor_missing: usize,
    /// Cells reset because the window scrolled.
    pub cells_reset: usize,
}

impl IntegrateStats {
    /// Beams that contributed evidence.
    pub fn fused(&self) -> usize {
        self.returns + self.no_echo
    }
}

/// Fuses scans into a scrolling, vehicle-centred 2.5D grid.
#[derive(Clone, Debug)]
pub struct Mapper {
    config: MapConfig,
    mount: Mount,
    fusion: Fusion,
    grid: Grid,
    /// The vehicle's height above z = 0, metres, climbed as its IMU's
    /// pitch says ([`Mapper::height_m`]).
    height_m: f64,
    /// The vehicle's forward speed over the last scan, m/s (NaN before
    /// the first).
    last_speed_mps: f64,
}

impl Mapper {
    /// A mapper with an unknown grid, for a scanner on `mount`.
    pub fn new(config: MapConfig, mount: Mount) -> Result<Mapper, MapConfigError> {
        let config = config.validated()?;
        let mount = mount.validated()?;
        let grid = Grid::new(config.resolution_m, config.cells_per_side());
        Ok(Mapper {
            fusion: Fusion::new(&config, &mount),
            config,
            mount,
            grid,
            height_m: 0.0,
            last_speed_mps: f64::NAN,
        })
    }

    /// Fuses one scan: scrolls the window to the vehicle's cell at the end
    /// of the scan, then fuses every beam with the sensor pose at its own
    /// time. Allocates nothing; never panics; beams it cannot use are
    /// counted in [`IntegrateStats::rejected`].
    ///
    /// A scan that carries the body's attitude (an IMU's) also says how
    /// far the vehicle climbed: the distance it drove during the scan
    /// times the sine of its pitch (nose up, uphill). The mapper keeps the
    /// sum ([`Mapper::height_m`]) and places the scan that high; without
    /// an attitude it takes the vehicle to stay where it was. While the
    /// vehicle speeds up or brakes (by more than
    /// [`STEADY_ACCEL_MPS2`] between scans) its body leans on its
    /// wheels, and that pitch is no slope: it climbs nothing then.
    /// Standing level and steady on a raised floor, the vehicle takes a
    /// thin surface at its own height for floor (the crate's "Raised
    /// floors").
    pub fn integrate(&mut self, scan: &Scan) -> IntegrateStats {
        let (forward, duration) = forward_m(scan);
        let speed = forward / duration;
        let steady = ((speed - self.last_speed_mps) / duration).abs() <= STEADY_ACCEL_MPS2;
        let standing = (steady
            && stands_level(scan)
            && self.height_m.abs() > self.config.sensor.floor_tolerance_m)
            .then_some(self.height_m as f32);
        let stats = self
            .fusion
            .fuse_scan(&mut self.grid, scan, (self.height_m, standing));
        if steady {
            self.height_m += climbed_m(scan, forward);
        }
        self.last_speed_mps = if speed.is_finite() { speed } else { f64::NAN };
        stats
    }

    /// How high above z = 0 the vehicle is, metres, as the scans' attitudes
    /// have said (0 until one carries an attitude).
    pub fn height_m(&self) -> f64 {
        self.height_m
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The configuration.
    pub fn config(&self) -> &MapConfig {
        &self.config
    }

    /// The mount.
    pub fn mount(&self) -> &Mount {
        &self.mount
    }

    /// Keeps the cells that leave the window from now on, so that the grid
    /// holds a map of the whole drive ([`Grid::keep_whole_map`]).
    pub fn keep_whole_map(&mut self) {
        self.grid.keep_whole_map();
    }

    /// Forgets everything: every cell unknown again (the window stays where it is).
    pub fn clear(&mut self) {
        self.grid.forget_all();
    }
}

/// The per-scan fusion, independent of the store it writes to.
#[derive(Clone, Debug)]
pub(crate) struct Fusion {
    rules: Rules,
    directions: BeamDirections,
    range_limit_m: f64,
    no_echo_margin_m: f64,
    floor_echo_remission: f64,
    drop_tolerance_m: f64,
    min_pass_m: f64,
}

impl Fusion {
    pub(crate) fn new(config: &MapConfig, mount: &Mount) -> Fusion {
        Fusion {
            rules: Rules::new(config),
            directions: BeamDirections::new(SensorRig::new(mount)),
            range_limit_m: config.sensor.range_limit_m,
            no_echo_margin_m: config.sensor.no_echo_margin_m,
            floor_echo_remission: config.sensor.floor_echo_remission,
            drop_tolerance_m: config.sensor.drop_tolerance_m,
            min_pass_m: config.sensor.min_pass_fraction * config.resolution_m,
        }
    }

    pub(crate) fn fuse_scan<S: CellStore>(
        &self,
        store: &mut S,
        scan: &Scan,
        (height_m, standing_m): (f64, Option<f32>),
    ) -> IntegrateStats {
        let mut stats = IntegrateStats {
            beams: scan.beams.len(),
            ..IntegrateStats::default()
        };
        if let Some(pose) = scroll_pose(&scan.motion) {
            stats.cells_reset =
                store.scroll_to(CellIndex::containing(pose.x, pose.y, store.resolution_m()));
        }
        let range_limit = self.range_limit_m.min(scan.units.max_range_m());
        let mut rays = Rays::new(self, scan, height_m);
        for (part, beams) in scan.beams.chunks(MARKED_BEAMS).enumerate() {
            for (mark, beam) in beams.iter().enumerate() {
                let i = part * MARKED_BEAMS + mark;
                let provenance = Provenance {
                    evidence: EvidenceKind::None,
                    scan_index: scan.index,
                    beam_index: u32::try_from(i).unwrap_or(u32::MAX),
                    t_s: beam.t_s,
                    sensed_height_m: f32::NAN,
                };
                match rays.ray(i, beam) {
                    Some(ray) => {
                        let fused = Fused {
                            ray,
                            t_s: beam.t_s,
                            mark: mark as u32,
                            provenance,
                        };
                        self.fuse_beam(store, &fused, beam.reading, range_limit, &mut stats);
                    }
                    None => stats.rejected += 1,
                }
            }
            if let Some(last) = beams.last() {
                let beam = (beams.len() - 1) as u32;
                settle_floors(store, (&self.rules, standing_m), (beam, last.t_s));
            }
            store.end_scan(beams);
        }
        stats
    }

    fn fuse_beam<S: CellStore>(
        &self,
        store: &mut S,
        beam: &Fused,
        reading: Reading,
        range_limit: f64,
        stats: &mut IntegrateStats,
    ) {
        let ray = &beam.ray;
        let floor_range = ray.floor_range_m();
        match reading {
            Reading::Range(r) if r.is_finite() && r > 0.0 => {
                let end = ray.point_at(r);
                if !(end.x.is_finite() && end.y.is_finite() && end.z.is_finite()) {
                    stats.rejected += 1;
                    return;
                }
                stats.returns += 1;
                match floor_range {
                    // Below the floor: it was missing where the beam crossed it.
                    Some(fr) if end.z < -self.drop_tolerance_m && fr < r => {
                        let what =
                            Observation::FloorMissing(EvidenceKind::BelowFloor, end.z as f32);
                        self.pass_then_observe(store, beam, ray.point_at(fr), Some(what), stats);
                    }
                    _ => {
                        let what = Observation::Return(end.z as f32);
                        self.pass_then_observe(store, beam, end, Some(what), stats);
                    }
                }
            }
            Reading::NoEcho => {
                stats.no_echo += 1;
                let reach = floor_range.map_or(range_limit, |fr| fr.min(range_limit));
                let floor_missing = floor_range.is_some_and(|fr| {
                    fr + self.no_echo_margin_m <= range_limit
                        && self.floor_would_echo(ray.origin.z, fr)
                });
                let what = floor_missing.then_some(Observation::FloorMissing(
                    EvidenceKind::NoEchoFloorMissing,
                    f32::NAN,
                ));
                self.pass_then_observe(store, beam, ray.point_at(reach), what, stats);
            }
            Reading::Range(_) | Reading::Dazzled | Reading::Invalid => stats.rejected += 1,
        }
    }

    /// Whether a floor of [`SensorModel::floor_echo_remission`] met `fr`
    /// metres along a beam from `z0` above it would echo: its remission
    /// times the cosine of incidence (`z0 / fr`) over the range squared,
    /// against the weakest echo the device detects (a 10 % surface at 10 m).
    ///
    /// [`SensorModel::floor_echo_remission`]: crate::SensorModel::floor_echo_remission
    fn floor_would_echo(&self, z0: f64, fr: f64) -> bool {
        let cos = (z0 / fr).clamp(0.0, 1.0);
        self.floor_echo_remission * cos / (fr * fr) >= WEAKEST_ECHO
    }

    /// Passes over every cell from the sensor up to the cell of `end`, then
    /// fuses `what` into that cell.
    fn pass_then_observe<S: CellStore>(
        &self,
        store: &mut S,
        beam: &Fused,
        end: nalgebra::Point3<f64>,
        what: Option<Observation>,
        stats: &mut IntegrateStats,
    ) {
        let o = beam.ray.origin;
        let (z0, dz, z_end) = (o.z, end.z - o.z, end.z as f32);
        let rules = &self.rules;
        // Worked out at the first cell with spans: most beams meet none.
        let mut limits = None;
        let mut contradictions = 0;
        let pass = |cell: &mut Cell, t_in: f64, t_out: f64| {
            let (min_t, graze_from_t) = *limits.get_or_insert_with(|| self.pass_limits(o, end));
            if t_out - t_in >= min_t {
                let (za, zb) = ((z0 + t_in * dz) as f32, (z0 + t_out * dz) as f32);
                let z_end = if t_out >= graze_from_t {
                    z_end
                } else {
                    f32::NEG_INFINITY
                };
                contradictions += usize::from(cell.pass(za, zb, z_end, rules));
            }
        };
        stats.cells_traversed += store.walk((o.x, o.y), (end.x, end.y), beam.mark, beam.t_s, pass);
        stats.contradictions += contradictions;
        let Some(what) = what else { return };
        let c = CellIndex::containing(end.x, end.y, store.resolution_m());
        let observe = |cell: &mut Cell| cell.observe(what, rules, beam.provenance);
        if store.end_in(c, beam.mark, beam.t_s, observe)
            && matches!(what, Observation::FloorMissing(..))
        {
            stats.floor_missing += 1;
        }
    }

    /// For a beam from `o` to `end`: the least parameter step a pass must
    /// span, and the parameter from which it may be grazing the surface it
    /// ends on.
    fn pass_limits(&self, o: nalgebra::Point3<f64>, end: nalgebra::Point3<f64>) -> (f64, f64) {
        // The pass must run min_pass_m through a cell: t_out − t_in ≥ min_t.
        let plan_length = (end.x - o.x).hypot(end.y - o.y);
        let min_t = self.min_pass_m / plan_length;
        // Only the last stretch before the beam's end can be grazing the
        // surface it ends on; further back (a horizontal beam running through
        // where something stood at its own height) a pass contradicts.
        let graze_from_t = 1.0 - GRAZE_DISTANCE_M / plan_length;
        (min_t, graze_from_t)
    }
}

/// The world rays of a scan's beams, each at its own time: the rig's
/// [`SensorRig::ray`], with the directions from the table when the beams
/// lie at their variant's angles, and the heading's sine and cosine kept
/// while it does not change (a robot driving straight, or standing).
struct Rays<'a> {
    motion: Motion,
    /// The rig the beams leave: the mount's, or the mount's tilted by the
    /// scan's measured attitude.
    rig: SensorRig,
    /// The tabled directions when the rig is the mount's own (empty when
    /// the scan's attitude tilts it: each direction is worked out).
    directions: &'a [Tabled],
    /// The last heading (its bits) and its sine and cosine.
    heading: (u64, (f64, f64)),
}

impl<'a> Rays<'a> {
    fn new(fusion: &'a Fusion, scan: &Scan, height_m: f64) -> Rays<'a> {
        let own = *fusion.directions.rig();
        let (rig, directions) = match scan.attitude.filter(|a| a.is_finite()) {
            Some(attitude) => (own.tilted_by(&attitude).raised_by(height_m), &[][..]),
            None => (own.raised_by(height_m), fusion.directions.of(scan.variant)),
        };
        Rays {
            motion: scan.motion,
            rig,
            directions,
            heading: (0.0f64.to_bits(), (0.0, 1.0)),
        }
    }

    /// The ray of beam `i`, when its time, angle and pose are usable.
    fn ray(&mut self, i: usize, beam: &Beam) -> Option<BeamRay> {
        if !beam.t_s.is_finite() || !beam.angle_rad.is_finite() {
            return None;
        }
        let pose = self.motion.pose_at(beam.t_s);
        if !usable(&pose) {
            return None;
        }
        if pose.yaw.to_bits() != self.heading.0 {
            self.heading = (pose.yaw.to_bits(), pose.yaw.sin_cos());
        }
        let d = tabled_direction(&self.rig, self.directions, i, beam.angle_rad);
        Some(self.rig.ray_along(&pose, self.heading.1, d))
    }
}

/// A beam on its way into the grid: its world ray, its time, its index
/// among the beams the store marks ([`CellStore::reach`]), and the
/// provenance of the evidence it gives.
struct Fused {
    ray: BeamRay,
    t_s: f64,
    mark: u32,
    provenance: Provenance,
}

/// The weakest echo the LMS 200 detects, as remission over range squared:
/// a 10 % surface at 10 m (SICK's figure).
const WEAKEST_ECHO: f64 = 0.1 / (10.0 * 10.0);

/// A pose the grid can be placed at: finite and within [`MAX_POSITION_M`].
fn usable(pose: &Pose2) -> bool {
    pose.is_finite() && pose.x.abs() <= MAX_POSITION_M && pose.y.abs() <= MAX_POSITION_M
}

/// Where the window goes for a scan: the vehicle at the scan's end, or at
/// its start when the end is not usable.
fn scroll_pose(motion: &Motion) -> Option<Pose2> {
    [motion.end.pose, motion.start.pose]
        .into_iter()
        .find(usable)
}

/// The largest change of speed between scans, m/s², at which the body's
/// pitch is taken for the floor's slope ([`Mapper::integrate`]).
pub const STEADY_ACCEL_MPS2: f64 = 0.1;

/// How far from level, degrees, a vehicle may pitch or roll and still
/// stand on a level floor: more than the steepest cross slope a walkway
/// may have (1:48, 1.2°), less than the gentlest slope that is a ramp
/// (1:20, 2.9°), both from the 2010 ADA Standards for Accessible Design
/// (403.3, 405.2).
pub const LEVEL_DEG: f64 = 1.5;

/// Whether the scan's attitude says the vehicle stands level
/// ([`LEVEL_DEG`]); not without one.
fn stands_level(scan: &Scan) -> bool {
    scan.attitude.is_some_and(|a| {
        let level = LEVEL_DEG.to_radians();
        a.pitch_rad.abs() <= level && a.roll_rad.abs() <= level
    })
}

/// How far the vehicle drove forward (negative: back) during the scan,
/// metres, and how long that took, seconds.
fn forward_m(scan: &Scan) -> (f64, f64) {
    let (a, b) = (scan.motion.start.pose, scan.motion.end.pose);
    let heading = 0.5 * (a.yaw + b.yaw);
    let forward = (b.x - a.x) * heading.cos() + (b.y - a.y) * heading.sin();
    (forward, scan.motion.end.t_s - scan.motion.start.t_s)
}

/// How far the vehicle climbed driving `forward` metres during the scan:
/// that times the sine of its measured pitch (nose up is negative pitch,
/// uphill). Nothing without an attitude, or when it is not finite.
fn climbed_m(scan: &Scan, forward: f64) -> f64 {
    let Some(attitude) = scan.attitude.filter(|a| a.is_finite()) else {
        return 0.0;
    };
    let climbed = -forward * attitude.pitch_rad.sin();
    if climbed.is_finite() { climbed } else { 0.0 }
}
