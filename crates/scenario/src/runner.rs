//! The runner: a scenario's world, simulated scanner and mapper, driven at
//! the scanner's rate, with the judge watching.

use map::{Fused, Fusion, MapConfig, Mapper, Traversability};
use nalgebra::Vector3;
use scan::{Pose2, Scan, ScanSource};
use sim::{
    Command, Drive, Ground, LaserConfig, Limits, NoiseModel, SceneWorld, SimSource, Steered, Sun,
};
use world::{ObstacleIndex, World};

use crate::classes::TypeWatch;
use crate::closed_loop::Pilot;
use crate::contact::ContactWatch;
use crate::elevation::elevation_errors;
use crate::expect::check_expectations;
use crate::judge::Judge;
use crate::outcome::RunEnd;
use crate::prior::{Localisation, PriorChanges};
use crate::report::{MountReport, ScenarioReport};
use crate::spec::{Scenario, ScenarioError};
use crate::yielding::make_way;

/// Why a scenario could not run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario or its world is unusable.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The path cannot be driven.
    #[error("{at}: {source}")]
    Path {
        /// `file:line:column` of the scenario.
        at: String,
        /// Why.
        #[source]
        source: sim::DriveError,
    },
    /// The map's parameters are unusable.
    #[error("{at}: {source}")]
    Map {
        /// `file:line:column` of the scenario.
        at: String,
        /// Why.
        #[source]
        source: map::MapConfigError,
    },
    /// The scan source failed (a recording that cannot be read on).
    #[error("the scan source failed: {0}")]
    Source(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// The a priori map could not be read.
    #[error("{at}: the prior map could not be read")]
    Prior {
        /// `file:line:column` of the `[prior] map`, or `--prior`.
        at: String,
        /// Why.
        #[source]
        source: map::PriorError,
    },
    /// The world whose plan is the a priori map could not be loaded.
    #[error("{at}: the world whose plan is the prior could not be loaded")]
    PriorPlan {
        /// `file:line:column` of the `[prior] map`, or `--prior`.
        at: String,
        /// Why.
        #[source]
        source: world::WorldError,
    },
    /// An expectation names an obstacle the world does not have.
    #[error("{at}: the world `{world}` has no obstacle `{id}`")]
    UnknownObstacle {
        /// `file:line:column` of the id.
        at: String,
        /// The world file.
        world: String,
        /// The id.
        id: String,
    },
}

/// What an observer sees after each scan.
pub struct RunState<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The scan just mapped (with ground truth).
    pub scan: &'a Scan,
    /// The vehicle's true pose at the scan's end.
    pub true_pose: Pose2,
    /// The map after the scan.
    pub mapper: &'a Mapper,
    /// The a priori map fused into it, when the run has one.
    pub fusion: Option<&'a Fusion>,
    /// The type layer beside it.
    pub types: Option<&'a map::types::TypeLayer>,
    /// The world at the scan's time.
    pub world: &'a World,
    /// The scanner's mount (sensor poses are the vehicle's pose with it).
    pub mount: &'a scan::Mount,
    /// Seconds simulated so far.
    pub t_s: f64,
    /// How far through the run, 0..1.
    pub progress: f64,
}

/// Something that watches a run: a progress bar, a recorder, a live view.
///
/// Observers combine: a pair `(A, B)` tells both (A first), a `Vec` tells
/// each in order, an `Option` tells its observer if it has one, and `&mut`
/// and `Box` tell the observer they point to; so one run can be watched
/// by `(&mut progress, (recorder, live_view))`.
pub trait Observer {
    /// Called after every scan.
    fn scan(&mut self, state: &RunState<'_>);
    /// Called once with the final report.
    fn finish(&mut self, _report: &ScenarioReport) {}
}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn scan(&mut self, state: &RunState<'_>) {
        (**self).scan(state);
    }
    fn finish(&mut self, report: &ScenarioReport) {
        (**self).finish(report);
    }
}

