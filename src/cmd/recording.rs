//! The options of `run --record`, `run --live`, `lms200 dump|record
//! --record` and `--profile`, and what the program says as it records:
//! where the recordings go, what they hold, where the live view is.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use anyhow::Context as _;
use lms200_serial::TelegramTap;
use record::{
    DeviceTap, LiveObserver, LiveOptions, LiveView, Profile, RecordError, RecordOptions,
    RecordTotals, RunTargets, Target,
};
use scan::Mount;
use scenario::Scenario;

/// The program and its version, as recordings name it.
pub fn program() -> String {
    format!("cowcatcher {}", env!("CARGO_PKG_VERSION"))
}

/// What `--record` writes (`--profile`), for every command that records.
#[derive(clap::Args, Clone, Copy, Debug, Default)]
pub struct ProfileArgs {
    /// What --record writes: `foxglove` (one MCAP file with Foxglove's
    /// schemas and this project's channels, which replay judges again) or
    /// `ros2` (a ROS 2 bag folder, metadata.yaml and MCAP, CDR: /scan,
    /// /points, /tf, /tf_static, /odom, /map, /elevation).
    #[arg(
        long,
        value_name = "PROFILE",
        default_value = "foxglove",
        requires = "record"
    )]
    pub profile: Profile,
}

impl ProfileArgs {
    /// The recorder's options for this profile.
    pub fn options(self) -> RecordOptions {
        RecordOptions {
            profile: self.profile,
            ..RecordOptions::default()
        }
    }

    /// Checks that a recording of this profile may be written at `path`
    /// (not over any of `inputs`) and says when it replaces an earlier one.
    pub fn check_target(self, path: &Path, inputs: &[&Path]) -> anyhow::Result<()> {
        say_target(path, record::check_target_for(self.profile, path, inputs)?);
        Ok(())
    }
}

/// Says that the recording at `path` replaces an earlier one, when it does.
fn say_target(path: &Path, target: Target) {
    if target == Target::Replaces {
        eprintln!("replacing the earlier recording {}", path.display());
    }
}

/// Where the recordings of `run --record OUT` go (see [`RunTargets::plan`]),
/// checked before anything runs; says what it made and what it replaces.
pub fn plan_recordings(
    out: &Path,
    scenarios: &[Scenario],
    profile: Profile,
) -> anyhow::Result<Vec<PathBuf>> {
    let plan = RunTargets::plan(out, scenarios, profile)?;
    if let Some(folder) = &plan.created_folder {
        eprintln!("created the folder {} for the recordings", folder.display());
    }
    for (path, target) in &plan.targets {
        say_target(path, *target);
    }
    Ok(plan.targets.into_iter().map(|(path, _)| path).collect())
}

/// Says what a finished recording holds, or why it failed.
pub fn say_recorded(path: &Path, result: Result<RecordTotals, RecordError>) -> anyhow::Result<()> {
    match result {
        Ok(totals) => {
            eprintln!("recorded {}", totals.describe(path));
            Ok(())
        }
        Err(e) => Err(anyhow::Error::new(e).context(format!("recording {}", path.display()))),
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
        LiveObserver::new(Arc::clone(&self.view))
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

/// The options of `lms200 dump|record` that record.
#[derive(clap::Args, Clone, Debug)]
pub struct DeviceRecordArgs {
    /// Record the scans, the map and the raw telegrams to this MCAP file
    /// (with --profile ros2, the scans and the map to this bag folder).
    #[arg(long, value_name = "OUT.mcap|BAG")]
    pub record: Option<PathBuf>,
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// The scanner's downward tilt on the vehicle, degrees (for the map).
    #[arg(long, value_name = "DEG", default_value_t = 12.0)]
    pub tilt_deg: f64,
    /// The height of the scanner's centre above the floor, metres (for the map).
    #[arg(long, value_name = "M", default_value_t = 1.1)]
    pub height_m: f64,
}

impl DeviceRecordArgs {
    /// The device recording about to start and the tap to open the driver
    /// with (none without --record), after checking the target and the mount.
    pub fn tap(&self) -> anyhow::Result<(Option<DeviceTap>, Option<TelegramTap>)> {
        let Some(path) = &self.record else {
            return Ok((None, None));
        };
        self.profile.check_target(path, &[])?;
        let mount =
            Mount::from_tilt_height_deg(self.tilt_deg, self.height_m).with_context(|| {
                format!("--tilt-deg {} --height-m {}", self.tilt_deg, self.height_m)
            })?;
        let (pending, tap) = DeviceTap::new(path, mount).context("the map for the recording")?;
        Ok((
            Some(pending.with_options(self.profile.options())),
            Some(tap),
        ))
    }
}
