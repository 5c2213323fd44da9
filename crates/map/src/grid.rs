//! The scrolling, vehicle-centred grid: a ring buffer of cells indexed by
//! world cell modulo the window size.

use crate::archive::{Archive, holds_anything};
use crate::cell::{Cell, Class, Rules};
use crate::traverse::{Cursor, traverse_with};

/// A world cell index: `floor(x / resolution)`, `floor(y / resolution)`.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct CellIndex {
    /// Column (along world x).
    pub x: i64,
    /// Row (along world y).
    pub y: i64,
}

impl CellIndex {
    /// The index (x, y).
    pub const fn new(x: i64, y: i64) -> CellIndex {
        CellIndex { x, y }
    }

    /// The cell of side `res` that holds world point (x, y):
    /// `(floor(x / res), floor(y / res))`.
    pub fn containing(x: f64, y: f64, res: f64) -> CellIndex {
        CellIndex::new(floor_to_i64(x / res), floor_to_i64(y / res))
    }

    /// The world (x, y) of the centre of this cell of side `res`.
    pub fn centre(self, res: f64) -> (f64, f64) {
        ((self.x as f64 + 0.5) * res, (self.y as f64 + 0.5) * res)
    }
}

/// `v.floor() as i64` (saturating, NaN to 0) without a call to `floor`,
/// which x86-64 without SSE 4.1 makes a library call: truncate, and step
/// down when that rounded up (saturating, as the cast does).
fn floor_to_i64(v: f64) -> i64 {
    let t = v as i64;
    t.saturating_sub(i64::from((t as f64) > v))
}

/// A rectangle of world cells: `min` inclusive, `width` × `height` cells.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct CellRect {
    /// The corner with the lowest indices.
    pub min: CellIndex,
    /// Cells along x.
    pub width: usize,
    /// Cells along y.
    pub height: usize,
}

impl CellRect {
    /// True when `c` lies inside.
    pub fn contains(&self, c: CellIndex) -> bool {
        let dx = c.x.wrapping_sub(self.min.x);
        let dy = c.y.wrapping_sub(self.min.y);
        (0..self.width as i64).contains(&dx) && (0..self.height as i64).contains(&dy)
    }

    /// The first index past the rectangle on each axis.
    pub fn max_exclusive(&self) -> CellIndex {
        CellIndex::new(
            self.min.x + self.width as i64,
            self.min.y + self.height as i64,
        )
    }

    /// True when every cell of `other` lies inside (an empty `other` does).
    pub fn contains_rect(&self, other: CellRect) -> bool {
        let (max, other_max) = (self.max_exclusive(), other.max_exclusive());
        other.width == 0
            || other.height == 0
            || (other.min.x >= self.min.x
                && other.min.y >= self.min.y
                && other_max.x <= max.x
                && other_max.y <= max.y)
    }

    /// True when the two share a cell.
    pub fn overlaps(&self, other: CellRect) -> bool {
        let (max, other_max) = (self.max_exclusive(), other.max_exclusive());
        self.width > 0
            && self.height > 0
            && other.width > 0
            && other.height > 0
            && other.min.x < max.x
            && self.min.x < other_max.x
            && other.min.y < max.y
            && self.min.y < other_max.y
    }

    /// Every index inside, row by row (y outer, x inner).
    pub fn iter(&self) -> impl Iterator<Item = CellIndex> + use<> {
        let r = *self;
        (0..r.height as i64).flat_map(move |dy| {
            (0..r.width as i64).map(move |dx| CellIndex::new(r.min.x + dx, r.min.y + dy))
        })
    }
}

/// A rectangle of the world, axis-aligned, metres.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Extent {
    /// The lowest x.
    pub min_x_m: f64,
    /// The lowest y.
    pub min_y_m: f64,
    /// The highest x.
    pub max_x_m: f64,
    /// The highest y.
    pub max_y_m: f64,
}

impl Extent {
    /// The smallest extent holding this one and the square of side
    /// `2 * half_m` centred on (x, y).
    fn with_square(self, (x, y): (f64, f64), half_m: f64) -> Extent {
        Extent {
            min_x_m: self.min_x_m.min(x - half_m),
            min_y_m: self.min_y_m.min(y - half_m),
            max_x_m: self.max_x_m.max(x + half_m),
            max_y_m: self.max_y_m.max(y + half_m),
        }
    }

    /// The square of side `2 * half_m` centred on (x, y).
    fn square((x, y): (f64, f64), half_m: f64) -> Extent {
        Extent {
            min_x_m: x - half_m,
            min_y_m: y - half_m,
            max_x_m: x + half_m,
            max_y_m: y + half_m,
        }
    }
}

