//! The type layer: what kind of object each cell holds (a wall, a table,
//! a pole...), with a confidence per type, computed beside the grid from
//! its 2.5D geometry and never changing its cells.
//!
//! At each [`TypeLayer::update`] every cell a beam reached since the
//! caller's last update is *classified* from its own evidence and its
//! neighbourhood's (the "sensor's classification" of the seed paper's
//! world model); the type it is classified as gains
//! [`TypeModel::rise`] and every other type loses [`TypeModel::fall`],
//! linearly, clamped to `0..=`[`TypeModel::max_confidence`]. A cell's
//! leading type ([`TypeLayer::get`]) is the one with the highest
//! confidence, once that reaches [`TypeModel::threshold`] (ties go to the
//! type listed first in [`ObjectType::ALL`]).
//!
//! # The rules
//!
//! A cell's *shape* is read from its lowest span of at least
//! [`TypeModel::span_confidence_min`] when the cell is lethal
//! ([`Class::Obstacle`] or [`Class::Overhang`] with the robot's cost
//! lethal): *hanging* when that span's underside lies at least
//! [`TypeModel::hanging_min_m`] above the floor seen in the cell (or
//! z = 0 where none was: a table's top whose floor a scanner that started
//! less than its look-ahead away never saw) and the lethal cells around
//! fill an area ([`TypeModel::top_fill`]: a table's top, a fountain; a
//! wall beside the start seen only high, a handrail on a wall, a rail in
//! front of a pane are lines, and stand); *standing* otherwise; *open*
//! when the cell is not lethal. A cell's *top* is
//! its highest return above its floor. The *component* of a standing
//! cell is the set of standing cells 8-connected to it within
//! [`TypeModel::wall_min_run_m`] of it (a bounded flood fill); its
//! *extent* is the longer side of their bounding box, in metres (cells ×
//! resolution). For a cell whose top reaches [`TypeModel::low_height_m`]
//! the component holds only cells whose tops do too: a wall is a run of
//! tall cells, and an IV pole's low base, spread 0.6 m around it, is no
//! part of the pole; and cells seen only high (their lowest span
//! [`TypeModel::hanging_min_m`] up or more) join only each other, so a
//! table's legs and the rim of its top make no run.
//!
//! In order, the first that applies:
//!
//! 1. A drop-off ([`Class::DropOff`]) is [`ObjectType::DropOff`].
//! 2. Lethal (standing or hanging) and its lethal evidence went away and
//!    came back within [`TypeModel::moving_memory_s`], or not lethal but
//!    lethal at an update within that time (its lethal evidence came and
//!    went): [`ObjectType::Moving`]. The map clears a person's trail in a
//!    few scans, so a trail reads as cells that were lethal a moment ago.
//!    A person who steps into view over floor seen long before reads as an
//!    overhang (the map takes them for one), and so does what the map
//!    keeps of them until beams pass beneath it again: a table, or a wall
//!    overhang near a wall.
//! 3. Nothing known ([`Class::Unknown`]): every type falls (a cell beams reached and
//!    found nothing in; a cell the layer never held is skipped).
//! 4. Open: [`ObjectType::Floor`] (floor, things below the step,
//!    overhangs the robot fits under, a raised floor and its edge).
//! 5. Hanging: within [`TypeModel::wall_overhang_reach_m`] of a cell
//!    whose leading type is [`ObjectType::Wall`] or [`ObjectType::Glass`]
//!    (along its row, its column or a diagonal),
//!    [`ObjectType::WallOverhang`] (0.5 m: a drinking fountain reaches
//!    0.45 m from the wall's face); else [`ObjectType::Table`].
//! 6. Standing, its component's extent at least
//!    [`TypeModel::wall_min_run_m`] (0.6 m): a run. With its top below
//!    [`TypeModel::low_height_m`], floor seen on both sides of it within
//!    [`TypeModel::seen_over_m`] means beams went over it:
//!    [`ObjectType::LowObstacle`]; otherwise the run casts a shadow and
//!    is [`ObjectType::Wall`], however low it was seen (a wall seen from
//!    afar is seen near its foot: its top is not known to be low). A
//!    taller run with floor seen on both sides within
//!    [`TypeModel::glass_behind_m`] (beams went through), or whose span's
//!    confidence is below [`TypeModel::glass_span_confidence`], is
//!    [`ObjectType::Glass`] (see below); else [`ObjectType::Wall`].
//! 7. Standing, a hanging cell within [`TypeModel::table_leg_reach_m`]:
//!    typed as that hanging cell would be by rule 5, a table's
//!    ([`ObjectType::Table`]: a leg, a pedestal, a cart's post, the rim
//!    of its top) or a wall overhang's. This
//!    comes before rule 6 for a cell seen only high (its lowest span
//!    [`TypeModel::hanging_min_m`] up: the edge of a top whose floor was
//!    not seen, or a rim the area test leaves out), so that a top's rim is
//!    no wall; a run seen from its foot beside a fountain stays a wall.
//! 8. Standing, top below [`TypeModel::low_height_m`]:
//!    [`ObjectType::LowObstacle`].
//! 9. Standing, extent at most [`TypeModel::pole_max_width_m`]:
//!    [`ObjectType::Pole`].
//! 10. Anything else standing: [`ObjectType::Other`].
//!
//! Hanging cells (rule 5) are classified after every other cell of the
//! same update, so that the walls they read are this update's.
//!
//! # Glass
//!
//! A pane returns a beam mostly near normal incidence and lets the rest
//! through. With this mapper's defaults a surface that returns more than
//! one beam in five builds up ([`SensorModel`](crate::SensorModel)), so
//! a pane that returns one in three saturates its span's confidence as
//! a wall does (measured on the synthetic pane of the tests: its cells
//! sit at the maximum most of the time) and confidence alone tells
//! little; [`TypeModel::glass_span_confidence`] catches the panes that
//! return fewer. What does tell is what lies behind: the beams a pane
//! lets through reach the floor beyond it, where an opaque wall's
//! shadow stays unknown. So a wall-like run with floor seen on both
//! sides within [`TypeModel::glass_behind_m`] is glass; the pane's own
//! cell, with floor seen in it behind the pane, reads as a span low
//! over floor, which stands (rule 6) rather than hangs. The limits: a
//! thin wall seen from both sides (the robot drove past both faces) is
//! glass too; a pane seen only from afar, low, is a low obstacle (the
//! floor behind a low thing is seen over it, so height is tested
//! first) until it is seen higher; a pane that
//! returns too few beams makes no confident span and is not seen at all;
//! and a wall's cells first seen at one or two returns read as glass by
//! their confidence until it saturates, which the linear confidence
//! outvotes in a few updates.
//!
//! # Storage
//!
//! The layer is a window of `n × n` slots (the grid's `n`): world cell
//! `(x, y)` lives in slot `(x mod n, y mod n)` with its index beside it, so
//! a slot that holds another cell is stale and is reset when its cell is
//! next classified. Memory is fixed at start-up and does not grow with
//! the distance driven.

