//! A simulated run's recording judged again: its scans (with their
//! per-beam truth) over the world rebuilt from the recording's world file,
//! moved to each scan's time as the simulator moved it, with the vehicle's
//! true motion rebuilt from the recording's scenario file. The verdicts
//! are those of the live run; [`JudgedReplay::diff_from_recorded`] says
//! where they are not.

use std::cell::Cell;
use std::path::Path;
use std::rc::Rc;

use scan::{Pose2, Scan, ScanSource};
use scenario::map_constants::MapConstants;
use scenario::{
    JudgedSource, NoObserver, Observer, Outcome, ReportDiff, RunError, RunOptions, Scenario,
    ScenarioError, ScenarioReport,
};
use sim::Drive;
use world::{World, WorldError};

use crate::info::RunInfo;
use crate::recorder::{RecordError, RecordOptions, RecordTotals};
use crate::replay::{RecordingInfo, Replay};
use crate::run::RunRecorder;

/// Why a recording could not be judged again.
#[derive(Debug, thiserror::Error)]
pub enum JudgeReplayError {
    /// The recording lacks its truth, its scenario or its world.
    #[error("{path} holds no ground truth, scenario and world to judge against")]
    NotJudgeable {
        /// The recording.
        path: String,
    },
    /// The recording's scenario file does not parse (with this program).
    #[error("the recording's scenario ({path}) does not parse")]
    Scenario {
        /// The scenario's path, as recorded.
        path: String,
        /// Why.
        #[source]
        source: ScenarioError,
    },
    /// The recording's world file does not parse.
    #[error("the recording's world ({path}) does not parse")]
    World {
        /// The world's path, as recorded.
        path: String,
        /// Why.
        #[source]
        source: WorldError,
    },
    /// The run was driven by a closed-loop controller: its motion
    /// followed the map and is not rebuilt from the scenario.
    #[error(
        "{path} was a closed loop (the `{controller}` controller): the robot's motion \
         followed its map, so it cannot be rebuilt and judged again; its scans still replay \
         and map (without judging)"
    )]
    ClosedLoop {
        /// The recording.
        path: String,
        /// The controller's name.
        controller: &'static str,
    },
    /// The scenario's path cannot be driven.
    #[error(transparent)]
    Path(RunError),
    /// The replay's own recording could not be started.
    #[error("recording the replay")]
    Record(#[source] RecordError),
    /// The replay stopped: the recording could not be read on, say.
    #[error("replaying scenario {file}")]
    Run {
        /// The scenario file.
        file: String,
        /// Why.
        #[source]
        source: RunError,
    },
}

/// A recording of a simulated run as a judged source: its scans (with
/// their truth) over the world rebuilt from the recording, moved to each
/// scan's time as the simulator moved it, and the vehicle's true motion
/// rebuilt from the scenario's path.
pub struct ReplaySource {
    replay: Replay,
    world: World,
    drive: Drive,
    /// The largest distance between a recorded true pose and the rebuilt
    /// drive's, metres: 0 unless the recording and this program disagree.
    pose_disagreement_m: Rc<Cell<f64>>,
}

impl JudgedSource for ReplaySource {
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, RunError> {
        let more = self
            .replay
            .next_scan(scan)
            .map_err(|e| RunError::Source(Box::new(e)))?;
        if more {
            // The simulator moves people at the start of each mirror turn;
            // the world it judged against stood at the last turn's start.
            self.world
                .set_time(scan.t_s + scan.variant.last_turn_start_offset_s());
            if let Some(recorded) = self.replay.true_pose() {
                let rebuilt = self.drive.pose_at(scan.motion.end.t_s);
                let d = pose_distance(&recorded, &rebuilt);
                if d > self.pose_disagreement_m.get() {
                    self.pose_disagreement_m.set(d);
                }
            }
        }
        Ok(more)
    }

    fn world(&self) -> &World {
        &self.world
    }

