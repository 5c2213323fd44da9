//! Holding the verdicts against the scenario's expectations.

use crate::judge::{ObstacleVerdict, Status};
use crate::outcome::OutcomeKind;
use crate::report::{ObstacleReport, ScenarioReport};
use crate::spec::{Expected, Scenario};

/// Whether a status meets an expectation (ignoring the warning distance).
pub fn status_meets(status: Status, expected: Expected) -> bool {
    match expected {
        Expected::Detected => status == Status::Detected,
        Expected::Missed => status == Status::Missed,
        Expected::Unobservable => status == Status::Unobservable,
        Expected::NotDetected => status != Status::Detected,
        Expected::Any => true,
    }
}

/// Fills the report's obstacles, failures and verdict.
pub fn check_expectations(
    scenario: &Scenario,
    verdicts: &[ObstacleVerdict],
    report: &mut ScenarioReport,
) {
    let expect = &scenario.expect;
    for v in verdicts {
        let expected = expect.for_obstacle(&v.id).status;
        let min_warning = scenario.required_warning_m(&v.id);
        let mut ok = status_meets(v.status, expected);
        if !ok {
            report.failures.push(format!(
                "`{}` ({}) was {}, expected {}",
                v.id,
                v.kind.as_str(),
                v.status.name(),
                expected.name()
            ));
        }
        if let (true, Expected::Detected, Some(lost)) = (ok, expected, v.lost_s) {
            ok = false;
            report.failures.push(format!(
                "`{}` ({}) was detected at {:.2} s but lost at {:.2} s, before the robot passed it",
                v.id,
                v.kind.as_str(),
                v.first_detected_s.unwrap_or(f64::NAN),
                lost
            ));
        }
        if let (true, Expected::Detected, Some(min), Some(warning)) =
            (ok, expected, min_warning, v.warning_distance_m)
            && warning < min
        {
            ok = false;
            report.failures.push(format!(
                "`{}` ({}) was detected only {:.2} m away, expected at least {:.2} m",
                v.id,
                v.kind.as_str(),
                warning,
                min
            ));
        }
        report.obstacles.push(ObstacleReport {
            id: v.id.clone(),
            kind: v.kind,
            status: v.status,
            first_detected_s: v.first_detected_s.map(round3),
            warning_distance_m: v.warning_distance_m.map(round3),
            path_warning_distance_m: v.path_warning_distance_m.map(round3),
            expected,
            min_warning_m: if expected == Expected::Detected {
                min_warning
            } else {
                None
            },
            ok,
            hazard_cells: v.hazard_cells,
            swept_cells: v.swept_cells,
            lethal_fraction: round3(v.best_lethal_fraction),
            echoes: v.echoes,
            lost_s: v.lost_s.map(round3),
        });
    }
    for e in &expect.obstacles {
        if !verdicts.iter().any(|v| v.id == e.id) && e.status != Expected::Any {
            report.failures.push(format!(
                "`{}` is no hazard for this robot (nothing of it lies between {:.2} m and {:.2} m), so it cannot be {}",
                e.id,
                scenario.robot.step_height_m,
                scenario.robot.height_m,
                e.status.name()
            ));
        }
    }
    check_false_positives(scenario, report);
    check_outcome(scenario, report);
    check_pose_error(scenario, report);
    report.passed = report.failures.is_empty();
}

/// The localised pose's largest error against `max_pose_error_m`.
fn check_pose_error(scenario: &Scenario, report: &mut ScenarioReport) {
    let Some(max) = scenario.expect.max_pose_error_m else {
        return;
    };
    let localisation = report.prior.as_ref().and_then(|p| p.localisation.as_ref());
    let failure = match localisation {
        None => Some(
            "no localisation to judge (`max_pose_error_m` needs `[prior]` with `localise`)"
                .to_string(),
        ),
        Some(l) if l.pose_error_m.max > max => Some(format!(
            "the localised pose strayed {:.3} m from the truth, more than the {max} m tolerated (odometry alone: {:.3} m)",
            l.pose_error_m.max, l.odometry_error_m.max
        )),
        Some(_) => None,
    };
    report.failures.extend(failure);
}

/// The run's end against `outcome` and `no_collision`.
fn check_outcome(scenario: &Scenario, report: &mut ScenarioReport) {
    let expect = &scenario.expect;
    if let Some(wanted) = expect.outcome
        && report.outcome != Some(wanted)
    {
        let was = report.outcome.map_or("cut short", OutcomeKind::name);
        report
            .failures
            .push(format!("the run ended {was}, expected {}", wanted.name()));
    }
    if expect.no_collision
        && let Some(first) = report.collisions.first()
    {
        report.failures.push(format!(
            "the robot collided with `{}` ({}) at {:.2} s, at {:.2} m/s ({} collisions in all)",
            first.with,
            first.kind.as_str(),
            first.t_s,
            first.speed_mps,
            report.collisions.len()
        ));
    }
}