use crate::cell::{Cell, Class};
use crate::grid::{CellIndex, Grid};

/// How many object types there are ([`ObjectType::ALL`]).
pub const TYPE_COUNT: usize = 10;

/// What kind of object a cell holds.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ObjectType {
    /// Floor with nothing in the robot's way on it.
    Floor,
    /// A wall: a long run of tall lethal cells.
    Wall,
    /// A table top or other overhanging surface with floor beneath, and
    /// its legs.
    Table,
    /// An overhang next to a wall: a drinking fountain, a handrail.
    WallOverhang,
    /// A slender upright: an IV pole, a thin column.
    Pole,
    /// Lethal but low: its top below [`TypeModel::low_height_m`].
    LowObstacle,
    /// Lethal evidence that came and went recently: a person.
    Moving,
    /// The floor is missing.
    DropOff,
    /// A pane of glass: a wall-like run that passes most beams.
    Glass,
    /// Lethal, and none of the above: a tall crate, a person standing still.
    Other,
}

impl ObjectType {
    /// Every type, in the order reports list them.
    pub const ALL: [ObjectType; TYPE_COUNT] = [
        ObjectType::Floor,
        ObjectType::Wall,
        ObjectType::Table,
        ObjectType::WallOverhang,
        ObjectType::Pole,
        ObjectType::LowObstacle,
        ObjectType::Moving,
        ObjectType::DropOff,
        ObjectType::Glass,
        ObjectType::Other,
    ];

    /// Its position in [`ObjectType::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The type at position `i` of [`ObjectType::ALL`].
    pub fn from_index(i: usize) -> Option<ObjectType> {
        ObjectType::ALL.get(i).copied()
    }

    /// Its snake_case name, as reports write it.
    pub fn name(self) -> &'static str {
        match self {
            ObjectType::Floor => "floor",
            ObjectType::Wall => "wall",
            ObjectType::Table => "table",
            ObjectType::WallOverhang => "wall_overhang",
            ObjectType::Pole => "pole",
            ObjectType::LowObstacle => "low_obstacle",
            ObjectType::Moving => "moving",
            ObjectType::DropOff => "drop_off",
            ObjectType::Glass => "glass",
            ObjectType::Other => "other",
        }
    }
}