impl<O: Observer + ?Sized> Observer for Box<O> {
    fn scan(&mut self, state: &RunState<'_>) {
        (**self).scan(state);
    }
    fn finish(&mut self, report: &ScenarioReport) {
        (**self).finish(report);
    }
}

impl<O: Observer> Observer for Option<O> {
    fn scan(&mut self, state: &RunState<'_>) {
        if let Some(o) = self {
            o.scan(state);
        }
    }
    fn finish(&mut self, report: &ScenarioReport) {
        if let Some(o) = self {
            o.finish(report);
        }
    }
}

impl<A: Observer, B: Observer> Observer for (A, B) {
    fn scan(&mut self, state: &RunState<'_>) {
        self.0.scan(state);
        self.1.scan(state);
    }
    fn finish(&mut self, report: &ScenarioReport) {
        self.0.finish(report);
        self.1.finish(report);
    }
}

impl<O: Observer> Observer for Vec<O> {
    fn scan(&mut self, state: &RunState<'_>) {
        for o in self {
            o.scan(state);
        }
    }
    fn finish(&mut self, report: &ScenarioReport) {
        for o in self {
            o.finish(report);
        }
    }
}

/// An observer that does nothing.
pub struct NoObserver;

impl Observer for NoObserver {
    fn scan(&mut self, _state: &RunState<'_>) {}
}

/// Options for one run.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct RunOptions {
    /// Stop after this many simulated seconds (default: the scenario's end).
    pub until_s: Option<f64>,
}

/// A finished run: its report and its final state (for figures).
pub struct Outcome {
    /// The report.
    pub report: ScenarioReport,
    /// The map at the end.
    pub mapper: Mapper,
    /// The world at the end.
    pub world: World,
    /// The last scan.
    pub last_scan: Scan,
    /// The vehicle's true pose at the end.
    pub true_pose: Pose2,
    /// The scanner's mount.
    pub mount: scan::Mount,
    /// Where the robot truly drove: its reference point every
    /// [`DRIVEN_STEP_M`] or so, from the start to the end.
    pub driven: Vec<[f64; 2]>,
    /// Where a closed-loop controller came to stand before a lethal cell.
    pub stops: Vec<[f64; 2]>,
    /// The type layer at the end, and its score against the world.
    pub types: TypeWatch,
}

/// How far apart the points of [`Outcome::driven`] are, metres.
pub const DRIVEN_STEP_M: f64 = 0.05;

/// Where a judged run's scans come from: a stream of scans with ground
/// truth per beam, the world they were taken in (at the time of the last
/// scan), and the vehicle's true motion. The simulator is one; a recording
/// of a simulated run, replayed over its rebuilt world, is another.
pub trait JudgedSource {
    /// Fills `scan` with the next scan; `Ok(false)` at the end.
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, RunError>;
    /// The world, with its moving obstacles where they were at the last scan.
    fn world(&self) -> &World;
    /// Where the vehicle truly was at `t_s`.
    fn true_pose_at(&self, t_s: f64) -> Pose2;
    /// When the stream ends (for progress), seconds.
    fn end_s(&self) -> f64;
    /// The world, taken back at the end.
    fn into_world(self) -> World;
    /// The vehicle's speed along its heading at `t_s`, m/s (by default
    /// from its true poses a millisecond either side).
    fn true_speed_at(&self, t_s: f64) -> f64 {
        let (a, b) = (self.true_pose_at(t_s - 5e-4), self.true_pose_at(t_s + 5e-4));
        (b.x - a.x).hypot(b.y - a.y) / 1e-3
    }
    /// The vehicle, when it is steered as it goes (a closed loop); `None`
    /// (the default) for a motion fixed beforehand.
    fn steered(&self) -> Option<&Steered> {
        None
    }
    /// Commands a steered vehicle from the end of the last scan on; a
    /// source that cannot be steered ignores it (`false`, the default).
    fn command(&mut self, command: Command) -> bool {
        let _ = command;
        false
    }
    /// Sets how walking person `o` has made way for the robot, from the
    /// next scan on; a source whose people cannot ignores it (the default).
    fn set_detour(&mut self, o: ObstacleIndex, detour: world::Detour) {
        let _ = (o, detour);
    }
}

