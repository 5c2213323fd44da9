//! The map's object types ([`map::types`]) against the world's truth:
//! which type each world cell truly holds, and the precision and recall
//! of the type layer over the cells the robot observed.
//!
//! # The truth
//!
//! A cell's true type comes from the obstacle standing in it, where its
//! hazard footprint for the robot lies ([`crate::judge::hazard_cells`]:
//! where it occupies height between the robot's step and its top, for a
//! drop-off its hole), by the obstacle's kind ([`truth_type`]):
//!
//! | kind | type |
//! |---|---|
//! | wall, door, doorknob, mesh, handrail | wall |
//! | glass_wall | glass |
//! | table, cart | table |
//! | water_fountain, sign | wall_overhang |
//! | iv_pole | pole |
//! | pillar | pole when its footprint is at most [`POLE_MAX_WIDTH_M`] across, else other |
//! | box, wastebasket, cuboid, cylinder, sphere, capsule | low_obstacle when its top is below [`LOW_HEIGHT_M`]; else pole when slender, else other |
//! | person | moving |
//! | drop_off | drop_off |
//! | floor (a patch: its steps and edges) | floor |
//! | ceiling, cable | other |
//!
//! A pole's cells that it occupies only below [`LOW_HEIGHT_M`] (an IV
//! pole's castored base, 0.6 m across) are low_obstacle: the pole is
//! the upright.
//!
//! A handrail is a wall: mounted 6 cm proud of a wall's face, the rail
//! and the face share the map's 5 cm cells, and the map reads them as
//! the wall (on the hospital ward, scored as wall overhangs, twice as
//! many of the rails' cells read as wall as read as overhangs); on
//! posts, it is a fence-like run.
//!
//! Where footprints overlap, the type first in [`PRIORITY`] holds the
//! cell (a fountain over the wall it hangs on, a knob over its door).
//! Everywhere else the truth is floor. A walking person's cells are
//! moving while the person stands in them. A cell a person left less than
//! the type layer's [`map::types::TypeModel::moving_memory_s`] ago is
//! moving where the layer predicts moving (what it predicts is a cell
//! whose lethal evidence came and went: a trail), and floor otherwise
//! (the trail of a person's whole footprint, most of which the scanner
//! never saw lethal).
//!
//! A cell the map places a cell off an obstacle's edge (the face of a
//! wall falls in the cell in front of it, a beam's range noise) would
//! count against both precision and recall of a thing one cell across.
//! So a floor cell beside (among the 8 neighbours of) a cell of the type
//! the layer predicts for it takes that type as its truth.
//!
//! # The score
//!
//! At each judge evaluation [`ClassScore::observe`] looks at the known
//! cells beams reached since the last (as [`map::types::TypeLayer::update`]
//! does) and keeps, per world cell, the type the layer predicted there
//! (its leading type; none below the threshold) and the truth at that
//! time: a cell's latest observation stands. Cells are held in a raster
//! over the world's floor (beyond it there is no floor to score
//! against), so memory is bounded by the
//! world's area and the counts come out in a fixed order. At the end,
//! per type: the cells predicted it, the cells truly it, the cells both,
//! precision (both over predicted) and recall (both over true), 0 when
//! their denominator is.

use std::collections::BTreeMap;

use map::types::{ObjectType, TYPE_COUNT, TypeLayer, TypeModel};
use map::{CellIndex, Grid};
use serde::{Deserialize, Serialize};
use world::{Kind, ObstacleIndex, World};

use crate::cells::ListedCells;
use crate::judge::Judge;
use crate::runner::round6;

/// A thing whose top lies below this is a low obstacle, metres (the type
/// layer's default [`map::types::TypeModel::low_height_m`]).
pub const LOW_HEIGHT_M: f64 = 0.5;

/// A pillar or a generic solid at most this wide is a pole, metres (the
/// type layer's default [`map::types::TypeModel::pole_max_width_m`]).
pub const POLE_MAX_WIDTH_M: f64 = 0.2;

/// The order in which types claim a cell that several obstacles' footprints
/// share: moving things over what they pass, then the small and specific
/// over the large.
pub const PRIORITY: [ObjectType; TYPE_COUNT] = [
    ObjectType::Moving,
    ObjectType::DropOff,
    ObjectType::Pole,
    ObjectType::WallOverhang,
    ObjectType::Table,
    ObjectType::LowObstacle,
    ObjectType::Other,
    ObjectType::Glass,
    ObjectType::Wall,
    ObjectType::Floor,
];

