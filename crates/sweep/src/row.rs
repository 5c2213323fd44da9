//! One row of a sweep: a scenario run at one mount and speed, reduced to
//! the numbers that compare mounts.

use std::cmp::Ordering;

use scenario::{Expected, ObstacleReport, Scenario, ScenarioReport, Status};

use crate::axis::format_value;

/// One scenario × mount × speed.
///
/// The *targets* of a scenario are the obstacles its `[[expect.obstacle]]`
/// list names with a status other than `unobservable` or `any` (a baseline
/// scenario that expects the horizontal mount to *miss* a table names a
/// hazard all the same), plus every other obstacle when it says
/// `others = "detected"`; when that leaves none, every obstacle the judge
/// follows is a target. Obstacles a scenario expects unobservable (an
/// overhang above the sensor) are the scenario's stated limit, not
/// something to tune the mount for; they still count in `obstacles`,
/// `detected`, `missed` and `unobservable`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The scenario's name.
    pub scenario: String,
    /// Downward tilt, degrees.
    pub tilt_deg: f64,
    /// Height of the scan centre, metres.
    pub height_m: f64,
    /// Obstacles with a hazard footprint for the scenario's robot.
    pub obstacles: u32,
    /// Of those, how many were detected.
    pub detected: u32,
    /// … returned echoes but were never detected.
    pub missed: u32,
    /// … returned no echo at all.
    pub unobservable: u32,
    /// The least warning distance over the targets that were detected
    /// (None when none was); a target that was not detected gave no
    /// warning at all and is listed in `undetected_targets` instead.
    pub min_warning_distance_m: Option<f64>,
    /// Distinct cells ever lethal away from every hazard footprint.
    pub false_positive_cells: u64,
    /// See [`crate::blind_zone_m`].
    pub blind_zone_m: Option<f64>,
    /// See [`crate::lookahead_m`].
    pub lookahead_m: Option<f64>,
    /// The robot's speed, m/s.
    pub speed_mps: f64,
    /// Its stopping distance at that speed (reaction plus braking), metres.
    pub stopping_distance_m: f64,
    /// How many targets the scenario has.
    pub targets: u32,
    /// How many of them were detected.
    pub targets_detected: u32,
    /// Every target detected at least its required warning away: the
    /// stopping distance, or the scenario's `min_warning_m` when larger.
    pub in_time: bool,
    /// Whether the scenario's own expectations held at this mount and speed.
    pub passed: bool,
    /// Distinct cells the map ever knew.
    pub observed_cells: u64,
    /// Distinct cells ever lethal where a moving obstacle had been.
    pub ghost_cells: u64,
    /// The detected target with the least warning (the one that sets
    /// `min_warning_distance_m`).
    pub nearest_target: Option<String>,
    /// Targets not detected (missed or unobservable), sorted.
    pub undetected_targets: Vec<String>,
    /// Targets detected with less than their required warning, sorted.
    pub late_targets: Vec<String>,
    /// How many trials the point ran, each with its own draws of the
    /// scenario's errors. The columns above are the first trial's.
    pub trials: u32,
    /// The share of trials that detected every target in time.
    pub p_all_detected: f64,
    /// The 5th percentile over trials (nearest rank) of each trial's least
    /// warning over the targets, a trial that left a target undetected
    /// counting 0; None when the scenario has no target.
    pub min_warning_p05_m: Option<f64>,
    /// The 95th percentile over trials (nearest rank) of the share of
    /// observed cells that were false positives.
    pub false_positive_fraction_p95: f64,
    /// The most false-positive cells any trial's map held as drop-offs.
    pub phantom_drop_off_cells: u64,
    /// Each target that some trial failed to detect in time, with how many
    /// trials did, sorted by id.
    pub failing_targets: Vec<(String, u32)>,
    /// How the (first trial's) run ended: `reached_goal`, `stopped`,
    /// `collided`, `stuck`; empty when it was cut short.
    pub outcome: String,
    /// How many collisions the robot's body had, over all trials: a mount
    /// whose runs collide is never recommended.
    pub collisions: u32,
    /// When a closed-loop run ended standing before a lethal cell, the
    /// clearance to what it stood before, metres (the first trial's).
    pub stopped_clearance_m: Option<f64>,
}

