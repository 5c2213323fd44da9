//! The whole map of a drive ([`map::Grid::keep_whole_map`]): a small
//! window that keeps what leaves it holds exactly the map of a window large
//! enough never to drop a cell, as long as every beam ends within the small
//! window. (Cells whose evidence is still below a class's threshold must
//! be kept too: keeping only known cells loses evidence a later beam would
//! have added to.)

use std::collections::BTreeMap;
use std::f64::consts::PI;

use crate::common::{Drive, seed_mount};
use map::synth::Scene;
use map::{Cell, CellIndex, Grid, MapConfig};
use scan::Pose2;

/// Every known cell of `grid`, by index.
fn known(grid: &Grid) -> BTreeMap<CellIndex, Cell> {
    grid.known_cells().map(|(c, cell)| (c, *cell)).collect()
}

/// Drives the hallway 10 m along +x, turns round and drives 8 m back,
/// mapping into a window of `size_m`, keeping the whole map when `whole`.
fn there_and_back(size_m: f64, whole: bool) -> Drive {
    let config = MapConfig {
        size_m,
        ..MapConfig::default()
    };
    let mut drive = Drive::new(config, seed_mount(), Pose2::default());
    if whole {
        drive.mapper.keep_whole_map();
    }
    let hallway = Scene::hallway_with_table();
    drive.run(&hallway, 1.0, Drive::scans_for(10.0, 1.0));
    drive.pose.yaw = PI;
    drive.run(&hallway, 1.0, Drive::scans_for(8.0, 1.0));
    drive
}

#[test]
fn a_small_window_keeping_what_leaves_it_holds_the_large_windows_map() {
    // 12° at 1.1 m: the scan plane meets the floor 1.1 / tan 12° = 5.18 m
    // ahead and the walls 1.2 m to either side, so no beam ends more than
    // √(5.18² + 1.2²) = 5.32 m from the sensor in plan: inside a 12 m
    // window's half (6 m), and a 40 m window drops nothing of this drive.
    let small = there_and_back(12.0, true);
    let large = there_and_back(40.0, false);
    let (small_map, large_map) = (known(small.grid()), known(large.grid()));
    assert!(large_map.len() > 10_000, "{} cells", large_map.len());
    assert_eq!(small_map.len(), large_map.len());
    let differing = large_map
        .iter()
        .filter(|(c, cell)| small_map.get(c) != Some(cell))
        .count();
    assert_eq!(differing, 0, "of {} cells", large_map.len());
    assert_eq!(small.grid().census(), large.grid().census());
    // The window itself holds only part of it, and the rest is kept in tiles.
    let in_window = small.grid().cells().filter(|(_, c)| c.is_known()).count();
    assert!(
        in_window + 2000 < large_map.len(),
        "{in_window} in the window"
    );
    assert!(small.grid().archived_capacity() > 0);
}

#[test]
fn without_keeping_a_small_window_forgets_what_it_left_behind() {
    let small = there_and_back(12.0, false);
    let large = there_and_back(40.0, false);
    assert!(known(small.grid()).len() + 2000 < known(large.grid()).len());
    assert_eq!(small.grid().archived_capacity(), 0);
}

#[test]
fn clearing_forgets_the_kept_map_too() {
    let mut drive = there_and_back(12.0, true);
    drive.mapper.clear();
    assert_eq!(drive.grid().known_cells().count(), 0);
    assert!(drive.grid().keeps_whole_map());
}