/// The true type of obstacle `o`'s cells (the table of the module doc);
/// `None` for an unknown index.
pub fn truth_type(world: &World, o: ObstacleIndex) -> Option<ObjectType> {
    let obstacle = world.obstacles().get(o as usize)?;
    let (lo, hi) = world.footprint_aabb(o);
    let slender = (hi[0] - lo[0]).max(hi[1] - lo[1]) <= POLE_MAX_WIDTH_M;
    let low = world.height_span(o).1 < LOW_HEIGHT_M;
    Some(match obstacle.kind {
        Kind::Wall | Kind::Door | Kind::Doorknob | Kind::Mesh | Kind::Handrail => ObjectType::Wall,
        Kind::GlassWall => ObjectType::Glass,
        Kind::Table | Kind::Cart => ObjectType::Table,
        Kind::WaterFountain | Kind::Sign => ObjectType::WallOverhang,
        Kind::IvPole => ObjectType::Pole,
        Kind::Pillar if slender => ObjectType::Pole,
        Kind::Box
        | Kind::Wastebasket
        | Kind::Cuboid
        | Kind::Cylinder
        | Kind::Sphere
        | Kind::Capsule
            if low =>
        {
            ObjectType::LowObstacle
        }
        Kind::Pillar
        | Kind::Box
        | Kind::Wastebasket
        | Kind::Cuboid
        | Kind::Cylinder
        | Kind::Sphere
        | Kind::Capsule
            if slender =>
        {
            ObjectType::Pole
        }
        Kind::Person => ObjectType::Moving,
        Kind::DropOff => ObjectType::DropOff,
        Kind::Floor => ObjectType::Floor,
        Kind::Pillar
        | Kind::Box
        | Kind::Wastebasket
        | Kind::Cuboid
        | Kind::Cylinder
        | Kind::Sphere
        | Kind::Capsule
        | Kind::Ceiling
        | Kind::Cable => ObjectType::Other,
    })
}

/// Whether obstacle `o` occupies cell `c` (of side `res`) between
/// [`LOW_HEIGHT_M`] and the robot's height: a pole's own cells, not its
/// low base's (nor those of a hook bar above the robot).
fn reaches_up(world: &World, o: ObstacleIndex, c: CellIndex, (res, top_m): (f64, f64)) -> bool {
    let min = [c.x as f64 * res, c.y as f64 * res];
    let max = [min[0] + res, min[1] + res];
    world.occupies(o, min, max, LOW_HEIGHT_M, top_m)
}

/// Where `t` stands in [`PRIORITY`] (0 first).
fn rank(t: ObjectType) -> usize {
    PRIORITY.iter().position(|&p| p == t).unwrap_or(TYPE_COUNT)
}

/// `a` or `b`, whichever claims a cell first.
fn claim(a: ObjectType, b: ObjectType) -> ObjectType {
    if rank(b) < rank(a) { b } else { a }
}

/// A cell of the raster nothing was recorded in.
const NONE: u8 = u8::MAX;

/// One type's counts and scores.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TypeScore {
    /// The type ([`ObjectType::name`]).
    #[serde(rename = "type")]
    pub object_type: String,
    /// Observed cells the layer predicted it in.
    pub predicted: u64,
    /// Observed cells truly of it.
    #[serde(rename = "true")]
    pub truly: u64,
    /// Observed cells both.
    pub true_positive: u64,
    /// `true_positive / predicted` (0 when nothing was predicted).
    pub precision: f64,
    /// `true_positive / true` (0 when no cell was truly of it).
    pub recall: f64,
}

impl TypeScore {
    /// The scores of `t` from its counts, rounded to a millionth.
    pub fn from_counts(t: ObjectType, predicted: u64, truly: u64, true_positive: u64) -> TypeScore {
        let ratio = |n: u64, d: u64| {
            if d > 0 {
                round6(n as f64 / d as f64)
            } else {
                0.0
            }
        };
        TypeScore {
            object_type: t.name().to_string(),
            predicted,
            truly,
            true_positive,
            precision: ratio(true_positive, predicted),
            recall: ratio(true_positive, truly),
        }
    }
}

