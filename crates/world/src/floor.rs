//! The floor: the ground floor at z = 0 over the world's bounds, patches
//! laid over it at their own heights and slopes (levels, ramps, steps,
//! thresholds), and the drop-offs' holes cut through all of them.
//!
//! Where patches overlap, the one declared later lies on top. The floor
//! is built as solids: each piece of the plane (a trapezoid of
//! [`polygon::trapezoids`]) stands from its surface down to one common
//! bottom below every surface, so that a step up shows its riser and a
//! ramp its sides to the scanner.

use nalgebra::Point3;

use crate::file::FLOOR_THICKNESS_M;
use crate::polygon::{self, Point, Trapezoid};
use crate::{MaterialIndex, ObstacleIndex, Part};

/// A plane over the floor: z = `z0_m` + `gradient` · (x, y).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Plane {
    /// Height at x = y = 0, metres.
    pub z0_m: f64,
    /// Rise per metre along x and along y.
    pub gradient: [f64; 2],
}

impl Plane {
    /// A level plane at `z_m`.
    pub const fn level(z_m: f64) -> Plane {
        Plane {
            z0_m: z_m,
            gradient: [0.0, 0.0],
        }
    }

    /// The plane rising at `slope_rad` toward the yaw `uphill_rad`, at
    /// `z_m` where `outline` is lowest (the foot of a ramp).
    pub(crate) fn sloped(outline: &[Point], z_m: f64, slope_rad: f64, uphill_rad: f64) -> Plane {
        let (s, u) = (slope_rad.tan(), [uphill_rad.cos(), uphill_rad.sin()]);
        let gradient = if s == 0.0 {
            [0.0, 0.0]
        } else {
            [s * u[0], s * u[1]]
        };
        let foot = outline
            .iter()
            .map(|p| gradient[0] * p[0] + gradient[1] * p[1])
            .fold(f64::INFINITY, f64::min);
        Plane {
            z0_m: z_m - if foot.is_finite() { foot } else { 0.0 },
            gradient,
        }
    }

    /// The height at (x, y), metres.
    pub fn z_at(&self, p: [f64; 2]) -> f64 {
        self.z0_m + self.gradient[0] * p[0] + self.gradient[1] * p[1]
    }

    /// The steepest slope, radians.
    pub fn slope_rad(&self) -> f64 {
        self.gradient[0].hypot(self.gradient[1]).atan()
    }

    fn is_level(&self) -> bool {
        self.gradient == [0.0, 0.0]
    }
}

/// A patch of floor: a polygon on a plane, over whatever lies beneath.
#[derive(Clone, Debug, PartialEq)]
pub struct FloorPatch {
    /// Its id, as an obstacle's.
    pub id: String,
    /// Its outline in plan, metres.
    pub outline: Vec<[f64; 2]>,
    /// The plane its surface lies on.
    pub plane: Plane,
    /// Its surface's material.
    pub material: MaterialIndex,
    /// The obstacle that stands for it (its parts are the patch's solids).
    pub obstacle: ObstacleIndex,
}

/// The floor under a point.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct FloorPoint {
    /// The surface's height, metres.
    pub z_m: f64,
    /// Its rise per metre along x and y.
    pub gradient: [f64; 2],
    /// The patch's obstacle, or `None` on the ground floor.
    pub patch: Option<ObstacleIndex>,
}

/// The whole floor. See the module documentation.
#[derive(Clone, Debug, PartialEq)]
pub struct Floor {
    pub(crate) bounds: ([f64; 2], [f64; 2]),
    pub(crate) material: MaterialIndex,
    pub(crate) patches: Vec<FloorPatch>,
    pub(crate) holes: Vec<Vec<[f64; 2]>>,
}

/// What covers a piece of the plane: the ground floor, or patch `k`.
type Owner = Option<usize>;

impl Floor {
    /// The floor under (x, y): `None` in a hole or beyond every floor.
    pub fn at(&self, x: f64, y: f64) -> Option<FloorPoint> {
        self.owner_at([x, y]).map(|owner| match owner {
            Some(k) => {
                let patch = &self.patches[k];
                FloorPoint {
                    z_m: patch.plane.z_at([x, y]),
                    gradient: patch.plane.gradient,
                    patch: Some(patch.obstacle),
                }
            }
            None => FloorPoint {
                z_m: 0.0,
                gradient: [0.0, 0.0],
                patch: None,
            },
        })
    }