/// The false positives against the tolerance; the ghosts in the robot's
/// path ahead count with them, unless the scenario tolerates them apart
/// (`max_ghost_cells_in_path`): a planner stops for either.
fn check_false_positives(scenario: &Scenario, report: &mut ScenarioReport) {
    let expect = &scenario.expect;
    let in_path = match expect.max_ghost_cells_in_path {
        Some(max) => {
            if report.ghost_cells_in_path > max {
                report.failures.push(format!(
                    "{} ghost cells in the robot's path, more than the {max} tolerated",
                    report.ghost_cells_in_path
                ));
            }
            0
        }
        None => report.ghost_cells_in_path,
    };
    let counted = report.false_positive_cells + in_path;
    let what = if in_path > 0 {
        format!(
            "{} false-positive cells and {in_path} ghost cells in the robot's path",
            report.false_positive_cells
        )
    } else {
        format!("{} false-positive cells", report.false_positive_cells)
    };
    let fraction = if report.observed_cells > 0 {
        counted as f64 / report.observed_cells as f64
    } else {
        report.false_positive_fraction
    };
    if fraction > expect.max_false_positive_fraction {
        report.failures.push(format!(
            "{what} are {:.2} % of the {} observed, more than the {:.2} % tolerated",
            100.0 * fraction,
            report.observed_cells,
            100.0 * expect.max_false_positive_fraction
        ));
    }
    if let Some(max) = expect.max_false_positive_cells
        && counted > max
    {
        report
            .failures
            .push(format!("{what}, more than the {max} tolerated"));
    }
}

fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::report::tests::report;

    /// The crate-ahead scenario's crate, detected at 2 s from 3 m, lost
    /// (or not) at `lost_s`.
    fn crate_verdict(lost_s: Option<f64>) -> ObstacleVerdict {
        ObstacleVerdict {
            index: 0,
            id: "crate".into(),
            kind: world::Kind::Box,
            status: Status::Detected,
            first_detected_s: Some(2.0),
            warning_distance_m: Some(3.0),
            path_warning_distance_m: Some(3.0),
            hazard_cells: 40,
            swept_cells: 30,
            best_lethal_fraction: 0.8,
            echoes: 100,
            lost_s,
        }
    }

    #[test]
    fn a_detection_lost_before_the_robot_passed_fails_a_detected_expectation() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/crate_ahead.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let scenario = Scenario::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"));
        let mut held = report(false, Vec::new());
        check_expectations(&scenario, &[crate_verdict(None)], &mut held);
        assert!(held.failures.is_empty(), "{:?}", held.failures);
        assert!(held.obstacles[0].ok);
        let mut lost = report(false, Vec::new());
        check_expectations(&scenario, &[crate_verdict(Some(4.25))], &mut lost);
        assert_eq!(
            lost.failures,
            ["`crate` (box) was detected at 2.00 s but lost at 4.25 s, before the robot passed it"]
        );
        assert!(!lost.obstacles[0].ok && !lost.passed);
        assert_eq!(lost.obstacles[0].lost_s, Some(4.25));
    }

    #[test]
    fn ghosts_in_the_robot_s_path_count_with_the_false_positives_unless_tolerated_apart() {
        // 9000 cells observed, 3 false positives: 0.03 %. With 200 ghost
        // cells in the path, 203 cells are 2.26 %, above the 2 % tolerated.
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/crate_ahead.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let mut scenario = Scenario::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"));
        let mut ghosts = report(false, Vec::new());
        ghosts.ghost_cells_in_path = 200;
        check_false_positives(&scenario, &mut ghosts);
        assert_eq!(
            ghosts.failures,
            [
                "3 false-positive cells and 200 ghost cells in the robot's path are 2.26 % of the 9000 observed, more than the 2.00 % tolerated"
            ]
        );
        // Tolerated apart: 200 is within 250, and 3 false positives pass.
        scenario.expect.max_ghost_cells_in_path = Some(250);
        ghosts.failures.clear();
        check_false_positives(&scenario, &mut ghosts);
        assert!(ghosts.failures.is_empty(), "{:?}", ghosts.failures);
        scenario.expect.max_ghost_cells_in_path = Some(150);
        check_false_positives(&scenario, &mut ghosts);
        assert_eq!(
            ghosts.failures,
            ["200 ghost cells in the robot's path, more than the 150 tolerated"]
        );
    }
}
