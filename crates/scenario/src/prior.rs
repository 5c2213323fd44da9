//! A run against an a priori map (`[prior]`, `--prior MAP.yaml`): a
//! world's building plan as a map_server image, and the changes between
//! what the scanner saw and what the prior says.
//!
//! A cell the map holds lethal (an obstacle or a drop-off) where the prior
//! is free, with nothing occupied on the prior within `change_margin_m`,
//! has *appeared* (a new partition, a cart moved there); a cell the map
//! holds as open floor where the prior is occupied, with nothing free on
//! the prior within the margin, has *vanished* (a cart moved away). A
//! cell's latest verdict stands: each evaluation looks at the cells beams
//! reached since the last, and a cell that agrees again is no change. At
//! the end, changes are the groups of at least `change_min_cells` cells
//! of one kind (cells within the margin of each other joined), each with its extent, when it
//! was first seen, and (the simulator knows) the world's obstacle that
//! stands in most of its cells now. A walker's ghost trail in the map is
//! a change too: the map holds it.

use std::collections::BTreeMap;

use map::localise::{self, Localiser, LocaliserConfig};
use map::{CellIndex, Class, Fusion, Grid, GridImage, OccupancyImage, PriorCell};
use scan::{Pose2, Scan, wrap_angle};
use serde::{Deserialize, Serialize};
use world::{ObstacleIndex, Plan, PlanCell, World};

use crate::runner::round6;
use crate::spec::PriorSpec;

/// A building plan as map_server's occupancy image.
pub fn plan_image(plan: &Plan) -> OccupancyImage {
    GridImage {
        width: plan.width,
        height: plan.height,
        pixels: plan
            .cells
            .iter()
            .map(|c| map::plan_pixel(*c != PlanCell::Off, *c == PlanCell::Occupied))
            .collect(),
        resolution_m: plan.resolution_m,
        origin_m: plan.origin_m,
    }
}

/// How a place differs from the prior.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChangeKind {
    /// Lethal in the map, free on the prior.
    Appeared,
    /// Open floor in the map, occupied on the prior.
    Vanished,
}

/// One change between the map and the prior.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PriorChange {
    /// Appeared or vanished.
    pub kind: ChangeKind,
    /// Its cells.
    pub cells: usize,
    /// Their area, m².
    pub area_m2: f64,
    /// The mean of their centres, world x, y.
    pub centre_xy: [f64; 2],
    /// The lower-left corner of their extent.
    pub min_xy: [f64; 2],
    /// The upper-right corner.
    pub max_xy: [f64; 2],
    /// When the first of them was first seen changed, seconds.
    pub first_seen_s: f64,
    /// The world's obstacle standing in most of its cells at the end
    /// (ground truth; `null` where nothing stands, as where a thing
    /// vanished).
    pub obstacle: Option<String>,
}

/// The run's prior: what it was and where the map differed from it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PriorReport {
    /// The prior's YAML file.
    pub map: String,
    /// Its weight in the fusion (returns' worth).
    pub weight: f64,
    /// Cells the map knew where the prior said something.
    pub cells_compared: u64,
    /// Of those, cells where the two agreed (at the run's end).
    pub cells_agreeing: u64,
    /// The changes, first seen first.
    pub changes: Vec<PriorChange>,
    /// How well the robot knew where it was, when it localised against
    /// the prior ([`PriorSpec::localise`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub localisation: Option<LocalisationReport>,
}

/// The robot's pose error over a run, with localisation against the
/// prior and without (its raw odometry), against the true pose at each
/// scan's end.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LocalisationReport {
    /// Matches tried.
    pub matches: u64,
    /// Matches whose correction was taken.
    pub accepted: u64,
    /// The corrected pose's position error, metres.
    pub pose_error_m: ErrorStats,
    /// Its heading error, degrees.
    pub heading_error_deg: ErrorStats,
    /// The raw odometry's position error, metres.
    pub odometry_error_m: ErrorStats,
    /// Its heading error, degrees.
    pub odometry_heading_error_deg: ErrorStats,
}

/// Mean, largest and final of an error over a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ErrorStats {
    /// The mean over the scans.
    pub mean: f64,
    /// The largest.
    pub max: f64,
    /// At the last scan.
    pub last: f64,
}

/// Accumulates an [`ErrorStats`].
#[derive(Clone, Debug, Default)]
pub struct ErrorTally {
    sum: f64,
    n: u64,
    max: f64,
    last: f64,
}

impl ErrorTally {
    /// Adds one error.
    pub fn add(&mut self, e: f64) {
        if e.is_finite() {
            self.sum += e;
            self.n += 1;
            self.max = self.max.max(e);
            self.last = e;
        }
    }