/// What a grid's known cells hold: how many there are, how many are
/// obstacles and lethal, and where they lie ([`Grid::census`]).
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Census {
    /// Cells whose class is known.
    pub known: u64,
    /// Known cells of class [`Class::Obstacle`].
    pub obstacle: u64,
    /// Known cells the configured robot must not enter.
    pub lethal: u64,
    /// The outer edges of the known cells; `None` when none is known.
    pub extent: Option<Extent>,
}

/// What the fusion code needs from a store of cells: the scrolling grid is
/// one; the tests' unbounded reference map is another.
///
/// Within a scan, a store may put off writing [`Cell::last_seen_s`] until
/// [`CellStore::end_scan`]: the fusion reads it nowhere, and the last beam
/// to reach a cell is the one whose time it keeps.
pub(crate) trait CellStore {
    fn resolution_m(&self) -> f64;
    /// Beam `beam` of the scan being fused, measured at `t_s`, passes over
    /// the cells of the window its plan trace `a → b` crosses, up to but
    /// not including the cell of `b` ([`traverse`]): they are marked as
    /// reached, and `pass(cell, t_in, t_out)` is called for those that hold
    /// spans. Returns how many cells it passed over.
    fn walk(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        beam: u32,
        t_s: f64,
        pass: impl FnMut(&mut Cell, f64, f64),
    ) -> usize;
    /// Beam `beam`, measured at `t_s`, ends in `c`: when `c` lies inside
    /// the window, marks it as reached, applies `f` to it and returns true.
    fn end_in(&mut self, c: CellIndex, beam: u32, t_s: f64, f: impl FnOnce(&mut Cell)) -> bool;
    /// The scan's `beams` have been fused: every cell they reached has
    /// its `last_seen_s` by now.
    fn end_scan(&mut self, beams: &[scan::Beam]);
    /// The cells beams of the scan being fused have ended in so far (so
    /// that their evidence changed), in order, into `out` (cleared first).
    fn ended_cells(&self, out: &mut Vec<CellIndex>);
    /// The cell `c`, if the store holds it.
    fn cell(&self, c: CellIndex) -> Option<&Cell>;
    /// The cell `c` inside the window, marked as reached by beam `beam` of
    /// the scan being fused, measured at `t_s` (as if the beam had passed
    /// over it), unless a beam of the scan reached it already.
    fn touch(&mut self, c: CellIndex, beam: u32, t_s: f64) -> Option<&mut Cell>;
    /// Room for [`settle_floors`]'s work, kept between scans (so that a
    /// warm grid allocates nothing): taken, then given back.
    fn take_work(&mut self) -> Vec<CellIndex> {
        Vec::new()
    }
    /// Gives back what [`CellStore::take_work`] took.
    fn give_work(&mut self, work: Vec<CellIndex>) {
        drop(work);
    }
    /// Moves the window so that `centre` is its centre cell; returns how
    /// many cells were reset.
    fn scroll_to(&mut self, centre: CellIndex) -> usize;
}

/// The four cells that share an edge with `c`.
fn beside(c: CellIndex) -> [CellIndex; 4] {
    [(-1, 0), (1, 0), (0, -1), (0, 1)].map(|(dx, dy)| CellIndex::new(c.x + dx, c.y + dy))
}

/// The four cells two away from `c` along x and y.
fn two_beside(c: CellIndex) -> [CellIndex; 4] {
    [(-2, 0), (2, 0), (0, -2), (0, 2)].map(|(dx, dy)| CellIndex::new(c.x + dx, c.y + dy))
}

/// Settles the raised floors ([`Cell::settle`]) of the cells beams of
/// the scan ended in that may be one ([`Cell::may_be_raised`]), and of the
/// cells beside any that changed, on
/// and on (at most four settlings a reached cell, so a scan's work stays
/// bounded, and its list within [`SETTLE_SPARE`] of them): a ramp seen
/// from its foot up joins the floor cell by cell,
/// and the level it leads to with it. Cells that changed and no beam of
/// the scan reached are marked as reached by beam `beam` at `t_s`.
pub(crate) fn settle_floors<S: CellStore>(
    store: &mut S,
    (rules, standing_m): (&Rules, Option<f32>),
    (beam, t_s): (u32, f64),
) {
    let mut work = store.take_work();
    settle_from(store, (rules, standing_m), (beam, t_s), &mut work);
    store.give_work(work);
}

