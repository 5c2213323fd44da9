//! The floor's own hazards: a ramp within the robot's slope is floor, its
//! side drop is a hazard; a step it cannot take is; a gap its wheels roll
//! across is not. Worked out by hand from the world's numbers.

use std::path::Path;

use map::CellIndex;
use scenario::judge::hazard_cells;
use scenario::terrain::patch_hazard_cells;
use scenario::{JudgeConfig, RobotSpec};
use world::World;

const RES: f64 = 0.05;

/// A 1:12 ramp (0.5 m over 6 m, 4.76°) from x = 4 to 10 across y = −1..1,
/// a level landing at 0.5 m from x = 10 to 12, a 2 cm threshold at x = 1,
/// a 10 cm wide slot and a 40 cm wide pit in the ground floor.
const WORLD: &str = r#"
[[floor]]
bounds = { min = [-2, -5], max = [20, 5] }

[[floor]]
id = "ramp"
polygon = [[4, -1], [10, -1], [10, 1], [4, 1]]
rise_m = 0.5
run_m = 6

[[floor]]
id = "landing"
polygon = [[10, -1], [12, -1], [12, 1], [10, 1]]
z_m = 0.5

[[floor]]
id = "threshold"
at = [1, 0]
size = [0.1, 2]
z_m = 0.02

[[obstacle]]
id = "slot"
kind = "drop_off"
min = [14, -2]
max = [14.1, 2]

[[obstacle]]
id = "pit"
kind = "drop_off"
min = [16, -2]
max = [16.4, 2]
"#;

fn world() -> World {
    World::parse(WORLD, Path::new("terrain.toml")).unwrap()
}

fn robot() -> RobotSpec {
    RobotSpec::default()
}

fn centre(c: CellIndex) -> (f64, f64) {
    c.centre(RES)
}

#[test]
fn a_ramp_within_the_robot_s_slope_is_floor_and_its_side_drops_are_hazards() {
    let w = world();
    let ramp = w.find("ramp").unwrap();
    let cells = patch_hazard_cells(&w, ramp, &robot(), RES);
    let centres: Vec<(f64, f64)> = cells.iter().map(|&c| centre(c)).collect();
    // The ramp's surface is no hazard: nothing more than a cell in from
    // its sides, short of its top end.
    assert!(
        centres.iter().all(|&(x, y)| y.abs() > 0.9 || x > 9.9),
        "{centres:?}"
    );
    // Its foot is flush with the floor: no hazard until the ramp stands
    // 3 cm (the step) above the floor beside it, 0.36 m up the ramp.
    assert!(centres.iter().all(|&(x, _)| x > 4.36), "{centres:?}");
    // Both cells of the side drop are hazards wherever it is higher.
    let set: std::collections::HashSet<_> = cells.iter().copied().collect();
    for k in 88..199 {
        for y in [-1.025, -0.975, 0.975, 1.025] {
            let c = CellIndex::containing((f64::from(k) + 0.5) * RES, y, RES);
            assert!(set.contains(&c), "side drop at {:?}", centre(c));
        }
    }
    // At its top it meets the landing flush: no hazard there.
    assert!(!set.contains(&CellIndex::containing(9.975, 0.0, RES)));
}

#[test]
fn a_ramp_steeper_than_the_robot_climbs_is_a_hazard_all_over() {
    let w = world();
    let ramp = w.find("ramp").unwrap();
    let timid = RobotSpec {
        max_slope_deg: 4.0,
        ..robot()
    };
    let cells = patch_hazard_cells(&w, ramp, &timid, RES);
    // 6 m by 2 m of 5 cm cells: 120 × 40, every one.
    let inside = cells
        .iter()
        .filter(|&&c| {
            let (x, y) = centre(c);
            (4.0..10.0).contains(&x) && y.abs() < 1.0
        })
        .count();
    assert_eq!(inside, 120 * 40);
}

#[test]
fn a_landing_s_edge_is_a_step_and_a_threshold_below_the_step_height_is_not() {
    let w = world();
    let landing = patch_hazard_cells(&w, w.find("landing").unwrap(), &robot(), RES);
    // Its far end drops 0.5 m to the floor at x = 12: 40 cells each side
    // of it, across the landing's width.
    let end = landing
        .iter()
        .filter(|&&c| (centre(c).0 - 12.0).abs() < RES && centre(c).1.abs() < 1.0)
        .count();
    assert_eq!(end, 2 * 40);
    let threshold = patch_hazard_cells(&w, w.find("threshold").unwrap(), &robot(), RES);
    assert!(threshold.is_empty(), "{threshold:?}");
    // A robot that takes only 1 cm finds the 2 cm threshold in its way.
    let low = RobotSpec {
        step_height_m: 0.01,
        ..robot()
    };
    assert!(!patch_hazard_cells(&w, w.find("threshold").unwrap(), &low, RES).is_empty());
}

#[test]
fn a_gap_the_wheels_roll_across_is_no_hazard_and_a_wider_one_is() {
    // 0.2 m wheels dipping at most 3 cm: 2√(0.1² − 0.07²) = 0.143 m.
    let r = robot();
    assert!((r.crossable_gap_m() - 2.0 * (0.01f64 - 0.0049).sqrt()).abs() < 1e-12);
    let w = world();
    let config = JudgeConfig {
        resolution_m: RES,
        robot: r,
        detect_fraction: 0.5,
        min_swept_share: 0.25,
        grace_s: 1.0,
    };
    assert!(hazard_cells(&w, w.find("slot").unwrap(), &config).is_empty());
    let pit = hazard_cells(&w, w.find("pit").unwrap(), &config);
    assert!(!pit.is_empty());
}