impl std::fmt::Display for ObjectType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The constants of the classification and of the confidences (see the
/// module doc for the rules they enter). They are fields, to be fitted
/// from data.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct TypeModel {
    /// What a classification adds to its type's confidence (default 0.25:
    /// four agreeing updates from nothing to the maximum).
    pub rise: f32,
    /// What it takes from every other type's (default 0.1: a type held
    /// at the maximum yields the lead to a new one after four updates).
    pub fall: f32,
    /// The most a confidence reaches (default 1).
    pub max_confidence: f32,
    /// The confidence a type needs to lead (default 0.5: two agreeing
    /// updates).
    pub threshold: f32,
    /// A lethal thing whose top lies below this is low, metres (default
    /// 0.5: a box or a wastebasket, below a table's top and a fountain's
    /// underside).
    pub low_height_m: f32,
    /// The shortest extent of a wall-like run, metres (default 0.6: longer
    /// than a 0.5 m box or a person seen with a cell of noise each side,
    /// shorter than any wall worth the name).
    pub wall_min_run_m: f32,
    /// The widest extent of a pole, metres (default 0.2: an IV pole or a
    /// thin column seen as a cell or three, with a cell of range noise).
    pub pole_max_width_m: f32,
    /// A lethal span whose underside lies this high above the floor seen
    /// in its cell hangs (a table's top, a fountain) rather than stands,
    /// metres (default 0.5: above a pane's span over the floor seen
    /// behind it in its own cell, below a table's or a fountain's
    /// underside).
    pub hanging_min_m: f32,
    /// The share of the 5 × 5 cells around a cell that must be lethal for
    /// its high span to hang (default 0.6, 15 cells: a table's top seen
    /// from above fills them, but at its rim; a wall seen only high, or
    /// a handrail on it, a line two cells thick, fills 10). On the
    /// hospital ward 0.5 finds three times the tables' cells (294, not 64)
    /// but takes a thousand handrail cells for overhangs.
    pub top_fill: f32,
    /// The least confidence of a span the shape is read from (default
    /// 0.5: the map's default occupied threshold).
    pub span_confidence_min: f32,
    /// How far from a wall an overhang is wall-mounted, metres (default
    /// 0.5: a fountain reaches 0.45 m from its wall).
    pub wall_overhang_reach_m: f32,
    /// How far from a lethal overhang a solid blob is the table's leg,
    /// metres (default 0.15: a leg stands under its top's edge).
    pub table_leg_reach_m: f32,
    /// A wall-like run whose span confidence is below this is glass
    /// (default 0.9, with the map's default maximum of 1: an opaque face
    /// saturates, a pane's falls between its returns).
    pub glass_span_confidence: f32,
    /// How far beyond a tall wall-like run floor seen on both sides makes
    /// it glass, metres (default 0.15: a pane is a centimetre thick and
    /// the floor behind it is seen in the next cells; behind the face of
    /// a wall 0.1 m thick or more lies the wall, and the floor beyond it
    /// may be seen from the other side, through a doorway, further off).
    pub glass_behind_m: f32,
    /// How far beyond a low wall-like run floor seen on both sides makes
    /// it a low obstacle seen over rather than a wall seen near its foot,
    /// metres (default 0.6: past the far side of a box 0.5 m deep).
    pub seen_over_m: f32,
    /// How long a cell's lethal evidence that came and went counts as
    /// moving, seconds (default 3: the map clears a trail in a few scans;
    /// a person walks 3–4 m in that time).
    pub moving_memory_s: f64,
}

impl Default for TypeModel {
    fn default() -> TypeModel {
        TypeModel {
            rise: 0.25,
            fall: 0.1,
            max_confidence: 1.0,
            threshold: 0.5,
            low_height_m: 0.5,
            wall_min_run_m: 0.6,
            pole_max_width_m: 0.2,
            hanging_min_m: 0.5,
            span_confidence_min: 0.5,
            top_fill: 0.6,
            wall_overhang_reach_m: 0.5,
            table_leg_reach_m: 0.15,
            glass_span_confidence: 0.9,
            glass_behind_m: 0.15,
            seen_over_m: 0.6,
            moving_memory_s: 3.0,
        }
    }
}

/// What the type layer says of one cell.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct TypeCell {
    /// The type with the highest confidence, when that reaches the
    /// threshold.
    pub leading: Option<ObjectType>,
    /// The leading type's confidence (the highest confidence, whether or
    /// not it leads).
    pub confidence: f32,
    /// Every type's confidence, in the order of [`ObjectType::ALL`].
    pub confidences: [f32; TYPE_COUNT],
}

impl TypeCell {
    /// The confidence of type `t`.
    pub fn confidence_of(&self, t: ObjectType) -> f32 {
        self.confidences[t.index()]
    }
}

/// One slot of the layer.
#[derive(Copy, Clone, Debug)]
struct Slot {
    /// The world cell the slot holds; `None` when it holds none yet.
    index: Option<CellIndex>,
    confidences: [f32; TYPE_COUNT],
    /// Whether the cell was solid at its last classification.
    solid: bool,
    /// When it was last classified solid, seconds (−∞: never).
    solid_s: f64,
    /// When it was last classified not solid after being solid, seconds.
    cleared_s: f64,
}

impl Slot {
    const EMPTY: Slot = Slot {
        index: None,
        confidences: [0.0; TYPE_COUNT],
        solid: false,
        solid_s: f64::NEG_INFINITY,
        cleared_s: f64::NEG_INFINITY,
    };
}

/// The object type of every cell the grid's window holds, with a
/// confidence per type (see the module doc).
#[derive(Clone, Debug)]
pub struct TypeLayer {
    model: TypeModel,
    n: usize,
    resolution_m: f64,
    slots: Vec<Slot>,
    /// The cells of the last update.
    pending: Vec<(CellIndex, Option<ObjectType>)>,
    /// Its overhangs (indices into `pending`), classified last.
    overhangs: Vec<usize>,
    /// Room for the flood fill.
    stack: Vec<CellIndex>,
    visited: Vec<bool>,
}

impl TypeLayer {
    /// An empty layer for `grid`'s window.
    pub fn new(model: TypeModel, grid: &Grid) -> TypeLayer {
        let n = grid.cells_per_side();
        TypeLayer {
            model,
            n,
            resolution_m: grid.resolution_m(),
            slots: vec![Slot::EMPTY; n * n],
            pending: Vec::new(),
            overhangs: Vec::new(),
            stack: Vec::new(),
            visited: Vec::new(),
        }
    }

