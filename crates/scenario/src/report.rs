//! What a run found, in the form `cowcatcher run --json` writes (and a
//! recording keeps), the table it prints, and how two reports' verdicts
//! differ.

use std::fmt::{self, Write as _};

use serde::{Deserialize, Serialize};

use crate::errors::MountOffsets;
use world::Kind;

use crate::elevation::ElevationErrors;
use crate::judge::Status;
use crate::outcome::{Collision, OutcomeKind, Stop};
use crate::spec::Expected;

/// The report of several scenarios.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// One entry per scenario, in the order they ran.
    pub scenarios: Vec<ScenarioReport>,
}

impl Report {
    /// True when every scenario passed.
    pub fn passed(&self) -> bool {
        self.scenarios.iter().all(|s| s.passed)
    }
}

/// The mount, as reported.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MountReport {
    /// Downward tilt, degrees.
    pub tilt_deg: f64,
    /// Height of the scan centre, metres.
    pub height_m: f64,
    /// Forward offset, metres.
    pub forward_m: f64,
    /// Lateral offset, metres.
    pub lateral_m: f64,
}

/// One obstacle's verdict, as reported.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObstacleReport {
    /// Its id in the world.
    pub id: String,
    /// Its kind.
    pub kind: Kind,
    /// `detected`, `missed` or `unobservable`.
    pub status: Status,
    /// When it was first detected, seconds into the run.
    pub first_detected_s: Option<f64>,
    /// How far the robot's footprint was from it then, metres.
    pub warning_distance_m: Option<f64>,
    /// How far the robot then still had to drive along its path to meet
    /// it, metres ([`crate::along_path`]); `null` when it was not detected
    /// or the run had no path. Reports written before it read as `null`.
    #[serde(default)]
    pub path_warning_distance_m: Option<f64>,
    /// What the scenario expected (`detected`, `missed`, `unobservable`, `not_detected`, `any`).
    pub expected: Expected,
    /// The least warning distance expected, metres.
    pub min_warning_m: Option<f64>,
    /// Whether the expectation held.
    pub ok: bool,
    /// Cells of its hazard footprint.
    pub hazard_cells: usize,
    /// Of those, cells a beam swept.
    pub swept_cells: usize,
    /// The best share of the swept hazard footprint marked lethal.
    pub lethal_fraction: f64,
    /// Beams that returned from it.
    pub echoes: u64,
    /// When its detection was last lost before the robot passed it (its
    /// footprint's lethal cells fell below half the most it had shown),
    /// seconds into the run; `null` when it held, and for people.
    #[serde(default)]
    pub lost_s: Option<f64>,
}

/// The errors a run was simulated with (`[errors]`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ErrorsReport {
    /// No errors at all (`ideal = true` or `--ideal`).
    pub ideal: bool,
    /// The trial whose draws these are.
    pub trial: u64,
    /// The simulated device's seed in this trial (the scenario's own in
    /// trial 0).
    #[serde(default)]
    pub device_seed: u64,
    /// How far the true mount was from the nominal one the mapper used.
    pub mount_offset: MountOffsets,
    /// The body's pitch per acceleration, degrees per m/s².
    pub pitch_deg_per_mps2: f64,
    /// Whether the mapper had an IMU's pitch and roll.
    pub imu: bool,
    /// The beam's divergence, milliradians (0: thin rays).
    pub divergence_mrad: f64,
}

