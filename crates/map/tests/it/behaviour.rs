//! What the rest of the product relies on the map for, in analytic scenes
//! whose geometry is worked out by hand.

use crate::common;
use crate::common::{Drive, cells_in, fraction, seed_mount};
use map::synth::{Hole, RangeNoise, Scene, SceneBox, table};
use map::{COST_FREE, Class, EvidenceKind, MapConfig, Robot};
use scan::{Mount, Pose2};

const SPEED: f64 = 0.5;

fn person_at(x: f64) -> SceneBox {
    SceneBox::solid([x, -0.2, 0.0], [x + 0.4, 0.2, 1.8])
}

#[test]
fn a_person_who_walked_away_is_cleared_within_a_few_scans() {
    // Standing still, 12° at 1.1 m: the scan plane meets a person 3.02 m
    // ahead at 1.1 − 3.02 tan 12° = 0.46 m. Once they have gone, the same
    // beams pass there on their way to the floor 5.175 m ahead.
    let mut drive = Drive::new(MapConfig::default(), seed_mount(), Pose2::default());
    let person = Scene {
        boxes: vec![person_at(3.02)],
        ..Scene::default()
    };
    drive.run(&person, 0.0, 10);
    let face = |d: &Drive| cells_in(d.grid(), (3.0, -0.18), (3.07, 0.18));
    assert!(
        fraction(&face(&drive), |c| c.is_lethal()) > 0.9,
        "the person is seen"
    );
    assert!(face(&drive).iter().all(|(_, c)| c.class == Class::Obstacle));

    // One or two beams cross each cell per scan, taking 0.08 off each time:
    // from 1.0 to below the threshold 0.5 in at most 7 scans (0.19 s).
    drive.run(&Scene::default(), 0.0, 7);
    let after = face(&drive);
    assert!(
        after
            .iter()
            .all(|(_, c)| !c.is_lethal() && c.class != Class::Obstacle),
        "{after:?}"
    );
    drive.run(&Scene::default(), 0.0, 7);
    assert!(face(&drive).iter().all(|(_, c)| c.spans().is_empty()));
}

#[test]
fn a_person_in_the_path_is_cleared_while_driving_on() {
    // Driving 1 m toward a person 4.02 m ahead, the scan plane meets them
    // from 1.1 − 4.02 tan 12° = 0.25 m up to 0.46 m: a thing standing on
    // the floor (no floor was seen in front of them). They walk away as the
    // robot stops: the beams pass over where they stood at 0.46 m, below
    // the top of what was seen, on their way to the floor.
    let mut drive = Drive::new(MapConfig::default(), seed_mount(), Pose2::default());
    let person = Scene {
        boxes: vec![person_at(4.02)],
        ..Scene::default()
    };
    drive.run(&person, SPEED, Drive::scans_for(1.0, SPEED));
    let feet = |d: &Drive| cells_in(d.grid(), (4.0, -0.18), (4.07, 0.18));
    assert!(fraction(&feet(&drive), |c| c.is_lethal()) > 0.9);
    // Stop, so that the beams keep passing where they stood.
    drive.run(&Scene::default(), 0.0, 7);
    assert!(
        feet(&drive).iter().all(|(_, c)| !c.is_lethal()),
        "{:?}",
        feet(&drive)
    );
}

fn table_scene() -> Scene {
    // A table top 0.72–0.75 m, x 4.0–4.8, y −0.6–0.6, on four legs.
    Scene {
        boxes: table(4.0, -0.6, 0.8, 1.2, 0.75).to_vec(),
        ..Scene::default()
    }
}

/// Drives from x = −1.5 (the floor line 5.175 m ahead sweeps the floor
/// under the table first) to x = 3.0 (the scan plane crosses 0.75 m at
/// 0.35 / tan 12° = 1.65 m ahead, so the top's hit line has swept 4.0–4.65).
fn drive_up_to_the_table(robot: Robot) -> Drive {
    let config = MapConfig {
        robot,
        ..MapConfig::default()
    };
    let mut drive = Drive::new(config, seed_mount(), Pose2::new(-1.5, 0.0, 0.0));
    drive.run(&table_scene(), SPEED, Drive::scans_for(4.5, SPEED));
    drive
}

