//! One cell of the map: its evidence, and the layers derived from it.

use crate::config::MapConfig;

/// Cost of a cell the robot can drive on.
pub const COST_FREE: u8 = 0;
/// Cost of a cell the robot must not enter.
pub const COST_LETHAL: u8 = 254;
/// Cost of a cell nothing is known about.
pub const COST_UNKNOWN: u8 = 255;

/// The most height spans a cell keeps (see the crate doc).
pub const MAX_SPANS: usize = 2;

/// What a cell holds, as far as the map can tell.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub enum Class {
    /// Nothing known: never seen, or only passed over.
    #[default]
    Unknown,
    /// Floor, and nothing on it worth a span.
    Floor,
    /// Something standing on the floor (or with no floor seen beneath it).
    Obstacle,
    /// Something high with floor seen beneath it: a table top, a fountain.
    Overhang,
    /// The floor is missing: a beam went below where it should have been.
    DropOff,
}

/// The kind of evidence a [`Provenance`] records.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub enum EvidenceKind {
    /// No evidence yet.
    #[default]
    None,
    /// A return from the floor.
    FloorReturn,
    /// A return from something above the floor.
    Return,
    /// A return from below the floor: the floor was missing where the beam crossed it.
    BelowFloor,
    /// No echo although the floor should have returned well within range.
    NoEchoFloorMissing,
}

/// Why a cell is what it is: the last piece of evidence that raised the
/// confidence of what the cell's class rests on.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Provenance {
    /// What kind of evidence it was.
    pub evidence: EvidenceKind,
    /// The scan's index in its stream.
    pub scan_index: u64,
    /// The beam's index in the scan.
    pub beam_index: u32,
    /// The beam's time, seconds.
    pub t_s: f64,
    /// The sensed height, metres: of the return, or of the beam's end for
    /// a return below the floor; NaN for no echo.
    pub sensed_height_m: f32,
}

/// A height interval of a cell that returns came from, with its own
/// confidence and elevation statistics.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Span {
    /// The lowest return, metres above z = 0.
    pub lo_m: f32,
    /// The highest return, metres.
    pub hi_m: f32,
    /// The weighted mean height of its returns, metres.
    pub mean_m: f32,
    /// The weight the mean carries (returns counted up to the cap).
    pub weight: f32,
    /// Its confidence.
    pub confidence: f32,
}

/// Floor returns of a cell.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
struct Floor {
    confidence: f32,
    mean_m: f32,
    min_m: f32,
    max_m: f32,
    weight: f32,
}

/// The raw evidence of a cell.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
struct Evidence {
    floor: Floor,
    drop_confidence: f32,
    spans: [Span; MAX_SPANS],
    span_count: u8,
}

/// One cell: its layers (public fields, derived from its evidence after
/// every change) and the evidence itself (read through methods).
///
/// Two cells are equal when every layer and every piece of evidence is
/// bit-for-bit identical (so the NaN elevations of unknown cells compare
/// equal).
#[derive(Copy, Clone)]
pub struct Cell {
    /// Weighted mean height of the returns the cell's current evidence
    /// rests on (floor and spans), metres; NaN when there is none.
    pub elevation_mean_m: f32,
    /// Lowest such return, metres; NaN when there is none.
    pub elevation_min_m: f32,
    /// Highest such return, metres; NaN when there is none.
    pub elevation_max_m: f32,
    /// Confidence of what the class rests on; 0 when unknown.
    pub confidence: f32,
    /// The geometric class.
    pub class: Class,
    /// Height above the floor of the lowest confident thing: 0 for
    /// something standing on the floor, the underside for an overhang,
    /// INFINITY when there is nothing.
    pub clearance_m: f32,
    /// Traversability for the configured robot: [`COST_FREE`],
    /// 1..=253 for something below the step height, [`COST_LETHAL`],
    /// [`COST_UNKNOWN`].
    pub cost: u8,
    /// When a beam last reached the cell (passed over it or ended in it),
    /// seconds; −∞ when never.
    pub last_seen_s: f64,
    /// Why the cell is what it is.
    pub provenance: Provenance,
    evidence: Evidence,
    /// The raised floor's height ([`Raised::level_m`]), kept flat beside
    /// its flags so that the cell stays in the padding it had (the
    /// fusion's speed follows the cell's size).
    raised_m: f32,
    /// [`Raised::edge`] and [`Raised::spanned`] as bits.
    raised_flags: u8,
}

/// The bit of [`Cell::raised_flags`] for [`Raised::edge`].
const RAISED_EDGE: u8 = 1;
/// The bit of [`Cell::raised_flags`] for [`Raised::spanned`].
const RAISED_SPANNED: u8 = 2;
/// The bit of [`Cell::raised_flags`] for [`Raised::steepish`].
const RAISED_STEEPISH: u8 = 4;

/// A floor above or below z = 0 that the cell's lowest span makes: a
/// ramp's surface, or a level a ramp leads to, joined to the floor through
/// cells none of which rises above the one before by more than a ramp the
/// robot climbs would ([`Cell::settle`]).
#[derive(Copy, Clone, Debug)]
struct Raised {
    /// Its height, metres; NaN when the cell's floor is not raised.
    level_m: f32,
    /// A cell beside it lies more than the step height above or below:
    /// the edge of a step, a ramp's side drop.
    edge: bool,
    /// A span makes it (not a floor sensed above z = 0).
    spanned: bool,
    /// It reads steeper than the robot climbs, but not by more than the
    /// noise of its surfaces could make it: costly, not lethal.
    steepish: bool,
}

