//! Mount sweeps: where to put the scanner. Every tilt × height (× speed)
//! of a grid is run over every scenario, in parallel, each run judged as
//! `cowcatcher run` judges it, and the results written as a CSV, heatmaps
//! and a Markdown summary. A large grid splits into shards (`K/N`) that run
//! anywhere and merge into exactly what the whole sweep writes.
//! [`calibrate`] runs scenarios the same way over the map's fusion
//! constants instead of the mount, and fits them.
//!
//! ```
//! use scan::{Mount, Units, Variant};
//! use sweep::{Axis, Shard, blind_zone_m, lookahead_m};
//!
//! // Inclusive ends, robust to float steps.
//! let tilts: Axis = "0:20:10".parse()?;
//! assert_eq!(tilts.values(), [0.0, 10.0, 20.0]);
//! let heights: Axis = "0.5:1.1:0.3".parse()?;
//! assert_eq!(heights.values(), [0.5, 0.8, 1.1]);
//!
//! // Point i of the grid belongs to shard i mod N + 1.
//! let shard: Shard = "2/3".parse()?;
//! assert!(shard.holds(1) && shard.holds(4) && !shard.holds(2));
//!
//! // The seed paper's mount: the centre beam meets the floor 1.1 / tan 12° ahead.
//! let mount = Mount::from_tilt_height_deg(12.0, 1.1)?;
//! let ahead = lookahead_m(&mount, Units::Mm.max_range_m()).unwrap();
//! assert!((ahead - 5.175).abs() < 1e-3);
//! // A level scanner never meets the floor: no lookahead, no blind zone.
//! let level = Mount::from_tilt_height_deg(0.0, 0.25)?;
//! assert_eq!(lookahead_m(&level, Units::Mm.max_range_m()), None);
//! # let robot = scenario::RobotSpec { length_m: 0.6, width_m: 0.5, footprint_offset_m: 0.0,
//! #     height_m: 1.6, step_height_m: 0.03, reaction_time_s: 0.5, braking_mps2: 0.5,
//! #     accel_mps2: 0.5, ..Default::default() };
//! assert_eq!(blind_zone_m(&level, Variant::FOV180_RES05, 8.183, &robot), None);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! A whole sweep, as `cowcatcher sweep` runs it:
//!
//! ```no_run
//! use scenario::Scenario;
//! use sweep::{NoProgress, Plan, Shard};
//!
//! let scenarios = vec![Scenario::load("scenarios/nist_hallway.toml".as_ref())?];
//! let plan = Plan::new(scenarios, "0:20:10".parse()?, "0.5:1.1:0.6".parse()?, None)?;
//! let rows = sweep::run_shard(&plan, Shard::WHOLE, None, &NoProgress)?;
//! sweep::write("out".as_ref(), Shard::WHOLE, &plan.grid(), &rows)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # The grid
//! Scenarios are sorted by name; the canonical order of points is scenario,
//! tilt, height, speed (each ascending). Without speeds every scenario runs
//! at its own `[path] speed_mps`. Each run is the scenario with only its
//! mount's tilt and height and its path's speed replaced (forward offset,
//! roll, yaw, robot, seed, noise all as in the file); a run is
//! deterministic (the scenario's seed keys every random draw), so the rows
//! do not depend on the number of threads or on sharding. Shard `K/N` runs
//! the points whose index `i` has `i mod N = K − 1`.
//!
//! # `sweep.csv`
//! One header line, then one row per scenario × tilt × height × speed in
//! the canonical order; lengths, angles and speeds with three decimals,
//! an empty field for a value that does not exist, `true`/`false`, lists of
//! obstacle ids joined by `;`. Fields holding a comma, a quote or
//! surrounding space are quoted (RFC 4180).
//!
//! | column | meaning |
//! |---|---|
//! | `scenario` | the scenario's name |
//! | `tilt_deg`, `height_m` | the mount: downward tilt, height of the scan centre |
//! | `obstacles` | obstacles the judge follows (those with a hazard footprint for the robot) |
//! | `detected`, `missed`, `unobservable` | their statuses at the end of the run (see the `scenario` crate's judge) |
//! | `min_warning_distance_m` | the least warning distance (robot footprint to obstacle when first detected) over the *targets* that were detected; empty when none was. Targets not detected gave no warning and are listed in `undetected_targets` |
//! | `false_positive_cells` | distinct cells ever lethal away from every hazard footprint |
//! | `blind_zone_m` | floor ahead of the robot's front edge that the scan plane does not reach ([`blind_zone_m`]); empty when no beam meets the floor within range |
//! | `lookahead_m` | floor distance from the sensor to the centre beam's floor hit, `H / tan θ` ([`lookahead_m`]); empty when it meets no floor within range (a level mount) |
//! | `speed_mps` | the robot's speed |
//! | `stopping_distance_m` | reaction plus braking at that speed ([`scenario::RobotSpec::stopping_distance_m`]) |
//! | `targets`, `targets_detected` | the scenario's targets (see [`Row`]) and how many were detected |
//! | `in_time` | every target detected at least its required warning away: the stopping distance, or the scenario's `min_warning_m` when larger |
//! | `passed` | the scenario's own expectations held at this mount and speed |
//! | `observed_cells`, `ghost_cells` | cells the map ever knew; lethal cells where a moving obstacle had been |
//! | `nearest_target` | the detected target that sets `min_warning_distance_m` |
//! | `undetected_targets` | targets missed or unobservable |
//! | `late_targets` | targets detected with less than their required warning |
//! | `trials` | runs of this point, each with its own draws of the errors (see *Trials*); the columns above are the first trial's |
//! | `p_all_detected` | the share of trials that detected every target in time (four decimals) |
//! | `min_warning_p05_m` | the 5th percentile (nearest rank) over trials of each trial's least warning over the targets, a trial that left a target undetected counting 0; empty without targets |
//! | `false_positive_fraction_p95` | the 95th percentile (nearest rank) over trials of the false-positive share of observed cells (four decimals) |
//! | `phantom_drop_off_cells` | the most false-positive cells any trial's map held as drop-offs (floor taken for missing) |
//! | `failing_targets` | each target some trial did not detect in time, `id:trials`, joined by `;` |
//! | `outcome` | how the (first trial's) run ended: `reached_goal`, `stopped`, `collided`, `stuck` (the scenario's `[controller]`; the open loop reaches its goal unless it collides); empty when cut short |
//! | `collisions` | how many times the robot's body met an obstacle, a person or a drop-off, over all trials: a mount with any is never recommended in the summary |
//! | `stopped_clearance_m` | when a closed-loop run ended standing before a lethal cell, the clearance from the robot's footprint to what it stood before; empty otherwise |
//!
//! # Trials
//! `--trials N` runs every point N times; trial k draws the scenario's
//! `[errors]` (the true mount's offsets, fixed, within bounds or with a σ)
//! with key k, and from trial 1 on a device seed of its own (its
//! systematic error and noise: each trial is another unit of the same
//! model), so trial 0 is the plain `cowcatcher run` of the point. A point's
//! row is the same however the sweep is sharded or how many jobs run it.
//! `--tolerance tilt_deg=0.5,height_m=0.01` replaces the scenarios'
//! mount offsets by draws uniform within those bounds (keys `tilt_deg`,
//! `roll_deg`, `yaw_deg` in degrees, `height_m`, `forward_m` in metres);
//! `--ideal` runs without errors. With more than one trial the summary
//! ranks the mounts by `p_all_detected`, then `min_warning_p05_m`, then
//! `false_positive_fraction_p95`, and says for each which targets failed
//! in how many trials. The manifest records the trials, the tolerance and
//! `--ideal`: shards that differ in them do not merge.
//!
//! # Figures and summary
//! Per scenario and speed, two heatmaps over tilt (columns) × height (rows):
//! `heatmap-detected_fraction-SCENARIO-SPEEDmps.png` (the share of
//! obstacles detected, each cell reading `detected/obstacles`) and
//! `heatmap-min_warning-SCENARIO-SPEEDmps.png` (`min_warning_distance_m`,
//! the stopping distance marked on the colour bar; a cell where a target
//! was not detected is hatched and reads `detected/targets` after its
//! warning, one where a target came too late reads `late`). `summary.md`
//! names, per scenario and speed, the mounts that detect every target
//! (or, when none does, the most targets) with the most warning, the
//! target that sets their warning, and which targets the other mounts
//! fail to detect or detect too late.
//!
//! # Shards and merging
//! Every output folder holds `shard.json`: its `K/N`, the whole grid
//! (scenario names, a fingerprint of each scenario and world file, the
//! axes, the program version) and its row count. [`merge`] refuses folders
//! of different grids, different N, a shard given twice or missing, and a
//! CSV that lacks a row of its slice or holds one of another's, saying
//! which. The figures and the summary are made from the CSV text alone, so
//! merged shards write the same bytes as the whole sweep.
//!
//! On a cluster, [`Shard::from_environment`] reads the shard from a Slurm
//! job array, a Kubernetes indexed Job or `SHARD_INDEX`/`SHARD_COUNT`
//! (`cowcatcher sweep --shard auto`; `docs/cluster.md` has a Slurm array
//! script and a Kubernetes manifest, each with its merge step).
//!
//! # Limitations
//! - The analytic columns follow the beams' centre lines over a flat floor
//!   with the robot standing; the beam's divergence, the robot's pitch when
//!   braking and the floor's material are left out (the simulated runs
//!   have all three).
//! - Heatmaps show the first trial; the trials' spread is in the CSV and
//!   the summary.
//! - A scenario that expects nothing of named obstacles makes every
//!   obstacle (walls included) a target; name the obstacles that matter.
//! - Runs are whole scenarios: a sweep costs as many scenario runs as
//!   points. There is no early stop for a mount that already failed.
//! - Heatmaps are drawn only over tilt × height; speeds get one figure each.

