//! Line traversal over cells: a 2D DDA (Amanatides–Woo) over a segment's
//! xy trace. The mapper's hot path clips it to the grid's window
//! ([`traverse`]); [`for_each_cell_on_segment`] follows a whole segment,
//! end cell included.

use crate::grid::{CellIndex, CellRect};

/// The most cells [`for_each_cell_on_segment`] visits: a segment longer
/// than this many cells is cut.
pub const MAX_SEGMENT_CELLS: usize = 100_000;

/// Visits, in order, every cell of `window` that the segment `a → b`
/// crosses, from the cell of `a` up to but not including the cell of `b`,
/// calling `visit(cell, t_in, t_out)` with the segment parameters (0 at `a`,
/// 1 at `b`) at which the segment enters and leaves the cell. Returns the
/// number of cells visited. The points must be finite. (The grid walks
/// with its own cursor, [`traverse_with`]; the tests' stores use this.)
#[cfg(test)]
pub(crate) fn traverse(
    res: f64,
    window: CellRect,
    a: (f64, f64),
    b: (f64, f64),
    mut visit: impl FnMut(CellIndex, f64, f64),
) -> usize {
    traverse_with(
        res,
        window,
        a,
        b,
        |c| c,
        |c, _, t_in, t_out| visit(c, t_in, t_out),
    )
}

/// What a walk keeps track of besides its cell, stepping along with it:
/// the grid's slot of the cell, say, so that it is not worked out afresh
/// at every cell.
pub(crate) trait Cursor: Copy {
    /// One cell along x, by `step` (±1).
    fn step_x(&mut self, step: i64);
    /// One cell along y, by `step` (±1).
    fn step_y(&mut self, step: i64);
}

impl Cursor for CellIndex {
    fn step_x(&mut self, step: i64) {
        self.x += step;
    }
    fn step_y(&mut self, step: i64) {
        self.y += step;
    }
}

/// [`traverse`], with a cursor: `at(cell)` makes the cursor of the first
/// cell visited, and `visit(cell, cursor, t_in, t_out)` gets it at each.
// Always inlined: the mapper's visits then keep their state in registers.
#[inline(always)]
pub(crate) fn traverse_with<C: Cursor>(
    res: f64,
    window: CellRect,
    a: (f64, f64),
    b: (f64, f64),
    at: impl FnOnce(CellIndex) -> C,
    mut visit: impl FnMut(CellIndex, C, f64, f64),
) -> usize {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let Some(WindowedStart {
        t0,
        t1,
        end,
        cell: c,
    }) = windowed_start(res, window, a, b)
    else {
        return 0;
    };
    if c == end {
        return 0;
    }
    let mut walk = Walk::new(res, a, (dx, dy), c);
    let mut cursor = at(c);
    // Where to look again after a step along each axis (see `Stops`).
    let stops = Stops::new(window, walk.step, c, end);
    let mut stop = (stops.first.0, stops.first.1);
    // A segment crosses at most |Δx| + |Δy| + 1 cells of the window.
    let limit = window.width + window.height + 2;
    let mut t_in = t0;
    let mut visited = 0;
    while visited < limit {
        let along_x = walk.along_x();
        let next = walk.exit();
        let t_out = if next < t1 { next } else { t1 };
        visit(walk.cell, cursor, t_in, t_out);
        visited += 1;
        if t_out >= t1 {
            break;
        }
        t_in = walk.enter_next(along_x);
        let c = walk.cell;
        if along_x {
            cursor.step_x(walk.step.0);
            if c.x == stop.0 {
                if c.x == stops.out.0 || c == end {
                    break;
                }
                stop.0 = stops.out.0;
            }
        } else {
            cursor.step_y(walk.step.1);
            if c.y == stop.1 {
                if c.y == stops.out.1 || c == end {
                    break;
                }
                stop.1 = stops.out.1;
            }
        }
    }
    visited
}

