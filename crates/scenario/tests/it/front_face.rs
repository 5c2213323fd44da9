//! A front face in plain view counts as a detection without waiting for a
//! share of the whole footprint to be swept; a few cells seen first (a
//! table's leg) still do not.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use map::CellIndex;
use scan::Pose2;
use scenario::judge::{MapView, hazard_cells};
use scenario::{Judge, NoObserver, ObstacleVerdict, Scenario, ScenarioReport, Status, run};
use world::World;

/// The scanner: tilted 12° down at 1.1 m, at the footprint's front (0.3 m
/// ahead of the reference point of the 0.6 m long default robot).
const MOUNT: &str = "[mount]\ntilt_deg = 12\nheight_m = 1.1\nforward_m = 0.3\n";

/// Where the scan line meets the floor ahead of the sensor: 1.1 m / tan 12°.
fn scan_line_reach_m() -> f64 {
    1.1 / 12f64.to_radians().tan()
}

/// Writes `world` (TOML) into a folder of its own under the tests' scratch
/// folder, with a scenario driving the default robot (1.2 m tall) from
/// x = 0 to x = `end_x` at 0.5 m/s; runs it and returns its report.
fn run_world(name: &str, world: &str, end_x: f64) -> ScenarioReport {
    let folder = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("front_face");
    std::fs::create_dir_all(&folder).unwrap();
    let world_file = format!("{name}_world.toml");
    std::fs::write(folder.join(&world_file), world).unwrap();
    let text = format!(
        "world = \"{world_file}\"\n{MOUNT}\
         [path]\nwaypoints = [[0.0, 0.0], [{end_x}, 0.0]]\nspeed_mps = 0.5\n\
         [expect]\nothers = \"any\"\n"
    );
    let path: PathBuf = folder.join(format!("{name}.toml"));
    let scenario = Scenario::parse(&text, Path::new(&path)).unwrap_or_else(|e| panic!("{e}"));
    run(&scenario, Default::default(), &mut NoObserver)
        .unwrap()
        .report
}

/// A bare floor with a 0.6 m deep, 0.8 m wide tool chest `height_m` tall,
/// its front face at x = 8 across the path.
fn tool_chest_world(height_m: f64) -> String {
    format!(
        "[floor]\nbounds = {{ min = [-2, -3], max = [12, 3] }}\n\
         [[obstacle]]\nid = \"chest\"\nkind = \"box\"\nat = [8.3, 0.0]\nsize_m = [0.6, 0.8, {height_m}]\n"
    )
}

fn verdict<'a>(report: &'a ScenarioReport, id: &str) -> &'a scenario::ObstacleReport {
    report
        .obstacles
        .iter()
        .find(|o| o.id == id)
        .unwrap_or_else(|| panic!("no `{id}` in\n{}", report.table()))
}

#[test]
fn a_tool_chest_below_the_scanner_is_detected_as_early_as_one_above_it() {
    // The robot stops at x = 7.5, its front (and the sensor) 0.2 m short
    // of the chest: close enough for the scan line to sweep the top of the
    // 1.0 m chest (from 0.1 m / tan 12° = 0.47 m away), not the taller one's.
    let low = run_world("chest_1_00", &tool_chest_world(1.0), 7.5);
    let tall = run_world("chest_1_15", &tool_chest_world(1.15), 7.5);
    let warning = |r: &ScenarioReport| {
        let chest = verdict(r, "chest");
        assert_eq!(chest.status, Status::Detected, "{}", r.table());
        chest.warning_distance_m.unwrap()
    };
    let (low_m, tall_m) = (warning(&low), warning(&tall));
    // Both fronts face the scanner from the start: the scan line meets the
    // chest's foot when the sensor (the robot's front) is 5.17 m from it,
    // and the whole face below 1.0 m is in view from there on. A scan or
    // two to mark it at 0.5 m/s costs centimetres, not metres.
    let reach = scan_line_reach_m();
    for (what, w) in [("1.0 m", low_m), ("1.15 m", tall_m)] {
        assert!(
            w > reach - 0.6 && w <= reach + 0.05,
            "the {what} chest was detected {w} m away; the scan line reaches {reach} m"
        );
    }
    assert!((low_m - tall_m).abs() < 0.25, "{low_m} vs {tall_m}");
}

