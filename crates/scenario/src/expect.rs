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
}
