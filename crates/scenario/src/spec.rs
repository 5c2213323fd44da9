//! Scenario files: what to simulate and what the run must show.

use std::path::{Path, PathBuf};

use scan::{Mount, Units, Variant};
use sim::OdometryModel;
use tomlread::{Check, Document, Errors, Table};

use crate::errors::{ErrorSpec, read_errors};
use crate::judge::JudgeConfig;

/// What an expectation says of one obstacle's status.
///
/// Serialised as its [`Expected::name`].
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Expected {
    /// It must be detected (in time, when a warning distance is given).
    Detected,
    /// A beam reaches it but the map must not mark it: the mount is expected to miss it.
    Missed,
    /// No beam may reach it.
    Unobservable,
    /// It must not be detected (missed or unobservable).
    NotDetected,
    /// Anything goes; the obstacle is only reported.
    Any,
}

impl Expected {
    /// The words used in scenario files.
    pub const NAMES: [&'static str; 5] =
        ["detected", "missed", "unobservable", "not_detected", "any"];

    fn from_name(name: &str) -> Expected {
        match name {
            "detected" => Expected::Detected,
            "missed" => Expected::Missed,
            "unobservable" => Expected::Unobservable,
            "not_detected" => Expected::NotDetected,
            _ => Expected::Any,
        }
    }

    /// The word used in scenario files and reports.
    pub fn name(self) -> &'static str {
        match self {
            Expected::Detected => "detected",
            Expected::Missed => "missed",
            Expected::Unobservable => "unobservable",
            Expected::NotDetected => "not_detected",
            Expected::Any => "any",
        }
    }
}

/// The expectation on one obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleExpectation {
    /// The obstacle's id in the world.
    pub id: String,
    /// Its expected status.
    pub status: Expected,
    /// The least distance between robot and obstacle at first detection.
    pub min_warning_m: Option<f64>,
    /// Where the id was written (line, column), for messages.
    pub at: (usize, usize),
}

/// What is expected of one obstacle: its own `[[expect.obstacle]]`, or
/// the scenario's `others` ([`Expectations::for_obstacle`]).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Expectation {
    /// Its expected status.
    pub status: Expected,
    /// The least warning distance asked of its detection: its own
    /// `min_warning_m`, or `others_min_warning_m`.
    pub min_warning_m: Option<f64>,
}

impl Expectation {
    /// The least warning distance a detection needs: the one asked for
    /// ([`Expectation::min_warning_m`]) or `stopping_m`, the robot's
    /// stopping distance when it must stop in time, whichever is larger;
    /// `None` when neither is asked for.
    pub fn required_warning_m(&self, stopping_m: Option<f64>) -> Option<f64> {
        match (self.min_warning_m, stopping_m) {
            (Some(asked), Some(stopping)) => Some(asked.max(stopping)),
            (asked, stopping) => asked.or(stopping),
        }
    }
}

/// What the run must show.
#[derive(Clone, Debug, PartialEq)]
pub struct Expectations {
    /// Per-obstacle expectations.
    pub obstacles: Vec<ObstacleExpectation>,
    /// The status every obstacle not listed must have.
    pub others: Expected,
    /// The minimum warning distance for `others` that must be detected.
    pub others_min_warning_m: Option<f64>,
    /// The most false-positive cells tolerated, as a share of observed cells.
    pub max_false_positive_fraction: f64,
    /// The most false-positive cells tolerated, as a count (if given).
    pub max_false_positive_cells: Option<u64>,
    /// The most ghost cells tolerated in the robot's path ahead of it, if
    /// given; without it they count with the false positives.
    pub max_ghost_cells_in_path: Option<u64>,
    /// Every obstacle expected detected must be detected at least the
    /// robot's stopping distance away (reaction plus braking at its speed).
    pub stop_in_time: bool,
    /// How the run must end (`outcome`), if asked.
    pub outcome: Option<crate::outcome::OutcomeKind>,
    /// The robot's body must touch nothing (`no_collision`).
    pub no_collision: bool,
    /// The localised pose must stay this close to the truth, metres
    /// (`max_pose_error_m`; needs a `[prior]` to localise against).
    pub max_pose_error_m: Option<f64>,
}

