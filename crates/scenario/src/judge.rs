//! The judge: the map against the world's ground truth.
//!
//! For a robot of a given height, an obstacle's *hazard footprint* is the
//! set of floor cells above which the obstacle occupies height between the
//! robot's step height and its top (for a drop-off: the cells over the
//! hole). A hazard cell is *swept* once a beam's trace (in plan, from the
//! sensor to where the beam ended) has crossed it. An obstacle is
//! *detected* at the first evaluation at which at least `detect_fraction`
//! of its swept hazard cells are marked lethal in the map, with a one-cell
//! tolerance (a lethal cell among the 3 × 3 around a hazard cell counts);
//! the robot's distance to it then is the warning distance. It is *missed*
//! when a beam's echo came from it but it was never detected, and
//! *unobservable* when no beam ever returned from it (above the sensor, or
//! hidden). Detection counts only once at least `min_swept_share` of the
//! part of the footprint the whole run sweeps has been swept, so that a few
//! cells seen first (a table's leg) do not stand for the whole — or once
//! its *front face* is in plain view: the boundary cells of its footprint
//! with a side facing the robot, of which one unbroken run, consecutive in
//! bearing from the robot and holding at least three quarters of them, is
//! swept and marked (a lethal or drop-off cell among the 3 × 3 around
//! each; [`crate::front_face`]). A chest whose top lies below the sensor
//! is seen face-on long before beams reach its top, and counts then as a
//! taller one does; a table's leg marks a cell or two of its top's near
//! edge, not the edge. A drop-off counts once its front face, the edge
//! nearest the robot, is in plain view, however little of the hole's
//! area is marked: beyond its edge the scanner sees the hole only at
//! grazing angles, if at all, and a planner that will not cross the edge
//! needs no more. A static
//! obstacle's detection must *hold* until the robot has passed it (all
//! its footprint behind the robot's centre): if its lethal cells fall
//! below half the most they had been since, while it lies within the
//! map's window, the detection is *lost* then
//! ([`ObstacleVerdict::lost_s`]), and a `detected` expectation fails.
//!
//! The floor's own edge is a drop-off: the cells beyond the world's floor
//! bounds are a hazard too (a mapper that marks the missing floor there is
//! right), though no obstacle's. A floor patch (a ramp, a level, a step)
//! is judged by its hazards for the robot ([`terrain`]): its steps and
//! side drops, and its surface where too steep; a ramp the robot climbs is
//! floor. A drop-off whose hole the wheels roll across is no hazard.
//!
//! A lethal cell more than a cell away from every hazard footprint, that a
//! beam reached within the last `grace_s` seconds, is a *false positive* —
//! unless a moving obstacle covered it earlier in the run: then it is a
//! *ghost* (where a person was), counted apart. Cells a moving obstacle
//! covered within the last `grace_s` seconds are neither: the map needs a
//! few scans to clear them. Ghosts are a limit of a forward-moving tilted
//! scanner more than of the mapper: a leg seen at 0.1 m and gone is, from
//! then on, only ever seen over from higher up, which cannot tell it from a
//! 0.1 m obstacle.

use map::{CellIndex, CellRect, Class, Grid};
use nalgebra::{Isometry3, Point3};
use scan::{HitTruth, Pose2, Reading, Scan, beam_direction_sensor};
use world::{Kind, ObstacleIndex, World};

use crate::cells::{CellLists, CellSet, ListedCells};
use crate::front_face::{self, BoundaryCell};
use crate::path_track::PathTrack;
use crate::spec::RobotSpec;
use crate::terrain;

/// How many false-positive cells a report lists by position.
const FALSE_POSITIVE_SAMPLE: usize = 20;

/// What the judge needs of a map: which cells are known and which lethal.
pub trait MapView {
    /// Whether the cell is held and lethal.
    fn is_lethal(&self, c: CellIndex) -> bool;
    /// For a known cell, whether it is lethal and when a beam last reached
    /// it; `None` for an unknown cell.
    fn cell_state(&self, c: CellIndex) -> Option<(bool, f64)>;
    /// Calls `f` with every known cell, whether it is lethal, and when a
    /// beam last reached it, in an order that does not change between calls.
    fn for_each_known(&self, f: &mut dyn FnMut(CellIndex, bool, f64));

    /// The cells the map holds, when it is a window over the world (every
    /// cell outside it unknown, or kept as it was when it left): what a
    /// move of the window can have changed. `None` (the default): the
    /// judge cannot tell, and looks at every footprint at every evaluation.
    fn window(&self) -> Option<CellRect> {
        None
    }

    /// Whether each cell of `rect` is held and lethal, row by row from its
    /// lowest y, each row from its lowest x, into `out` (cleared first):
    /// [`MapView::is_lethal`] of every cell, which a map may answer faster
    /// in bulk.
    fn lethal_in(&self, rect: CellRect, out: &mut Vec<bool>) {
        out.clear();
        out.extend(rect.iter().map(|c| self.is_lethal(c)));
    }

    /// [`MapView::for_each_known`], in the same order, but free to skip the
    /// cells a beam last reached before `since_s`: a map that stamps every
    /// change with the time of the beam that made it (as [`Grid`] does)
    /// skips them, so that the judge looks only at what changed.
    fn for_each_known_seen_since(&self, since_s: f64, f: &mut dyn FnMut(CellIndex, bool, f64)) {
        let _ = since_s;
        self.for_each_known(f);
    }

    /// Whether the cell is held as a drop-off (missing floor). The default
    /// cannot tell and says no.
    fn is_drop_off(&self, c: CellIndex) -> bool {
        let _ = c;
        false
    }
}

impl MapView for Grid {
    fn is_lethal(&self, c: CellIndex) -> bool {
        self.get(c).is_some_and(|cell| cell.is_lethal())
    }

    fn lethal_in(&self, rect: CellRect, out: &mut Vec<bool>) {
        out.clear();
        out.extend(
            rect.iter()
                .map(|c| self.get(c).is_some_and(|cell| cell.is_lethal())),
        );
    }

    fn window(&self) -> Option<CellRect> {
        Some(Grid::window(self))
    }

    fn is_drop_off(&self, c: CellIndex) -> bool {
        self.get(c).is_some_and(|cell| cell.class == Class::DropOff)
    }

