//! What `run --record`, `run --live` and `lms200 dump|record --record` add
//! to a run: MCAP recorders and a Foxglove live view behind the runner's
//! observer hook, and a recorder (with the raw telegrams) behind the
//! serial driver.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, channel};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use anyhow::Context as _;
use lms200_serial::{Lms200, TelegramTap};
use map::{MapConfig, Mapper};
use record::{
    Frame, LiveOptions, LiveView, RecordError, RecordOptions, RecordTotals, Recorder, RunInfo,
    TextFile,
};
use scan::{Mount, Scan};
use scenario::{Observer, RunState, Scenario, ScenarioReport};

/// The program and its version, as recordings name it.
pub fn program() -> String {
    format!("cowcatcher {}", env!("CARGO_PKG_VERSION"))
}

/// Checks that a recording may be written at `path`: never over one of
/// `inputs`, never over a file that is not an MCAP recording. Says so when
/// it replaces an earlier recording.
pub fn check_target(path: &Path, inputs: &[&Path]) -> anyhow::Result<()> {
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    };
    if let Some(input) = inputs.iter().find(|i| same(path, i)) {
        anyhow::bail!(
            "refusing to record to {}: it is the input {}",
            path.display(),
            input.display()
        );
    }
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(());
    };
    anyhow::ensure!(
        meta.is_file(),
        "refusing to record to {}: it exists and is not a file",
        path.display()
    );
    anyhow::ensure!(
        record::is_mcap_file(path),
        "refusing to record to {}: it exists and is not an MCAP recording (not overwriting it)",
        path.display()
    );
    eprintln!("replacing the earlier recording {}", path.display());
    Ok(())
}

/// Where the recordings of `run --record OUT` go: `OUT` itself for one
/// scenario (unless it is a folder), else one `NAME.mcap` per scenario in
/// the folder `OUT` (made if missing).
pub fn record_paths(out: &Path, scenarios: &[Scenario]) -> anyhow::Result<Vec<PathBuf>> {
    let paths = if scenarios.len() == 1 && !out.is_dir() {
        vec![out.to_path_buf()]
    } else {
        if !out.exists() {
            std::fs::create_dir_all(out)
                .with_context(|| format!("cannot create the folder {}", out.display()))?;
            eprintln!("created the folder {} for the recordings", out.display());
        }
        anyhow::ensure!(
            out.is_dir(),
            "--record {}: several scenarios need a folder (one recording each), and this is a file",
            out.display()
        );
        scenarios
            .iter()
            .map(|s| out.join(format!("{}.mcap", s.name)))
            .collect()
    };
    for (i, path) in paths.iter().enumerate() {
        if let Some(j) = paths[..i].iter().position(|p| p == path) {
            anyhow::bail!(
                "{} and {} are both named `{}`: their recordings would both be {}",
                scenarios[j].file.display(),
                scenarios[i].file.display(),
                scenarios[i].name,
                path.display()
            );
        }
        let s = &scenarios[i];
        check_target(path, &[s.file.as_path(), s.world.as_path()])?;
    }
    Ok(paths)
}

/// What a recording says about a scenario run: enough for replay to
/// rebuild the world, the drive and the judge.
pub fn scenario_run_info(scenario: &Scenario) -> anyhow::Result<RunInfo> {
    let mut info = RunInfo::new(
        "simulation",
        scenario.variant,
        scenario.units,
        scenario.mount,
    );
    info.map = Some(scenario::map_config(scenario));
    info.seed = Some(scenario.seed);
    let read = |p: &Path| TextFile::read(p).with_context(|| format!("cannot read {}", p.display()));
    info.scenario = Some(read(&scenario.file)?);
    info.world = Some(read(&scenario.world)?);
    info.program = program();
    Ok(info)
}

type RecordResult = Mutex<Option<Result<RecordTotals, RecordError>>>;

/// The recordings of `run --record`: one per scenario, each written by a
/// recorder behind that scenario's observer.
pub struct Recordings {
    paths: Vec<PathBuf>,
    results: Arc<Vec<RecordResult>>,
}

