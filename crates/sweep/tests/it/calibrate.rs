//! The calibration's objective against numbers worked out by hand, and
//! a fit that cannot end worse than where it started.

use std::path::Path;

use scenario::{NoObserver, RunOptions, Scenario, Status};
use sweep::calibrate::{self, FitOptions};

fn crate_scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(name);
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_run_costs_ten_a_failed_obstacle_and_a_hundredth_a_per_cent_of_wrong_cells() {
    let scenario = crate_scenario("calibrate_crate_slow.toml");
    let mut report = scenario::run(&scenario, RunOptions::default(), &mut NoObserver)
        .unwrap()
        .report;
    let template = report.obstacles[0].clone();
    let obstacle = |ok: bool, status: Status, warning: Option<f64>| scenario::ObstacleReport {
        ok,
        status,
        warning_distance_m: warning,
        ..template.clone()
    };
    report.obstacles = vec![
        obstacle(false, Status::Missed, None),
        obstacle(true, Status::Detected, Some(2.0)),
        obstacle(true, Status::Detected, Some(4.0)),
        obstacle(true, Status::Unobservable, None),
    ];
    (
        report.false_positive_cells,
        report.ghost_cells_in_path,
        report.observed_cells,
    ) = (30, 10, 1000);
    // 10 · 1 failed + 100 · 40 / 1000 − 0.1 · mean(2, 4) = 10 + 4 − 0.3.
    assert!((calibrate::run_cost(&report) - 13.7).abs() < 1e-12);
    report.obstacles.clear();
    (
        report.false_positive_cells,
        report.ghost_cells_in_path,
        report.observed_cells,
    ) = (0, 0, 0);
    assert_eq!(calibrate::run_cost(&report), 0.0);
}

#[test]
fn a_fit_keeps_the_defaults_unless_something_beats_them_and_says_what_it_tried() {
    let scenarios = [crate_scenario("calibrate_crate_fast.toml")];
    let options = FitOptions {
        rounds: 1,
        vary: vec!["occupied_threshold"],
        jobs: Some(2),
    };
    let fit = calibrate::fit(&scenarios, &options).unwrap();
    // ×0.5, ×0.7 and ×1.4 of 0.5 are tried; ×2 = 1.0 lies at the ceiling
    // and is tried too (a threshold may equal it).
    assert_eq!(fit.evaluated, 5);
    assert!(fit.best.cost <= fit.start.cost);
    let evaluated = calibrate::evaluate(&scenarios, &[fit.best.constants], Some(1)).unwrap();
    assert_eq!(evaluated[0].cost, fit.best.cost, "a run is deterministic");
    let t = fit.best.constants.occupied_threshold;
    assert!(
        [0.25, 0.35, 0.5, 0.7, 1.0]
            .iter()
            .any(|c| (t - c).abs() < 1e-12),
        "{t}"
    );
}