    fn cell_state(&self, c: CellIndex) -> Option<(bool, f64)> {
        self.get(c)
            .filter(|cell| cell.is_known())
            .map(|cell| (cell.is_lethal(), cell.last_seen_s))
    }

    fn for_each_known(&self, f: &mut dyn FnMut(CellIndex, bool, f64)) {
        self.for_each_known_seen_since(f64::NEG_INFINITY, f);
    }

    fn for_each_known_seen_since(&self, since_s: f64, f: &mut dyn FnMut(CellIndex, bool, f64)) {
        for (index, cell) in self.cells_seen_since(since_s) {
            if cell.is_known() {
                f(index, cell.is_lethal(), cell.last_seen_s);
            }
        }
    }
}

/// An obstacle's status at the end of a run.
///
/// Serialised as its [`Status::name`].
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Enough of its swept hazard footprint was marked lethal.
    Detected,
    /// Beams returned from it, but the map never marked enough of it.
    Missed,
    /// No beam ever returned from it.
    Unobservable,
}

impl Status {
    /// The word used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Status::Detected => "detected",
            Status::Missed => "missed",
            Status::Unobservable => "unobservable",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The judge's parameters.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct JudgeConfig {
    /// Cell size (the map's), metres.
    pub resolution_m: f64,
    /// The robot whose hazards are judged.
    pub robot: RobotSpec,
    /// The share of the swept hazard footprint that must be lethal.
    pub detect_fraction: f64,
    /// The least share of the footprint the whole run sweeps that must have
    /// been swept before a detection counts.
    pub min_swept_share: f64,
    /// How long the map may take to catch up with a moving obstacle: cells
    /// it covered this recently are not false positives, and a lethal cell
    /// counts as a false positive only if a beam reached it this recently.
    pub grace_s: f64,
}

/// What the judge found about one obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleVerdict {
    /// Its index in the world.
    pub index: ObstacleIndex,
    /// Its id.
    pub id: String,
    /// Its kind.
    pub kind: Kind,
    /// Its status.
    pub status: Status,
    /// When it was first detected, seconds.
    pub first_detected_s: Option<f64>,
    /// The robot's distance to it then, metres.
    pub warning_distance_m: Option<f64>,
    /// How far the robot then still had to drive along its path to meet
    /// it ([`crate::along_path`]), metres; `None` when it was not detected
    /// or the judge was given no path ([`Judge::with_path`]).
    pub path_warning_distance_m: Option<f64>,
    /// The cells of its hazard footprint (at the end of the run).
    pub hazard_cells: usize,
    /// How many of them a beam swept.
    pub swept_cells: usize,
    /// The best share of its swept hazard footprint marked lethal at any
    /// evaluation that counted (see [`JudgeConfig::min_swept_share`]).
    pub best_lethal_fraction: f64,
    /// How many beams returned from it.
    pub echoes: u64,
    /// When its detection was last lost (its footprint's lethal cells fell
    /// below half the most it had shown) before the robot passed it, after
    /// it was first detected; `None` when it held (and for people).
    pub lost_s: Option<f64>,
}

/// One evaluation of one obstacle.
#[derive(Copy, Clone, Debug, PartialEq)]
struct Sample {
    t_s: f64,
    swept: u32,
    marked: u32,
    /// The robot's distance to it, when enough was marked to detect it
    /// (a share of the swept footprint, or the front face).
    distance_m: Option<f64>,
    /// Enough of the swept footprint was marked (`detect_fraction`): a
    /// detection once enough of the footprint is swept.
    share_marked: bool,
    /// Its front face was in plain view: a detection at once.
    face_in_view: bool,
    /// Where the robot truly was.
    robot: Pose2,
    /// The warning distance along the path, for a moving obstacle (where
    /// it was then), when enough was marked; a static one's is worked out
    /// for its first detection alone ([`Judge::verdicts`]).
    path_warning_m: Option<f64>,
}

/// What the evaluations with one number of swept cells found: all a
/// detection needs of them, so that a track's memory is bounded by its
/// footprint's size, not by the length of the run.
#[derive(Copy, Clone, Debug, PartialEq)]
struct SweptGroup {
    /// The first evaluation (by its number) that detected the obstacle.
    first_detection: Option<(u64, Sample)>,
    /// The most cells marked at any of them.
    most_marked: u32,
}

#[derive(Clone, Debug)]
struct Track {
    index: ObstacleIndex,
    moving: bool,
    hazard: Vec<CellIndex>,
    /// The footprint's bounding box grown by a cell: every cell its
    /// evaluation looks at (a static footprint's).
    reach: CellRect,
    /// The swept and marked cells of the last evaluation, while nothing
    /// they rest on has changed (a static footprint's).
    cached: Option<(usize, usize)>,
    echoes: u64,
    /// The evaluations, grouped by how many hazard cells were swept.
    by_swept: std::collections::BTreeMap<u32, SweptGroup>,
    /// The first evaluation (by its number) at which its front face was
    /// in plain view.
    face_detection: Option<(u64, Sample)>,
    /// Whether it is a drop-off: its front face in plain view is enough,
    /// however little of the rest is marked.
    drop_off: bool,
    /// The boundary of its hazard footprint, where its front face is.
    boundary: Vec<BoundaryCell>,
    /// Whether its detection held until the robot passed it.
    hold: Hold,
}

/// Whether a static obstacle's detection held until the robot passed it:
/// once detected, the lethal cells of its footprint must not fall to
/// fewer than half the most it has shown since (so that a mapper that
/// forgets, or clears what it saw, is caught, and a footprint whose share
/// falls only because more of it was swept is not) until the robot has
/// passed it, for a planner acts on the map as it is, not as it once was.
/// A footprint that reaches outside the map's window is not judged (the
/// window forgets what lies far behind by design).
#[derive(Copy, Clone, Debug, Default, PartialEq)]
struct Hold {
    /// Detected, and not lost since.
    held: bool,
    /// The most cells marked since it was detected.
    peak_marked: usize,
    /// The robot has passed it: all its footprint lies behind the robot.
    passed: bool,
    /// The last time a detection was lost before the robot passed.
    lost_s: Option<f64>,
}