/// The type layer's score over a run: per type, in the order of
/// [`ObjectType::ALL`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ClassesReport {
    /// Observed cells scored (the known cells beams reached on the
    /// world's floor).
    pub cells: u64,
    /// Cells the layer predicted no type for (none reached the threshold).
    pub unpredicted: u64,
    /// Per type.
    pub types: Vec<TypeScore>,
}

impl ClassesReport {
    /// The score of type `t`, when the report has it.
    pub fn get(&self, t: ObjectType) -> Option<&TypeScore> {
        self.types.iter().find(|s| s.object_type == t.name())
    }
}

/// Counts the layer's predictions against the truth, cell by cell.
#[derive(Clone, Debug)]
pub struct ClassScore {
    res: f64,
    min: CellIndex,
    width: usize,
    height: usize,
    /// Per raster cell: the static truth's type index.
    truth: Vec<u8>,
    /// Per raster cell: the latest prediction's and truth's type indices
    /// ([`NONE`]: no prediction; both [`NONE`]: never observed).
    latest: Vec<[u8; 2]>,
    /// Where walking people stood at recent evaluations.
    recent: std::collections::VecDeque<(f64, Vec<CellIndex>)>,
    /// The union of `recent`, at the last evaluation: the trails.
    trail: ListedCells,
    /// Where walking people stand at the last evaluation.
    moving: ListedCells,
    memory_s: f64,
}

impl ClassScore {
    /// A score for `world`, its truth the static footprints `judge` holds;
    /// a walking person's cells stay moving for `memory_s` after it left.
    pub fn new(world: &World, judge: &Judge, memory_s: f64) -> ClassScore {
        let config = judge.config();
        let res = config.resolution_m;
        let (lo, hi) = world.bounds_xy();
        let min = CellIndex::containing(lo[0], lo[1], res);
        let max = CellIndex::containing(hi[0], hi[1], res);
        let side = |a: i64, b: i64| usize::try_from(b - a + 1).unwrap_or(0).min(1 << 15);
        let (width, height) = (side(min.x, max.x), side(min.y, max.y));
        let floor = ObjectType::Floor.index() as u8;
        let mut score = ClassScore {
            res,
            min,
            width,
            height,
            truth: vec![floor; width * height],
            latest: vec![[NONE; 2]; width * height],
            recent: std::collections::VecDeque::new(),
            trail: ListedCells::covering(lo, hi, res),
            moving: ListedCells::covering(lo, hi, res),
            memory_s,
        };
        for (o, moving, cells) in judge.hazards() {
            let Some(t) = truth_type(world, o).filter(|_| !moving) else {
                continue;
            };
            for &c in cells {
                if let Some(i) = score.slot(c) {
                    let up = reaches_up(world, o, c, (res, config.robot.height_m));
                    let t = if t == ObjectType::Pole && !up {
                        ObjectType::LowObstacle
                    } else {
                        t
                    };
                    let was = ObjectType::from_index(usize::from(score.truth[i]));
                    score.truth[i] = claim(was.unwrap_or(t), t).index() as u8;
                }
            }
        }
        score
    }

    fn slot(&self, c: CellIndex) -> Option<usize> {
        let dx = usize::try_from(c.x - self.min.x).ok()?;
        let dy = usize::try_from(c.y - self.min.y).ok()?;
        (dx < self.width && dy < self.height).then(|| dy * self.width + dx)
    }

    /// The true type of cell `c` now (no edge allowance), when it lies in
    /// the raster.
    pub fn truth_at(&self, c: CellIndex) -> Option<ObjectType> {
        if self.moving.contains(c) {
            return Some(ObjectType::Moving);
        }
        ObjectType::from_index(usize::from(self.truth[self.slot(c)?]))
    }

    /// The truth a prediction of `predicted` in `c` is scored against:
    /// the cell's own, or the predicted type where the cell is floor and
    /// a neighbour is of that type.
    fn scored_truth(&self, c: CellIndex, predicted: Option<ObjectType>) -> Option<ObjectType> {
        let own = self.truth_at(c)?;
        if own == ObjectType::Floor
            && predicted == Some(ObjectType::Moving)
            && self.trail.contains(c)
        {
            return Some(ObjectType::Moving);
        }
        let Some(p) = predicted.filter(|&p| own == ObjectType::Floor && p != own) else {
            return Some(own);
        };
        let beside = (-1..=1)
            .flat_map(|dx| (-1..=1).map(move |dy| CellIndex::new(c.x + dx, c.y + dy)))
            .any(|n| self.truth_at(n) == Some(p));
        Some(if beside { p } else { own })
    }