impl Default for Raised {
    fn default() -> Raised {
        Raised {
            level_m: f32::NAN,
            edge: false,
            spanned: false,
            steepish: false,
        }
    }
}

/// How thick a span may be and still be a floor's surface, metres: the
/// spread of returns off a surface a cell wide, a ramp's rise over it
/// and the range noise.
const THIN_SURFACE_M: f32 = 0.03;
/// How far two cells' surfaces may differ beyond a ramp's rise across a
/// cell and still be one floor, metres: the noise of two means.
const SURFACE_NOISE_M: f32 = 0.005;

impl Default for Cell {
    fn default() -> Cell {
        Cell {
            elevation_mean_m: f32::NAN,
            elevation_min_m: f32::NAN,
            elevation_max_m: f32::NAN,
            confidence: 0.0,
            class: Class::Unknown,
            clearance_m: f32::INFINITY,
            cost: COST_UNKNOWN,
            last_seen_s: f64::NEG_INFINITY,
            provenance: Provenance::default(),
            evidence: Evidence::default(),
            raised_m: f32::NAN,
            raised_flags: 0,
        }
    }
}

impl std::fmt::Debug for Cell {
    /// Every field, the evidence too; the raised floor only where a span
    /// makes it (a floor sensed above z = 0 that carries one on is floor
    /// either way).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("Cell");
        d.field("elevation_mean_m", &self.elevation_mean_m)
            .field("elevation_min_m", &self.elevation_min_m)
            .field("elevation_max_m", &self.elevation_max_m)
            .field("confidence", &self.confidence)
            .field("class", &self.class)
            .field("clearance_m", &self.clearance_m)
            .field("cost", &self.cost)
            .field("last_seen_s", &self.last_seen_s)
            .field("provenance", &self.provenance)
            .field("evidence", &self.evidence);
        let raised = self.raised();
        if raised.spanned {
            d.field("raised", &raised);
        }
        d.finish()
    }
}

impl PartialEq for Cell {
    fn eq(&self, other: &Cell) -> bool {
        self.bits() == other.bits()
    }
}

impl Cell {
    /// True when something is known about the cell (its class is not unknown).
    pub fn is_known(&self) -> bool {
        self.class != Class::Unknown
    }

    /// True when the configured robot must not enter the cell.
    pub fn is_lethal(&self) -> bool {
        self.cost == COST_LETHAL
    }

    /// The height spans of the cell, lowest first.
    pub fn spans(&self) -> &[Span] {
        &self.evidence.spans[..usize::from(self.evidence.span_count)]
    }

    /// The confidence that the floor is there.
    pub fn floor_confidence(&self) -> f32 {
        self.evidence.floor.confidence
    }

    /// The confidence that the floor is missing.
    pub fn drop_confidence(&self) -> f32 {
        self.evidence.drop_confidence
    }

    /// The floor's sensed height, metres, when floor was seen.
    pub fn floor_height_m(&self) -> Option<f32> {
        (self.evidence.floor.weight > 0.0).then_some(self.evidence.floor.mean_m)
    }

    /// The height of a raised floor (a ramp, a level it leads to) the
    /// cell's lowest span is, metres, when it is one.
    pub fn raised_floor_m(&self) -> Option<f32> {
        (self.class == Class::Floor && self.raised_m.is_finite()).then_some(self.raised_m)
    }

    fn raised(&self) -> Raised {
        Raised {
            level_m: self.raised_m,
            edge: self.raised_flags & RAISED_EDGE != 0,
            spanned: self.raised_flags & RAISED_SPANNED != 0,
            steepish: self.raised_flags & RAISED_STEEPISH != 0,
        }
    }

    fn set_raised(&mut self, raised: Raised) {
        self.raised_m = raised.level_m;
        self.raised_flags = (u8::from(raised.edge) * RAISED_EDGE)
            | (u8::from(raised.spanned) * RAISED_SPANNED)
            | (u8::from(raised.steepish) * RAISED_STEEPISH);
    }

    /// The height a neighbour's floor may join this cell's at: its raised
    /// floor's, or its floor's where that lies at z = 0 (within a ramp's
    /// rise across a cell). A floor sensed higher (a ramp's foot, or the
    /// foot of a wall, whose first returns count as floor) must join a
    /// neighbour's first.
    pub(crate) fn floor_surface(&self, rules: &Rules) -> Option<f32> {
        if self.class != Class::Floor {
            return None;
        }
        if let Some(level) = self.raised_floor_m() {
            return Some(level);
        }
        let level = self.floor_level();
        (level.abs() <= rules.ground_step).then_some(level)
    }

    /// The surface the cell's lowest confident span makes, when it is thin
    /// enough to be a floor's and no floor was sensed well below it in the
    /// cell (as at a wall's foot); or, with no confident span, the floor's
    /// when it was sensed above z = 0 and is as thin.
    ///
    /// Returns the height and whether a span makes it (a floor sensed
    /// above z = 0 is floor already: it only carries a raised floor on).
    fn surface_candidate(&self, rules: &Rules) -> Option<(f32, bool)> {
        let f = &self.evidence.floor;
        let floor_below = |z: f32| f.weight > 0.0 && z - f.min_m > THIN_SURFACE_M;
        match self
            .spans()
            .iter()
            .find(|s| s.confidence >= rules.threshold)
        {
            Some(s) => (s.hi_m - s.lo_m <= THIN_SURFACE_M && !floor_below(s.lo_m))
                .then(|| (straddled_mean(s, f), true)),
            None if self.floor_seen(rules) => {
                let level = self.floor_level();
                (level.abs() > rules.ground_step && f.max_m - f.min_m <= THIN_SURFACE_M)
                    .then_some((level, false))
            }
            None => None,
        }
    }