impl Hold {
    /// Takes in an evaluation at `t_s`: whether the robot has passed the
    /// obstacle and whether its footprint lies in the map's window;
    /// `marked` cells of the footprint; whether that counts as a detection.
    fn update(
        &mut self,
        t_s: f64,
        (passed, in_window): (bool, bool),
        marked: usize,
        detects: bool,
    ) {
        self.passed |= passed;
        if self.passed || !in_window {
            return;
        }
        if detects && !self.held {
            (self.held, self.peak_marked) = (true, marked);
        }
        if !self.held {
            return;
        }
        self.peak_marked = self.peak_marked.max(marked);
        if (marked as f64) < LOST_SHARE * self.peak_marked as f64 {
            self.held = false;
            self.lost_s = Some(t_s);
        }
    }
}

/// The share of a detected footprint's most lethal cells it may lose
/// before its detection counts as lost: half.
const LOST_SHARE: f64 = 0.5;

/// Whether all of `reach` (a footprint's cells, grown by one) lies behind
/// a robot at `robot`: past its centre along its heading.
fn passed_by(robot: &Pose2, reach: CellRect, res: f64) -> bool {
    let (lo, hi) = (reach.min, reach.max_exclusive());
    let (c, s) = (robot.yaw.cos(), robot.yaw.sin());
    [(lo.x, lo.y), (lo.x, hi.y), (hi.x, lo.y), (hi.x, hi.y)]
        .iter()
        .all(|&(x, y)| (x as f64 * res - robot.x) * c + (y as f64 * res - robot.y) * s < 0.0)
}

impl Track {
    /// Takes in evaluation number `n`.
    fn record(&mut self, n: u64, sample: Sample) {
        let group = self.by_swept.entry(sample.swept).or_insert(SweptGroup {
            first_detection: None,
            most_marked: 0,
        });
        group.most_marked = group.most_marked.max(sample.marked);
        if group.first_detection.is_none() && sample.share_marked {
            group.first_detection = Some((n, sample));
        }
        if self.face_detection.is_none() && sample.face_in_view {
            self.face_detection = Some((n, sample));
        }
    }

    /// The first sample that detects the obstacle: enough of the swept
    /// footprint lethal, over at least `min_swept_share` of all the footprint
    /// the run ever swept (so that a few lucky cells seen first do not count
    /// for the whole), or its front face in plain view; and the best share
    /// of the swept footprint marked at those that count.
    fn detection(&self, config: &JudgeConfig) -> (Option<Sample>, f64) {
        let max_swept = self.by_swept.keys().next_back().copied().unwrap_or(0);
        let needed = (config.min_swept_share * f64::from(max_swept))
            .ceil()
            .max(1.0) as u32;
        let eligible = || self.by_swept.range(needed..);
        let first = eligible()
            .filter_map(|(_, g)| g.first_detection)
            .chain(self.face_detection)
            .min_by_key(|&(n, _)| n)
            .map(|(_, sample)| sample);
        let share = |swept: u32, marked: u32| f64::from(marked) / f64::from(swept.max(1));
        let best = eligible()
            .map(|(&swept, g)| share(swept, g.most_marked))
            .chain(self.face_detection.map(|(_, s)| share(s.swept, s.marked)))
            .fold(0.0, f64::max);
        (first, best)
    }
}

/// Follows a run scan by scan and compares the map with the truth.
#[derive(Clone, Debug)]
pub struct Judge {
    config: JudgeConfig,
    tracks: Vec<Track>,
    /// For each obstacle index, its track (if it has a hazard footprint).
    track_of: Vec<Option<usize>>,
    /// Static hazard cells grown by one cell: lethal cells here are not false positives.
    static_near_hazard: CellSet,
    swept: CellSet,
    observed: CellSet,
    false_positive: CellSet,
    /// Of the false positives, those the map held as drop-offs when they
    /// were first found: missing floor where there is floor.
    phantom_drop_offs: CellSet,
    false_positive_sample: Vec<CellIndex>,
    /// Where moving obstacles were at recent evaluations.
    recent_moving: std::collections::VecDeque<(f64, Vec<CellIndex>)>,
    /// Every cell (grown by one) a moving obstacle ever covered.
    ever_moving: CellSet,
    /// The cells (grown by one) moving obstacles covered within the grace
    /// period at the last evaluation.
    moving_before: ListedCells,
    /// The same, being gathered at this evaluation.
    moving_now: ListedCells,
    /// Lethal cells where a moving obstacle had been but no longer was.
    ghosts: CellSet,
    /// The cells the robot's footprint covers along its path (empty when
    /// the judge was given none: [`Judge::with_path`]).
    corridor: CellSet,
    /// Of the ghosts, those found in the corridor ahead of the robot.
    ghosts_in_path: CellSet,
    /// The robot's path (none unless the judge was given it).
    path: PathTrack,
    /// Evaluations so far.
    evaluations: u64,
    /// The earliest beam observed since the last evaluation: every cell
    /// the map changed since then was reached at that time or later.
    earliest_beam_since_evaluation_s: Option<f64>,
    /// Room for an evaluation's look-ups, kept between evaluations.
    scratch: Scratch,
    /// For each block of cells ([`block_of`]), the static tracks whose
    /// footprint's reach overlaps it.
    owners: CellLists,
    /// The map's window at the last evaluation.
    last_window: Option<CellRect>,
}

/// What [`swept_and_marked`] works in.
#[derive(Clone, Debug, Default)]
struct Scratch {
    swept: Vec<CellIndex>,
    lethal: Vec<bool>,
    /// The known cells the map changed since the last evaluation.
    changed: Vec<(CellIndex, bool, f64)>,
}