    /// Takes where the walking people stand now (the judge's moving
    /// footprints after its evaluation at `t_s`), then records, for each
    /// known cell of `grid` the layer's last update looked at (the cells
    /// beams reached since the update before), the layer's prediction and
    /// the truth.
    pub fn observe(&mut self, (layer, grid): (&TypeLayer, &Grid), judge: &Judge, t_s: f64) {
        let now: Vec<CellIndex> = judge
            .hazards()
            .filter(|&(_, moving, _)| moving)
            .flat_map(|(_, _, cells)| cells.iter().copied())
            .collect();
        self.moving.clear();
        for &c in &now {
            self.moving.insert(c);
        }
        self.recent.push_back((t_s, now));
        while self
            .recent
            .front()
            .is_some_and(|(t, _)| *t < t_s - self.memory_s)
        {
            self.recent.pop_front();
        }
        self.trail.clear();
        for (_, cells) in &self.recent {
            for &c in cells {
                self.trail.insert(c);
            }
        }
        for &(c, predicted) in layer.last_update() {
            if !grid.get(c).is_some_and(map::Cell::is_known) {
                continue;
            }
            let (Some(i), Some(truth)) = (self.slot(c), self.scored_truth(c, predicted)) else {
                continue;
            };
            let code = |t: Option<ObjectType>| t.map_or(NONE, |t| t.index() as u8);
            self.latest[i] = [code(predicted), code(Some(truth))];
        }
    }

    /// The counts and scores so far.
    pub fn report(&self) -> ClassesReport {
        let mut predicted = [0u64; TYPE_COUNT];
        let mut truly = [0u64; TYPE_COUNT];
        let mut both = [0u64; TYPE_COUNT];
        let (mut cells, mut unpredicted) = (0, 0);
        for &[p, t] in &self.latest {
            let Some(truth) = ObjectType::from_index(usize::from(t)) else {
                continue;
            };
            cells += 1;
            truly[truth.index()] += 1;
            match ObjectType::from_index(usize::from(p)) {
                Some(p) => {
                    predicted[p.index()] += 1;
                    both[p.index()] += u64::from(p == truth);
                }
                None => unpredicted += 1,
            }
        }
        ClassesReport {
            cells,
            unpredicted,
            types: ObjectType::ALL
                .iter()
                .map(|&t| {
                    let i = t.index();
                    TypeScore::from_counts(t, predicted[i], truly[i], both[i])
                })
                .collect(),
        }
    }

    /// How many observed cells were predicted each type (`None`: no
    /// type led) where the truth was each type: the confusion matrix.
    pub fn confusion(&self) -> BTreeMap<(Option<ObjectType>, ObjectType), u64> {
        let mut counts = BTreeMap::new();
        for &[p, t] in &self.latest {
            if let Some(truth) = ObjectType::from_index(usize::from(t)) {
                let predicted = ObjectType::from_index(usize::from(p));
                *counts.entry((predicted, truth)).or_insert(0) += 1;
            }
        }
        counts
    }

    /// The observed cells predicted `predicted` where the truth was
    /// `truth`, row by row.
    pub fn cells_confused(
        &self,
        predicted: Option<ObjectType>,
        truth: ObjectType,
    ) -> Vec<CellIndex> {
        let code = predicted.map_or(NONE, |t| t.index() as u8);
        let want = [code, truth.index() as u8];
        self.latest
            .iter()
            .enumerate()
            .filter(|(_, l)| **l == want)
            .map(|(i, _)| {
                let (dx, dy) = (
                    (i % self.width.max(1)) as i64,
                    (i / self.width.max(1)) as i64,
                );
                CellIndex::new(self.min.x + dx, self.min.y + dy)
            })
            .collect()
    }

    /// The side of a cell, metres.
    pub fn resolution_m(&self) -> f64 {
        self.res
    }
}

/// A run's type layer and its score, updated together at each judge
/// evaluation.
#[derive(Clone, Debug)]
pub struct TypeWatch {
    /// The type layer beside the run's map.
    pub layer: TypeLayer,
    /// Its score against the world.
    pub score: ClassScore,
    since_s: f64,
}

