//! A set of world cells over a bounded area, as a bitmap: cheap to mark a
//! beam's whole trace into, and independent of the map's scrolling window.
//! Cells are the map's ([`CellIndex`]), and so is the line traversal
//! ([`map::for_each_index_on_segment`]).

use map::{CellIndex, CellRect, for_each_index_on_segment};

/// A set of cells inside a rectangle of cells; cells outside it are never
/// members (marking them is a no-op).
#[derive(Clone, Debug)]
pub struct CellSet {
    min: CellIndex,
    width: usize,
    height: usize,
    bits: Vec<u64>,
    count: u64,
}

impl CellSet {
    /// An empty set able to hold the cells of `[min, max]` (world metres) at `res`.
    pub fn covering(min: [f64; 2], max: [f64; 2], res: f64) -> CellSet {
        let lo = CellIndex::containing(min[0], min[1], res);
        let hi = CellIndex::containing(max[0], max[1], res);
        let width = usize::try_from(hi.x - lo.x + 1).unwrap_or(0).min(1 << 15);
        let height = usize::try_from(hi.y - lo.y + 1).unwrap_or(0).min(1 << 15);
        CellSet {
            min: lo,
            width,
            height,
            bits: vec![0; (width * height).div_ceil(64)],
            count: 0,
        }
    }

    fn slot(&self, c: CellIndex) -> Option<usize> {
        let dx = usize::try_from(c.x - self.min.x).ok()?;
        let dy = usize::try_from(c.y - self.min.y).ok()?;
        (dx < self.width && dy < self.height).then(|| dy * self.width + dx)
    }

    /// Adds a cell; true when it was new.
    pub fn insert(&mut self, c: CellIndex) -> bool {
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
    pub fn contains(&self, c: CellIndex) -> bool {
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

    /// Adds every cell the segment from `a` to `b` (world xy) passes through,
    /// both ends included ([`map::for_each_cell_on_segment`]'s cells).
    pub fn insert_segment(&mut self, a: [f64; 2], b: [f64; 2], res: f64) {
        let rect = CellRect {
            min: self.min,
            width: self.width,
            height: self.height,
        };
        let (bits, count) = (&mut self.bits, &mut self.count);
        for_each_index_on_segment(res, (a[0], a[1]), (b[0], b[1]), rect, |slot| {
            let (word, bit) = (slot / 64, 1u64 << (slot % 64));
            *count += u64::from(bits[word] & bit == 0);
            bits[word] |= bit;
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_counts_distinct_cells_and_ignores_what_it_cannot_hold() {
        let c = CellIndex::new;
        let mut set = CellSet::covering([-1.0, -1.0], [1.0, 1.0], 0.5);
        assert!(set.insert(c(0, 0)));
        assert!(!set.insert(c(0, 0)));
        assert!(!set.insert(c(50, 0)));
        set.insert_segment([-0.9, -0.9], [0.9, -0.9], 0.5);
        assert_eq!(set.len(), 5);
        assert!(set.contains(c(-2, -2)) && set.contains(c(1, -2)));
        assert!(!set.contains(c(1, 1)));
    }
}