impl Judge {
    /// A judge for `world` at the world's current time; obstacles with no
    /// hazard footprint for this robot (entirely above it, or below its step)
    /// are left out.
    pub fn new(world: &World, config: JudgeConfig) -> Judge {
        let res = config.resolution_m;
        let floor = world.bounds_xy();
        let margin = 2.0;
        let (lo, hi) = (
            [floor.0[0] - margin, floor.0[1] - margin],
            [floor.1[0] + margin, floor.1[1] + margin],
        );
        let mut static_near_hazard = CellSet::covering(lo, hi, res);
        mark_beyond_the_floor(&mut static_near_hazard, floor, (lo, hi), res);
        let mut tracks = Vec::new();
        let mut track_of = vec![None; world.obstacles().len()];
        let mut owners = Vec::new();
        for (i, obstacle) in world.obstacles().iter().enumerate() {
            let index = i as ObstacleIndex;
            let hazard = hazard_cells(world, index, &config);
            if hazard.is_empty() {
                continue;
            }
            let moving = obstacle.walk.is_some();
            if !moving {
                for &c in &hazard {
                    insert_grown(&mut static_near_hazard, c);
                }
            }
            track_of[i] = Some(tracks.len());
            if !moving {
                let reach = reach_of(&hazard);
                let (lo, hi) = (block_of(reach.min), block_of(reach.max_exclusive()));
                for x in lo.x..=hi.x {
                    for y in lo.y..=hi.y {
                        owners.push((CellIndex::new(x, y), tracks.len() as u32));
                    }
                }
            }
            tracks.push(Track {
                index,
                moving,
                reach: reach_of(&hazard),
                boundary: front_face::boundary_of(&hazard),
                hazard,
                cached: None,
                echoes: 0,
                by_swept: std::collections::BTreeMap::new(),
                face_detection: None,
                drop_off: obstacle.kind == Kind::DropOff,
                hold: Hold::default(),
            });
        }
        Judge {
            config,
            tracks,
            track_of,
            static_near_hazard,
            swept: CellSet::covering(lo, hi, res),
            observed: CellSet::covering(lo, hi, res),
            false_positive: CellSet::covering(lo, hi, res),
            phantom_drop_offs: CellSet::covering(lo, hi, res),
            false_positive_sample: Vec::new(),
            recent_moving: std::collections::VecDeque::new(),
            ever_moving: CellSet::covering(lo, hi, res),
            moving_before: ListedCells::covering(lo, hi, res),
            moving_now: ListedCells::covering(lo, hi, res),
            ghosts: CellSet::covering(lo, hi, res),
            corridor: CellSet::covering(lo, hi, res),
            ghosts_in_path: CellSet::covering(lo, hi, res),
            path: PathTrack::default(),
            evaluations: 0,
            earliest_beam_since_evaluation_s: None,
            scratch: Scratch::default(),
            owners: CellLists::new(
                block_of(CellIndex::containing(lo[0], lo[1], res)),
                block_of(CellIndex::containing(hi[0], hi[1], res)),
                &owners,
            ),
            last_window: None,
        }
    }

    /// The judge, told the robot's path (`waypoints`): its corridor is
    /// every cell within half the robot's width (and a cell more) of it,
    /// and ghosts found there ahead of the robot count apart
    /// ([`Judge::ghost_cells_in_path`]): a planner stops for them; and
    /// warning distances are measured along it too
    /// ([`ObstacleVerdict::path_warning_distance_m`]).
    pub fn with_path(mut self, waypoints: &[[f64; 2]]) -> Judge {
        self.path = PathTrack::new(waypoints);
        let res = self.config.resolution_m;
        let half = 0.5 * self.config.robot.width_m + res;
        for leg in waypoints.windows(2) {
            let (a, b) = (leg[0], leg[1]);
            let length = (b[0] - a[0]).hypot(b[1] - a[1]);
            let (nx, ny) = if length > 0.0 {
                ((a[1] - b[1]) / length, (b[0] - a[0]) / length)
            } else {
                (0.0, 1.0)
            };
            let steps = (2.0 * half / (0.5 * res)).ceil() as i64;
            for k in 0..=steps {
                let off = -half + 2.0 * half * k as f64 / steps as f64;
                let (dx, dy) = (nx * off, ny * off);
                self.corridor.insert_segment(
                    [a[0] + dx, a[1] + dy],
                    [b[0] + dx, b[1] + dy],
                    res,
                    |_| {},
                );
            }
        }
        self
    }

    /// Takes in one scan: which obstacles returned echoes, and which cells
    /// the beams swept. `sensor_at(t)` gives the sensor's true pose in the
    /// world at a beam's time.
    pub fn observe(
        &mut self,
        scan: &Scan,
        sensor_at: impl Fn(f64) -> Isometry3<f64>,
        max_range_m: f64,
    ) {
        let earliest = scan
            .beams
            .iter()
            .map(|b| b.t_s)
            .filter(|t| t.is_finite())
            .fold(f64::INFINITY, f64::min);
        if earliest.is_finite() {
            let since = self
                .earliest_beam_since_evaluation_s
                .get_or_insert(earliest);
            *since = since.min(earliest);
        }
        for (beam, truth) in scan.beams.iter().zip(scan.truth.iter()) {
            let range = match beam.reading {
                Reading::Range(r) if r.is_finite() => r,
                Reading::NoEcho => truth.range_m.unwrap_or(max_range_m).min(max_range_m),
                _ => continue,
            };
            if let (Reading::Range(_), HitTruth::Obstacle(o)) = (beam.reading, truth.hit) {
                self.record_echo(o);
            }
            let sensor = sensor_at(beam.t_s);
            let origin = sensor * Point3::origin();
            let end = sensor * Point3::from(beam_direction_sensor(beam.angle_rad) * range);
            self.sweep([origin.x, origin.y], [end.x, end.y]);
        }
    }

    /// Counts one echo returned from obstacle `o`.
    pub fn record_echo(&mut self, o: ObstacleIndex) {
        if let Some(&Some(t)) = self.track_of.get(o as usize) {
            self.tracks[t].echoes += 1;
        }
    }

    /// Marks the cells under a beam's trace in plan as swept.
    pub fn sweep(&mut self, from: [f64; 2], to: [f64; 2]) {
        let (tracks, owners) = (&mut self.tracks, &self.owners);
        self.swept
            .insert_segment(from, to, self.config.resolution_m, |c| {
                forget(tracks, owners, c);
            });
    }