fn settle_from<S: CellStore>(
    store: &mut S,
    (rules, standing_m): (&Rules, Option<f32>),
    (beam, t_s): (u32, f64),
    work: &mut Vec<CellIndex>,
) {
    store.ended_cells(work);
    work.retain(|&c| store.cell(c).is_some_and(|c| c.may_be_raised(rules)));
    let reached = work.len();
    // The work list grows past the reached cells by at most this many (its
    // room, kept by the grid, never has to grow).
    let room = reached + SETTLE_SPARE;
    let mut settle_and_spread = |c: CellIndex, work: &mut Vec<CellIndex>| {
        if settle_one(store, (rules, standing_m), (beam, t_s), c) && work.len() + 8 <= room {
            // The cells it is a neighbour of, or the cell beyond.
            work.extend(beside(c));
            work.extend(two_beside(c));
        }
    };
    // Every reached cell once, in order; then the cells their changes
    // reach, on and on, within the budget.
    for k in 0..reached {
        settle_and_spread(work[k], work);
    }
    let mut budget = 3 * reached;
    while work.len() > reached && budget > 0 {
        budget -= 1;
        if let Some(c) = work.pop() {
            settle_and_spread(c, work);
        }
    }
}

/// Settles cell `c` ([`Cell::settle`]) from its neighbours' floors and
/// those one further out; returns whether it changed.
fn settle_one<S: CellStore>(
    store: &mut S,
    (rules, standing_m): (&Rules, Option<f32>),
    (beam, t_s): (u32, f64),
    c: CellIndex,
) -> bool {
    let surface = |c| store.cell(c).and_then(|n| n.floor_surface(rules));
    let neighbours = beside(c).map(surface);
    let beyond = two_beside(c).map(surface);
    let Some(cell) = store.cell(c) else {
        return false;
    };
    let mut settled = *cell;
    if !settled.settle((neighbours, beyond), standing_m, rules) {
        return false;
    }
    if let Some(cell) = store.touch(c, beam, t_s) {
        settled.last_seen_s = cell.last_seen_s;
        *cell = settled;
    }
    true
}

/// How far [`settle_floors`]' work list may grow past the cells a scan
/// reached.
const SETTLE_SPARE: usize = 64;

/// Room kept for the cells a scan's beams end in: two a beam (the cell a
/// beam ends in, and the one it crossed a missing floor in) for the
/// LMS 200's most values a scan (801), with room to spare; a longer
/// scan grows it once.
const ENDS_PER_SCAN: usize = 4096;

/// The map's grid: `n × n` cells around the vehicle, held in a ring buffer.
///
/// World cell (x, y) lives in slot (x mod n, y mod n). The window is the
/// `n × n` block of world cells whose centre cell is [`Grid::centre`] (with
/// `n` even the centre is the cell just past the middle). When the vehicle
/// leaves the centre cell the window moves by whole cells: the slots of the
/// columns and rows that leave are reset and reused for those that enter;
/// nothing else is touched or copied. A move of a whole window or more
/// resets every slot once.
///
/// Beside the cells, each slot has a mark for the fusion (4 bytes, so that
/// a beam's walk over the grid reads and writes little memory): whether
/// the cell holds spans, and which beam of the scan being fused last
/// reached it. The cells' `last_seen_s` is written from the marks once per
/// scan, at its end, for the slots in `reached`.
#[derive(Clone, Debug)]
pub struct Grid {
    resolution_m: f64,
    n: usize,
    cells: Vec<Cell>,
    /// Per slot: [`SPANS`] when the cell holds spans, plus, shifted past
    /// it, 1 + the index of the last beam of the scan being fused to reach
    /// the cell (0 when none has).
    marks: Vec<u32>,
    /// The slots the scan being fused has reached, each once, in
    /// `reached[..reached_len]` (room for all, and one more).
    reached: Vec<u32>,
    reached_len: usize,
    /// Per slot row: the latest `last_seen_s` written into it since it was
    /// last reset (−∞ for none), so that [`Grid::cells_seen_since`] skips
    /// rows no beam reached.
    row_seen_s: Vec<f64>,
    /// Per slot: at least its cell's `last_seen_s` (equal but where a test
    /// wrote the cell by hand), kept apart from the cells so that a pass
    /// over what changed since some time reads 8 bytes a slot, not a cell.
    slot_seen_s: Vec<f64>,
    window_min: CellIndex,
    /// Slot of `window_min` along x and y.
    base: (usize, usize),
    placed: bool,
    /// The cells that left the window holding anything, when the whole map
    /// is kept.
    archive: Option<Archive>,
    /// Room for settling raised floors ([`settle_floors`]).
    settling: Vec<CellIndex>,
    /// The slots beams of the scan being fused ended in, in order.
    ended: Vec<u32>,
}

