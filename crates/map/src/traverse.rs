//! The hot path: a 2D DDA (Amanatides–Woo) over a beam's xy trace.

use crate::grid::{CellIndex, CellRect, cell_of};

/// Visits, in order, every cell of `window` that the segment `a → b`
/// crosses, from the cell of `a` up to but not including the cell of `b`,
/// calling `visit(cell, t_in, t_out)` with the segment parameters (0 at `a`,
/// 1 at `b`) at which the segment enters and leaves the cell. Returns the
/// number of cells visited. The points must be finite.
pub(crate) fn traverse(
    res: f64,
    window: CellRect,
    a: (f64, f64),
    b: (f64, f64),
    mut visit: impl FnMut(CellIndex, f64, f64),
) -> usize {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let bounds = world_bounds(res, window);
    let Some((t0, t1)) = clip(a, (dx, dy), bounds) else {
        return 0;
    };
    let end = cell_of(res, b.0, b.1);
    let start = (a.0 + t0 * dx, a.1 + t0 * dy);
    let max = window.max_exclusive();
    let mut c = cell_of(res, start.0, start.1);
    c.x = c.x.clamp(window.min.x, max.x - 1);
    c.y = c.y.clamp(window.min.y, max.y - 1);
    let axis = |p: f64, d: f64, i: i64| -> (i64, f64, f64) {
        if d > 0.0 {
            (1, ((i + 1) as f64 * res - p) / d, res / d)
        } else if d < 0.0 {
            (-1, (i as f64 * res - p) / d, -res / d)
        } else {
            (0, f64::INFINITY, f64::INFINITY)
        }
    };
    let (step_x, mut next_x, delta_x) = axis(a.0, dx, c.x);
    let (step_y, mut next_y, delta_y) = axis(a.1, dy, c.y);
    // A segment crosses at most |Δx| + |Δy| + 1 cells of the window.
    let limit = window.width + window.height + 2;
    let mut t_in = t0;
    let mut visited = 0;
    while visited < limit && c != end {
        // Plain comparisons: the parameters are never NaN here, and f64::min's
        // NaN handling costs a third of this loop.
        let next = if next_x < next_y { next_x } else { next_y };
        let t_out = if next < t1 { next } else { t1 };
        visit(c, t_in, t_out);
        visited += 1;
        if t_out >= t1 {
            break;
        }
        if next_x < next_y {
            c.x += step_x;
            t_in = next_x;
            next_x += delta_x;
        } else {
            c.y += step_y;
            t_in = next_y;
            next_y += delta_y;
        }
        if c.x < window.min.x || c.y < window.min.y || c.x >= max.x || c.y >= max.y {
            break;
        }
    }
    visited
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