    fn true_pose_at(&self, t_s: f64) -> Pose2 {
        self.drive.pose_at(t_s)
    }

    fn true_speed_at(&self, t_s: f64) -> f64 {
        self.drive.speed_at(t_s)
    }

    /// People made way for the robot in the live run as they do here: the
    /// robot's motion is rebuilt, and so is theirs.
    fn set_detour(&mut self, o: world::ObstacleIndex, detour: world::Detour) {
        self.world.set_detour(o, detour);
    }

    fn end_s(&self) -> f64 {
        // The recording ends where it ends (cut short, or where the run stopped).
        f64::INFINITY
    }

    fn into_world(self) -> World {
        self.world
    }
}

/// Distance between two poses: position, plus heading at a 1 m lever.
fn pose_distance(a: &Pose2, b: &Pose2) -> f64 {
    let heading = scan::wrap_angle(a.yaw - b.yaw).abs();
    a.distance_to(b) + heading
}

/// A simulated run's recording, mapped and judged again.
pub struct JudgedReplay {
    /// The scenario as replayed: the recording's file, with the mount,
    /// variant and units the scans were taken with.
    pub scenario: Scenario,
    /// The replayed run's end: its report, map, last scan and world.
    pub outcome: Outcome,
    /// How long the scenario's path takes to drive, seconds.
    pub path_duration_s: f64,
    /// Scans the recording holds.
    pub scans: u64,
    /// The largest distance between a recorded true pose and the one
    /// rebuilt from the scenario's path, metres (position, plus heading at
    /// a 1 m lever): 0 unless the path is no longer driven as it was.
    pub pose_disagreement_m: f64,
    /// The report the run recorded at its end; `None` when it recorded
    /// none (cut short before the end) or one this program cannot read.
    pub recorded_report: Option<ScenarioReport>,
}

impl JudgedReplay {
    /// True when `replay` can be judged: it holds ground truth, and the
    /// scenario and world it came from, and that scenario's motion is
    /// rebuilt from it (an open loop: see
    /// [`JudgeReplayError::ClosedLoop`]).
    pub fn can_judge(replay: &Replay) -> bool {
        let info = replay.info();
        let rebuilt = info.scenario.as_ref().is_some_and(|file| {
            // One that does not parse is judged, to say so.
            Scenario::parse(&file.text, Path::new(&file.path))
                .map_or(true, |s| !s.controller.is_closed())
        });
        replay.has_truth() && rebuilt && info.world.is_some()
    }

    /// Maps and judges the recording's scans as its scenario says.
    pub fn run(replay: Replay) -> Result<JudgedReplay, JudgeReplayError> {
        JudgedReplay::run_tuned(replay, None)
    }

    /// [`JudgedReplay::run`] with the map's fusion `constants` (a
    /// map-config file's) instead of the scenario's, when given.
    pub fn run_tuned(
        replay: Replay,
        constants: Option<MapConstants>,
    ) -> Result<JudgedReplay, JudgeReplayError> {
        Ok(JudgedReplay::run_observed(replay, constants, |_, _| Ok(NoObserver))?.0)
    }

    /// [`JudgedReplay::run`], recorded again to `path` as `program`'s
    /// replay of the recorded run (its scenario, world and seed), with
    /// `options`; what the recording holds, or why it failed, beside.
    pub fn run_recorded(
        replay: Replay,
        constants: Option<MapConstants>,
        path: &Path,
        options: RecordOptions,
        program: &str,
    ) -> Result<(JudgedReplay, Result<RecordTotals, RecordError>), JudgeReplayError> {
        let (judged, recorder) =
            JudgedReplay::run_observed(replay, constants, |scenario, recorded| {
                let mut info =
                    RunInfo::new("replay", scenario.variant, scenario.units, scenario.mount);
                info.map = Some(scenario::map_config(scenario));
                info.scenario = recorded.scenario.clone();
                info.world = recorded.world.clone();
                info.seed = recorded.seed;
                info.program = program.to_string();
                RunRecorder::with_info(path, &info, options).map_err(JudgeReplayError::Record)
            })?;
        Ok((judged, recorder.finished()))
    }

