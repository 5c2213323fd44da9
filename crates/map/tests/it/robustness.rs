//! Whatever a broken source sends, the mapper neither panics nor grows,
//! and its layers stay consistent.

use crate::common;
use map::synth::{Scene, SceneBox};
use map::{COST_LETHAL, COST_UNKNOWN, Class, MapConfig, Mapper};
use proptest::prelude::*;
use scan::{Beam, Motion, Mount, Pose2, Reading, Scan, StampedPose, Units, Variant};

fn small_config() -> MapConfig {
    MapConfig {
        resolution_m: 0.1,
        size_m: 4.0,
        ..MapConfig::default()
    }
}

fn wild_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -20.0..20.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::MAX),
        1 => Just(f64::MIN_POSITIVE),
        2 => any::<f64>(),
    ]
}

fn reading() -> impl Strategy<Value = Reading> {
    prop_oneof![
        4 => wild_f64().prop_map(Reading::Range),
        1 => Just(Reading::NoEcho),
        1 => Just(Reading::Dazzled),
        1 => Just(Reading::Invalid),
    ]
}

fn pose() -> impl Strategy<Value = StampedPose> {
    (wild_f64(), wild_f64(), wild_f64(), wild_f64()).prop_map(|(t_s, x, y, yaw)| StampedPose {
        t_s,
        pose: Pose2::new(x, y, yaw),
    })
}

fn wild_scan() -> impl Strategy<Value = Scan> {
    let beams = prop::collection::vec((wild_f64(), wild_f64(), reading()), 0..60);
    (beams, pose(), pose(), any::<bool>(), any::<u64>()).prop_map(
        |(beams, start, end, cm, index)| {
            let units = if cm { Units::Cm } else { Units::Mm };
            let mut scan = Scan::with_variant(Variant::FOV180_RES1, units);
            scan.reset(index, Variant::FOV180_RES1, units, start.t_s);
            scan.motion = Motion { start, end };
            scan.beams = beams
                .into_iter()
                .map(|(angle_rad, t_s, reading)| Beam {
                    angle_rad,
                    t_s,
                    reading,
                })
                .collect();
            scan
        },
    )
}