/// One scenario's report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScenarioReport {
    /// The scenario's name.
    pub name: String,
    /// The scenario file.
    pub file: String,
    /// The world file.
    pub world: String,
    /// Whether every expectation held.
    pub passed: bool,
    /// The scanner's variant (`180/0.5`, ...).
    pub variant: String,
    /// The range units.
    pub units: String,
    /// The mount (the nominal one, which the mapper is told).
    pub mount: MountReport,
    /// The errors simulated: the true mount's offsets, the body, the beam.
    #[serde(default)]
    pub errors: ErrorsReport,
    /// The robot's height, metres.
    pub robot_height_m: f64,
    /// The robot's speed, m/s.
    pub speed_mps: f64,
    /// The seed.
    pub seed: u64,
    /// Simulated seconds.
    pub duration_s: f64,
    /// Scans simulated and mapped.
    pub scans: u64,
    /// Each obstacle with a hazard footprint for this robot.
    pub obstacles: Vec<ObstacleReport>,
    /// Obstacles that are no hazard for this robot (entirely above it or below its step).
    pub harmless: Vec<String>,
    /// Distinct cells the map ever knew.
    pub observed_cells: u64,
    /// Distinct cells ever lethal away from every hazard footprint.
    pub false_positive_cells: u64,
    /// False-positive cells as a share of observed cells.
    pub false_positive_fraction: f64,
    /// Of the false positives, cells the map held as drop-offs (floor it
    /// took for missing).
    #[serde(default)]
    pub phantom_drop_off_cells: u64,
    /// Distinct cells ever lethal where a moving obstacle had been (ghosts).
    pub ghost_cells: u64,
    /// Of those, the cells found in the robot's corridor ahead of it.
    #[serde(default)]
    pub ghost_cells_in_path: u64,
    /// Where the first false-positive cells were (world x, y of their centres; at most 20).
    pub false_positive_sample_xy: Vec<[f64; 2]>,
    /// RMS error of the final map's elevation (the highest return in each
    /// known cell) against the truth's same statistic, the highest true
    /// surface over the cell's square, clipped at the sensor's height (a
    /// scanner looking down sees nothing above itself), metres.
    pub elevation_rmse_m: f64,
    /// The absolute elevation errors' median and 95th percentile over
    /// open floor, obstacles' tops and edges ([`crate::elevation`]).
    #[serde(default)]
    pub elevation_error_m: ElevationErrors,
    /// The controller that drove (`open`, `stop`, `avoid`).
    #[serde(default = "open_loop")]
    pub controller: String,
    /// How the run ended: `reached_goal`, `stopped`, `collided`, `stuck`
    /// ([`OutcomeKind`]); `null` when the run was cut short before its
    /// path's end (`--until`, an open loop's `duration_s`).
    #[serde(default)]
    pub outcome: Option<OutcomeKind>,
    /// Every time the robot's body first touched something: what, when,
    /// where and at what speed.
    #[serde(default)]
    pub collisions: Vec<Collision>,
    /// When a closed-loop run ended with the robot standing before a
    /// lethal cell: before what, and with what clearance.
    #[serde(default)]
    pub stopped: Option<Stop>,
    /// How far the robot's reference point ended from the path's last
    /// waypoint, metres.
    #[serde(default)]
    pub goal_distance_m: Option<f64>,
    /// The a priori map the run was fused with and the changes from it
    /// (absent without one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prior: Option<crate::prior::PriorReport>,
    /// The type layer's precision and recall per object type over the
    /// cells the robot observed ([`crate::classes`]).
    #[serde(default)]
    pub classes: crate::classes::ClassesReport,
    /// Every expectation that failed, in words.
    pub failures: Vec<String>,
}

fn open_loop() -> String {
    "open".to_string()
}

impl ScenarioReport {
    /// How the run ended, in words: for a closed loop, or when anything
    /// collided.
    pub fn outcome_line(&self) -> Option<String> {
        if self.controller == "open" && self.collisions.is_empty() {
            return None;
        }
        let mut line = format!(
            "{} controller: {}",
            self.controller,
            self.outcome.map_or("cut short", OutcomeKind::name)
        );
        if let Some(stop) = &self.stopped {
            let before = match (&stop.before, stop.ghost) {
                (Some(id), _) => id.as_str(),
                (None, true) => "a walker's ghost",
                (None, false) => "a false positive",
            };
            let _ = write!(line, " before {before} ({:.2} m clear)", stop.clearance_m);
        }
        for c in &self.collisions {
            let _ = write!(
                line,
                "; collided with {} ({}) at {:.2} s, {:.2} m/s",
                c.with,
                c.kind.as_str(),
                c.t_s,
                c.speed_mps
            );
        }
        Some(line)
    }