/// Where a windowed walk must look again after a step along an axis: the
/// coordinate past the window's side it steps toward (it has left), or,
/// before that, the end cell's (it may have reached the end). A walk steps
/// by one cell at a time, always the same way along each axis, so it
/// reaches each of these once, and the end cell only with one of its
/// coordinates arriving.
struct Stops {
    /// Per axis, the coordinate past the window.
    out: (i64, i64),
    /// Per axis, the first coordinate to look again at.
    first: (i64, i64),
}

impl Stops {
    fn new(window: CellRect, step: (i64, i64), start: CellIndex, end: CellIndex) -> Stops {
        let max = window.max_exclusive();
        let axis = |step: i64, min: i64, max: i64, from: i64, to: i64| {
            let out = if step > 0 { max } else { min - 1 };
            // The end's coordinate, when the walk will arrive at it inside the window.
            let ahead = match step.signum() {
                1 => from < to && to < out,
                -1 => out < to && to < from,
                _ => false,
            };
            (out, if ahead { to } else { out })
        };
        let x = axis(step.0, window.min.x, max.x, start.x, end.x);
        let y = axis(step.1, window.min.y, max.y, start.y, end.y);
        Stops {
            out: (x.0, y.0),
            first: (x.1, y.1),
        }
    }
}

/// Calls `visit` for every cell (of side `res`) the segment from `a` to `b`
/// passes through, in order from the cell of `a` to the cell of `b`, both
/// included: exact cell crossings, no gaps at diagonal steps. Non-finite
/// input, or a cell size that is not positive, visits nothing; a segment
/// longer than [`MAX_SEGMENT_CELLS`] cells is cut there.
///
/// ```
/// use map::for_each_cell_on_segment;
///
/// // y = 0.05 + (x − 0.05)·0.13/0.3 meets y = 0.1 at x = 0.165, and x = 0.2 at y = 0.115.
/// let mut cells = Vec::new();
/// for_each_cell_on_segment(0.1, (0.05, 0.05), (0.35, 0.18), |c| cells.push((c.x, c.y)));
/// assert_eq!(cells, [(0, 0), (1, 0), (1, 1), (2, 1), (3, 1)]);
/// ```
pub fn for_each_cell_on_segment(
    res: f64,
    a: (f64, f64),
    b: (f64, f64),
    mut visit: impl FnMut(CellIndex),
) {
    if !([a.0, a.1, b.0, b.1].iter().all(|v| v.is_finite()) && res > 0.0) {
        return;
    }
    let end = CellIndex::containing(b.0, b.1, res);
    let mut walk = Walk::new(
        res,
        a,
        (b.0 - a.0, b.1 - a.1),
        CellIndex::containing(a.0, a.1, res),
    );
    for _ in 0..MAX_SEGMENT_CELLS {
        visit(walk.cell);
        // Past the end (when rounding put `b` in a neighbour of `end`) or at it.
        if walk.cell == end || walk.exit() > 1.0 {
            return;
        }
        walk.advance();
    }
}