impl Expectations {
    /// What is expected of obstacle `id`: its own expectation when the
    /// file lists it, else `others` and `others_min_warning_m`.
    pub fn for_obstacle(&self, id: &str) -> Expectation {
        match self.obstacles.iter().find(|e| e.id == id) {
            Some(listed) => Expectation {
                status: listed.status,
                min_warning_m: listed.min_warning_m,
            },
            None => Expectation {
                status: self.others,
                min_warning_m: self.others_min_warning_m,
            },
        }
    }
}

/// The robot that carries the scanner.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RobotSpec {
    /// Footprint length (along x), metres.
    pub length_m: f64,
    /// Footprint width, metres.
    pub width_m: f64,
    /// How far the footprint's centre lies ahead of the vehicle's reference point.
    pub footprint_offset_m: f64,
    /// The robot's height: anything below it (and above the step height) is in its way.
    pub height_m: f64,
    /// The highest step it drives over.
    pub step_height_m: f64,
    /// How long it takes to start braking once an obstacle is in the map.
    pub reaction_time_s: f64,
    /// Its braking deceleration.
    pub braking_mps2: f64,
    /// How fast it speeds up from standing (and brakes to standing at the
    /// path's corners and end), m/s².
    pub accel_mps2: f64,
    /// The steepest floor it drives on, degrees: a ramp within it is floor,
    /// a steeper one a hazard.
    pub max_slope_deg: f64,
    /// Its wheels' diameter, metres: a gap in the floor it can roll across
    /// is no hazard ([`RobotSpec::crossable_gap_m`]).
    pub wheel_diameter_m: f64,
}

impl Default for RobotSpec {
    /// The bundled robot: 0.6 × 0.5 × 1.2 m, a 3 cm step, 0.5 s to react,
    /// braking and speeding up at 0.5 m/s², [`DEFAULT_MAX_SLOPE_DEG`],
    /// [`DEFAULT_WHEEL_DIAMETER_M`].
    fn default() -> RobotSpec {
        RobotSpec {
            length_m: 0.6,
            width_m: 0.5,
            footprint_offset_m: 0.0,
            height_m: 1.2,
            step_height_m: 0.03,
            reaction_time_s: 0.5,
            braking_mps2: 0.5,
            accel_mps2: 0.5,
            max_slope_deg: DEFAULT_MAX_SLOPE_DEG,
            wheel_diameter_m: DEFAULT_WHEEL_DIAMETER_M,
        }
    }
}

/// The default steepest floor, degrees: above the 1:12 (4.8°) steepest
/// ramp accessibility codes allow (ADA Standards 2010, §405.2), so that the
/// robot can use a building's ramps. Set it from your robot's data sheet.
pub const DEFAULT_MAX_SLOPE_DEG: f64 = 6.0;

/// The default wheel diameter, metres: about a Pioneer 3-DX's drive wheel
/// (195 mm).
pub const DEFAULT_WHEEL_DIAMETER_M: f64 = 0.2;

impl RobotSpec {
    /// How far the robot travels from the moment an obstacle is mapped until
    /// it stands, at `speed_mps`: reaction plus braking, `v·t + v²/(2a)`.
    pub fn stopping_distance_m(&self, speed_mps: f64) -> f64 {
        speed_mps * self.reaction_time_s + speed_mps * speed_mps / (2.0 * self.braking_mps2)
    }

    /// How far ahead of the reference point the footprint's front and its
    /// rear lie, metres (the rear behind it: negative).
    pub fn front_and_rear_m(&self) -> (f64, f64) {
        (
            self.footprint_offset_m + 0.5 * self.length_m,
            self.footprint_offset_m - 0.5 * self.length_m,
        )
    }

    /// The footprint's corners in the vehicle's frame (x ahead, y left):
    /// front left, front right, rear left, rear right.
    pub fn footprint_corners(&self) -> [(f64, f64); 4] {
        let (front, rear) = self.front_and_rear_m();
        let half = 0.5 * self.width_m;
        [(front, half), (front, -half), (rear, half), (rear, -half)]
    }

    /// The widest gap in the floor its wheels roll across, metres: a wheel
    /// of radius r over a gap w dips r − √(r² − w²/4) into it, and a dip up
    /// to the step height is a step it takes. So w = 2√(r² − (r − s)²)
    /// (the whole diameter once the step height reaches the radius).
    pub fn crossable_gap_m(&self) -> f64 {
        let r = self.wheel_diameter_m / 2.0;
        let s = self.step_height_m.min(r);
        2.0 * (r * r - (r - s) * (r - s)).max(0.0).sqrt()
    }
}