impl TypeWatch {
    /// A type layer with `model` for `grid`, scored against `world` with
    /// the static footprints `judge` holds.
    pub fn new(model: TypeModel, grid: &Grid, world: &World, judge: &Judge) -> TypeWatch {
        TypeWatch {
            layer: TypeLayer::new(model, grid),
            score: ClassScore::new(world, judge, model.moving_memory_s),
            since_s: f64::NEG_INFINITY,
        }
    }

    /// Updates the layer with the cells beams reached since the last
    /// evaluation and scores them, after the judge's evaluation at `t_s`.
    pub fn evaluate(&mut self, grid: &Grid, judge: &Judge, t_s: f64) {
        self.layer.update(grid, self.since_s);
        self.score.observe((&self.layer, grid), judge, t_s);
        self.since_s = t_s;
    }

    /// The score so far.
    pub fn report(&self) -> ClassesReport {
        self.score.report()
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn world(obstacles: &str) -> World {
        let text = format!("[floor]\nbounds = {{ min = [-1, -3], max = [12, 3] }}\n{obstacles}");
        World::parse(&text, Path::new("classes_test.toml")).unwrap_or_else(|e| panic!("{e}"))
    }

    fn of(world: &World, id: &str) -> Option<ObjectType> {
        truth_type(world, world.find(id).unwrap())
    }

    #[test]
    fn kinds_map_to_their_types() {
        let w = world(
            r#"
[[obstacle]]
id = "wall"
kind = "wall"
points = [[0, 2], [10, 2]]
height_m = 2.0
[[obstacle]]
id = "pane"
kind = "glass_wall"
from = [0, -2]
to = [10, -2]
height_m = 2.0
[[obstacle]]
id = "fountain"
kind = "water_fountain"
at = [5, -1.95]
yaw_deg = 90
[[obstacle]]
id = "table"
kind = "table"
at = [3, 0]
[[obstacle]]
id = "pole"
kind = "iv_pole"
at = [6, 1]
[[obstacle]]
id = "low_box"
kind = "box"
at = [7, 0]
size_m = [0.4, 0.4, 0.3]
[[obstacle]]
id = "crate"
kind = "box"
at = [8, 0]
size_m = [0.6, 0.6, 1.0]
[[obstacle]]
id = "thin_post"
kind = "pillar"
at = [9, 1]
width_m = 0.15
height_m = 2.0
[[obstacle]]
id = "column"
kind = "pillar"
at = [9, -1]
width_m = 0.35
height_m = 2.0
[[obstacle]]
id = "visitor"
kind = "person"
at = [1, 1]
[[obstacle]]
id = "hole"
kind = "drop_off"
min = [10.5, -1]
max = [11.5, 1]
depth_m = 1.0
"#,
        );
        let expected = [
            ("wall", ObjectType::Wall),
            ("pane", ObjectType::Glass),
            ("fountain", ObjectType::WallOverhang),
            ("table", ObjectType::Table),
            ("pole", ObjectType::Pole),
            ("low_box", ObjectType::LowObstacle),
            ("crate", ObjectType::Other),
            ("thin_post", ObjectType::Pole),
            ("column", ObjectType::Other),
            ("visitor", ObjectType::Moving),
            ("hole", ObjectType::DropOff),
        ];
        for (id, t) in expected {
            assert_eq!(of(&w, id), Some(t), "{id}");
        }
        assert_eq!(truth_type(&w, 1000), None);
    }

    #[test]
    fn the_small_and_specific_claim_a_shared_cell() {
        assert_eq!(
            claim(ObjectType::Wall, ObjectType::WallOverhang),
            ObjectType::WallOverhang
        );
        assert_eq!(
            claim(ObjectType::WallOverhang, ObjectType::Wall),
            ObjectType::WallOverhang
        );
        assert_eq!(
            claim(ObjectType::Floor, ObjectType::Glass),
            ObjectType::Glass
        );
        assert_eq!(
            claim(ObjectType::Table, ObjectType::Moving),
            ObjectType::Moving
        );
        let mut ranked = PRIORITY.to_vec();
        ranked.sort();
        assert_eq!(ranked, ObjectType::ALL.to_vec(), "every type once");
    }

    #[test]
    fn precision_and_recall_come_from_the_counts() {
        // 8 cells predicted a wall, 10 truly walls, 6 both: 0.75 and 0.6.
        let s = TypeScore::from_counts(ObjectType::Wall, 8, 10, 6);
        assert_eq!((s.precision, s.recall), (0.75, 0.6));
        assert_eq!(s.object_type, "wall");
        // Thirds round to a millionth; nothing predicted or true gives 0.
        let s = TypeScore::from_counts(ObjectType::Pole, 3, 3, 1);
        assert_eq!((s.precision, s.recall), (0.333333, 0.333333));
        let s = TypeScore::from_counts(ObjectType::Glass, 0, 0, 0);
        assert_eq!((s.precision, s.recall), (0.0, 0.0));
        let json = serde_json::to_value(&s).unwrap();
        assert_eq!(json["true"], 0);
        assert_eq!(json["type"], "glass");
    }

    #[test]
    fn the_report_counts_each_cell_s_latest_prediction_against_its_truth() {
        let code = |t: ObjectType| t.index() as u8;
        let (wall, table, floor) = (
            code(ObjectType::Wall),
            code(ObjectType::Table),
            code(ObjectType::Floor),
        );
        // Four walls (three found, one taken for a table), a table found,
        // two floor cells (one taken for a wall), one cell with no
        // prediction and one never observed.
        let latest = vec![
            [wall, wall],
            [wall, wall],
            [wall, wall],
            [table, wall],
            [table, table],
            [floor, floor],
            [wall, floor],
            [NONE, floor],
            [NONE, NONE],
        ];
        let score = ClassScore {
            res: 0.05,
            min: CellIndex::new(0, 0),
            width: latest.len(),
            height: 1,
            truth: vec![floor; latest.len()],
            latest,
            recent: Default::default(),
            trail: ListedCells::covering([0.0, 0.0], [0.5, 0.05], 0.05),
            moving: ListedCells::covering([0.0, 0.0], [0.5, 0.05], 0.05),
            memory_s: 3.0,
        };
        let report = score.report();
        assert_eq!((report.cells, report.unpredicted), (8, 1));
        let names: Vec<&str> = report
            .types
            .iter()
            .map(|s| s.object_type.as_str())
            .collect();
        let all: Vec<&str> = ObjectType::ALL.iter().map(|t| t.name()).collect();
        assert_eq!(names, all, "every type, in order");
        let wall = report.get(ObjectType::Wall).unwrap();
        assert_eq!((wall.predicted, wall.truly, wall.true_positive), (4, 4, 3));
        assert_eq!((wall.precision, wall.recall), (0.75, 0.75));
        let table = report.get(ObjectType::Table).unwrap();
        assert_eq!((table.precision, table.recall), (0.5, 1.0));
        let floor = report.get(ObjectType::Floor).unwrap();
        assert_eq!(
            (floor.predicted, floor.truly, floor.true_positive),
            (1, 3, 1)
        );
    }

    #[test]
    fn a_floor_cell_beside_the_predicted_type_takes_it_as_its_truth() {
        let w = world(
            r#"
[[obstacle]]
id = "wall"
kind = "wall"
points = [[0, 1.0], [10, 1.0]]
height_m = 2.0
thickness_m = 0.1
"#,
        );
        let judge = Judge::new(
            &w,
            crate::judge::JudgeConfig {
                resolution_m: 0.05,
                robot: crate::spec::RobotSpec::default(),
                detect_fraction: 0.5,
                min_swept_share: 0.25,
                grace_s: 1.0,
            },
        );
        let score = ClassScore::new(&w, &judge, 3.0);
        // The wall spans y 0.95..1.05: cells 19 and 20, and 18 and 21,
        // which it touches; cell 17 is floor beside it, cell 15 floor two
        // away.
        let at = |y: i64| CellIndex::new(40, y);
        assert_eq!(score.truth_at(at(18)), Some(ObjectType::Wall));
        assert_eq!(score.truth_at(at(17)), Some(ObjectType::Floor));
        let wall = Some(ObjectType::Wall);
        assert_eq!(score.scored_truth(at(17), wall), wall);
        assert_eq!(score.scored_truth(at(15), wall), Some(ObjectType::Floor));
        let table = Some(ObjectType::Table);
        assert_eq!(score.scored_truth(at(17), table), Some(ObjectType::Floor));
        // Off the world's floor: no truth.
        assert_eq!(score.truth_at(CellIndex::new(-1000, 0)), None);
    }
}