    /// The table printed for the scenario: obstacle, kind, status, warning
    /// distance (straight and along the path).
    pub fn table(&self) -> String {
        let mut out = String::new();
        let id_width = self
            .obstacles
            .iter()
            .map(|o| o.id.len())
            .max()
            .unwrap_or(8)
            .max(8);
        let _ = writeln!(
            out,
            "{}  ({}; {} at {:.1}° tilt, {:.2} m high; {:.1} s, {} scans)",
            self.name,
            self.world,
            self.variant,
            self.mount.tilt_deg,
            self.mount.height_m,
            self.duration_s,
            self.scans
        );
        let _ = writeln!(
            out,
            "  {:<id_width$}  {:<15}  {:<12}  {:>9}  {:>10}  {:<12}  ok",
            "obstacle", "kind", "status", "warning", "along path", "expected"
        );
        let metres = |m: Option<f64>| m.map_or_else(|| "-".to_string(), |m| format!("{m:.2} m"));
        for o in &self.obstacles {
            let warning = metres(o.warning_distance_m);
            let along_path = metres(o.path_warning_distance_m);
            let expected = match o.min_warning_m {
                Some(w) if o.expected == Expected::Detected => format!("det ≥{w:.1} m"),
                _ => o.expected.name().to_string(),
            };
            let _ = writeln!(
                out,
                "  {:<id_width$}  {:<15}  {:<12}  {:>9}  {:>10}  {:<12}  {}",
                o.id,
                o.kind.as_str(),
                o.status.name(),
                warning,
                along_path,
                expected,
                if o.ok { "✓" } else { "✗" }
            );
        }
        let _ = writeln!(
            out,
            "  false positives: {} of {} observed cells ({:.2} %); ghosts of moving obstacles: {} cells ({} in the robot's path); elevation RMSE {:.3} m (open floor: median {:.1} mm, p95 {:.1} mm)",
            self.false_positive_cells,
            self.observed_cells,
            100.0 * self.false_positive_fraction,
            self.ghost_cells,
            self.ghost_cells_in_path,
            self.elevation_rmse_m,
            1e3 * self.elevation_error_m.open_floor.median_m,
            1e3 * self.elevation_error_m.open_floor.p95_m
        );
        if let Some(line) = self.outcome_line() {
            let _ = writeln!(out, "  {line}");
        }
        for failure in &self.failures {
            let _ = writeln!(out, "  FAIL: {failure}");
        }
        let _ = writeln!(
            out,
            "  verdict: {}",
            if self.passed { "PASS" } else { "FAIL" }
        );
        out
    }
}

impl ScenarioReport {
    /// How the verdicts of `after` differ from this report's: the overall
    /// pass, and obstacle by obstacle (matched by id) the status, the time
    /// of the first detection and the warning distances (straight and
    /// along the path), or the obstacle
    /// itself when only one report has it. Obstacles come in this report's
    /// order, then those only `after` has in its order.
    pub fn diff<'a>(&'a self, after: &'a ScenarioReport) -> ReportDiff<'a> {
        let find = |list: &'a [ObstacleReport], id: &str| list.iter().find(|o| o.id == id);
        let mut obstacles = Vec::new();
        for before in &self.obstacles {
            match find(&after.obstacles, &before.id) {
                None => obstacles.push(ObstacleDiff::OnlyBefore(before)),
                Some(now) => {
                    let fields = VerdictField::ALL
                        .into_iter()
                        .filter(|field| !field.same(before, now))
                        .collect::<Vec<_>>();
                    if !fields.is_empty() {
                        obstacles.push(ObstacleDiff::Changed {
                            before,
                            after: now,
                            fields,
                        });
                    }
                }
            }
        }
        for after in &after.obstacles {
            if find(&self.obstacles, &after.id).is_none() {
                obstacles.push(ObstacleDiff::OnlyAfter(after));
            }
        }
        let (hits, hits_after) = (self.collisions.len(), after.collisions.len());
        ReportDiff {
            passed: (self.passed != after.passed).then_some((self.passed, after.passed)),
            outcome: (self.outcome != after.outcome).then_some((self.outcome, after.outcome)),
            collisions: (hits != hits_after).then_some((hits, hits_after)),
            obstacles,
        }
    }
}

