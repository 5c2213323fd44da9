//! The grid of a sweep: scenarios × tilts × heights × speeds, in one
//! canonical order, and the description shards carry to prove they belong
//! to the same sweep.

use std::path::Path;

use scan::Mount;
use scenario::{Judge, Scenario};
use serde::{Deserialize, Serialize};
use world::World;

use crate::SweepError;
use crate::axis::{Axis, format_value};
use crate::row::target_ids;
use crate::shard::Shard;
use crate::tolerance::Tolerance;

/// What a sweep runs.
#[derive(Clone, Debug)]
pub struct Plan {
    scenarios: Vec<Scenario>,
    /// Each scenario's world, loaded once: every point runs in a clone.
    worlds: Vec<World>,
    fingerprints: Vec<String>,
    targets: Vec<Vec<String>>,
    tilts_deg: Axis,
    heights_m: Axis,
    speeds_mps: Option<Axis>,
    errors: TrialErrors,
}

/// How each point's trials draw their errors.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialErrors {
    /// Runs per point, each with its own draws of the scenario's
    /// `[errors]` (trial 0 … trials − 1).
    pub trials: u32,
    /// Bounds that replace the scenarios' own mount offsets.
    pub tolerance: Tolerance,
    /// Every run without errors.
    pub ideal: bool,
}

impl Default for TrialErrors {
    fn default() -> TrialErrors {
        TrialErrors {
            trials: 1,
            tolerance: Tolerance::default(),
            ideal: false,
        }
    }
}

/// The most trials a point may have.
pub const MAX_TRIALS: u32 = 10_000;

/// One point of the grid.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Point {
    /// Its index in the canonical order.
    pub index: usize,
    /// Which scenario (index into [`Plan::scenarios`]).
    pub scenario: usize,
    /// Downward tilt, degrees.
    pub tilt_deg: f64,
    /// Height of the scan centre, metres.
    pub height_m: f64,
    /// The robot's speed, m/s.
    pub speed_mps: f64,
}

/// A scenario as a shard's manifest names it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScenarioEntry {
    /// Its name (the CSV's `scenario`).
    pub name: String,
    /// The file it was read from, as given (for people; not compared).
    pub file: String,
    /// FNV-1a 64 of the scenario file's bytes followed by its world file's,
    /// as 16 hex digits: shards of edited scenarios do not merge.
    pub fingerprint: String,
    /// The scenario's own speed, m/s, as written in the CSV.
    pub speed_mps: String,
    /// Its targets (see [`crate::Row`]), sorted.
    pub targets: Vec<String>,
}

/// The grid, as a shard's manifest records it. Two shards belong to the
/// same sweep when their grids are equal (file paths aside).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// The version of the sweep that wrote it.
    pub version: String,
    /// The scenarios, sorted by name.
    pub scenarios: Vec<ScenarioEntry>,
    /// Tilts, degrees, as written in the CSV.
    pub tilt_deg: Vec<String>,
    /// Heights, metres, as written in the CSV.
    pub height_m: Vec<String>,
    /// Speeds, m/s, as written in the CSV; None: each scenario's own.
    pub speed_mps: Option<Vec<String>>,
    /// How many points the whole grid has.
    pub points: usize,
    /// Runs per point (1 in manifests written before trials).
    #[serde(default = "one_trial")]
    pub trials: u32,
    /// `--tolerance`, canonical (empty: the scenarios' own `[errors]`).
    #[serde(default)]
    pub tolerance: String,
    /// Every run without errors (`--ideal`).
    #[serde(default)]
    pub ideal: bool,
}

fn one_trial() -> u32 {
    1
}

