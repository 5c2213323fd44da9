//! The plain input types the renderer draws.
//!
//! Everything here is owned data with public fields, in SI units and world
//! coordinates (REP 103: x forward, y left, z up, z = 0 the floor). Adapters
//! from the mapping, world and scenario crates fill these in; the renderer
//! knows nothing else.

use crate::error::RenderError;

/// What the mapper decided a cell is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum CellClass {
    /// Seen, but not (yet) classified.
    #[default]
    Unknown,
    /// Traversable floor.
    Floor,
    /// Something standing on the floor that the robot cannot cross.
    Obstacle,
    /// Something above the floor with floor seen below it (a table top).
    Overhang,
    /// The floor falls away (a stair down, a ramp edge, a hole).
    DropOff,
}

/// One grid cell as the mapper holds it.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Cell {
    /// Whether any beam ever told the mapper something about this cell.
    /// A cell with `known == false` is drawn in the unknown colour whatever
    /// its other fields say.
    pub known: bool,
    /// The geometric class.
    pub class: CellClass,
    /// The highest sensed elevation in the cell, metres above the floor
    /// (negative for a drop-off). The 3D view extrudes the cell to this
    /// height; the top view shades obstacles by it.
    pub elevation_m: f32,
    /// Whether the cost layer calls this cell lethal.
    pub lethal: bool,
    /// The cell's object type, as an index into [`TopScene::type_names`]
    /// (drawn in [`Palette::types`](crate::Palette::types) under
    /// [`Colouring::ByType`](crate::Colouring::ByType)); `None` when the
    /// map says none.
    pub object_type: Option<u8>,
}

impl Cell {
    /// A cell no beam has reached.
    pub const UNSEEN: Cell = Cell {
        known: false,
        class: CellClass::Unknown,
        elevation_m: 0.0,
        lethal: false,
        object_type: None,
    };

    /// A sensed cell of the given class and elevation (lethal for obstacles).
    pub fn sensed(class: CellClass, elevation_m: f32) -> Cell {
        Cell {
            known: true,
            class,
            elevation_m,
            lethal: class == CellClass::Obstacle,
            object_type: None,
        }
    }
}

/// A rectangular window of the map, copied out row by row.
///
/// Cell `(col, row)` covers world x in
/// `[origin_x_m + col·res, origin_x_m + (col+1)·res)` and world y in
/// `[origin_y_m + row·res, origin_y_m + (row+1)·res)`; it is stored at
/// `cells[row * width + col]`. So `origin` is the world position of the
/// lower-left (minimum x, minimum y) corner of cell (0, 0), and rows run
/// along +y.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Grid {
    /// World x of the minimum-x edge of column 0, metres.
    pub origin_x_m: f64,
    /// World y of the minimum-y edge of row 0, metres.
    pub origin_y_m: f64,
    /// Edge length of a (square) cell, metres.
    pub resolution_m: f64,
    /// Number of columns (along world x).
    pub width: u32,
    /// Number of rows (along world y).
    pub height: u32,
    /// `width × height` cells, row-major, row 0 first.
    pub cells: Vec<Cell>,
}

impl Grid {
    /// A grid of unseen cells.
    pub fn unseen(
        origin_x_m: f64,
        origin_y_m: f64,
        resolution_m: f64,
        width: u32,
        height: u32,
    ) -> Grid {
        Grid {
            origin_x_m,
            origin_y_m,
            resolution_m,
            width,
            height,
            cells: vec![Cell::UNSEEN; width as usize * height as usize],
        }
    }

    /// The cell at `(col, row)`, if inside.
    pub fn get(&self, col: u32, row: u32) -> Option<&Cell> {
        if col < self.width && row < self.height {
            self.cells
                .get(row as usize * self.width as usize + col as usize)
        } else {
            None
        }
    }

    /// The cell at `(col, row)` for writing, if inside.
    pub fn get_mut(&mut self, col: u32, row: u32) -> Option<&mut Cell> {
        if col < self.width && row < self.height {
            self.cells
                .get_mut(row as usize * self.width as usize + col as usize)
        } else {
            None
        }
    }