    /// Whether settling could make or unmake a raised floor of the cell:
    /// it is raised, or could be ([`Cell::surface_candidate`]).
    pub(crate) fn may_be_raised(&self, rules: &Rules) -> bool {
        self.raised_m.is_finite() || self.surface_candidate(rules).is_some()
    }

    /// Settles whether the cell's lowest span is a raised floor, given
    /// its four neighbours' floor surfaces ([`Cell::floor_surface`], in
    /// the order −x, +x, −y, +y) and those of the cells one further out
    /// the same ways (`beyond`): it is when it is thin and lies within a
    /// ramp's rise of a neighbour's, or of two ramps' rises of a cell
    /// beyond (a cell between that no beam made sure of does not cut a
    /// ramp in two); an edge (lethal) when another
    /// neighbour's lies more than the step height away, or when the
    /// neighbours either side say it is steeper than the robot climbs.
    /// It is also raised floor when it lies within the floor tolerance of
    /// `standing_m`, the raised level the vehicle stands on, level, as it
    /// is seen (so a level whose cells between no beam saw is floor as the
    /// floor at z = 0 is). Returns whether that changed.
    pub(crate) fn settle(
        &mut self,
        (neighbours, beyond): ([Option<f32>; 4], [Option<f32>; 4]),
        standing_m: Option<f32>,
        rules: &Rules,
    ) -> bool {
        let joined = |z: f32| {
            let near = neighbours.iter().flatten();
            let far = beyond.iter().flatten();
            near.map(|&g| (z - g).abs()).any(|d| d <= rules.ground_step)
                || far
                    .map(|&g| (z - g).abs())
                    .any(|d| d <= 2.0 * rules.ground_step)
                || standing_m.is_some_and(|h| (z - h).abs() <= rules.floor_tolerance)
        };
        let (level, spanned) = match self.surface_candidate(rules) {
            Some((z, spanned)) if joined(z) => (z, spanned),
            _ => (f32::NAN, false),
        };
        let [west, east, south, north] = neighbours;
        let [far_west, far_east, far_south, far_north] = beyond;
        let own = Some(level).filter(|z| z.is_finite());
        let rise = |line: [Option<f32>; 5]| rise_per_m(line, rules.resolution, rules.step_height);
        let ([x, x_beyond_noise], [y, y_beyond_noise]) = (
            rise([far_west, west, own, east, far_east]),
            rise([far_south, south, own, north, far_north]),
        );
        let steep = x_beyond_noise.hypot(y_beyond_noise) > rules.steepest;
        let steepish = spanned && !steep && x.hypot(y) > rules.steepest;
        // A floor beside it, or two away past a cell that shows none (the
        // shadow a ramp's side casts), more than a step above or below.
        let drop = |g: Option<f32>| g.is_some_and(|g| (level - g).abs() > rules.step_height);
        let edge = spanned
            && (steep
                || neighbours
                    .iter()
                    .zip(beyond)
                    .any(|(&near, far)| drop(near) || (near.is_none() && drop(far))));
        let was = self.raised();
        let now = Raised {
            level_m: level,
            edge,
            spanned,
            steepish,
        };
        self.set_raised(now);
        let same = was.level_m.to_bits() == level.to_bits()
            && (was.edge, was.spanned, was.steepish) == (edge, spanned, steepish);
        if same {
            return false;
        }
        let before = (self.class, self.cost);
        self.refresh(rules);
        before != (self.class, self.cost) || was.level_m.is_finite() != level.is_finite()
    }

    fn bits(&self) -> impl PartialEq + use<> {
        let e = &self.evidence;
        let f = &e.floor;
        let spans = e
            .spans
            .map(|s| [s.lo_m, s.hi_m, s.mean_m, s.weight, s.confidence].map(f32::to_bits));
        let p = &self.provenance;
        (
            [
                self.elevation_mean_m,
                self.elevation_min_m,
                self.elevation_max_m,
                self.confidence,
                self.clearance_m,
                f.confidence,
                f.mean_m,
                f.min_m,
                f.max_m,
                f.weight,
                e.drop_confidence,
                p.sensed_height_m,
                self.raised_m,
            ]
            .map(f32::to_bits),
            (
                self.class,
                self.cost,
                e.span_count,
                spans,
                self.raised_flags,
            ),
            (
                self.last_seen_s.to_bits(),
                p.evidence,
                p.scan_index,
                p.beam_index,
                p.t_s.to_bits(),
            ),
        )
    }
}

/// The height of the surface a thin span `s` makes: its mean, or, when
/// the floor sensed in the cell lies within the same thin band (a ramp's
/// surface just above the floor tolerance, its returns split between
/// floor and span), the mean of both by their weights: the span alone
/// holds only the returns that happened to read high.
fn straddled_mean(s: &Span, floor: &Floor) -> f32 {
    if floor.weight > 0.0 && s.hi_m - floor.min_m <= THIN_SURFACE_M {
        (s.mean_m * s.weight + floor.mean_m * floor.weight) / (s.weight + floor.weight)
    } else {
        s.mean_m
    }
}