    /// Compares the map with the truth at time `t_s`, the robot truly at
    /// `robot`; `world` must be at the same time (people where they are).
    ///
    /// The map is taken to hold exactly the scans given to [`Judge::observe`]
    /// (as the runner feeds both): only the cells a beam reached since the
    /// earliest beam observed after the last evaluation can have changed,
    /// and a cell that did not change can newly count against the map only
    /// when a moving obstacle's grace period over it ended; so the judge
    /// looks at those alone. With no scan observed since the last
    /// evaluation it looks at every cell.
    ///
    /// A static footprint is evaluated again only when something it rests
    /// on changed since: a cell of it newly swept, a cell around it that
    /// the map changed, or the map's window moving across it; otherwise
    /// its last evaluation's counts stand.
    pub fn evaluate(&mut self, grid: &dyn MapView, world: &World, robot: &Pose2, t_s: f64) {
        let config = self.config;
        self.take_changes(grid);
        let window = grid.window();
        let mut moving_near = Vec::new();
        for track in &mut self.tracks {
            if track.moving {
                track.hazard = hazard_cells(world, track.index, &config);
                track.boundary = front_face::boundary_of(&track.hazard);
                moving_near.extend(track.hazard.iter().copied());
            }
            let (swept, marked) = match track.cached {
                Some(counts) if !track.moving => counts,
                _ => {
                    let counts =
                        swept_and_marked(&track.hazard, &self.swept, grid, &mut self.scratch);
                    track.cached = (!track.moving).then_some(counts);
                    counts
                }
            };
            if swept == 0 {
                continue;
            }
            let share_marked = marked > 0 && marked as f64 >= config.detect_fraction * swept as f64;
            let most_swept = track.by_swept.keys().next_back().map_or(0, |&k| k as usize);
            let enough = swept as f64 >= config.min_swept_share * most_swept.max(swept) as f64;
            // The face is looked at only when it can change the outcome:
            // a first detection by it, or one that the share rule does
            // not make now.
            let face_in_view = (share_marked || track.drop_off)
                && (track.face_detection.is_none() || !(share_marked && enough))
                && front_face::in_plain_view(
                    &track.boundary,
                    robot,
                    &self.swept,
                    grid,
                    config.resolution_m,
                );
            if !track.moving {
                let passed = passed_by(robot, track.reach, config.resolution_m);
                let in_window = window.is_none_or(|w| w.contains_rect(track.reach));
                let detects = (share_marked && enough) || face_in_view;
                track.hold.update(t_s, (passed, in_window), marked, detects);
            }
            let sighted = share_marked || face_in_view;
            let distance_m = sighted.then(|| {
                distance_to_cells(robot, &config.robot, &track.hazard, config.resolution_m)
            });
            let path_warning_m = (sighted && track.moving)
                .then(|| {
                    let res = config.resolution_m;
                    (self.path).warning_distance(robot, &config.robot, &track.hazard, res)
                })
                .flatten();
            let sample = Sample {
                t_s,
                swept: u32::try_from(swept).unwrap_or(u32::MAX),
                marked: u32::try_from(marked).unwrap_or(u32::MAX),
                distance_m,
                share_marked,
                face_in_view,
                robot: *robot,
                path_warning_m,
            };
            track.record(self.evaluations, sample);
        }
        for &c in &moving_near {
            insert_grown(&mut self.ever_moving, c);
        }
        self.recent_moving.push_back((t_s, moving_near));
        while self
            .recent_moving
            .front()
            .is_some_and(|(t, _)| *t < t_s - config.grace_s)
        {
            self.recent_moving.pop_front();
        }
        self.count_cells(grid, robot, t_s);
        self.evaluations += 1;
    }

    /// Collects the known cells the map changed since the last evaluation
    /// (every known cell when no scan was observed since), and forgets
    /// the counts of the footprints they, or a move of the map's window,
    /// may have changed.
    fn take_changes(&mut self, grid: &dyn MapView) {
        let since = self
            .earliest_beam_since_evaluation_s
            .take()
            .unwrap_or(f64::NEG_INFINITY);
        let window = grid.window();
        let everything = window.is_none() || since == f64::NEG_INFINITY;
        if everything {
            for track in &mut self.tracks {
                track.cached = None;
            }
        } else if window != self.last_window {
            let (old, new) = (self.last_window, window);
            for track in &mut self.tracks {
                if window_move_reaches(old, new, track.reach) {
                    track.cached = None;
                }
            }
        }
        self.last_window = window;
        let changed = &mut self.scratch.changed;
        changed.clear();
        grid.for_each_known_seen_since(since, &mut |c, lethal, last_seen_s| {
            changed.push((c, lethal, last_seen_s));
        });
        if !everything {
            for &(c, _, _) in changed.iter() {
                if self.static_near_hazard.contains(c) {
                    forget(&mut self.tracks, &self.owners, c);
                }
            }
        }
    }

    fn count_cells(&mut self, grid: &dyn MapView, robot: &Pose2, t_s: f64) {
        let moving = &mut self.moving_now;
        moving.clear();
        for (_, cells) in &self.recent_moving {
            for &c in cells {
                around(c).for_each(|n| moving.insert(n));
            }
        }
        let mut cells = CellCounts {
            grid,
            fresh_since: t_s - self.config.grace_s,
            moving: &self.moving_now,
            near_hazard: &self.static_near_hazard,
            ever_moving: &self.ever_moving,
            observed: &mut self.observed,
            false_positive: &mut self.false_positive,
            phantom_drop_offs: &mut self.phantom_drop_offs,
            ghosts: &mut self.ghosts,
            path: (&self.corridor, robot, self.config.resolution_m),
            ghosts_in_path: &mut self.ghosts_in_path,
            sample: &mut self.false_positive_sample,
        };
        for &(c, lethal, last_seen_s) in &self.scratch.changed {
            cells.count(c, lethal, last_seen_s);
        }
        // Where a person's grace period ended, an unchanged lethal cell
        // now counts (as a ghost: every such cell is in `ever_moving`).
        for &c in self.moving_before.cells() {
            if cells.moving.contains(c) {
                continue;
            }
            if let Some((lethal, last_seen_s)) = grid.cell_state(c) {
                cells.count(c, lethal, last_seen_s);
            }
        }
        std::mem::swap(&mut self.moving_before, &mut self.moving_now);
    }

    /// What it judges with.
    pub fn config(&self) -> &JudgeConfig {
        &self.config
    }

    /// Each obstacle with a hazard footprint, whether it moves, and its
    /// footprint's cells: for a moving one, where it was at the last
    /// evaluation.
    pub fn hazards(&self) -> impl Iterator<Item = (ObstacleIndex, bool, &[CellIndex])> {
        self.tracks
            .iter()
            .map(|t| (t.index, t.moving, t.hazard.as_slice()))
    }