impl Recordings {
    /// Checks the targets (see [`record_paths`]) before anything runs.
    pub fn plan(out: &Path, scenarios: &[Scenario]) -> anyhow::Result<Recordings> {
        let paths = record_paths(out, scenarios)?;
        let results = Arc::new(paths.iter().map(|_| Mutex::new(None)).collect());
        Ok(Recordings { paths, results })
    }

    /// The observer recording scenario `i`; `None` when its recorder could
    /// not start (the reason comes from [`Recordings::finished`]).
    pub fn observer(&self, i: usize, scenario: &Scenario) -> Option<RunRecorder> {
        let started = scenario_run_info(scenario)
            .map_err(|e| RecordError::Create {
                path: self.paths[i].clone(),
                source: std::io::Error::other(format!("{e:#}")),
            })
            .and_then(|info| Recorder::create(&self.paths[i], &info, RecordOptions::default()));
        match started {
            Ok(recorder) => Some(RunRecorder {
                recorder: Some(recorder),
                results: Arc::clone(&self.results),
                index: i,
            }),
            Err(e) => {
                self.store(i, Err(e));
                None
            }
        }
    }

    /// Says what scenario `i`'s recording holds, or why it failed.
    pub fn finished(&self, i: usize) -> anyhow::Result<()> {
        let result = self.results[i]
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        let path = self.paths[i].display();
        match result {
            Some(Ok(totals)) => {
                eprintln!("recorded {}", describe_totals(&totals, &path.to_string()));
                Ok(())
            }
            Some(Err(e)) => Err(anyhow::Error::new(e).context(format!("recording {path}"))),
            None => anyhow::bail!("the recording {path} was not finished"),
        }
    }

    fn store(&self, i: usize, result: Result<RecordTotals, RecordError>) {
        store(&self.results, i, result);
    }
}

fn store(results: &[RecordResult], i: usize, result: Result<RecordTotals, RecordError>) {
    let mut slot = results[i].lock().unwrap_or_else(PoisonError::into_inner);
    if slot.is_none() {
        *slot = Some(result);
    }
}

/// One line on what a recording holds.
pub fn describe_totals(totals: &RecordTotals, path: &str) -> String {
    let dropped = if totals.map_frames_dropped > 0 {
        format!(
            " ({} dropped: the writer fell behind)",
            totals.map_frames_dropped
        )
    } else {
        String::new()
    };
    let raw = if totals.raw_telegrams > 0 {
        format!(", {} raw telegrams", totals.raw_telegrams)
    } else {
        String::new()
    };
    format!(
        "{} scans, {} map frames{dropped}{raw} to {path}",
        totals.scans, totals.map_frames
    )
}

/// A recorder behind the runner's observer hook. The hook cannot fail, so
/// the first error is kept for [`Recordings::finished`].
pub struct RunRecorder {
    recorder: Option<Recorder>,
    results: Arc<Vec<RecordResult>>,
    index: usize,
}

impl Observer for RunRecorder {
    fn scan(&mut self, state: &RunState<'_>) {
        if let Some(recorder) = &mut self.recorder
            && let Err(stopped) = recorder.scan(&run_frame(state))
        {
            let cause = self.recorder.take().map_or(stopped, cause_of_stop);
            store(&self.results, self.index, Err(cause));
        }
    }

    fn finish(&mut self, report: &ScenarioReport) {
        if let Some(recorder) = self.recorder.take() {
            store(&self.results, self.index, recorder.finish(Some(report)));
        }
    }
}

/// Why a recorder stopped. After a write error its calls say only that it
/// stopped; finishing it gives the error itself (a full disk, say).
fn cause_of_stop(recorder: Recorder) -> RecordError {
    let path = recorder.path().to_path_buf();
    recorder
        .finish::<()>(None)
        .err()
        .unwrap_or(RecordError::Stopped { path })
}