impl JudgedSource for SimSource<SceneWorld> {
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, RunError> {
        match ScanSource::next_scan(self, scan) {
            Ok(more) => Ok(more),
            Err(never) => match never {},
        }
    }
    fn world(&self) -> &World {
        self.caster().world()
    }
    fn true_pose_at(&self, t_s: f64) -> Pose2 {
        SimSource::true_pose_at(self, t_s)
    }
    fn end_s(&self) -> f64 {
        SimSource::end_s(self)
    }
    fn into_world(self) -> World {
        self.into_caster().into_world()
    }
    fn true_speed_at(&self, t_s: f64) -> f64 {
        self.course().speed_at(t_s)
    }
    fn steered(&self) -> Option<&Steered> {
        self.course().steered()
    }
    fn command(&mut self, command: Command) -> bool {
        SimSource::command(self, command)
    }
    fn set_detour(&mut self, o: ObstacleIndex, detour: world::Detour) {
        SimSource::set_detour(self, o, detour);
    }
}

/// Loads the world a scenario names.
pub fn load_world(scenario: &Scenario) -> Result<World, ScenarioError> {
    World::load(&scenario.world).map_err(|source| ScenarioError::World {
        at: scenario.locate(scenario.world_at),
        world: scenario.world.clone(),
        source,
    })
}

/// The simulated device a scenario describes.
pub fn laser_config(scenario: &Scenario) -> LaserConfig {
    let mut laser = LaserConfig::new(
        scenario.variant,
        scenario.units,
        scenario.true_mount(),
        scenario.errors.device_seed(scenario.seed),
    );
    laser.echo = scenario.errors.echo_model();
    if !scenario.noise.range {
        laser.noise = NoiseModel::off();
    }
    laser.glass = scenario.noise.glass;
    laser.remission_limit = scenario.noise.remission;
    laser.sun = scenario.noise.sun.map(|s| Sun {
        direction: Vector3::new(
            s.elevation_rad.cos() * s.azimuth_rad.cos(),
            s.elevation_rad.cos() * s.azimuth_rad.sin(),
            s.elevation_rad.sin(),
        ),
        half_width_rad: s.half_width_rad,
        probability: s.probability,
    });
    laser
}

/// The vehicle's motion a scenario describes: each straight leg from
/// standing to standing at the robot's acceleration.
pub fn drive(scenario: &Scenario) -> Result<Drive, RunError> {
    let p = &scenario.path;
    Drive::along_accelerating(
        &p.waypoints,
        p.speed_mps,
        p.turn_rate_rad_s,
        p.start_yaw_rad,
        scenario.robot.accel_mps2,
    )
    .map_err(|source| RunError::Path {
        at: scenario.locate((1, 1)),
        source,
    })
}

/// The map's configuration for a scenario.
pub fn map_config(scenario: &Scenario) -> MapConfig {
    let defaults = MapConfig::default();
    MapConfig {
        resolution_m: scenario.map.resolution_m,
        size_m: scenario.map.size_m,
        robot: map::Robot {
            height_m: scenario.robot.height_m,
            step_height_m: scenario.robot.step_height_m,
            max_slope_deg: scenario.robot.max_slope_deg,
        },
        sensor: scenario.map.sensor,
        ..defaults
    }
}

/// When a scenario's run ends: its `duration_s`, or the drive's end and
/// the linger after it. A closed loop ends earlier when it reaches the
/// goal or gives up, and lasts at most its `time_limit_s` (by default
/// twice the drive, its linger and the controller's `give_up_s`).
pub fn run_end_s(scenario: &Scenario, drive: &Drive) -> f64 {
    let open_end = drive.duration_s() + scenario.path.linger_s;
    match (scenario.path.duration_s, scenario.controller.is_closed()) {
        (Some(d), _) => d,
        (None, false) => open_end,
        (None, true) => scenario
            .controller
            .time_limit_s
            .unwrap_or(2.0 * open_end + scenario.controller.give_up_s),
    }
}

