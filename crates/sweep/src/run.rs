//! Running the points of a sweep, in parallel.

use rayon::prelude::*;
use scenario::{Observer, RunOptions, RunState};

use crate::SweepError;
use crate::analytic::{blind_zone_m, lookahead_m};
use crate::plan::{Plan, Point};
use crate::row::{Geometry, Row};
use crate::shard::Shard;

/// Progress units one point is worth.
pub const UNITS_PER_POINT: u64 = 1000;

/// Something that shows how far a sweep has got (a progress bar). Called
/// from the worker threads.
pub trait Progress: Sync {
    /// `units` more of the `points × UNITS_PER_POINT` are done.
    fn advance(&self, units: u64);
    /// One more point is finished.
    fn point_done(&self, _point: &Point) {}
}

/// A progress that shows nothing.
pub struct NoProgress;

impl Progress for NoProgress {
    fn advance(&self, _units: u64) {}
}

/// Reports a run's simulated time as progress units: `budget` for the
/// whole run.
struct RunProgress<'a> {
    progress: &'a dyn Progress,
    budget: u64,
    reported: u64,
}

impl Observer for RunProgress<'_> {
    fn scan(&mut self, state: &RunState<'_>) {
        let now = ((state.progress * self.budget as f64) as u64).min(self.budget);
        if now > self.reported {
            self.progress.advance(now - self.reported);
            self.reported = now;
        }
    }
}

/// Progress units trial `trial` of `trials` is worth: the point's units
/// shared out, the remainder to the last trial.
fn trial_budget(trial: u32, trials: u32) -> u64 {
    let share = UNITS_PER_POINT / u64::from(trials);
    if trial + 1 == trials {
        UNITS_PER_POINT - share * u64::from(trials - 1)
    } else {
        share
    }
}

/// Runs trial `trial` of one point and reduces it to its row.
pub fn run_trial(
    plan: &Plan,
    point: &Point,
    trial: u32,
    progress: &dyn Progress,
) -> Result<Row, SweepError> {
    let scenario = plan.scenario_at_trial(point, trial)?;
    let trials = plan.trial_errors().trials;
    let mut observer = RunProgress {
        progress,
        budget: trial_budget(trial, trials),
        reported: 0,
    };
    let failed = |source| SweepError::Run {
        scenario: scenario.name.clone(),
        tilt_deg: point.tilt_deg,
        height_m: point.height_m,
        speed_mps: point.speed_mps,
        source: Box::new(source),
    };
    let source = scenario::sim_source(&scenario, plan.world_at(point).clone()).map_err(failed)?;
    let outcome = scenario::run_with(&scenario, source, RunOptions::default(), &mut observer)
        .map_err(failed)?;
    progress.advance(observer.budget - observer.reported);
    if trial + 1 == trials {
        progress.point_done(point);
    }
    let max_range = scenario.units.max_range_m();
    let geometry = Geometry {
        lookahead_m: lookahead_m(&scenario.mount, max_range),
        blind_zone_m: blind_zone_m(
            &scenario.mount,
            scenario.variant,
            max_range,
            &scenario.robot,
        ),
    };
    Ok(Row::from_run(&scenario, &outcome.report, geometry))
}

/// Runs every trial of one point and reduces them to its row.
pub fn run_point(plan: &Plan, point: &Point, progress: &dyn Progress) -> Result<Row, SweepError> {
    let rows = (0..plan.trial_errors().trials)
        .map(|trial| run_trial(plan, point, trial, progress))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Row::from_trials(&rows).expect("a point runs at least one trial"))
}

/// Runs the points of `shard` on `jobs` threads (None: one per core) and
/// returns their rows in the canonical order. Each trial depends only on
/// its scenario, point and trial number, so the rows do not depend on
/// `jobs`; the trials of all points share the threads.
pub fn run_shard(
    plan: &Plan,
    shard: Shard,
    jobs: Option<usize>,
    progress: &dyn Progress,
) -> Result<Vec<Row>, SweepError> {
    let points = plan.shard_points(shard);
    let trials = plan.trial_errors().trials;
    let tasks: Vec<(&Point, u32)> = points
        .iter()
        .flat_map(|p| (0..trials).map(move |t| (p, t)))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| SweepError::Threads(e.to_string()))?;
    let rows: Vec<Row> = pool.install(|| {
        tasks
            .par_iter()
            .map(|(p, t)| run_trial(plan, p, *t, progress))
            .collect::<Result<_, _>>()
    })?;
    Ok(rows
        .chunks(trials as usize)
        .filter_map(Row::from_trials)
        .collect())
}