    /// The `(col, row)` of the cell holding world point `(x, y)`, if inside.
    pub fn cell_at(&self, x_m: f64, y_m: f64) -> Option<(u32, u32)> {
        let col = ((x_m - self.origin_x_m) / self.resolution_m).floor();
        let row = ((y_m - self.origin_y_m) / self.resolution_m).floor();
        let inside =
            col >= 0.0 && row >= 0.0 && col < f64::from(self.width) && row < f64::from(self.height);
        inside.then_some((col as u32, row as u32))
    }

    /// World xy of the centre of cell `(col, row)`.
    pub fn cell_centre(&self, col: u32, row: u32) -> (f64, f64) {
        (
            self.origin_x_m + (f64::from(col) + 0.5) * self.resolution_m,
            self.origin_y_m + (f64::from(row) + 0.5) * self.resolution_m,
        )
    }

    /// World extent `(min_x, min_y, max_x, max_y)`.
    pub fn bounds(&self) -> (f64, f64, f64, f64) {
        (
            self.origin_x_m,
            self.origin_y_m,
            self.origin_x_m + f64::from(self.width) * self.resolution_m,
            self.origin_y_m + f64::from(self.height) * self.resolution_m,
        )
    }

    /// Checks the grid is drawable: positive finite resolution, finite
    /// origin, at least one cell, and exactly `width × height` cells.
    pub fn validate(&self) -> Result<(), RenderError> {
        let bad = |why: String| Err(RenderError::InvalidScene(format!("grid: {why}")));
        if !(self.resolution_m.is_finite() && self.resolution_m > 0.0) {
            return bad(format!(
                "resolution {} m is not a positive number",
                self.resolution_m
            ));
        }
        if !(self.origin_x_m.is_finite() && self.origin_y_m.is_finite()) {
            return bad(format!(
                "origin ({}, {}) is not finite",
                self.origin_x_m, self.origin_y_m
            ));
        }
        if self.width == 0 || self.height == 0 {
            return bad(format!("{} × {} cells is empty", self.width, self.height));
        }
        let expected = self.width as usize * self.height as usize;
        if self.cells.len() != expected {
            return bad(format!(
                "{} cells given for {} × {} = {expected}",
                self.cells.len(),
                self.width,
                self.height
            ));
        }
        Ok(())
    }
}

/// A planar pose in the world: position and heading.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pose {
    /// World x, metres.
    pub x_m: f64,
    /// World y, metres.
    pub y_m: f64,
    /// Heading, radians counter-clockwise from world +x.
    pub yaw_rad: f64,
}

impl Pose {
    /// Whether every field is finite.
    pub fn is_finite(&self) -> bool {
        self.x_m.is_finite() && self.y_m.is_finite() && self.yaw_rad.is_finite()
    }

    /// The world xy of a point given in the robot frame (x forward, y left).
    pub fn to_world(&self, forward_m: f64, left_m: f64) -> (f64, f64) {
        let (s, c) = self.yaw_rad.sin_cos();
        (
            self.x_m + c * forward_m - s * left_m,
            self.y_m + s * forward_m + c * left_m,
        )
    }
}

/// The robot's footprint: a rectangle in the robot frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// Extent along the robot's x (forward), metres.
    pub length_m: f64,
    /// Extent along the robot's y (left), metres.
    pub width_m: f64,
    /// How far the rectangle's centre lies ahead of the pose origin, metres
    /// (negative: behind it).
    pub offset_m: f64,
}

impl Default for Footprint {
    fn default() -> Footprint {
        Footprint {
            length_m: 0.6,
            width_m: 0.5,
            offset_m: 0.0,
        }
    }
}

impl Footprint {
    /// The four corners in world xy, counter-clockwise from rear right.
    pub fn corners(&self, pose: &Pose) -> [(f64, f64); 4] {
        let (hl, hw) = (self.length_m / 2.0, self.width_m / 2.0);
        let c = self.offset_m;
        [
            pose.to_world(c - hl, -hw),
            pose.to_world(c + hl, -hw),
            pose.to_world(c + hl, hw),
            pose.to_world(c - hl, hw),
        ]
    }

    fn is_valid(&self) -> bool {
        self.length_m.is_finite()
            && self.width_m.is_finite()
            && self.offset_m.is_finite()
            && self.length_m >= 0.0
            && self.width_m >= 0.0
    }
}