/// The limits of a scenario's robot as a steered vehicle: the path's
/// speed and turn rate, the robot's acceleration, braking and reaction
/// time, and its turn rate reached in a fifth of a second.
pub fn limits(scenario: &Scenario) -> Limits {
    let (path, robot) = (&scenario.path, &scenario.robot);
    Limits {
        top_speed_mps: path.speed_mps,
        accel_mps2: robot.accel_mps2,
        braking_mps2: robot.braking_mps2,
        turn_rate_rad_s: path.turn_rate_rad_s,
        turn_accel_rad_s2: path.turn_rate_rad_s / 0.2,
        reaction_s: robot.reaction_time_s,
    }
}

/// The simulated scan source of a scenario, over its world: beams cast by
/// the world's [`SceneWorld`], the vehicle on its planned drive or, with a
/// closed-loop `[controller]`, standing at the path's start to be steered.
pub fn sim_source(scenario: &Scenario, world: World) -> Result<SimSource<SceneWorld>, RunError> {
    let drive = drive(scenario)?;
    let end = run_end_s(scenario, &drive);
    let ground = ground(scenario, &world);
    let course: sim::Course = if scenario.controller.is_closed() {
        Steered::new(drive.pose_at(0.0), limits(scenario)).into()
    } else {
        drive.into()
    };
    Ok(SimSource::new(
        SceneWorld::new(world),
        laser_config(scenario),
        course,
        scenario.noise.odometry,
        Some(end),
    )
    .with_attitude(scenario.errors.attitude_model())
    .with_imu(scenario.errors.imu_model())
    .with_ground(ground))
}

/// The floor under the robot's wheels, when the world's floor has patches
/// (levels, ramps, steps) for it to ride on; `None` on a flat floor.
pub fn ground(scenario: &Scenario, world: &World) -> Option<Ground> {
    let floor = world.floor();
    if floor.patches().is_empty() {
        return None;
    }
    let robot = &scenario.robot;
    Some(Ground::new(
        floor.clone(),
        robot.length_m,
        robot.width_m,
        robot.footprint_offset_m,
    ))
}

fn check_ids(scenario: &Scenario, world: &World) -> Result<(), RunError> {
    for e in &scenario.expect.obstacles {
        if world.find(&e.id).is_none() {
            return Err(RunError::UnknownObstacle {
                at: scenario.locate(e.at),
                world: scenario.world.display().to_string(),
                id: e.id.clone(),
            });
        }
    }
    Ok(())
}

/// Runs a scenario to its end (or `options.until_s`), telling `observer`
/// after each scan.
pub fn run(
    scenario: &Scenario,
    options: RunOptions,
    observer: &mut dyn Observer,
) -> Result<Outcome, RunError> {
    let world = load_world(scenario)?;
    check_ids(scenario, &world)?;
    let source = sim_source(scenario, world)?;
    run_with(scenario, source, options, observer)
}

