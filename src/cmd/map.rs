//! `cowcatcher map`: the mapper on a live LMS 200, each scan posed by the
//! robot's odometry; with `--judge S`, the live map judged against
//! scenario S's ground truth and reported as `cowcatcher run` reports.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use anyhow::Context;
use lms200_serial::{DriverOptions, Lms200};
use map::{MapConfig, Mapper};
use odom::{FeedSpec, OdomFeed, TrackOptions};
use onboard::{Ending, JudgedSession, Limits, Next, Session, SessionSnapshot};
use record::{DeviceTap, RunRecorder};
use scan::{Mount, Scan};
use scenario::{Observer, Report, RunOptions, RunState, Scenario};

use super::lms200::DeviceArgs;
use super::recording::{program, say_recorded};

/// Arguments of `cowcatcher map`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub device: DeviceArgs,
    #[command(flatten)]
    pub map_config: super::MapConfigArg,
    /// Where the odometry comes from: tcp://HOST:PORT (connect and read),
    /// udp://HOST:PORT (bind and receive), - (stdin) or a file (read as it
    /// grows). One JSON object per line or datagram:
    /// {"t_s": 1734451200.125, "x_m": 1.25, "y_m": -0.40, "yaw_deg": 3.5},
    /// optional v_mps and w_dps; t_s is this host's wall clock, Unix seconds.
    #[arg(long, value_name = "SOURCE")]
    pub odom: FeedSpec,
    /// Odometry samples further apart than this leave a gap: mapping pauses
    /// there (with a warning) instead of guessing, seconds.
    #[arg(long, value_name = "S", default_value_t = 0.5)]
    pub odom_timeout_s: f64,
    /// How old a pose already is when stamped: a sample stamped t_s says
    /// where the robot was at t_s − this, seconds.
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub odom_latency_s: f64,
    /// How late the serial line delivers bytes, seconds, taken off every
    /// scan's time: a USB adapter's latency timer (FTDI's default is
    /// 16 ms), a pseudo-terminal's flip buffer (a few milliseconds).
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub scan_latency_s: f64,
    /// Leave the device's real-time indices as they are. By default they
    /// are turned on (one configuration write, the first time), so that
    /// every scan carries the device's own scan count: it numbers the scans
    /// exactly and times them to the device's rhythm, taking out the
    /// lateness of a busy host.
    #[arg(long)]
    pub no_real_time_indices: bool,
    /// The scanner's downward tilt, degrees.
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 12.0,
        conflicts_with = "scenario"
    )]
    pub tilt_deg: f64,
    /// The height of the scanner's centre above the floor, metres.
    #[arg(
        long,
        value_name = "M",
        default_value_t = 1.1,
        conflicts_with = "scenario"
    )]
    pub height_m: f64,
    /// Take the mount, the map's configuration, the variant and the units
    /// from this scenario.
    #[arg(long, value_name = "SCENARIO", conflicts_with = "judge")]
    pub scenario: Option<PathBuf>,
    /// Judge the live map against this scenario's ground truth (the virtual
    /// robot of `lms200 serve --scenario S --odom-out ...` drives its path)
    /// and write the report `cowcatcher run` writes; implies --scenario S.
    #[arg(long, value_name = "SCENARIO")]
    pub judge: Option<PathBuf>,
    /// Stop after this many seconds.
    #[arg(long, value_name = "S")]
    pub duration_s: Option<f64>,
    /// Stop after this many scans.
    #[arg(long, value_name = "N")]
    pub scans: Option<u64>,
    /// Record the session as MCAP: the scans with their odometry, the map
    /// and the raw telegrams; with --judge, instead what `run --record`
    /// writes (the scans, the map, the world, the ground truth and the
    /// report), so that `replay` judges it again. With --profile ros2, a
    /// ROS 2 bag folder of the scans, their poses and the map.
    #[arg(long, value_name = "OUT.mcap|BAG")]
    pub record: Option<PathBuf>,
    #[command(flatten)]
    pub profile: super::recording::ProfileArgs,
    /// Serve the map to Foxglove as it grows (ws://127.0.0.1:8765).
    #[arg(long)]
    pub live: bool,
    /// The live view's port.
    #[arg(long, value_name = "PORT", default_value_t = 8765, requires = "live")]
    pub live_port: u16,
    /// Write figures of the final map into this folder.
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
    /// Write the session's summary (with --judge: the report) as JSON here (- for stdout).
    #[arg(long, value_name = "PATH")]
    pub json: Option<PathBuf>,
}

