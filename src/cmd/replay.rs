//! `cowcatcher replay`: a recording run through the mapper again.
//!
//! A simulated run's recording (its scenario and world texts attached,
//! per-beam truth on `/truth`) is judged again over the world rebuilt from
//! the recording, with the vehicle's true motion rebuilt from the
//! scenario's path, and prints the table and verdict of `cowcatcher run`.
//! A device recording (no truth) is mapped and summed up: scans, duration,
//! the map's extent and its obstacle cells. So is a CARMEN log (the Radish
//! corpus's text format, plain or gzipped), told from MCAP by its first
//! bytes, whatever its name.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use figures::Snapshot;
use map::Mapper;
use record::{JudgedReplay, MappedReplay, Recorder, RecordingInfo, Replay, RunInfo, Truncation};
use render::{Renderer, Style};
use scan::{Mount, ScanSource};
use scenario::Report;

use super::recording::{ProfileArgs, program, say_recorded};
use serde_json::{Value, json};

/// Arguments of `cowcatcher replay`.
#[derive(clap::Args)]
pub struct Args {
    /// The recording: an MCAP file from `cowcatcher run --record` or
    /// `cowcatcher lms200 dump|record --record`, a ROS 2 bag (its folder,
    /// or a bare `.mcap` with `sensor_msgs/msg/LaserScan`), an MCAP from
    /// another tool with `foxglove.LaserScan` and `foxglove.FrameTransforms`,
    /// or a CARMEN log (`.log` or gzipped), told apart by content.
    pub file: PathBuf,
    /// Write the report as JSON to PATH (`-` for standard output).
    #[arg(long, value_name = "PATH")]
    pub json: Option<PathBuf>,
    /// Print only the verdict.
    #[arg(long, short)]
    pub quiet: bool,
    /// The scanner's tilt, degrees, for a recording that does not say how
    /// the scanner was mounted (with --height-m).
    #[arg(long, value_name = "DEG", requires = "height_m")]
    pub tilt_deg: Option<f64>,
    /// The scanner's height, metres, for a recording that does not say.
    #[arg(long, value_name = "M", requires = "tilt_deg")]
    pub height_m: Option<f64>,
    /// Record the replay: each scan again with the map it makes, to
    /// OUT.mcap (a simulated run's also with its world and truth, as
    /// `run --record` writes), or with --profile ros2 to the ROS 2 bag
    /// folder OUT: a log or another tool's file converted.
    #[arg(long, value_name = "OUT.mcap|BAG")]
    pub record: Option<PathBuf>,
    #[command(flatten)]
    pub profile: ProfileArgs,
    /// Write the replayed map's figures (top, 3d, scan) into DIR, as
    /// `DIR/<recording>-top.png`, `-3d.png` and `-scan.png`.
    #[arg(long, value_name = "DIR")]
    pub render: Option<PathBuf>,
    /// Write the final map's traversability as a ROS map_server map:
    /// PATH (YAML) and the image beside it, PATH with `.pgm` for `.yaml`.
    /// Black is a cell the robot must not enter, white one it may, grey
    /// unknown; cropped to the known cells.
    #[arg(long, value_name = "PATH")]
    pub export_grid: Option<PathBuf>,
    /// Write the final map's elevation layer (each known cell's mean
    /// height) as PATH (YAML) and a 16-bit PGM beside it: sample 0 unknown,
    /// 1..65535 linear between the YAML's `min_m` and `max_m`, as grid_map
    /// loads a layer from an image.
    #[arg(long, value_name = "PATH")]
    pub export_elevation: Option<PathBuf>,
    /// The side of the map's scrolling window, metres, for a recording
    /// mapped without its scenario (default: the recording's, else 16).
    #[arg(long, value_name = "M")]
    pub window_m: Option<f64>,
    #[command(flatten)]
    pub map_config: super::MapConfigArg,
    /// The longest range the mapper trusts, metres, for a recording mapped
    /// without its scenario (default: the recording's, else 8.183, the
    /// LMS 200's millimetre mode; a log of centimetre-mode scans reaches
    /// 81.83). Beams still end at the window's edge: with a range R, a
    /// window of 2R keeps every trusted return.
    #[arg(long, value_name = "M")]
    pub range_m: Option<f64>,
    /// How much of the map to keep, for a recording mapped without its
    /// scenario: `window` (the scrolling window around the vehicle, as a
    /// robot keeps it) or `whole` (every cell the drive visits, in tiles
    /// allocated as it reaches them; beams still reach only the window).
    #[arg(long, value_enum, default_value_t = MapExtent::Window)]
    pub extent: MapExtent,
    /// A ROS 2 bag's LaserScan topic, or a foreign MCAP's
    /// `foxglove.LaserScan` topic (default: its only one).
    #[arg(long, value_name = "TOPIC")]
    pub scan_topic: Option<String>,
    /// A ROS 2 bag's Odometry topic to pose the scans by (default: its only
    /// one; without one, /tf).
    #[arg(long, value_name = "TOPIC")]
    pub odom_topic: Option<String>,
    /// A ROS 2 bag's or a foreign MCAP's robot frame (default `base_link`).
    #[arg(long, value_name = "FRAME")]
    pub base_frame: Option<String>,
    /// A ROS 2 bag's laser frame (default: the scans' `frame_id`).
    #[arg(long, value_name = "FRAME")]
    pub laser_frame: Option<String>,
    /// A CARMEN log's laser: `front` (FLASER, ROBOTLASER1 or RAWLASER1,
    /// whichever comes first), `rear` (RLASER, ROBOTLASER2 or RAWLASER2),
    /// or `raw1` to `raw4` (RAWLASERn).
    #[arg(long, value_name = "LASER", default_value = "front", value_parser = parse_laser)]
    pub laser: carmen::LaserChoice,
}