/// The rise per metre across a cell along one way, from the floors of
/// the five cells in line (two before it, itself, two after; `None` where
/// unknown): over the widest run of them that goes on from the cell's own
/// without a step (no two next to each other more than the step height
/// apart: a step is an edge, not a slope); as read, and less what the
/// noise of two surfaces ([`SURFACE_NOISE_M`] each) could make of it
/// over that run, so that a 1:12 ramp's noisy cells do not read steeper
/// than a 6° robot climbs. 0 when no neighbour goes on from it.
fn rise_per_m(line: [Option<f32>; 5], res: f32, step: f32) -> [f32; 2] {
    let Some(own) = line[2] else {
        return [0.0; 2];
    };
    // The farthest cell one way that goes on from the cell without a step.
    let reach = |ways: [Option<f32>; 2]| {
        let mut end = (0.0, own);
        for (k, z) in (1u8..).zip(ways) {
            match z {
                Some(z) if (z - end.1).abs() <= step => end = (f32::from(k), z),
                _ => break,
            }
        }
        end
    };
    let (back, ahead) = (reach([line[1], line[0]]), reach([line[3], line[4]]));
    let run = (back.0 + ahead.0) * res;
    if run == 0.0 {
        return [0.0; 2];
    }
    let rise = (ahead.1 - back.1).abs();
    [rise / run, (rise - 2.0 * SURFACE_NOISE_M).max(0.0) / run]
}

/// The configuration, boiled down to the numbers the per-cell rules use.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct Rules {
    pub rise: f32,
    pub fall: f32,
    pub fall_under: f32,
    pub max: f32,
    pub threshold: f32,
    pub floor_tolerance: f32,
    pub drop_tolerance: f32,
    pub surface_tolerance: f32,
    pub merge_gap: f32,
    pub weight_max: f32,
    pub min_overhang_clearance: f32,
    pub step_height: f32,
    pub robot_height: f32,
    /// How far a neighbour's floor may lie above or below a cell's for the
    /// two to be one floor: a ramp's rise across a cell at the robot's
    /// steepest slope, and the noise.
    pub ground_step: f32,
    /// The robot's steepest slope, as a rise per metre.
    pub steepest: f32,
    /// The cells' size, metres.
    pub resolution: f32,
}

impl Rules {
    pub fn new(config: &MapConfig) -> Rules {
        let s = &config.sensor;
        Rules {
            rise: s.hit_rise as f32,
            fall: s.pass_fall as f32,
            fall_under: s.pass_under_fall as f32,
            max: s.max_confidence as f32,
            // Confidences add up in f32 steps: 0.3 + 0.3 − 0.1 must reach 0.5.
            threshold: s.occupied_threshold as f32 - 1e-4,
            floor_tolerance: s.floor_tolerance_m.min(config.robot.step_height_m) as f32,
            drop_tolerance: s.drop_tolerance_m as f32,
            surface_tolerance: s.surface_tolerance_m as f32,
            merge_gap: s.merge_gap_m as f32,
            weight_max: s.elevation_weight_max as f32,
            min_overhang_clearance: config.min_overhang_clearance_m as f32,
            step_height: config.robot.step_height_m as f32,
            robot_height: config.robot.height_m as f32,
            ground_step: (config.resolution_m * config.robot.max_slope_deg.to_radians().tan())
                as f32
                + SURFACE_NOISE_M,
            steepest: config.robot.max_slope_deg.to_radians().tan() as f32,
            resolution: config.resolution_m as f32,
        }
    }

    fn raise(&self, c: f32) -> f32 {
        (c + self.rise).min(self.max)
    }

    fn lower(&self, c: f32) -> f32 {
        (c - self.fall).max(0.0)
    }

    fn weighted(&self, mean: f32, weight: f32, z: f32) -> (f32, f32) {
        (
            (mean * weight + z) / (weight + 1.0),
            (weight + 1.0).min(self.weight_max),
        )
    }
}

/// What a beam said about a cell it ended in, or crossed the floor in.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) enum Observation {
    /// A return from height `z`, floor or above.
    Return(f32),
    /// The floor should have been here and was not.
    FloorMissing(EvidenceKind, f32),
}

impl Cell {
    /// Fuses a return or a missing floor, refreshes the layers, and records
    /// the provenance when the evidence supports the class it leads to.
    pub(crate) fn observe(&mut self, what: Observation, rules: &Rules, mut provenance: Provenance) {
        let kind = match what {
            Observation::Return(z) if z <= rules.floor_tolerance => {
                self.floor_return(z, rules);
                EvidenceKind::FloorReturn
            }
            Observation::Return(z) => {
                self.span_return(z, rules);
                EvidenceKind::Return
            }
            Observation::FloorMissing(kind, _) => {
                self.floor_missing(rules);
                kind
            }
        };
        self.refresh(rules);
        let supports = match kind {
            EvidenceKind::FloorReturn => self.class == Class::Floor,
            EvidenceKind::Return => matches!(self.class, Class::Obstacle | Class::Overhang),
            EvidenceKind::BelowFloor | EvidenceKind::NoEchoFloorMissing => {
                self.class == Class::DropOff
            }
            EvidenceKind::None => false,
        };
        if supports {
            provenance.evidence = kind;
            provenance.sensed_height_m = match what {
                Observation::Return(z) | Observation::FloorMissing(_, z) => z,
            };
            self.provenance = provenance;
        }
    }

    /// True when the cell holds spans a pass could contradict.
    #[inline]
    pub(crate) fn has_spans(&self) -> bool {
        self.evidence.span_count > 0
    }