/// What a scenario run hands a recorder or a live view after each scan.
fn run_frame<'a>(state: &'a RunState<'a>) -> Frame<'a> {
    Frame {
        scan: state.scan,
        grid: Some(state.mapper.grid()),
        world: Some(state.world),
        true_pose: Some(state.true_pose),
    }
}

/// The options of `run --live`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct LiveArgs {
    /// Serve the run to Foxglove over its WebSocket protocol on 127.0.0.1,
    /// paced at real time × --live-speed (one scenario). The run starts
    /// once a client subscribes, and the view stays up after it until the
    /// last client disconnects.
    #[arg(long)]
    pub live: bool,
    /// The live view's port (0: any free one).
    #[arg(long, value_name = "PORT", default_value_t = 8765, requires = "live")]
    pub live_port: u16,
    /// Seconds of the run per second of the wall clock; 0 runs as fast as it goes.
    #[arg(long, value_name = "SPEED", default_value_t = 1.0, requires = "live")]
    pub live_speed: f64,
    /// Start at once instead of waiting for a client to subscribe.
    #[arg(long, requires = "live")]
    pub live_no_wait: bool,
}

/// How often the live view looks for clients while it waits.
const LIVE_POLL: Duration = Duration::from_millis(50);

/// A live view of one scenario run.
pub struct Live {
    view: Arc<Mutex<LiveView>>,
}

impl Live {
    /// Starts the server for `scenarios` (exactly one), prints the URL to
    /// open, and waits for a client unless told not to.
    pub fn start(args: &LiveArgs, scenarios: &[Scenario]) -> anyhow::Result<Live> {
        let [scenario] = scenarios else {
            anyhow::bail!(
                "--live shows one scenario; {} were given (name one, e.g. scenarios/nist_hallway.toml)",
                scenarios.len()
            );
        };
        anyhow::ensure!(
            args.live_speed.is_finite() && args.live_speed >= 0.0,
            "--live-speed {}: needs 0 (as fast as it goes) or a positive speed",
            args.live_speed
        );
        let options = LiveOptions {
            port: args.live_port,
            speed: args.live_speed,
            name: format!("cowcatcher: {}", scenario.name),
            ..LiveOptions::default()
        };
        let view = LiveView::start(scenario.mount, &options)?;
        eprintln!(
            "live view of {} at {} (Foxglove: Open connection → Foxglove WebSocket)",
            scenario.name,
            view.url()
        );
        if !args.live_no_wait {
            eprintln!("waiting for a client to subscribe…");
            view.wait_for_subscriber(LIVE_POLL, || false);
        }
        Ok(Live {
            view: Arc::new(Mutex::new(view)),
        })
    }

    /// The observer that publishes the run.
    pub fn observer(&self) -> LiveObserver {
        LiveObserver {
            view: Arc::clone(&self.view),
        }
    }

    /// After the run: keeps serving while a client is connected, then stops.
    pub fn close(self) {
        let view = match Arc::try_unwrap(self.view) {
            Ok(view) => view.into_inner().unwrap_or_else(PoisonError::into_inner),
            Err(_) => return,
        };
        if view.clients() > 0 {
            eprintln!(
                "the run is over; the live view stays at {} until the last client disconnects (Ctrl-C ends it)",
                view.url()
            );
            view.wait_while_connected(LIVE_POLL, || false);
        }
        view.stop();
    }
}

/// Publishes each scan of a run to the live view.
pub struct LiveObserver {
    view: Arc<Mutex<LiveView>>,
}

impl Observer for LiveObserver {
    fn scan(&mut self, state: &RunState<'_>) {
        let mut view = self.view.lock().unwrap_or_else(PoisonError::into_inner);
        view.scan(&run_frame(state));
    }
}

/// Several observers in one.
pub struct Observers(pub Vec<Box<dyn Observer + Send>>);

impl Observers {
    /// `None` when there is nothing to observe.
    pub fn boxed(self) -> Option<Box<dyn Observer + Send>> {
        (!self.0.is_empty()).then(|| Box::new(self) as Box<dyn Observer + Send>)
    }
}

