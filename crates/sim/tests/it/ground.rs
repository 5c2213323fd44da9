//! A vehicle on floors that slope: its stance follows the floor under its
//! wheels, and its scanner sees the ramp it stands on as it would a flat
//! floor. Every number is worked out by hand from the world's ramp.

use std::path::Path;

use scan::{Mount, Pose2, Scan, ScanSource, Units, Variant};
use sim::{
    Drive, EchoModel, Ground, LaserConfig, NoiseModel, OdometryModel, SceneWorld, SimSource,
};
use world::World;

/// A 1:12 ramp (0.5 m over 6 m) from x = 4 to x = 10, rising toward +x,
/// 6 m wide, on a ground floor 30 × 20 m.
const RAMP: &str = r#"
[[floor]]
bounds = { min = [-5, -10], max = [25, 10] }

[[floor]]
id = "ramp"
polygon = [[4, -3], [10, -3], [10, 3], [4, 3]]
rise_m = 0.5
run_m = 6
"#;

fn ramp() -> World {
    World::parse(RAMP, Path::new("ramp.toml")).unwrap()
}

/// A robot 0.6 m long and 0.5 m wide, its footprint's centre 0.1 m ahead
/// of its reference point.
fn ground(world: &World) -> Ground {
    Ground::new(world.floor().clone(), 0.6, 0.5, 0.1)
}

#[test]
fn on_the_ramp_the_body_pitches_up_by_the_slope_and_rises_with_it() {
    let w = ramp();
    let g = ground(&w);
    let slope = (0.5f64 / 6.0).atan();
    let up = g.stance(Pose2::new(7.0, 0.0, 0.0));
    // Nose up is negative pitch (REP 103); the reference point at x = 7 is
    // 3/6 of the way up.
    assert!((up.attitude.pitch_rad + slope).abs() < 1e-12, "{up:?}");
    assert!(up.attitude.roll_rad.abs() < 1e-12);
    assert!((up.z_m - 0.25).abs() < 1e-12);
    // Facing +y, across the slope: the left side (toward −x) is lower.
    let across = g.stance(Pose2::new(7.0, 0.0, std::f64::consts::FRAC_PI_2));
    assert!(across.attitude.pitch_rad.abs() < 1e-12);
    assert!(
        (across.attitude.roll_rad + slope).abs() < 1e-12,
        "{across:?}"
    );
    // Level on the ground floor, and at the foot with its front wheels on
    // the ramp: front 0.4 m ahead at x = 4.2 (1/60 m up), rear level.
    let flat = g.stance(Pose2::new(0.0, 0.0, 0.0));
    assert_eq!((flat.z_m, flat.attitude.pitch_rad), (0.0, 0.0));
    let foot = g.stance(Pose2::new(3.8, 0.0, 0.0));
    let front: f64 = 0.2 * 0.5 / 6.0;
    assert!((foot.attitude.pitch_rad + (front / 0.6).atan()).abs() < 1e-12);
}

fn laser(tilt_deg: f64, height_m: f64) -> LaserConfig {
    let mount = Mount::from_tilt_height_deg(tilt_deg, height_m).unwrap();
    let mut config = LaserConfig::new(Variant::FOV180_RES1, Units::Mm, mount, 1);
    config.noise = NoiseModel::off();
    config.echo = EchoModel::IDEAL;
    config
}

fn centre_range(world: World, ground: Option<Ground>, pose: Pose2) -> f64 {
    let config = laser(20.0, 0.5);
    let mut source = SimSource::new(
        SceneWorld::new(world),
        config,
        Drive::stationary(pose),
        OdometryModel::default(),
        None,
    )
    .with_ground(ground);
    let mut scan = Scan::with_variant(config.variant, config.units);
    source.next_scan(&mut scan).unwrap();
    scan.beams[90].reading.range_m().unwrap()
}

#[test]
fn a_scanner_on_the_ramp_sees_the_ramp_ahead_as_a_flat_floor_and_a_level_one_does_not() {
    // 0.5 m up, 20° down: on any plane it stands on, the centre beam
    // meets that plane at 0.5 / sin 20° = 1.462 m (its foot 1.37 m ahead,
    // still on the ramp).
    let expected = 0.5 / 20f64.to_radians().sin();
    let w = ramp();
    let g = ground(&w);
    let on_ramp = centre_range(w.clone(), Some(g), Pose2::new(6.0, 0.0, 0.0));
    assert!(
        (on_ramp - expected).abs() < 0.001,
        "{on_ramp} against {expected}"
    );
    // A body held level at z = 0 in the ramp (no ground) sees the ramp
    // rise into its beam: the beam from (6, 0.5) at 20° down meets
    // z = (x − 4)/12 where 0.5 − t sin 20° = (2 + t cos 20°)/12.
    let (s, c) = (20f64.to_radians().sin(), 20f64.to_radians().cos());
    let t = (0.5 - 2.0 / 12.0) / (s + c / 12.0);
    let level = centre_range(w, None, Pose2::new(6.0, 0.0, 0.0));
    assert!((level - t).abs() < 0.001, "{level} against {t}");
}