/// The robot: where it is and how big.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Robot {
    /// The pose of the vehicle frame.
    pub pose: Pose,
    /// Its footprint on the floor.
    pub footprint: Footprint,
}

impl Robot {
    pub(crate) fn validate(&self) -> Result<(), RenderError> {
        if !self.pose.is_finite() {
            return Err(RenderError::InvalidScene(format!(
                "robot pose {:?} is not finite",
                self.pose
            )));
        }
        if !self.footprint.is_valid() {
            return Err(RenderError::InvalidScene(format!(
                "robot footprint {:?} is not finite and non-negative",
                self.footprint
            )));
        }
        Ok(())
    }
}

/// A true obstacle's outline on the floor plane, drawn over the top view so
/// a reader sees what the map missed.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Outline {
    /// Short text drawn at the outline's centre (an id or a kind); empty for none.
    pub label: String,
    /// The polygon's corners in world xy, metres, in order; it is closed
    /// implicitly. Non-finite corners are skipped.
    pub points_xy: Vec<[f64; 2]>,
}

/// What the top view draws: the map seen from above at one moment.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TopScene {
    /// The map window.
    pub grid: Grid,
    /// The robot, drawn at the centre of the image.
    pub robot: Robot,
    /// True obstacle outlines to overlay (may be empty).
    pub outlines: Vec<Outline>,
    /// Scan points in world xy to overlay (may be empty); non-finite points are skipped.
    pub scan_points_xy: Vec<[f64; 2]>,
    /// A line of text drawn at the top of the image (e.g. the scenario and time).
    pub title: Option<String>,
    /// The path the robot was to drive, world xy (may be empty): a dashed line.
    pub planned_path_xy: Vec<[f64; 2]>,
    /// The path it drove, world xy (may be empty): a solid line.
    pub driven_path_xy: Vec<[f64; 2]>,
    /// Where it came to stand before an obstacle (may be empty): rings.
    pub stops_xy: Vec<[f64; 2]>,
    /// Where it collided (may be empty): crosses.
    pub collisions_xy: Vec<[f64; 2]>,
    /// The names of the cells' object types, by [`Cell::object_type`]
    /// (the legend's labels under [`Colouring::ByType`](crate::Colouring::ByType)).
    pub type_names: Vec<String>,
}

/// How one obstacle of the world looks in 3D: a triangle mesh.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ObstacleMesh {
    /// The obstacle's id in the world file (kept for the adapters; not drawn).
    pub id: String,
    /// Its kind ("table", "wall", …): obstacles of one kind share a colour,
    /// and the legend lists the kinds.
    pub kind: String,
    /// Vertex positions in world xyz, metres.
    pub positions: Vec<[f32; 3]>,
    /// Triangles as triples of indices into `positions`. Triangles with an
    /// index out of range are skipped.
    pub indices: Vec<[u32; 3]>,
}

impl ObstacleMesh {
    /// An axis-aligned box from its minimum and maximum corners.
    pub fn cuboid(id: &str, kind: &str, min: [f32; 3], max: [f32; 3]) -> ObstacleMesh {
        let corner = |i: usize| {
            [
                if i & 1 == 0 { min[0] } else { max[0] },
                if i & 2 == 0 { min[1] } else { max[1] },
                if i & 4 == 0 { min[2] } else { max[2] },
            ]
        };
        // Outward-facing, counter-clockwise seen from outside.
        let quads: [[u32; 4]; 6] = [
            [0, 2, 3, 1], // bottom (z min)
            [4, 5, 7, 6], // top
            [0, 1, 5, 4], // y min
            [2, 6, 7, 3], // y max
            [0, 4, 6, 2], // x min
            [1, 3, 7, 5], // x max
        ];
        ObstacleMesh {
            id: id.to_owned(),
            kind: kind.to_owned(),
            positions: (0..8).map(corner).collect(),
            indices: quads
                .iter()
                .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
                .collect(),
        }
    }
}

/// A perspective camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position, world xyz, metres.
    pub eye: [f64; 3],
    /// The point looked at, world xyz, metres.
    pub target: [f64; 3],
    /// Vertical field of view, radians.
    pub fov_y_rad: f64,
}