fn table_top(drive: &Drive) -> Vec<(map::CellIndex, map::Cell)> {
    // Inside the top, clear of the legs' cells, within what the hit line swept.
    cells_in(drive.grid(), (4.1, -0.5), (4.6, 0.5))
}

#[test]
fn a_table_top_with_floor_beneath_is_an_overhang_a_low_robot_fits_under() {
    let low = drive_up_to_the_table(Robot {
        height_m: 0.65,
        step_height_m: 0.05,
        ..Robot::default()
    });
    let top = table_top(&low);
    assert!(
        fraction(&top, |c| c.class == Class::Overhang) > 0.9,
        "{:?}",
        top[0]
    );
    assert!(fraction(&top, |c| c.cost == COST_FREE) > 0.9);
    let overhang = top
        .iter()
        .find(|(_, c)| c.class == Class::Overhang)
        .unwrap()
        .1;
    assert!(
        (overhang.clearance_m - 0.75).abs() < 0.01,
        "{}",
        overhang.clearance_m
    );
    assert!((overhang.elevation_max_m - 0.75).abs() < 0.01);
    assert_eq!(overhang.provenance.evidence, EvidenceKind::Return);
    // The legs stand on the floor: lethal whatever the robot's height.
    let leg = cells_in(low.grid(), (4.0, -0.6), (4.05, -0.55));
    assert!(
        leg.iter()
            .any(|(_, c)| c.class == Class::Obstacle && c.is_lethal()),
        "{leg:?}"
    );
}

#[test]
fn a_table_top_is_lethal_for_a_robot_taller_than_its_clearance() {
    let tall = drive_up_to_the_table(Robot::default());
    let top = table_top(&tall);
    assert!(fraction(&top, |c| c.class == Class::Overhang) > 0.9);
    assert!(fraction(&top, |c| c.is_lethal()) > 0.9);
}

#[test]
fn the_floor_before_and_beside_the_table_stays_free() {
    let drive = drive_up_to_the_table(Robot::default());
    // From x = −1.5 the floor line started 3.675 m ahead: the floor from
    // there to the table was seen; nearer, it was only passed over.
    let aisle = cells_in(drive.grid(), (3.7, -1.0), (3.95, 1.0));
    assert!(aisle.iter().all(|(_, c)| !c.is_lethal()));
    assert!(fraction(&aisle, |c| c.class == Class::Floor) > 0.95);
    // Beside the table, what was seen is floor; the top's shadow is unknown.
    let beside = cells_in(drive.grid(), (3.7, 0.65), (7.0, 1.0));
    assert!(
        beside
            .iter()
            .all(|(_, c)| matches!(c.class, Class::Floor | Class::Unknown))
    );
    assert!(fraction(&beside, |c| c.class == Class::Floor) > 0.6);
    let passed = cells_in(drive.grid(), (-1.0, -1.0), (3.6, 1.0));
    assert!(passed.iter().all(|(_, c)| !c.is_lethal()));
}

#[test]
fn a_ledge_is_marked_drop_off_where_the_floor_should_have_been() {
    // The floor ends at x = 4; below it, a floor 0.3 m down. Driving from 0
    // to 1.5 m, the floor line (5.175 m ahead) sweeps x 5.2–6.7: the beams
    // crossing z = 0 there land 0.3 m down (the centre one at
    // 1.4 / sin 12° = 6.7 m, within range; far side beams find nothing).
    let scene = Scene {
        holes: vec![Hole {
            min: [4.0, -3.0],
            max: [12.0, 3.0],
            depth_m: 0.3,
        }],
        ..Scene::default()
    };
    let mut drive = Drive::new(MapConfig::default(), seed_mount(), Pose2::default());
    drive.run(&scene, SPEED, Drive::scans_for(1.5, SPEED));
    let beyond = cells_in(drive.grid(), (5.3, -1.0), (6.5, 1.0));
    assert!(fraction(&beyond, |c| c.class == Class::DropOff && c.is_lethal()) > 0.9);
    let grid = drive.grid();
    let d = grid.get(grid.cell_of(5.5, 0.0)).unwrap();
    assert_eq!(d.provenance.evidence, EvidenceKind::BelowFloor);
    assert!((d.provenance.sensed_height_m + 0.3).abs() < 0.01);
    // The floor before the ledge is not.
    let before = cells_in(drive.grid(), (0.0, -1.0), (3.9, 1.0));
    assert!(before.iter().all(|(_, c)| c.class != Class::DropOff));
}