/// Runs `cowcatcher map`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        args.odom_timeout_s.is_finite() && args.odom_timeout_s > 0.0,
        "--odom-timeout-s {} must be a positive number of seconds",
        args.odom_timeout_s
    );
    anyhow::ensure!(
        args.scan_latency_s.is_finite() && args.scan_latency_s >= 0.0,
        "--scan-latency-s {} must be a number of seconds, 0 or more",
        args.scan_latency_s
    );
    anyhow::ensure!(
        args.odom_latency_s.is_finite(),
        "--odom-latency-s {} must be a number of seconds",
        args.odom_latency_s
    );
    let scenario = args
        .judge
        .as_deref()
        .or(args.scenario.as_deref())
        .map(Scenario::load)
        .transpose()?;
    match (&args.judge, scenario) {
        (Some(_), Some(scenario)) => judged(&args, &scenario),
        (_, scenario) => mapped(&args, scenario.as_ref()),
    }
}

/// The driver's options: the scenario's variant and units where one is given.
fn driver_options(args: &Args, scenario: Option<&Scenario>) -> DriverOptions {
    DriverOptions {
        baud: args.device.baud.choice(),
        session_baud: args.device.session_baud,
        variant: scenario.map(|s| s.variant).or(args.device.variant),
        units: scenario.map(|s| s.units).or(args.device.units),
        real_time_indices: (!args.no_real_time_indices).then_some(true),
        timing: lms200_serial::HostTiming {
            latency_s: args.scan_latency_s,
            ..lms200_serial::HostTiming::default()
        },
        ..DriverOptions::default()
    }
}

/// Opens the odometry, then the device, and starts the session.
fn open_session(
    args: &Args,
    scenario: Option<&Scenario>,
    tap: Option<lms200_serial::TelegramTap>,
) -> anyhow::Result<Session<Lms200>> {
    eprintln!("odometry from {}", args.odom);
    let feed = OdomFeed::open(&args.odom)?;
    let lms = Lms200::open_tapped(&args.device.port, driver_options(args, scenario), tap)
        .with_context(|| format!("opening the LMS 200 on {}", args.device.port))?;
    eprintln!(
        "LMS 200 on {} at {} Bd: {} {}",
        args.device.port,
        lms.baud(),
        lms.variant(),
        lms.units()
    );
    let epoch = lms
        .opened_at()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    let options = TrackOptions {
        timeout_s: args.odom_timeout_s,
        latency_s: args.odom_latency_s,
        ..TrackOptions::default()
    };
    let session = Session::new(lms, epoch, feed, options).with_limits(Limits {
        duration_s: args.duration_s,
        scans: args.scans,
    });
    let stop = session.stop_flag();
    ctrlc::set_handler(move || stop.store(true, std::sync::atomic::Ordering::Relaxed))
        .context("installing the interrupt handler")?;
    Ok(session)
}

/// The mount and map configuration: the scenario's, or the flags'.
fn mount_and_map(args: &Args, scenario: Option<&Scenario>) -> anyhow::Result<(Mount, MapConfig)> {
    let (mount, mut config) = match scenario {
        Some(s) => (s.mount, scenario::map_config(s)),
        None => {
            let mount =
                Mount::from_tilt_height_deg(args.tilt_deg, args.height_m).with_context(|| {
                    format!("--tilt-deg {} --height-m {}", args.tilt_deg, args.height_m)
                })?;
            (mount, MapConfig::default())
        }
    };
    if let Some(constants) = args.map_config.load()? {
        constants.apply(&mut config.sensor);
    }
    Ok((mount, config))
}