/// Maps and judges the scans of `source` as the scenario says: the loop of
/// [`run`], for any [`JudgedSource`] (a replayed recording gives the same
/// verdicts as the live run it recorded).
pub fn run_with<S: JudgedSource>(
    scenario: &Scenario,
    mut source: S,
    options: RunOptions,
    observer: &mut dyn Observer,
) -> Result<Outcome, RunError> {
    check_ids(scenario, source.world())?;
    let mut judge =
        Judge::new(source.world(), scenario.judge_config()).with_path(&scenario.path.waypoints);
    let mut mapper =
        Mapper::new(map_config(scenario), scenario.mount).map_err(|source| RunError::Map {
            at: scenario.locate((1, 1)),
            source,
        })?;
    let sensor_to_vehicle = scenario.mount.sensor_to_vehicle();
    let end_s = options
        .until_s
        .map_or(source.end_s(), |u| u.min(source.end_s()));
    let max_range = scenario.units.max_range_m();
    let mut scan = Scan::with_variant(scenario.variant, scenario.units);
    let mut next_evaluation = 0.0;
    let mut t_s = 0.0;
    let mut scans = 0u64;
    let mut contacts = ContactWatch::new(scenario.robot);
    let mut pilot = Pilot::new(scenario);
    let mut driven = vec![xy(&source.true_pose_at(0.0))];
    let mut prior = load_prior(scenario)?;
    let mut localisation = prior
        .as_ref()
        .filter(|_| scenario.prior.as_ref().is_some_and(|p| p.localise))
        .map(|p| Localisation::new(p.fusion().prior(), scenario.mount));
    let mut types = TypeWatch::new(
        map::types::TypeModel::default(),
        mapper.grid(),
        source.world(),
        &judge,
    );
    while source.next_scan(&mut scan)? {
        scans += 1;
        if let Some(localisation) = &mut localisation {
            let truth = source.true_pose_at(scan.motion.end.t_s);
            localisation.step(&mut scan, &truth);
        }
        mapper.integrate(&scan);
        let dt = scan.motion.end.t_s - t_s;
        t_s = scan.motion.end.t_s;
        contacts.check(source.world(), t_s, &|t| source.true_pose_at(t), &|t| {
            source.true_speed_at(t)
        });
        note_driven(&mut driven, &source.true_pose_at(t_s));
        if scenario.people.react {
            let robot = source.true_pose_at(t_s);
            let yield_m = scenario.people.yield_distance_m;
            for (o, detour) in make_way(source.world(), (t_s, dt), &robot, &scenario.robot, yield_m)
            {
                source.set_detour(o, detour);
            }
        }
        if let Some(pilot) = &mut pilot {
            let grid = mapper.grid();
            let fused = prior.as_ref().map(|p| Fused {
                grid,
                fusion: p.fusion(),
            });
            let map: &dyn Traversability = match &fused {
                Some(f) => f,
                None => grid,
            };
            steer(pilot, &mut source, &scan, map, t_s);
        }
        judge.observe(
            &scan,
            |t| source.true_pose_at(t).to_isometry3() * sensor_to_vehicle,
            max_range,
        );
        let true_pose = source.true_pose_at(t_s);
        if t_s >= next_evaluation {
            judge.evaluate(mapper.grid(), source.world(), &true_pose, t_s);
            types.evaluate(mapper.grid(), &judge, t_s);
            if let Some(prior) = &mut prior {
                prior.look(mapper.grid(), t_s);
            }
            next_evaluation = t_s + scenario.judge.evaluate_period_s;
        }
        observer.scan(&RunState {
            scenario,
            scan: &scan,
            true_pose,
            mapper: &mapper,
            fusion: prior.as_ref().map(PriorChanges::fusion),
            types: Some(&types.layer),
            world: source.world(),
            mount: &scenario.mount,
            t_s,
            progress: (t_s / end_s.max(1e-9)).min(1.0),
        });
        if t_s >= end_s || pilot.as_ref().is_some_and(|p| p.end().is_some()) {
            break;
        }
    }
    let true_pose = source.true_pose_at(t_s);
    judge.evaluate(mapper.grid(), source.world(), &true_pose, t_s);
    types.evaluate(mapper.grid(), &judge, t_s);
    let mut report = build_report(scenario, &judge, &mapper, source.world(), t_s, scans);
    report.classes = types.report();
    if let Some(prior) = &mut prior {
        prior.look(mapper.grid(), t_s);
        let mut block = prior.report(source.world());
        block.localisation = localisation.as_ref().map(Localisation::report);
        report.prior = Some(block);
    }
    let ran_out = options
        .until_s
        .is_some_and(|u| u < source.end_s() && t_s >= end_s);
    let ending = RunEnd {
        pilot: pilot.as_ref(),
        judge: &judge,
        contacts: &contacts,
        to_map: scan.motion.end.pose.compose(&true_pose.inverse()),
        true_pose,
        cut_short: ran_out || (pilot.is_none() && t_s + 1e-9 < open_loop_end(scenario)),
    };
    ending.fill(scenario, source.world(), &mut report);
    check_expectations(scenario, &judge.verdicts(source.world()), &mut report);
    observer.finish(&report);
    Ok(Outcome {
        report,
        mapper,
        world: source.into_world(),
        last_scan: scan,
        true_pose,
        mount: scenario.mount,
        driven,
        stops: pilot.map_or_else(Vec::new, |p| p.stops().iter().map(|s| s.xy).collect()),
        types,
    })
}

