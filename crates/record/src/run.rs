//! Recording and watching scenario runs: the runner's observers that
//! write a run to a recording ([`RunRecorder`]) or publish it to a live
//! view ([`LiveObserver`]), and what a recording says about the run.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};

use scenario::{Observer, RunState, Scenario, ScenarioReport};

use crate::info::{RunInfo, TextFile};
use crate::live::LiveView;
use crate::recorder::{Frame, RecordError, RecordOptions, RecordTotals, Recorder};

impl RunInfo {
    /// What a recording says about a scenario run: enough for replay to
    /// rebuild the world, the drive and the judge (the scenario's and
    /// world's texts included). `program` names the program and its
    /// version. Fails when a file cannot be read.
    pub fn of_scenario(scenario: &Scenario, program: &str) -> std::io::Result<RunInfo> {
        let mut info = RunInfo::new(
            "simulation",
            scenario.variant,
            scenario.units,
            scenario.mount,
        );
        info.map = Some(scenario::map_config(scenario));
        info.seed = Some(scenario.seed);
        let read = |p: &Path| {
            TextFile::read(p).map_err(|e| {
                std::io::Error::new(e.kind(), format!("cannot read {}: {e}", p.display()))
            })
        };
        info.scenario = Some(read(&scenario.file)?);
        info.world = Some(read(&scenario.world)?);
        info.program = program.to_string();
        Ok(info)
    }
}

impl<'a> Frame<'a> {
    /// What a scenario run hands a recorder or a live view after a scan:
    /// the scan, the map, the world and the true pose.
    pub fn of_run(state: &RunState<'a>) -> Frame<'a> {
        Frame {
            scan: state.scan,
            grid: Some(state.mapper.grid()),
            world: Some(state.world),
            true_pose: Some(state.true_pose),
            types: state.types,
        }
    }
}

/// A recorder behind the runner's observer hook: each scan with its map,
/// world and truth, and the final report. The hook cannot fail, so the
/// first error is kept for [`RunRecorder::finished`].
///
/// ```no_run
/// use record::RunRecorder;
/// use scenario::{RunOptions, Scenario};
///
/// let scenario = Scenario::load("scenarios/nist_hallway.toml".as_ref())?;
/// let mut recorder = RunRecorder::start("run.mcap".as_ref(), &scenario, "example")?;
/// scenario::run(&scenario, RunOptions::default(), &mut recorder)?;
/// let totals = recorder.finished()?;
/// println!("recorded {}", totals.describe("run.mcap".as_ref()));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct RunRecorder {
    path: PathBuf,
    /// `None` once finished or stopped by an error.
    recorder: Option<Recorder>,
    result: Option<Result<RecordTotals, RecordError>>,
}

impl RunRecorder {
    /// Creates the recording of `scenario`'s run at `path` (see
    /// [`crate::check_target`] and [`crate::RunTargets`] for where it may go),
    /// written by `program`.
    pub fn start(
        path: &Path,
        scenario: &Scenario,
        program: &str,
    ) -> Result<RunRecorder, RecordError> {
        RunRecorder::start_with(path, scenario, program, RecordOptions::default())
    }

    /// [`RunRecorder::start`] with other options (another profile, say).
    pub fn start_with(
        path: &Path,
        scenario: &Scenario,
        program: &str,
        options: RecordOptions,
    ) -> Result<RunRecorder, RecordError> {
        let info =
            RunInfo::of_scenario(scenario, program).map_err(|source| RecordError::Create {
                path: path.to_path_buf(),
                source,
            })?;
        RunRecorder::with_info(path, &info, options)
    }

    /// A recorder of a run described by `info` (a replay's, say).
    pub fn with_info(
        path: &Path,
        info: &RunInfo,
        options: RecordOptions,
    ) -> Result<RunRecorder, RecordError> {
        let recorder = Recorder::create(path, info, options)?;
        Ok(RunRecorder {
            path: path.to_path_buf(),
            recorder: Some(recorder),
            result: None,
        })
    }

    /// The recording's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// After the run: what the recording holds, or the first error that
    /// stopped it ([`RecordError::Unfinished`] when the run never finished).
    pub fn finished(self) -> Result<RecordTotals, RecordError> {
        self.result
            .unwrap_or(Err(RecordError::Unfinished { path: self.path }))
    }
}

impl Observer for RunRecorder {
    fn scan(&mut self, state: &RunState<'_>) {
        if let Some(recorder) = &mut self.recorder
            && let Some(fusion) = state.fusion
            && !recorder.has_fusion()
        {
            recorder.set_fusion(fusion.clone());
        }
        if let Some(recorder) = &mut self.recorder
            && let Err(stopped) = recorder.scan(&Frame::of_run(state))
        {
            let cause = self
                .recorder
                .take()
                .map_or(stopped, Recorder::into_stop_cause);
            self.result = Some(Err(cause));
        }
    }

    fn finish(&mut self, report: &ScenarioReport) {
        if let Some(recorder) = self.recorder.take() {
            self.result = Some(recorder.finish(Some(report)));
        }
    }
}

/// Publishes each scan of a run to a live view, which its owner keeps
/// (to wait for clients and stop it after the run).
pub struct LiveObserver {
    view: Arc<Mutex<LiveView>>,
}

impl LiveObserver {
    /// The observer publishing to `view`.
    pub fn new(view: Arc<Mutex<LiveView>>) -> LiveObserver {
        LiveObserver { view }
    }
}

impl Observer for LiveObserver {
    fn scan(&mut self, state: &RunState<'_>) {
        let mut view = self.view.lock().unwrap_or_else(PoisonError::into_inner);
        view.scan(&Frame::of_run(state));
    }
}