/// The vehicle's path.
#[derive(Clone, Debug, PartialEq)]
pub struct PathSpec {
    /// Waypoints in the world.
    pub waypoints: Vec<[f64; 2]>,
    /// Speed along the straight legs.
    pub speed_mps: f64,
    /// Turn rate on the spot at the corners.
    pub turn_rate_rad_s: f64,
    /// Heading at the start (default: towards the second waypoint).
    pub start_yaw_rad: Option<f64>,
    /// How long to run (default: until the path ends, plus `linger_s`).
    pub duration_s: Option<f64>,
    /// How long to stay at the end of the path, scanning.
    pub linger_s: f64,
}

/// Sunlight in a scenario.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SunSpec {
    /// Compass direction to the sun in the world frame (0 = +x, 90 = +y), radians.
    pub azimuth_rad: f64,
    /// Elevation above the horizon, radians.
    pub elevation_rad: f64,
    /// Half-width of the dazzling cone, radians.
    pub half_width_rad: f64,
    /// Probability that a beam in the cone is dazzled.
    pub probability: f64,
}

/// Which of the device's imperfections are simulated.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct NoiseSpec {
    /// Range noise and systematic error.
    pub range: bool,
    /// Glass returns, passes and mirrors (off: panes are opaque).
    pub glass: bool,
    /// Shorter reach on dark surfaces.
    pub remission: bool,
    /// Odometry errors.
    pub odometry: OdometryModel,
    /// Sunlight.
    pub sun: Option<SunSpec>,
}

/// The map's parameters.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MapSpec {
    /// Cell size, metres.
    pub resolution_m: f64,
    /// Window side, metres.
    pub size_m: f64,
    /// The fusion constants (the mapper's defaults, or a map-config file's:
    /// [`crate::map_constants`], `--map-config`).
    pub sensor: map::SensorModel,
}

/// How the robot drives: `[controller]`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Along the path whatever the map shows (the open loop).
    Open,
    /// Along the path, braking for lethal cells on it.
    Stop,
    /// Around what the map shows, back to the path.
    Avoid,
}

impl ControllerKind {
    /// The words used in scenario files.
    pub const NAMES: [&'static str; 3] = ["open", "stop", "avoid"];

    /// The word used in scenario files and reports.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Open => "open",
            ControllerKind::Stop => "stop",
            ControllerKind::Avoid => "avoid",
        }
    }

    fn from_name(name: &str) -> ControllerKind {
        match name {
            "stop" => ControllerKind::Stop,
            "avoid" => ControllerKind::Avoid,
            _ => ControllerKind::Open,
        }
    }
}

/// The closed loop: which controller drives and how (see
/// [`crate::steering`]).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ControllerSpec {
    /// Which controller.
    pub kind: ControllerKind,
    /// What the stopping controller keeps beyond its braking distance,
    /// metres.
    pub margin_m: f64,
    /// What both keep between the robot's side and a lethal cell, metres.
    pub clearance_m: f64,
    /// How often the controller decides, seconds.
    pub period_s: f64,
    /// After this long without 0.1 m of progress the run ends: `stopped`
    /// when the controller stands before a lethal cell, else `stuck`.
    pub give_up_s: f64,
    /// How near the goal counts as there, metres.
    pub goal_tolerance_m: f64,
    /// The longest a closed-loop run lasts, seconds (default: twice the
    /// open loop's drive and `give_up_s`).
    pub time_limit_s: Option<f64>,
}

impl ControllerSpec {
    /// The open loop, with the closed loop's defaults for the rest.
    pub const OPEN: ControllerSpec = ControllerSpec {
        kind: ControllerKind::Open,
        margin_m: 0.3,
        clearance_m: 0.05,
        period_s: 0.1,
        give_up_s: 10.0,
        goal_tolerance_m: 0.1,
        time_limit_s: None,
    };

    /// Whether a controller reads the map (not the open loop).
    pub fn is_closed(&self) -> bool {
        self.kind != ControllerKind::Open
    }
}

/// How people behave: `[people]`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PeopleSpec {
    /// Whether walkers stop and step aside when the robot is in their way
    /// (default: they do, as people do; `false`: they walk through it).
    pub react: bool,
    /// How far ahead of a walker the robot is in its way, metres.
    pub yield_distance_m: f64,
}