    /// The verdicts so far.
    pub fn verdicts(&self, world: &World) -> Vec<ObstacleVerdict> {
        self.tracks
            .iter()
            .map(|t| {
                let obstacle = &world.obstacles()[t.index as usize];
                let (first, best) = t.detection(&self.config);
                let status = match (first, t.echoes) {
                    (Some(_), _) => Status::Detected,
                    (None, 0) => Status::Unobservable,
                    (None, _) => Status::Missed,
                };
                let swept = t.hazard.iter().filter(|&&c| self.swept.contains(c)).count();
                ObstacleVerdict {
                    index: t.index,
                    id: obstacle.id.clone(),
                    kind: obstacle.kind,
                    status,
                    first_detected_s: first.map(|d| d.t_s),
                    warning_distance_m: first.and_then(|d| d.distance_m),
                    path_warning_distance_m: first.and_then(|d| self.path_warning(t, &d)),
                    hazard_cells: t.hazard.len(),
                    swept_cells: swept,
                    best_lethal_fraction: best,
                    echoes: t.echoes,
                    lost_s: t
                        .hold
                        .lost_s
                        .filter(|&lost| first.is_some_and(|d| lost >= d.t_s)),
                }
            })
            .collect()
    }

    /// The warning distance along the path of `track` at `detection`: the
    /// one worked out then for a moving obstacle, from the robot's pose
    /// then for a static one.
    fn path_warning(&self, track: &Track, detection: &Sample) -> Option<f64> {
        if track.moving {
            return detection.path_warning_m;
        }
        let (spec, res) = (&self.config.robot, self.config.resolution_m);
        (self.path).warning_distance(&detection.robot, spec, &track.hazard, res)
    }

    /// Distinct cells the map ever held as known.
    pub fn observed_cells(&self) -> u64 {
        self.observed.len()
    }

    /// Distinct cells the map ever held as lethal away from every hazard.
    pub fn false_positive_cells(&self) -> u64 {
        self.false_positive.len()
    }

    /// Of the false-positive cells, those the map held as drop-offs when
    /// they were first found: floor the mapper took for missing (a grazed
    /// floor that returned no echo, a mirror's image below the floor).
    pub fn phantom_drop_off_cells(&self) -> u64 {
        self.phantom_drop_offs.len()
    }

    /// Distinct cells the map held as lethal where a moving obstacle had
    /// been more than the grace period before (a person's ghost).
    pub fn ghost_cells(&self) -> u64 {
        self.ghosts.len()
    }

    /// Of the ghost cells, those found in the robot's corridor ahead of it
    /// (none unless the judge was given the path, [`Judge::with_path`]).
    pub fn ghost_cells_in_path(&self) -> u64 {
        self.ghosts_in_path.len()
    }

    /// Whether cell `c` has been counted a ghost: lethal where a moving
    /// obstacle had been, more than the grace period before.
    pub fn is_ghost(&self, c: CellIndex) -> bool {
        self.ghosts.contains(c)
    }

    /// The first false-positive cells found (at most 20), as world (x, y) of their centres.
    pub fn false_positive_sample(&self) -> Vec<[f64; 2]> {
        let res = self.config.resolution_m;
        self.false_positive_sample
            .iter()
            .map(|&c| {
                let (x, y) = c.centre(res);
                [x, y]
            })
            .collect()
    }
}

/// What one evaluation counts the map's known cells into.
struct CellCounts<'a> {
    grid: &'a dyn MapView,
    fresh_since: f64,
    moving: &'a ListedCells,
    near_hazard: &'a CellSet,
    ever_moving: &'a CellSet,
    observed: &'a mut CellSet,
    false_positive: &'a mut CellSet,
    phantom_drop_offs: &'a mut CellSet,
    ghosts: &'a mut CellSet,
    /// The robot's corridor, where it is, and the cell size.
    path: (&'a CellSet, &'a Pose2, f64),
    ghosts_in_path: &'a mut CellSet,
    sample: &'a mut Vec<CellIndex>,
}

impl CellCounts<'_> {
    /// Counts known cell `c`: observed, and a false positive or a ghost
    /// when it is lethal, a beam reached it within the grace period, and
    /// neither a static hazard nor a recent moving one explains it.
    fn count(&mut self, c: CellIndex, lethal: bool, last_seen_s: f64) {
        self.observed.insert(c);
        let unexplained = lethal
            && last_seen_s >= self.fresh_since
            && !self.near_hazard.contains(c)
            && !self.moving.contains(c);
        if !unexplained {
            return;
        }
        if self.ever_moving.contains(c) {
            self.ghosts.insert(c);
            let (corridor, robot, res) = self.path;
            let (x, y) = c.centre(res);
            let ahead = (x - robot.x) * robot.yaw.cos() + (y - robot.y) * robot.yaw.sin() > 0.0;
            if ahead && corridor.contains(c) {
                self.ghosts_in_path.insert(c);
            }
        } else if self.false_positive.insert(c) {
            if self.grid.is_drop_off(c) {
                self.phantom_drop_offs.insert(c);
            }
            if self.sample.len() < FALSE_POSITIVE_SAMPLE {
                self.sample.push(c);
            }
        }
    }
}

/// The cells of an obstacle's hazard footprint for this robot, at the
/// world's current time: where it occupies height between the robot's
/// step and its top; for a drop-off, its hole (none when the robot's
/// wheels roll across it); for a floor patch, its steps, side drops and
/// too steep slopes ([`terrain`]).
pub fn hazard_cells(world: &World, index: ObstacleIndex, config: &JudgeConfig) -> Vec<CellIndex> {
    let res = config.resolution_m;
    let obstacle = &world.obstacles()[index as usize];
    if obstacle.kind == Kind::Floor {
        return terrain::patch_hazard_cells(world, index, &config.robot, res);
    }
    if obstacle
        .hole
        .as_ref()
        .is_some_and(|h| terrain::gap_is_crossable(h, &config.robot))
    {
        return Vec::new();
    }
    let (z_lo, z_hi) = if obstacle.kind == Kind::DropOff {
        (-1e3, -config.robot.step_height_m)
    } else {
        (config.robot.step_height_m, config.robot.height_m)
    };
    let (lo, hi) = world.footprint_aabb(index);
    let c0 = CellIndex::containing(lo[0], lo[1], res);
    let c1 = CellIndex::containing(hi[0], hi[1], res);
    let mut cells = Vec::new();
    for x in c0.x..=c1.x {
        for y in c0.y..=c1.y {
            let min = [x as f64 * res, y as f64 * res];
            let max = [min[0] + res, min[1] + res];
            if world.occupies(index, min, max, z_lo, z_hi) {
                cells.push(CellIndex::new(x, y));
            }
        }
    }
    cells
}

