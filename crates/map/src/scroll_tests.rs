//! The scrolling grid against an unbounded reference map fed the same
//! updates: inside the window the two must agree cell for cell.

use std::collections::HashMap;

use proptest::prelude::*;
use scan::{Beam, Motion, Mount, Pose2, Reading, Scan, StampedPose, Units, Variant};

use crate::cell::Cell;
use crate::config::MapConfig;
use crate::grid::{CellIndex, CellRect, CellStore, Grid};
use crate::mapper::Fusion;
use crate::traverse::traverse;

/// An unbounded map: a hash map of cells. It forgets the cells that leave
/// the window and refuses updates outside it, as the product's contract
/// says the ring buffer must, but by the most direct means.
struct Reference {
    res: f64,
    n: usize,
    min: CellIndex,
    cells: HashMap<CellIndex, Cell>,
    /// The cells the scan being fused reached, in the order first reached.
    reached: Vec<CellIndex>,
    /// The cells its beams ended in, in order.
    ended: Vec<CellIndex>,
}

impl Reference {
    fn reach(&mut self, c: CellIndex) {
        if !self.reached.contains(&c) {
            self.reached.push(c);
        }
    }
}

impl CellStore for Reference {
    fn resolution_m(&self) -> f64 {
        self.res
    }
    /// Writes the time at once (the grid does at the end of the scan) and
    /// looks up every cell.
    fn walk(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        _beam: u32,
        t_s: f64,
        mut pass: impl FnMut(&mut Cell, f64, f64),
    ) -> usize {
        let mut reached = Vec::new();
        let visited = traverse(self.res, self.window(), a, b, |c, t_in, t_out| {
            reached.push(c);
            let cell = self.cells.entry(c).or_default();
            cell.last_seen_s = t_s;
            if cell.has_spans() {
                pass(cell, t_in, t_out);
            }
        });
        for c in reached {
            self.reach(c);
        }
        visited
    }
    fn end_in(&mut self, c: CellIndex, _beam: u32, t_s: f64, f: impl FnOnce(&mut Cell)) -> bool {
        let inside = self.window().contains(c);
        if inside {
            self.reach(c);
            self.ended.push(c);
            let cell = self.cells.entry(c).or_default();
            cell.last_seen_s = t_s;
            f(cell);
        }
        inside
    }
    fn end_scan(&mut self, _beams: &[Beam]) {
        self.reached.clear();
        self.ended.clear();
    }
    fn ended_cells(&self, out: &mut Vec<CellIndex>) {
        out.clear();
        out.extend_from_slice(&self.ended);
    }
    fn cell(&self, c: CellIndex) -> Option<&Cell> {
        self.cells.get(&c)
    }
    fn touch(&mut self, c: CellIndex, _beam: u32, t_s: f64) -> Option<&mut Cell> {
        if !self.window().contains(c) {
            return None;
        }
        let first = !self.reached.contains(&c);
        self.reach(c);
        let cell = self.cells.entry(c).or_default();
        if first {
            cell.last_seen_s = t_s;
        }
        Some(cell)
    }
    fn scroll_to(&mut self, centre: CellIndex) -> usize {
        let half = (self.n / 2) as i64;
        self.min = CellIndex::new(centre.x - half, centre.y - half);
        let window = self.window();
        let before = self.cells.len();
        self.cells.retain(|c, _| window.contains(*c));
        before - self.cells.len()
    }
}

impl Reference {
    fn window(&self) -> CellRect {
        CellRect {
            min: self.min,
            width: self.n,
            height: self.n,
        }
    }

    fn centre(&self) -> CellIndex {
        let half = (self.n / 2) as i64;
        CellIndex::new(self.min.x + half, self.min.y + half)
    }
}

fn scan_of(index: u64, start: Pose2, end: Pose2, beams: &[(f64, f64, u8)]) -> Scan {
    let t0 = index as f64 * 0.03;
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
    scan.reset(index, Variant::FOV180_RES1, Units::Mm, t0);
    scan.motion = Motion {
        start: StampedPose {
            t_s: t0,
            pose: start,
        },
        end: StampedPose {
            t_s: t0 + 0.03,
            pose: end,
        },
    };
    for &(angle, range, kind) in beams {
        let reading = match kind % 8 {
            0 => Reading::NoEcho,
            1 => Reading::Invalid,
            _ => Reading::Range(range),
        };
        scan.beams.push(Beam {
            angle_rad: angle,
            t_s: t0 + 0.03 * angle / std::f64::consts::PI,
            reading,
        });
    }
    scan
}

fn step() -> impl Strategy<Value = (f64, f64, f64, bool)> {
    // Mostly a random walk of up to 0.4 m, now and then a jump of up to 12 m.
    (
        -0.4..0.4f64,
        -0.4..0.4f64,
        -0.5..0.5f64,
        prop::bool::weighted(0.08),
    )
}