/// The CSV header, in column order.
pub const COLUMNS: [&str; 31] = [
    "scenario",
    "tilt_deg",
    "height_m",
    "obstacles",
    "detected",
    "missed",
    "unobservable",
    "min_warning_distance_m",
    "false_positive_cells",
    "blind_zone_m",
    "lookahead_m",
    "speed_mps",
    "stopping_distance_m",
    "targets",
    "targets_detected",
    "in_time",
    "passed",
    "observed_cells",
    "ghost_cells",
    "nearest_target",
    "undetected_targets",
    "late_targets",
    "trials",
    "p_all_detected",
    "min_warning_p05_m",
    "false_positive_fraction_p95",
    "phantom_drop_off_cells",
    "failing_targets",
    "outcome",
    "collisions",
    "stopped_clearance_m",
];

/// A field that does not hold what its column needs.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("column `{column}`: `{value}` is not {wanted}")]
pub struct FieldError {
    /// The column.
    pub column: &'static str,
    /// The text found.
    pub value: String,
    /// What the column holds.
    pub wanted: &'static str,
}

/// The analytic columns of a row.
#[derive(Copy, Clone, Debug, PartialEq, Default)]
pub struct Geometry {
    /// See [`crate::lookahead_m`].
    pub lookahead_m: Option<f64>,
    /// See [`crate::blind_zone_m`].
    pub blind_zone_m: Option<f64>,
}

/// The targets of a scenario (see [`Row`]) among the ids of the obstacles
/// the judge follows, sorted.
pub fn target_ids<'a>(
    scenario: &Scenario,
    judged: impl IntoIterator<Item = &'a str>,
) -> Vec<String> {
    let expect = &scenario.expect;
    let is_target = |id: &str| match expect.obstacles.iter().find(|e| e.id == id) {
        Some(e) => !matches!(e.status, Expected::Unobservable | Expected::Any),
        None => expect.others == Expected::Detected,
    };
    let judged: Vec<&str> = judged.into_iter().collect();
    let mut targets: Vec<String> = judged
        .iter()
        .filter(|id| is_target(id))
        .map(|id| id.to_string())
        .collect();
    if targets.is_empty() {
        targets = judged.iter().map(|id| id.to_string()).collect();
    }
    targets.sort();
    targets.dedup();
    targets
}

/// The least warning a target needs at `speed_mps`: the robot's stopping
/// distance, or the scenario's own minimum for it when that is larger.
pub fn required_warning_m(scenario: &Scenario, id: &str, speed_mps: f64) -> f64 {
    let stopping = scenario.robot.stopping_distance_m(speed_mps);
    scenario
        .expect
        .for_obstacle(id)
        .required_warning_m(Some(stopping))
        .unwrap_or(stopping)
}

