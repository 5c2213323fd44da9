//! The cells that left the grid's window, kept for a map of the whole
//! drive ([`crate::Grid::keep_whole_map`]): square tiles allocated the
//! first time a cell of theirs that holds anything leaves the window, so
//! that memory grows with the area seen and not with its bounding box.

use std::collections::HashMap;

use crate::cell::Cell;
use crate::grid::CellIndex;

/// Cells along each side of a tile.
const TILE: i64 = 64;

/// One tile: its cells row by row, and how many of them hold anything.
#[derive(Clone, Debug)]
struct Tile {
    cells: Box<[Cell]>,
    held: usize,
}

impl Tile {
    fn new() -> Tile {
        Tile {
            cells: vec![Cell::default(); (TILE * TILE) as usize].into_boxed_slice(),
            held: 0,
        }
    }
}

/// True when a cell holds anything: evidence below the threshold of a
/// class counts, as does a beam's visit.
pub(crate) fn holds_anything(cell: &Cell) -> bool {
    *cell != Cell::default()
}

/// The cells outside the window that hold anything, by world cell.
#[derive(Clone, Debug, Default)]
pub(crate) struct Archive {
    tiles: HashMap<(i64, i64), Tile>,
}

/// The tile holding `c` and `c`'s place in it.
fn place(c: CellIndex) -> ((i64, i64), usize) {
    let tile = (c.x.div_euclid(TILE), c.y.div_euclid(TILE));
    let at = c.y.rem_euclid(TILE) * TILE + c.x.rem_euclid(TILE);
    (tile, at as usize)
}

impl Archive {
    /// Keeps `cell` (which holds something) as world cell `c`'s.
    pub(crate) fn keep(&mut self, c: CellIndex, cell: &Cell) {
        let (key, at) = place(c);
        let tile = self.tiles.entry(key).or_insert_with(Tile::new);
        tile.held += usize::from(!holds_anything(&tile.cells[at]));
        tile.cells[at] = *cell;
    }

    /// Takes back world cell `c`, if it was kept; a tile left holding
    /// nothing is freed.
    pub(crate) fn take(&mut self, c: CellIndex) -> Option<Cell> {
        let (key, at) = place(c);
        let tile = self.tiles.get_mut(&key)?;
        if !holds_anything(&tile.cells[at]) {
            return None;
        }
        let cell = std::mem::take(&mut tile.cells[at]);
        tile.held -= 1;
        if tile.held == 0 {
            self.tiles.remove(&key);
        }
        Some(cell)
    }

    /// Every kept cell with its index, in no particular order.
    pub(crate) fn cells(&self) -> impl Iterator<Item = (CellIndex, &Cell)> {
        self.tiles.iter().flat_map(|(&(tx, ty), tile)| {
            tile.cells
                .iter()
                .enumerate()
                .filter(|(_, cell)| holds_anything(cell))
                .map(move |(at, cell)| {
                    let (dx, dy) = (at as i64 % TILE, at as i64 / TILE);
                    (CellIndex::new(tx * TILE + dx, ty * TILE + dy), cell)
                })
        })
    }

    /// How many cells the tiles hold room for.
    pub(crate) fn capacity(&self) -> usize {
        self.tiles.len() * (TILE * TILE) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Class;

    fn known(elevation: f32) -> Cell {
        let mut cell = Cell::default();
        cell.class = Class::Floor;
        cell.elevation_mean_m = elevation;
        cell
    }

    #[test]
    fn kept_cells_come_back_once_at_their_own_index() {
        let mut archive = Archive::default();
        // Cells on both sides of tile edges, negative indices among them.
        let cells = [
            CellIndex::new(-1, -1),
            CellIndex::new(0, 0),
            CellIndex::new(63, 64),
            CellIndex::new(-64, 65),
        ];
        for (i, &c) in cells.iter().enumerate() {
            archive.keep(c, &known(i as f32));
        }
        let mut listed: Vec<(CellIndex, f32)> = archive
            .cells()
            .map(|(c, cell)| (c, cell.elevation_mean_m))
            .collect();
        listed.sort_by_key(|(c, _)| (c.x, c.y));
        let mut expected: Vec<(CellIndex, f32)> = cells
            .iter()
            .enumerate()
            .map(|(i, &c)| (c, i as f32))
            .collect();
        expected.sort_by_key(|(c, _)| (c.x, c.y));
        assert_eq!(listed, expected);
        for (i, &c) in cells.iter().enumerate() {
            assert_eq!(
                archive.take(c).map(|cell| cell.elevation_mean_m),
                Some(i as f32)
            );
            assert_eq!(archive.take(c), None);
        }
        // Every tile emptied is freed.
        assert_eq!(archive.capacity(), 0);
    }
}