use crate::by_hand::{RES, config};

/// A map that knows and marks exactly the cells it is given: lethal, or
/// held as drop-offs (missing floor).
#[derive(Default)]
struct MarkedMap {
    lethal: HashSet<CellIndex>,
    drop_off: HashSet<CellIndex>,
}

impl MapView for MarkedMap {
    fn is_lethal(&self, c: CellIndex) -> bool {
        self.lethal.contains(&c)
    }
    fn is_drop_off(&self, c: CellIndex) -> bool {
        self.drop_off.contains(&c)
    }
    fn cell_state(&self, c: CellIndex) -> Option<(bool, f64)> {
        (self.lethal.contains(&c) || self.drop_off.contains(&c)).then(|| (self.is_lethal(c), 0.0))
    }
    fn for_each_known(&self, f: &mut dyn FnMut(CellIndex, bool, f64)) {
        let mut known: Vec<CellIndex> = self.lethal.union(&self.drop_off).copied().collect();
        known.sort();
        for c in known {
            f(c, self.is_lethal(c), 0.0);
        }
    }
}

fn cells(xs: std::ops::RangeInclusive<i64>, ys: std::ops::RangeInclusive<i64>) -> Vec<CellIndex> {
    xs.flat_map(|x| ys.clone().map(move |y| CellIndex::new(x, y)))
        .collect()
}

/// Sweeps, in plan, the cells from x = 0 to `to_x` in rows `ys` (beams
/// from a robot on the x axis).
fn sweep_rows(judge: &mut Judge, ys: std::ops::RangeInclusive<i64>, to_x: f64) {
    for y in ys {
        let y = (y as f64 + 0.5) * RES;
        judge.sweep([0.0, y], [to_x, y]);
    }
}