impl Row {
    /// The row of one finished run. `scenario` is the scenario as run (its
    /// mount and speed set to the grid point's).
    pub fn from_run(scenario: &Scenario, report: &ScenarioReport, geometry: Geometry) -> Row {
        let speed = scenario.path.speed_mps;
        let count = |status: Status| {
            report
                .obstacles
                .iter()
                .filter(|o| o.status == status)
                .count() as u32
        };
        let ids = target_ids(scenario, report.obstacles.iter().map(|o| o.id.as_str()));
        let targets: Vec<&ObstacleReport> = report
            .obstacles
            .iter()
            .filter(|o| ids.contains(&o.id))
            .collect();
        let is_detected = |o: &&&ObstacleReport| o.status == Status::Detected;
        let mut undetected: Vec<String> = targets
            .iter()
            .filter(|o| !is_detected(o))
            .map(|o| o.id.clone())
            .collect();
        let warning = |o: &ObstacleReport| o.warning_distance_m.map(round3);
        let mut late: Vec<String> = targets
            .iter()
            .filter(is_detected)
            .filter(|o| {
                warning(o).unwrap_or(0.0) < round3(required_warning_m(scenario, &o.id, speed))
            })
            .map(|o| o.id.clone())
            .collect();
        undetected.sort();
        late.sort();
        let in_time = undetected.is_empty() && late.is_empty();
        let mut failing: Vec<(String, u32)> = undetected
            .iter()
            .chain(&late)
            .map(|id| (id.clone(), 1))
            .collect();
        failing.sort();
        let nearest = targets
            .iter()
            .filter(is_detected)
            .filter_map(|o| warning(o).map(|w| (w, o.id.as_str())))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(b.1)));
        Row {
            scenario: scenario.name.clone(),
            tilt_deg: round3(scenario.mount.tilt_deg()),
            height_m: round3(scenario.mount.height_m),
            obstacles: report.obstacles.len() as u32,
            detected: count(Status::Detected),
            missed: count(Status::Missed),
            unobservable: count(Status::Unobservable),
            min_warning_distance_m: nearest.map(|(w, _)| w),
            false_positive_cells: report.false_positive_cells,
            blind_zone_m: geometry.blind_zone_m.map(round3),
            lookahead_m: geometry.lookahead_m.map(round3),
            speed_mps: round3(speed),
            stopping_distance_m: round3(scenario.robot.stopping_distance_m(speed)),
            targets: targets.len() as u32,
            targets_detected: (targets.len() - undetected.len()) as u32,
            in_time,
            passed: report.passed,
            observed_cells: report.observed_cells,
            ghost_cells: report.ghost_cells,
            nearest_target: nearest.map(|(_, id)| id.to_string()),
            trials: 1,
            p_all_detected: if in_time { 1.0 } else { 0.0 },
            min_warning_p05_m: (!targets.is_empty()).then(|| {
                if undetected.is_empty() {
                    nearest.map_or(0.0, |(w, _)| w)
                } else {
                    0.0
                }
            }),
            false_positive_fraction_p95: round4(report.false_positive_fraction),
            phantom_drop_off_cells: report.phantom_drop_off_cells,
            failing_targets: failing,
            undetected_targets: undetected,
            late_targets: late,
            outcome: report
                .outcome
                .map_or_else(String::new, |o| o.name().to_string()),
            collisions: report.collisions.len() as u32,
            stopped_clearance_m: report.stopped.as_ref().map(|s| round3(s.clearance_m)),
        }
    }

    /// The row of a point run as several trials (each row from
    /// [`Row::from_run`], the first trial's first): the first trial's
    /// columns, with the trials' spread.
    pub fn from_trials(trials: &[Row]) -> Option<Row> {
        let first = trials.first()?;
        let n = trials.len();
        let mut failing: Vec<(String, u32)> = Vec::new();
        for (id, k) in trials.iter().flat_map(|r| &r.failing_targets) {
            match failing.iter_mut().find(|(f, _)| f == id) {
                Some((_, count)) => *count += k,
                None => failing.push((id.clone(), *k)),
            }
        }
        failing.sort();
        let warnings: Option<Vec<f64>> = trials.iter().map(|r| r.min_warning_p05_m).collect();
        let fp: Vec<f64> = trials
            .iter()
            .map(|r| r.false_positive_fraction_p95)
            .collect();
        Some(Row {
            trials: n as u32,
            p_all_detected: round4(trials.iter().filter(|r| r.in_time).count() as f64 / n as f64),
            min_warning_p05_m: warnings.map(|w| nearest_rank(w, 0.05)),
            false_positive_fraction_p95: nearest_rank(fp, 0.95),
            phantom_drop_off_cells: trials
                .iter()
                .map(|r| r.phantom_drop_off_cells)
                .max()
                .unwrap_or(0),
            failing_targets: failing,
            collisions: trials.iter().map(|r| r.collisions).sum(),
            ..first.clone()
        })
    }

    /// The share of obstacles detected, 0–1 (1 when there are none).
    pub fn detected_fraction(&self) -> f64 {
        if self.obstacles == 0 {
            1.0
        } else {
            f64::from(self.detected) / f64::from(self.obstacles)
        }
    }

    /// Whether every target was detected.
    pub fn detects_every_target(&self) -> bool {
        self.undetected_targets.is_empty()
    }

    /// The canonical order: scenario name, then tilt, height and speed.
    pub fn canonical_cmp(&self, other: &Row) -> Ordering {
        self.scenario
            .cmp(&other.scenario)
            .then(self.tilt_deg.total_cmp(&other.tilt_deg))
            .then(self.height_m.total_cmp(&other.height_m))
            .then(self.speed_mps.total_cmp(&other.speed_mps))
    }

    /// The row's grid point as written: scenario, tilt, height, speed.
    pub fn key(&self) -> (String, String, String, String) {
        (
            self.scenario.clone(),
            format_value(self.tilt_deg),
            format_value(self.height_m),
            format_value(self.speed_mps),
        )
    }

    /// The row's fields in column order, formatted: fixed three decimals
    /// for lengths, angles and speeds, empty for a value that does not
    /// exist, `true`/`false`, ids joined by `;`.
    pub fn fields(&self) -> Vec<String> {
        let opt = |v: Option<f64>| v.map_or_else(String::new, format_value);
        vec![
            self.scenario.clone(),
            format_value(self.tilt_deg),
            format_value(self.height_m),
            self.obstacles.to_string(),
            self.detected.to_string(),
            self.missed.to_string(),
            self.unobservable.to_string(),
            opt(self.min_warning_distance_m),
            self.false_positive_cells.to_string(),
            opt(self.blind_zone_m),
            opt(self.lookahead_m),
            format_value(self.speed_mps),
            format_value(self.stopping_distance_m),
            self.targets.to_string(),
            self.targets_detected.to_string(),
            self.in_time.to_string(),
            self.passed.to_string(),
            self.observed_cells.to_string(),
            self.ghost_cells.to_string(),
            self.nearest_target.clone().unwrap_or_default(),
            self.undetected_targets.join(";"),
            self.late_targets.join(";"),
            self.trials.to_string(),
            format!("{:.4}", self.p_all_detected),
            opt(self.min_warning_p05_m),
            format!("{:.4}", self.false_positive_fraction_p95),
            self.phantom_drop_off_cells.to_string(),
            self.failing_targets
                .iter()
                .map(|(id, k)| format!("{id}:{k}"))
                .collect::<Vec<_>>()
                .join(";"),
            self.outcome.clone(),
            self.collisions.to_string(),
            opt(self.stopped_clearance_m),
        ]
    }

    /// A row from its fields in column order (as [`Row::fields`] writes them).
    pub fn from_fields(fields: &[String]) -> Result<Row, FieldError> {
        let mut reader = Fields { fields, at: 0 };
        Ok(Row {
            scenario: reader.text()?,
            tilt_deg: reader.number()?,
            height_m: reader.number()?,
            obstacles: reader.count()? as u32,
            detected: reader.count()? as u32,
            missed: reader.count()? as u32,
            unobservable: reader.count()? as u32,
            min_warning_distance_m: reader.optional_number()?,
            false_positive_cells: reader.count()?,
            blind_zone_m: reader.optional_number()?,
            lookahead_m: reader.optional_number()?,
            speed_mps: reader.number()?,
            stopping_distance_m: reader.number()?,
            targets: reader.count()? as u32,
            targets_detected: reader.count()? as u32,
            in_time: reader.flag()?,
            passed: reader.flag()?,
            observed_cells: reader.count()?,
            ghost_cells: reader.count()?,
            nearest_target: Some(reader.text()?).filter(|s| !s.is_empty()),
            undetected_targets: reader.ids()?,
            late_targets: reader.ids()?,
            trials: reader.count()? as u32,
            p_all_detected: reader.number()?,
            min_warning_p05_m: reader.optional_number()?,
            false_positive_fraction_p95: reader.number()?,
            phantom_drop_off_cells: reader.count()?,
            failing_targets: reader.counted_ids()?,
            outcome: reader.text()?,
            collisions: reader.count()? as u32,
            stopped_clearance_m: reader.optional_number()?,
        })
    }
}

