//! The map's elevation against the world's true surface, as users read
//! it: apart over open floor, over obstacles' tops and along edges.
//!
//! A known cell's error is its sensed elevation (the highest return in
//! it) less the highest true surface over its square, clipped at the
//! sensor's height (a scanner looking down sees nothing above itself).
//! A cell is an *edge* when the true surface over the 3 × 3 cells around
//! it reaches more than [`EDGE_STEP_M`] above or below its own (a wall's
//! face, a table's rim, a step): there a return a centimetre off lands in
//! the neighbour's cell, and one cell's error says nothing of the map.
//! Of the rest, a cell is *open floor* when its true surface is the
//! floor's, *above the sensor* when its true surface reaches the sensor's
//! height (a wall's inside: its top is never seen, so its error says
//! nothing; it counts in the RMS alone), and an *obstacle top* otherwise.

use std::collections::HashMap;

use map::{CellIndex, Mapper};
use serde::{Deserialize, Serialize};
use world::World;

/// How far the true surface around a cell may rise or fall from its own
/// before the cell counts as an edge, metres: the robot's default step.
pub const EDGE_STEP_M: f64 = 0.03;

/// How far above the floor a cell's true surface may lie and still be
/// open floor, metres (a threshold strip is floor; a mat is not).
const FLOOR_BAND_M: f64 = 0.015;

/// Where a cell lies, for its elevation error.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Place {
    /// The floor, with no edge within a cell.
    OpenFloor,
    /// An obstacle's top (or a drop-off's bottom), with no edge within a
    /// cell.
    ObstacleTop,
    /// Within a cell of a rise or fall of the true surface.
    Edge,
    /// Inside something that reaches the sensor's height.
    AboveSensor,
}

/// One kind of cell's absolute elevation errors.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ErrorSummary {
    /// Known cells of this kind.
    pub cells: u64,
    /// Their median absolute error, metres (0 with no cell).
    pub median_m: f64,
    /// Their 95th percentile absolute error, metres (0 with no cell).
    pub p95_m: f64,
}

/// The elevation errors by where the cells lie.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ElevationErrors {
    /// Over open floor.
    pub open_floor: ErrorSummary,
    /// Over obstacles' tops.
    pub obstacle_tops: ErrorSummary,
    /// Along edges.
    pub edges: ErrorSummary,
}

/// The true surface over the square of side `side` centred on (x, y),
/// clipped at `visible_up_to_m`.
fn truth_over(world: &World, (x, y): (f64, f64), side: f64, visible_up_to_m: f64) -> f64 {
    let half = side / 2.0;
    world
        .surface_height_over([x - half, y - half], [x + half, y + half])
        .min(visible_up_to_m)
}

/// Where the cell centred on (x, y) lies, given its true surface `own`
/// and its four neighbours' (−x, +x, −y, +y), clipped at the sensor's
/// height `visible_up_to_m`.
pub fn place_of(
    world: &World,
    (x, y): (f64, f64),
    (own, around): (f64, [f64; 4]),
    visible_up_to_m: f64,
) -> Place {
    let edge = around.iter().any(|&z| !(z - own).abs().le(&EDGE_STEP_M));
    let floor = world.floor_at(x, y).map_or(0.0, |f| f.z_m);
    if edge {
        Place::Edge
    } else if (own - floor).abs() <= FLOOR_BAND_M {
        Place::OpenFloor
    } else if own >= visible_up_to_m {
        Place::AboveSensor
    } else {
        Place::ObstacleTop
    }
}

/// The median and 95th percentile of `errors` (absolute values, any order).
pub fn summary(mut errors: Vec<f64>) -> ErrorSummary {
    if errors.is_empty() {
        return ErrorSummary::default();
    }
    errors.sort_by(f64::total_cmp);
    let at =
        |q: f64| errors[((q * (errors.len() - 1) as f64).round() as usize).min(errors.len() - 1)];
    ErrorSummary {
        cells: errors.len() as u64,
        median_m: at(0.5),
        p95_m: at(0.95),
    }
}