/// [`for_each_cell_on_segment`] over a rectangle of cells: visits the same
/// cells in the same order, but only those inside `rect`, each as its
/// row-major index in it (`dy · width + dx`), stepped along with the walk
/// rather than worked out at every cell: what a bitmap over the rectangle
/// needs.
pub fn for_each_index_on_segment(
    res: f64,
    a: (f64, f64),
    b: (f64, f64),
    rect: CellRect,
    mut visit: impl FnMut(usize),
) {
    if !([a.0, a.1, b.0, b.1].iter().all(|v| v.is_finite()) && res > 0.0) {
        return;
    }
    let end = CellIndex::containing(b.0, b.1, res);
    let start = CellIndex::containing(a.0, a.1, res);
    let walk = Walk::new(res, a, (b.0 - a.0, b.1 - a.1), start);
    let (width, height) = (rect.width as i64, rect.height as i64);
    let (mut dx, mut dy) = (
        start.x.wrapping_sub(rect.min.x),
        start.y.wrapping_sub(rect.min.y),
    );
    let (end_dx, end_dy) = (
        end.x.wrapping_sub(rect.min.x),
        end.y.wrapping_sub(rect.min.y),
    );
    let mut index = dy.wrapping_mul(width).wrapping_add(dx);
    let (step_x, step_y) = walk.step;
    let row_step = step_y.wrapping_mul(width);
    let (mut next_x, mut next_y) = walk.next;
    let (delta_x, delta_y) = walk.delta;
    // The walk stays within the cells from its start to its end, and one
    // more where rounding puts the end in a neighbour: when those all lie
    // in the rectangle, no cell needs its own check.
    let clear_of_the_edges =
        |from: i64, to: i64, n: i64| (1..n - 1).contains(&from) && (1..n - 1).contains(&to);
    let all_inside =
        clear_of_the_edges(dx, end_dx, width) && clear_of_the_edges(dy, end_dy, height);
    // The walk of `Walk`, its choice of axis made without a branch (a
    // diagonal beam's steps alternate unpredictably): the same additions
    // in the same order (−0.0 added to the other axis leaves it as it
    // is), so the same cells.
    for _ in 0..MAX_SEGMENT_CELLS {
        if all_inside || ((dx as u64) < width as u64 && (dy as u64) < height as u64) {
            visit(index as usize);
        }
        let along_x = next_x < next_y;
        let exit = if along_x { next_x } else { next_y };
        if (dx == end_dx && dy == end_dy) || exit > 1.0 {
            return;
        }
        dx += if along_x { step_x } else { 0 };
        dy += if along_x { 0 } else { step_y };
        index += if along_x { step_x } else { row_step };
        next_x += if along_x { delta_x } else { -0.0 };
        next_y += if along_x { -0.0 } else { delta_y };
    }
}

/// The DDA's state: the cell it is in, and the segment parameters (0 at
/// the start, 1 at the end) at which the segment crosses the next cell
/// boundary on each axis.
struct Walk {
    cell: CellIndex,
    step: (i64, i64),
    next: (f64, f64),
    delta: (f64, f64),
}

impl Walk {
    /// The walk of the segment from `a` along `d` (the whole segment is
    /// `t` in 0..1), starting in `cell`.
    fn new(res: f64, a: (f64, f64), d: (f64, f64), cell: CellIndex) -> Walk {
        let axis = |p: f64, d: f64, i: i64| -> (i64, f64, f64) {
            if d > 0.0 {
                (1, ((i + 1) as f64 * res - p) / d, res / d)
            } else if d < 0.0 {
                (-1, (i as f64 * res - p) / d, -res / d)
            } else {
                (0, f64::INFINITY, f64::INFINITY)
            }
        };
        let (step_x, next_x, delta_x) = axis(a.0, d.0, cell.x);
        let (step_y, next_y, delta_y) = axis(a.1, d.1, cell.y);
        Walk {
            cell,
            step: (step_x, step_y),
            next: (next_x, next_y),
            delta: (delta_x, delta_y),
        }
    }

    /// True when the segment leaves the current cell across a column
    /// boundary (x) rather than a row boundary (y).
    fn along_x(&self) -> bool {
        // Plain comparisons: the parameters are never NaN here, and f64::min's
        // NaN handling costs a third of the mapper's loop.
        self.next.0 < self.next.1
    }

    /// The parameter at which the segment leaves the current cell.
    fn exit(&self) -> f64 {
        if self.along_x() {
            self.next.0
        } else {
            self.next.1
        }
    }

    /// Steps into the next cell; returns the parameter at which it enters it.
    fn advance(&mut self) -> f64 {
        self.enter_next(self.along_x())
    }

