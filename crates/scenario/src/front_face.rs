//! An obstacle's front face, and whether it is in plain view.
//!
//! A hazard footprint's *boundary* is its cells with a side on no other
//! cell of it; a side *faces* a point when the point lies beyond the
//! side's line, outside the footprint. The *front face* as seen from the
//! robot is the boundary cells with a side facing the robot's reference
//! point: for a box straight ahead, its near row; seen from beside, its
//! near row and the side nearer the robot; for a hole in the floor, its
//! edge nearest the robot. The face is *in plain view* when a run of its
//! cells, consecutive in bearing from the robot, holds at least
//! [`FRONT_FACE_SHARE`] of them and every cell of the run is swept and
//! marked (a lethal or drop-off cell among the 3 × 3 around it): most of
//! the obstacle's width as the robot sees it, unbroken. A table's leg
//! marks a cell or two of its top's near edge, and two legs two short
//! runs: neither is the face.

use map::CellIndex;
use scan::Pose2;

use crate::cells::CellSet;
use crate::judge::MapView;

/// The least share of the front face's cells one unbroken run of swept,
/// marked cells must hold for the face to be in plain view: three
/// quarters, most of the obstacle's width.
pub const FRONT_FACE_SHARE: f64 = 0.75;

/// The four sides of a cell, as the step to the neighbour across each.
const SIDES: [(i64, i64); 4] = [(1, 0), (-1, 0), (0, 1), (0, -1)];

/// A boundary cell of a footprint and which of its four sides (+x, −x,
/// +y, −y) are open (on no cell of the footprint), as bits.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct BoundaryCell {
    cell: CellIndex,
    open_sides: u8,
}

/// The boundary of the footprint `cells` (in their order, each once).
pub fn boundary_of(cells: &[CellIndex]) -> Vec<BoundaryCell> {
    let Some(first) = cells.first() else {
        return Vec::new();
    };
    let (mut lo, mut hi) = (*first, *first);
    for c in cells {
        (lo.x, lo.y) = (lo.x.min(c.x), lo.y.min(c.y));
        (hi.x, hi.y) = (hi.x.max(c.x), hi.y.max(c.y));
    }
    let mut members = CellSet::of_cells(lo, hi);
    let fresh: Vec<bool> = cells.iter().map(|&c| members.insert(c)).collect();
    cells
        .iter()
        .zip(fresh)
        .filter(|&(_, fresh)| fresh)
        .filter_map(|(&cell, _)| {
            let open_sides = SIDES
                .iter()
                .enumerate()
                .filter(|(_, (dx, dy))| !members.contains(CellIndex::new(cell.x + dx, cell.y + dy)))
                .fold(0u8, |bits, (k, _)| bits | (1 << k));
            (open_sides != 0).then_some(BoundaryCell { cell, open_sides })
        })
        .collect()
}

/// Whether a side of `b` faces the point `p`: `p` lies beyond the side's
/// line, on the open side.
fn faces(b: &BoundaryCell, p: [f64; 2], res: f64) -> bool {
    let (x, y) = b.cell.centre(res);
    SIDES.iter().enumerate().any(|(k, &(dx, dy))| {
        let (dx, dy) = (dx as f64, dy as f64);
        b.open_sides & (1 << k) != 0
            && (p[0] - x - 0.5 * res * dx) * dx + (p[1] - y - 0.5 * res * dy) * dy > 0.0
    })
}

/// Whether a lethal or drop-off cell lies among the 3 × 3 around `c`.
fn marked_near(grid: &dyn MapView, c: CellIndex) -> bool {
    (-1..=1).any(|dx| {
        (-1..=1).any(|dy| {
            let n = CellIndex::new(c.x + dx, c.y + dy);
            grid.is_lethal(n) || grid.is_drop_off(n)
        })
    })
}

/// Whether the front face of the footprint whose boundary is `boundary`
/// is in plain view from a robot at `robot` (see the module's
/// documentation): swept (`swept`) and marked in `grid`, unbroken, over
/// at least [`FRONT_FACE_SHARE`] of it.
pub fn in_plain_view(
    boundary: &[BoundaryCell],
    robot: &Pose2,
    swept: &CellSet,
    grid: &dyn MapView,
    res: f64,
) -> bool {
    let eye = [robot.x, robot.y];
    if !(eye[0].is_finite() && eye[1].is_finite()) {
        return false;
    }
    let face: Vec<CellIndex> = boundary
        .iter()
        .filter(|b| faces(b, eye, res))
        .map(|b| b.cell)
        .collect();
    let needed = (FRONT_FACE_SHARE * face.len() as f64).ceil() as usize;
    let in_view = |c: CellIndex| swept.contains(c) && marked_near(grid, c);
    // Most cells cannot be in one run unless they are in view at all.
    if face.is_empty() || face.iter().filter(|&&c| in_view(c)).count() < needed {
        return false;
    }
    longest_run_in_bearing(&face, eye, res, in_view) >= needed
}