/// The a priori map a run is fused with and localised against: `[prior]`
/// (or `cowcatcher run --prior MAP.yaml`).
#[derive(Clone, Debug, PartialEq)]
pub struct PriorSpec {
    /// map_server's YAML, or a world file (`.toml`) whose building plan
    /// (its structure, as `cowcatcher world plan` draws it) is drawn at
    /// the map's resolution; resolved against the scenario file's folder.
    pub map: PathBuf,
    /// Where it was named (line, column; (0, 0) when given on the command line).
    pub map_at: (usize, usize),
    /// How many consistent returns the prior is worth in a cell's
    /// evidence (default 1: the scanner's two returns that make a cell
    /// lethal outweigh the plan; see [`map::Fusion`]).
    pub weight: f64,
    /// Whether the robot corrects its odometry by registering its scans
    /// against the prior (default true, as a robot with a plan would).
    pub localise: bool,
    /// How far from where the prior says the same a difference must lie to
    /// be a change, metres (default 0.1: the plan's drawing and the map's
    /// cells may be a cell or two apart).
    pub change_margin_m: f64,
    /// The fewest cells a change holds (default 8, 0.02 m² at 5 cm).
    pub change_min_cells: usize,
}

impl PriorSpec {
    /// Whether [`PriorSpec::map`] names a world whose plan is drawn.
    pub fn is_world_plan(&self) -> bool {
        self.map.extension().is_some_and(|e| e == "toml")
    }

    /// A prior named on the command line, with the defaults.
    pub fn from_map(map: PathBuf) -> PriorSpec {
        PriorSpec {
            map,
            map_at: (0, 0),
            weight: 1.0,
            localise: true,
            change_margin_m: 0.1,
            change_min_cells: 8,
        }
    }
}

/// How the judge decides.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct JudgeSpec {
    /// The share of the swept hazard footprint that must be lethal for "detected".
    pub detect_fraction: f64,
    /// How often the map is compared with the truth during the run.
    pub evaluate_period_s: f64,
    /// The least share of what the run sweeps of a footprint that must be
    /// swept before a detection counts.
    pub min_swept_share: f64,
    /// How long the map may lag a moving obstacle (see [`crate::JudgeConfig::grace_s`]).
    pub grace_s: f64,
}

/// One scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Its name (default: the file's stem).
    pub name: String,
    /// A sentence on what it shows.
    pub description: String,
    /// The scenario file.
    pub file: PathBuf,
    /// The world file, resolved against the scenario file's folder.
    pub world: PathBuf,
    /// Where the world was named in the file (line, column).
    pub world_at: (usize, usize),
    /// The scanner's variant.
    pub variant: Variant,
    /// Its units.
    pub units: Units,
    /// Its mount.
    pub mount: Mount,
    /// The robot.
    pub robot: RobotSpec,
    /// Its path.
    pub path: PathSpec,
    /// The seed of every random draw.
    pub seed: u64,
    /// The device's imperfections.
    pub noise: NoiseSpec,
    /// How the real mount, body and beam differ from the ideal ones.
    pub errors: ErrorSpec,
    /// The map.
    pub map: MapSpec,
    /// The judge.
    pub judge: JudgeSpec,
    /// How the robot drives.
    pub controller: ControllerSpec,
    /// How people behave.
    pub people: PeopleSpec,
    /// The a priori map, when there is one.
    pub prior: Option<PriorSpec>,
    /// What the run must show.
    pub expect: Expectations,
}

/// A scenario file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// Errors in the file, each with its line and column.
    #[error(transparent)]
    File(#[from] Errors),
    /// The world it names could not be loaded.
    #[error("{at}: the world `{world}` could not be loaded")]
    World {
        /// `path:line:column` of the reference.
        at: String,
        /// The world file.
        world: PathBuf,
        /// Why.
        #[source]
        source: world::WorldError,
    },
}

