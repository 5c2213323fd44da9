//! The bundled scenarios as regression suites: each tilted mount catches
//! every obstacle below the sensor in time, and its horizontal baseline
//! misses what the seed paper says a horizontal scanner misses.

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock, PoisonError};

use scenario::{NoObserver, RunOptions, Scenario, ScenarioReport, Status, run};

/// The report of bundled scenario `name`, which must pass. Each scenario
/// runs once however many tests ask for it (a run is deterministic); tests
/// asking for others run theirs meanwhile.
fn report(name: &str) -> ScenarioReport {
    type Runs = Mutex<HashMap<String, Arc<OnceLock<ScenarioReport>>>>;
    static RUNS: OnceLock<Runs> = OnceLock::new();
    let cell = {
        let mut runs = RUNS
            .get_or_init(Runs::default)
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        Arc::clone(runs.entry(name.to_string()).or_default())
    };
    cell.get_or_init(|| run_bundled(name)).clone()
}

fn run_bundled(name: &str) -> ScenarioReport {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"));
    let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let outcome =
        run(&scenario, RunOptions::default(), &mut NoObserver).unwrap_or_else(|e| panic!("{e}"));
    let report = outcome.report;
    assert!(report.passed, "{}", report.table());
    report
}

fn status(report: &ScenarioReport, id: &str) -> Status {
    report
        .obstacles
        .iter()
        .find(|o| o.id == id)
        .map_or_else(|| panic!("{id} not in {}", report.name), |o| o.status)
}

fn warning(report: &ScenarioReport, id: &str) -> f64 {
    report
        .obstacles
        .iter()
        .find(|o| o.id == id)
        .and_then(|o| o.warning_distance_m)
        .unwrap_or_else(|| panic!("{id} has no warning distance in {}", report.name))
}

/// The tilted and the horizontal run of one world, and the obstacles the
/// tilted one catches in time that the horizontal one does not; the two
/// reports, for further checks without running again.
fn compare(world: &str, caught_only_tilted: &[&str]) -> (ScenarioReport, ScenarioReport) {
    let tilted = report(world);
    let flat = report(&format!("{world}_horizontal"));
    for id in caught_only_tilted {
        assert_eq!(
            status(&tilted, id),
            Status::Detected,
            "{id}\n{}",
            tilted.table()
        );
        assert!(warning(&tilted, id) >= 1.0, "{id}\n{}", tilted.table());
        assert_ne!(
            status(&flat, id),
            Status::Detected,
            "{id}\n{}",
            flat.table()
        );
    }
    // Each passed its own expectations, false positives included (`report`).
    for r in [&tilted, &flat] {
        assert!(r.observed_cells > 0);
    }
    (tilted, flat)
}

#[test]
fn nist_hallway_the_tilted_scanner_catches_the_fountain() {
    // The lab bench's top, seen through the lab's doorway about 3° from
    // grazing, echoes too weakly to be caught from the hallway (the
    // scenario file says why); the hospital's desk is the table top caught.
    let (tilted, _) = compare("nist_hallway", &["water_fountain"]);
    // The wall cabinet above the sensor is the paper's stated limit.
    assert_eq!(status(&tilted, "wall_cabinet"), Status::Unobservable);
}

#[test]
fn hospital_ward_the_tilted_scanner_catches_iv_poles_carts_the_fountain_and_the_desk() {
    compare(
        "hospital_ward",
        &[
            "water_fountain",
            "iv_pole_1",
            "iv_pole_2",
            "cart_1",
            "cart_2",
            "cart_3",
            "desk",
        ],
    );
}

#[test]
fn glass_bridge_the_tilted_scanner_sees_the_glass_the_horizontal_one_runs_under() {
    compare("glass_bridge", &["glass_north", "glass_south"]);
}

#[test]
fn stairwell_only_the_tilted_scanner_sees_the_floor_end() {
    let (_, flat) = compare("stairwell", &["side_opening", "stairwell"]);
    assert_eq!(status(&flat, "stairwell"), Status::Unobservable);
}

#[test]
fn accessible_building_the_tilted_scanner_catches_the_fountain_and_maps_the_ramp_as_floor() {
    let (tilted, _) = compare("accessible_building", &["water_fountain", "ramp"]);
    // The ramp's surface and the mezzanine are floor: what the tilted
    // scanner saw of them is no false positive (they would be a quarter of
    // the cells it observed), and their edges are caught.
    assert!(tilted.false_positive_fraction < 0.05, "{}", tilted.table());
    assert_eq!(status(&tilted, "mezzanine"), Status::Detected);
    assert_eq!(status(&tilted, "step_1"), Status::Detected);
}

#[test]
fn nist_hallway_stop_the_stopping_robot_reaches_the_end_untouched_and_sees_what_the_open_loop_sees()
{
    let (open, stop) = (report("nist_hallway"), report("nist_hallway_stop"));
    assert_eq!(stop.controller, "stop");
    assert_eq!(
        stop.outcome,
        Some(scenario::OutcomeKind::ReachedGoal),
        "{}",
        stop.table()
    );
    assert!(stop.collisions.is_empty());
    assert!(stop.goal_distance_m.unwrap() <= 0.1);
    // Nothing on the path stops it, so it sees each obstacle as the open
    // loop does: the same statuses.
    let statuses = |r: &ScenarioReport| -> Vec<(String, Status)> {
        r.obstacles
            .iter()
            .map(|o| (o.id.clone(), o.status))
            .collect()
    };
    assert_eq!(statuses(&stop), statuses(&open));
}

#[test]
fn nist_hallway_drift_the_plan_keeps_the_drifting_robot_where_it_is() {
    // Its expectations hold (`report`), the pose error among them; the
    // odometry alone strays: 1 % long and 0.2° a metre over 23 m is 4.6°
    // of heading (the random walk moves it a little) and most of a metre.
    let drift = report("nist_hallway_drift");
    let l = drift
        .prior
        .as_ref()
        .and_then(|p| p.localisation.as_ref())
        .expect("localised");
    assert!(l.odometry_heading_error_deg.max > 3.0, "{l:?}");
    assert!(l.odometry_error_m.max > 0.5, "{l:?}");
    assert!(
        l.pose_error_m.max < 0.25 && l.heading_error_deg.max < 0.5,
        "{l:?}"
    );
    // Aligned, it sees the hallway as the run with exact odometry does:
    // each obstacle the same, but for the lab bench (seen only through
    // its doorway, and reported either way).
    let exact = report("nist_hallway");
    for o in &exact.obstacles {
        if o.id != "lab_bench" {
            assert_eq!(
                status(&drift, &o.id),
                o.status,
                "{}\n{}",
                o.id,
                drift.table()
            );
        }
    }
}
