//! `cowcatcher replay`: a recording run through the mapper again.
//!
//! A simulated run's recording (its scenario and world texts attached,
//! per-beam truth on `/truth`) is judged again over the world rebuilt from
//! the recording, with the vehicle's true motion rebuilt from the
//! scenario's path, and prints the table and verdict of `cowcatcher run`.
//! A device recording (no truth) is mapped and summed up: scans, duration,
//! the map's extent and its obstacle cells.

use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::rc::Rc;

use anyhow::Context as _;
use figures::Snapshot;
use map::{Class, Mapper};
use record::{RecordingInfo, Replay, TextFile, Truncation};
use render::{Renderer, Style};
use scan::{Mount, Pose2, Scan, ScanSource};
use scenario::{
    JudgedSource, NoObserver, Outcome, Report, RunError, RunOptions, Scenario, ScenarioReport,
};
use serde_json::{Value, json};
use sim::Drive;
use world::World;

/// Arguments of `cowcatcher replay`.
#[derive(clap::Args)]
pub struct Args {
    /// The recording: an MCAP file from `cowcatcher run --record` or
    /// `cowcatcher lms200 dump|record --record`.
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
    /// Write the replayed map's figures (top, 3d, scan) into DIR, as
    /// `DIR/<recording>-top.png`, `-3d.png` and `-scan.png`.
    #[arg(long, value_name = "DIR")]
    pub render: Option<PathBuf>,
}