/// A robot that drives up a 1:12 ramp onto a landing 0.5 m up, towards a
/// box there, with the `[errors]` keys `errors` (its IMU): the mapper's
/// height at the end and the report.
fn up_the_ramp(errors: &str) -> (f64, scenario::ScenarioReport) {
    let text = format!(
        "world = \"../tests/data/ramp_up_world.toml\"\n\
         [mount]\ntilt_deg = 12\nheight_m = 1.1\nforward_m = 0.3\n\
         [path]\nwaypoints = [[-3.0, 0.0], [11.5, 0.0]]\nspeed_mps = 0.5\n\
         [errors]\n{errors}\n"
    );
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/ramp_up.toml");
    let scenario = scenario::Scenario::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let outcome = scenario::run(&scenario, Default::default(), &mut scenario::NoObserver).unwrap();
    (outcome.mapper.height_m(), outcome.report)
}

#[test]
fn up_a_ramp_the_mapper_climbs_with_its_imu() {
    // On the ramp the body pitches 4.76° nose up: the floor 5 m ahead is
    // 5 · sin 4.76° ≈ 0.41 m off for a mapper that takes it as level, and
    // on the landing its scans are 0.5 m too low unless it climbed with
    // them. Without an IMU it stays at z = 0 and the landing is a field
    // of false positives.
    let (stayed, blind) = up_the_ramp("imu = false");
    assert_eq!(stayed, 0.0);
    assert!(
        blind.false_positive_fraction > 0.2,
        "{}",
        blind.false_positive_fraction
    );
    // With an IMU's pitch it climbs the 0.5 m and maps the ramp and the
    // landing as floor: the landing it leapt over as it pitched onto the
    // ramp and back (seen once or never) and, beyond, the landing it sees
    // standing level on it; false positives within the 2 % a scenario
    // tolerates; and the box standing on the landing seen. So with a fine
    // IMU (0.01°) and with the default one (0.1°, wandering over a
    // second), whose error the climb averages out.
    for (imu, climb_within_m) in [("imu_sigma_deg = 0.01", 0.01), ("", 0.02)] {
        let (climbed, report) = up_the_ramp(&format!("imu = true\n{imu}"));
        assert!(
            (climbed - 0.5).abs() < climb_within_m,
            "{imu}: climbed {climbed} m"
        );
        let crate_on_landing = report.obstacles.iter().find(|o| o.id == "crate").unwrap();
        assert_eq!(crate_on_landing.status, scenario::Status::Detected, "{imu}");
        assert!(
            report.false_positive_fraction < 0.02,
            "{imu}: {} false positives",
            report.false_positive_fraction
        );
    }
}

#[test]
fn a_lobby_written_from_the_docs_maps_its_ramp_as_floor_and_what_stands_on_its_level() {
    // tests/data/ramp_level_world.toml: a 1:12 ramp from x = 5 to 8.6 up
    // to a level 0.3 m up; a mesh chair and a box standing on the level,
    // a turned floor opening, a mirror, a pausing walker. The robot, with
    // the default IMU, drives up the ramp onto the level.
    let text = "world = \"../tests/data/ramp_level_world.toml\"\n\
         [mount]\ntilt_deg = 12\nheight_m = 1.1\nforward_m = 0.3\n\
         [path]\nwaypoints = [[-3.0, 0.0], [12.0, 0.0]]\nspeed_mps = 0.5\n\
         [errors]\nimu = true\n";
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/ramp_level.toml");
    let scenario = scenario::Scenario::parse(text, &path).unwrap_or_else(|e| panic!("{e}"));
    let outcome = scenario::run(&scenario, Default::default(), &mut scenario::NoObserver).unwrap();
    let report = &outcome.report;
    assert!(
        report.false_positive_fraction < 0.02,
        "{}",
        report.false_positive_fraction
    );
    for id in ["opening", "chair", "crate", "ramp", "level"] {
        let o = report.obstacles.iter().find(|o| o.id == id).unwrap();
        assert_eq!(o.status, scenario::Status::Detected, "{id}");
    }
    // The ramp's surface, clear of its sides, is floor at the ramp's
    // height: less than 1 % of it lethal (a few cells whose noise reads
    // them more than 3° steeper than they are).
    let grid = outcome.mapper.grid();
    let surface: Vec<_> = grid
        .cells()
        .filter(|(c, cell)| {
            let (x, y) = grid.cell_center(*c);
            cell.is_known() && (5.4..8.4).contains(&x) && y.abs() < 0.7
        })
        .collect();
    assert!(surface.len() > 1000, "{} cells", surface.len());
    let lethal = surface.iter().filter(|(_, cell)| cell.is_lethal()).count();
    assert!(
        lethal * 100 < surface.len(),
        "{lethal} of {} lethal",
        surface.len()
    );
    for (c, cell) in &surface {
        let (x, _) = grid.cell_center(*c);
        if let Some(z) = cell.raised_floor_m() {
            let truth = (x - 5.0) / 12.0;
            assert!(
                (f64::from(z) - truth).abs() < 0.03,
                "{x}: {z} against {truth}"
            );
        }
    }
}
