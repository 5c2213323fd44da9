//! Holding the verdicts against the scenario's expectations.

use crate::judge::{ObstacleVerdict, Status};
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
    report.passed = report.failures.is_empty();
}

fn check_false_positives(scenario: &Scenario, report: &mut ScenarioReport) {
    let expect = &scenario.expect;
    if report.false_positive_fraction > expect.max_false_positive_fraction {
        report.failures.push(format!(
            "{} false-positive cells are {:.2} % of the {} observed, more than the {:.2} % tolerated",
            report.false_positive_cells,
            100.0 * report.false_positive_fraction,
            report.observed_cells,
            100.0 * expect.max_false_positive_fraction
        ));
    }
    if let Some(max) = expect.max_false_positive_cells
        && report.false_positive_cells > max
    {
        report.failures.push(format!(
            "{} false-positive cells, more than the {max} tolerated",
            report.false_positive_cells
        ));
    }
}

fn round3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}