/// The scenario's prior map and its changes tracker, when it names one.
fn load_prior(scenario: &Scenario) -> Result<Option<PriorChanges>, RunError> {
    let Some(spec) = &scenario.prior else {
        return Ok(None);
    };
    let at = if spec.map_at == (0, 0) {
        format!("--prior {}", spec.map.display())
    } else {
        scenario.locate(spec.map_at)
    };
    let map = if spec.is_world_plan() {
        world_plan(&spec.map, scenario.map.resolution_m)
            .map_err(|source| RunError::PriorPlan { at, source })?
    } else {
        map::PriorMap::load(&spec.map).map_err(|source| RunError::Prior { at, source })?
    };
    let fusion = Fusion::new(map, spec.weight, map_config(scenario).sensor.hit_rise);
    Ok(Some(PriorChanges::new(
        fusion,
        spec.clone(),
        scenario.map.resolution_m,
    )))
}

/// The building plan of the world file at `path` (its structure, as
/// `cowcatcher world plan` draws it by default) in cells of `res`.
fn world_plan(path: &std::path::Path, res: f64) -> Result<map::PriorMap, world::WorldError> {
    let world = World::load(path)?;
    let options = world::PlanOptions {
        resolution_m: res,
        ..world::PlanOptions::default()
    };
    // A scenario's resolution is checked positive; a world is bounded.
    let image = world
        .plan(&options)
        .map(|plan| crate::prior::plan_image(&plan))
        .unwrap_or_else(|| map::GridImage {
            width: 0,
            height: 0,
            pixels: Vec::new(),
            resolution_m: res,
            origin_m: [0.0; 2],
        });
    let mut prior = map::PriorMap::from_image(&image);
    prior.file = path.to_path_buf();
    Ok(prior)
}

fn xy(pose: &Pose2) -> [f64; 2] {
    [pose.x, pose.y]
}

/// Adds the robot's position to the driven path once it is
/// [`DRIVEN_STEP_M`] from the last point.
fn note_driven(driven: &mut Vec<[f64; 2]>, pose: &Pose2) {
    let last = driven[driven.len() - 1];
    if (pose.x - last[0]).hypot(pose.y - last[1]) >= DRIVEN_STEP_M {
        driven.push(xy(pose));
    }
}

/// When the open loop's drive is over, seconds.
fn open_loop_end(scenario: &Scenario) -> f64 {
    drive(scenario).map_or(0.0, |d| d.duration_s())
}

/// Asks the pilot, after a scan ending at `t_s`, for the wheels' command
/// and gives it.
fn steer<S: JudgedSource>(
    pilot: &mut Pilot,
    source: &mut S,
    scan: &Scan,
    map: &dyn Traversability,
    t_s: f64,
) {
    let Some(vehicle) = source.steered() else {
        return;
    };
    let (now, ahead) = (
        vehicle.state_at(t_s),
        vehicle.predict(t_s + vehicle.limits().reaction_s),
    );
    let truth = source.true_pose_at(t_s);
    if let Some(command) = pilot.step(t_s, (scan.motion.end.pose, truth), (now, ahead), map) {
        source.command(command);
    }
}

