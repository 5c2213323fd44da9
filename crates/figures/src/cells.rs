//! The map's grid as the renderer draws it.

use map::Class;
use map::types::{ObjectType, TypeLayer};
use render::{Cell, CellClass};

/// The map's window, cell for cell: column `c`, row `r` of the result is
/// world cell `window.min + (c, r)`, so the result's origin is
/// `window.min · resolution` and its rows run along +y.
pub fn render_grid(grid: &map::Grid) -> render::Grid {
    let window = grid.window();
    let resolution_m = grid.resolution_m();
    let cells = window
        .iter()
        .map(|index| grid.get(index).map_or(Cell::UNSEEN, render_cell))
        .collect();
    render::Grid {
        origin_x_m: window.min.x as f64 * resolution_m,
        origin_y_m: window.min.y as f64 * resolution_m,
        resolution_m,
        width: window.width as u32,
        height: window.height as u32,
        cells,
    }
}

/// [`render_grid`] with each cell's leading object type from `types`
/// (floor left out: it is drawn as floor).
pub fn render_grid_typed(grid: &map::Grid, types: &TypeLayer) -> render::Grid {
    let mut out = render_grid(grid);
    for (cell, index) in out.cells.iter_mut().zip(grid.window().iter()) {
        cell.object_type = types
            .leading(index)
            .filter(|t| *t != ObjectType::Floor)
            .map(|t| t.index() as u8);
    }
    out
}

/// One map cell as the renderer's cell.
///
/// A cell no beam ever reached (class unknown, never seen) is
/// [`Cell::UNSEEN`]. A cell beams passed over without classifying it is
/// known with class [`CellClass::Unknown`] (drawn as "unclassified"): the
/// scanner saw through it, which is not nothing. The elevation is the
/// highest return ([`map::Cell::elevation_max_m`]) for floor, obstacles and
/// overhangs, the lowest one below the floor for a drop-off, and 0 where
/// the map has none (NaN layers).
pub fn render_cell(cell: &map::Cell) -> Cell {
    let seen = cell.is_known() || cell.last_seen_s.is_finite();
    if !seen {
        return Cell::UNSEEN;
    }
    Cell {
        known: true,
        class: render_class(cell.class),
        elevation_m: elevation_m(cell),
        lethal: cell.is_lethal(),
        object_type: None,
    }
}

/// The renderer's name for a map class.
pub fn render_class(class: Class) -> CellClass {
    match class {
        Class::Unknown => CellClass::Unknown,
        Class::Floor => CellClass::Floor,
        Class::Obstacle => CellClass::Obstacle,
        Class::Overhang => CellClass::Overhang,
        Class::DropOff => CellClass::DropOff,
    }
}

fn elevation_m(cell: &map::Cell) -> f32 {
    let value = match cell.class {
        Class::Unknown => 0.0,
        // `min` ignores a NaN: no return below the floor draws it at 0.
        Class::DropOff => cell.elevation_min_m.min(0.0),
        Class::Floor | Class::Obstacle | Class::Overhang => cell.elevation_max_m,
    };
    if value.is_finite() { value } else { 0.0 }
}