fn beams() -> impl Strategy<Value = Vec<(f64, f64, u8)>> {
    prop::collection::vec(
        (0.0..std::f64::consts::PI, 0.05..5.0f64, any::<u8>()),
        0..40,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn the_scrolled_map_equals_an_unbounded_reference_inside_the_window(
        odd in any::<bool>(),
        tilt_deg in 0.0..35.0f64,
        height in 0.3..1.5f64,
        path in prop::collection::vec((step(), beams()), 1..40),
    ) {
        let config = MapConfig { resolution_m: 0.1, size_m: if odd { 2.1 } else { 2.0 }, ..MapConfig::default() };
        let config = config.validated().unwrap();
        let n = config.cells_per_side();
        let mount = Mount::from_tilt_height_deg(tilt_deg, height).unwrap();
        let fusion = Fusion::new(&config, &mount);
        let mut grid = Grid::new(0.1, n);
        let mut reference = Reference { res: 0.1, n, min: CellIndex::default(), cells: HashMap::new(), reached: Vec::new(), ended: Vec::new() };
        let mut pose = Pose2::default();
        for (i, ((dx, dy, dyaw, jump), beams)) in path.into_iter().enumerate() {
            let scale = if jump { 30.0 } else { 1.0 };
            let next = Pose2::new(pose.x + dx * scale, pose.y + dy * scale, pose.yaw + dyaw);
            let scan = scan_of(i as u64, pose, next, &beams);
            pose = next;
            let a = fusion.fuse_scan(&mut grid, &scan, (0.0, None));
            let b = fusion.fuse_scan(&mut reference, &scan, (0.0, None));
            prop_assert_eq!(a.cells_traversed, b.cells_traversed);
            prop_assert_eq!(grid.centre(), reference.centre());
            let blank = Cell::default();
            for (c, cell) in grid.cells() {
                let expected = reference.cells.get(&c).unwrap_or(&blank);
                prop_assert!(cell == expected, "scan {i}, cell {c:?}: {cell:?} vs {expected:?}");
            }
        }
    }
}

/// Content in every cell, so that resets show.
fn filled(n: usize) -> Grid {
    let mut grid = Grid::new(1.0, n);
    grid.scroll_to(CellIndex::new(0, 0));
    for c in grid.window().iter() {
        grid.cell_mut(c).unwrap().last_seen_s = (c.x * 1000 + c.y) as f64;
    }
    grid
}

#[test]
fn a_move_by_whole_cells_resets_only_the_entering_rows_and_columns() {
    for n in [7usize, 8] {
        let mut grid = filled(n);
        let old = grid.window();
        let moved = grid.scroll_to(CellIndex::new(2, -1));
        // Two columns of n cells enter, and one row of the n − 2 cells not in them.
        assert_eq!(moved, 2 * n + (n - 2));
        let new = grid.window();
        assert_eq!(new.min, CellIndex::new(old.min.x + 2, old.min.y - 1));
        for (c, cell) in grid.cells() {
            if old.contains(c) {
                assert_eq!(cell.last_seen_s, (c.x * 1000 + c.y) as f64, "{c:?} kept");
            } else {
                assert_eq!(*cell, Cell::default(), "{c:?} entered");
            }
        }
        assert_eq!(grid.capacity(), n * n);
    }
}

#[test]
fn a_jump_larger_than_the_window_resets_every_cell_once() {
    let mut grid = filled(9);
    assert_eq!(grid.scroll_to(CellIndex::new(9, 0)), 81);
    assert!(grid.cells().all(|(_, c)| *c == Cell::default()));
    assert_eq!(grid.centre(), CellIndex::new(9, 0));
    // Staying put resets nothing.
    assert_eq!(grid.scroll_to(CellIndex::new(9, 0)), 0);
    assert_eq!(grid.capacity(), 81);
}

#[test]
fn world_cells_are_floored_and_their_centres_lie_inside() {
    let grid = Grid::new(0.05, 320);
    assert_eq!(grid.cell_of(0.0, -0.0001), CellIndex::new(0, -1));
    assert_eq!(grid.cell_of(-0.05, 0.0999), CellIndex::new(-1, 1));
    let (x, y) = grid.cell_center(CellIndex::new(-1, 2));
    assert!((x + 0.025).abs() < 1e-12 && (y - 0.125).abs() < 1e-12);
    assert_eq!(grid.window().min, CellIndex::new(-160, -160));
    assert_eq!(grid.centre(), CellIndex::new(0, 0));
    assert!(grid.get(CellIndex::new(159, -160)).is_some());
    assert!(grid.get(CellIndex::new(160, 0)).is_none());
}