    /// Steps into the next cell along x, or along y; returns the parameter
    /// at which it enters it.
    fn enter_next(&mut self, along_x: bool) -> f64 {
        if along_x {
            self.cell.x += self.step.0;
            let t = self.next.0;
            self.next.0 += self.delta.0;
            t
        } else {
            self.cell.y += self.step.1;
            let t = self.next.1;
            self.next.1 += self.delta.1;
            t
        }
    }
}

/// The window's extent in world coordinates: (x0, y0, x1, y1).
fn world_bounds(res: f64, w: CellRect) -> (f64, f64, f64, f64) {
    let max = w.max_exclusive();
    (
        w.min.x as f64 * res,
        w.min.y as f64 * res,
        max.x as f64 * res,
        max.y as f64 * res,
    )
}

/// Liang–Barsky: the parameter range of `p + t·d`, t ∈ [0, 1], inside the box.
fn clip(
    p: (f64, f64),
    d: (f64, f64),
    (x0, y0, x1, y1): (f64, f64, f64, f64),
) -> Option<(f64, f64)> {
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (pk, dk, lo, hi) in [(p.0, d.0, x0, x1), (p.1, d.1, y0, y1)] {
        if dk == 0.0 {
            if pk < lo || pk >= hi {
                return None;
            }
            continue;
        }
        let (ta, tb) = ((lo - pk) / dk, (hi - pk) / dk);
        let (enter, leave) = if ta < tb { (ta, tb) } else { (tb, ta) };
        t0 = t0.max(enter);
        t1 = t1.min(leave);
    }
    (t0 < t1).then_some((t0, t1))
}

/// Where a windowed walk of the segment from `a` to `b` starts: the
/// segment clipped to the window (`t0..t1` of it), the cell holding `b`, and
/// the window cell holding the clipped start.
struct WindowedStart {
    t0: f64,
    t1: f64,
    end: CellIndex,
    cell: CellIndex,
}