/// The layers agree with each other in every cell.
fn assert_consistent(mapper: &Mapper) {
    let max = mapper.config().sensor.max_confidence as f32;
    let grid = mapper.grid();
    let n = grid.cells_per_side();
    assert_eq!(grid.capacity(), n * n, "storage never grows");
    assert_eq!(grid.cells().count(), n * n);
    for (c, cell) in grid.cells() {
        assert_eq!(
            cell.class == Class::Unknown,
            cell.cost == COST_UNKNOWN,
            "{c:?} {cell:?}"
        );
        assert!(cell.class != Class::DropOff || cell.cost == COST_LETHAL);
        assert!((0.0..=max).contains(&cell.confidence), "{cell:?}");
        assert!(cell.spans().len() <= map::MAX_SPANS);
        for s in cell.spans() {
            assert!(
                s.lo_m <= s.hi_m && s.confidence > 0.0 && s.confidence <= max,
                "{s:?}"
            );
        }
        assert!(cell.clearance_m >= 0.0);
        assert!(!cell.last_seen_s.is_nan());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn any_scans_at_all_are_survived(
        tilt_deg in -60.0..60.0f64,
        height in 0.05..3.0f64,
        scans in prop::collection::vec(wild_scan(), 1..6),
    ) {
        let mount = Mount::from_tilt_height_deg(tilt_deg, height).unwrap();
        let mut mapper = Mapper::new(small_config(), mount).unwrap();
        for scan in &scans {
            let stats = mapper.integrate(scan);
            prop_assert_eq!(stats.beams, scan.beams.len());
            prop_assert_eq!(stats.fused() + stats.rejected, stats.beams);
        }
        assert_consistent(&mapper);
    }
}

#[test]
fn an_empty_scan_changes_nothing_but_the_window() {
    let mut mapper = Mapper::new(small_config(), common::seed_mount()).unwrap();
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    scan.motion = Motion::stationary(Pose2::new(1.0, 2.0, 0.3), 0.0);
    let stats = mapper.integrate(&scan);
    assert_eq!(stats.fused() + stats.rejected + stats.cells_traversed, 0);
    assert_eq!(mapper.grid().centre(), mapper.grid().cell_of(1.0, 2.0));
    assert!(mapper.grid().cells().all(|(_, c)| !c.is_known()));
}

#[test]
fn unusable_beams_are_counted_and_change_nothing() {
    let mut mapper = Mapper::new(small_config(), common::seed_mount()).unwrap();
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
    scan.motion = Motion::stationary(Pose2::default(), 0.0);
    let beam = |angle_rad, t_s, reading| Beam {
        angle_rad,
        t_s,
        reading,
    };
    scan.beams = vec![
        beam(1.0, 0.0, Reading::Dazzled),
        beam(1.0, 0.0, Reading::Invalid),
        beam(1.0, 0.0, Reading::Range(f64::NAN)),
        beam(1.0, 0.0, Reading::Range(f64::INFINITY)),
        beam(1.0, 0.0, Reading::Range(-1.0)),
        beam(1.0, 0.0, Reading::Range(0.0)),
        beam(f64::NAN, 0.0, Reading::Range(2.0)),
        beam(1.0, f64::NAN, Reading::Range(2.0)),
    ];
    let stats = mapper.integrate(&scan);
    assert_eq!(stats.rejected, 8);
    assert!(mapper.grid().cells().all(|(_, c)| !c.is_known()));
    // A pose that is not finite makes every beam unusable.
    scan.beams = vec![beam(1.0, 0.0, Reading::Range(2.0))];
    scan.motion = Motion::stationary(Pose2::new(f64::NAN, 0.0, 0.0), 0.0);
    assert_eq!(mapper.integrate(&scan).rejected, 1);
}

#[test]
fn beams_out_of_time_order_each_take_their_own_pose() {
    // A wall 3.02 m ahead of a vehicle turning fast; the beams handed over
    // in reverse order land on the wall all the same.
    let scene = Scene {
        boxes: vec![SceneBox::solid([3.02, -5.0, 0.0], [3.5, 5.0, 2.0])],
        ..Scene::default()
    };
    let mount = Mount::from_tilt_height_deg(0.0, 0.5).unwrap();
    let mut mapper = Mapper::new(MapConfig::default(), mount).unwrap();
    let dt = common::VARIANT.scan_duration_s();
    for i in 0..3u64 {
        let t0 = i as f64 * dt;
        let at = |t: f64| StampedPose {
            t_s: t,
            pose: Pose2::new(0.0, 0.0, -0.3 + 6.0 * t),
        };
        let motion = Motion {
            start: at(t0),
            end: at(t0 + dt),
        };
        let mut scan = scene.scan(common::VARIANT, Units::Mm, &mount, motion, i, t0);
        scan.beams.reverse();
        mapper.integrate(&scan);
    }
    let grid = mapper.grid();
    let lethal: Vec<_> = grid.cells().filter(|(_, c)| c.is_lethal()).collect();
    assert!(lethal.len() > 50);
    assert!(
        lethal
            .iter()
            .all(|(c, _)| (3.0..3.05).contains(&grid.cell_center(*c).0))
    );
}

#[test]
fn a_pose_jump_larger_than_the_window_resets_everything_once() {
    let scene = Scene {
        boxes: vec![SceneBox::solid([1.52, -1.0, 0.0], [1.9, 1.0, 1.0])],
        ..Scene::default()
    };
    let mount = common::seed_mount();
    let mut mapper = Mapper::new(small_config(), mount).unwrap();
    let n = mapper.grid().cells_per_side();
    let scan_at = |x: f64, i: u64| {
        let motion = Motion::stationary(Pose2::new(x, 0.0, 0.0), i as f64);
        scene.scan(
            Variant::FOV180_RES05,
            Units::Mm,
            &mount,
            motion,
            i,
            i as f64,
        )
    };
    for i in 0..3 {
        mapper.integrate(&scan_at(0.0, i));
    }
    assert!(mapper.grid().cells().any(|(_, c)| c.is_lethal()));
    // 100 m on: every cell reset exactly once, and the box is forgotten.
    let stats = mapper.integrate(&scan_at(100.0, 3));
    assert_eq!(stats.cells_reset, n * n);
    assert!(mapper.grid().cells().all(|(_, c)| !c.is_lethal()));
    // Standing still resets nothing.
    assert_eq!(mapper.integrate(&scan_at(100.0, 4)).cells_reset, 0);
    // A pose absurdly far away is refused rather than scrolled to.
    let stats = mapper.integrate(&scan_at(1e12, 5));
    assert_eq!((stats.cells_reset, stats.rejected), (0, stats.beams));
    assert_consistent(&mapper);
    // Clearing forgets everything and keeps the window where it is.
    let centre = mapper.grid().centre();
    mapper.clear();
    assert_eq!(mapper.grid().centre(), centre);
    assert!(mapper.grid().cells().all(|(_, c)| !c.is_known()));
}

#[test]
fn bad_configurations_and_mounts_are_refused() {
    let mount = common::seed_mount();
    let bad = MapConfig {
        resolution_m: 0.0,
        ..MapConfig::default()
    };
    assert!(Mapper::new(bad, mount).is_err());
    let tilted = Mount {
        tilt_rad: 2.0,
        ..mount
    };
    let err = Mapper::new(MapConfig::default(), tilted).unwrap_err();
    assert!(err.to_string().contains("tilt"), "{err}");
}