impl Grid {
    /// An unknown grid of `n × n` cells of `resolution_m`, centred on cell (0, 0).
    pub(crate) fn new(resolution_m: f64, n: usize) -> Grid {
        let mut grid = Grid {
            resolution_m,
            n,
            cells: vec![Cell::default(); n * n],
            marks: vec![0; n * n],
            reached: vec![0; n * n + 1],
            reached_len: 0,
            row_seen_s: vec![f64::NEG_INFINITY; n],
            slot_seen_s: vec![f64::NEG_INFINITY; n * n],
            window_min: CellIndex::default(),
            base: (0, 0),
            placed: false,
            archive: None,
            settling: Vec::with_capacity(ENDS_PER_SCAN + SETTLE_SPARE + 4),
            ended: Vec::with_capacity(ENDS_PER_SCAN),
        };
        grid.place(CellIndex::default());
        grid
    }

    /// The side of a cell, metres.
    pub fn resolution_m(&self) -> f64 {
        self.resolution_m
    }

    /// Cells per side of the window.
    pub fn cells_per_side(&self) -> usize {
        self.n
    }

    /// The world cells currently held.
    pub fn window(&self) -> CellRect {
        CellRect {
            min: self.window_min,
            width: self.n,
            height: self.n,
        }
    }

    /// The world cell holding the point (x, y): `floor(x / res)`, `floor(y / res)`.
    /// Non-finite coordinates saturate (NaN gives 0).
    pub fn cell_of(&self, x: f64, y: f64) -> CellIndex {
        CellIndex::containing(x, y, self.resolution_m)
    }

    /// The world coordinates of a cell's centre.
    pub fn cell_center(&self, c: CellIndex) -> (f64, f64) {
        c.centre(self.resolution_m)
    }

    /// The cell at `c`; `None` outside the window.
    pub fn get(&self, c: CellIndex) -> Option<&Cell> {
        self.slot(c).map(|i| &self.cells[i])
    }

    /// Every cell of the window with its index, row by row.
    pub fn cells(&self) -> impl Iterator<Item = (CellIndex, &Cell)> {
        self.window()
            .iter()
            .map(|c| (c, &self.cells[self.slot(c).unwrap_or(0)]))
    }

    /// The cells of the window a beam last reached at `since_s` or later
    /// ([`Cell::last_seen_s`]), in the order of [`Grid::cells`]. Rows that
    /// no beam has reached since are skipped whole, so a caller that looks
    /// at what changed since some time pays for the rows that changed.
    pub fn cells_seen_since(&self, since_s: f64) -> impl Iterator<Item = (CellIndex, &Cell)> {
        let window = self.window();
        let (n, base_row) = (self.n, self.base.1);
        (0..window.height)
            .filter(move |&dy| self.row_seen_s[(base_row + dy) % n] >= since_s)
            .flat_map(move |dy| {
                (0..window.width).filter_map(move |dx| {
                    let c = CellIndex::new(window.min.x + dx as i64, window.min.y + dy as i64);
                    let slot = self.slot(c)?;
                    if self.slot_seen_s[slot] < since_s {
                        return None;
                    }
                    let cell = &self.cells[slot];
                    (cell.last_seen_s >= since_s).then_some((c, cell))
                })
            })
    }

    /// What the window's known cells hold: how many, how many are
    /// obstacles and lethal, and the extent of their outer edges.
    pub fn census(&self) -> Census {
        let half = self.resolution_m / 2.0;
        let mut census = Census::default();
        for (index, cell) in self.known_cells() {
            census.known += 1;
            census.obstacle += u64::from(cell.class == Class::Obstacle);
            census.lethal += u64::from(cell.is_lethal());
            let centre = self.cell_center(index);
            census.extent = Some(match census.extent {
                None => Extent::square(centre, half),
                Some(e) => e.with_square(centre, half),
            });
        }
        census
    }

    /// From now on, keeps every cell that leaves the window holding
    /// anything (evidence, or a beam's visit), and puts it back when the
    /// window returns to it: the grid then holds a map of the whole drive,
    /// in memory that grows with the area seen (tiles of 64 × 64 cells,
    /// allocated when a cell of theirs first leaves).
    /// Beams still reach only the window, so a cell is what the scans made
    /// of it while it lay within half a window of the vehicle.
    /// [`Grid::known_cells`] and [`Grid::census`] then cover the whole map;
    /// the other views, the window alone.
    pub fn keep_whole_map(&mut self) {
        self.archive.get_or_insert_with(Archive::default);
    }