impl Camera {
    /// A camera `back_m` behind the robot and `up_m` above the floor,
    /// looking at the floor `ahead_m` in front of it, with a 55° vertical
    /// field of view.
    pub fn behind(pose: &Pose, back_m: f64, up_m: f64, ahead_m: f64) -> Camera {
        let (ex, ey) = pose.to_world(-back_m, 0.0);
        let (tx, ty) = pose.to_world(ahead_m, 0.0);
        Camera {
            eye: [ex, ey, up_m],
            target: [tx, ty, 0.0],
            fov_y_rad: 55f64.to_radians(),
        }
    }

    /// The default camera: 3 m behind and 2.5 m above the robot, looking
    /// at the floor 2.5 m ahead of it.
    pub fn default_for(pose: &Pose) -> Camera {
        Camera::behind(pose, 3.0, 2.5, 2.5)
    }

    pub(crate) fn validate(&self) -> Result<(), RenderError> {
        let finite = self.eye.iter().chain(&self.target).all(|v| v.is_finite());
        let d: f64 = (0..3).map(|i| (self.target[i] - self.eye[i]).powi(2)).sum();
        let fov_ok = self.fov_y_rad.is_finite() && self.fov_y_rad > 1e-3 && self.fov_y_rad < 3.1;
        if finite && d > 1e-12 && fov_ok {
            Ok(())
        } else {
            Err(RenderError::InvalidScene(format!(
                "camera {self:?}: needs finite, distinct eye and target and a field of view in (0, π)"
            )))
        }
    }
}

/// What the 3D view draws: the 2.5D map in perspective.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Scene3d {
    /// The map window; every cell becomes a column up to its elevation.
    pub grid: Grid,
    /// The robot, drawn as a box on its footprint.
    pub robot: Robot,
    /// The robot's height, metres (the box's height; 0 draws it flat).
    pub robot_height_m: f64,
    /// Scan points in world xyz (may be empty); non-finite points are skipped.
    pub scan_points: Vec<[f64; 3]>,
    /// The world's obstacles, drawn translucent or in outline (may be empty).
    pub obstacles: Vec<ObstacleMesh>,
    /// The camera; `None` uses [`Camera::default_for`] the robot's pose.
    pub camera: Option<Camera>,
    /// A line of text drawn at the top of the image.
    pub title: Option<String>,
}

/// One scan in its own plane, as the seed paper's figure 3 (left).
///
/// Beam angles follow the LMS 200: 0 is to the right, π/2 straight ahead
/// (drawn up), π to the left.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ScanPlot {
    /// Beam angles, radians.
    pub angles_rad: Vec<f64>,
    /// One range per angle, metres; `None` for no echo. Non-finite or
    /// negative ranges count as no echo.
    pub ranges_m: Vec<Option<f64>>,
    /// The outer range ring, metres; when not positive and finite the
    /// largest range given is used.
    pub max_range_m: f64,
    /// A line of text drawn at the top of the image.
    pub title: Option<String>,
}

impl ScanPlot {
    pub(crate) fn validate(&self) -> Result<(), RenderError> {
        if self.angles_rad.len() != self.ranges_m.len() {
            return Err(RenderError::InvalidScene(format!(
                "scan plot: {} angles but {} ranges",
                self.angles_rad.len(),
                self.ranges_m.len()
            )));
        }
        Ok(())
    }

    /// The echoes that can be drawn, as `(angle, range)`.
    pub(crate) fn echoes(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.angles_rad
            .iter()
            .zip(&self.ranges_m)
            .filter_map(|(&a, r)| match r {
                Some(r) if r.is_finite() && *r >= 0.0 && a.is_finite() => Some((a, *r)),
                _ => None,
            })
    }

    /// The angles of beams without an echo.
    pub(crate) fn misses(&self) -> impl Iterator<Item = f64> + '_ {
        self.angles_rad
            .iter()
            .zip(&self.ranges_m)
            .filter_map(|(&a, r)| match r {
                Some(r) if r.is_finite() && *r >= 0.0 => None,
                _ => a.is_finite().then_some(a),
            })
    }

    /// The radius of the outer ring.
    pub(crate) fn outer_range_m(&self) -> f64 {
        if self.max_range_m.is_finite() && self.max_range_m > 0.0 {
            return self.max_range_m;
        }
        let largest = self.echoes().map(|(_, r)| r).fold(0.0, f64::max);
        if largest > 0.0 { largest } else { 1.0 }
    }
}
