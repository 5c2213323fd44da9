//! The analytic columns against the simulator: scans of the bare floor of
//! `worlds/empty.toml`, cast by rapier, from a robot standing at the origin.

use std::path::Path;

use nalgebra::Point3;
use scan::{
    HitTruth, Mount, Pose2, Reading, Scan, ScanSource, Units, Variant, beam_direction_sensor,
};
use scenario::RobotSpec;
use sim::{Drive, EchoModel, LaserConfig, NoiseModel, OdometryModel, SimSource};
use sweep::{blind_zone_m, lookahead_m};
use world::World;

const VARIANT: Variant = Variant::FOV180_RES05;

fn robot() -> RobotSpec {
    RobotSpec {
        length_m: 0.6,
        width_m: 0.5,
        footprint_offset_m: 0.0,
        height_m: 1.6,
        step_height_m: 0.03,
        reaction_time_s: 0.5,
        braking_mps2: 0.5,
        accel_mps2: 0.5,
        ..RobotSpec::default()
    }
}

fn empty_world() -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../worlds/empty.toml");
    World::load(&path).expect("worlds/empty.toml loads")
}

/// The floor points of one noise-free scan from a robot at the origin,
/// heading +x: (beam index, world point) of every beam whose echo the
/// ground truth says came from the floor.
fn floor_echoes(world: &World, mount: Mount) -> (Vec<(usize, Point3<f64>)>, Point3<f64>) {
    // The analytic columns are the beams' geometry: thin rays, answered
    // as at normal incidence (the real beam's echoes fade before the
    // geometric reach on a grazed floor).
    let mut laser = LaserConfig::new(VARIANT, Units::Mm, mount, 1);
    laser.noise = NoiseModel::off();
    laser.echo = EchoModel::IDEAL;
    let drive = Drive::stationary(Pose2::default());
    let mut source = SimSource::new(
        world.clone(),
        laser,
        drive,
        OdometryModel::default(),
        Some(0.0),
    );
    let mut scan = Scan::with_variant(VARIANT, Units::Mm);
    assert!(source.next_scan(&mut scan).unwrap());
    let sensor = source.laser().sensor_pose(&Pose2::default());
    let echoes = scan
        .beams
        .iter()
        .zip(&scan.truth)
        .enumerate()
        .filter_map(|(i, (beam, truth))| match (beam.reading, truth.hit) {
            (Reading::Range(r), HitTruth::Floor) => Some((
                i,
                sensor * Point3::from(beam_direction_sensor(beam.angle_rad) * r),
            )),
            _ => None,
        })
        .collect();
    (echoes, sensor * Point3::origin())
}

fn centre_index() -> usize {
    (0..VARIANT.values())
        .find(|&i| (VARIANT.angle_deg(i) - 90.0).abs() < 1e-9)
        .expect("the 180° field has a 90° beam")
}

fn mounts() -> Vec<Mount> {
    let mut mounts = Vec::new();
    for tilt_deg in [0.0, 3.0, 6.0, 10.0, 12.0, 20.0, 35.0, 60.0] {
        for height_m in [0.3, 0.5, 1.1, 1.5] {
            for forward_m in [0.0, 0.3] {
                mounts.push(Mount {
                    forward_m,
                    ..Mount::from_tilt_height_deg(tilt_deg, height_m).unwrap()
                });
            }
        }
    }
    mounts
}

#[test]
fn the_lookahead_is_where_the_simulated_centre_beam_meets_the_floor() {
    let world = empty_world();
    let max_range = Units::Mm.max_range_m();
    let mut with_floor = 0;
    for mount in mounts() {
        let (echoes, sensor) = floor_echoes(&world, mount);
        let centre = echoes.iter().find(|(i, _)| *i == centre_index());
        match (lookahead_m(&mount, max_range), centre) {
            (Some(analytic), Some((_, hit))) => {
                let simulated = (hit.x - sensor.x).hypot(hit.y - sensor.y);
                // Ranges come in 1 mm steps.
                assert!(
                    (simulated - analytic).abs() < 1.5e-3,
                    "{mount:?}: simulated {simulated}, analytic {analytic}"
                );
                with_floor += 1;
            }
            (None, None) => {}
            (analytic, simulated) => {
                panic!("{mount:?}: analytic {analytic:?}, simulated {simulated:?}")
            }
        }
    }
    // Level mounts and the shallow 3° and 6° ones at height see no floor
    // ahead; the others do.
    assert!(with_floor >= 40, "{with_floor}");
}

#[test]
fn the_blind_zone_ends_where_the_simulated_beams_first_reach_the_floor_in_the_robot_s_lane() {
    let world = empty_world();
    let max_range = Units::Mm.max_range_m();
    let robot = robot();
    let front = robot.footprint_offset_m + robot.length_m / 2.0;
    for mount in mounts() {
        let (echoes, _) = floor_echoes(&world, mount);
        let farthest_in_lane = echoes
            .iter()
            .filter(|(_, p)| p.y.abs() <= robot.width_m / 2.0)
            .map(|(_, p)| p.x)
            .reduce(f64::max);
        let analytic = blind_zone_m(&mount, VARIANT, max_range, &robot);
        match (analytic, farthest_in_lane) {
            (Some(a), Some(x)) => {
                let simulated = (x - front).max(0.0);
                assert!(
                    (a - simulated).abs() < 1.5e-3,
                    "{mount:?}: analytic {a}, simulated {simulated}"
                );
            }
            (None, None) => {}
            (a, s) => panic!("{mount:?}: analytic {a:?}, simulated {s:?}"),
        }
    }
}

#[test]
fn worked_by_hand_twelve_degrees_at_1_1_m_sees_the_floor_5_175_m_ahead() {
    // tan 12° = 0.212557; 1.1 / 0.212557 = 5.1751 m. The sensor sits at
    // the front edge (0.3 m ahead of a 0.6 m robot's centre), so the blind
    // zone is the same 5.175 m.
    let mount = Mount {
        forward_m: 0.3,
        ..Mount::from_tilt_height_deg(12.0, 1.1).unwrap()
    };
    let lookahead = lookahead_m(&mount, 8.183).unwrap();
    let blind = blind_zone_m(&mount, VARIANT, 8.183, &robot()).unwrap();
    assert!((lookahead - 5.1751).abs() < 1e-4, "{lookahead}");
    assert!((blind - 5.1751).abs() < 1e-4, "{blind}");
}