impl Observer for Observers {
    fn scan(&mut self, state: &RunState<'_>) {
        for o in &mut self.0 {
            o.scan(state);
        }
    }
    fn finish(&mut self, report: &ScenarioReport) {
        for o in &mut self.0 {
            o.finish(report);
        }
    }
}

/// The options of `lms200 dump|record` that record.
#[derive(clap::Args, Clone, Debug)]
pub struct DeviceRecordArgs {
    /// Record the scans, the map and the raw telegrams to this MCAP file.
    #[arg(long, value_name = "OUT.mcap")]
    pub record: Option<PathBuf>,
    /// The scanner's downward tilt on the vehicle, degrees (for the map).
    #[arg(long, value_name = "DEG", default_value_t = 12.0)]
    pub tilt_deg: f64,
    /// The height of the scanner's centre above the floor, metres (for the map).
    #[arg(long, value_name = "M", default_value_t = 1.1)]
    pub height_m: f64,
}

type Telegrams = Receiver<(f64, Vec<u8>)>;

/// A device recording about to start: the tap the driver is opened with
/// collects the telegrams until the recorder exists.
pub struct DeviceTap {
    path: PathBuf,
    mount: Mount,
    telegrams: Telegrams,
}

impl DeviceTap {
    /// The tap for the driver (none without --record), after checking the
    /// target and the mount.
    pub fn new(
        args: &DeviceRecordArgs,
    ) -> anyhow::Result<(Option<DeviceTap>, Option<TelegramTap>)> {
        let Some(path) = &args.record else {
            return Ok((None, None));
        };
        check_target(path, &[])?;
        let mount =
            Mount::from_tilt_height_deg(args.tilt_deg, args.height_m).with_context(|| {
                format!("--tilt-deg {} --height-m {}", args.tilt_deg, args.height_m)
            })?;
        let (tx, telegrams) = channel();
        let tap: TelegramTap = Box::new(move |t, bytes| {
            let _ = tx.send((t, bytes.to_vec()));
        });
        let pending = DeviceTap {
            path: path.clone(),
            mount,
            telegrams,
        };
        Ok((Some(pending), Some(tap)))
    }

    /// Starts the recording once the driver has found and set up the device.
    pub fn start(self, lms: &Lms200) -> anyhow::Result<DeviceRecording> {
        let (variant, units) = (lms.variant(), lms.units());
        let mut info = RunInfo::new("lms200", variant, units, self.mount);
        let config = MapConfig::default();
        info.map = Some(config.clone());
        info.program = program();
        info.extra.insert("port".into(), lms.path().to_string());
        info.extra.insert("baud".into(), lms.baud().to_string());
        if let Ok(t0) = lms.opened_at().duration_since(std::time::UNIX_EPOCH) {
            info.extra.insert(
                "opened_at_unix_s".into(),
                format!("{:.6}", t0.as_secs_f64()),
            );
        }
        let mapper = Mapper::new(config, self.mount).context("the map for the recording")?;
        let recorder = Recorder::create(&self.path, &info, RecordOptions::default())?;
        let mut recording = DeviceRecording {
            recorder: Some(recorder),
            mapper,
            telegrams: self.telegrams,
        };
        recording.drain_telegrams()?;
        Ok(recording)
    }
}

/// A device's scans, their map and the raw telegrams, being recorded.
pub struct DeviceRecording {
    /// `None` once a write failed (its cause was returned then).
    recorder: Option<Recorder>,
    mapper: Mapper,
    telegrams: Telegrams,
}

impl DeviceRecording {
    /// Records a scan (and its map when due), then the telegrams received
    /// up to it.
    pub fn scan(&mut self, scan: &Scan) -> anyhow::Result<()> {
        self.mapper.integrate(scan);
        let frame = Frame {
            grid: Some(self.mapper.grid()),
            ..Frame::scan(scan)
        };
        let telegrams = &self.telegrams;
        Self::record(&mut self.recorder, |r| r.scan(&frame))?;
        Self::drain(&mut self.recorder, telegrams)
    }