    /// Its constants.
    pub fn model(&self) -> &TypeModel {
        &self.model
    }

    /// How many slots it holds (always `n²`: storage never grows).
    pub fn capacity(&self) -> usize {
        self.slots.len()
    }

    /// Classifies every known cell of `grid` a beam reached at `since_s` or
    /// later ([`Grid::cells_seen_since`]) and raises its type's confidence
    /// and lowers the others'.
    pub fn update(&mut self, grid: &Grid, since_s: f64) {
        if grid.cells_per_side() != self.n || grid.resolution_m() != self.resolution_m {
            *self = TypeLayer::new(self.model, grid);
        }
        let mut pending = std::mem::take(&mut self.pending);
        let mut overhangs = std::mem::take(&mut self.overhangs);
        pending.clear();
        overhangs.clear();
        for (c, cell) in grid.cells_seen_since(since_s) {
            // An unknown cell counts only where the layer holds it: its
            // lethal evidence may just have gone.
            if !cell.is_known() && !self.holds(c) {
                continue;
            }
            if self.settled_floor(c, cell) {
                let floor = self.model.max_confidence >= self.model.threshold;
                pending.push((c, Some(ObjectType::Floor).filter(|_| floor)));
                continue;
            }
            // Overhangs last: they read the walls this update made.
            if shape(grid, c, cell, &self.model) == Shape::Hanging {
                overhangs.push(pending.len());
                pending.push((c, None));
                continue;
            }
            let t = self.classify(grid, c, cell);
            pending.push((c, self.apply(c, t)));
        }
        for &i in &overhangs {
            if let Some(&(c, _)) = pending.get(i)
                && let Some(cell) = grid.get(c)
            {
                let t = self.classify(grid, c, cell);
                pending[i].1 = self.apply(c, t);
            }
        }
        self.overhangs = overhangs;
        self.pending = pending;
    }

    /// What the layer says of world cell `c`; `None` when it was never
    /// classified (or its slot has since held another cell).
    pub fn get(&self, c: CellIndex) -> Option<TypeCell> {
        let slot = self.slots.get(self.slot_of(c)?)?;
        (slot.index == Some(c)).then(|| self.type_cell(&slot.confidences))
    }

    fn type_cell(&self, confidences: &[f32; TYPE_COUNT]) -> TypeCell {
        let mut best = 0;
        for (i, &v) in confidences.iter().enumerate() {
            if v > confidences[best] {
                best = i;
            }
        }
        let confidence = confidences[best];
        TypeCell {
            leading: ObjectType::from_index(best).filter(|_| confidence >= self.model.threshold),
            confidence,
            confidences: *confidences,
        }
    }

    fn slot_of(&self, c: CellIndex) -> Option<usize> {
        let n = i64::try_from(self.n).ok().filter(|&n| n > 0)?;
        let (x, y) = (c.x.rem_euclid(n), c.y.rem_euclid(n));
        usize::try_from(y * n + x).ok()
    }

    /// The slot of `c`, reset first when it holds another cell.
    fn slot_mut(&mut self, c: CellIndex) -> Option<&mut Slot> {
        let i = self.slot_of(c)?;
        let slot = self.slots.get_mut(i)?;
        if slot.index != Some(c) {
            *slot = Slot {
                index: Some(c),
                ..Slot::EMPTY
            };
        }
        Some(slot)
    }

    /// Whether classifying `c` again would change nothing: open floor, at
    /// the most floor confidence and none of any other type, not lethal
    /// within the moving memory. Most cells a scan reaches are such.
    fn settled_floor(&self, c: CellIndex, cell: &Cell) -> bool {
        if cell.class != Class::Floor || cell.is_lethal() {
            return false;
        }
        let Some(slot) = self.slot_of(c).and_then(|i| self.slots.get(i)) else {
            return false;
        };
        let floor = ObjectType::Floor.index();
        slot.index == Some(c)
            && !slot.solid
            && cell.last_seen_s - slot.solid_s > self.model.moving_memory_s
            && slot.confidences.iter().enumerate().all(|(i, &v)| {
                if i == floor {
                    v >= self.model.max_confidence
                } else {
                    v <= 0.0
                }
            })
    }

    /// Raises `t`'s confidence in cell `c` and lowers the others'; with
    /// no type, lowers them all. Returns the cell's leading type.
    fn apply(&mut self, c: CellIndex, t: Option<ObjectType>) -> Option<ObjectType> {
        let raised = t.map_or(usize::MAX, ObjectType::index);
        let (rise, fall, max) = (
            self.model.rise,
            self.model.fall,
            self.model.max_confidence.max(0.0),
        );
        let slot = self.slot_mut(c)?;
        for (i, v) in slot.confidences.iter_mut().enumerate() {
            let change = if i == raised { rise } else { -fall };
            *v = (*v + change).clamp(0.0, max);
        }
        let confidences = slot.confidences;
        self.type_cell(&confidences).leading
    }