    /// A beam passed over the cell between heights `z_a` and `z_b` (either
    /// order) on its way to a point at height `z_end`. Lowers the confidence
    /// of every span the pass runs through (see the crate doc); returns true
    /// when it did.
    pub(crate) fn pass(&mut self, z_a: f32, z_b: f32, z_end: f32, rules: &Rules) -> bool {
        if self.evidence.span_count == 0 {
            return false;
        }
        let (lo, hi) = if z_a <= z_b { (z_a, z_b) } else { (z_b, z_a) };
        if hi <= rules.floor_tolerance {
            return false;
        }
        let grounded = self.lowest_span_grounded(rules);
        let mut changed = false;
        for i in 0..usize::from(self.evidence.span_count) {
            let s = &mut self.evidence.spans[i];
            // A beam that ends about as high as the span's top may be grazing
            // the surface it is about to hit: it must pass clearly below it.
            let tol = if z_end >= s.hi_m - rules.surface_tolerance {
                rules.surface_tolerance
            } else {
                0.0
            };
            let bottom = if i == 0 && grounded {
                f32::NEG_INFINITY
            } else {
                s.lo_m - tol
            };
            if hi >= bottom && lo <= s.hi_m - tol {
                s.confidence = rules.lower(s.confidence);
                changed = true;
            } else if hi < bottom && rules.fall_under > 0.0 {
                // Under an overhang: consistent with a table top, but a
                // tilted scanner looks under a real one only before it sees
                // it; beams passing under it afterwards, scan after scan,
                // say it has gone (a person who walked away from floor seen
                // before they came).
                s.confidence = (s.confidence - rules.fall_under).max(0.0);
                changed = true;
            }
        }
        if changed {
            self.drop_empty_spans();
            self.refresh(rules);
        }
        changed
    }

    fn floor_return(&mut self, z: f32, rules: &Rules) {
        let f = &mut self.evidence.floor;
        if f.weight == 0.0 {
            (f.min_m, f.max_m) = (z, z);
        }
        f.confidence = rules.raise(f.confidence);
        (f.mean_m, f.weight) = rules.weighted(f.mean_m, f.weight, z);
        f.min_m = f.min_m.min(z);
        f.max_m = f.max_m.max(z);
        self.evidence.drop_confidence = rules.lower(self.evidence.drop_confidence);
    }

    fn floor_missing(&mut self, rules: &Rules) {
        let e = &mut self.evidence;
        e.drop_confidence = rules.raise(e.drop_confidence);
        e.floor.confidence = rules.lower(e.floor.confidence);
        if e.floor.confidence == 0.0 {
            e.floor = Floor::default();
        }
    }

    fn span_return(&mut self, z: f32, rules: &Rules) {
        let e = &mut self.evidence;
        let count = usize::from(e.span_count);
        let near = |s: &Span| z >= s.lo_m - rules.merge_gap && z <= s.hi_m + rules.merge_gap;
        let target = match e.spans[..count].iter().position(near) {
            Some(i) => i,
            None if count < MAX_SPANS => {
                let at = e.spans[..count]
                    .iter()
                    .position(|s| s.lo_m > z)
                    .unwrap_or(count);
                e.spans.copy_within(at..count, at + 1);
                e.spans[at] = Span {
                    lo_m: z,
                    hi_m: z,
                    mean_m: z,
                    weight: 0.0,
                    confidence: 0.0,
                };
                e.span_count += 1;
                at
            }
            None => nearest_span(&e.spans[..count], z),
        };
        let s = &mut e.spans[target];
        s.lo_m = s.lo_m.min(z);
        s.hi_m = s.hi_m.max(z);
        (s.mean_m, s.weight) = rules.weighted(s.mean_m, s.weight, z);
        s.confidence = rules.raise(s.confidence);
        self.merge_touching_spans(rules);
    }

    /// Spans that have grown to within the merge gap of each other become one.
    fn merge_touching_spans(&mut self, rules: &Rules) {
        let e = &mut self.evidence;
        let mut i = 0;
        while i + 1 < usize::from(e.span_count) {
            let (a, b) = (e.spans[i], e.spans[i + 1]);
            if b.lo_m - a.hi_m <= rules.merge_gap {
                let weight = a.weight + b.weight;
                e.spans[i] = Span {
                    lo_m: a.lo_m.min(b.lo_m),
                    hi_m: a.hi_m.max(b.hi_m),
                    mean_m: (a.mean_m * a.weight + b.mean_m * b.weight)
                        / weight.max(f32::MIN_POSITIVE),
                    weight: weight.min(rules.weight_max),
                    confidence: a.confidence.max(b.confidence),
                };
                let count = usize::from(e.span_count);
                e.spans.copy_within(i + 2..count, i + 1);
                e.span_count -= 1;
            } else {
                i += 1;
            }
        }
    }

    fn drop_empty_spans(&mut self) {
        let e = &mut self.evidence;
        let mut kept = 0;
        for i in 0..usize::from(e.span_count) {
            if e.spans[i].confidence > 0.0 {
                e.spans[kept] = e.spans[i];
                kept += 1;
            }
        }
        e.span_count = kept as u8;
    }

    fn floor_seen(&self, rules: &Rules) -> bool {
        self.evidence.floor.confidence >= rules.threshold
    }

    fn floor_level(&self) -> f32 {
        let f = &self.evidence.floor;
        if f.weight > 0.0 { f.mean_m } else { 0.0 }
    }

    /// The lowest span stands on the floor unless floor was seen in the cell
    /// and the span's bottom is at least the overhang clearance above it.
    fn lowest_span_grounded(&self, rules: &Rules) -> bool {
        let Some(s) = self.spans().first() else {
            return false;
        };
        !self.floor_seen(rules) || s.lo_m - self.floor_level() < rules.min_overhang_clearance
    }

