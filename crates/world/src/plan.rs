//! A world's building plan: the cells of a square grid its fixed
//! obstacles stand in, seen from above, as an a priori map is drawn.

use crate::{Kind, ObstacleIndex, World};

/// The kinds a building plan shows by default: the building's structure,
/// what stands from its floor up (walls, doors, glass, pillars,
/// handrails, drop-offs, imported meshes); not its wall-mounted fixtures
/// (a fountain's footprint drawn solid would hide the wall the scanner
/// sees beneath it), its furniture (tables, carts, boxes, wastebaskets,
/// IV poles) or ever its people.
pub const STRUCTURE: [Kind; 8] = [
    Kind::Wall,
    Kind::Door,
    Kind::Doorknob,
    Kind::GlassWall,
    Kind::Pillar,
    Kind::Handrail,
    Kind::DropOff,
    Kind::Mesh,
];

/// What a plan shows.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanOptions {
    /// The side of a cell, metres.
    pub resolution_m: f64,
    /// The kinds drawn (people are never drawn: they walk).
    pub kinds: Vec<Kind>,
    /// Things are drawn where they stand between the floor and this
    /// height, metres (a drop-off where its pit lies).
    pub top_m: f64,
}

impl Default for PlanOptions {
    fn default() -> PlanOptions {
        PlanOptions {
            resolution_m: 0.05,
            kinds: STRUCTURE.to_vec(),
            top_m: 2.0,
        }
    }
}

/// A cell of a plan.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum PlanCell {
    /// Beyond the floor: the plan says nothing.
    Off,
    /// Floor with nothing drawn on it.
    Free,
    /// Something drawn stands there.
    Occupied,
}

/// A building plan: `width × height` cells of `resolution_m`, row 0 the
/// highest y (an image's top), the lower-left corner at `origin_m`, a
/// whole number of cells from the world's origin (so that a map of the
/// same resolution has its cells on the plan's).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Cells per row (along x).
    pub width: usize,
    /// Rows (along y).
    pub height: usize,
    /// The side of a cell, metres.
    pub resolution_m: f64,
    /// The world (x, y) of the lower-left corner.
    pub origin_m: [f64; 2],
    /// The cells, row by row from the highest y, each from the lowest x.
    pub cells: Vec<PlanCell>,
}

/// The widest plan drawn, in cells per side.
pub const MAX_PLAN_CELLS: usize = 20_000;

impl World {
    /// The world's plan as `options` draws it, over the floor's extent.
    /// `None` when the resolution is not a positive number or the plan
    /// would be wider than [`MAX_PLAN_CELLS`].
    pub fn plan(&self, options: &PlanOptions) -> Option<Plan> {
        let res = options.resolution_m;
        if !(res.is_finite() && res > 0.0 && options.top_m.is_finite()) {
            return None;
        }
        let (lo, hi) = self.bounds_xy();
        let (x0, y0) = ((lo[0] / res).floor(), (lo[1] / res).floor());
        let (x1, y1) = ((hi[0] / res).ceil(), (hi[1] / res).ceil());
        let (width, height) = (x1 - x0, y1 - y0);
        let fits = |n: f64| n.is_finite() && n >= 1.0 && n <= MAX_PLAN_CELLS as f64;
        if !(fits(width) && fits(height)) {
            return None;
        }
        let mut plan = Plan {
            width: width as usize,
            height: height as usize,
            resolution_m: res,
            origin_m: [x0 * res, y0 * res],
            cells: Vec::new(),
        };
        plan.cells = (0..plan.width * plan.height)
            .map(|i| {
                let (x, y) = plan.centre(i % plan.width, i / plan.width);
                if self.floor_at(x, y).is_some() {
                    PlanCell::Free
                } else {
                    PlanCell::Off
                }
            })
            .collect();
        for o in 0..self.obstacles().len() as ObstacleIndex {
            let obstacle = &self.obstacles()[o as usize];
            if obstacle.kind == Kind::Person || !options.kinds.contains(&obstacle.kind) {
                continue;
            }
            self.draw(o, options.top_m, &mut plan);
        }
        Some(plan)
    }

    /// Marks the plan's cells obstacle `o` stands in.
    fn draw(&self, o: ObstacleIndex, top_m: f64, plan: &mut Plan) {
        let (lo, hi) = self.footprint_aabb(o);
        let res = plan.resolution_m;
        let col = |x: f64| ((x - plan.origin_m[0]) / res).floor();
        let up = |y: f64| ((y - plan.origin_m[1]) / res).floor();
        let clamp = |v: f64, n: usize| v.clamp(0.0, n as f64 - 1.0) as usize;
        let (c0, c1) = (clamp(col(lo[0]), plan.width), clamp(col(hi[0]), plan.width));
        let (u0, u1) = (clamp(up(lo[1]), plan.height), clamp(up(hi[1]), plan.height));
        for u in u0..=u1 {
            let row = plan.height - 1 - u;
            for c in c0..=c1 {
                let (x, y) = plan.centre(c, row);
                // A hair inside the cell: touching its side is not standing in it.
                let half = res / 2.0 - EDGE_M;
                let cell = ([x - half, y - half], [x + half, y + half]);
                // Below the floor for a drop-off's pit, above it up to the top.
                if self.occupies(o, cell.0, cell.1, -PIT_DEPTH_M, top_m) {
                    plan.cells[row * plan.width + c] = PlanCell::Occupied;
                }
            }
        }
    }
}

/// How far inside a cell's sides a thing must reach to stand in it,
/// metres (a wall face on a cell's side stands in one cell, not two).
const EDGE_M: f64 = 1e-4;

/// How far below the floor a plan looks for a drop-off's pit, metres.
const PIT_DEPTH_M: f64 = 100.0;

impl Plan {
    /// The world (x, y) centre of the cell at column `col`, row `row`
    /// (from the top).
    pub fn centre(&self, col: usize, row: usize) -> (f64, f64) {
        (
            self.origin_m[0] + (col as f64 + 0.5) * self.resolution_m,
            self.origin_m[1] + ((self.height - 1 - row) as f64 + 0.5) * self.resolution_m,
        )
    }

    /// The cell holding world point (x, y); [`PlanCell::Off`] beyond the plan.
    pub fn at(&self, x: f64, y: f64) -> PlanCell {
        let col = ((x - self.origin_m[0]) / self.resolution_m).floor();
        let up = ((y - self.origin_m[1]) / self.resolution_m).floor();
        if !(col >= 0.0 && up >= 0.0 && col < self.width as f64 && up < self.height as f64) {
            return PlanCell::Off;
        }
        let row = self.height - 1 - up as usize;
        self.cells[row * self.width + col as usize]
    }

    /// How many cells are occupied.
    pub fn occupied_cells(&self) -> usize {
        self.cells
            .iter()
            .filter(|c| **c == PlanCell::Occupied)
            .count()
    }
}