    /// The type cell `c` reads as now (the rules of the module doc), and
    /// its lethal history noted.
    fn classify(&mut self, grid: &Grid, c: CellIndex, cell: &Cell) -> Option<ObjectType> {
        let form = shape(grid, c, cell, &self.model);
        let solid = form != Shape::Open;
        let t = cell.last_seen_s;
        let memory = self.model.moving_memory_s;
        let slot = self.slot_mut(c)?;
        let came_and_went = if solid {
            let back = !slot.solid && t - slot.cleared_s <= memory;
            slot.solid_s = t;
            back
        } else {
            let went = t - slot.solid_s <= memory;
            if slot.solid {
                slot.cleared_s = t;
            }
            went
        };
        slot.solid = solid;
        Some(match cell.class {
            Class::DropOff => ObjectType::DropOff,
            _ if came_and_went => ObjectType::Moving,
            Class::Unknown => return None,
            _ => match form {
                Shape::Open => ObjectType::Floor,
                Shape::Hanging => self.overhang_type(c),
                Shape::Standing => self.solid_type(grid, c, cell),
            },
        })
    }

    /// A lethal overhang: wall-mounted beside a wall, else a table. The
    /// wall is looked for along the row, the column and the diagonals
    /// through the cell, nearest first (a fountain's wall lies straight
    /// behind it).
    fn overhang_type(&self, c: CellIndex) -> ObjectType {
        let k = cells_within(self.model.wall_overhang_reach_m, self.resolution_m);
        let walled = (1..=k).any(|d| {
            AROUND.iter().any(|&(dx, dy)| {
                let n = CellIndex::new(c.x + dx * d, c.y + dy * d);
                matches!(
                    self.leading(n),
                    Some(ObjectType::Wall) | Some(ObjectType::Glass)
                )
            })
        });
        if walled {
            ObjectType::WallOverhang
        } else {
            ObjectType::Table
        }
    }

    /// Whether the layer holds cell `c` (classified it since its slot last
    /// held another).
    fn holds(&self, c: CellIndex) -> bool {
        self.slot_of(c)
            .and_then(|i| self.slots.get(i))
            .is_some_and(|slot| slot.index == Some(c))
    }

    /// The cells the last [`TypeLayer::update`] looked at (the cells beams
    /// reached, known or held by the layer), in the order of
    /// [`Grid::cells_seen_since`], each with its leading type after it.
    pub fn last_update(&self) -> &[(CellIndex, Option<ObjectType>)] {
        &self.pending
    }

    /// The leading type of cell `c`: [`TypeLayer::get`]'s, without the rest.
    pub fn leading(&self, c: CellIndex) -> Option<ObjectType> {
        let slot = self.slots.get(self.slot_of(c)?)?;
        if slot.index != Some(c) {
            return None;
        }
        self.type_cell(&slot.confidences).leading
    }

    /// A solid cell: a wall or glass in a long run, a table's leg, low,
    /// a pole, or something else.
    fn solid_type(&mut self, grid: &Grid, c: CellIndex, cell: &Cell) -> ObjectType {
        let m = self.model;
        let res = self.resolution_m;
        let low = is_low(cell, &m);
        let high = seen_only_high(cell, &m);
        let (extent, along_x) = self.component_extent_m(grid, c, (!low, high));
        let run = extent >= f64::from(m.wall_min_run_m) - 1e-6;
        // A leg (a small blob), or the edge of a top seen only high,
        // beside a hanging top.
        let k = cells_within(m.table_leg_reach_m, res);
        let hanging = |n: CellIndex| {
            grid.get(n)
                .is_some_and(|cell| shape(grid, n, cell, &m) == Shape::Hanging)
        };
        if (!run || seen_only_high(cell, &m)) && around(c, k).any(hanging) {
            return self.overhang_type(c);
        }
        if run {
            let confidence = cell
                .spans()
                .iter()
                .map(|s| s.confidence)
                .fold(0.0f32, f32::max);
            let beyond = |within_m| self.seen_beyond(grid, c, along_x, within_m);
            return if low {
                if beyond(m.seen_over_m) {
                    ObjectType::LowObstacle
                } else {
                    ObjectType::Wall
                }
            } else if confidence < m.glass_span_confidence || beyond(m.glass_behind_m) {
                ObjectType::Glass
            } else {
                ObjectType::Wall
            };
        }
        if low {
            ObjectType::LowObstacle
        } else if extent <= f64::from(m.pole_max_width_m) + 1e-6 {
            ObjectType::Pole
        } else {
            ObjectType::Other
        }
    }

    /// Whether floor was seen on both sides of a run through `c` (along x
    /// or along y), between two cells and `within_m` away from it: beams
    /// went over or through.
    fn seen_beyond(&self, grid: &Grid, c: CellIndex, along_x: bool, within_m: f32) -> bool {
        let k = cells_within(within_m, self.resolution_m);
        let floor_at = |d: i64| {
            let q = if along_x {
                CellIndex::new(c.x, c.y + d)
            } else {
                CellIndex::new(c.x + d, c.y)
            };
            grid.get(q).is_some_and(|q| q.class == Class::Floor)
        };
        (2..=k).any(floor_at) && (2..=k).any(|d| floor_at(-d))
    }