    /// The statistics so far (rounded to a millionth).
    pub fn stats(&self) -> ErrorStats {
        ErrorStats {
            mean: round6(if self.n > 0 {
                self.sum / self.n as f64
            } else {
                0.0
            }),
            max: round6(self.max),
            last: round6(self.last),
        }
    }
}

/// The robot localising against the prior through a run: its
/// [`Localiser`] and the pose errors with and without it.
pub struct Localisation {
    localiser: Localiser,
    matches: u64,
    accepted: u64,
    corrected: (ErrorTally, ErrorTally),
    odometry: (ErrorTally, ErrorTally),
}

impl Localisation {
    /// Localising against `prior` with a scanner on `mount`, with the
    /// localiser's defaults ([`LocaliserConfig`]).
    pub fn new(prior: &map::PriorMap, mount: scan::Mount) -> Localisation {
        Localisation {
            localiser: Localiser::new(prior, mount, LocaliserConfig::default()),
            matches: 0,
            accepted: 0,
            corrected: Default::default(),
            odometry: Default::default(),
        }
    }

    /// Takes a scan straight from the source (its motion the raw
    /// odometry), matches when due, and puts it in the prior's frame;
    /// `truth` is the vehicle's true pose at the scan's end, for the
    /// errors.
    pub fn step(&mut self, scan: &mut Scan, truth: &Pose2) {
        let odometry = scan.motion.end.pose;
        if let Some(m) = self.localiser.observe(scan) {
            self.matches += u64::from(m.registration.is_some());
            self.accepted += u64::from(m.outcome == localise::Outcome::Accepted);
        }
        self.localiser.correct(scan);
        tally(&mut self.corrected, &scan.motion.end.pose, truth);
        tally(&mut self.odometry, &odometry, truth);
    }

    /// The report of the run so far.
    pub fn report(&self) -> LocalisationReport {
        LocalisationReport {
            matches: self.matches,
            accepted: self.accepted,
            pose_error_m: self.corrected.0.stats(),
            heading_error_deg: self.corrected.1.stats(),
            odometry_error_m: self.odometry.0.stats(),
            odometry_heading_error_deg: self.odometry.1.stats(),
        }
    }
}

/// Adds the position and heading errors of `pose` against `truth`.
fn tally(errors: &mut (ErrorTally, ErrorTally), pose: &Pose2, truth: &Pose2) {
    errors.0.add((pose.x - truth.x).hypot(pose.y - truth.y));
    errors
        .1
        .add(wrap_angle(pose.yaw - truth.yaw).abs().to_degrees());
}

/// What a cell's latest look said against the prior.
#[derive(Copy, Clone, Debug)]
struct Seen {
    kind: ChangeKind,
    first_seen_s: f64,
}

/// Follows the map against the prior through a run.
pub struct PriorChanges {
    fusion: Fusion,
    spec: PriorSpec,
    res: f64,
    margin_cells: i64,
    /// Cells whose latest look differed from the prior.
    changed: BTreeMap<(i64, i64), Seen>,
    /// Cells compared, and whether they agreed, at their latest look.
    compared: BTreeMap<(i64, i64), bool>,
    since_s: f64,
}

impl PriorChanges {
    /// Starts following a map of cells of `res` against the prior `fusion` holds.
    pub fn new(fusion: Fusion, spec: PriorSpec, res: f64) -> PriorChanges {
        let margin_cells = (spec.change_margin_m / res).round() as i64;
        PriorChanges {
            fusion,
            spec,
            res,
            margin_cells,
            changed: BTreeMap::new(),
            compared: BTreeMap::new(),
            since_s: f64::NEG_INFINITY,
        }
    }

    /// The prior, fused with its weight.
    pub fn fusion(&self) -> &Fusion {
        &self.fusion
    }

    /// Looks at the cells beams reached since the last look, at `t_s`.
    pub fn look(&mut self, grid: &Grid, t_s: f64) {
        let since = self.since_s;
        for (c, cell) in grid.cells_seen_since(since) {
            if cell.is_known() && cell.last_seen_s >= since {
                self.judge_cell(c, cell, t_s);
            }
        }
        self.since_s = t_s;
    }

    fn judge_cell(&mut self, c: CellIndex, cell: &map::Cell, t_s: f64) {
        let here = self.fusion.prior().at_cell(c, self.res);
        if here == PriorCell::Unknown {
            return;
        }
        let key = (c.x, c.y);
        let lethal = cell.is_lethal();
        let open = cell.class == Class::Floor && cell.cost == map::COST_FREE;
        let change = if lethal && here == PriorCell::Free && !self.near(c, PriorCell::Occupied) {
            Some(ChangeKind::Appeared)
        } else if open && here == PriorCell::Occupied && !self.near(c, PriorCell::Free) {
            Some(ChangeKind::Vanished)
        } else {
            None
        };
        self.compared.insert(key, change.is_none());
        match change {
            Some(kind) => {
                let first_seen_s = match self.changed.get(&key) {
                    Some(s) if s.kind == kind => s.first_seen_s,
                    _ => t_s,
                };
                self.changed.insert(key, Seen { kind, first_seen_s });
            }
            None => {
                self.changed.remove(&key);
            }
        }
    }