impl Scenario {
    /// Reads and checks a scenario file (not yet its world).
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let doc = Document::read(path).map_err(Errors::from)?;
        Scenario::from_document(&doc)
    }

    /// Parses and checks a scenario from text; `path` names it in error
    /// messages (and its file stem is the scenario's name when the file
    /// gives none), and its world is resolved against `path`'s folder.
    pub fn parse(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        Scenario::from_document(&Document::new(path, text))
    }

    fn from_document(doc: &Document) -> Result<Scenario, ScenarioError> {
        let reader = doc.reader()?;
        let top = reader.root();
        let scenario = read_scenario(doc, &top);
        top.finish();
        reader.finish()?;
        // Every getter above records its error in the reader, so reaching
        // here without errors means every part was read.
        scenario
            .ok_or_else(|| Errors::from(doc.error_at(0..0, "the scenario is incomplete")).into())
    }

    /// Takes `map` (named on the command line) for the a priori map: the
    /// `[prior]`'s other keys stay, or the defaults without one.
    pub fn set_prior_map(&mut self, map: PathBuf) {
        let spec = self
            .prior
            .take()
            .unwrap_or_else(|| PriorSpec::from_map(PathBuf::new()));
        self.prior = Some(PriorSpec {
            map,
            map_at: (0, 0),
            ..spec
        });
    }

    /// `file:line:column` of a position in the scenario file.
    pub fn locate(&self, at: (usize, usize)) -> String {
        format!("{}:{}:{}", self.file.display(), at.0, at.1)
    }

    /// The judge this scenario asks for: its map's cells, its robot and
    /// its `[judge]` parameters.
    pub fn judge_config(&self) -> JudgeConfig {
        JudgeConfig {
            resolution_m: self.map.resolution_m,
            robot: self.robot,
            detect_fraction: self.judge.detect_fraction,
            min_swept_share: self.judge.min_swept_share,
            grace_s: self.judge.grace_s,
        }
    }

    /// The mount the scanner truly has in this scenario's trial: the
    /// nominal [`Scenario::mount`] (what the mapper is told) moved by the
    /// `[errors]` offsets drawn for [`ErrorSpec::trial`].
    pub fn true_mount(&self) -> Mount {
        self.errors.true_mount(&self.mount, self.seed)
    }

    /// The stopping distance detections are held to: the robot's at the
    /// path's speed when the expectations ask it to stop in time
    /// (`stop_in_time`), else `None`.
    pub fn stopping_requirement_m(&self) -> Option<f64> {
        self.expect
            .stop_in_time
            .then(|| self.robot.stopping_distance_m(self.path.speed_mps))
    }

    /// The least warning distance a detection of obstacle `id` needs:
    /// [`Expectation::required_warning_m`] of its expectation, with the
    /// [stopping requirement](Scenario::stopping_requirement_m).
    pub fn required_warning_m(&self, id: &str) -> Option<f64> {
        self.expect
            .for_obstacle(id)
            .required_warning_m(self.stopping_requirement_m())
    }
}