impl GridSpec {
    /// The first difference from `other` that keeps two shards apart, in
    /// words (None when they belong to the same sweep).
    pub fn difference(&self, other: &GridSpec) -> Option<String> {
        if self.version != other.version {
            return Some(format!(
                "written by sweep {} and {}",
                self.version, other.version
            ));
        }
        let names = |g: &GridSpec| {
            g.scenarios
                .iter()
                .map(|s| s.name.clone())
                .collect::<Vec<_>>()
        };
        if names(self) != names(other) {
            return Some(format!(
                "scenarios [{}] and [{}]",
                names(self).join(", "),
                names(other).join(", ")
            ));
        }
        if let Some((a, b)) = self
            .scenarios
            .iter()
            .zip(&other.scenarios)
            .find(|(a, b)| a.fingerprint != b.fingerprint)
        {
            return Some(format!(
                "scenario `{}` differs: its files ({} and {}) do not hold the same scenario and world",
                a.name, a.file, b.file
            ));
        }
        let list = |v: &[String]| v.join(", ");
        if self.tilt_deg != other.tilt_deg {
            return Some(format!(
                "tilts [{}] and [{}] degrees",
                list(&self.tilt_deg),
                list(&other.tilt_deg)
            ));
        }
        if self.height_m != other.height_m {
            return Some(format!(
                "heights [{}] and [{}] m",
                list(&self.height_m),
                list(&other.height_m)
            ));
        }
        if self.speed_mps != other.speed_mps {
            let show = |s: &Option<Vec<String>>| {
                s.as_ref()
                    .map_or("each scenario's own".to_string(), |v| list(v))
            };
            return Some(format!(
                "speeds [{}] and [{}] m/s",
                show(&self.speed_mps),
                show(&other.speed_mps)
            ));
        }
        if (self.trials, &self.tolerance, self.ideal)
            != (other.trials, &other.tolerance, other.ideal)
        {
            let show = |g: &GridSpec| {
                format!(
                    "{} trial(s){}{}",
                    g.trials,
                    if g.tolerance.is_empty() {
                        String::new()
                    } else {
                        format!(" within {}", g.tolerance)
                    },
                    if g.ideal { ", ideal" } else { "" }
                )
            };
            return Some(format!("{} and {}", show(self), show(other)));
        }
        None
    }
}

impl Plan {
    /// A sweep of `scenarios` over every tilt × height (× speed; `None`:
    /// each scenario at its own speed). Checks every mount and speed
    /// before anything runs, and reads the scenario and world files to
    /// fingerprint them.
    pub fn new(
        mut scenarios: Vec<Scenario>,
        tilts_deg: Axis,
        heights_m: Axis,
        speeds_mps: Option<Axis>,
    ) -> Result<Plan, SweepError> {
        if scenarios.is_empty() {
            return Err(SweepError::Plan("no scenarios to sweep".to_string()));
        }
        scenarios.sort_by(|a, b| a.name.cmp(&b.name));
        for pair in scenarios.windows(2) {
            if pair[0].name == pair[1].name {
                return Err(SweepError::Plan(format!(
                    "two scenarios are named `{}` ({} and {}): rows and figures are keyed by name",
                    pair[0].name,
                    pair[0].file.display(),
                    pair[1].file.display()
                )));
            }
        }
        check_file_names(&scenarios)?;
        check_axes(&scenarios[0], &tilts_deg, &heights_m, speeds_mps.as_ref())?;
        let fingerprints = scenarios
            .iter()
            .map(fingerprint)
            .collect::<Result<_, _>>()?;
        let worlds: Vec<World> = scenarios
            .iter()
            .map(|s| scenario::load_world(s).map_err(|e| SweepError::Scenario(Box::new(e))))
            .collect::<Result<_, _>>()?;
        let targets = scenarios
            .iter()
            .zip(&worlds)
            .map(|(s, w)| judged_targets(s, w.clone()))
            .collect();
        Ok(Plan {
            scenarios,
            worlds,
            fingerprints,
            targets,
            tilts_deg,
            heights_m,
            speeds_mps,
            errors: TrialErrors::default(),
        })
    }

    /// The same plan with each point run `errors.trials` times, the
    /// errors drawn per trial (bounded by `errors.tolerance` where given,
    /// none at all when `errors.ideal`).
    pub fn with_trials(mut self, errors: TrialErrors) -> Result<Plan, SweepError> {
        if !(1..=MAX_TRIALS).contains(&errors.trials) {
            return Err(SweepError::Plan(format!(
                "--trials must be from 1 to {MAX_TRIALS}, not {}",
                errors.trials
            )));
        }
        self.errors = errors;
        Ok(self)
    }