    /// True when the grid keeps the cells that leave its window.
    pub fn keeps_whole_map(&self) -> bool {
        self.archive.is_some()
    }

    /// Every known cell with its index: the window's, row by row, then,
    /// when the whole map is kept, those outside it (in no set order).
    pub fn known_cells(&self) -> impl Iterator<Item = (CellIndex, &Cell)> {
        let window = self.cells().filter(|(_, c)| c.is_known());
        let kept = self.archive.iter().flat_map(Archive::cells);
        window.chain(kept.filter(|(_, c)| c.is_known()))
    }

    /// How many cells the kept map outside the window has room for (0
    /// unless [`Grid::keep_whole_map`]).
    pub fn archived_capacity(&self) -> usize {
        self.archive.as_ref().map_or(0, Archive::capacity)
    }

    /// The window's centre cell: the vehicle's cell at the last scroll.
    pub fn centre(&self) -> CellIndex {
        let half = (self.n / 2) as i64;
        CellIndex::new(self.window_min.x + half, self.window_min.y + half)
    }

    /// How many cells the grid stores (always `n²`: storage never grows).
    pub fn capacity(&self) -> usize {
        self.cells.capacity()
    }

    /// Every cell unknown again, the kept map outside the window too.
    pub(crate) fn forget_all(&mut self) {
        self.reset_all();
        if let Some(archive) = &mut self.archive {
            *archive = Archive::default();
        }
    }

    /// Every cell of the window unknown again, in place.
    pub(crate) fn reset_all(&mut self) -> usize {
        self.cells.fill(Cell::default());
        self.marks.fill(0);
        self.row_seen_s.fill(f64::NEG_INFINITY);
        self.slot_seen_s.fill(f64::NEG_INFINITY);
        self.cells.len()
    }

    /// The cell at `c`, for tests that set cells by hand (and fuse nothing
    /// into them: the marks are left as they were).
    #[cfg(test)]
    pub(crate) fn cell_mut(&mut self, c: CellIndex) -> Option<&mut Cell> {
        let slot = self.slot(c)?;
        // Whatever the test writes, the row may have been seen.
        self.row_seen_s[slot / self.n] = f64::INFINITY;
        self.slot_seen_s[slot] = f64::INFINITY;
        Some(&mut self.cells[slot])
    }

    fn slot(&self, c: CellIndex) -> Option<usize> {
        let n = self.n;
        let dx = c.x.wrapping_sub(self.window_min.x) as u64;
        let dy = c.y.wrapping_sub(self.window_min.y) as u64;
        if dx >= n as u64 || dy >= n as u64 {
            return None;
        }
        let wrap = |base: usize, d: u64| {
            let s = base + d as usize;
            if s >= n { s - n } else { s }
        };
        Some(wrap(self.base.1, dy) * n + wrap(self.base.0, dx))
    }

    /// The window whose centre cell is `centre`.
    fn window_around(&self, centre: CellIndex) -> CellRect {
        let half = (self.n / 2) as i64;
        CellRect {
            min: CellIndex::new(centre.x.saturating_sub(half), centre.y.saturating_sub(half)),
            width: self.n,
            height: self.n,
        }
    }

    /// Puts the cells of the window that are not in `next` and hold
    /// anything into the archive, if there is one.
    fn archive_leaving(&mut self, next: CellRect) {
        let (ring, window) = (Ring::of(self), self.window());
        let Some(archive) = &mut self.archive else {
            return;
        };
        let cells = &self.cells;
        for_each_outside(window, next, |c| {
            let cell = &cells[ring.cursor(c).slot()];
            if holds_anything(cell) {
                archive.keep(c, cell);
            }
        });
    }

    /// Puts back the archived cells of the window that were not in
    /// `previous`, with their marks and their rows' times.
    fn restore_entering(&mut self, previous: CellRect) {
        let Some(mut archive) = self.archive.take() else {
            return;
        };
        for_each_outside(self.window(), previous, |c| {
            if let (Some(cell), Some(slot)) = (archive.take(c), self.slot(c)) {
                self.marks[slot] = spans_bit(&cell);
                let row = &mut self.row_seen_s[slot / self.n];
                *row = row.max(cell.last_seen_s);
                self.slot_seen_s[slot] = cell.last_seen_s;
                self.cells[slot] = cell;
            }
        });
        self.archive = Some(archive);
    }