    /// [`JudgedReplay::run_tuned`], with the observer `observer_for` makes
    /// for the recorded scenario shown each scan as the runner is.
    pub fn run_observed<O: Observer>(
        replay: Replay,
        constants: Option<MapConstants>,
        observer_for: impl FnOnce(&Scenario, &RecordingInfo) -> Result<O, JudgeReplayError>,
    ) -> Result<(JudgedReplay, O), JudgeReplayError> {
        let info = replay.info().clone();
        let (Some(scenario_file), Some(world_file), true) =
            (&info.scenario, &info.world, replay.has_truth())
        else {
            return Err(JudgeReplayError::NotJudgeable {
                path: replay.path().display().to_string(),
            });
        };
        let scans = replay.counts().scans;
        let mut scenario = Scenario::parse(&scenario_file.text, Path::new(&scenario_file.path))
            .map_err(|source| JudgeReplayError::Scenario {
                path: scenario_file.path.clone(),
                source,
            })?;
        if scenario.controller.is_closed() {
            return Err(JudgeReplayError::ClosedLoop {
                path: replay.path().display().to_string(),
                controller: scenario.controller.kind.name(),
            });
        }
        // The scans hold the poses the robot localised to against its
        // prior: localising them again would correct a correction. The
        // pose errors (and their expectation) are the recorded run's.
        if let Some(prior) = &mut scenario.prior {
            prior.localise = false;
        }
        scenario.expect.max_pose_error_m = None;
        if let Some(constants) = constants {
            constants.apply(&mut scenario.map.sensor);
        }
        // The scans were taken as the recording says, whatever the file says now.
        scenario.mount = info.mount.unwrap_or(scenario.mount);
        scenario.variant = info.variant.unwrap_or(scenario.variant);
        scenario.units = info.units.unwrap_or(scenario.units);
        let world =
            World::parse(&world_file.text, Path::new(&world_file.path)).map_err(|source| {
                JudgeReplayError::World {
                    path: world_file.path.clone(),
                    source,
                }
            })?;
        let drive = scenario::drive(&scenario).map_err(JudgeReplayError::Path)?;
        let path_duration_s = drive.duration_s();
        let mut observer = observer_for(&scenario, &info)?;
        let pose_disagreement_m = Rc::new(Cell::new(0.0));
        let source = ReplaySource {
            replay,
            world,
            drive,
            pose_disagreement_m: Rc::clone(&pose_disagreement_m),
        };
        let mut outcome =
            scenario::run_with(&scenario, source, RunOptions::default(), &mut observer).map_err(
                |source| JudgeReplayError::Run {
                    file: scenario.file.display().to_string(),
                    source,
                },
            )?;
        let recorded_report: Option<ScenarioReport> = info
            .report_json
            .as_deref()
            .and_then(|text| serde_json::from_str(text).ok());
        if let (Some(prior), Some(recorded)) = (
            &mut outcome.report.prior,
            recorded_report.as_ref().and_then(|r| r.prior.as_ref()),
        ) {
            prior.localisation = recorded.localisation.clone();
        }
        let judged = JudgedReplay {
            scenario,
            outcome,
            path_duration_s,
            scans,
            pose_disagreement_m: pose_disagreement_m.get(),
            recorded_report,
        };
        Ok((judged, observer))
    }

    /// Where the replay ended: the end of its last scan, seconds into the run.
    pub fn replayed_to_s(&self) -> f64 {
        self.outcome.last_scan.motion.end.t_s
    }

    /// How the replayed verdicts differ from those the run recorded;
    /// `None` when it recorded none.
    pub fn diff_from_recorded(&self) -> Option<ReportDiff<'_>> {
        self.recorded_report
            .as_ref()
            .map(|recorded| recorded.diff(&self.outcome.report))
    }
}
