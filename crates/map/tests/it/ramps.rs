//! Floors that rise: a ramp built of thin steps (4 mm each over 5 cm, a
//! 1:12.5 slope) seen from its foot is floor, not an obstacle; the same
//! shape too steep for the robot, and a box, are lethal.

use crate::common::{Drive, cells_in, fraction, seed_mount};
use map::synth::{Scene, SceneBox};
use map::{Class, MapConfig, Robot};
use scan::Pose2;

const SPEED: f64 = 0.5;

/// Steps 5 cm long rising `rise_m` each, from x = 3 to x = 6, 1.6 m wide:
/// a ramp of slope `rise_m / 0.05`.
fn ramp(rise_m: f64) -> Scene {
    let boxes = (0..60)
        .map(|k| {
            let x = 3.0 + 0.05 * f64::from(k);
            SceneBox::solid([x, -0.8, 0.0], [x + 0.05, 0.8, rise_m * f64::from(k + 1)])
        })
        .collect();
    Scene {
        boxes,
        ..Scene::default()
    }
}

/// Drives the seed mount (12° at 1.1 m) from x = −3 to x = 0.5 towards the
/// scene with a robot of this steepest slope: the scan plane sweeps the
/// floor from 2.2 m to 5.7 m and meets 0.24 m (the ramp's top) 4.05 m
/// ahead.
fn mapped(scene: &Scene, max_slope_deg: f64) -> Drive {
    let config = MapConfig {
        robot: Robot {
            max_slope_deg,
            ..Robot::default()
        },
        ..MapConfig::default()
    };
    let mut drive = Drive::new(config, seed_mount(), Pose2::new(-3.0, 0.0, 0.0));
    drive.run(scene, SPEED, Drive::scans_for(3.5, SPEED));
    drive
}

/// The ramp's surface from its first tenth to its top, clear of its sides.
fn surface(drive: &Drive) -> Vec<(map::CellIndex, map::Cell)> {
    cells_in(drive.grid(), (3.3, -0.6), (5.9, 0.6))
        .into_iter()
        .filter(|(_, c)| c.is_known())
        .collect()
}

#[test]
fn a_ramp_the_robot_climbs_is_floor_at_its_own_height() {
    // 4 mm over 5 cm: 4.6°, within the default 6°.
    let drive = mapped(&ramp(0.004), 6.0);
    let cells = surface(&drive);
    assert!(cells.len() > 500, "{} cells seen", cells.len());
    assert!(fraction(&cells, |c| c.class == Class::Floor) > 0.95);
    assert!(fraction(&cells, |c| !c.is_lethal()) > 0.95);
    // Each cell's raised floor is the step's top under it, to a couple of
    // centimetres (the range noise and the step within the cell).
    for (index, cell) in &cells {
        let (x, _) = drive.grid().cell_center(*index);
        let step_top = 0.004 * ((x - 3.0) / 0.05).floor().max(0.0) + 0.004;
        if let Some(level) = cell.raised_floor_m() {
            assert!(
                (f64::from(level) - step_top).abs() < 0.02,
                "{x}: {level} against {step_top}"
            );
        }
    }
}

#[test]
fn the_same_ramp_is_an_obstacle_to_a_robot_that_climbs_less() {
    let beyond_its_foot = |drive: &Drive| -> Vec<_> {
        surface(drive)
            .into_iter()
            .filter(|(i, _)| drive.grid().cell_center(*i).0 > 3.6)
            .collect()
    };
    // A robot that climbs 1°: the ramp's 4.6° is steeper by more than the
    // 2.9° the noise of two surfaces 0.2 m apart (1 cm) could make of it:
    // lethal, but for the last two columns the scan line reached, read
    // over one side only (0.1 m, within the noise): costly, every cell.
    let one = mapped(&ramp(0.004), 1.0);
    let cells = beyond_its_foot(&one);
    let lethal = fraction(&cells, |c| c.is_lethal());
    assert!(lethal > 0.9, "{lethal}");
    let costly = fraction(&cells, |c| c.cost >= map::COST_LETHAL - 1);
    assert!(costly > 0.99, "{costly}");
    // One that climbs 2°: steeper, but within that noise: not lethal, but
    // costly (a planner goes round it if it can).
    let two = mapped(&ramp(0.004), 2.0);
    let cells = beyond_its_foot(&two);
    let costly = fraction(&cells, |c| c.cost >= map::COST_LETHAL - 1);
    assert!(costly > 0.95, "{costly}");
}

#[test]
fn a_box_on_the_floor_stays_an_obstacle() {
    // A box 0.2 m high is no floor however flat its top.
    let scene = Scene {
        boxes: vec![SceneBox::solid([3.0, -0.8, 0.0], [4.0, 0.8, 0.2])],
        ..Scene::default()
    };
    let drive = mapped(&scene, 6.0);
    let top = cells_in(drive.grid(), (3.0, -0.7), (4.0, 0.7));
    let known: Vec<_> = top.into_iter().filter(|(_, c)| c.is_known()).collect();
    assert!(fraction(&known, |c| c.is_lethal()) > 0.95);
    assert!(known.iter().all(|(_, c)| c.raised_floor_m().is_none()));
}