    /// The longer side, metres, of the bounding box of the solid cells
    /// 8-connected to `c` within [`TypeModel::wall_min_run_m`] of it, and
    /// whether that side runs along x; with `tall`, of the standing cells
    /// whose top reaches [`TypeModel::low_height_m`] alone (an IV pole's
    /// low base is no part of the pole); of the cells seen only high when
    /// `high`, of the others when not (a table's legs and the rim of its
    /// top seen from above are no run).
    fn component_extent_m(
        &mut self,
        grid: &Grid,
        c: CellIndex,
        (tall, high): (bool, bool),
    ) -> (f64, bool) {
        let res = self.resolution_m;
        let k = cells_within(self.model.wall_min_run_m, res);
        let side = 2 * k + 1;
        // The window's cell q as an index into `visited`, when it is inside.
        let at = |q: CellIndex| {
            let (dx, dy) = (q.x - c.x + k, q.y - c.y + k);
            ((0..side).contains(&dx) && (0..side).contains(&dy))
                .then(|| usize::try_from(dy * side + dx).unwrap_or(0))
        };
        let m = self.model;
        let (stack, visited) = (&mut self.stack, &mut self.visited);
        stack.clear();
        visited.clear();
        visited.resize(usize::try_from(side * side).unwrap_or(1), false);
        stack.push(c);
        if let Some(i) = at(c) {
            visited[i] = true;
        }
        let (mut lo, mut hi) = (c, c);
        // Depth first, and done as soon as the component makes a run: a
        // wall's cell costs the cells to its run's length, not its
        // neighbourhood's.
        let run_cells = (f64::from(m.wall_min_run_m) / res - 1e-6).ceil() as i64;
        while let Some(p) = stack.pop() {
            lo = CellIndex::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = CellIndex::new(hi.x.max(p.x), hi.y.max(p.y));
            if (hi.x - lo.x).max(hi.y - lo.y) + 1 >= run_cells {
                break;
            }
            for q in around(p, 1) {
                let Some(i) = at(q) else { continue };
                let joins = |cell: &Cell| {
                    shape(grid, q, cell, &m) == Shape::Standing
                        && !(tall && is_low(cell, &m))
                        && seen_only_high(cell, &m) == high
                };
                if !visited[i] && grid.get(q).is_some_and(joins) {
                    visited[i] = true;
                    stack.push(q);
                }
            }
        }
        let (dx, dy) = (hi.x - lo.x, hi.y - lo.y);
        ((dx.max(dy) + 1) as f64 * res, dx >= dy)
    }
}

/// Whether the cell's top (its highest return above its floor, or z = 0)
/// lies below [`TypeModel::low_height_m`]; no return counts as low.
fn is_low(cell: &Cell, m: &TypeModel) -> bool {
    let top = cell.elevation_max_m - cell.floor_height_m().unwrap_or(0.0);
    top.is_nan() || top < m.low_height_m
}

/// What a cell's lethal evidence looks like.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Shape {
    /// Nothing lethal above the floor: floor, things below the step,
    /// overhangs the robot fits under, a raised floor (its edge too), a
    /// drop-off, nothing known.
    Open,
    /// A lethal span reaching down to within [`TypeModel::hanging_min_m`]
    /// of the floor: something standing on it (a pane seen with floor
    /// behind it in its own cell too).
    Standing,
    /// A lethal span whose underside lies higher: a table's top, a
    /// fountain, whether or not floor was seen beneath it.
    Hanging,
}

/// The shape of cell `c`'s lethal evidence: its lowest span of at least
/// [`TypeModel::span_confidence_min`], against the floor seen in the cell;
/// with no floor seen, against z = 0 where the lethal cells around fill
/// an area (a table's top seen from above, whose floor the scanner never
/// saw when it started less than its look-ahead away), and standing
/// where they do not (a wall beside the robot's start, seen only high,
/// is a line).
fn shape(grid: &Grid, c: CellIndex, cell: &Cell, m: &TypeModel) -> Shape {
    let lethal = cell.is_lethal() && matches!(cell.class, Class::Obstacle | Class::Overhang);
    let lowest = cell
        .spans()
        .iter()
        .find(|s| s.confidence >= m.span_confidence_min);
    match lowest {
        Some(s) if lethal => {
            let floor = cell.floor_height_m().unwrap_or(0.0);
            let high = s.lo_m - floor >= m.hanging_min_m && fills_area(grid, c, m);
            if high {
                Shape::Hanging
            } else {
                Shape::Standing
            }
        }
        _ => Shape::Open,
    }
}

/// Whether the cell's lowest span of at least
/// [`TypeModel::span_confidence_min`] begins [`TypeModel::hanging_min_m`]
/// or more above z = 0 (or the floor seen in the cell).
fn seen_only_high(cell: &Cell, m: &TypeModel) -> bool {
    let floor = cell.floor_height_m().unwrap_or(0.0);
    cell.spans()
        .iter()
        .find(|s| s.confidence >= m.span_confidence_min)
        .is_some_and(|s| s.lo_m - floor >= m.hanging_min_m)
}

/// Whether at least [`TypeModel::top_fill`] of the 5 × 5 cells around `c`
/// are lethal.
fn fills_area(grid: &Grid, c: CellIndex, m: &TypeModel) -> bool {
    let lethal = around(c, 2)
        .filter(|&n| grid.get(n).is_some_and(Cell::is_lethal))
        .count();
    lethal as f32 >= m.top_fill * 25.0
}

/// How many cells of side `res` a distance covers, rounded up (at least
/// 1, at most 64 whatever the inputs).
fn cells_within(distance_m: f32, res: f64) -> i64 {
    let cells = (f64::from(distance_m) / res).ceil();
    if cells.is_finite() {
        (cells as i64).clamp(1, 64)
    } else {
        1
    }
}