    /// How each point's trials draw their errors.
    pub fn trial_errors(&self) -> &TrialErrors {
        &self.errors
    }

    /// The scenarios, sorted by name.
    pub fn scenarios(&self) -> &[Scenario] {
        &self.scenarios
    }

    /// The tilts, degrees.
    pub fn tilts_deg(&self) -> &Axis {
        &self.tilts_deg
    }

    /// The heights, metres.
    pub fn heights_m(&self) -> &Axis {
        &self.heights_m
    }

    /// The speeds (None: each scenario's own).
    pub fn speeds_mps(&self) -> Option<&Axis> {
        self.speeds_mps.as_ref()
    }

    /// Every point, in the canonical order: scenario (by name), tilt,
    /// height, speed.
    pub fn points(&self) -> Vec<Point> {
        let mut points = Vec::new();
        for (s, scenario) in self.scenarios.iter().enumerate() {
            let own = Axis::single(scenario.path.speed_mps);
            let speeds = self.speeds_mps.as_ref().unwrap_or(&own);
            for &tilt_deg in self.tilts_deg.values() {
                for &height_m in self.heights_m.values() {
                    for &speed_mps in speeds.values() {
                        points.push(Point {
                            index: points.len(),
                            scenario: s,
                            tilt_deg,
                            height_m,
                            speed_mps,
                        });
                    }
                }
            }
        }
        points
    }

    /// The points of one shard, in the canonical order.
    pub fn shard_points(&self, shard: Shard) -> Vec<Point> {
        self.points()
            .into_iter()
            .filter(|p| shard.holds(p.index))
            .collect()
    }

    /// The world of the point's scenario, as loaded.
    pub fn world_at(&self, point: &Point) -> &World {
        &self.worlds[point.scenario]
    }

    /// The scenario as run in trial `trial` of `point`: [`Plan::scenario_at`]
    /// with the trial's errors (the tolerance in place, ideal when asked).
    pub fn scenario_at_trial(&self, point: &Point, trial: u32) -> Result<Scenario, SweepError> {
        let mut scenario = self.scenario_at(point)?;
        self.errors.tolerance.apply(&mut scenario.errors.mount);
        scenario.errors.ideal |= self.errors.ideal;
        scenario.errors.trial = u64::from(trial);
        Ok(scenario)
    }

    /// The scenario as run at `point`: its mount's tilt and height and the
    /// path's speed replaced, everything else as in the file.
    pub fn scenario_at(&self, point: &Point) -> Result<Scenario, SweepError> {
        let mut scenario = self.scenarios[point.scenario].clone();
        scenario.mount = with_tilt_height(&scenario.mount, point.tilt_deg, point.height_m)?;
        scenario.path.speed_mps = point.speed_mps;
        Ok(scenario)
    }

    /// The grid as the manifest records it.
    pub fn grid(&self) -> GridSpec {
        let written = |a: &Axis| a.values().iter().map(|&v| format_value(v)).collect();
        GridSpec {
            version: crate::VERSION.to_string(),
            scenarios: self
                .scenarios
                .iter()
                .zip(self.fingerprints.iter().zip(&self.targets))
                .map(|(s, (f, targets))| ScenarioEntry {
                    name: s.name.clone(),
                    file: s.file.display().to_string(),
                    fingerprint: f.clone(),
                    speed_mps: format_value(s.path.speed_mps),
                    targets: targets.clone(),
                })
                .collect(),
            tilt_deg: written(&self.tilts_deg),
            height_m: written(&self.heights_m),
            speed_mps: self.speeds_mps.as_ref().map(written),
            points: self.points().len(),
            trials: self.errors.trials,
            tolerance: self.errors.tolerance.to_string(),
            ideal: self.errors.ideal,
        }
    }
}