    fn place(&mut self, centre: CellIndex) {
        self.window_min = self.window_around(centre).min;
        let n = self.n as i64;
        self.base = (
            self.window_min.x.rem_euclid(n) as usize,
            self.window_min.y.rem_euclid(n) as usize,
        );
    }

    /// Resets the slots of column `sx`, except those of the rows in
    /// `entering_rows` (they are reset whole afterwards).
    fn reset_column(&mut self, sx: usize, entering_rows: &std::ops::Range<i64>) -> usize {
        let n = self.n;
        let mut reset = 0;
        for sy in 0..n {
            // The world row of the (new) window that slot row `sy` holds.
            let offset = (sy + n - self.base.1) % n;
            if !entering_rows.contains(&(self.window_min.y + offset as i64)) {
                self.cells[sy * n + sx] = Cell::default();
                self.marks[sy * n + sx] = 0;
                self.slot_seen_s[sy * n + sx] = f64::NEG_INFINITY;
                reset += 1;
            }
        }
        reset
    }

    fn reset_row(&mut self, sy: usize) -> usize {
        let row = sy * self.n..(sy + 1) * self.n;
        self.cells[row.clone()].fill(Cell::default());
        self.marks[row.clone()].fill(0);
        self.slot_seen_s[row].fill(f64::NEG_INFINITY);
        self.row_seen_s[sy] = f64::NEG_INFINITY;
        self.n
    }
}

/// The bit of a slot's mark that says its cell holds spans.
const SPANS: u32 = 1;

/// The most beams of one scan the marks can tell apart: a longer scan is
/// fused in parts of this many, each ended by [`CellStore::end_scan`].
pub(crate) const MARKED_BEAMS: usize = (u32::MAX >> 1) as usize;

/// The mark of a slot last reached by beam `beam` (below [`MARKED_BEAMS`]),
/// without its [`SPANS`] bit.
fn stamp(beam: u32) -> u32 {
    (beam + 1) << 1
}

fn spans_bit(cell: &Cell) -> u32 {
    if cell.has_spans() { SPANS } else { 0 }
}

/// Where the window lies in the ring buffer, taken apart for a walk.
#[derive(Copy, Clone)]
struct Ring {
    n: i64,
    /// The world column and row held in slot column and row 0, or n of them before.
    origin: CellIndex,
}

impl Ring {
    fn of(grid: &Grid) -> Ring {
        Ring {
            n: grid.n as i64,
            origin: CellIndex::new(
                grid.window_min.x - grid.base.0 as i64,
                grid.window_min.y - grid.base.1 as i64,
            ),
        }
    }

    /// The world cell slot `slot` holds, the window starting at `min`.
    fn cell_of_slot(self, slot: usize, min: CellIndex) -> CellIndex {
        let n = self.n as usize;
        let unwrap = |s: usize, origin: i64, lo: i64| {
            let c = origin + s as i64;
            if c < lo { c + self.n } else { c }
        };
        CellIndex::new(
            unwrap(slot % n, self.origin.x, min.x),
            unwrap(slot / n, self.origin.y, min.y),
        )
    }

    /// The cursor of `c`, which lies inside the window.
    fn cursor(self, c: CellIndex) -> SlotCursor {
        let wrap = |d: i64| if d >= self.n { d - self.n } else { d };
        SlotCursor {
            column: wrap(c.x - self.origin.x),
            row: wrap(c.y - self.origin.y) * self.n,
            n: self.n,
        }
    }
}

/// A walk's place in the ring buffer ([`Cursor`]): the slot's column, and
/// the first slot of its row, stepped along with the walk's cell.
#[derive(Copy, Clone)]
struct SlotCursor {
    column: i64,
    row: i64,
    n: i64,
}

impl SlotCursor {
    fn slot(self) -> usize {
        (self.row + self.column) as usize
    }
}

impl Cursor for SlotCursor {
    fn step_x(&mut self, step: i64) {
        let c = self.column + step;
        // Off either edge: round to the other.
        self.column = if (c as u64) < self.n as u64 {
            c
        } else {
            c - step * self.n
        };
    }

    fn step_y(&mut self, step: i64) {
        let (r, all) = (self.row + step * self.n, self.n * self.n);
        self.row = if (r as u64) < all as u64 {
            r
        } else {
            r - step * all
        };
    }
}

