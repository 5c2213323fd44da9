//! `cowcatcher run`: run scenarios, print a table per scenario and a
//! verdict, and exit non-zero when an expectation fails.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use rayon::prelude::*;
use record::{RecordError, RecordTotals, RunRecorder};
use scenario::{Observer, Report, RunOptions, RunState, Scenario, ScenarioReport};

use super::recording::{Live, plan_recordings, program, say_recorded};
use super::render::FigureWriter;

/// Arguments of `cowcatcher run`.
#[derive(clap::Args, Default)]
pub struct Args {
    /// Scenario files; none runs every bundled scenario.
    pub scenarios: Vec<PathBuf>,
    /// Write the report as JSON to PATH (`-` for standard output).
    #[arg(long, value_name = "PATH")]
    pub json: Option<PathBuf>,
    /// How many scenarios to run at once (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print only the verdicts.
    #[arg(long, short)]
    pub quiet: bool,
    /// Record the run to OUT.mcap (one scenario) or into the folder DIR
    /// (one NAME.mcap per scenario), to replay with `cowcatcher replay`;
    /// with --profile ros2, a ROS 2 bag folder OUT (or DIR/NAME per scenario).
    #[arg(long, value_name = "OUT.mcap|DIR")]
    pub record: Option<PathBuf>,
    #[command(flatten)]
    pub profile: super::recording::ProfileArgs,
    #[command(flatten)]
    pub live: super::recording::LiveArgs,
    /// Write each scenario's figures (top, 3d, scan) into DIR at the end of its run.
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
    /// Simulate without errors (as `ideal = true` in every scenario's
    /// `[errors]`): the scanner exactly where the mapper believes, a body
    /// that never leans, thin rays answered as at normal incidence.
    #[arg(long)]
    pub ideal: bool,
    /// An a priori map (ROS map_server's YAML, e.g. from `cowcatcher
    /// world plan`) fused into every scenario's world model, the robot
    /// localised against it; the report lists where the map differs from
    /// it. A world file (`.toml`) gives its building plan, drawn at the
    /// map's resolution. Replaces a scenario's `[prior] map`, keeping its
    /// other keys.
    #[arg(long, value_name = "MAP.yaml")]
    pub prior: Option<PathBuf>,
    #[command(flatten)]
    pub map_config: super::MapConfigArg,
}

/// The folder of bundled scenarios: `scenarios/` in the working directory,
/// else beside the program or above it (a checkout's `target/release/`
/// binary finds the checkout's), else the one this program was built from.
pub fn bundled_scenarios_dir() -> PathBuf {
    let here = PathBuf::from("scenarios");
    if here.is_dir() {
        return here;
    }
    let beside_program = std::env::current_exe().ok().and_then(|exe| {
        exe.ancestors()
            .skip(1)
            .take(4)
            .map(|dir| dir.join("scenarios"))
            .find(|dir| dir.join("nist_hallway.toml").is_file())
    });
    beside_program.unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios"))
}