/// How the verdicts of two scenario reports differ ([`ScenarioReport::diff`]).
/// Its display is one line per difference.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportDiff<'a> {
    /// The overall verdict (before, after), when it differs.
    pub passed: Option<(bool, bool)>,
    /// How the run ended (before, after), when it differs.
    pub outcome: Option<(Option<OutcomeKind>, Option<OutcomeKind>)>,
    /// How many collisions there were (before, after), when it differs.
    pub collisions: Option<(usize, usize)>,
    /// The obstacles whose verdicts differ.
    pub obstacles: Vec<ObstacleDiff<'a>>,
}

impl ReportDiff<'_> {
    /// True when the verdicts are the same.
    pub fn is_empty(&self) -> bool {
        self.passed.is_none()
            && self.outcome.is_none()
            && self.collisions.is_none()
            && self.obstacles.is_empty()
    }
}

impl fmt::Display for ReportDiff<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some((before, after)) = self.passed {
            writeln!(f, "passed: {before} before, {after} after")?;
        }
        if let Some((before, after)) = self.outcome {
            let name = |o: Option<OutcomeKind>| o.map_or("cut short", OutcomeKind::name);
            writeln!(f, "outcome: {} before, {} after", name(before), name(after))?;
        }
        if let Some((before, after)) = self.collisions {
            writeln!(f, "collisions: {before} before, {after} after")?;
        }
        for obstacle in &self.obstacles {
            writeln!(f, "{obstacle}")?;
        }
        Ok(())
    }
}

/// How one obstacle's verdict differs between two reports.
#[derive(Clone, Debug, PartialEq)]
pub enum ObstacleDiff<'a> {
    /// Only the first report has the obstacle.
    OnlyBefore(&'a ObstacleReport),
    /// Only the second report has the obstacle.
    OnlyAfter(&'a ObstacleReport),
    /// Both have it, with these fields of the verdict different.
    Changed {
        /// The obstacle in the first report.
        before: &'a ObstacleReport,
        /// The obstacle in the second report.
        after: &'a ObstacleReport,
        /// What differs, in [`VerdictField::ALL`] order.
        fields: Vec<VerdictField>,
    },
}

impl ObstacleDiff<'_> {
    /// The obstacle's id.
    pub fn id(&self) -> &str {
        match self {
            ObstacleDiff::OnlyBefore(o) | ObstacleDiff::OnlyAfter(o) => &o.id,
            ObstacleDiff::Changed { before, .. } => &before.id,
        }
    }
}

impl fmt::Display for ObstacleDiff<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ObstacleDiff::OnlyBefore(o) => write!(f, "{}: {} before, absent after", o.id, o.status),
            ObstacleDiff::OnlyAfter(o) => write!(f, "{}: absent before, {} after", o.id, o.status),
            ObstacleDiff::Changed {
                before,
                after,
                fields,
            } => {
                let changes = fields
                    .iter()
                    .map(|field| {
                        format!(
                            "{} {} before, {} after",
                            field.name(),
                            field.value(before),
                            field.value(after)
                        )
                    })
                    .collect::<Vec<_>>();
                write!(f, "{}: {}", before.id, changes.join("; "))
            }
        }
    }
}

/// A part of an obstacle's verdict that [`ScenarioReport::diff`] compares.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum VerdictField {
    /// [`ObstacleReport::status`].
    Status,
    /// [`ObstacleReport::first_detected_s`].
    FirstDetected,
    /// [`ObstacleReport::warning_distance_m`].
    WarningDistance,
    /// [`ObstacleReport::path_warning_distance_m`].
    PathWarningDistance,
}

impl VerdictField {
    /// Every field compared, in the order differences are listed.
    pub const ALL: [VerdictField; 4] = [
        VerdictField::Status,
        VerdictField::FirstDetected,
        VerdictField::WarningDistance,
        VerdictField::PathWarningDistance,
    ];