/// The 3 × 3 cells around `c`, `c` among them (x outer, y inner).
fn around(c: CellIndex) -> impl Iterator<Item = CellIndex> {
    (-1..=1).flat_map(move |dx| (-1..=1).map(move |dy| CellIndex::new(c.x + dx, c.y + dy)))
}

/// Forgets the counts of the static footprints whose evaluation may look
/// at `c` (those whose reach holds it).
fn forget(tracks: &mut [Track], owners: &CellLists, c: CellIndex) {
    for &t in owners.get(block_of(c)) {
        let track = &mut tracks[t as usize];
        if track.reach.contains(c) {
            track.cached = None;
        }
    }
}

/// The block of 16 × 16 cells `c` lies in, as a cell of blocks.
fn block_of(c: CellIndex) -> CellIndex {
    CellIndex::new(c.x >> 4, c.y >> 4)
}

/// The bounding box of `cells` grown by a cell.
fn reach_of(cells: &[CellIndex]) -> CellRect {
    let Some(first) = cells.first() else {
        return CellRect {
            min: CellIndex::default(),
            width: 0,
            height: 0,
        };
    };
    let (mut lo, mut hi) = (*first, *first);
    for c in cells {
        (lo.x, lo.y) = (lo.x.min(c.x), lo.y.min(c.y));
        (hi.x, hi.y) = (hi.x.max(c.x), hi.y.max(c.y));
    }
    CellRect {
        min: CellIndex::new(lo.x - 1, lo.y - 1),
        width: (hi.x - lo.x + 3) as usize,
        height: (hi.y - lo.y + 3) as usize,
    }
}

/// Whether the map's window moving from `old` to `new` can have changed
/// a cell of `reach`: unless it lies inside both windows, or outside both.
fn window_move_reaches(old: Option<CellRect>, new: Option<CellRect>, reach: CellRect) -> bool {
    let (Some(old), Some(new)) = (old, new) else {
        return true;
    };
    let inside = |w: CellRect| w.contains_rect(reach);
    let apart = |w: CellRect| !w.overlaps(reach);
    !((inside(old) && inside(new)) || (apart(old) && apart(new)))
}

/// The floor's own edge is a drop-off: every cell whose centre lies
/// beyond the floor's bounds (within the judged area `area`), grown by the
/// one-cell tolerance, is a hazard, so a map that marks the missing floor
/// there lethal is right.
fn mark_beyond_the_floor(
    set: &mut CellSet,
    floor: ([f64; 2], [f64; 2]),
    area: ([f64; 2], [f64; 2]),
    res: f64,
) {
    let (lo, hi) = (
        CellIndex::containing(area.0[0], area.0[1], res),
        CellIndex::containing(area.1[0], area.1[1], res),
    );
    let inside = |v: f64, axis: usize| (floor.0[axis]..=floor.1[axis]).contains(&v);
    // The rows whose centres lie on the floor (a run, the floor being a
    // rectangle): a column on the floor is beyond it only below and above
    // them, so only the ring round the floor is walked.
    let on_floor = |y: &i64| inside(CellIndex::new(lo.x, *y).centre(res).1, 1);
    let first = (lo.y..=hi.y).find(on_floor);
    let last = (lo.y..=hi.y).rev().find(on_floor);
    for x in lo.x..=hi.x {
        let column_on_floor = inside(CellIndex::new(x, lo.y).centre(res).0, 0);
        // Below and above the floor's rows in a column on it; every row
        // in a column beyond it.
        let (below_end, above_start) = match (first, last) {
            (Some(a), Some(b)) if column_on_floor => (a, b + 1),
            _ => (hi.y + 1, hi.y + 1),
        };
        for y in (lo.y..below_end).chain(above_start..=hi.y) {
            insert_grown(set, CellIndex::new(x, y));
        }
    }
}

fn insert_grown(set: &mut CellSet, c: CellIndex) {
    for n in around(c) {
        set.insert(n);
    }
}

fn lethal_near(grid: &dyn MapView, c: CellIndex) -> bool {
    around(c).any(|n| grid.is_lethal(n))
}

/// How many of `hazard`'s cells are swept, and how many of those have a
/// lethal cell among the 3 × 3 around them ([`lethal_near`]). Where the
/// swept cells are many for their bounding box, the map is asked once per
/// cell of the box (grown by one) instead of nine times per swept cell.
fn swept_and_marked(
    hazard: &[CellIndex],
    swept: &CellSet,
    grid: &dyn MapView,
    scratch: &mut Scratch,
) -> (usize, usize) {
    scratch.swept.clear();
    scratch
        .swept
        .extend(hazard.iter().copied().filter(|&c| swept.contains(c)));
    let cells = &scratch.swept;
    if cells.is_empty() {
        return (0, 0);
    }
    let reach = reach_of(cells);
    let (min, width) = (reach.min, reach.width);
    if width * reach.height >= 9 * cells.len() {
        let marked = cells.iter().filter(|&&c| lethal_near(grid, c)).count();
        return (cells.len(), marked);
    }
    grid.lethal_in(reach, &mut scratch.lethal);
    let lethal = &scratch.lethal;
    let at = |x: i64, y: i64| lethal[(y - min.y) as usize * width + (x - min.x) as usize];
    let marked = cells
        .iter()
        .filter(|c| around(**c).any(|n| at(n.x, n.y)))
        .count();
    (cells.len(), marked)
}