/// Calls `f` on every cell of `a` that is not in `b`.
fn for_each_outside(a: CellRect, b: CellRect, mut f: impl FnMut(CellIndex)) {
    let (a_end, b_end) = (a.max_exclusive(), b.max_exclusive());
    let inside = |v: i64, lo: i64, hi: i64| lo <= v && v < hi;
    for x in a.min.x..a_end.x {
        let column_inside = inside(x, b.min.x, b_end.x);
        for y in a.min.y..a_end.y {
            if !column_inside || !inside(y, b.min.y, b_end.y) {
                f(CellIndex::new(x, y));
            }
        }
    }
}

/// The world cells `[from, to)` of one axis that enter when the window's
/// start moves from `old` to `new` (window `n` wide).
fn entering(old: i64, new: i64, n: i64) -> std::ops::Range<i64> {
    if new > old {
        (old + n).max(new)..new + n
    } else {
        new..old.min(new + n)
    }
}

impl CellStore for Grid {
    fn resolution_m(&self) -> f64 {
        self.resolution_m
    }

    fn walk(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        beam: u32,
        _t_s: f64,
        mut pass: impl FnMut(&mut Cell, f64, f64),
    ) -> usize {
        let (res, window) = (self.resolution_m, self.window());
        let ring = Ring::of(self);
        let stamp = stamp(beam);
        let mut reached = self.reached_len;
        let Grid {
            cells,
            marks,
            reached: list,
            ..
        } = self;
        let at = |c| ring.cursor(c);
        let visited = traverse_with(res, window, a, b, at, |_, cursor, t_in, t_out| {
            let slot = cursor.slot();
            let mark = marks[slot];
            // Listed once, the first time a beam of the scan reaches it.
            list[reached] = slot as u32;
            reached += usize::from(mark <= SPANS);
            marks[slot] = stamp | (mark & SPANS);
            if mark & SPANS != 0 {
                let cell = &mut cells[slot];
                pass(cell, t_in, t_out);
                marks[slot] = stamp | spans_bit(cell);
            }
        });
        self.reached_len = reached;
        visited
    }

    fn end_in(&mut self, c: CellIndex, beam: u32, _t_s: f64, f: impl FnOnce(&mut Cell)) -> bool {
        let Some(slot) = self.slot(c) else {
            return false;
        };
        if self.marks[slot] <= SPANS {
            self.reached[self.reached_len] = slot as u32;
            self.reached_len += 1;
        }
        let cell = &mut self.cells[slot];
        f(cell);
        self.marks[slot] = stamp(beam) | spans_bit(cell);
        self.ended.push(slot as u32);
        true
    }

    fn end_scan(&mut self, beams: &[scan::Beam]) {
        for &slot in &self.reached[..self.reached_len] {
            let mark = &mut self.marks[slot as usize];
            let beam = (*mark >> 1) as usize - 1;
            let t_s = beams[beam].t_s;
            self.cells[slot as usize].last_seen_s = t_s;
            self.slot_seen_s[slot as usize] = t_s;
            *mark &= SPANS;
            let row_seen = &mut self.row_seen_s[slot as usize / self.n];
            *row_seen = row_seen.max(t_s);
        }
        self.reached_len = 0;
        self.ended.clear();
    }

    fn ended_cells(&self, out: &mut Vec<CellIndex>) {
        let ring = Ring::of(self);
        out.clear();
        out.extend(
            self.ended
                .iter()
                .map(|&slot| ring.cell_of_slot(slot as usize, self.window_min)),
        );
    }

    fn cell(&self, c: CellIndex) -> Option<&Cell> {
        self.get(c)
    }

    fn take_work(&mut self) -> Vec<CellIndex> {
        std::mem::take(&mut self.settling)
    }

    fn give_work(&mut self, work: Vec<CellIndex>) {
        self.settling = work;
    }

    fn touch(&mut self, c: CellIndex, beam: u32, _t_s: f64) -> Option<&mut Cell> {
        let slot = self.slot(c)?;
        if self.marks[slot] <= SPANS {
            self.reached[self.reached_len] = slot as u32;
            self.reached_len += 1;
            self.marks[slot] = stamp(beam) | (self.marks[slot] & SPANS);
        }
        Some(&mut self.cells[slot])
    }

    fn scroll_to(&mut self, centre: CellIndex) -> usize {
        if !self.placed {
            self.placed = true;
            self.place(centre);
            return 0;
        }
        let (previous, next) = (self.window(), self.window_around(centre));
        if previous.min == next.min {
            return 0;
        }
        self.archive_leaving(next);
        let reset = self.move_window(centre);
        self.restore_entering(previous);
        reset
    }
}