    /// The field's name in the report's JSON.
    pub fn name(self) -> &'static str {
        match self {
            VerdictField::Status => "status",
            VerdictField::FirstDetected => "first_detected_s",
            VerdictField::WarningDistance => "warning_distance_m",
            VerdictField::PathWarningDistance => "path_warning_distance_m",
        }
    }

    /// True when the field is the same in both verdicts.
    fn same(self, a: &ObstacleReport, b: &ObstacleReport) -> bool {
        match self {
            VerdictField::Status => a.status == b.status,
            VerdictField::FirstDetected => a.first_detected_s == b.first_detected_s,
            VerdictField::WarningDistance => a.warning_distance_m == b.warning_distance_m,
            VerdictField::PathWarningDistance => {
                a.path_warning_distance_m == b.path_warning_distance_m
            }
        }
    }

    /// The field's value in `o`, in words (`-` for none).
    fn value(self, o: &ObstacleReport) -> String {
        let or_dash = |x: Option<f64>| x.map_or_else(|| "-".to_string(), |x| x.to_string());
        match self {
            VerdictField::Status => o.status.to_string(),
            VerdictField::FirstDetected => or_dash(o.first_detected_s),
            VerdictField::WarningDistance => or_dash(o.warning_distance_m),
            VerdictField::PathWarningDistance => or_dash(o.path_warning_distance_m),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use serde_json::{Value, json};

    use super::*;

    /// One obstacle's verdict as a report's JSON holds it.
    fn obstacle(id: &str, status: &str, warning_m: Option<f64>) -> Value {
        let detected = status == "detected";
        json!({
            "id": id, "kind": "table", "status": status,
            "first_detected_s": detected.then_some(4.5),
            "warning_distance_m": warning_m,
            "expected": "detected", "min_warning_m": 1.0, "ok": detected,
            "hazard_cells": 40, "swept_cells": 30, "lethal_fraction": 0.5, "echoes": 200,
        })
    }

    /// A report of `obstacles`, read from JSON as replay reads a recorded one.
    pub(crate) fn report(passed: bool, obstacles: Vec<Value>) -> ScenarioReport {
        serde_json::from_value(json!({
            "name": "ward", "file": "ward.toml", "world": "ward_world.toml", "passed": passed,
            "variant": "180/0.5", "units": "mm",
            "mount": { "tilt_deg": 12.0, "height_m": 1.1, "forward_m": 0.0, "lateral_m": 0.0 },
            "robot_height_m": 1.2, "speed_mps": 0.8, "seed": 7, "duration_s": 20.0, "scans": 750,
            "obstacles": obstacles, "harmless": ["lamp"],
            "observed_cells": 9000, "false_positive_cells": 3, "false_positive_fraction": 0.0003,
            "ghost_cells": 0, "false_positive_sample_xy": [[1.0, 2.0]],
            "elevation_rmse_m": 0.02, "failures": [],
        }))
        .expect("a report's JSON reads back")
    }

    fn ward() -> ScenarioReport {
        report(
            true,
            vec![
                obstacle("bed", "detected", Some(2.5)),
                obstacle("cart", "detected", Some(3.0)),
            ],
        )
    }

    #[test]
    fn a_report_does_not_differ_from_itself_nor_from_its_json() {
        let a = ward();
        assert!(a.diff(&a).is_empty());
        let again: ScenarioReport =
            serde_json::from_str(&serde_json::to_string(&a).unwrap()).unwrap();
        assert_eq!(again, a);
        assert!(a.diff(&again).is_empty());
        assert_eq!(a.diff(&again).to_string(), "");
    }

    #[test]
    fn what_the_judge_does_not_decide_on_is_no_difference() {
        let a = ward();
        let mut b = ward();
        b.obstacles[0].echoes = 1;
        b.obstacles[1].lethal_fraction = 0.9;
        b.false_positive_cells = 40;
        b.scans = 10;
        assert!(a.diff(&b).is_empty());
    }

    #[test]
    fn a_status_that_differs_is_named_with_both_values() {
        let before = ward();
        let after = report(
            false,
            vec![
                obstacle("bed", "detected", Some(2.5)),
                obstacle("cart", "missed", None),
            ],
        );
        let diff = before.diff(&after);
        assert_eq!(diff.passed, Some((true, false)));
        assert_eq!(diff.obstacles.len(), 1);
        let ObstacleDiff::Changed {
            before: b,
            after: a,
            fields,
        } = &diff.obstacles[0]
        else {
            panic!("{diff:?}");
        };
        assert_eq!((b.id.as_str(), a.id.as_str()), ("cart", "cart"));
        assert_eq!(
            fields,
            &[
                VerdictField::Status,
                VerdictField::FirstDetected,
                VerdictField::WarningDistance
            ]
        );
        assert_eq!(
            diff.to_string(),
            "passed: true before, false after\n\
             cart: status detected before, missed after; \
             first_detected_s 4.5 before, - after; warning_distance_m 3 before, - after\n"
        );
    }

    #[test]
    fn a_warning_distance_alone_is_a_difference() {
        let before = ward();
        let after = report(
            true,
            vec![
                obstacle("bed", "detected", Some(2.25)),
                obstacle("cart", "detected", Some(3.0)),
            ],
        );
        let diff = before.diff(&after);
        assert_eq!(diff.passed, None);
        assert_eq!(diff.obstacles.len(), 1);
        assert_eq!(diff.obstacles[0].id(), "bed");
        assert!(matches!(
            &diff.obstacles[0],
            ObstacleDiff::Changed { fields, .. } if fields == &[VerdictField::WarningDistance]
        ));
        assert_eq!(
            diff.to_string(),
            "bed: warning_distance_m 2.5 before, 2.25 after\n"
        );
    }

    #[test]
    fn how_the_run_ended_is_a_difference_and_an_old_report_ended_unknown() {
        let before = ward();
        assert_eq!((before.outcome, before.collisions.len()), (None, 0));
        let mut after = ward();
        after.outcome = Some(OutcomeKind::Collided);
        after.collisions.push(Collision {
            with: "cart".into(),
            kind: world::Kind::Cart,
            t_s: 4.5,
            xy: [3.0, 0.0],
            speed_mps: 0.5,
        });
        let diff = before.diff(&after);
        assert!(!diff.is_empty() && diff.obstacles.is_empty());
        assert_eq!(
            diff.to_string(),
            "outcome: cut short before, collided after\ncollisions: 0 before, 1 after\n"
        );
        assert!(after.diff(&after).is_empty());
    }

    #[test]
    fn a_warning_distance_along_the_path_alone_is_a_difference_and_old_reports_read_it_as_none() {
        let before = ward();
        assert_eq!(before.obstacles[0].path_warning_distance_m, None);
        let mut after = ward();
        after.obstacles[1].path_warning_distance_m = Some(4.25);
        let diff = before.diff(&after);
        assert!(matches!(
            &diff.obstacles[..],
            [ObstacleDiff::Changed { fields, .. }] if fields == &[VerdictField::PathWarningDistance]
        ));
        assert_eq!(
            diff.to_string(),
            "cart: path_warning_distance_m - before, 4.25 after\n"
        );
        let json = serde_json::to_value(&after).unwrap();
        assert_eq!(json["obstacles"][1]["path_warning_distance_m"], json!(4.25));
        assert_eq!(json["obstacles"][0]["path_warning_distance_m"], Value::Null);
        assert!(after.table().contains("4.25 m"), "{}", after.table());
    }

    #[test]
    fn an_obstacle_in_one_report_only_is_a_difference_either_way() {
        let before = ward();
        let after = report(
            true,
            vec![
                obstacle("cart", "detected", Some(3.0)),
                obstacle("chair", "unobservable", None),
            ],
        );
        let diff = before.diff(&after);
        assert_eq!(diff.passed, None);
        let ids: Vec<&str> = diff.obstacles.iter().map(ObstacleDiff::id).collect();
        assert_eq!(
            ids,
            ["bed", "chair"],
            "the first report's order, then the second's"
        );
        assert!(matches!(diff.obstacles[0], ObstacleDiff::OnlyBefore(o) if o.id == "bed"));
        assert!(matches!(diff.obstacles[1], ObstacleDiff::OnlyAfter(o) if o.id == "chair"));
        assert_eq!(
            diff.to_string(),
            "bed: detected before, absent after\nchair: absent before, unobservable after\n"
        );
        let back = after.diff(&before);
        assert!(matches!(back.obstacles[0], ObstacleDiff::OnlyBefore(o) if o.id == "chair"));
        assert!(matches!(back.obstacles[1], ObstacleDiff::OnlyAfter(o) if o.id == "bed"));
    }
}