    /// Whether the prior says `what` within the margin of cell `c`.
    fn near(&self, c: CellIndex, what: PriorCell) -> bool {
        std::iter::once((c.x, c.y))
            .chain(around((c.x, c.y), self.margin_cells))
            .any(|(x, y)| self.fusion.prior().at_cell(CellIndex::new(x, y), self.res) == what)
    }

    /// The report: the prior, the cells compared and the changes, each
    /// named by the world's obstacle standing in most of its cells.
    pub fn report(&self, world: &World) -> PriorReport {
        let mut changes: Vec<PriorChange> = groups(&self.changed, self.margin_cells.max(1))
            .into_iter()
            .filter(|g| g.len() >= self.spec.change_min_cells)
            .map(|g| self.change(&g, world))
            .collect();
        changes.sort_by(|a, b| {
            (a.first_seen_s, a.centre_xy[0], a.centre_xy[1])
                .partial_cmp(&(b.first_seen_s, b.centre_xy[0], b.centre_xy[1]))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        PriorReport {
            map: self.spec.map.display().to_string(),
            weight: self.spec.weight,
            cells_compared: self.compared.len() as u64,
            cells_agreeing: self.compared.values().filter(|a| **a).count() as u64,
            changes,
            localisation: None,
        }
    }

    fn change(&self, cells: &[((i64, i64), Seen)], world: &World) -> PriorChange {
        let res = self.res;
        let n = cells.len() as f64;
        let (mut sx, mut sy) = (0.0, 0.0);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut first = f64::INFINITY;
        for ((x, y), seen) in cells {
            let (cx, cy) = CellIndex::new(*x, *y).centre(res);
            (sx, sy) = (sx + cx, sy + cy);
            lo = [lo[0].min(*x as f64 * res), lo[1].min(*y as f64 * res)];
            hi = [
                hi[0].max((*x + 1) as f64 * res),
                hi[1].max((*y + 1) as f64 * res),
            ];
            first = first.min(seen.first_seen_s);
        }
        PriorChange {
            kind: cells[0].1.kind,
            cells: cells.len(),
            area_m2: round6(n * res * res),
            centre_xy: [round6(sx / n), round6(sy / n)],
            min_xy: lo.map(round6),
            max_xy: hi.map(round6),
            first_seen_s: round6(first),
            obstacle: standing_in(world, cells.iter().map(|(c, _)| *c), res),
        }
    }
}

/// The obstacle (not a drop-off's pit, a person only where they stand
/// now) standing in most of `cells`, if any stands in one.
fn standing_in(world: &World, cells: impl Iterator<Item = (i64, i64)>, res: f64) -> Option<String> {
    let mut counts = vec![0usize; world.obstacles().len()];
    for (x, y) in cells {
        let lo = [x as f64 * res, y as f64 * res];
        let hi = [lo[0] + res, lo[1] + res];
        for (o, count) in counts.iter_mut().enumerate() {
            let o = o as ObstacleIndex;
            if world.occupies(o, lo, hi, -100.0, 100.0) {
                *count += 1;
            }
        }
    }
    let (best, &n) = counts
        .iter()
        .enumerate()
        .max_by_key(|(i, n)| (**n, usize::MAX - i))?;
    (n > 0).then(|| world.obstacles()[best].id.clone())
}

/// The groups of cells of one kind, a cell joining a group when it lies
/// within `reach` cells of one of it along both axes (1: 8-connected),
/// each in key order.
fn groups(changed: &BTreeMap<(i64, i64), Seen>, reach: i64) -> Vec<Vec<((i64, i64), Seen)>> {
    let mut done = std::collections::BTreeSet::new();
    let mut out = Vec::new();
    for (&start, seen) in changed {
        if !done.insert(start) {
            continue;
        }
        let mut group = vec![(start, *seen)];
        let mut stack = vec![start];
        while let Some((x, y)) = stack.pop() {
            for n in around((x, y), reach) {
                let Some(s) = changed.get(&n) else { continue };
                if s.kind == seen.kind && done.insert(n) {
                    group.push((n, *s));
                    stack.push(n);
                }
            }
        }
        group.sort_by_key(|(c, _)| *c);
        out.push(group);
    }
    out
}

/// The cells within `reach` of `c` along both axes, `c` aside.
fn around(c: (i64, i64), reach: i64) -> impl Iterator<Item = (i64, i64)> {
    (-reach..=reach)
        .flat_map(move |dy| (-reach..=reach).map(move |dx| (c.0 + dx, c.1 + dy)))
        .filter(move |n| *n != c)
}
