//! `cowcatcher sweep`: run scenarios over a grid of mounts (tilt × height
//! × speed), in parallel or as one shard of the grid, and write the CSV,
//! heatmaps and summary; `cowcatcher sweep merge`: merge shards into what
//! the whole sweep writes.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Context as _;
use indicatif::{ProgressBar, ProgressStyle};
use scenario::Scenario;
use sweep::{Axis, Plan, Point, Progress, Shard, TrialErrors, UNITS_PER_POINT};

/// Arguments of `cowcatcher sweep`.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    /// Merge shards instead of running.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// What to run.
    #[command(flatten)]
    pub run: RunArgs,
}

/// The subcommands of `cowcatcher sweep`.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Merge the output folders of shards 1/N … N/N into the whole sweep's.
    Merge(MergeArgs),
}

/// Arguments of a sweep run.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Scenario files.
    #[arg(required = true, value_name = "SCENARIO")]
    pub scenarios: Vec<PathBuf>,
    /// Tilts, degrees: FROM:TO:STEP (both ends included) or one value.
    #[arg(
        long,
        required = true,
        allow_hyphen_values = true,
        value_name = "FROM:TO:STEP"
    )]
    pub tilt_deg: Option<Axis>,
    /// Heights of the scan centre, metres: FROM:TO:STEP or one value.
    #[arg(
        long,
        required = true,
        allow_hyphen_values = true,
        value_name = "FROM:TO:STEP"
    )]
    pub height_m: Option<Axis>,
    /// Robot speeds, m/s: one value or FROM:TO:STEP (default: each scenario's own).
    #[arg(long, allow_hyphen_values = true, value_name = "SPEED|FROM:TO:STEP")]
    pub speed_mps: Option<Axis>,
    /// How many runs at once (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only the K-th of N disjoint slices of the grid (1-based K), or
    /// `auto`: the shard of this Slurm array task, Kubernetes indexed Job
    /// pod, or SHARD_INDEX (from 0) of SHARD_COUNT.
    #[arg(long, value_name = "K/N|auto")]
    pub shard: Option<ShardArg>,
    /// The output folder.
    #[arg(long, required = true, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run every mount N times, each trial with its own draws of the
    /// scenarios' `[errors]` (seeded: the same N trials on every run and
    /// shard).
    #[arg(long, default_value_t = 1, value_name = "N")]
    pub trials: u32,
    /// Bounds of the mount's calibration, drawn uniformly per trial in
    /// place of the scenarios' own: KEY=BOUND,... with keys tilt_deg,
    /// roll_deg, yaw_deg (degrees), height_m, forward_m (metres).
    #[arg(long, value_name = "KEY=BOUND,...")]
    pub tolerance: Option<sweep::Tolerance>,
    /// Run every mount without errors (as `ideal = true` in `[errors]`).
    #[arg(long)]
    pub ideal: bool,
    /// An a priori map (map_server's YAML) every scenario's runs are fused
    /// with and localised against, as `run --prior`.
    #[arg(long, value_name = "MAP.yaml")]
    pub prior: Option<PathBuf>,
    #[command(flatten)]
    pub map_config: super::MapConfigArg,
}

/// `--shard`: a given `K/N`, or `auto` from the environment.
#[derive(Clone, Copy, Debug)]
pub enum ShardArg {
    /// `K/N`.
    Given(Shard),
    /// `auto`.
    Auto,
}

impl std::str::FromStr for ShardArg {
    type Err = sweep::ShardError;

    fn from_str(text: &str) -> Result<ShardArg, sweep::ShardError> {
        if text.trim() == "auto" {
            Ok(ShardArg::Auto)
        } else {
            text.parse().map(ShardArg::Given)
        }
    }
}

/// Arguments of `cowcatcher sweep merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// The shards' output folders.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// The merged output folder.
    #[arg(long, required = true, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs `cowcatcher sweep`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args.command {
        Some(Command::Merge(merge)) => run_merge(merge),
        None => run_sweep(args.run),
    }
}