    /// Derives the public layers from the evidence.
    fn refresh(&mut self, rules: &Rules) {
        self.refresh_elevation();
        if self.raised_m.is_finite() {
            match self.surface_candidate(rules) {
                Some((z, _)) if (z - self.raised_m).abs() <= THIN_SURFACE_M => {
                    self.raised_m = z;
                    return self.refresh_raised(rules);
                }
                _ => self.set_raised(Raised::default()),
            }
        }
        let floor = self.floor_level();
        let grounded = self.lowest_span_grounded(rules);
        let e = &self.evidence;
        let confident = |s: &&Span| s.confidence >= rules.threshold;
        let spans = &e.spans[..usize::from(e.span_count)];
        // Only the lowest span can stand on the floor; its underside is the floor then.
        let underside = |i: usize, s: &Span| {
            if i == 0 && grounded {
                0.0
            } else {
                s.lo_m - floor
            }
        };
        let lowest = spans.iter().enumerate().find(|(_, s)| confident(s));
        let dropped = e.drop_confidence >= rules.threshold;
        let lethal_span = spans
            .iter()
            .enumerate()
            .filter(|(_, s)| confident(s))
            .any(|(i, s)| {
                s.hi_m - floor > rules.step_height && underside(i, s) < rules.robot_height
            });
        let (class, confidence) = match lowest {
            Some((i, s)) if i == 0 && grounded => (Class::Obstacle, s.confidence),
            _ if dropped => (Class::DropOff, e.drop_confidence),
            Some((_, s)) => (Class::Overhang, s.confidence),
            None if self.floor_seen(rules) => (Class::Floor, e.floor.confidence),
            None => (Class::Unknown, 0.0),
        };
        self.class = class;
        self.confidence = confidence;
        self.clearance_m = lowest.map_or(f32::INFINITY, |(i, s)| underside(i, s).max(0.0));
        self.cost = match class {
            Class::Unknown => COST_UNKNOWN,
            Class::DropOff => COST_LETHAL,
            _ if lethal_span => COST_LETHAL,
            Class::Obstacle => {
                let top = lowest.map_or(0.0, |(_, s)| s.hi_m - floor);
                low_obstacle_cost(top, rules.step_height)
            }
            Class::Floor | Class::Overhang => COST_FREE,
        };
    }

    /// The layers of a cell whose lowest confident span is a raised floor:
    /// floor, lethal at an edge or under anything above it that is in the
    /// robot's way.
    fn refresh_raised(&mut self, rules: &Rules) {
        let level = self.raised_m;
        let mut confident = self
            .spans()
            .iter()
            .filter(|s| s.confidence >= rules.threshold)
            .copied();
        let ground_confidence = confident
            .next()
            .map_or(self.evidence.floor.confidence, |s| s.confidence);
        let (mut in_the_way, mut clearance) = (false, f32::INFINITY);
        for s in confident {
            clearance = clearance.min((s.lo_m - level).max(0.0));
            in_the_way |= s.lo_m - level < rules.robot_height && s.hi_m - level > rules.step_height;
        }
        self.class = Class::Floor;
        self.confidence = ground_confidence;
        self.clearance_m = clearance;
        self.cost = if self.raised_flags & RAISED_EDGE != 0 || in_the_way {
            COST_LETHAL
        } else if self.raised_flags & RAISED_STEEPISH != 0 {
            COST_LETHAL - 1
        } else {
            COST_FREE
        };
    }

    fn refresh_elevation(&mut self) {
        let e = &self.evidence;
        let floor = (e.floor.weight > 0.0).then_some((
            e.floor.mean_m,
            e.floor.weight,
            e.floor.min_m,
            e.floor.max_m,
        ));
        let spans = e.spans[..usize::from(e.span_count)]
            .iter()
            .map(|s| (s.mean_m, s.weight.max(f32::MIN_POSITIVE), s.lo_m, s.hi_m));
        let (mut sum, mut weight, mut min, mut max) =
            (0.0f32, 0.0f32, f32::INFINITY, f32::NEG_INFINITY);
        for (mean, w, lo, hi) in floor.into_iter().chain(spans) {
            sum += mean * w;
            weight += w;
            min = min.min(lo);
            max = max.max(hi);
        }
        if weight > 0.0 {
            self.elevation_mean_m = sum / weight;
            self.elevation_min_m = min;
            self.elevation_max_m = max;
        } else {
            self.elevation_mean_m = f32::NAN;
            self.elevation_min_m = f32::NAN;
            self.elevation_max_m = f32::NAN;
        }
    }
}

/// 1..=253 in proportion to how close a low obstacle comes to the step height.
fn low_obstacle_cost(top_m: f32, step_m: f32) -> u8 {
    if step_m <= 0.0 {
        return COST_LETHAL - 1;
    }
    let f = (top_m / step_m).clamp(0.0, 1.0);
    1 + (f * f32::from(COST_LETHAL - 2)).round() as u8
}

