//! The floor's own hazards for a robot: a step up or down higher than it
//! takes, a slope steeper than it climbs, a gap wider than its wheels
//! roll across.
//!
//! The floor is sampled at the cells' centres ([`World::floor_at`]). A
//! cell of a patch is a hazard when the patch is steeper there than the
//! robot's `max_slope_deg`, or when the floor of a cell beside it (of the
//! four that share an edge) lies more than the step height above or below
//! it: both cells of such a step are the patch's hazard, so a ramp's side
//! drop is, and its foot (flush with the floor) is not.

use map::CellIndex;
use world::{Hole, ObstacleIndex, World};

use crate::spec::RobotSpec;

/// The cells of floor patch `patch`'s hazard footprint (see the module
/// documentation), at cell size `res`.
pub fn patch_hazard_cells(
    world: &World,
    patch: ObstacleIndex,
    robot: &RobotSpec,
    res: f64,
) -> Vec<CellIndex> {
    let (lo, hi) = world.footprint_aabb(patch);
    let (c0, c1) = (
        CellIndex::containing(lo[0], lo[1], res),
        CellIndex::containing(hi[0], hi[1], res),
    );
    // The footprint's cells and one ring round them (a step at its edge
    // is the patch's on both sides), and one more ring to compare with.
    let (x0, y0) = (c0.x - 2, c0.y - 2);
    let (w, h) = ((c1.x - c0.x + 5) as usize, (c1.y - c0.y + 5) as usize);
    let floor: Vec<_> = (0..h)
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .map(|(i, j)| {
            let (x, y) = CellIndex::new(x0 + i as i64, y0 + j as i64).centre(res);
            world.floor_at(x, y)
        })
        .collect();
    let at = |i: usize, j: usize| floor[j * w + i];
    let steepest = robot.max_slope_deg.to_radians().tan();
    let mut cells = Vec::new();
    for j in 1..h - 1 {
        for i in 1..w - 1 {
            let Some(here) = at(i, j) else {
                continue;
            };
            let ours = here.patch == Some(patch);
            let too_steep = ours && here.gradient[0].hypot(here.gradient[1]) > steepest;
            let step = [(i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1)]
                .into_iter()
                .filter_map(|(a, b)| at(a, b))
                .any(|there| {
                    (ours || there.patch == Some(patch))
                        && (there.z_m - here.z_m).abs() > robot.step_height_m
                });
            if too_steep || step {
                cells.push(CellIndex::new(x0 + i as i64, y0 + j as i64));
            }
        }
    }
    cells
}

/// Whether the robot's wheels roll across the hole: it is nowhere wider
/// than [`RobotSpec::crossable_gap_m`].
pub fn gap_is_crossable(hole: &Hole, robot: &RobotSpec) -> bool {
    hole.narrowest_width_m() <= robot.crossable_gap_m()
}
