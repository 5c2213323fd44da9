//! Fitting the map's fusion constants on simulated runs, whose ground
//! truth says what the map should have shown (`cowcatcher calibrate`).
//!
//! The seed paper's constants are "learned off-line by analyzing and
//! testing data collected for this purpose": here the data are the
//! scenarios' runs, and the judge scores each against the world. A run's
//! cost ([`run_cost`]) is
//!
//! ```text
//! cost = 10 · (obstacles whose expectation failed: missed, or detected too late)
//!      + 100 · (false-positive cells + ghost cells in the robot's path) / observed cells
//!      − 0.1 · (mean warning distance of the detected obstacles, metres)
//! ```
//!
//! so one obstacle caught too late outweighs ten per cent of the map
//! wrong, and among constants alike in both, earlier detections win. A
//! set of scenarios costs the sum of its runs' costs.
//!
//! The fit ([`fit`]) is a coordinate search from the mapper's defaults
//! over the constants the evidence model rests on: `hit_rise`,
//! `pass_fall`, `pass_under_fall` and `occupied_threshold`
//! (`max_confidence` stays 1: scaling every confidence alike changes
//! nothing). Each round tries each constant in turn at a few multiples of
//! its current value (×0.5, ×0.7, ×1.4, ×2 in the first round, ×0.8,
//! ×0.9, ×1.1, ×1.25 in the next), keeps the best, and goes on to the
//! next constant; a rise or threshold above the ceiling is left out. Ties
//! keep the value tried first, so a fit is deterministic, and every run
//! of a round is independent, so they share the threads.
//!
//! [`cross_validate`] fits on all but each fold of the scenarios and
//! scores the held-out fold with the fit and with the defaults: what the
//! fit is worth on runs it has not seen.

use rayon::prelude::*;
use scenario::map_constants::{KEYS, MapConstants};
use scenario::{NoObserver, RunOptions, Scenario, ScenarioReport, Status};

use crate::SweepError;

/// What a missed or late obstacle costs ([`run_cost`]).
pub const FAILED_OBSTACLE_COST: f64 = 10.0;
/// What the whole map wrong costs (so a per cent costs a hundredth of it).
pub const WRONG_MAP_COST: f64 = 100.0;
/// What a metre of mean warning saves.
pub const WARNING_GAIN_PER_M: f64 = 0.1;

/// The multiples of a constant tried in each round, the last repeated.
pub const ROUND_FACTORS: [[f64; 4]; 2] = [[0.5, 0.7, 1.4, 2.0], [0.8, 0.9, 1.1, 1.25]];

/// A run's cost (see the [module](self)).
pub fn run_cost(report: &ScenarioReport) -> f64 {
    let failed = report.obstacles.iter().filter(|o| !o.ok).count() as f64;
    let wrong = (report.false_positive_cells + report.ghost_cells_in_path) as f64
        / report.observed_cells.max(1) as f64;
    let warnings: Vec<f64> = report
        .obstacles
        .iter()
        .filter(|o| o.status == Status::Detected)
        .filter_map(|o| o.warning_distance_m)
        .collect();
    let mean_warning = if warnings.is_empty() {
        0.0
    } else {
        warnings.iter().sum::<f64>() / warnings.len() as f64
    };
    FAILED_OBSTACLE_COST * failed + WRONG_MAP_COST * wrong - WARNING_GAIN_PER_M * mean_warning
}

/// Constants and what they cost on a set of scenarios.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The constants.
    pub constants: MapConstants,
    /// The sum of the runs' costs.
    pub cost: f64,
    /// Each scenario's cost, in the order given.
    pub costs: Vec<f64>,
}

/// How a fit searches.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOptions {
    /// Rounds of the coordinate search (default 2).
    pub rounds: usize,
    /// The constants varied, by name ([`scenario::map_constants::KEYS`];
    /// default [`FITTED`]).
    pub vary: Vec<&'static str>,
    /// Worker threads (`None`: one per core).
    pub jobs: Option<usize>,
}

/// The constants a fit varies by default: all but `max_confidence`.
pub const FITTED: [&str; 4] = [
    "hit_rise",
    "pass_fall",
    "pass_under_fall",
    "occupied_threshold",
];

impl Default for FitOptions {
    fn default() -> FitOptions {
        FitOptions {
            rounds: 2,
            vary: FITTED.to_vec(),
            jobs: None,
        }
    }
}

/// A fit: the best constants found and how many were tried.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// The defaults' evaluation.
    pub start: Evaluation,
    /// The best found.
    pub best: Evaluation,
    /// Constant sets evaluated (the defaults included).
    pub evaluated: usize,
}

/// One fold of a cross-validation.
#[derive(Clone, Debug, PartialEq)]
pub struct Fold {
    /// The scenarios held out (names).
    pub held_out: Vec<String>,
    /// The fit on the others.
    pub fit: Fit,
    /// The held-out scenarios' cost with the defaults.
    pub held_out_default_cost: f64,
    /// Their cost with the fold's fit.
    pub held_out_fitted_cost: f64,
}