    fn drain_telegrams(&mut self) -> anyhow::Result<()> {
        Self::drain(&mut self.recorder, &self.telegrams)
    }

    fn drain(recorder: &mut Option<Recorder>, telegrams: &Telegrams) -> anyhow::Result<()> {
        for (t, bytes) in telegrams.try_iter() {
            Self::record(recorder, |r| r.raw_telegram(t, &bytes))?;
        }
        Ok(())
    }

    /// One call on the recorder; on failure the recorder is finished and
    /// the error that stopped it returned.
    fn record(
        recorder: &mut Option<Recorder>,
        call: impl FnOnce(&mut Recorder) -> Result<(), RecordError>,
    ) -> anyhow::Result<()> {
        let Some(r) = recorder else {
            anyhow::bail!("the recording stopped after an earlier error");
        };
        if call(r).is_ok() {
            return Ok(());
        }
        match recorder.take() {
            Some(r) => Err(cause_of_stop(r).into()),
            None => Ok(()),
        }
    }

    /// Writes the last telegrams, the device's counts as the report, and
    /// closes the file; says what it holds.
    pub fn finish(mut self, lms: &Lms200) -> anyhow::Result<RecordTotals> {
        self.drain_telegrams()?;
        let stats = lms.stats();
        let d = stats.decoder;
        let report = serde_json::json!({
            "source": "lms200",
            "port": lms.path(),
            "baud": lms.baud().to_string(),
            "scans": stats.scans,
            "bytes": d.bytes,
            "telegrams": d.telegrams,
            "garbage_bytes": d.garbage_bytes,
            "bad_crcs": d.bad_crcs,
            "truncated": d.truncated,
            "rejected": stats.rejected,
        });
        let recorder = self
            .recorder
            .take()
            .context("the recording stopped earlier")?;
        let path = recorder.path().display().to_string();
        let totals = recorder.finish(Some(&report))?;
        eprintln!("recorded {}", describe_totals(&totals, &path));
        Ok(totals)
    }
}

/// What `run --record` and `run --live` add to `cowcatcher run`.
pub struct RunExtras {
    recordings: Option<Recordings>,
    live: Option<Live>,
}

impl RunExtras {
    /// Checks the recordings' targets and starts the live view (waiting for
    /// a client), before anything runs.
    pub fn start(
        record: Option<&Path>,
        live: &LiveArgs,
        scenarios: &[Scenario],
    ) -> anyhow::Result<RunExtras> {
        let recordings = record
            .map(|out| Recordings::plan(out, scenarios))
            .transpose()?;
        let live = live
            .live
            .then(|| Live::start(live, scenarios))
            .transpose()?;
        Ok(RunExtras { recordings, live })
    }

    /// The observers of scenario `i`'s run, if any.
    pub fn observer(&self, i: usize, scenario: &Scenario) -> Option<Box<dyn Observer + Send>> {
        let mut observers = Observers(Vec::new());
        if let Some(o) = self
            .recordings
            .as_ref()
            .and_then(|r| r.observer(i, scenario))
        {
            observers.0.push(Box::new(o));
        }
        if let Some(live) = &self.live {
            observers.0.push(Box::new(live.observer()));
        }
        observers.boxed()
    }

    /// After the runs: says what each recording holds (failing if one
    /// failed), and keeps the live view up while a client watches.
    pub fn finish(self) -> anyhow::Result<()> {
        let mut first_error = None;
        if let Some(recordings) = &self.recordings {
            for i in 0..recordings.paths.len() {
                if let Err(e) = recordings.finished(i) {
                    eprintln!("error: {e:#}");
                    first_error.get_or_insert(e);
                }
            }
        }
        if let Some(live) = self.live {
            live.close();
        }
        first_error.map_or(Ok(()), Err)
    }
}