    /// The patches, in the order they were declared (later ones on top).
    pub fn patches(&self) -> &[FloorPatch] {
        &self.patches
    }

    /// The holes' outlines.
    pub fn holes(&self) -> &[Vec<[f64; 2]>] {
        &self.holes
    }

    /// The ground floor's bounds: (min, max) in x and y, metres.
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        self.bounds
    }

    /// The bottom of the floor's solids: below every surface, metres.
    pub fn bottom_z(&self) -> f64 {
        let lowest = self
            .patches
            .iter()
            .flat_map(|p| p.outline.iter().map(|q| p.plane.z_at(*q)))
            .fold(0.0f64, f64::min);
        lowest - FLOOR_THICKNESS_M
    }

    fn owner_at(&self, p: Point) -> Option<Owner> {
        if self.holes.iter().any(|h| polygon::contains(h, p)) {
            return None;
        }
        if let Some(k) = (0..self.patches.len())
            .rev()
            .find(|&k| polygon::contains(&self.patches[k].outline, p))
        {
            return Some(Some(k));
        }
        let (lo, hi) = self.bounds;
        let on_ground = (lo[0]..=hi[0]).contains(&p[0]) && (lo[1]..=hi[1]).contains(&p[1]);
        on_ground.then_some(None)
    }

    /// The floor's solids: the ground floor's parts, then each patch's.
    pub(crate) fn solids(&self) -> (Vec<Part>, Vec<Vec<Part>>) {
        let (lo, hi) = self.bounds;
        let ground = [lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]];
        let mut outlines: Vec<&[Point]> = vec![&ground];
        outlines.extend(self.patches.iter().map(|p| &p.outline[..]));
        outlines.extend(self.holes.iter().map(|h| &h[..]));
        let pieces = polygon::trapezoids(&outlines, |p| self.owner_at(p));
        let bottom = self.bottom_z();
        let mut ground_parts = Vec::new();
        let mut patch_parts = vec![Vec::new(); self.patches.len()];
        for piece in &pieces {
            let (plane, material, out) = match piece.owner {
                None => (Plane::level(0.0), self.material, &mut ground_parts),
                Some(k) => (
                    self.patches[k].plane,
                    self.patches[k].material,
                    &mut patch_parts[k],
                ),
            };
            out.extend(piece_solid(piece, &plane, bottom, material));
        }
        (ground_parts, patch_parts)
    }
}

/// A level slab over `outline` from `bottom` to `top` (a polygonal table
/// top): boxes where its pieces are rectangles, triangles elsewhere.
pub(crate) fn prism(
    outline: &[Point],
    bottom: f64,
    top: f64,
    material: MaterialIndex,
) -> Vec<Part> {
    polygon::trapezoids(&[outline], |p| {
        polygon::contains(outline, p).then_some(None)
    })
    .iter()
    .flat_map(|piece| piece_solid(piece, &Plane::level(top), bottom, material))
    .collect()
}

/// One piece's solid from its surface on `plane` down to `bottom`: a box
/// when it is a level rectangle, else triangles (its top, its bottom and
/// its four sides).
fn piece_solid(
    piece: &Trapezoid<Owner>,
    plane: &Plane,
    bottom: f64,
    material: MaterialIndex,
) -> Vec<Part> {
    if plane.is_level() && piece.is_rectangle() {
        return vec![Part::aabb_box(
            [piece.x[0], piece.lo[0], bottom],
            [piece.x[1], piece.hi[0], plane.z_at([0.0, 0.0])],
            material,
        )];
    }
    let corners = piece.corners();
    let top = corners.map(|c| Point3::new(c[0], c[1], plane.z_at(c)));
    let low = corners.map(|c| Point3::new(c[0], c[1], bottom));
    let mut triangles = vec![
        [top[0], top[1], top[2]],
        [top[0], top[2], top[3]],
        [low[0], low[2], low[1]],
        [low[0], low[3], low[2]],
    ];
    for i in 0..4 {
        let j = (i + 1) % 4;
        triangles.push([top[i], low[i], low[j]]);
        triangles.push([top[i], low[j], top[j]]);
    }
    triangles
        .into_iter()
        .filter(|t| (t[1] - t[0]).cross(&(t[2] - t[0])).norm() > 1e-12)
        .map(|t| Part::triangle(t, material))
        .collect()
}