/// Runs every scenario with each set of constants: evaluations in the
/// order given.
pub fn evaluate(
    scenarios: &[Scenario],
    candidates: &[MapConstants],
    jobs: Option<usize>,
) -> Result<Vec<Evaluation>, SweepError> {
    let tasks: Vec<(usize, usize)> = (0..candidates.len())
        .flat_map(|c| (0..scenarios.len()).map(move |s| (c, s)))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| SweepError::Threads(e.to_string()))?;
    let costs: Vec<f64> = pool.install(|| {
        tasks
            .par_iter()
            .map(|&(c, s)| run_with(&scenarios[s], &candidates[c]))
            .collect::<Result<_, _>>()
    })?;
    Ok(candidates
        .iter()
        .zip(costs.chunks(scenarios.len().max(1)))
        .map(|(constants, costs)| Evaluation {
            constants: *constants,
            cost: costs.iter().sum(),
            costs: costs.to_vec(),
        })
        .collect())
}

/// The cost of `scenario` run with `constants`.
fn run_with(scenario: &Scenario, constants: &MapConstants) -> Result<f64, SweepError> {
    let mut s = scenario.clone();
    constants.apply(&mut s.map.sensor);
    let outcome = scenario::run(&s, RunOptions::default(), &mut NoObserver).map_err(|source| {
        SweepError::Run {
            scenario: s.name.clone(),
            tilt_deg: s.mount.tilt_deg(),
            height_m: s.mount.height_m,
            speed_mps: s.path.speed_mps,
            source: Box::new(source),
        }
    })?;
    Ok(run_cost(&outcome.report))
}

/// Fits the constants on `scenarios` from the mapper's defaults (see the
/// [module](self)).
pub fn fit(scenarios: &[Scenario], options: &FitOptions) -> Result<Fit, SweepError> {
    let defaults = MapConstants::default();
    let start = evaluate(scenarios, &[defaults], options.jobs)?.remove(0);
    let mut best = start.clone();
    let mut evaluated = 1;
    for round in 0..options.rounds {
        let factors = ROUND_FACTORS[round.min(ROUND_FACTORS.len() - 1)];
        let varied = KEYS
            .iter()
            .enumerate()
            .filter(|(_, key)| options.vary.contains(key))
            .map(|(k, _)| k);
        for k in varied {
            let candidates: Vec<MapConstants> = factors
                .iter()
                .filter_map(|f| with_value(&best.constants, k, best.constants.values()[k] * f))
                .collect();
            evaluated += candidates.len();
            for e in evaluate(scenarios, &candidates, options.jobs)? {
                if e.cost < best.cost {
                    best = e;
                }
            }
        }
    }
    Ok(Fit {
        start,
        best,
        evaluated,
    })
}

/// `constants` with constant `k` (of [`MapConstants::values`]) set to
/// `value`, if they stay consistent (a rise and a threshold within the
/// ceiling).
fn with_value(constants: &MapConstants, k: usize, value: f64) -> Option<MapConstants> {
    let mut c = *constants;
    let slot = match k {
        0 => &mut c.hit_rise,
        1 => &mut c.pass_fall,
        2 => &mut c.pass_under_fall,
        3 => &mut c.max_confidence,
        _ => &mut c.occupied_threshold,
    };
    *slot = value;
    let sensor = c.applied(map::SensorModel::default());
    sensor.validated().is_ok().then_some(c)
}

/// Cross-validation over `folds` folds (scenario `i` held out in fold
/// `i mod folds`; `folds` at most the number of scenarios, at least 2).
pub fn cross_validate(
    scenarios: &[Scenario],
    folds: usize,
    options: &FitOptions,
) -> Result<Vec<Fold>, SweepError> {
    let folds = folds.clamp(2, scenarios.len().max(2));
    if scenarios.len() < 2 {
        return Err(SweepError::Plan(
            "cross-validation needs at least two scenarios".into(),
        ));
    }
    (0..folds)
        .map(|fold| {
            let in_fold = |i: &usize| i % folds == fold;
            let pick = |held: bool| -> Vec<Scenario> {
                scenarios
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| in_fold(i) == held)
                    .map(|(_, s)| s.clone())
                    .collect()
            };
            let (held, train) = (pick(true), pick(false));
            let fit = fit(&train, options)?;
            let scored = evaluate(
                &held,
                &[MapConstants::default(), fit.best.constants],
                options.jobs,
            )?;
            Ok(Fold {
                held_out: held.iter().map(|s| s.name.clone()).collect(),
                held_out_default_cost: scored[0].cost,
                held_out_fitted_cost: scored[1].cost,
                fit,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants_out_of_their_bounds_are_not_tried() {
        let d = MapConstants::default();
        // A threshold of 1.5 is above the ceiling of 1.
        assert_eq!(with_value(&d, 4, 1.5), None);
        assert_eq!(with_value(&d, 0, 2.0), None);
        let c = with_value(&d, 1, 0.16).unwrap();
        assert_eq!((c.pass_fall, c.hit_rise), (0.16, d.hit_rise));
    }
}