fn run_sweep(args: RunArgs) -> anyhow::Result<ExitCode> {
    let (Some(tilts), Some(heights), Some(out)) = (args.tilt_deg, args.height_m, args.out) else {
        anyhow::bail!("a sweep needs --tilt-deg, --height-m and --out");
    };
    let mut scenarios = args
        .scenarios
        .iter()
        .map(|p| Scenario::load(p).map_err(anyhow::Error::from))
        .collect::<anyhow::Result<Vec<_>>>()?;
    if let Some(map) = &args.prior {
        scenarios
            .iter_mut()
            .for_each(|s| s.set_prior_map(map.clone()));
    }
    let plan = Plan::new(scenarios, tilts, heights, args.speed_mps)?.with_trials(TrialErrors {
        trials: args.trials,
        tolerance: args.tolerance.unwrap_or_default(),
        ideal: args.ideal,
    })?;
    let shard = match args.shard {
        None => Shard::WHOLE,
        Some(ShardArg::Given(shard)) => shard,
        Some(ShardArg::Auto) => {
            let (shard, source) = Shard::from_environment(|name| std::env::var(name).ok())?;
            eprintln!("shard {shard} from {}", source.describe());
            shard
        }
    };
    let points = plan.shard_points(shard).len();
    let bar = SweepBar::new(points);
    let rows = sweep::run_shard(&plan, shard, args.jobs, &bar)?;
    bar.bar.finish_and_clear();
    let written = sweep::write(&out, shard, &plan.grid(), &rows)?;
    let of_shard = if shard.is_whole() {
        String::new()
    } else {
        format!(" (shard {shard} of {} points)", plan.points().len())
    };
    println!(
        "{} runs{of_shard} written to {}:",
        rows.len(),
        out.display()
    );
    print_files(&written.files);
    Ok(ExitCode::SUCCESS)
}

fn run_merge(args: MergeArgs) -> anyhow::Result<ExitCode> {
    refuse_input_as_output(&args.dirs, &args.out)?;
    let (grid, rows) = sweep::merge(&args.dirs)?;
    let written = sweep::write(&args.out, Shard::WHOLE, &grid, &rows)?;
    println!(
        "{} shards merged: {} runs written to {}:",
        args.dirs.len(),
        rows.len(),
        args.out.display()
    );
    print_files(&written.files);
    Ok(ExitCode::SUCCESS)
}

/// Writing the merge into one of the shards would replace the files it
/// was read from with the whole, and leave no shard to merge again.
fn refuse_input_as_output(dirs: &[PathBuf], out: &Path) -> anyhow::Result<()> {
    let Ok(out_real) = out.canonicalize() else {
        return Ok(());
    };
    for dir in dirs {
        let real = dir
            .canonicalize()
            .with_context(|| format!("cannot open the shard folder {}", dir.display()))?;
        anyhow::ensure!(
            real != out_real,
            "--out {} is one of the shards being merged: write the merge to a folder of its own",
            out.display()
        );
    }
    Ok(())
}

fn print_files(files: &[PathBuf]) {
    for f in files {
        println!("  {}", f.display());
    }
}

/// The sweep's progress bar: the simulated share of every run, with the
/// count of finished runs and an ETA. indicatif draws on standard error,
/// and not at all when it is not a terminal.
struct SweepBar {
    bar: ProgressBar,
    done: AtomicUsize,
    points: usize,
}

impl SweepBar {
    fn new(points: usize) -> SweepBar {
        let bar = ProgressBar::new(points as u64 * UNITS_PER_POINT);
        let style = ProgressStyle::with_template(
            "sweep [{bar:40}] {percent:>3}% {msg} {elapsed_precise} eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
        bar.set_style(style);
        bar.set_message(format!("0/{points} runs"));
        SweepBar {
            bar,
            done: AtomicUsize::new(0),
            points,
        }
    }
}

impl Progress for SweepBar {
    fn advance(&self, units: u64) {
        self.bar.inc(units);
    }

    fn point_done(&self, _point: &Point) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        self.bar.set_message(format!("{done}/{} runs", self.points));
    }
}