/// Runs `cowcatcher replay`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let replay = Replay::open(&args.file)?;
    let truncation = replay.truncation().cloned();
    if let Some(t) = &truncation {
        eprintln!(
            "warning: {} was {t}; replaying the {} scans before byte {}",
            args.file.display(),
            replay.counts().scans,
            t.at_byte
        );
    }
    let info = replay.info().clone();
    let judged = match (&info.scenario, &info.world) {
        (Some(scenario), Some(world)) if replay.has_truth() => {
            Some((scenario.clone(), world.clone()))
        }
        _ => None,
    };
    let json_to_stdout = args.json.as_deref() == Some(Path::new("-"));
    let (report, passed) = match judged {
        Some((scenario, world)) => {
            let judged = replay_judged(replay, &info, &scenario, &world)?;
            let text = Report {
                scenarios: vec![judged.outcome.report.clone()],
            };
            super::run::print_report(&text, args.quiet, json_to_stdout);
            let passed = judged.outcome.report.passed;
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
            (judged.into_json(&args.file, truncation.as_ref()), passed)
        }
        None => {
            if replay.has_truth() {
                eprintln!(
                    "note: {} holds ground truth but not the scenario and world it came from: mapping only",
                    args.file.display()
                );
            }
            let mount = mapping_mount(&info, &args)?;
            let mapped = replay_mapped(replay, &info, mount)?;
            if let (Some(dir), Some(last_scan)) = (&args.render, &mapped.last_scan) {
                let label = recording_stem(&args.file);
                let snapshot = Snapshot::of_mapper(&label, &mapped.mapper, last_scan, None, None);
                write_figures(&snapshot, dir, &args.file)?;
            } else if args.render.is_some() {
                eprintln!("note: {} holds no scans: no figures", args.file.display());
            }
            let text = mapped.summary(&args.file, &info, &mount);
            if json_to_stdout {
                eprint!("{text}");
            } else {
                print!("{text}");
            }
            (
                mapped.into_json(&args.file, &info, truncation.as_ref()),
                true,
            )
        }
    };
    if let Some(path) = &args.json {
        super::run::write_json(&report, path)?;
    }
    Ok(if passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// The recording's file name without its extension: the figures' stem.
fn recording_stem(file: &Path) -> String {
    file.file_stem().map_or_else(
        || "replay".to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

/// Writes the three figures of a replay's end into `dir` and says where.
fn write_figures(snapshot: &Snapshot, dir: &Path, file: &Path) -> anyhow::Result<()> {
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

/// The mount to map with: the recording's, or the one given for a
/// recording that does not say.
fn mapping_mount(info: &RecordingInfo, args: &Args) -> anyhow::Result<Mount> {
    match (info.mount, args.tilt_deg.zip(args.height_m)) {
        (Some(mount), None) => Ok(mount),
        (Some(mount), Some(_)) => anyhow::bail!(
            "the recording says how its scanner was mounted ({:.3}° at {:.3} m): \
             --tilt-deg and --height-m are for recordings that do not",
            mount.tilt_deg(),
            mount.height_m
        ),
        (None, Some((tilt, height))) => Mount::from_tilt_height_deg(tilt, height)
            .with_context(|| format!("--tilt-deg {tilt} --height-m {height}")),
        (None, None) => anyhow::bail!(
            "the recording does not say how its scanner was mounted: pass --tilt-deg and --height-m"
        ),
    }
}

/// A recording of a simulated run as a judged source: its scans (with
/// their truth) over the world rebuilt from the recording, moved to each
/// scan's time as the simulator moved it, and the vehicle's true motion
/// rebuilt from the scenario's path.
struct ReplaySource {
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

/// A judged replay's result.
struct Judged {
    /// The scenario as replayed (the recording's mount and format).
    scenario: Scenario,
    /// The replayed run's end: its map, last scan and world.
    outcome: Outcome,
    /// How long the scenario's path takes to drive, seconds.
    path_duration_s: f64,
    scans: u64,
    pose_disagreement_m: f64,
    /// Whether the verdicts equal those of the report the run recorded
    /// (`None` when it recorded none: cut short before the end).
    matches_recording: Option<bool>,
}

fn replay_judged(
    replay: Replay,
    info: &RecordingInfo,
    scenario_file: &TextFile,
    world_file: &TextFile,
) -> anyhow::Result<Judged> {
    let scans = replay.counts().scans;
    let scenario_path = Path::new(&scenario_file.path);
    let mut scenario = Scenario::parse(&scenario_file.text, scenario_path).with_context(|| {
        format!(
            "the recording's scenario ({}) does not parse",
            scenario_file.path
        )
    })?;
    // The scans were taken as the recording says, whatever the file says now.
    scenario.mount = info.mount.unwrap_or(scenario.mount);
    scenario.variant = info.variant.unwrap_or(scenario.variant);
    scenario.units = info.units.unwrap_or(scenario.units);
    let world = World::parse(&world_file.text, Path::new(&world_file.path))
        .with_context(|| format!("the recording's world ({}) does not parse", world_file.path))?;
    let drive = scenario::drive(&scenario)?;
    let path_duration_s = drive.duration_s();
    let pose_disagreement_m = Rc::new(Cell::new(0.0));
    let source = ReplaySource {
        replay,
        world,
        drive,
        pose_disagreement_m: Rc::clone(&pose_disagreement_m),
    };
    let outcome = scenario::run_with(&scenario, source, RunOptions::default(), &mut NoObserver)
        .with_context(|| format!("replaying scenario {}", scenario.file.display()))?;
    let disagreement = pose_disagreement_m.get();
    if disagreement > 1e-9 {
        eprintln!(
            "warning: the recorded true poses differ from the scenario's path by up to {disagreement:.3e} m: \
             the path is not driven as it was when the run was recorded"
        );
    }
    let matches_recording = info
        .report_json
        .as_deref()
        .and_then(|text| serde_json::from_str::<Value>(text).ok())
        .map(|recorded| compare_verdicts(&recorded, &outcome.report));
    match matches_recording {
        Some(true) => eprintln!("the verdicts are those the run recorded"),
        Some(false) => {}
        None => eprintln!("the recording holds no report of its own to compare with"),
    }
    Ok(Judged {
        scenario,
        outcome,
        path_duration_s,
        scans,
        pose_disagreement_m: disagreement,
        matches_recording,
    })
}

/// Compares each obstacle's verdict (status, first detection, warning
/// distance) and the overall pass with the recorded report; says what differs.
fn compare_verdicts(recorded: &Value, replayed: &ScenarioReport) -> bool {
    let replayed = serde_json::to_value(replayed).unwrap_or(Value::Null);
    let mut same = recorded["passed"] == replayed["passed"];
    if !same {
        eprintln!(
            "differs from the recorded run: passed {} then, {} now",
            recorded["passed"], replayed["passed"]
        );
    }
    let obstacles = |v: &Value| v["obstacles"].as_array().cloned().unwrap_or_default();
    let (then, now) = (obstacles(recorded), obstacles(&replayed));
    let mut ids: Vec<&Value> = Vec::new();
    for o in then.iter().chain(now.iter()) {
        if !ids.contains(&&o["id"]) {
            ids.push(&o["id"]);
        }
    }
    for id in ids {
        let find = |list: &[Value]| list.iter().find(|x| &x["id"] == id).cloned();
        let (a, b) = (find(&then), find(&now));
        for key in ["status", "first_detected_s", "warning_distance_m"] {
            let field = |x: &Option<Value>| x.as_ref().map_or(Value::Null, |x| x[key].clone());
            if field(&a) != field(&b) {
                same = false;
                eprintln!(
                    "differs from the recorded run: {id} {key} {} then, {} now",
                    field(&a),
                    field(&b)
                );
            }
        }
    }
    same
}

impl Judged {
    /// Where the replay ended: the end of its last scan, seconds into the run.
    fn replayed_to_s(&self) -> f64 {
        self.outcome.last_scan.motion.end.t_s
    }

    fn into_json(self, file: &Path, truncation: Option<&Truncation>) -> Value {
        json!({
            "scenarios": [self.outcome.report],
            "recording": {
                "file": file.display().to_string(),
                "scans": self.scans,
                "judged": true,
                "replayed_to_s": self.replayed_to_s(),
                "path_duration_s": self.path_duration_s,
                "matches_recorded_report": self.matches_recording,
                "true_pose_disagreement_m": self.pose_disagreement_m,
            },
            "truncated": truncation_json(truncation),
        })
    }
}

fn truncation_json(truncation: Option<&Truncation>) -> Value {
    truncation.map_or(
        Value::Null,
        |t| json!({ "at_byte": t.at_byte, "file_len": t.file_len, "reason": t.reason }),
    )
}

/// What mapping a recording without truth gave.
struct Mapped {
    mapper: Mapper,
    /// The last scan mapped (none in a recording without scans).
    last_scan: Option<Scan>,
    /// What the final map holds.
    census: MapCensus,
    scans: u64,
    first_s: f64,
    last_s: f64,
}

fn replay_mapped(mut replay: Replay, info: &RecordingInfo, mount: Mount) -> anyhow::Result<Mapped> {
    let config = info.map.clone().unwrap_or_default();
    let mut mapper = Mapper::new(config, mount).context("the recording's map configuration")?;
    let (variant, units) = replay.format();
    let mut scan = Scan::with_variant(variant, units);
    let (mut scans, mut first_s, mut last_s) = (0u64, f64::NAN, f64::NAN);
    while replay
        .next_scan(&mut scan)
        .with_context(|| format!("reading scan {} of {}", scans + 1, replay.path().display()))?
    {
        mapper.integrate(&scan);
        if scans == 0 {
            first_s = scan.t_s;
        }
        last_s = scan.motion.end.t_s.max(scan.t_s);
        scans += 1;
    }
    Ok(Mapped {
        census: MapCensus::of(&mapper),
        mapper,
        last_scan: (scans > 0).then_some(scan),
        scans,
        first_s,
        last_s,
    })
}

/// The map's known cells: how many, their extent, and what they hold.
struct MapCensus {
    known: u64,
    obstacle: u64,
    lethal: u64,
    /// min x, min y, max x, max y of the known cells' outer edges, metres.
    extent_m: Option<[f64; 4]>,
}

impl MapCensus {
    fn of(mapper: &Mapper) -> MapCensus {
        let grid = mapper.grid();
        let half = grid.resolution_m() / 2.0;
        let mut census = MapCensus {
            known: 0,
            obstacle: 0,
            lethal: 0,
            extent_m: None,
        };
        for (index, cell) in grid.cells().filter(|(_, c)| c.is_known()) {
            census.known += 1;
            census.obstacle += u64::from(cell.class == Class::Obstacle);
            census.lethal += u64::from(cell.is_lethal());
            let (x, y) = grid.cell_center(index);
            let e = census
                .extent_m
                .get_or_insert([x - half, y - half, x + half, y + half]);
            *e = [
                e[0].min(x - half),
                e[1].min(y - half),
                e[2].max(x + half),
                e[3].max(y + half),
            ];
        }
        census
    }
}

impl Mapped {
    fn duration_s(&self) -> f64 {
        if self.scans == 0 {
            0.0
        } else {
            self.last_s - self.first_s
        }
    }

    fn summary(&self, file: &Path, info: &RecordingInfo, mount: &Mount) -> String {
        let census = &self.census;
        let format = match (info.variant, info.units) {
            (Some(v), Some(u)) => format!(", {v} {u}"),
            _ => String::new(),
        };
        let extent = census.extent_m.map_or("nothing known".to_string(), |e| {
            format!(
                "x {:.2} .. {:.2} m, y {:.2} .. {:.2} m",
                e[0], e[2], e[1], e[3]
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
            self.scans,
            self.duration_s(),
            census.known,
            self.mapper.grid().resolution_m(),
            census.obstacle,
            census.lethal,
        )
    }

    fn into_json(
        self,
        file: &Path,
        info: &RecordingInfo,
        truncation: Option<&Truncation>,
    ) -> Value {
        let census = &self.census;
        let extent = census
            .extent_m
            .map(|e| json!({ "min_x_m": e[0], "min_y_m": e[1], "max_x_m": e[2], "max_y_m": e[3] }));
        json!({
            "recording": {
                "file": file.display().to_string(),
                "source": info.source,
                "variant": info.variant.map(|v| v.to_string()),
                "units": info.units.map(|u| u.to_string()),
                "judged": false,
            },
            "scans": self.scans,
            "duration_s": self.duration_s(),
            "map": {
                "resolution_m": self.mapper.grid().resolution_m(),
                "known_cells": census.known,
                "obstacle_cells": census.obstacle,
                "lethal_cells": census.lethal,
                "extent": extent,
            },
            "truncated": truncation_json(truncation),
        })
    }
}