/// The eight directions to a cell's neighbours.
const AROUND: [(i64, i64); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// The cells of the square of half-side `k` cells around `c`, `c` among
/// them (x outer, y inner).
fn around(c: CellIndex, k: i64) -> impl Iterator<Item = CellIndex> {
    (-k..=k).flat_map(move |dx| (-k..=k).map(move |dy| CellIndex::new(c.x + dx, c.y + dy)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Hole, Scene, SceneBox, table};
    use crate::{MapConfig, Mapper};
    use scan::{Motion, Mount, Pose2, StampedPose, Units, Variant};

    const VARIANT: Variant = Variant::FOV180_RES05;

    /// Drives a mapper along +x through `scene`, updating a type layer
    /// every eight scans (about 0.2 s, the judge's period).
    struct Drive {
        mapper: Mapper,
        layer: TypeLayer,
        mount: Mount,
        x: f64,
        scan_index: u64,
        since_s: f64,
    }

    impl Drive {
        fn new(x: f64) -> Drive {
            let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
            let mapper = Mapper::new(MapConfig::default(), mount).unwrap();
            let layer = TypeLayer::new(TypeModel::default(), mapper.grid());
            Drive {
                mapper,
                layer,
                mount,
                x,
                scan_index: 0,
                since_s: f64::NEG_INFINITY,
            }
        }

        fn run(&mut self, scene: &Scene, speed: f64, scans: usize) {
            let dt = VARIANT.scan_duration_s();
            for _ in 0..scans {
                let t0 = self.scan_index as f64 * dt;
                let (start, end) = (Pose2::new(self.x, 0.0, 0.0), self.x + speed * dt);
                let motion = Motion {
                    start: StampedPose {
                        t_s: t0,
                        pose: start,
                    },
                    end: StampedPose {
                        t_s: t0 + dt,
                        pose: Pose2::new(end, 0.0, 0.0),
                    },
                };
                let scan = scene.scan(VARIANT, Units::Mm, &self.mount, motion, self.scan_index, t0);
                self.mapper.integrate(&scan);
                self.x = end;
                self.scan_index += 1;
                if self.scan_index.is_multiple_of(8) {
                    self.layer.update(self.mapper.grid(), self.since_s);
                    self.since_s = t0 + dt;
                }
            }
        }

        /// The leading types of the cells whose centres lie in the
        /// rectangle, floor and unclassified cells left out.
        fn types_in(&self, (x0, y0): (f64, f64), (x1, y1): (f64, f64)) -> Vec<ObjectType> {
            let grid = self.mapper.grid();
            grid.cells()
                .filter(|(c, _)| {
                    let (x, y) = grid.cell_center(*c);
                    (x0..=x1).contains(&x) && (y0..=y1).contains(&y)
                })
                .filter_map(|(c, _)| self.layer.get(c)?.leading)
                .filter(|&t| t != ObjectType::Floor)
                .collect()
        }
    }

    /// The share of `types` that are `t`, and how many there are.
    fn share(types: &[ObjectType], t: ObjectType) -> (f64, usize) {
        let n = types.iter().filter(|&&u| u == t).count();
        (n as f64 / types.len().max(1) as f64, types.len())
    }

    /// A wall along the left with a fountain on it, a table on the
    /// right, a pole and a low box ahead, and a hole in the floor
    /// beyond: the robot drives 8 m, to x = 5.
    fn scene() -> Scene {
        let mut boxes = vec![
            SceneBox::solid([-1.0, 1.2, 0.0], [12.0, 1.4, 2.5]),
            SceneBox::solid([6.0, 0.6, 0.0], [6.04, 0.64, 1.8]),
            SceneBox::solid([7.0, -0.5, 0.0], [7.3, -0.2, 0.3]),
            // A drinking fountain on the wall: 0.45 m deep, 0.68–0.9 m up.
            SceneBox::solid([4.8, 0.75, 0.68], [5.3, 1.2, 0.9]),
        ];
        boxes.extend(table(3.5, -1.3, 0.8, 0.6, 0.75));
        Scene {
            boxes,
            holes: vec![Hole {
                min: [8.5, -0.6],
                max: [9.5, 0.6],
                depth_m: 1.0,
            }],
            ..Scene::default()
        }
    }

    #[test]
    fn a_wall_a_table_a_pole_a_low_box_and_a_drop_off_lead_with_their_types() {
        let scene = scene();
        // From 3 m back, so that the floor under the table is seen.
        let mut drive = Drive::new(-3.0);
        drive.run(&scene, 0.5, 600);
        // Every check measured 1.0 (all of the object's classified cells);
        // 0.9 leaves room for a cell at an edge.
        let checks = [
            ("wall", ((0.5, 1.15), (6.0, 1.3)), ObjectType::Wall, 0.9),
            ("table", ((3.5, -1.3), (4.3, -0.7)), ObjectType::Table, 0.9),
            (
                "fountain",
                ((4.8, 0.75), (5.3, 1.15)),
                ObjectType::WallOverhang,
                0.9,
            ),
            ("pole", ((5.95, 0.55), (6.1, 0.7)), ObjectType::Pole, 0.9),
            (
                "box",
                ((6.95, -0.55), (7.35, -0.15)),
                ObjectType::LowObstacle,
                0.9,
            ),
            ("hole", ((8.5, -0.6), (9.5, 0.6)), ObjectType::DropOff, 0.9),
        ];
        for (name, (lo, hi), t, least) in checks {
            let types = drive.types_in(lo, hi);
            let (got, n) = share(&types, t);
            assert!(n > 0 && got >= least, "{name}: {got} of {n} {t}: {types:?}");
        }
    }

    #[test]
    fn a_box_that_comes_and_goes_is_moving_and_floor_in_time() {
        let mut drive = Drive::new(0.0);
        let there = Scene {
            boxes: vec![SceneBox::solid([3.0, -0.3, 0.0], [3.3, 0.3, 1.7])],
            ..Scene::default()
        };
        drive.run(&there, 0.0, 40);
        let before = drive.types_in((2.95, -0.35), (3.35, 0.35));
        assert_eq!(share(&before, ObjectType::Moving).0, 0.0, "{before:?}");
        drive.run(&Scene::default(), 0.0, 40);
        let after = drive.types_in((2.95, -0.35), (3.35, 0.35));
        let (moving, n) = share(&after, ObjectType::Moving);
        assert!(n > 0 && moving >= 0.8, "{moving} of {n}: {after:?}");
        // Three seconds on, the trail is floor again.
        drive.run(&Scene::default(), 0.0, 200);
        assert!(drive.types_in((2.95, -0.35), (3.35, 0.35)).is_empty());
    }

    #[test]
    fn a_pane_that_returns_one_beam_in_three_is_glass() {
        let mut drive = Drive::new(-3.0);
        let pane = Scene {
            boxes: vec![SceneBox {
                returns_one_in: 3,
                ..SceneBox::solid([-1.0, 1.2, 0.0], [12.0, 1.21, 2.5])
            }],
            ..Scene::default()
        };
        // To x = 3.7: the pane from x = 2.2 to 4 was seen from afar and
        // then beside the robot, from its foot to 1 m up.
        drive.run(&pane, 0.5, 500);
        let types = drive.types_in((2.2, 1.15), (4.0, 1.3));
        let (glass, n) = share(&types, ObjectType::Glass);
        // Measured 71 of 72 (a cell at the end of the run reads as an
        // overhang beside it).
        assert!(n > 0 && glass >= 0.9, "{glass} of {n}: {types:?}");
    }

    #[test]
    fn a_stale_slot_is_reset_and_storage_does_not_grow() {
        let mut drive = Drive::new(0.0);
        let capacity = drive.layer.capacity();
        let wall = Scene {
            boxes: vec![SceneBox::solid([-1.0, 1.2, 0.0], [60.0, 1.4, 2.5])],
            ..Scene::default()
        };
        drive.run(&wall, 1.0, 1200);
        assert_eq!(drive.layer.capacity(), capacity);
        // The wall's cells behind the start are out of the window (16 m):
        // their slots hold cells ahead now.
        let grid = drive.mapper.grid();
        let behind = grid.cell_of(1.0, 1.22);
        assert!(!grid.window().contains(behind));
        assert_eq!(drive.layer.get(behind), None);
        let here = grid.cell_of(drive.x - 1.0, 1.22);
        assert_eq!(
            drive.layer.get(here).unwrap().leading,
            Some(ObjectType::Wall)
        );
    }

    #[test]
    fn confidences_rise_and_fall_linearly_and_clamp() {
        let grid = Grid::new(0.05, 8);
        let mut layer = TypeLayer::new(TypeModel::default(), &grid);
        let c = CellIndex::new(-3, 5);
        assert_eq!(layer.get(c), None);
        layer.apply(c, Some(ObjectType::Pole));
        let one = layer.get(c).unwrap();
        assert_eq!(one.leading, None, "0.25 is below the threshold");
        assert_eq!(one.confidence_of(ObjectType::Pole), 0.25);
        for _ in 0..5 {
            layer.apply(c, Some(ObjectType::Pole));
        }
        let full = layer.get(c).unwrap();
        assert_eq!(
            (full.leading, full.confidence),
            (Some(ObjectType::Pole), 1.0)
        );
        layer.apply(c, Some(ObjectType::Wall));
        let next = layer.get(c).unwrap();
        assert!((next.confidence_of(ObjectType::Pole) - 0.9).abs() < 1e-6);
        assert_eq!(next.confidence_of(ObjectType::Wall), 0.25);
        assert_eq!(next.confidence_of(ObjectType::Table), 0.0);
        // A cell 8 away shares the slot: it starts afresh, and the first is gone.
        let other = CellIndex::new(5, 13);
        layer.apply(other, Some(ObjectType::Table));
        assert_eq!(layer.get(c), None);
        assert_eq!(
            layer.get(other).unwrap().confidence_of(ObjectType::Pole),
            0.0
        );
    }

    #[test]
    fn types_list_in_order_with_their_names() {
        for (i, t) in ObjectType::ALL.into_iter().enumerate() {
            assert_eq!(t.index(), i);
            assert_eq!(ObjectType::from_index(i), Some(t));
        }
        assert_eq!(ObjectType::from_index(TYPE_COUNT), None);
        assert_eq!(ObjectType::WallOverhang.to_string(), "wall_overhang");
    }
}