fn build_report(
    scenario: &Scenario,
    judge: &Judge,
    mapper: &Mapper,
    world: &World,
    duration_s: f64,
    scans: u64,
) -> ScenarioReport {
    let verdicts = judge.verdicts(world);
    let harmless = world
        .obstacles()
        .iter()
        .filter(|o| !verdicts.iter().any(|v| v.id == o.id))
        .map(|o| o.id.clone())
        .collect();
    let observed = judge.observed_cells();
    let false_positive = judge.false_positive_cells();
    let (elevation_rmse_m, elevation_error_m) =
        elevation_errors(mapper, world, scenario.mount.height_m);
    ScenarioReport {
        name: scenario.name.clone(),
        file: scenario.file.display().to_string(),
        world: scenario.world.display().to_string(),
        passed: false,
        variant: scenario.variant.to_string(),
        units: scenario.units.to_string(),
        mount: MountReport {
            tilt_deg: round6(scenario.mount.tilt_deg()),
            height_m: scenario.mount.height_m,
            forward_m: scenario.mount.forward_m,
            lateral_m: scenario.mount.lateral_m,
        },
        errors: scenario.errors.report(scenario.seed),
        robot_height_m: scenario.robot.height_m,
        speed_mps: scenario.path.speed_mps,
        seed: scenario.seed,
        duration_s: round6(duration_s),
        scans,
        obstacles: Vec::new(),
        harmless,
        observed_cells: observed,
        false_positive_cells: false_positive,
        false_positive_fraction: if observed > 0 {
            false_positive as f64 / observed as f64
        } else {
            0.0
        },
        false_positive_sample_xy: judge.false_positive_sample(),
        phantom_drop_off_cells: judge.phantom_drop_off_cells(),
        ghost_cells: judge.ghost_cells(),
        ghost_cells_in_path: judge.ghost_cells_in_path(),
        elevation_rmse_m,
        elevation_error_m,
        controller: scenario.controller.kind.name().to_string(),
        outcome: None,
        collisions: Vec::new(),
        stopped: None,
        goal_distance_m: None,
        prior: None,
        classes: Default::default(),
        failures: Vec::new(),
    }
}

/// `x` to a millionth, as reports give times, distances and speeds.
pub(crate) fn round6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;
    use std::path::Path;
    use std::rc::Rc;

    use super::*;

    /// What an observer was told, in order, by name.
    type Log = Rc<RefCell<Vec<(char, &'static str)>>>;

    struct Logger(char, Log);

    impl Observer for Logger {
        fn scan(&mut self, _state: &RunState<'_>) {
            self.1.borrow_mut().push((self.0, "scan"));
        }
        fn finish(&mut self, _report: &ScenarioReport) {
            self.1.borrow_mut().push((self.0, "finish"));
        }
    }

    #[test]
    fn combined_observers_are_each_told_every_scan_and_the_end_in_order() {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/nist_hallway.toml");
        let scenario = Scenario::load(&file).unwrap();
        let log = Log::default();
        let logger = |name| Logger(name, Rc::clone(&log));
        let mut a = logger('a');
        let mut boxed: Box<dyn Observer> = Box::new(logger('e'));
        let mut observers = (
            &mut a,
            (
                Some(logger('b')),
                (None::<Logger>, (vec![logger('c'), logger('d')], &mut boxed)),
            ),
        );
        let options = RunOptions { until_s: Some(0.1) };
        let outcome = run(&scenario, options, &mut observers).unwrap();
        let scans = outcome.report.scans as usize;
        assert!(scans >= 2, "{scans} scans");
        let log = log.borrow();
        let mut expected = Vec::new();
        for event in std::iter::repeat_n("scan", scans).chain(["finish"]) {
            expected.extend(['a', 'b', 'c', 'd', 'e'].map(|name| (name, event)));
        }
        assert_eq!(*log, expected);
    }
}