/// Maps without a judge: scans posed by odometry into the map, recorded
/// and shown as they come.
fn mapped(args: &Args, scenario: Option<&Scenario>) -> anyhow::Result<ExitCode> {
    let (mount, config) = mount_and_map(args, scenario)?;
    let mut mapper = Mapper::new(config, mount).context("the map")?;
    let (pending, tap) = match &args.record {
        Some(path) => {
            args.profile.check_target(path, &[])?;
            let (pending, tap) =
                DeviceTap::new(path, mount).context("the map for the recording")?;
            (
                Some(pending.with_options(args.profile.options())),
                Some(tap),
            )
        }
        None => (None, None),
    };
    let mut session = open_session(args, scenario, tap)?;
    let mut recording = pending
        .map(|p| p.start(session.device(), &program()))
        .transpose()?;
    let mut live = args.live.then(|| start_live(args, mount)).transpose()?;
    let (variant, units) = (session.device().variant(), session.device().units());
    let mut scan = Scan::with_variant(variant, units);
    let mut last_mapped: Option<Scan> = None;
    let mut progress = ProgressLine::new();
    let ending = loop {
        match session.next(&mut scan) {
            Next::Scan => {
                mapper.integrate(&scan);
                if let Some(r) = &mut recording
                    && let Err(e) = r.mapped_scan(&scan, mapper.grid())
                {
                    break Ending::Device(format!("recording stopped: {e}"));
                }
                if let Some(view) = &mut live {
                    view.scan(&record::Frame {
                        grid: Some(mapper.grid()),
                        ..record::Frame::scan(&scan)
                    });
                }
                last_mapped
                    .get_or_insert_with(|| scan.clone())
                    .clone_from(&scan);
            }
            Next::Paused(_, message) => {
                if let Some(message) = message {
                    progress.say(&format!("warning: {message}"));
                }
                if let Some(r) = &mut recording {
                    let _ = r.telegrams();
                }
            }
            Next::Ended(ending) => break ending,
        }
        progress.update(&session.snapshot(), Some(&mapper));
    };
    progress.finish();
    let snapshot = session.snapshot();
    let summary = session_json(args, &snapshot, &ending, Some(&mapper));
    let mut failed = None;
    if let Some(recording) = recording {
        let path = recording.path().to_path_buf();
        let result = recording.finish_with(session.device(), Some(summary.clone()));
        if let Err(e) = say_recorded(&path, result) {
            failed = Some(e);
        }
    }
    if let Some(path) = &args.json {
        super::run::write_json(&summary, path)?;
    }
    if let (Some(dir), Some(last)) = (&args.figures, &last_mapped) {
        let label = format!("LMS 200 on {}", args.device.port);
        let snapshot = figures::Snapshot::of_mapper(&label, &mapper, last, None, None);
        super::replay::write_figures(&snapshot, dir, Path::new("map"))?;
    }
    say_ending(&snapshot, &ending);
    if let Some(e) = failed {
        return Err(e);
    }
    Ok(exit_code(&ending, true))
}

/// Maps and judges against the scenario: the runner's loop over the live
/// session, with the report `cowcatcher run` writes.
fn judged(args: &Args, scenario: &Scenario) -> anyhow::Result<ExitCode> {
    if let Some(path) = &args.record {
        args.profile.check_target(path, &[])?;
    }
    let session = open_session(args, Some(scenario), None)?;
    let handle = session.snapshot_handle();
    let say = Box::new(|m: &str| eprintln!("warning: {m}"));
    let source = JudgedSession::new(session, scenario, say)?;
    let mut recorder = args
        .record
        .as_deref()
        .map(|path| RunRecorder::start_with(path, scenario, &program(), args.profile.options()))
        .transpose()?;
    let mut progress = JudgedProgress {
        line: ProgressLine::new(),
        handle: Arc::clone(&handle),
    };
    let outcome = scenario::run_with(
        scenario,
        source,
        RunOptions::default(),
        &mut (&mut progress, recorder.as_mut()),
    )
    .with_context(|| format!("judging against {}", scenario.file.display()))?;
    progress.line.finish();
    let snapshot = handle
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .clone();
    let ending = snapshot.ending.clone().unwrap_or(Ending::Limit);
    let report = Report {
        scenarios: vec![outcome.report.clone()],
    };
    let json_to_stdout = args.json.as_deref() == Some(Path::new("-"));
    super::run::print_report(&report, false, json_to_stdout);
    if let Some(path) = &args.json {
        super::run::write_json(&report, path)?;
    }
    if let Some(recorder) = recorder {
        let path = recorder.path().to_path_buf();
        say_recorded(&path, recorder.finished())?;
    }
    if let Some(dir) = &args.figures {
        super::render::FigureWriter::new(dir)?.write(scenario, &outcome)?;
    }
    say_ending(&snapshot, &ending);
    Ok(exit_code(&ending, report.passed()))
}