impl Grid {
    /// Moves the window to `centre`, resetting the slots of the cells that
    /// enter; returns how many were reset.
    fn move_window(&mut self, centre: CellIndex) -> usize {
        let old = self.window_min;
        self.place(centre);
        let new = self.window_min;
        let n = self.n as i64;
        let (dx, dy) = (new.x.saturating_sub(old.x), new.y.saturating_sub(old.y));
        if dx.unsigned_abs() >= n as u64 || dy.unsigned_abs() >= n as u64 {
            return self.reset_all();
        }
        let rows = entering(old.y, new.y, n);
        let mut reset = 0;
        for w in entering(old.x, new.x, n) {
            reset += self.reset_column(w.rem_euclid(n) as usize, &rows);
        }
        for w in rows {
            reset += self.reset_row(w.rem_euclid(n) as usize);
        }
        reset
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::{COST_FREE, COST_LETHAL};
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn flooring_by_truncation_is_floor(v in prop_oneof![
            any::<f64>(),
            -1e20..1e20f64,
            -10.0..10.0f64,
            (-1000i64..1000).prop_map(|i| i as f64),
            (-1000i64..1000).prop_map(|i| f64::from_bits((i as f64).to_bits().wrapping_sub(1))),
        ]) {
            prop_assert_eq!(floor_to_i64(v), v.floor() as i64);
        }
    }

    #[test]
    fn flooring_the_edges_is_floor() {
        for v in [
            0.0,
            -0.0,
            -1e-300,
            1e-300,
            -0.5,
            0.5,
            -1.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN,
            9.3e18,
            -9.3e18,
            -9_223_372_036_854_775_808.0,
            9_223_372_036_854_774_784.0,
            4503599627370495.5,
            -4503599627370495.5,
        ] {
            assert_eq!(floor_to_i64(v), v.floor() as i64, "{v}");
        }
    }

    /// Sets the cell at `c` (inside the window) to `class` at `cost`.
    fn set(grid: &mut Grid, c: CellIndex, class: Class, cost: u8) {
        let cell = grid.cell_mut(c).expect("inside the window");
        cell.class = class;
        cell.cost = cost;
    }

    #[test]
    fn an_unknown_grid_has_an_empty_census() {
        let grid = Grid::new(0.1, 8);
        assert_eq!(grid.census(), Census::default());
    }

    #[test]
    fn the_census_counts_known_obstacle_and_lethal_cells_and_their_outer_edges() {
        // 0.5 m cells, a window of 8 × 8 centred on cell (0, 0): cells
        // -4..=3 on each axis.
        let mut grid = Grid::new(0.5, 8);
        set(&mut grid, CellIndex::new(-2, 1), Class::Floor, COST_FREE);
        set(
            &mut grid,
            CellIndex::new(3, -4),
            Class::Obstacle,
            COST_LETHAL,
        );
        set(&mut grid, CellIndex::new(0, 0), Class::Obstacle, 100);
        set(
            &mut grid,
            CellIndex::new(1, 2),
            Class::Overhang,
            COST_LETHAL,
        );
        // Lethal but unknown: not counted.
        set(
            &mut grid,
            CellIndex::new(-4, 3),
            Class::Unknown,
            COST_LETHAL,
        );
        let census = grid.census();
        assert_eq!(census.known, 4);
        assert_eq!(census.obstacle, 2);
        assert_eq!(census.lethal, 2);
        // Cell (i, j) spans [0.5 i, 0.5 (i + 1)) on each axis: x from
        // cell -2's left edge (-1.0) to cell 3's right edge (2.0), y from
        // cell -4's (-2.0) to cell 2's upper edge (1.5).
        assert_eq!(
            census.extent,
            Some(Extent {
                min_x_m: -1.0,
                min_y_m: -2.0,
                max_x_m: 2.0,
                max_y_m: 1.5,
            })
        );
    }

    #[test]
    fn one_known_cell_spans_its_own_square() {
        let mut grid = Grid::new(0.25, 4);
        set(
            &mut grid,
            CellIndex::new(1, -1),
            Class::DropOff,
            COST_LETHAL,
        );
        let census = grid.census();
        assert_eq!((census.known, census.obstacle, census.lethal), (1, 0, 1));
        assert_eq!(
            census.extent,
            Some(Extent {
                min_x_m: 0.25,
                min_y_m: -0.25,
                max_x_m: 0.5,
                max_y_m: 0.0,
            })
        );
    }
}