/// Each known cell's sensed elevation error and where it lies, in the
/// grid's order (so that sums over them come out the same every run).
fn cell_errors(mapper: &Mapper, world: &World, visible_up_to_m: f64) -> Vec<(Place, f64)> {
    let grid = mapper.grid();
    let res = grid.resolution_m();
    let truth_of = |c: CellIndex| truth_over(world, grid.cell_center(c), res, visible_up_to_m);
    let known: Vec<(CellIndex, f64, f32)> = grid
        .cells()
        .filter(|(_, cell)| cell.is_known())
        .map(|(c, cell)| {
            let sensed = if cell.elevation_max_m.is_finite() {
                cell.elevation_max_m
            } else {
                cell.elevation_mean_m
            };
            (c, truth_of(c), sensed)
        })
        .collect();
    // Each known cell's truth once; a neighbour no beam reached on demand.
    let truths: HashMap<CellIndex, f64> = known.iter().map(|&(c, t, _)| (c, t)).collect();
    let truth_at = |c: CellIndex| truths.get(&c).copied().unwrap_or_else(|| truth_of(c));
    known
        .iter()
        .filter_map(|&(c, own, sensed)| {
            let around = [(-1, 0), (1, 0), (0, -1), (0, 1)]
                .map(|(dx, dy)| truth_at(CellIndex::new(c.x + dx, c.y + dy)));
            let place = place_of(world, grid.cell_center(c), (own, around), visible_up_to_m);
            let error = f64::from(sensed) - own;
            error.is_finite().then_some((place, error))
        })
        .collect()
}

/// The RMS of every known cell's elevation error, and the absolute
/// errors' median and 95th percentile by where the cells lie.
pub fn elevation_errors(
    mapper: &Mapper,
    world: &World,
    visible_up_to_m: f64,
) -> (f64, ElevationErrors) {
    let errors = cell_errors(mapper, world, visible_up_to_m);
    let rmse = if errors.is_empty() {
        0.0
    } else {
        (errors.iter().map(|(_, e)| e * e).sum::<f64>() / errors.len() as f64).sqrt()
    };
    let of = |place: Place| {
        summary(
            errors
                .iter()
                .filter(|(p, _)| *p == place)
                .map(|(_, e)| e.abs())
                .collect(),
        )
    };
    (
        rmse,
        ElevationErrors {
            open_floor: of(Place::OpenFloor),
            obstacle_tops: of(Place::ObstacleTop),
            edges: of(Place::Edge),
        },
    )
}

/// The RMS of every known cell's elevation error, metres.
pub fn elevation_rmse(mapper: &Mapper, world: &World, visible_up_to_m: f64) -> f64 {
    elevation_errors(mapper, world, visible_up_to_m).0
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    #[test]
    fn the_median_and_95th_percentile_are_the_middle_and_the_nineteenth_of_twenty() {
        let errors: Vec<f64> = (1..=21).rev().map(|k| f64::from(k) / 100.0).collect();
        let s = summary(errors);
        assert_eq!(s.cells, 21);
        assert!((s.median_m - 0.11).abs() < 1e-12);
        assert!((s.p95_m - 0.20).abs() < 1e-12);
        assert_eq!(summary(Vec::new()), ErrorSummary::default());
    }

    #[test]
    fn a_cell_is_open_floor_a_top_or_an_edge_by_the_true_surface_around_it() {
        // A 1 m box 0.5 m high centred on (5.01, 0) (x 4.51..5.51, clear
        // of the cells' boundaries): 5 cm cells.
        let world = World::parse(
            "[floor]\nbounds = { min = [0, -3], max = [10, 3] }\n\
             [[obstacle]]\nid = \"b\"\nkind = \"box\"\nat = [5.01, 0]\nsize_m = [1, 1, 0.5]\n",
            Path::new("e.toml"),
        )
        .unwrap();
        let truth = |x: f64| truth_over(&world, (x, 0.025), 0.05, 1.1);
        let place = |x: f64| {
            let around = [truth(x - 0.05), truth(x + 0.05), truth(x), truth(x)];
            place_of(&world, (x, 0.025), (truth(x), around), 1.1)
        };
        assert_eq!(place(2.025), Place::OpenFloor);
        assert_eq!(place(5.025), Place::ObstacleTop);
        // The cells either side of the face at x = 4.51.
        assert_eq!(place(4.475), Place::Edge);
        assert_eq!(place(4.525), Place::Edge);
        // Two cells off the face: floor again, and the top.
        assert_eq!(place(4.425), Place::OpenFloor);
        assert_eq!(place(4.575), Place::ObstacleTop);
        // A top at the sensor's height (clipped there) is above it.
        let tall = place_of(&world, (5.025, 0.025), (0.5, [0.5; 4]), 0.5);
        assert_eq!(tall, Place::AboveSensor);
    }
}
