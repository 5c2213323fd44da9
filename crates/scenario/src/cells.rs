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
        CellSet::of_cells(lo, hi)
    }

    /// An empty set able to hold the cells from `lo` to `hi`, both included.
    pub fn of_cells(lo: CellIndex, hi: CellIndex) -> CellSet {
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

    /// Takes a cell out; true when it was in.
    pub fn remove(&mut self, c: CellIndex) -> bool {
        let Some(slot) = self.slot(c) else {
            return false;
        };
        let (word, bit) = (slot / 64, 1u64 << (slot % 64));
        let was = self.bits[word] & bit != 0;
        self.bits[word] &= !bit;
        self.count -= u64::from(was);
        was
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
    /// both ends included ([`map::for_each_cell_on_segment`]'s cells),
    /// calling `added` with each that was not in the set yet.
    pub fn insert_segment(
        &mut self,
        a: [f64; 2],
        b: [f64; 2],
        res: f64,
        mut added: impl FnMut(CellIndex),
    ) {
        let rect = CellRect {
            min: self.min,
            width: self.width,
            height: self.height,
        };
        let (bits, count, width) = (&mut self.bits, &mut self.count, self.width);
        for_each_index_on_segment(res, (a[0], a[1]), (b[0], b[1]), rect, |slot| {
            let (word, bit) = (slot / 64, 1u64 << (slot % 64));
            if bits[word] & bit == 0 {
                bits[word] |= bit;
                *count += 1;
                let (dx, dy) = ((slot % width) as i64, (slot / width) as i64);
                added(CellIndex::new(rect.min.x + dx, rect.min.y + dy));
            }
        });
    }
}

/// A [`CellSet`] that also lists its cells in the order they came, so
/// that it is gone through, and emptied, in the time its cells take.
#[derive(Clone, Debug)]
pub struct ListedCells {
    set: CellSet,
    list: Vec<CellIndex>,
}

impl ListedCells {
    /// An empty set able to hold the cells of `[min, max]` (world metres) at `res`.
    pub fn covering(min: [f64; 2], max: [f64; 2], res: f64) -> ListedCells {
        ListedCells {
            set: CellSet::covering(min, max, res),
            list: Vec::new(),
        }
    }

    /// Adds a cell it can hold (once).
    pub fn insert(&mut self, c: CellIndex) {
        if self.set.insert(c) {
            self.list.push(c);
        }
    }

    /// Whether the cell is in the set.
    pub fn contains(&self, c: CellIndex) -> bool {
        self.set.contains(c)
    }

    /// The cells, each once, in the order they came.
    pub fn cells(&self) -> &[CellIndex] {
        &self.list
    }

    /// Empties the set.
    pub fn clear(&mut self) {
        for &c in &self.list {
            self.set.remove(c);
        }
        self.list.clear();
    }
}

/// For each cell of a bounded area, a list of numbers (which footprints
/// look at it, say), laid out flat: built once, then looked up by cell
/// without hashing.
#[derive(Clone, Debug)]
pub struct CellLists {
    set: CellSet,
    /// Per cell slot, where its numbers start in `items` (and, one slot
    /// on, where they end).
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl CellLists {
    /// The lists of the cells from `lo` to `hi` (both included), from
    /// `(cell, number)` pairs (in any order; a pair given twice is listed
    /// twice); cells outside the area are left out.
    pub fn new(lo: CellIndex, hi: CellIndex, pairs: &[(CellIndex, u32)]) -> CellLists {
        let mut set = CellSet::of_cells(lo, hi);
        let slots = set.width * set.height;
        let mut offsets = vec![0u32; slots + 1];
        for (c, _) in pairs {
            if let Some(slot) = set.slot(*c) {
                offsets[slot + 1] += 1;
                set.insert(*c);
            }
        }
        for i in 0..slots {
            offsets[i + 1] += offsets[i];
        }
        let mut next = offsets.clone();
        let mut items = vec![0u32; offsets[slots] as usize];
        for &(c, n) in pairs {
            if let Some(slot) = set.slot(c) {
                items[next[slot] as usize] = n;
                next[slot] += 1;
            }
        }
        CellLists {
            set,
            offsets,
            items,
        }
    }

    /// The numbers listed for `c` (none outside the area).
    pub fn get(&self, c: CellIndex) -> &[u32] {
        match self.set.slot(c) {
            Some(slot) if self.set.contains(c) => {
                &self.items[self.offsets[slot] as usize..self.offsets[slot + 1] as usize]
            }
            _ => &[],
        }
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
        let mut added = Vec::new();
        set.insert_segment([-0.9, -0.9], [0.9, -0.9], 0.5, |c| added.push(c));
        assert_eq!(set.len(), 5);
        assert!(set.contains(c(-2, -2)) && set.contains(c(1, -2)));
        assert!(!set.contains(c(1, 1)));
        // The segment's four cells, once each; (0, 0) was there already.
        assert_eq!(added, [c(-2, -2), c(-1, -2), c(0, -2), c(1, -2)]);
        added.clear();
        // Through (−2, −2), (−1, −2), (−1, −1), (0, −1) to (0, 0): x = −0.5
        // at t = 0.36, y = −0.5 at 0.42, x = 0 at 0.82, y = 0 at 0.95.
        set.insert_segment([-0.9, -0.9], [0.2, 0.05], 0.5, |c| added.push(c));
        assert_eq!(added, [c(-1, -1), c(0, -1)]);
    }

    #[test]
    fn listed_cells_list_each_cell_once_and_empty_whole() {
        let c = CellIndex::new;
        let mut cells = ListedCells::covering([-1.0, -1.0], [1.0, 1.0], 0.5);
        for x in [c(0, 0), c(1, -1), c(0, 0), c(70, 0)] {
            cells.insert(x);
        }
        assert_eq!(cells.cells(), [c(0, 0), c(1, -1)]);
        assert!(cells.contains(c(1, -1)) && !cells.contains(c(70, 0)));
        cells.clear();
        assert!(cells.cells().is_empty() && !cells.contains(c(0, 0)));
        cells.insert(c(0, 0));
        assert_eq!(cells.cells(), [c(0, 0)]);
    }

    #[test]
    fn cell_lists_give_each_cell_its_numbers() {
        let c = CellIndex::new;
        let pairs = [(c(0, 0), 3), (c(1, 0), 4), (c(0, 0), 5), (c(90, 0), 6)];
        let lists = CellLists::new(c(-2, -2), c(1, 1), &pairs);
        assert_eq!(lists.get(c(0, 0)), [3, 5]);
        assert_eq!(lists.get(c(1, 0)), [4]);
        assert!(lists.get(c(-1, 0)).is_empty());
        assert!(lists.get(c(90, 0)).is_empty());
    }
}