#[test]
fn a_deep_hole_that_returns_nothing_is_a_drop_off_too() {
    // 20 m deep: the beams find nothing within 8.183 m, although the floor
    // should have returned at 1.1 / sin 12° = 5.29 m.
    let scene = Scene {
        holes: vec![Hole {
            min: [4.0, -3.0],
            max: [12.0, 3.0],
            depth_m: 20.0,
        }],
        ..Scene::default()
    };
    let mut drive = Drive::new(MapConfig::default(), seed_mount(), Pose2::default());
    drive.run(&scene, SPEED, Drive::scans_for(1.0, SPEED));
    let beyond = cells_in(drive.grid(), (5.3, -0.8), (6.1, 0.8));
    assert!(fraction(&beyond, |c| c.class == Class::DropOff) > 0.9);
    let d = beyond
        .iter()
        .find(|(_, c)| c.class == Class::DropOff)
        .unwrap()
        .1;
    assert_eq!(d.provenance.evidence, EvidenceKind::NoEchoFloorMissing);
}

#[test]
fn a_flat_floor_makes_no_drop_offs_with_the_lms200s_noise_and_bias() {
    // σ = 5 mm, systematic ±15 mm (the LMS 200's mm mode), at the seed's
    // 12° and at a steep 40° (where range error moves the point the most
    // in height: 15 mm · sin 40° ≈ 10 mm).
    for tilt_deg in [12.0, 40.0] {
        for bias_m in [0.015, -0.015] {
            let scene = Scene {
                noise: RangeNoise {
                    bias_m,
                    sigma_m: 0.005,
                },
                seed: 7,
                ..Scene::default()
            };
            let mount = Mount::from_tilt_height_deg(tilt_deg, 1.1).unwrap();
            let mut drive = Drive::new(MapConfig::default(), mount, Pose2::default());
            drive.run(&scene, SPEED, Drive::scans_for(2.0, SPEED));
            let grid = drive.grid();
            let known = grid.cells().filter(|(_, c)| c.is_known()).count();
            assert!(known > 1000, "the floor is seen ({known} cells)");
            let bad: Vec<_> = grid
                .cells()
                .filter(|(_, c)| c.class != Class::Floor && c.is_known())
                .collect();
            assert!(
                bad.is_empty(),
                "tilt {tilt_deg}, bias {bias_m}: {:?}",
                &bad[..bad.len().min(3)]
            );
        }
    }
}

fn pane(returns_one_in: u32) -> Scene {
    Scene {
        boxes: vec![SceneBox {
            returns_one_in,
            ..SceneBox::solid([3.02, -1.0, 0.0], [3.03, 1.0, 2.0])
        }],
        seed: 11,
        ..Scene::default()
    }
}

fn glass_lethal_fraction(returns_one_in: u32, moving: bool) -> f64 {
    let (start, speed, scans) = if moving {
        (
            Pose2::new(-2.0, 0.0, 0.0),
            SPEED,
            Drive::scans_for(3.5, SPEED),
        )
    } else {
        (Pose2::default(), 0.0, 40)
    };
    let mut drive = Drive::new(MapConfig::default(), seed_mount(), start);
    drive.run(&pane(returns_one_in), speed, scans);
    let glass = cells_in(drive.grid(), (3.0, -0.9), (3.05, 0.9));
    fraction(&glass, |c| c.is_lethal())
}