fn parse_world(text: &str) -> World {
    World::parse(text, Path::new("front_face.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// A 1.2 × 0.8 m table 0.75 m high centred on (5.02, 0.02), its 5 cm legs
/// 3 cm in from the top's edge: the top (x 4.42–5.62, y −0.38 to 0.42)
/// covers cells x 44..=56, y −4..=4, and the near right leg (x 4.45–4.50,
/// y −0.35 to −0.30) lies in cell (44, −4).
fn table_world() -> World {
    parse_world(
        r#"
[floor]
bounds = { min = [-5, -5], max = [15, 5] }

[[obstacle]]
id = "table"
kind = "table"
at = [5.02, 0.02]
size_m = [1.2, 0.8]
height_m = 0.75
"#,
    )
}

#[test]
fn a_table_seen_first_by_its_leg_is_not_detected_from_the_leg_alone() {
    let world = table_world();
    let hazard = hazard_cells(&world, 0, &config());
    assert_eq!(hazard.len(), 13 * 9, "the top's footprint");
    assert!(cells(44..=56, -4..=4).iter().all(|c| hazard.contains(c)));
    let robot = Pose2::new(2.0, 0.0, 0.0);
    let mut judge = Judge::new(&world, config());
    judge.record_echo(0);
    // First only the leg is swept, and it is marked: all there is to see
    // so far is lethal.
    sweep_rows(&mut judge, -4..=-4, 4.45);
    let leg = MarkedMap {
        lethal: [CellIndex::new(44, -4)].into(),
        ..MarkedMap::default()
    };
    judge.evaluate(&leg, &world, &robot, 1.0);
    // Later beams pass under the top and over it and find only the leg.
    sweep_rows(&mut judge, -4..=4, 6.0);
    judge.evaluate(&leg, &world, &robot, 2.0);
    let v = &judge.verdicts(&world)[0];
    // The leg marks (44, −4) and (44, −3) of the near edge's 9 cells, 2
    // of them (a run of three quarters is 7), and 4 of the 117 swept.
    assert_eq!(v.status, Status::Missed, "{v:?}");

    // The same table whose near edge the map marks whole, while nothing
    // but that edge is swept yet: its front face is in plain view.
    let mut judge = Judge::new(&world, config());
    judge.record_echo(0);
    sweep_rows(&mut judge, -4..=4, 4.45);
    let edge = MarkedMap {
        lethal: cells(44..=44, -4..=4).into_iter().collect(),
        ..MarkedMap::default()
    };
    judge.evaluate(&edge, &world, &robot, 1.0);
    sweep_rows(&mut judge, -4..=4, 6.0);
    judge.evaluate(&edge, &world, &robot, 2.0);
    let v = &judge.verdicts(&world)[0];
    // Then the whole top is swept, and the edge (with its neighbour
    // column, one cell away) is 18 of 117: the share rule alone would
    // wait for more, but the face counted at 1 s, its cells' centres at
    // 4.45 less half a cell from the front at 2.3.
    assert_eq!(v.status, Status::Detected, "{v:?}");
    assert_eq!(v.first_detected_s, Some(1.0));
    assert!((v.warning_distance_m.unwrap() - 2.1).abs() < 1e-9, "{v:?}");
}

/// A loading dock's edge across the path: the floor ends at x = 6.02
/// over 4 m of width (a hole x 6.02–9.02, y −1.98 to 2.02: cells
/// x 60..=90, y −20..=20).
fn dock_world() -> World {
    parse_world(
        r#"
[floor]
bounds = { min = [-5, -5], max = [15, 5] }

[[obstacle]]
id = "dock"
kind = "drop_off"
min = [6.02, -1.98]
max = [9.02, 2.02]
depth_m = 1.2
"#,
    )
}

/// The dock judged on `map`, the robot at x = 2 (its front at 2.3), the
/// whole hole swept by beams running across it.
fn judge_dock(map: &MarkedMap) -> ObstacleVerdict {
    let world = dock_world();
    let hazard = hazard_cells(&world, 0, &config());
    assert_eq!(hazard.len(), 31 * 41, "the hole");
    assert!(cells(60..=90, -20..=20).iter().all(|c| hazard.contains(c)));
    let mut judge = Judge::new(&world, config());
    judge.record_echo(0);
    sweep_rows(&mut judge, -20..=20, 9.5);
    judge.evaluate(map, &world, &Pose2::new(2.0, 0.0, 0.0), 1.0);
    judge.verdicts(&world).remove(0)
}

#[test]
fn a_wide_drop_off_is_detected_when_its_near_edge_is_marked() {
    // The near edge, the column x = 60, drawn unbroken: 2 columns of the
    // 31 marked (with the one-cell tolerance), far below half the hole.
    let edge = cells(60..=60, -20..=20);
    let lethal_edge = MarkedMap {
        lethal: edge.iter().copied().collect(),
        ..MarkedMap::default()
    };
    let v = judge_dock(&lethal_edge);
    assert_eq!(v.status, Status::Detected, "{v:?}");
    // The edge's cells' centres at 6.05, less half a cell, from the front at 2.3.
    assert!((v.warning_distance_m.unwrap() - 3.7).abs() < 1e-9, "{v:?}");
    // The same edge held as missing floor rather than lethal.
    let dropped_edge = MarkedMap {
        drop_off: edge.iter().copied().collect(),
        ..MarkedMap::default()
    };
    assert_eq!(judge_dock(&dropped_edge).status, Status::Detected);
    // The edge marked one cell inside the hole still marks it (the one-cell tolerance).
    let inside = MarkedMap {
        lethal: cells(61..=61, -20..=20).into_iter().collect(),
        ..MarkedMap::default()
    };
    assert_eq!(judge_dock(&inside).status, Status::Detected);
}

#[test]
fn a_wide_drop_off_with_nothing_or_half_its_edge_marked_is_missed() {
    assert_eq!(judge_dock(&MarkedMap::default()).status, Status::Missed);
    // Half the edge (y ≥ 0, 21 of 41 cells and one more by tolerance):
    // short of three quarters of it (31).
    let half = MarkedMap {
        lethal: cells(60..=60, 0..=20).into_iter().collect(),
        ..MarkedMap::default()
    };
    assert_eq!(judge_dock(&half).status, Status::Missed);
    // The edge in two pieces: rows −20..=−3 and 3..=20 marked, 38 of 41
    // with the tolerance (−20..=−2 and 2..=20), but broken in the middle
    // (rows −1 to 1 unmarked): the longer run is 19, short of 31.
    let broken = MarkedMap {
        lethal: cells(60..=60, -20..=-3)
            .into_iter()
            .chain(cells(60..=60, 3..=20))
            .collect(),
        ..MarkedMap::default()
    };
    assert_eq!(judge_dock(&broken).status, Status::Missed);
}