/// The distance from the robot's footprint to the nearest of `cells`.
///
/// A cell is measured only when it may be nearer than the nearest so far:
/// `hypot(dx, dy)` is never below `max(dx, dy)` (the square root rounds
/// to a neighbour of a value at least that large, and the larger is
/// representable), so a cell whose larger offset is already no nearer
/// cannot change the result.
pub fn distance_to_cells(robot: &Pose2, spec: &RobotSpec, cells: &[CellIndex], res: f64) -> f64 {
    let inverse = robot.inverse();
    let mut nearest = f64::INFINITY;
    for &c in cells {
        let (x, y) = c.centre(res);
        let (px, py) = inverse.transform_point(x, y);
        let dx = ((px - spec.footprint_offset_m).abs() - spec.length_m / 2.0).max(0.0);
        let dy = (py.abs() - spec.width_m / 2.0).max(0.0);
        if (dx.max(dy) - res / 2.0).max(0.0) >= nearest {
            continue;
        }
        nearest = nearest.min((dx.hypot(dy) - res / 2.0).max(0.0));
    }
    nearest
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> JudgeConfig {
        JudgeConfig {
            resolution_m: 0.05,
            robot: RobotSpec {
                length_m: 0.6,
                width_m: 0.5,
                footprint_offset_m: 0.0,
                height_m: 1.2,
                step_height_m: 0.02,
                reaction_time_s: 0.5,
                braking_mps2: 1.0,
                accel_mps2: 0.5,
                ..RobotSpec::default()
            },
            detect_fraction: 0.5,
            min_swept_share: 0.5,
            grace_s: 1.0,
        }
    }

    /// The rule over every sample kept, as the judge's documentation
    /// states it.
    fn detection_over_all(samples: &[Sample], config: &JudgeConfig) -> (Option<Sample>, f64) {
        let max_swept = samples.iter().map(|s| s.swept).max().unwrap_or(0);
        let needed = (config.min_swept_share * f64::from(max_swept))
            .ceil()
            .max(1.0) as u32;
        let counts = |s: &&Sample| (s.swept >= needed && s.share_marked) || s.face_in_view;
        let first = samples.iter().find(counts).copied();
        // The best share over the evaluations with enough swept, and the
        // first with the face in view.
        let first_face = samples.iter().find(|s| s.face_in_view);
        let best = samples
            .iter()
            .filter(|s| s.swept >= needed)
            .chain(first_face)
            .map(|s| f64::from(s.marked) / f64::from(s.swept.max(1)))
            .fold(0.0, f64::max);
        (first, best)
    }

    /// A small linear congruential generator: uniform in [0, 1).
    fn uniform_draws(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn grouped_evaluations_detect_as_every_evaluation_would() {
        let config = config();
        let mut uniform = uniform_draws(7);
        for trial in 0..200 {
            let mut track = Track {
                index: 0,
                moving: trial % 2 == 0,
                hazard: Vec::new(),
                reach: reach_of(&[]),
                cached: None,
                echoes: 0,
                by_swept: std::collections::BTreeMap::new(),
                face_detection: None,
                drop_off: trial % 3 == 0,
                boundary: Vec::new(),
                hold: Hold::default(),
            };
            let mut samples = Vec::new();
            let mut swept = 1u32;
            for n in 0..300u64 {
                // Static footprints only gain swept cells; a person's come and go.
                swept = if track.moving {
                    1 + (uniform() * 40.0) as u32
                } else {
                    swept + u32::from(uniform() < 0.1)
                };
                let marked = (uniform() * f64::from(swept + 1)) as u32;
                let detects = f64::from(marked) >= config.detect_fraction * f64::from(swept);
                // Now and then the front face is in plain view (a drop-off's
                // even when too little of the rest is marked).
                let face_in_view = (detects || track.drop_off) && uniform() < 0.02;
                let sample = Sample {
                    t_s: n as f64 * 0.2,
                    swept,
                    marked,
                    distance_m: (detects || face_in_view).then(|| uniform() * 5.0),
                    share_marked: detects,
                    face_in_view,
                    robot: Pose2::default(),
                    path_warning_m: None,
                };
                samples.push(sample);
                track.record(n, sample);
            }
            assert_eq!(
                track.detection(&config),
                detection_over_all(&samples, &config),
                "trial {trial}"
            );
            // Bounded by the footprint (at most one group per number of
            // swept cells), not by the 300 evaluations.
            let most_swept = samples.iter().map(|s| s.swept).max().unwrap();
            assert!(track.by_swept.len() <= most_swept as usize);
            assert!(
                track.by_swept.len() < samples.len() / 4,
                "{} groups, {most_swept}",
                track.by_swept.len()
            );
        }
    }

    /// A map whose lethal cells are a given set.
    struct LethalCells(std::collections::HashSet<CellIndex>);

    impl MapView for LethalCells {
        fn is_lethal(&self, c: CellIndex) -> bool {
            self.0.contains(&c)
        }
        fn cell_state(&self, c: CellIndex) -> Option<(bool, f64)> {
            Some((self.is_lethal(c), 0.0))
        }
        fn for_each_known(&self, _: &mut dyn FnMut(CellIndex, bool, f64)) {}
    }

    #[test]
    fn swept_and_marked_counts_as_nine_look_ups_a_cell_would() {
        let c = CellIndex::new;
        let mut uniform = uniform_draws(11);
        let mut scratch = Scratch::default();
        for trial in 0..50 {
            // A wall-like footprint (dense: the bounding box is read once)
            // or a scattered one (sparse: nine look-ups a swept cell).
            let hazard: Vec<CellIndex> = if trial % 2 == 0 {
                (0..40).flat_map(|x| (0..3).map(move |y| c(x, y))).collect()
            } else {
                (0..12).map(|i| c(i * 7 % 40, i * 5 % 30)).collect()
            };
            let mut swept = CellSet::covering([-1.0, -1.0], [3.0, 3.0], 0.05);
            for &h in &hazard {
                if uniform() < 0.7 {
                    swept.insert(h);
                }
            }
            let lethal = (-1..42)
                .flat_map(|x| (-1..32).map(move |y| c(x, y)))
                .filter(|_| uniform() < 0.05)
                .collect();
            let map = LethalCells(lethal);
            let naive = hazard
                .iter()
                .filter(|&&h| swept.contains(h))
                .fold((0, 0), |(s, m), &h| {
                    (s + 1, m + usize::from(lethal_near(&map, h)))
                });
            assert_eq!(
                swept_and_marked(&hazard, &swept, &map, &mut scratch),
                naive,
                "trial {trial}"
            );
        }
    }

    #[test]
    fn the_nearest_cell_is_found_without_measuring_every_cell() {
        let spec = config().robot;
        let mut uniform = uniform_draws(5);
        for _ in 0..200 {
            let robot = Pose2::new(
                uniform() * 4.0 - 2.0,
                uniform() * 4.0 - 2.0,
                uniform() * 6.3,
            );
            let cells: Vec<CellIndex> = (0..60)
                .map(|_| {
                    let x = (uniform() * 160.0) as i64 - 80;
                    CellIndex::new(x, (uniform() * 160.0) as i64 - 80)
                })
                .collect();
            let every = cells
                .iter()
                .map(|&c| distance_to_cells(&robot, &spec, &[c], 0.05))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(distance_to_cells(&robot, &spec, &cells, 0.05), every);
        }
    }
}
