//! Scenario suites: a world, a scanner on a mount, a robot driving a path,
//! and what the map must show; the runner that simulates them and the judge
//! that compares the map with the world's ground truth.
//!
//! A scenario file (TOML) names its world (relative to the scenario file),
//! the scanner (`[scanner] variant = "180/0.5"`, `units = "mm"`), the mount
//! (`[mount] tilt_deg`, `height_m`, `forward_m`, `lateral_m`, `roll_deg`,
//! `yaw_deg`), the robot (`[robot] length_m`, `width_m`,
//! `footprint_offset_m`, `height_m`, `step_height_m`, `reaction_time_s`,
//! `braking_mps2`, `accel_mps2`, `max_slope_deg`, `wheel_diameter_m`), the path
//! (`[path] waypoints`, `speed_mps`, `turn_rate_deg_s`, `start_yaw_deg`,
//! `duration_s`, `linger_s`), the `seed`, the noise switches (`[noise]
//! range`, `glass`, `remission`, `[noise.odometry]`, `[noise.sun]`), the
//! errors of the real mount, body and beam (`[errors]`, [`ErrorSpec`]:
//! `ideal`, the mount's `tilt_deg`, `roll_deg`, `yaw_deg`, `height_m`,
//! `forward_m` offsets — a number, `{ max = .. }` or `{ sigma = .. }` —,
//! `pitch_deg_per_mps2`, `roll_deg_per_mps2`, `imu`, `imu_sigma_deg`,
//! `imu_correlation_s`,
//! `divergence_mrad`), the map
//! (`[map] resolution_m`, `size_m`), the judge (`[judge] detect_fraction`,
//! `evaluate_period_s`), the controller (`[controller] kind` — `open`,
//! `stop`, `avoid` —, `margin_m`, `clearance_m`, `period_s`, `give_up_s`,
//! `goal_tolerance_m`, `time_limit_s`; see [`steering`]), the people
//! (`[people] react`, `yield_distance_m`; see [`yielding`]), an a priori
//! map (`[prior] map`, `weight`, `localise`, `change_margin_m`,
//! `change_min_cells`; see [`prior`]) and the
//! expectations (`[expect] others`,
//! `others_min_warning_m`, `max_false_positive_fraction`,
//! `max_false_positive_cells`, `max_ghost_cells_in_path`, `outcome`,
//! `no_collision`, and `[[expect.obstacle]] id`, `status`,
//! `min_warning_m`). See `scenarios/README.md` for a worked file.
//!
//! With a closed-loop controller the map drives the robot ([`closed_loop`]);
//! in any loop the robot's body is tested against the world after every
//! scan ([`contact`]), and the report says how the run ended
//! ([`outcome`]).
//!
//! The judge's rules are in [`judge`]; in short an obstacle is `detected`
//! once enough of the part of its hazard footprint that beams swept is
//! lethal in the map, `missed` when beams returned from it but it never
//! was, and `unobservable` when no beam ever returned from it.
//!
//! Beside the map the runner keeps its type layer
//! ([`map::types::TypeLayer`]: wall, table, wall overhang, pole, low
//! obstacle, moving, drop-off, glass, floor), updated at each of the
//! judge's evaluations; [`classes`] gives each world cell's true type
//! from the obstacle standing in it and the report's `classes` block, the
//! layer's precision and recall per type over the cells observed.
//!
//! ```no_run
//! use scenario::{NoObserver, RunOptions, Scenario, run};
//!
//! let scenario = Scenario::load("scenarios/nist_hallway.toml".as_ref())?;
//! let outcome = run(&scenario, RunOptions::default(), &mut NoObserver)?;
//! print!("{}", outcome.report.table());
//! assert!(outcome.report.passed);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod along_path;
pub mod cells;
pub mod classes;
pub mod closed_loop;
pub mod contact;
pub mod elevation;
mod errors;
mod expect;
pub mod front_face;
pub mod judge;
pub mod map_constants;
pub mod outcome;
pub mod path_track;
pub mod prior;
mod report;
mod runner;
mod spec;
pub mod steering;
mod stream;
pub mod terrain;
pub mod yielding;

pub use elevation::{ElevationErrors, ErrorSummary, elevation_errors, elevation_rmse};
pub use errors::{
    DEFAULT_IMU_CORRELATION_S, DEFAULT_IMU_SIGMA_DEG, ErrorSpec, MountErrors, MountOffsets, Offset,
};
pub use expect::status_meets;
pub use judge::{Judge, JudgeConfig, ObstacleVerdict, Status};
pub use outcome::{Collision, OutcomeKind, Stop};
pub use report::{
    ErrorsReport, MountReport, ObstacleDiff, ObstacleReport, Report, ReportDiff, ScenarioReport,
    VerdictField,
};
pub use runner::{
    DRIVEN_STEP_M, JudgedSource, NoObserver, Observer, Outcome, RunError, RunOptions, RunState,
    drive, ground, laser_config, limits, load_world, map_config, run, run_end_s, run_with,
    sim_source,
};
pub use spec::{
    ControllerKind, ControllerSpec, DEFAULT_MAX_SLOPE_DEG, DEFAULT_WHEEL_DIAMETER_M, Expectation,
    Expectations, Expected, JudgeSpec, MapSpec, NoiseSpec, ObstacleExpectation, PathSpec,
    PeopleSpec, PriorSpec, RobotSpec, Scenario, ScenarioError, SunSpec,
};
pub use stream::ScenarioStream;