/// `--laser`: front, rear or raw1..raw4.
fn parse_laser(text: &str) -> Result<carmen::LaserChoice, String> {
    match text {
        "front" => Ok(carmen::LaserChoice::Front),
        "rear" => Ok(carmen::LaserChoice::Rear),
        _ => text
            .strip_prefix("raw")
            .and_then(|n| n.parse::<u8>().ok())
            .filter(|n| (1..=4).contains(n))
            .map(carmen::LaserChoice::Raw)
            .ok_or_else(|| format!("`{text}` is not a laser: use front, rear or raw1..raw4")),
    }
}

/// How much of a replayed map is kept (`--extent`).
#[derive(Copy, Clone, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MapExtent {
    /// The scrolling window.
    Window,
    /// Every cell the drive visits.
    Whole,
}

/// Runs `cowcatcher replay`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (report, passed) = replay_by_content(&args)?;
    if let Some(path) = &args.json {
        super::run::write_json(&report, path)?;
    }
    Ok(if passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// Replays FILE as what it holds: a folder is a ROS 2 bag, a file that
/// starts as a CARMEN log is one; an MCAP file is this project's own
/// recording unless it lacks the project's channels, when it is a ROS 2
/// bag's or another tool's Foxglove MCAP (so that the project's own
/// recordings are read once). Returns the JSON report and whether it
/// passed (a log has nothing to fail).
fn replay_by_content(args: &Args) -> anyhow::Result<(Value, bool)> {
    if let Some(out) = &args.record {
        args.profile.check_target(out, &[&args.file])?;
    }
    if args.file.is_dir() {
        return Ok((super::replay_log::map_ros2(args)?, true));
    }
    if is_carmen_log(&args.file)? {
        return Ok((super::replay_log::map_carmen(args)?, true));
    }
    let replay = match Replay::open(&args.file) {
        Ok(replay) => replay,
        Err(_) if ros2bag::is_ros2_mcap(&args.file) => {
            return Ok((super::replay_log::map_ros2(args)?, true));
        }
        Err(_) if record::has_foxglove_scans(&args.file) => {
            return Ok((super::replay_log::map_foxglove(args)?, true));
        }
        Err(e) => return Err(e.into()),
    };
    let truncation = replay.truncation().cloned();
    if let Some(t) = &truncation {
        eprintln!(
            "warning: {} was {t}; replaying the {} scans before byte {}",
            args.file.display(),
            replay.counts().scans,
            t.at_byte
        );
    }
    if JudgedReplay::can_judge(&replay) {
        judge(replay, args, truncation.as_ref())
    } else {
        map_only(replay, args, truncation.as_ref())
    }
}

/// Judges a simulated run's recording again: prints the table and verdict
/// of `cowcatcher run` and says how they compare with the recorded ones;
/// returns the JSON report and whether it passed.
fn judge(
    replay: Replay,
    args: &Args,
    truncation: Option<&Truncation>,
) -> anyhow::Result<(Value, bool)> {
    if args.window_m.is_some() || args.range_m.is_some() || args.extent != MapExtent::Window {
        anyhow::bail!(
            "{} is judged again with its scenario's map: --window-m, --range-m and --extent are for recordings mapped without one",
            args.file.display()
        );
    }
    let judged = match &args.record {
        None => JudgedReplay::run_tuned(replay, args.map_config.load()?)?,
        Some(out) => {
            let constants = args.map_config.load()?;
            let (judged, recorded) = JudgedReplay::run_recorded(
                replay,
                constants,
                out,
                args.profile.options(),
                &program(),
            )?;
            say_recorded(out, recorded)?;
            judged
        }
    };
    say_how_it_compares(&judged);
    let text = Report {
        scenarios: vec![judged.outcome.report.clone()],
    };
    super::run::print_report(&text, args.quiet, json_to_stdout(args));
    if truncation.is_some() {
        eprintln!(
            "note: the replay ends {:.1} s into the run's {:.1} s path: \
             the verdicts judge only the part recorded",
            judged.replayed_to_s(),
            judged.path_duration_s
        );
    }
    if let Some(dir) = &args.render {
        let snapshot = Snapshot::of_run(&judged.scenario, &judged.outcome);
        write_figures(&snapshot, dir, &args.file)?;
    }
    export_maps(judged.outcome.mapper.grid(), args)?;
    let passed = judged.outcome.report.passed;
    Ok((judged_json(&judged, &args.file, truncation), passed))
}

/// Maps a recording without truth: prints what the map holds; returns the
/// JSON report (and that it passed: there is nothing to fail).
fn map_only(
    replay: Replay,
    args: &Args,
    truncation: Option<&Truncation>,
) -> anyhow::Result<(Value, bool)> {
    if replay.has_truth() {
        eprintln!(
            "note: {} holds ground truth but not the scenario and world it came from: mapping only",
            args.file.display()
        );
    }
    let info = replay.info().clone();
    let mount = mapping_mount(args, info.mount, || {
        anyhow::bail!(
            "the recording does not say how its scanner was mounted: pass --tilt-deg and --height-m"
        )
    })?;
    let path = replay.path().to_path_buf();
    let mapper = replay_mapper(info.map.clone().unwrap_or_default(), mount, args)?;
    let clock_unix_s = info
        .metadata
        .get(record::RUN_METADATA)
        .and_then(|run| run.get("opened_at_unix_s"))
        .and_then(|t| t.parse().ok());
    let mapped = map_replayed(args, replay, &path, mapper, clock_unix_s)?;
    export_maps(mapped.mapper.grid(), args)?;
    if let (Some(dir), Some(last_scan)) = (&args.render, &mapped.last_scan) {
        let label = recording_stem(&args.file);
        let snapshot = Snapshot::of_mapper(&label, &mapped.mapper, last_scan, None, None);
        write_figures(&snapshot, dir, &args.file)?;
    } else if args.render.is_some() {
        eprintln!("note: {} holds no scans: no figures", args.file.display());
    }
    let text = mapped_summary(&mapped, &args.file, &info, &mount);
    if json_to_stdout(args) {
        eprint!("{text}");
    } else {
        print!("{text}");
    }
    Ok((mapped_json(&mapped, &args.file, &info, truncation), true))
}

/// Maps `source` (read from `path`) into `mapper`; with --record, records
/// each scan with its map as a replay of `args.file`, its clock's zero at
/// `clock_unix_s` when that is a wall clock's.
pub fn map_replayed<S: ScanSource>(
    args: &Args,
    source: S,
    path: &Path,
    mapper: Mapper,
    clock_unix_s: Option<f64>,
) -> anyhow::Result<MappedReplay> {
    let Some(out) = &args.record else {
        return Ok(MappedReplay::map_source(source, path, mapper)?);
    };
    let (variant, units) = source.format();
    let mut info = RunInfo::new("replay", variant, units, *mapper.mount());
    info.map = Some(mapper.config().clone());
    info.program = program();
    info.clock_unix_s = clock_unix_s;
    info.extra
        .insert("replayed".into(), args.file.display().to_string());
    let mut recorder = Recorder::create(out, &info, args.profile.options())?;
    let mapped = MappedReplay::map_source_recorded(source, path, mapper, &mut recorder);
    let totals = recorder.finish::<()>(None);
    let mapped = mapped?;
    say_recorded(out, totals)?;
    Ok(mapped)
}

/// True when `file` starts as a CARMEN log does rather than as MCAP.
fn is_carmen_log(file: &Path) -> anyhow::Result<bool> {
    use std::io::Read as _;
    let mut head = Vec::with_capacity(64);
    std::fs::File::open(file)
        .and_then(|f| f.take(64).read_to_end(&mut head))
        .with_context(|| format!("reading {}", file.display()))?;
    Ok(carmen::looks_like_carmen(&head))
}

/// A mapper for a recording mapped without its scenario: `config` with
/// the window and extent the arguments ask for.
pub fn replay_mapper(
    mut config: map::MapConfig,
    mount: Mount,
    args: &Args,
) -> anyhow::Result<map::Mapper> {
    if let Some(window_m) = args.window_m {
        config.size_m = window_m;
    }
    if let Some(range_m) = args.range_m {
        config.sensor.range_limit_m = range_m;
    }
    if let Some(constants) = args.map_config.load()? {
        constants.apply(&mut config.sensor);
    }
    let mut mapper = map::Mapper::new(config, mount).context("the map's configuration")?;
    if args.extent == MapExtent::Whole {
        mapper.keep_whole_map();
    }
    Ok(mapper)
}

/// Writes what `--export-grid` and `--export-elevation` ask for.
pub fn export_maps(grid: &map::Grid, args: &Args) -> anyhow::Result<()> {
    if let Some(path) = &args.export_grid {
        let image = map::OccupancyImage::of_grid(grid);
        let image = image.with_context(|| {
            format!(
                "the map knows no cell: nothing to write to {}",
                path.display()
            )
        })?;
        write_image_and_yaml(path, &image.pgm(), |file| image.yaml(file))?;
        eprintln!(
            "wrote {} ({} × {} cells of {} m, map_server's traversability)",
            path.display(),
            image.width,
            image.height,
            image.resolution_m
        );
    }
    if let Some(path) = &args.export_elevation {
        let elevation = map::ElevationImage::of_grid(grid);
        let elevation = elevation.with_context(|| {
            format!(
                "the map knows no cell's height: nothing to write to {}",
                path.display()
            )
        })?;
        write_image_and_yaml(path, &elevation.pgm(), |file| elevation.yaml(file))?;
        eprintln!(
            "wrote {} (elevation from {:.3} m to {:.3} m)",
            path.display(),
            elevation.min_m,
            elevation.max_m
        );
    }
    Ok(())
}

/// Writes the YAML `yaml(image file name)` at `path` and the image `pgm`
/// beside it (`path` with `.pgm`).
fn write_image_and_yaml(
    path: &Path,
    pgm: &[u8],
    yaml: impl FnOnce(&str) -> String,
) -> anyhow::Result<()> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("pgm"))
    {
        anyhow::bail!(
            "{} names the image: give the YAML's path, and the image goes beside it",
            path.display()
        );
    }
    let image_path = path.with_extension("pgm");
    let image_file = image_path
        .file_name()
        .map_or_else(|| "map.pgm".into(), |n| n.to_string_lossy().into_owned());
    std::fs::write(&image_path, pgm)
        .with_context(|| format!("writing {}", image_path.display()))?;
    std::fs::write(path, yaml(&image_file)).with_context(|| format!("writing {}", path.display()))
}