/// The most cells of `face`, consecutive in bearing from `eye`, that are
/// all `in_view`. Bearings are taken from the direction to the face's
/// middle, so that a face never straddles the turn from −π to π; cells of
/// equal bearing are ordered by their index, so the order never depends
/// on the footprint's.
fn longest_run_in_bearing(
    face: &[CellIndex],
    eye: [f64; 2],
    res: f64,
    in_view: impl Fn(CellIndex) -> bool,
) -> usize {
    let n = face.len() as f64;
    let (sx, sy) = face.iter().fold((0.0, 0.0), |(sx, sy), c| {
        let (x, y) = c.centre(res);
        (sx + x / n, sy + y / n)
    });
    let middle = (sy - eye[1]).atan2(sx - eye[0]);
    let mut by_bearing: Vec<(f64, CellIndex)> = face
        .iter()
        .map(|&c| {
            let (x, y) = c.centre(res);
            let bearing = (y - eye[1]).atan2(x - eye[0]) - middle;
            (bearing.sin().atan2(bearing.cos()), c)
        })
        .collect();
    by_bearing.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    let (mut longest, mut run) = (0, 0);
    for &(_, c) in &by_bearing {
        run = if in_view(c) { run + 1 } else { 0 };
        longest = longest.max(run);
    }
    longest
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A map whose lethal cells are a given list.
    struct Lethal(Vec<CellIndex>);

    impl MapView for Lethal {
        fn is_lethal(&self, c: CellIndex) -> bool {
            self.0.contains(&c)
        }
        fn cell_state(&self, c: CellIndex) -> Option<(bool, f64)> {
            Some((self.is_lethal(c), 0.0))
        }
        fn for_each_known(&self, _: &mut dyn FnMut(CellIndex, bool, f64)) {}
    }

    /// A 10 × 4 block of cells, x 10..=19 (along the robot's way), y 0..=3.
    fn block() -> Vec<CellIndex> {
        (10..20)
            .flat_map(|x| (0..4).map(move |y| CellIndex::new(x, y)))
            .collect()
    }

    fn swept_all(cells: &[CellIndex]) -> CellSet {
        let mut set = CellSet::of_cells(CellIndex::new(0, -10), CellIndex::new(40, 10));
        for &c in cells {
            set.insert(c);
        }
        set
    }

    #[test]
    fn the_boundary_of_a_block_is_its_ring() {
        let ring = boundary_of(&block());
        // 10 × 4 cells, of which the inner 8 × 2 have no open side.
        assert_eq!(ring.len(), 40 - 16);
    }

    #[test]
    fn the_face_is_the_near_row_and_a_leg_is_not_it() {
        let (cells, res) = (block(), 1.0);
        let boundary = boundary_of(&cells);
        let swept = swept_all(&cells);
        // Straight ahead of the block's middle (y = 2), the near column
        // x = 10 faces the robot: four cells.
        let robot = Pose2::new(2.0, 2.0, 0.0);
        let near: Vec<CellIndex> = (0..4).map(|y| CellIndex::new(10, y)).collect();
        assert!(in_plain_view(&boundary, &robot, &swept, &Lethal(near), res));
        // One leg at the corner (10, 0) marks (10, 0) and, one cell away,
        // (10, 1): two of four, short of three quarters.
        let leg = Lethal(vec![CellIndex::new(10, 0)]);
        assert!(!in_plain_view(&boundary, &robot, &swept, &leg, res));
        // Marked but not swept: not in view.
        let unswept = swept_all(&[]);
        let near = Lethal((0..4).map(|y| CellIndex::new(10, y)).collect());
        assert!(!in_plain_view(&boundary, &robot, &unswept, &near, res));
    }

    #[test]
    fn a_robot_with_no_position_sees_no_face() {
        let cells = block();
        let robot = Pose2::new(f64::NAN, 0.0, 0.0);
        let map = Lethal(cells.clone());
        assert!(!in_plain_view(
            &boundary_of(&cells),
            &robot,
            &swept_all(&cells),
            &map,
            1.0
        ));
        assert!(boundary_of(&[]).is_empty());
    }
}
