//! A set of world cells over a bounded area, as a bitmap: cheap to mark a
//! beam's whole trace into, and independent of the map's scrolling window.

/// World cell indices `(floor(x / res), floor(y / res))`.
pub type Cell = (i64, i64);

/// A set of cells inside a rectangle of cells; cells outside it are never
/// members (marking them is a no-op).
#[derive(Clone, Debug)]
pub struct CellSet {
    min: Cell,
    width: usize,
    height: usize,
    bits: Vec<u64>,
    count: u64,
}

impl CellSet {
    /// An empty set able to hold the cells of `[min, max]` (world metres) at `res`.
    pub fn covering(min: [f64; 2], max: [f64; 2], res: f64) -> CellSet {
        let lo = cell_of(min[0], min[1], res);
        let hi = cell_of(max[0], max[1], res);
        let width = usize::try_from(hi.0 - lo.0 + 1).unwrap_or(0).min(1 << 15);
        let height = usize::try_from(hi.1 - lo.1 + 1).unwrap_or(0).min(1 << 15);
        CellSet {
            min: lo,
            width,
            height,
            bits: vec![0; (width * height).div_ceil(64)],
            count: 0,
        }
    }

    fn slot(&self, c: Cell) -> Option<usize> {
        let dx = usize::try_from(c.0 - self.min.0).ok()?;
        let dy = usize::try_from(c.1 - self.min.1).ok()?;
        (dx < self.width && dy < self.height).then(|| dy * self.width + dx)
    }

    /// Adds a cell; true when it was new.
    pub fn insert(&mut self, c: Cell) -> bool {
        let Some(slot) = self.slot(c) else {
            return false;
        };
        let (word, bit) = (slot / 64, 1u64 << (slot % 64));
        let new = self.bits[word] & bit == 0;
        self.bits[word] |= bit;
        self.count += u64::from(new);
        new
    }

    /// Whether the cell is in the set.
    pub fn contains(&self, c: Cell) -> bool {
        self.slot(c)
            .is_some_and(|slot| self.bits[slot / 64] & (1u64 << (slot % 64)) != 0)
    }

    /// How many cells are in the set.
    pub fn len(&self) -> u64 {
        self.count
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Adds every cell the segment from `a` to `b` (world xy) passes through
    /// (a 2D DDA: exact cell crossings, no gaps at diagonal steps).
    pub fn insert_segment(&mut self, a: [f64; 2], b: [f64; 2], res: f64) {
        for_each_cell_on_segment(a, b, res, |c| {
            self.insert(c);
        });
    }
}

/// The cell holding world point (x, y).
pub fn cell_of(x: f64, y: f64, res: f64) -> Cell {
    ((x / res).floor() as i64, (y / res).floor() as i64)
}

/// The centre of a cell.
pub fn centre_of(c: Cell, res: f64) -> [f64; 2] {
    [(c.0 as f64 + 0.5) * res, (c.1 as f64 + 0.5) * res]
}

/// Calls `f` for every cell the segment from `a` to `b` passes through, in
/// order from `a`. Non-finite input visits nothing; very long segments are
/// cut at 100 000 cells.
pub fn for_each_cell_on_segment(a: [f64; 2], b: [f64; 2], res: f64, mut f: impl FnMut(Cell)) {
    if !(a.iter().chain(&b).all(|v| v.is_finite()) && res > 0.0) {
        return;
    }
    let (mut c, end) = (cell_of(a[0], a[1], res), cell_of(b[0], b[1], res));
    let d = [b[0] - a[0], b[1] - a[1]];
    let step = [d[0].signum() as i64, d[1].signum() as i64];
    let t_delta = [res / d[0].abs(), res / d[1].abs()];
    let boundary = |i: usize, ci: i64| {
        let next = if d[i] > 0.0 {
            (ci + 1) as f64 * res
        } else {
            ci as f64 * res
        };
        if d[i] == 0.0 {
            f64::INFINITY
        } else {
            (next - a[i]) / d[i]
        }
    };
    let mut t_max = [boundary(0, c.0), boundary(1, c.1)];
    for _ in 0..100_000 {
        f(c);
        // Past the end (when rounding put `b` in a neighbour of `end`) or at it.
        if c == end || t_max[0].min(t_max[1]) > 1.0 {
            return;
        }
        if t_max[0] < t_max[1] {
            c.0 += step[0];
            t_max[0] += t_delta[0];
        } else {
            c.1 += step[1];
            t_max[1] += t_delta[1];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_segment_visits_the_cells_it_crosses() {
        let mut cells = Vec::new();
        // y = 0.05 + (x − 0.05)·0.13/0.3 meets y = 0.1 at x = 0.165 and x = 0.2 at y = 0.115.
        for_each_cell_on_segment([0.05, 0.05], [0.35, 0.18], 0.1, |c| cells.push(c));
        assert_eq!(cells, [(0, 0), (1, 0), (1, 1), (2, 1), (3, 1)]);
        let mut back = Vec::new();
        for_each_cell_on_segment([0.35, 0.18], [0.05, 0.05], 0.1, |c| back.push(c));
        assert_eq!(back.first(), Some(&(3, 1)));
        assert_eq!(back.last(), Some(&(0, 0)));
    }

    #[test]
    fn a_set_counts_distinct_cells_and_ignores_what_it_cannot_hold() {
        let mut set = CellSet::covering([-1.0, -1.0], [1.0, 1.0], 0.5);
        assert!(set.insert((0, 0)));
        assert!(!set.insert((0, 0)));
        assert!(!set.insert((50, 0)));
        set.insert_segment([-0.9, -0.9], [0.9, -0.9], 0.5);
        assert_eq!(set.len(), 5);
        assert!(set.contains((-2, -2)) && set.contains((1, -2)));
        assert!(!set.contains((1, 1)));
    }

    #[test]
    fn nonsense_segments_visit_nothing() {
        let mut n = 0;
        for_each_cell_on_segment([f64::NAN, 0.0], [1.0, 1.0], 0.1, |_| n += 1);
        for_each_cell_on_segment([0.0, 0.0], [1.0, 1.0], 0.0, |_| n += 1);
        assert_eq!(n, 0);
    }
}
