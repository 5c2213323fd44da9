//! What a run found, in the form `cowcatcher run --json` writes, and the
//! table it prints.

use std::fmt::Write as _;

use serde::Serialize;
use world::Kind;

use crate::judge::Status;
use crate::spec::Expected;

/// The report of several scenarios.
#[derive(Clone, Debug, PartialEq, Serialize)]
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
#[derive(Clone, Debug, PartialEq, Serialize)]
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
#[derive(Clone, Debug, PartialEq, Serialize)]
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
}

/// One scenario's report.
#[derive(Clone, Debug, PartialEq, Serialize)]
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
    /// The mount.
    pub mount: MountReport,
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
    /// Distinct cells ever lethal where a moving obstacle had been (ghosts).
    pub ghost_cells: u64,
    /// Where the first false-positive cells were (world x, y of their centres; at most 20).
    pub false_positive_sample_xy: Vec<[f64; 2]>,
    /// RMS error of the final map's elevation (the highest return in each
    /// known cell) against the truth's same statistic, the highest true
    /// surface over the cell's square, clipped at the sensor's height (a
    /// scanner looking down sees nothing above itself), metres.
    pub elevation_rmse_m: f64,
    /// Every expectation that failed, in words.
    pub failures: Vec<String>,
}

impl ScenarioReport {
    /// The table printed for the scenario: obstacle, kind, status, warning distance.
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
            "  {:<id_width$}  {:<15}  {:<12}  {:>9}  {:<12}  ok",
            "obstacle", "kind", "status", "warning", "expected"
        );
        for o in &self.obstacles {
            let warning = o
                .warning_distance_m
                .map_or_else(|| "-".to_string(), |w| format!("{w:.2} m"));
            let expected = match o.min_warning_m {
                Some(w) if o.expected == Expected::Detected => format!("det ≥{w:.1} m"),
                _ => o.expected.name().to_string(),
            };
            let _ = writeln!(
                out,
                "  {:<id_width$}  {:<15}  {:<12}  {:>9}  {:<12}  {}",
                o.id,
                o.kind.as_str(),
                o.status.name(),
                warning,
                expected,
                if o.ok { "✓" } else { "✗" }
            );
        }
        let _ = writeln!(
            out,
            "  false positives: {} of {} observed cells ({:.2} %); ghosts of moving obstacles: {} cells; elevation RMSE {:.3} m",
            self.false_positive_cells,
            self.observed_cells,
            100.0 * self.false_positive_fraction,
            self.ghost_cells,
            self.elevation_rmse_m
        );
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
