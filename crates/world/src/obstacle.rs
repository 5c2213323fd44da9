//! Obstacles: what the world holds, as declared in its file.

use crate::{Kind, Part, Walk};

/// Index into [`World::obstacles`](crate::World::obstacles).
pub type ObstacleIndex = u32;

/// One element of the world, with its ground truth.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Unique id (from the file; derived ids such as `"<door>.knob"` for
    /// parts that are obstacles of their own).
    pub id: String,
    /// What it is.
    pub kind: Kind,
    /// Its solid parts, in the world frame at t = 0. A drop-off's parts are
    /// its pit (side walls and bottom below the floor).
    pub parts: Vec<Part>,
    /// 1-based line of the `[[obstacle]]` that declared it.
    pub line: usize,
    /// 1-based column of that declaration.
    pub column: usize,
    /// For a walking person: the walk.
    pub walk: Option<Walk>,
    /// What it belongs to: a door's wall, a knob's door.
    pub attached_to: Option<ObstacleIndex>,
    /// For a drop-off: the hole in the floor.
    pub hole: Option<Hole>,
}

/// A drop-off's hole in the floor: a polygon and the depth of the pit
/// below it.
#[derive(Clone, Debug, PartialEq)]
pub struct Hole {
    /// Its outline, counter-clockwise, metres.
    pub outline: Vec<[f64; 2]>,
    /// Lower x, y corner of its bounding box, metres.
    pub min: [f64; 2],
    /// Upper x, y corner of its bounding box, metres.
    pub max: [f64; 2],
    /// Depth of the pit's bottom below the floor, metres (> 0).
    pub depth_m: f64,
}

impl Hole {
    /// How narrow it is at its narrowest, across, metres (for a concave
    /// outline, its convex hull's).
    pub fn narrowest_width_m(&self) -> f64 {
        crate::polygon::narrowest_width(&self.outline)
    }
}