/// The value at quantile `q` by nearest rank: the ⌈q·n⌉-th smallest.
fn nearest_rank(mut values: Vec<f64>, q: f64) -> f64 {
    values.sort_by(f64::total_cmp);
    let rank = ((q * values.len() as f64).ceil() as usize).clamp(1, values.len().max(1));
    values.get(rank - 1).copied().unwrap_or(0.0)
}

fn round4(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

fn round3(v: f64) -> f64 {
    let r = (v * 1e3).round() / 1e3;
    if r == 0.0 { 0.0 } else { r }
}

/// Reads fields in column order.
struct Fields<'a> {
    fields: &'a [String],
    at: usize,
}

impl Fields<'_> {
    fn next(&mut self) -> (&'static str, &str) {
        let column = COLUMNS.get(self.at).copied().unwrap_or("?");
        let value = self.fields.get(self.at).map_or("", String::as_str);
        self.at += 1;
        (column, value)
    }

    fn text(&mut self) -> Result<String, FieldError> {
        Ok(self.next().1.to_string())
    }

    fn number(&mut self) -> Result<f64, FieldError> {
        let (column, value) = self.next();
        parse_number(value).ok_or_else(|| FieldError {
            column,
            value: value.to_string(),
            wanted: "a finite number",
        })
    }

    fn optional_number(&mut self) -> Result<Option<f64>, FieldError> {
        let (column, value) = self.next();
        if value.is_empty() {
            return Ok(None);
        }
        parse_number(value).map(Some).ok_or_else(|| FieldError {
            column,
            value: value.to_string(),
            wanted: "a finite number or empty",
        })
    }

    fn count(&mut self) -> Result<u64, FieldError> {
        let (column, value) = self.next();
        value.parse().map_err(|_| FieldError {
            column,
            value: value.to_string(),
            wanted: "a whole number",
        })
    }

    fn flag(&mut self) -> Result<bool, FieldError> {
        let (column, value) = self.next();
        match value {
            "true" => Ok(true),
            "false" => Ok(false),
            _ => Err(FieldError {
                column,
                value: value.to_string(),
                wanted: "true or false",
            }),
        }
    }

    fn ids(&mut self) -> Result<Vec<String>, FieldError> {
        let (_, value) = self.next();
        Ok(if value.is_empty() {
            Vec::new()
        } else {
            value.split(';').map(str::to_string).collect()
        })
    }
}

impl Fields<'_> {
    /// `id:count;id:count…` (empty: none).
    fn counted_ids(&mut self) -> Result<Vec<(String, u32)>, FieldError> {
        let (column, value) = self.next();
        if value.is_empty() {
            return Ok(Vec::new());
        }
        value
            .split(';')
            .map(|part| {
                part.rsplit_once(':')
                    .and_then(|(id, k)| Some((id.to_string(), k.parse().ok()?)))
                    .ok_or_else(|| FieldError {
                        column,
                        value: value.to_string(),
                        wanted: "id:count pairs joined by `;`",
                    })
            })
            .collect()
    }
}

fn parse_number(text: &str) -> Option<f64> {
    text.parse::<f64>().ok().filter(|v| v.is_finite())
}