fn read_scenario(doc: &Document, top: &Table) -> Option<Scenario> {
    let stem = doc.path().file_stem().map_or_else(
        || "scenario".to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    let name = top.opt_str("name").map_or(stem, str::to_string);
    let description = top.opt_str("description").unwrap_or_default().to_string();
    let world_value = top.req("world");
    let world_name = world_value.as_ref().and_then(|v| v.str());
    let world_at = world_value
        .as_ref()
        .map_or((0, 0), |v| doc.line_column(v.span().start));
    let seed = top.i64_or("seed", 1, 0, i64::MAX) as u64;
    let scanner = read_scanner(top);
    let mount = read_mount(top);
    let robot = read_robot(top);
    let path = read_path(top);
    let noise = read_noise(top);
    let errors = read_errors(top);
    let map = read_map(top);
    let judge = read_judge(top);
    let controller = read_controller(top);
    let people = read_people(top);
    let folder = doc.path().parent().unwrap_or(Path::new("."));
    let prior = read_prior(doc, top, folder);
    let expect = read_expectations(doc, top);
    let (variant, units) = scanner?;
    Some(Scenario {
        name,
        description,
        file: doc.path().to_path_buf(),
        world: folder.join(world_name?),
        world_at,
        variant,
        units,
        mount: mount?,
        robot: robot?,
        path: path?,
        seed,
        noise: noise?,
        errors: errors?,
        map: map?,
        judge: judge?,
        controller: controller?,
        people: people?,
        prior: prior?,
        expect: expect?,
    })
}

fn read_scanner(top: &Table) -> Option<(Variant, Units)> {
    let Some(t) = top.opt_table("scanner", "[scanner]") else {
        return Some((Variant::FOV180_RES05, Units::Mm));
    };
    let variant = match t.get("variant") {
        None => Some(Variant::FOV180_RES05),
        Some(v) => v.str().and_then(|s| match s.parse::<Variant>() {
            Ok(variant) => Some(variant),
            Err(e) => {
                v.error(e.to_string());
                None
            }
        }),
    };
    let units = match t.choice_or("units", &["mm", "cm"], "mm") {
        "cm" => Units::Cm,
        _ => Units::Mm,
    };
    t.finish();
    Some((variant?, units))
}

fn read_mount(top: &Table) -> Option<Mount> {
    let t = top.req_table("mount", "[mount]")?;
    let tilt = t.req_f64("tilt_deg", Check::range(-89.9, 89.9));
    let height = t.req_f64("height_m", Check::positive_at_most(5.0));
    let forward_m = t.f64_or("forward_m", 0.0, Check::range(-5.0, 5.0));
    let lateral_m = t.f64_or("lateral_m", 0.0, Check::range(-5.0, 5.0));
    let roll_deg = t.f64_or("roll_deg", 0.0, Check::range(-90.0, 90.0));
    let yaw_deg = t.f64_or("yaw_deg", 0.0, Check::range(-180.0, 180.0));
    t.finish();
    let mount = Mount {
        tilt_rad: tilt?.to_radians(),
        height_m: height?,
        forward_m,
        lateral_m,
        roll_rad: roll_deg.to_radians(),
        yaw_rad: yaw_deg.to_radians(),
    };
    match mount.validated() {
        Ok(m) => Some(m),
        Err(e) => {
            top.error(e.to_string());
            None
        }
    }
}

fn read_robot(top: &Table) -> Option<RobotSpec> {
    let Some(t) = top.opt_table("robot", "[robot]") else {
        return Some(RobotSpec::default());
    };
    let robot = RobotSpec {
        length_m: t.f64_or("length_m", 0.6, Check::positive_at_most(10.0)),
        width_m: t.f64_or("width_m", 0.5, Check::positive_at_most(10.0)),
        footprint_offset_m: t.f64_or("footprint_offset_m", 0.0, Check::range(-5.0, 5.0)),
        height_m: t.f64_or("height_m", 1.2, Check::positive_at_most(5.0)),
        step_height_m: t.f64_or("step_height_m", 0.03, Check::range(0.0, 1.0)),
        reaction_time_s: t.f64_or("reaction_time_s", 0.5, Check::range(0.0, 10.0)),
        braking_mps2: t.f64_or("braking_mps2", 0.5, Check::positive_at_most(20.0)),
        accel_mps2: t.f64_or("accel_mps2", 0.5, Check::positive_at_most(20.0)),
        max_slope_deg: t.f64_or(
            "max_slope_deg",
            DEFAULT_MAX_SLOPE_DEG,
            Check::range(0.0, 60.0),
        ),
        wheel_diameter_m: t.f64_or(
            "wheel_diameter_m",
            DEFAULT_WHEEL_DIAMETER_M,
            Check::positive_at_most(3.0),
        ),
    };
    t.finish();
    if robot.step_height_m >= robot.height_m {
        top.error("the robot's step height must be below its height");
        return None;
    }
    Some(robot)
}

fn read_path(top: &Table) -> Option<PathSpec> {
    let t = top.req_table("path", "[path]")?;
    let waypoints = t.req_points2("waypoints", 1, Check::range(-1e5, 1e5));
    let speed = t.f64_or("speed_mps", 0.5, Check::positive_at_most(20.0));
    let turn = t.f64_or("turn_rate_deg_s", 90.0, Check::positive_at_most(3600.0));
    let start_yaw = t.opt_f64("start_yaw_deg", Check::range(-360.0, 360.0));
    let duration = t.opt_f64("duration_s", Check::positive_at_most(1e5));
    let linger = t.f64_or("linger_s", 0.0, Check::range(0.0, 1e5));
    t.finish();
    Some(PathSpec {
        waypoints: waypoints?,
        speed_mps: speed,
        turn_rate_rad_s: turn.to_radians(),
        start_yaw_rad: start_yaw.map(f64::to_radians),
        duration_s: duration,
        linger_s: linger,
    })
}

fn read_noise(top: &Table) -> Option<NoiseSpec> {
    let Some(t) = top.opt_table("noise", "[noise]") else {
        return Some(NoiseSpec {
            range: true,
            glass: true,
            remission: true,
            odometry: OdometryModel::default(),
            sun: None,
        });
    };
    let range = t.bool_or("range", true);
    let glass = t.bool_or("glass", true);
    let remission = t.bool_or("remission", true);
    let odometry = t.opt_table("odometry", "[noise.odometry]").map(|o| {
        let model = OdometryModel {
            scale_error: o.f64_or("scale_error", 0.0, Check::range(-0.5, 0.5)),
            yaw_drift_rad_per_m: o
                .f64_or("yaw_drift_deg_per_m", 0.0, Check::range(-90.0, 90.0))
                .to_radians(),
            yaw_noise_rad_per_sqrt_m: o
                .f64_or("yaw_noise_deg_per_sqrt_m", 0.0, Check::range(0.0, 90.0))
                .to_radians(),
        };
        o.finish();
        model
    });
    let sun = t.opt_table("sun", "[noise.sun]").map(|s| {
        let sun = SunSpec {
            azimuth_rad: s
                .f64_or("azimuth_deg", 0.0, Check::range(-360.0, 360.0))
                .to_radians(),
            elevation_rad: s
                .f64_or("elevation_deg", 0.0, Check::range(-90.0, 90.0))
                .to_radians(),
            half_width_rad: s
                .f64_or("half_width_deg", 2.0, Check::positive_at_most(90.0))
                .to_radians(),
            probability: s.f64_or("probability", 1.0, Check::range(0.0, 1.0)),
        };
        s.finish();
        sun
    });
    t.finish();
    Some(NoiseSpec {
        range,
        glass,
        remission,
        odometry: odometry.unwrap_or_default(),
        sun,
    })
}

fn read_map(top: &Table) -> Option<MapSpec> {
    let Some(t) = top.opt_table("map", "[map]") else {
        return Some(MapSpec {
            resolution_m: 0.05,
            size_m: 16.0,
            sensor: map::SensorModel::default(),
        });
    };
    let spec = MapSpec {
        resolution_m: t.f64_or("resolution_m", 0.05, Check::range(0.005, 1.0)),
        size_m: t.f64_or("size_m", 16.0, Check::range(1.0, 200.0)),
        sensor: map::SensorModel::default(),
    };
    t.finish();
    Some(spec)
}

fn read_judge(top: &Table) -> Option<JudgeSpec> {
    let Some(t) = top.opt_table("judge", "[judge]") else {
        return Some(JudgeSpec {
            detect_fraction: 0.5,
            evaluate_period_s: 0.2,
            min_swept_share: 0.25,
            grace_s: 1.0,
        });
    };
    let spec = JudgeSpec {
        detect_fraction: t.f64_or("detect_fraction", 0.5, Check::positive_at_most(1.0)),
        evaluate_period_s: t.f64_or("evaluate_period_s", 0.2, Check::range(0.01, 10.0)),
        min_swept_share: t.f64_or("min_swept_share", 0.25, Check::range(0.0, 1.0)),
        grace_s: t.f64_or("grace_s", 1.0, Check::range(0.0, 60.0)),
    };
    t.finish();
    Some(spec)
}

fn read_controller(top: &Table) -> Option<ControllerSpec> {
    let d = ControllerSpec::OPEN;
    let Some(t) = top.opt_table("controller", "[controller]") else {
        return Some(d);
    };
    let spec = ControllerSpec {
        kind: ControllerKind::from_name(t.choice_or("kind", &ControllerKind::NAMES, "open")),
        margin_m: t.f64_or("margin_m", d.margin_m, Check::range(0.0, 10.0)),
        clearance_m: t.f64_or("clearance_m", d.clearance_m, Check::range(0.0, 2.0)),
        period_s: t.f64_or("period_s", d.period_s, Check::range(0.01, 2.0)),
        give_up_s: t.f64_or("give_up_s", d.give_up_s, Check::positive_at_most(1e4)),
        goal_tolerance_m: t.f64_or(
            "goal_tolerance_m",
            d.goal_tolerance_m,
            Check::positive_at_most(10.0),
        ),
        time_limit_s: t.opt_f64("time_limit_s", Check::positive_at_most(1e5)),
    };
    t.finish();
    Some(spec)
}

fn read_people(top: &Table) -> Option<PeopleSpec> {
    let default_distance = 1.0;
    let Some(t) = top.opt_table("people", "[people]") else {
        return Some(PeopleSpec {
            react: true,
            yield_distance_m: default_distance,
        });
    };
    let spec = PeopleSpec {
        react: t.bool_or("react", true),
        yield_distance_m: t.f64_or(
            "yield_distance_m",
            default_distance,
            Check::positive_at_most(20.0),
        ),
    };
    t.finish();
    Some(spec)
}

fn read_prior(doc: &Document, top: &Table, folder: &Path) -> Option<Option<PriorSpec>> {
    let Some(t) = top.opt_table("prior", "[prior]") else {
        return Some(None);
    };
    let map_value = t.req("map");
    let map_at = map_value
        .as_ref()
        .map_or((0, 0), |v| doc.line_column(v.span().start));
    let map = map_value.as_ref().and_then(|v| v.str());
    let d = PriorSpec::from_map(PathBuf::new());
    let spec = PriorSpec {
        map: folder.join(map?),
        map_at,
        weight: t.f64_or("weight", d.weight, Check::range(0.0, 1e3)),
        localise: t.bool_or("localise", d.localise),
        change_margin_m: t.f64_or("change_margin_m", d.change_margin_m, Check::range(0.0, 5.0)),
        change_min_cells: t.i64_or("change_min_cells", d.change_min_cells as i64, 1, 1_000_000)
            as usize,
    };
    t.finish();
    Some(Some(spec))
}

fn read_expectations(doc: &Document, top: &Table) -> Option<Expectations> {
    let Some(t) = top.opt_table("expect", "[expect]") else {
        return Some(Expectations {
            obstacles: Vec::new(),
            others: Expected::Any,
            others_min_warning_m: None,
            max_false_positive_fraction: 0.02,
            max_false_positive_cells: None,
            max_ghost_cells_in_path: None,
            stop_in_time: false,
            outcome: None,
            no_collision: false,
            max_pose_error_m: None,
        });
    };
    let others = Expected::from_name(t.choice_or("others", &Expected::NAMES, "any"));
    let others_min_warning_m = t.opt_f64("others_min_warning_m", Check::NON_NEGATIVE);
    let max_false_positive_fraction =
        t.f64_or("max_false_positive_fraction", 0.02, Check::range(0.0, 1.0));
    let stop_in_time = t.bool_or("stop_in_time", false);
    let outcome = t
        .get("outcome")
        .and_then(|v| v.choice(&crate::outcome::OutcomeKind::NAMES))
        .map(crate::outcome::OutcomeKind::from_name);
    let no_collision = t.bool_or("no_collision", false);
    let max_pose_error_m = t.opt_f64("max_pose_error_m", Check::NON_NEGATIVE);
    let count = |key: &str| {
        t.get(key)
            .and_then(|v| v.i64(0, i64::MAX))
            .map(|n| n as u64)
    };
    let max_false_positive_cells = count("max_false_positive_cells");
    let max_ghost_cells_in_path = count("max_ghost_cells_in_path");
    let mut obstacles = Vec::new();
    for mut o in t.tables("obstacle") {
        let id_value = o.req("id");
        let id = id_value.as_ref().and_then(|v| v.str());
        if let Some(id) = id {
            o.set_context(format!("expectation for `{id}`"));
        }
        let status = o
            .req_choice("status", &Expected::NAMES)
            .map(Expected::from_name);
        let min_warning_m = o.opt_f64("min_warning_m", Check::NON_NEGATIVE);
        let at = id_value
            .as_ref()
            .map_or((0, 0), |v| doc.line_column(v.span().start));
        o.finish();
        if let (Some(id), Some(status)) = (id, status) {
            if obstacles.iter().any(|e: &ObstacleExpectation| e.id == id)
                && let Some(v) = &id_value
            {
                v.error(format!("`{id}` already has an expectation"));
            }
            obstacles.push(ObstacleExpectation {
                id: id.to_string(),
                status,
                min_warning_m,
                at,
            });
        }
    }
    t.finish();
    Some(Expectations {
        obstacles,
        others,
        others_min_warning_m,
        max_false_positive_fraction,
        max_false_positive_cells,
        max_ghost_cells_in_path,
        stop_in_time,
        outcome,
        no_collision,
        max_pose_error_m,
    })
}