/// True when the JSON report goes to standard output (the text then goes
/// to standard error).
pub fn json_to_stdout(args: &Args) -> bool {
    args.json.as_deref() == Some(Path::new("-"))
}

/// The recording's file name without its extension: the figures' stem.
pub fn recording_stem(file: &Path) -> String {
    file.file_stem().map_or_else(
        || "replay".to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

/// Writes the three figures of a replay's end into `dir` and says where.
pub fn write_figures(snapshot: &Snapshot, dir: &Path, file: &Path) -> anyhow::Result<()> {
    let mut renderer = Renderer::new()?;
    let written = snapshot
        .write_figures(
            &mut renderer,
            dir,
            &recording_stem(file),
            super::render::FigureWriter::SIZE,
            &Style::default(),
        )
        .with_context(|| format!("figures of {}", file.display()))?;
    for path in written {
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// The mount to map with: the file's own (`recorded`), else the one
/// given (`--tilt-deg`, `--height-m`), else what `unsaid` decides. A file
/// that says refuses a mount given as well.
pub fn mapping_mount(
    args: &Args,
    recorded: Option<Mount>,
    unsaid: impl FnOnce() -> anyhow::Result<Mount>,
) -> anyhow::Result<Mount> {
    match (recorded, args.tilt_deg.zip(args.height_m)) {
        (Some(mount), None) => Ok(mount),
        (Some(mount), Some(_)) => anyhow::bail!(
            "{} says how its laser is mounted ({:.3}° at {:.3} m): \
             --tilt-deg and --height-m are for files that do not",
            args.file.display(),
            mount.tilt_deg(),
            mount.height_m
        ),
        (None, Some((tilt, height))) => Mount::from_tilt_height_deg(tilt, height)
            .with_context(|| format!("--tilt-deg {tilt} --height-m {height}")),
        (None, None) => unsaid(),
    }
}

/// Says whether the replayed poses and verdicts are those the run
/// recorded, and what differs.
fn say_how_it_compares(judged: &JudgedReplay) {
    let disagreement = judged.pose_disagreement_m;
    if disagreement > 1e-9 {
        eprintln!(
            "warning: the recorded true poses differ from the scenario's path by up to {disagreement:.3e} m: \
             the path is not driven as it was when the run was recorded"
        );
    }
    match judged.diff_from_recorded() {
        Some(diff) if diff.is_empty() => eprintln!("the verdicts are those the run recorded"),
        Some(diff) => {
            for line in diff.to_string().lines() {
                eprintln!("differs from the recorded run: {line}");
            }
        }
        None => eprintln!("the recording holds no report of its own to compare with"),
    }
}

/// The JSON of `replay --json` for a judged replay.
fn judged_json(judged: &JudgedReplay, file: &Path, truncation: Option<&Truncation>) -> Value {
    json!({
        "scenarios": [judged.outcome.report],
        "recording": {
            "file": file.display().to_string(),
            "scans": judged.scans,
            "judged": true,
            "replayed_to_s": judged.replayed_to_s(),
            "path_duration_s": judged.path_duration_s,
            "matches_recorded_report": judged.diff_from_recorded().map(|d| d.is_empty()),
            "true_pose_disagreement_m": judged.pose_disagreement_m,
        },
        "truncated": truncation_json(truncation),
    })
}

fn truncation_json(truncation: Option<&Truncation>) -> Value {
    truncation.map_or(
        Value::Null,
        |t| json!({ "at_byte": t.at_byte, "file_len": t.file_len, "reason": t.reason }),
    )
}

/// What `replay` prints of a mapped recording.
pub fn mapped_summary(
    mapped: &MappedReplay,
    file: &Path,
    info: &RecordingInfo,
    mount: &Mount,
) -> String {
    let census = &mapped.census;
    let format = match (info.variant, info.units) {
        (Some(v), Some(u)) => format!(", {v} {u}"),
        _ => String::new(),
    };
    let extent = census.extent.map_or("nothing known".to_string(), |e| {
        format!(
            "x {:.2} .. {:.2} m, y {:.2} .. {:.2} m",
            e.min_x_m, e.max_x_m, e.min_y_m, e.max_y_m
        )
    });
    format!(
        "recording      {} (source {}{format}, mount {:.2}° at {:.2} m)\n\
         scans          {}\n\
         duration       {:.3} s\n\
         map extent     {extent} ({} known cells of {:.2} m)\n\
         obstacle cells {} ({} lethal)\n",
        file.display(),
        info.source.as_deref().unwrap_or("unknown"),
        mount.tilt_deg(),
        mount.height_m,
        mapped.scans,
        mapped.duration_s(),
        census.known,
        mapped.mapper.grid().resolution_m(),
        census.obstacle,
        census.lethal,
    )
}

/// The JSON of `replay --json` for a mapped recording.
pub fn mapped_json(
    mapped: &MappedReplay,
    file: &Path,
    info: &RecordingInfo,
    truncation: Option<&Truncation>,
) -> Value {
    let census = &mapped.census;
    let extent = census.extent.map(|e| {
        json!({ "min_x_m": e.min_x_m, "min_y_m": e.min_y_m, "max_x_m": e.max_x_m, "max_y_m": e.max_y_m })
    });
    json!({
        "recording": {
            "file": file.display().to_string(),
            "source": info.source,
            "variant": info.variant.map(|v| v.to_string()),
            "units": info.units.map(|u| u.to_string()),
            "judged": false,
        },
        "scans": mapped.scans,
        "duration_s": mapped.duration_s(),
        "map": {
            "resolution_m": mapped.mapper.grid().resolution_m(),
            "known_cells": census.known,
            "obstacle_cells": census.obstacle,
            "lethal_cells": census.lethal,
            "extent": extent,
        },
        "truncated": truncation_json(truncation),
    })
}