fn nearest_span(spans: &[Span], z: f32) -> usize {
    let gap = |s: &Span| (s.lo_m - z).max(z - s.hi_m).max(0.0);
    let mut best = 0;
    for (i, s) in spans.iter().enumerate() {
        if gap(s) < gap(&spans[best]) {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rules() -> Rules {
        Rules::new(&MapConfig::default())
    }

    fn hit(cell: &mut Cell, z: f32) {
        cell.observe(Observation::Return(z), &rules(), Provenance::default());
    }

    /// A cell with a thin surface three returns strong at `z`.
    fn surface_at(z: f32) -> Cell {
        let mut cell = Cell::default();
        for dz in [0.0, 0.004, -0.004] {
            hit(&mut cell, z + dz);
        }
        cell
    }

    #[test]
    fn a_thin_surface_beside_a_floor_at_its_height_is_raised_floor() {
        // Default map: 5 cm cells, 6°: neighbours may differ by
        // 0.05 tan 6° + 5 mm = 10.3 mm.
        let r = rules();
        assert!((r.ground_step - (0.05 * 6f32.to_radians().tan() + 0.005)).abs() < 1e-6);
        let mut cell = surface_at(0.2);
        assert!(cell.is_lethal());
        let flush = [Some(0.198), None, None, Some(0.202)];
        assert!(cell.settle((flush, [None; 4]), None, &r));
        assert_eq!((cell.class, cell.cost), (Class::Floor, COST_FREE));
        assert!((cell.raised_floor_m().unwrap() - 0.2).abs() < 1e-6);
        // Settling again with the same neighbours changes nothing.
        assert!(!cell.settle((flush, [None; 4]), None, &r));
        // Too far from every neighbour: an obstacle again.
        assert!(cell.settle(([Some(0.17), None, None, None], [None; 4]), None, &r));
        assert!(cell.is_lethal() && cell.raised_floor_m().is_none());
    }

    #[test]
    fn a_raised_floor_beside_a_drop_or_too_steep_is_lethal() {
        let r = rules();
        let mut side = surface_at(0.2);
        side.settle(([Some(0.195), Some(0.0), None, None], [None; 4]), None, &r);
        assert_eq!(side.class, Class::Floor);
        assert!(side.is_lethal(), "0.2 m above the floor beside it");
        // 0.18 and 0.22 either side over 0.1 m: a rise of 0.04, less the
        // 1 cm two surfaces' noise may make, is 0.3 a metre, steeper than
        // tan 6° = 0.105.
        let mut steep = surface_at(0.2);
        steep.settle(([Some(0.18), Some(0.22), None, None], [None; 4]), None, &r);
        assert!(steep.is_lethal());
        // A 1:12 ramp (4.8°) whose cells two away either side read 4 mm
        // steeper than it (0.0207 over 0.2 m, 0.1035 a metre) is no
        // steeper than 6° (0.105); an 8° slope (0.0281 over 0.2 m, 0.14 a
        // metre, 0.09 beyond the noise) is, but within the noise: costly,
        // not lethal; a 10° slope (0.0353, 0.126 beyond the noise) is
        // lethal.
        let mut ramp = surface_at(0.2);
        let line = |rise: f32| {
            let at = |k: f32| Some(0.2 + k * rise / 4.0);
            (
                [at(-1.0), at(1.0), None, None],
                [at(-2.0), at(2.0), None, None],
            )
        };
        ramp.settle(line(0.0207), None, &r);
        assert!(!ramp.is_lethal());
        assert_eq!(ramp.cost, COST_FREE);
        let mut eight = surface_at(0.2);
        eight.settle(line(0.0281), None, &r);
        assert_eq!((eight.class, eight.cost), (Class::Floor, COST_LETHAL - 1));
        let mut ten = surface_at(0.2);
        ten.settle(line(0.0353), None, &r);
        assert!(ten.is_lethal());
        let mut gentle = surface_at(0.2);
        gentle.settle(
            ([Some(0.197), Some(0.203), None, None], [None; 4]),
            None,
            &r,
        );
        assert!(!gentle.is_lethal());
    }

    #[test]
    fn a_surface_at_the_level_the_vehicle_stands_on_is_floor_unjoined() {
        // A landing 0.5 m up, no neighbour seen: a box's top to a vehicle
        // on the ground floor, floor to one standing on the landing
        // (within the 4 cm floor tolerance of its height), and still a
        // box's top to one standing 0.3 m up.
        let r = rules();
        let mut far = surface_at(0.5);
        assert!(!far.settle(([None; 4], [None; 4]), None, &r));
        assert_ne!(far.class, Class::Floor);
        assert!(far.settle(([None; 4], [None; 4]), Some(0.47), &r));
        assert_eq!(far.raised_floor_m(), Some(0.5));
        assert!(!far.is_lethal());
        let mut other = surface_at(0.5);
        other.settle(([None; 4], [None; 4]), Some(0.3), &r);
        assert_eq!(other.raised_floor_m(), None);
    }

    #[test]
    fn a_wall_s_foot_and_a_thick_span_are_no_floor() {
        let r = rules();
        // Floor returns at 0 and a thin span at 4.5 cm in one cell: the foot
        // of a vertical face.
        let mut foot = surface_at(0.045);
        hit(&mut foot, 0.0);
        hit(&mut foot, 0.0);
        assert!(!foot.settle(([Some(0.04), Some(0.045), None, None], [None; 4]), None, &r));
        assert!(foot.raised_floor_m().is_none());
        let mut thick = surface_at(0.2);
        hit(&mut thick, 0.25);
        assert!(!thick.settle(([Some(0.2), None, None, None], [None; 4]), None, &r));
        // A raised floor that grows thick (someone steps on the ramp) is
        // an obstacle again.
        let mut ramp = surface_at(0.2);
        ramp.settle(([Some(0.2), None, None, None], [None; 4]), None, &r);
        assert!(!ramp.is_lethal());
        hit(&mut ramp, 0.28);
        assert!(ramp.is_lethal() && ramp.raised_floor_m().is_none());
    }

    #[test]
    fn a_cell_keeps_to_its_136_bytes() {
        // The fusion walks cells in memory: a cell grown by a word costs
        // it a fifth of its speed (`benches/map_fusion.rs`).
        assert!(std::mem::size_of::<Cell>() <= 136);
    }

    #[test]
    fn a_fresh_cell_is_unknown() {
        let c = Cell::default();
        assert!(!c.is_known() && !c.is_lethal());
        assert_eq!(c.cost, COST_UNKNOWN);
        assert_eq!(c, Cell::default());
    }

    #[test]
    fn confidence_rises_and_falls_linearly_and_saturates() {
        let r = rules();
        let mut c = Cell::default();
        hit(&mut c, 0.5);
        assert!((c.spans()[0].confidence - 0.3).abs() < 1e-6);
        hit(&mut c, 0.5);
        assert!((c.spans()[0].confidence - 0.6).abs() < 1e-6);
        for _ in 0..5 {
            hit(&mut c, 0.5);
        }
        assert_eq!(c.spans()[0].confidence, 1.0);
        assert!(c.pass(0.4, 0.41, 0.0, &r));
        assert!((c.spans()[0].confidence - 0.92).abs() < 1e-6);
    }

    #[test]
    fn elevation_is_the_weighted_average_of_sensed_and_accumulated() {
        let mut c = Cell::default();
        hit(&mut c, 0.50);
        hit(&mut c, 0.56);
        hit(&mut c, 0.53);
        // (0.50·1 + 0.56)/2 = 0.53; (0.53·2 + 0.53)/3 = 0.53.
        assert!((c.elevation_mean_m - 0.53).abs() < 1e-6);
        assert_eq!(c.elevation_min_m, 0.50);
        assert_eq!(c.elevation_max_m, 0.56);
        // With a cap of 20 the 22nd return weighs 1/21 against the rest.
        let mut c = Cell::default();
        for _ in 0..21 {
            hit(&mut c, 0.3);
        }
        hit(&mut c, 0.3 + 0.021);
        assert!(
            (c.elevation_mean_m - (0.3 + 0.001)).abs() < 1e-5,
            "{}",
            c.elevation_mean_m
        );
    }

    #[test]
    fn returns_far_apart_make_two_spans_and_a_third_joins_the_nearest() {
        let mut c = Cell::default();
        hit(&mut c, 0.75);
        hit(&mut c, 0.30);
        assert_eq!(c.spans().len(), 2);
        assert_eq!(c.spans()[0].lo_m, 0.30);
        hit(&mut c, 1.20);
        assert_eq!(c.spans().len(), 2);
        assert_eq!((c.spans()[1].lo_m, c.spans()[1].hi_m), (0.75, 1.20));
        // Filling the gap merges the two.
        for z in [0.45, 0.54, 0.62] {
            hit(&mut c, z);
        }
        assert_eq!(c.spans().len(), 2);
        hit(&mut c, 0.70);
        assert_eq!(c.spans().len(), 1);
        assert_eq!((c.spans()[0].lo_m, c.spans()[0].hi_m), (0.30, 1.20));
    }

    #[test]
    fn a_pass_below_a_surface_contradicts_it_and_a_graze_above_does_not() {
        let r = rules();
        let mut c = Cell::default();
        hit(&mut c, 0.75);
        hit(&mut c, 0.75);
        let before = c.spans()[0].confidence;
        // Beams about to hit the same surface further on (ending at 0.75).
        assert!(!c.pass(0.752, 0.76, 0.75, &r), "grazing above");
        assert!(
            !c.pass(0.74, 0.745, 0.75, &r),
            "within the surface tolerance"
        );
        assert!(c.pass(0.72, 0.725, 0.75, &r), "through where it was");
        // A beam that goes on to the floor passes where the surface was.
        assert!(c.pass(0.745, 0.755, 0.0, &r), "on its way to the floor");
        assert!(
            !c.pass(0.752, 0.76, 0.0, &r),
            "above it, on its way to the floor"
        );
        assert!(c.spans()[0].confidence < before);
    }

    #[test]
    fn a_pass_beneath_clears_a_thing_standing_on_the_floor_and_wears_an_overhang_down_slowly() {
        let r = rules();
        // No floor seen: the span is taken to stand on the floor, and a beam
        // passing beneath it says it does not.
        let mut standing = Cell::default();
        hit(&mut standing, 0.75);
        hit(&mut standing, 0.75);
        assert_eq!(standing.class, Class::Obstacle);
        assert!(standing.pass(0.30, 0.31, 0.0, &r));
        let standing_after = standing.spans()[0].confidence;
        // Floor seen beneath: an overhang. The same pass is consistent with
        // it but, repeated scan after scan, says it has gone: it costs the
        // overhang `pass_under_fall`, half what a contradiction costs.
        let mut overhang = Cell::default();
        hit(&mut overhang, 0.0);
        hit(&mut overhang, 0.0);
        hit(&mut overhang, 0.75);
        hit(&mut overhang, 0.75);
        assert_eq!(overhang.class, Class::Overhang);
        assert!((overhang.clearance_m - 0.75).abs() < 1e-6);
        let before = overhang.spans()[0].confidence;
        assert!(overhang.pass(0.30, 0.31, 0.0, &r));
        let after = overhang.spans()[0].confidence;
        assert!((before - after - 0.04).abs() < 1e-6, "{before} {after}");
        assert!(
            (0.6 - standing_after - 0.08).abs() < 1e-6,
            "{standing_after}"
        );
    }
}