#[test]
fn glass_that_returns_one_beam_in_three_accumulates_as_an_obstacle() {
    // Each cell of the pane sees one or two beams a scan, each returning
    // with probability 1/3: the confidence drifts up by 0.3/3 − 0.08·2/3
    // per beam, a random walk that spends most of its time at the top.
    assert!(glass_lethal_fraction(3, false) > 0.75);
    assert!(glass_lethal_fraction(3, true) > 0.85);
}

#[test]
fn glass_that_returns_one_beam_in_ten_does_not() {
    // Below the break-even fraction fall / (rise + fall) = 0.21.
    assert!(glass_lethal_fraction(10, false) < 0.35);
    assert!(glass_lethal_fraction(10, true) < 0.35);
}

#[test]
fn a_wall_seen_while_turning_fast_lands_on_the_wall() {
    // A wall across the path 3.02 m ahead, the vehicle turning at 6 rad/s:
    // over one 26.64 ms scan it turns 9°. Fused with one pose per scan the
    // wall would smear over 3 · sin 9° ≈ 0.47 m; with each beam's own pose
    // every lethal cell lies on the wall's face.
    let scene = Scene {
        boxes: vec![SceneBox::solid([3.02, -5.0, 0.0], [3.5, 5.0, 2.0])],
        ..Scene::default()
    };
    let mount = Mount::from_tilt_height_deg(0.0, 0.5).unwrap();
    let mut mapper = map::Mapper::new(MapConfig::default(), mount).unwrap();
    let dt = common::VARIANT.scan_duration_s();
    for i in 0..4u64 {
        let t0 = i as f64 * dt;
        let motion = scan::Motion {
            start: scan::StampedPose {
                t_s: t0,
                pose: Pose2::new(0.0, 0.0, -0.3 + 6.0 * t0),
            },
            end: scan::StampedPose {
                t_s: t0 + dt,
                pose: Pose2::new(0.0, 0.0, -0.3 + 6.0 * (t0 + dt)),
            },
        };
        let scan = scene.scan(common::VARIANT, scan::Units::Mm, &mount, motion, i, t0);
        mapper.integrate(&scan);
    }
    let grid = mapper.grid();
    let lethal: Vec<_> = grid.cells().filter(|(_, c)| c.is_lethal()).collect();
    assert!(lethal.len() > 50);
    for (c, _) in lethal {
        let (x, _) = grid.cell_center(c);
        assert!(
            (3.0..3.05).contains(&x),
            "lethal cell off the wall at x = {x}"
        );
    }
}

/// Drives the seed mount from x = −3 to x = 0.5 over a coat stand's base:
/// a 0.4 × 0.4 m plate 3.5 cm high at x 3.8–4.2, with a robot that steps
/// `step_height_m`; the known cells of the plate's top, clear of its edges.
fn coat_stand_base(step_height_m: f64) -> Vec<(map::CellIndex, map::Cell)> {
    let scene = Scene {
        boxes: vec![SceneBox::solid([3.8, -0.2, 0.0], [4.2, 0.2, 0.035])],
        ..Scene::default()
    };
    let config = MapConfig {
        robot: Robot {
            step_height_m,
            ..Robot::default()
        },
        ..MapConfig::default()
    };
    let mut drive = Drive::new(config, seed_mount(), Pose2::new(-3.0, 0.0, 0.0));
    drive.run(&scene, SPEED, Drive::scans_for(3.5, SPEED));
    cells_in(drive.grid(), (3.85, -0.15), (4.15, 0.15))
        .into_iter()
        .filter(|(_, c)| c.is_known())
        .collect()
}

#[test]
fn a_base_taller_than_the_robot_s_step_is_in_its_way_though_within_the_floor_tolerance() {
    // 3.5 cm is within the 4 cm floor tolerance, but above a 3 cm step:
    // the tolerance follows the robot's step, so the plate is no floor.
    let low = coat_stand_base(0.03);
    assert!(low.len() > 20, "{} cells", low.len());
    let lethal = fraction(&low, |c| c.is_lethal());
    assert!(lethal > 0.9, "{lethal}");
    // A robot that steps 5 cm rolls over it: floor.
    let high = coat_stand_base(0.05);
    assert!(fraction(&high, |c| c.class == Class::Floor && !c.is_lethal()) > 0.9);
}