mod analytic;
mod axis;
pub mod calibrate;
mod csv;
mod figures;
mod output;
mod plan;
mod row;
mod run;
mod shard;
mod summary;
mod tolerance;

use std::path::PathBuf;

pub use analytic::{blind_zone_m, floor_hit, lookahead_m};
pub use axis::{Axis, AxisError, DECIMALS, MAX_VALUES, format_value, short_value};
pub use csv::{CsvError, header as csv_header, read as read_csv, write as write_csv};
pub use figures::{Figure, Metric, draw, figures, file_name as figure_file_name};
pub use output::{
    CSV_FILE, MANIFEST_FILE, MANIFEST_FORMAT, Manifest, SUMMARY_FILE, Written, merge,
    read_manifest, write,
};
pub use plan::{GridSpec, MAX_TRIALS, Plan, Point, ScenarioEntry, TrialErrors, file_name_part};
pub use row::{COLUMNS, FieldError, Geometry, Row, required_warning_m, target_ids};
pub use run::{NoProgress, Progress, UNITS_PER_POINT, run_point, run_shard, run_trial};
pub use shard::{AutoShardError, Shard, ShardError, ShardSource};
pub use summary::{BEST_LISTED, summary};
pub use tolerance::{Tolerance, ToleranceError};

/// The version written into manifests: shards of different versions do not merge.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Why a sweep or a merge failed.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The grid cannot be run (a bad tilt, height or speed, clashing names).
    #[error("{0}")]
    Plan(String),
    /// A scenario or its world could not be loaded.
    #[error(transparent)]
    Scenario(Box<scenario::ScenarioError>),
    /// One run failed.
    #[error("scenario `{scenario}` at {tilt_deg}° tilt, {height_m} m, {speed_mps} m/s")]
    Run {
        /// The scenario.
        scenario: String,
        /// The tilt, degrees.
        tilt_deg: f64,
        /// The height, metres.
        height_m: f64,
        /// The speed, m/s.
        speed_mps: f64,
        /// Why.
        #[source]
        source: Box<scenario::RunError>,
    },
    /// The worker threads could not start.
    #[error("cannot start the worker threads: {0}")]
    Threads(String),
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A CSV does not hold sweep rows.
    #[error("{}:{line}: {reason}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// The 1-based line.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A manifest is unreadable.
    #[error("{}: {reason}", path.display())]
    Manifest {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Shards that do not make up one sweep.
    #[error("{0}")]
    Merge(String),
    /// A figure could not be drawn or saved.
    #[error("{}: {source}", path.display())]
    Render {
        /// The figure's file.
        path: PathBuf,
        /// Why.
        #[source]
        source: raster::RasterError,
    },
}