/// Every `*.toml` in the bundled scenarios folder, sorted.
pub fn bundled_scenarios() -> anyhow::Result<Vec<PathBuf>> {
    let dir = bundled_scenarios_dir();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("cannot list the bundled scenarios in {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    Ok(files)
}

/// Loads scenario files, or the bundled ones when none are given.
pub fn load_scenarios(paths: &[PathBuf]) -> anyhow::Result<Vec<Scenario>> {
    let paths = if paths.is_empty() {
        bundled_scenarios()?
    } else {
        paths.to_vec()
    };
    anyhow::ensure!(!paths.is_empty(), "no scenarios to run");
    paths
        .iter()
        .map(|p| Scenario::load(p).map_err(anyhow::Error::from))
        .collect()
}

/// A progress bar per scenario.
struct Progress {
    bar: ProgressBar,
    last: u64,
}

impl Progress {
    fn new(multi: &MultiProgress, name: &str) -> Progress {
        let bar = multi.add(ProgressBar::new(1000));
        let style = ProgressStyle::with_template(
            "{prefix:>24} [{bar:30}] {percent:>3}% {elapsed_precise} eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
        bar.set_style(style);
        bar.set_prefix(name.to_string());
        Progress {
            bar,
            last: u64::MAX,
        }
    }
}

impl Observer for Progress {
    fn scan(&mut self, state: &RunState<'_>) {
        let permille = (state.progress * 1000.0) as u64;
        if permille != self.last {
            self.bar.set_position(permille);
            self.last = permille;
        }
    }
}

/// What a run does besides its progress bar: `--record` (one recording
/// per scenario, at these paths), `--live`, `--figures`.
#[derive(Clone, Copy)]
struct Extras<'a> {
    recordings: Option<&'a [PathBuf]>,
    /// How the recordings are written.
    record: record::RecordOptions,
    live: Option<&'a Live>,
    figures: Option<&'a FigureWriter>,
}

/// One scenario's finished run: its report and, with `--record`, what its
/// recording holds or why it failed.
struct Finished {
    report: ScenarioReport,
    recording: Option<Result<RecordTotals, RecordError>>,
}

/// Runs scenarios in parallel (results in the given order), each with a
/// progress bar and the extras.
fn run_all(
    scenarios: &[Scenario],
    jobs: Option<usize>,
    extras: Extras<'_>,
) -> anyhow::Result<Vec<Finished>> {
    let multi = MultiProgress::new();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    let results: Vec<anyhow::Result<Finished>> = pool.install(|| {
        scenarios
            .par_iter()
            .enumerate()
            .map(|(i, scenario)| run_one(scenario, &multi, extras, i))
            .collect()
    });
    // The first failure in the scenarios' order, whichever failed first.
    results.into_iter().collect()
}

/// Runs scenario `i` with its progress bar, recorder and live view, and
/// writes its figures.
fn run_one(
    scenario: &Scenario,
    multi: &MultiProgress,
    extras: Extras<'_>,
    i: usize,
) -> anyhow::Result<Finished> {
    let mut progress = Progress::new(multi, &scenario.name);
    let mut recorder = extras
        .recordings
        .map(|paths| RunRecorder::start_with(&paths[i], scenario, &program(), extras.record));
    let mut observers = (
        &mut progress,
        (
            recorder.as_mut().and_then(|r| r.as_mut().ok()),
            extras.live.map(Live::observer),
        ),
    );
    let outcome = scenario::run(scenario, RunOptions::default(), &mut observers)
        .with_context(|| format!("scenario {}", scenario.file.display()))?;
    drop(observers);
    progress.bar.finish_and_clear();
    if let Some(figures) = extras.figures {
        figures.write(scenario, &outcome)?;
    }
    Ok(Finished {
        report: outcome.report,
        recording: recorder.map(|r| r.and_then(RunRecorder::finished)),
    })
}

/// Writes the report as JSON to a file or, for `-`, standard output.
pub fn write_json(report: &impl serde::Serialize, path: &Path) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(report)?;
    if path == Path::new("-") {
        let mut out = std::io::stdout().lock();
        writeln!(out, "{text}")?;
    } else {
        std::fs::write(path, text + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// Prints each scenario's table (or verdict) and the overall verdict.
pub fn print_report(report: &Report, quiet: bool, to_stderr: bool) {
    let mut text = String::new();
    for s in &report.scenarios {
        if quiet {
            text.push_str(&format!(
                "{}: {}\n",
                s.name,
                if s.passed { "PASS" } else { "FAIL" }
            ));
        } else {
            text.push_str(&s.table());
            text.push('\n');
        }
    }
    let failed = report.scenarios.iter().filter(|s| !s.passed).count();
    text.push_str(&format!(
        "{} scenarios, {} passed, {} failed: {}\n",
        report.scenarios.len(),
        report.scenarios.len() - failed,
        failed,
        if failed == 0 { "PASS" } else { "FAIL" }
    ));
    if to_stderr {
        eprint!("{text}");
    } else {
        print!("{text}");
    }
}

/// Runs `cowcatcher run`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut scenarios = load_scenarios(&args.scenarios)?;
    if args.ideal {
        scenarios.iter_mut().for_each(|s| s.errors.ideal = true);
    }
    if let Some(map) = &args.prior {
        for s in &mut scenarios {
            s.set_prior_map(map.clone());
        }
    }
    if let Some(constants) = args.map_config.load()? {
        scenarios
            .iter_mut()
            .for_each(|s| constants.apply(&mut s.map.sensor));
    }
    let recordings = args
        .record
        .as_deref()
        .map(|out| plan_recordings(out, &scenarios, args.profile.profile))
        .transpose()?;
    let live = args
        .live
        .live
        .then(|| Live::start(&args.live, &scenarios))
        .transpose()?;
    let figures = args.figures.as_deref().map(FigureWriter::new).transpose()?;
    let extras = Extras {
        recordings: recordings.as_deref(),
        record: args.profile.options(),
        live: live.as_ref(),
        figures: figures.as_ref(),
    };
    let (reports, recorded): (Vec<_>, Vec<_>) = run_all(&scenarios, args.jobs, extras)?
        .into_iter()
        .map(|f| (f.report, f.recording))
        .unzip();
    let report = Report { scenarios: reports };
    let json_to_stdout = args.json.as_deref() == Some(Path::new("-"));
    print_report(&report, args.quiet, json_to_stdout);
    if let Some(path) = &args.json {
        write_json(&report, path)?;
    }
    let mut first_error = None;
    for (path, result) in recordings
        .iter()
        .flatten()
        .zip(recorded.into_iter().flatten())
    {
        if let Err(e) = say_recorded(path, result) {
            eprintln!("error: {e:#}");
            first_error.get_or_insert(e);
        }
    }
    if let Some(live) = live {
        live.close();
    }
    if let Some(e) = first_error {
        return Err(e);
    }
    Ok(if report.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