/// Success when the session ended by a limit or Ctrl-C and `passed`.
fn exit_code(ending: &Ending, passed: bool) -> ExitCode {
    match ending {
        Ending::Limit | Ending::Interrupted if passed => ExitCode::SUCCESS,
        _ => ExitCode::FAILURE,
    }
}

/// Says how the session ended and what it counted.
fn say_ending(snapshot: &SessionSnapshot, ending: &Ending) {
    let s = &snapshot.stats;
    eprintln!(
        "{} scans read, {} mapped, {} paused ({} pauses), {} dropped by the line",
        s.scans_read, s.scans_mapped, s.scans_paused, s.pauses, s.scans_dropped
    );
    eprintln!("{}", snapshot.feed.describe());
    for problem in &snapshot.feed.problems {
        eprintln!("  {problem}");
    }
    match ending {
        Ending::Limit => {}
        Ending::Interrupted => eprintln!("interrupted: the recording and figures are complete"),
        Ending::OdometryEnded(why) | Ending::Device(why) => eprintln!("error: {why}"),
    }
}

/// The session's summary as JSON.
fn session_json(
    args: &Args,
    snapshot: &SessionSnapshot,
    ending: &Ending,
    mapper: Option<&Mapper>,
) -> serde_json::Value {
    let census = mapper.map(|m| m.grid().census());
    serde_json::json!({
        "port": args.device.port,
        "odometry_source": args.odom.to_string(),
        "ending": ending.to_string(),
        "session": snapshot.stats,
        "odometry": snapshot.feed,
        "map": census.map(|c| serde_json::json!({
            "known_cells": c.known,
            "obstacle_cells": c.obstacle,
            "lethal_cells": c.lethal,
            "extent_m": c.extent.map(|e| [e.min_x_m, e.min_y_m, e.max_x_m, e.max_y_m]),
        })),
    })
}

/// Starts the live view (it does not wait for a client: the robot moves).
fn start_live(args: &Args, mount: Mount) -> anyhow::Result<record::LiveView> {
    let options = record::LiveOptions {
        port: args.live_port,
        speed: 0.0,
        name: format!("cowcatcher: LMS 200 on {}", args.device.port),
        ..record::LiveOptions::default()
    };
    let view = record::LiveView::start(mount, &options)?;
    eprintln!(
        "live view at {} (Foxglove: Open connection → Foxglove WebSocket)",
        view.url()
    );
    Ok(view)
}

/// One line on stderr, rewritten once a second: scans a second, dropped
/// and paused scans, the odometry's rate, the map's extent.
struct ProgressLine {
    last: Instant,
    started: Instant,
    shown: bool,
}

impl ProgressLine {
    fn new() -> ProgressLine {
        ProgressLine {
            last: Instant::now(),
            started: Instant::now(),
            shown: false,
        }
    }

    fn update(&mut self, snapshot: &SessionSnapshot, mapper: Option<&Mapper>) {
        if self.last.elapsed() < Duration::from_secs(1) {
            return;
        }
        self.last = Instant::now();
        let s = &snapshot.stats;
        let rate = s.scans_read as f64 / self.started.elapsed().as_secs_f64().max(1e-9);
        let extent =
            mapper
                .and_then(|m| m.grid().census().extent)
                .map_or("empty".to_string(), |e| {
                    format!(
                        "{:.1} × {:.1} m",
                        e.max_x_m - e.min_x_m,
                        e.max_y_m - e.min_y_m
                    )
                });
        eprint!(
            "\r{} scans ({rate:.1}/s), {} dropped, {} paused, odometry {:.0} Hz, map {extent}   ",
            s.scans_read, s.scans_dropped, s.scans_paused, snapshot.odometry_rate_hz
        );
        let _ = std::io::stderr().flush();
        self.shown = true;
    }

    /// Says a message on a line of its own.
    fn say(&mut self, message: &str) {
        if std::mem::take(&mut self.shown) {
            eprintln!();
        }
        eprintln!("{message}");
    }

    fn finish(&mut self) {
        if std::mem::take(&mut self.shown) {
            eprintln!();
        }
    }
}

/// The progress line of a judged session, as a runner's observer.
struct JudgedProgress {
    line: ProgressLine,
    handle: Arc<Mutex<SessionSnapshot>>,
}

impl Observer for JudgedProgress {
    fn scan(&mut self, state: &RunState<'_>) {
        let snapshot = self
            .handle
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone();
        self.line.update(&snapshot, Some(state.mapper));
    }
}