fn windowed_start(
    res: f64,
    window: CellRect,
    a: (f64, f64),
    b: (f64, f64),
) -> Option<WindowedStart> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (t0, t1) = clip(a, (dx, dy), world_bounds(res, window))?;
    let start = (a.0 + t0 * dx, a.1 + t0 * dy);
    let max = window.max_exclusive();
    let mut cell = CellIndex::containing(start.0, start.1, res);
    cell.x = cell.x.clamp(window.min.x, max.x - 1);
    cell.y = cell.y.clamp(window.min.y, max.y - 1);
    Some(WindowedStart {
        t0,
        t1,
        end: CellIndex::containing(b.0, b.1, res),
        cell,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_are_the_cells_of_the_segment_inside_the_rectangle() {
        let rect = CellRect {
            min: CellIndex::new(-3, -2),
            width: 7,
            height: 5,
        };
        for (a, b) in [
            ((-0.31, -0.17), (0.42, 0.26)),
            ((0.5, 0.05), (-0.6, -0.4)),
            ((-0.05, 0.3), (-0.05, -0.9)),
            ((0.9, 0.11), (-0.9, 0.19)),
            // Clear of the rectangle's edges: no cell checked on its own.
            ((-0.15, -0.05), (0.25, 0.15)),
            ((0.2, 0.1), (-0.2, -0.1)),
        ] {
            let mut cells = Vec::new();
            for_each_cell_on_segment(0.1, a, b, |c| {
                if rect.contains(c) {
                    let (dx, dy) = (c.x - rect.min.x, c.y - rect.min.y);
                    cells.push((dy * 7 + dx) as usize);
                }
            });
            let mut indices = Vec::new();
            for_each_index_on_segment(0.1, a, b, rect, |i| indices.push(i));
            assert!(!cells.is_empty());
            assert_eq!(indices, cells, "{a:?} → {b:?}");
        }
    }
    use proptest::prelude::*;

    /// The reference: the windowed walk as it was before its loop was
    /// tightened (every exit test on every step), to check that the fast
    /// one visits the same cells with the same parameters, bit for bit.
    fn reference(
        res: f64,
        window: CellRect,
        a: (f64, f64),
        b: (f64, f64),
        mut visit: impl FnMut(CellIndex, f64, f64),
    ) -> usize {
        let Some(start) = windowed_start(res, window, a, b) else {
            return 0;
        };
        let (t1, end, max) = (start.t1, start.end, window.max_exclusive());
        let mut walk = Walk::new(res, a, (b.0 - a.0, b.1 - a.1), start.cell);
        let limit = window.width + window.height + 2;
        let mut t_in = start.t0;
        let mut visited = 0;
        while visited < limit && walk.cell != end {
            let next = walk.exit();
            let t_out = if next < t1 { next } else { t1 };
            visit(walk.cell, t_in, t_out);
            visited += 1;
            if t_out >= t1 {
                break;
            }
            t_in = walk.advance();
            let c = walk.cell;
            if c.x < window.min.x || c.y < window.min.y || c.x >= max.x || c.y >= max.y {
                break;
            }
        }
        visited
    }

    /// A coordinate: anywhere, on cell boundaries, or just off them.
    fn coordinate() -> impl Strategy<Value = f64> {
        prop_oneof![
            3 => -12.0..12.0f64,
            1 => (-240i32..240).prop_map(|i| f64::from(i) * 0.05),
            1 => (-240i32..240, -3i32..=3).prop_map(|(i, k)| f64::from(i) * 0.05 + f64::from(k) * 1e-15),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

        #[test]
        fn the_walk_visits_what_the_reference_visits_bit_for_bit(
            res in prop_oneof![Just(0.05), Just(0.1), Just(0.04), 0.01..1.0f64],
            min in (-200i64..200, -200i64..200),
            size in (1usize..300, 1usize..300),
            a in (coordinate(), coordinate()),
            b in prop_oneof![
                3 => (coordinate(), coordinate()),
                1 => (-1e13..1e13f64, -1e13..1e13f64),
                1 => (coordinate(), Just(0.0)).prop_map(|(x, _)| (x, f64::NAN)),
            ],
        ) {
            // NaN above stands for "the same as a's": axis-aligned and
            // zero-length segments.
            let b = (b.0, if b.1.is_nan() { a.1 } else { b.1 });
            let window = CellRect { min: CellIndex::new(min.0, min.1), width: size.0, height: size.1 };
            let mut fast = Vec::new();
            let n = traverse(res, window, a, b, |c, t0, t1| fast.push((c, t0.to_bits(), t1.to_bits())));
            let mut slow = Vec::new();
            let m = reference(res, window, a, b, |c, t0, t1| slow.push((c, t0.to_bits(), t1.to_bits())));
            prop_assert_eq!(n, m);
            prop_assert_eq!(fast, slow);
        }
    }

    fn window(min: (i64, i64), n: usize) -> CellRect {
        CellRect {
            min: CellIndex::new(min.0, min.1),
            width: n,
            height: n,
        }
    }

    fn cells(a: (f64, f64), b: (f64, f64), w: CellRect) -> Vec<(i64, i64)> {
        let mut out = Vec::new();
        traverse(1.0, w, a, b, |c, _, _| out.push((c.x, c.y)));
        out
    }

    #[test]
    fn a_diagonal_visits_the_cells_it_crosses_but_not_the_last() {
        // From (0.5, 0.5) to (3.5, 2.5): the line y = 0.5 + 2(x − 0.5)/3
        // crosses x = 1 at y = 0.83, y = 1 at x = 1.25, x = 2 at y = 1.5,
        // y = 2 at x = 2.75, x = 3 at y = 2.17.
        let got = cells((0.5, 0.5), (3.5, 2.5), window((-10, -10), 20));
        assert_eq!(got, [(0, 0), (1, 0), (1, 1), (2, 1), (2, 2)]);
    }

    #[test]
    fn parameters_enter_and_leave_where_the_lines_are_crossed() {
        let mut seen = Vec::new();
        traverse(
            0.5,
            window((-10, -10), 20),
            (0.25, 0.1),
            (1.75, 0.1),
            |c, t0, t1| seen.push((c.x, t0, t1)),
        );
        // Cells of 0.5 m: x = 0.5 at t = 1/6, x = 1.0 at t = 1/2, end cell 3 excluded.
        assert_eq!(seen.len(), 3);
        let expect = [
            (0, 0.0, 1.0 / 6.0),
            (1, 1.0 / 6.0, 0.5),
            (2, 0.5, 5.0 / 6.0),
        ];
        for ((c, t0, t1), (ec, e0, e1)) in seen.into_iter().zip(expect) {
            assert_eq!(c, ec);
            assert!(
                (t0 - e0).abs() < 1e-12 && (t1 - e1).abs() < 1e-12,
                "{t0} {t1}"
            );
        }
    }

    #[test]
    fn the_window_clips_both_ends() {
        // Window x, y in [0, 4). A segment from (−3.5, 1.5) to (9.5, 1.5).
        let got = cells((-3.5, 1.5), (9.5, 1.5), window((0, 0), 4));
        assert_eq!(got, [(0, 1), (1, 1), (2, 1), (3, 1)]);
        // Entirely outside.
        assert!(cells((-3.5, 5.5), (9.5, 5.5), window((0, 0), 4)).is_empty());
        // Negative direction, ending inside: stops before the end cell.
        assert_eq!(
            cells((9.5, 2.5), (1.5, 2.5), window((0, 0), 4)),
            [(3, 2), (2, 2)]
        );
    }

    #[test]
    fn a_segment_within_one_cell_visits_nothing() {
        assert!(cells((0.2, 0.2), (0.8, 0.9), window((-2, -2), 4)).is_empty());
    }

    fn whole(res: f64, a: (f64, f64), b: (f64, f64)) -> Vec<(i64, i64)> {
        let mut out = Vec::new();
        for_each_cell_on_segment(res, a, b, |c| out.push((c.x, c.y)));
        out
    }

    #[test]
    fn a_whole_segment_visits_the_cells_it_crosses_both_ends_included() {
        // y = 0.05 + (x − 0.05)·0.13/0.3 meets y = 0.1 at x = 0.165 and x = 0.2 at y = 0.115.
        let forward = whole(0.1, (0.05, 0.05), (0.35, 0.18));
        assert_eq!(forward, [(0, 0), (1, 0), (1, 1), (2, 1), (3, 1)]);
        let back = whole(0.1, (0.35, 0.18), (0.05, 0.05));
        assert_eq!(back.first(), Some(&(3, 1)));
        assert_eq!(back.last(), Some(&(0, 0)));
        // The windowed traversal of the same segment stops before the end cell.
        let windowed = cells((0.5, 0.5), (3.5, 1.8), window((-10, -10), 20));
        assert_eq!(
            windowed,
            &whole(1.0, (0.5, 0.5), (3.5, 1.8))[..windowed.len()]
        );
        assert_eq!(windowed.len() + 1, whole(1.0, (0.5, 0.5), (3.5, 1.8)).len());
        // A point is its own cell.
        assert_eq!(whole(0.5, (-0.2, 0.7), (-0.2, 0.7)), [(-1, 1)]);
    }

    #[test]
    fn nonsense_segments_visit_nothing_and_endless_ones_are_cut() {
        assert!(whole(0.1, (f64::NAN, 0.0), (1.0, 1.0)).is_empty());
        assert!(whole(0.1, (0.0, 0.0), (f64::INFINITY, 1.0)).is_empty());
        assert!(whole(0.0, (0.0, 0.0), (1.0, 1.0)).is_empty());
        assert!(whole(-0.1, (0.0, 0.0), (1.0, 1.0)).is_empty());
        assert_eq!(
            whole(1e-3, (0.0, 0.5e-3), (1e3, 0.5e-3)).len(),
            MAX_SEGMENT_CELLS
        );
    }
}