fn with_tilt_height(mount: &Mount, tilt_deg: f64, height_m: f64) -> Result<Mount, SweepError> {
    Mount {
        tilt_rad: tilt_deg.to_radians(),
        height_m,
        ..*mount
    }
    .validated()
    .map_err(|e| SweepError::Plan(e.to_string()))
}

/// Every tilt and height must make a mount, and every speed one the
/// scenario format accepts (0 < v ≤ 20 m/s), heights up to 5 m as there.
fn check_axes(
    first: &Scenario,
    tilts: &Axis,
    heights: &Axis,
    speeds: Option<&Axis>,
) -> Result<(), SweepError> {
    for &tilt in tilts.values() {
        with_tilt_height(&first.mount, tilt, 1.0)
            .map_err(|e| SweepError::Plan(format!("--tilt-deg: {e}")))?;
    }
    for &height in heights.values() {
        if height > 5.0 {
            return Err(SweepError::Plan(format!(
                "--height-m: {height} m is above the 5 m a scenario allows"
            )));
        }
        with_tilt_height(&first.mount, 0.0, height)
            .map_err(|e| SweepError::Plan(format!("--height-m: {e}")))?;
    }
    for &speed in speeds.map_or(&[][..], Axis::values) {
        if !(speed > 0.0 && speed <= 20.0) {
            return Err(SweepError::Plan(format!(
                "--speed-mps: {speed} m/s is not a speed the robot drives at (0 < v ≤ 20)"
            )));
        }
    }
    Ok(())
}

/// Figures are named after scenarios: their file-name forms must differ too.
fn check_file_names(scenarios: &[Scenario]) -> Result<(), SweepError> {
    let mut names: Vec<(String, &str)> = scenarios
        .iter()
        .map(|s| (file_name_part(&s.name), s.name.as_str()))
        .collect();
    names.sort();
    for pair in names.windows(2) {
        if pair[0].0 == pair[1].0 {
            return Err(SweepError::Plan(format!(
                "scenarios `{}` and `{}` would write figures of the same name ({})",
                pair[0].1, pair[1].1, pair[0].0
            )));
        }
    }
    Ok(())
}

/// A scenario name as it appears in file names: letters, digits, `-`, `_`
/// and `.` kept, anything else `_`.
pub fn file_name_part(name: &str) -> String {
    let part: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if part.is_empty() {
        "_".to_string()
    } else {
        part
    }
}

/// The targets of a scenario in its world: the obstacles the judge follows
/// for its robot (those with a hazard footprint), filtered by its
/// expectations. They do not depend on the mount.
fn judged_targets(scenario: &Scenario, mut world: World) -> Vec<String> {
    world.set_time(0.0);
    let verdicts = Judge::new(&world, scenario.judge_config()).verdicts(&world);
    target_ids(scenario, verdicts.iter().map(|v| v.id.as_str()))
}

fn fingerprint(scenario: &Scenario) -> Result<String, SweepError> {
    let mut hash = Fnv1a::default();
    for path in [&scenario.file, &scenario.world] {
        hash.write(&read(path)?);
        // Keep "ab" + "c" apart from "a" + "bc".
        hash.write(&[0xff]);
    }
    Ok(format!("{:016x}", hash.0))
}

fn read(path: &Path) -> Result<Vec<u8>, SweepError> {
    std::fs::read(path).map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// FNV-1a, 64 bits: not cryptographic; enough to tell edited files apart.
struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Fnv1a {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_its_published_test_vectors() {
        let hash = |s: &str| {
            let mut h = Fnv1a::default();
            h.write(s.as_bytes());
            h.0
        };
        // From the FNV reference test suite (fnv1a64 of "" and "a", "foobar").
        assert_eq!(hash(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(hash("a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(hash("foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn file_name_parts_keep_safe_characters_only() {
        assert_eq!(file_name_part("nist_hallway"), "nist_hallway");
        assert_eq!(file_name_part("hall / north"), "hall___north");
        assert_eq!(file_name_part(""), "_");
    }
}
