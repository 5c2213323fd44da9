//! The simulated LMS 200 against geometry worked out by hand, on analytic
//! scenes (independent of rapier).

use nalgebra::{Point3, Vector3};
use scan::{HitTruth, MIRROR_TURN_S, Mount, Pose2, Reading, Scan, ScanSource, Units, Variant};
use sim::{
    AnalyticScene, Body, Drive, EchoModel, GlassOptics, LaserConfig, Lms200Sim, NoiseModel,
    OdometryModel, Optics, Shape, SimSource, Sun,
};

const PAINT: Optics = Optics::matt(0.8);

fn floor_only() -> AnalyticScene {
    AnalyticScene {
        floor: Some(Optics::matt(0.5)),
        bodies: vec![],
    }
}

fn wall_box(x: f64, remission: f64) -> Body {
    Body {
        shape: Shape::Box {
            min: Point3::new(x, -20.0, 0.0),
            max: Point3::new(x + 0.2, 20.0, 3.0),
        },
        truth: HitTruth::Obstacle(0),
        optics: Optics::matt(remission),
    }
}

fn laser(
    variant: Variant,
    units: Units,
    tilt_deg: f64,
    height_m: f64,
    seed: u64,
    noise: bool,
) -> LaserConfig {
    let mount = Mount::from_tilt_height_deg(tilt_deg, height_m).unwrap();
    let mut config = LaserConfig::new(variant, units, mount, seed);
    if !noise {
        config.noise = NoiseModel::off();
    }
    config
}

fn one_scan(scene: AnalyticScene, config: LaserConfig, pose: Pose2) -> Scan {
    scan_at(scene, config, Drive::stationary(pose), 0)
}

fn scan_at(scene: AnalyticScene, config: LaserConfig, drive: Drive, skip: usize) -> Scan {
    let mut source = SimSource::new(scene, config, drive, OdometryModel::default(), None);
    let mut scan = Scan::with_variant(config.variant, config.units);
    for _ in 0..=skip {
        source.next_scan(&mut scan).unwrap();
    }
    scan
}

#[test]
fn on_a_bare_floor_each_beam_reads_h_over_sin_alpha_sin_theta_up_to_the_limit() {
    // Thin rays answered as at normal incidence: the geometry alone (the
    // echo's fall at grazing incidence is tested below).
    let (theta, h) = (12f64.to_radians(), 1.1);
    let mut config = laser(Variant::FOV180_RES05, Units::Mm, 12.0, h, 1, false);
    config.echo = EchoModel::IDEAL;
    let scan = one_scan(floor_only(), config, Pose2::default());
    assert_eq!(scan.beams.len(), 361);
    let mut echoes = 0;
    for (i, beam) in scan.beams.iter().enumerate() {
        let alpha = (i as f64 * 0.5).to_radians();
        assert!((beam.angle_rad - alpha).abs() < 1e-12);
        let expected = h / (alpha.sin() * theta.sin());
        match beam.reading {
            Reading::Range(r) => {
                echoes += 1;
                assert!(
                    (r - expected).abs() <= 0.0005 + 1e-9,
                    "beam {i}: {r} vs {expected}"
                );
            }
            Reading::NoEcho => assert!(
                alpha.sin() < 1e-9 || expected > 8.1825,
                "beam {i}: {expected}"
            ),
            other => panic!("beam {i}: {other:?}"),
        }
    }
    // sin α ≥ 1.1 / (8.183 · sin 12°) for α in about [40.3°, 139.7°]: 199 values.
    assert_eq!(echoes, 199);
    assert_eq!(scan.beams[180].reading, Reading::Range(5.291));
    assert!(
        scan.truth
            .iter()
            .filter(|t| t.hit == HitTruth::Floor)
            .count()
            >= 199
    );
}

#[test]
fn a_wall_ahead_of_a_horizontal_scanner_reads_d_over_sin_alpha() {
    let scene = AnalyticScene {
        floor: Some(PAINT),
        bodies: vec![wall_box(3.0, 0.8)],
    };
    // Thin rays: the exact range of each beam's line (the spot's own
    // ranges are tested below).
    let mut config = laser(Variant::FOV180_RES1, Units::Mm, 0.0, 0.5, 1, false);
    config.echo = EchoModel::IDEAL;
    let scan = one_scan(scene, config, Pose2::new(0.5, 0.0, 0.0));
    for (i, beam) in scan.beams.iter().enumerate().skip(30).take(121) {
        let alpha = (i as f64).to_radians();
        let expected = 2.5 / alpha.sin();
        let r = beam.reading.range_m().unwrap();
        assert!(
            (r - expected).abs() <= 0.0005 + 1e-9,
            "beam {i}: {r} vs {expected}"
        );
        assert_eq!(scan.truth[i].hit, HitTruth::Obstacle(0));
        assert!((scan.truth[i].range_m.unwrap() - expected).abs() < 1e-9);
    }
}

#[test]
fn a_thin_pole_between_whole_degrees_is_missed_at_1_degree_and_hit_at_a_quarter() {
    // A 2 cm pole 5 m out at 90.5°: the 1° beams at 90° and 91° pass 4.4 cm
    // either side of its axis; the 0.25° variant has a beam on it.
    let alpha = 90.5f64.to_radians();
    let (px, py) = (5.0 * alpha.sin(), -5.0 * alpha.cos());
    let scene = || AnalyticScene {
        floor: None,
        bodies: vec![Body {
            shape: Shape::Cylinder {
                x: px,
                y: py,
                radius: 0.01,
                z_min: 0.0,
                z_max: 2.0,
            },
            truth: HitTruth::Obstacle(9),
            optics: PAINT,
        }],
    };
    let hits = |variant| {
        let scan = one_scan(
            scene(),
            laser(variant, Units::Mm, 0.0, 1.0, 1, false),
            Pose2::default(),
        );
        scan.truth
            .iter()
            .filter(|t| t.hit == HitTruth::Obstacle(9))
            .count()
    };
    assert_eq!(hits(Variant::FOV180_RES1), 0);
    assert_eq!(hits(Variant::FOV100_RES1), 0);
    assert_eq!(hits(Variant::FOV100_RES025), 1);
    assert_eq!(hits(Variant::FOV180_RES05), 1);
}

#[test]
fn interlaced_values_carry_their_own_turn_times() {
    let scan = one_scan(
        floor_only(),
        laser(Variant::FOV100_RES025, Units::Mm, 12.0, 1.1, 1, false),
        Pose2::default(),
    );
    for (i, beam) in scan.beams.iter().enumerate() {
        let angle_deg = 40.0 + 0.25 * i as f64;
        let turn = (i % 4) as f64;
        let expected = (turn + angle_deg / 360.0) * MIRROR_TURN_S;
        assert!((beam.t_s - expected).abs() < 1e-12, "value {i}");
    }
    // Neighbours lie a whole turn apart in time, and a full scan takes 53.28 ms.
    assert!(
        (scan.beams[241].t_s - scan.beams[240].t_s - MIRROR_TURN_S * (1.0 + 0.25 / 360.0)).abs()
            < 1e-12
    );
    assert!(scan.beams.iter().all(|b| b.t_s < 4.0 * MIRROR_TURN_S));
}

#[test]
fn each_value_is_measured_from_the_pose_the_vehicle_had_at_its_own_time() {
    // Driving at 2 m/s towards a wall: the 90.5° value, measured one turn
    // after the 90° one, reads 2 m/s × 13.32 ms ≈ 26.6 mm shorter (less the
    // tiny 1/ sin 90.5° stretch).
    let scene = AnalyticScene {
        floor: None,
        bodies: vec![wall_box(6.0, 0.8)],
    };
    let drive = Drive::along(&[[0.0, 0.0], [4.0, 0.0]], 2.0, 1.0, None).unwrap();
    let config = laser(Variant::FOV180_RES05, Units::Mm, 0.0, 0.5, 1, false);
    let scan = scan_at(scene, config, drive.clone(), 3);
    let at = |i: usize| {
        let b = &scan.beams[i];
        let x = drive.pose_at(b.t_s).x;
        ((6.0 - x) / b.angle_rad.sin(), b.reading.range_m().unwrap())
    };
    for i in [179, 180, 181, 182] {
        let (expected, r) = at(i);
        assert!(
            (r - expected).abs() <= 0.0005 + 1e-9,
            "value {i}: {r} vs {expected}"
        );
    }
    let (r180, r181) = (at(180).1, at(181).1);
    assert!(((r180 - r181) - 0.0266).abs() < 0.0015, "{r180} {r181}");
}

#[test]
fn noise_has_sigma_5_mm_and_a_device_bias_that_does_not_average_out() {
    let config = laser(Variant::FOV180_RES05, Units::Mm, 12.0, 1.1, 42, true);
    let device = Lms200Sim::new(config);
    let mut source = SimSource::new(
        floor_only(),
        config,
        Drive::stationary(Pose2::default()),
        OdometryModel::default(),
        Some(1e9),
    );
    let mut scan = Scan::with_variant(config.variant, config.units);
    let true_centre = 1.1 / 12f64.to_radians().sin();
    let mut errors = Vec::new();
    let mut all_beam_errors = Vec::new();
    for _ in 0..4000 {
        source.next_scan(&mut scan).unwrap();
        errors.push(scan.beams[180].reading.range_m().unwrap() - true_centre);
        for (beam, truth) in scan.beams.iter().zip(&scan.truth) {
            if let (Some(r), Some(t)) = (beam.reading.range_m(), truth.range_m) {
                all_beam_errors.push(r - t);
            }
        }
    }
    let n = errors.len() as f64;
    let mean = errors.iter().sum::<f64>() / n;
    let sd = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
    // σ of one shot ≈ 5 mm (quantisation to 1 mm adds 0.29 mm in quadrature).
    assert!((sd - 0.005).abs() < 0.0004, "sd {sd}");
    // The mean of 4000 shots of one target converges on the device's
    // systematic error there, not on zero, and that stays within ±15 mm.
    let bias = device.systematic_error_m(true_centre);
    assert!(bias.abs() <= 0.015);
    assert!((mean - bias).abs() < 0.0005, "mean {mean} bias {bias}");
    let m = all_beam_errors.len() as f64;
    let overall = all_beam_errors.iter().sum::<f64>() / m;
    assert!(overall.abs() <= 0.015, "{overall}");
    // Another device (seed) errs differently.
    let other = Lms200Sim::new(laser(Variant::FOV180_RES05, Units::Mm, 12.0, 1.1, 43, true));
    assert_ne!(other.systematic_error_m(true_centre), bias);
}

#[test]
fn the_same_seed_gives_the_same_scan_and_another_seed_another() {
    let make = |seed| {
        one_scan(
            floor_only(),
            laser(Variant::FOV180_RES05, Units::Mm, 12.0, 1.1, seed, true),
            Pose2::default(),
        )
    };
    let (a, b, c) = (make(5), make(5), make(6));
    assert_eq!(a, b);
    assert_ne!(a.beams, c.beams);
}

fn glass_pane(x: f64, optics: GlassOptics) -> Body {
    Body {
        shape: Shape::Box {
            min: Point3::new(x, -20.0, 0.0),
            max: Point3::new(x + 0.01, 20.0, 3.0),
        },
        truth: HitTruth::Obstacle(1),
        optics: Optics {
            remission: 0.05,
            glass: Some(optics),
            specular: 0.0,
            mirror: 0.0,
        },
    }
}

/// One scan from each of `shots` places along a pane at x = 2: the scanner
/// at (0, y₀) facing +x, y₀ stepped 5 cm from −15 m, in `scene(y₀)`.
fn shots_along_the_pane(
    scene: impl Fn(f64) -> AnalyticScene,
    config: LaserConfig,
    shots: usize,
) -> Vec<Scan> {
    (0..shots)
        .map(|k| {
            let y0 = -15.0 + 0.05 * k as f64 + 0.025;
            one_scan(scene(y0), config, Pose2::new(0.0, y0, 0.0))
        })
        .collect()
}

#[test]
fn the_same_pane_seen_the_same_way_answers_alike_scan_after_scan() {
    // A standing scanner sees the same places of a pane at the same angles
    // in every scan: each beam's outcome repeats but for the small part
    // drawn per shot, while different places answer differently.
    let optics = GlassOptics {
        return_at_normal: 0.0,
        return_width_rad: 0.1,
        diffuse_return: 0.5,
        mirror_at_grazing: 0.0,
    };
    let scene = AnalyticScene {
        floor: None,
        bodies: vec![glass_pane(2.0, optics), wall_box(5.0, 0.8)],
    };
    // Thin rays, each meeting one place of the pane (a spot's sub-rays may
    // meet two, and the pane returns the beam when either returns it).
    let mut config = laser(Variant::FOV180_RES1, Units::Mm, 0.0, 1.025, 5, false);
    config.echo = EchoModel::IDEAL;
    let mut source = SimSource::new(
        scene,
        config,
        Drive::stationary(Pose2::new(0.0, 0.0125, 0.0)),
        OdometryModel::default(),
        Some(1e9),
    );
    let mut scan = Scan::with_variant(config.variant, config.units);
    let shots = 200;
    // Per beam 60°..120°: how many shots the pane itself returned.
    let mut returned = [0usize; 61];
    for _ in 0..shots {
        source.next_scan(&mut scan).unwrap();
        for (k, count) in returned.iter_mut().enumerate() {
            if scan.truth[60 + k].hit == HitTruth::Obstacle(1) {
                *count += 1;
            }
        }
    }
    // u = (fixed by place and angle) + 0.1 · (per shot), modulo 1, against
    // a return probability of 0.5: a beam whose fixed part lies in
    // [0, 0.4) always returns, one in [0.5, 0.9) never does: 80 % of the
    // 61 beams are steady, half of them each way.
    let steady = returned.iter().filter(|&&c| c == 0 || c == shots).count();
    assert!(steady >= 36, "{returned:?}");
    let always = returned.iter().filter(|&&c| c == shots).count();
    let never = returned.iter().filter(|&&c| c == 0).count();
    assert!(always >= 12 && never >= 12, "{returned:?}");
}

#[test]
fn glass_returns_passes_or_mirrors_as_often_as_its_optics_say() {
    let optics = GlassOptics {
        return_at_normal: 0.6,
        return_width_rad: 10f64.to_radians(),
        diffuse_return: 0.05,
        mirror_at_grazing: 0.5,
    };
    // A pane 2 m ahead, a back wall 5 m ahead: the 90° beam meets the pane at
    // normal incidence, the 45° beam at 45°.
    let scene = || AnalyticScene {
        floor: None,
        bodies: vec![glass_pane(2.0, optics), wall_box(5.0, 0.8)],
    };
    // A pane answers by where and at what angle a beam meets it: the
    // shots are one per place, the scanner stepped 5 cm (a pane cell)
    // along it between them. Thin rays, so each shot meets one place.
    let mut config = laser(Variant::FOV180_RES1, Units::Mm, 0.0, 1.0, 3, false);
    config.echo = EchoModel::IDEAL;
    let shots = 320;
    let mut counts = [[0usize; 3]; 2];
    for scan in shots_along_the_pane(|_| scene(), config, shots) {
        for (slot, beam) in [(0, 90usize), (1, 45)] {
            let alpha = (beam as f64).to_radians();
            let to_pane = 2.0 / alpha.sin();
            let to_wall = 5.0 / alpha.sin();
            let r = scan.truth[beam].range_m;
            match r {
                Some(r) if (r - to_pane).abs() < 1e-6 => counts[slot][0] += 1,
                Some(r) if (r - to_wall).abs() < 1e-6 => counts[slot][2] += 1,
                // A mirrored beam travels back and is lost (no echo within
                // range) or meets nothing: both count as mirrored.
                _ => counts[slot][1] += 1,
            }
        }
    }
    for (slot, phi) in [(0, 0.0f64), (1, 45f64.to_radians())] {
        let (p_ret, p_mirror, p_through) = optics.probabilities(phi);
        for (k, p) in [p_ret, p_mirror, p_through].into_iter().enumerate() {
            let observed = counts[slot][k] as f64 / shots as f64;
            let sd = (p * (1.0 - p) / shots as f64).sqrt();
            assert!(
                (observed - p).abs() <= 4.0 * sd + 1e-3,
                "φ={phi} outcome {k}: {observed} vs {p}"
            );
        }
    }
    // At normal incidence glass mostly returns; at 45° it mostly lets the beam through.
    assert!(counts[0][0] > counts[0][2]);
    assert!(counts[1][2] > counts[1][0]);
}

#[test]
fn a_mirrored_beam_reports_the_path_length_to_what_it_saw_in_the_mirror() {
    // The 45° beam heads for (+x, −y) and meets a pane at x = 2 at (2, −2)
    // after 2√2 m. The pane never returns and mirrors Schlick's
    // R(45°) = 0.04 + 0.96 (1 − cos 45°)⁵ = 4.21 % of beams; a mirrored beam heads for (−x, −y) and meets a side wall at
    // y = −3 after another √2 m, so the device reads 3√2 m.
    let optics = GlassOptics {
        return_at_normal: 0.0,
        return_width_rad: 0.1,
        diffuse_return: 0.0,
        mirror_at_grazing: 1.0,
    };
    let side = |y0: f64| Body {
        shape: Shape::Box {
            min: Point3::new(-20.0, y0 - 3.2, 0.0),
            max: Point3::new(1.999, y0 - 3.0, 3.0),
        },
        truth: HitTruth::Obstacle(2),
        optics: PAINT,
    };
    let scene = |y0| AnalyticScene {
        floor: None,
        bodies: vec![glass_pane(2.0, optics), side(y0)],
    };
    let mut config = laser(Variant::FOV180_RES1, Units::Mm, 0.0, 1.0, 11, false);
    config.echo = EchoModel::IDEAL;
    let mut mirrored = 0;
    let shots = 600;
    for scan in shots_along_the_pane(scene, config, shots) {
        if scan.truth[45].hit == HitTruth::Obstacle(2) {
            mirrored += 1;
            let r = scan.truth[45].range_m.unwrap();
            assert!((r - 3.0 * 2f64.sqrt()).abs() < 1e-6, "{r}");
            assert!((scan.beams[45].reading.range_m().unwrap() - r).abs() < 0.0006);
        }
    }
    let p = 0.04 + 0.96 * (1.0 - 45f64.to_radians().cos()).powi(5);
    let sd = (p * (1.0 - p) * shots as f64).sqrt();
    assert!(
        (mirrored as f64 - p * shots as f64).abs() < 4.0 * sd,
        "{mirrored}"
    );
}

#[test]
fn dark_surfaces_return_only_from_nearer() {
    // 4 % remission reaches 10 m · sqrt(0.4) = 6.32 m.
    let dark_at = |x| AnalyticScene {
        floor: None,
        bodies: vec![wall_box(x, 0.04)],
    };
    let config = laser(Variant::FOV180_RES1, Units::Mm, 0.0, 1.0, 1, false);
    let near = one_scan(dark_at(6.0), config, Pose2::default());
    let far = one_scan(dark_at(6.6), config, Pose2::default());
    assert_eq!(near.beams[90].reading, Reading::Range(6.0));
    assert_eq!(far.beams[90].reading, Reading::NoEcho);
    assert_eq!(far.truth[90].hit, HitTruth::Obstacle(0));
}

#[test]
fn sunlight_straight_ahead_dazzles_the_beams_that_look_into_it() {
    let mut config = laser(Variant::FOV180_RES1, Units::Mm, 0.0, 1.0, 1, false);
    config.sun = Some(Sun {
        direction: Vector3::x(),
        half_width_rad: 4.5f64.to_radians(),
        probability: 1.0,
    });
    let scene = AnalyticScene {
        floor: None,
        bodies: vec![wall_box(3.0, 0.8)],
    };
    let scan = one_scan(scene, config, Pose2::default());
    for (i, beam) in scan.beams.iter().enumerate() {
        let dazzled = (i as i64 - 90).abs() <= 4;
        assert_eq!(beam.reading == Reading::Dazzled, dazzled, "value {i}");
    }
}

#[test]
fn cm_units_quantise_to_10_mm_and_reach_81_83_m() {
    let scene = AnalyticScene {
        floor: None,
        bodies: vec![wall_box(30.004, 5.0)],
    };
    let scan = one_scan(
        scene,
        laser(Variant::FOV180_RES1, Units::Cm, 0.0, 1.0, 1, false),
        Pose2::default(),
    );
    assert_eq!(scan.beams[90].reading, Reading::Range(30.0));
    assert_eq!(scan.units, Units::Cm);
}

#[test]
fn a_pole_narrower_than_the_beam_spacing_is_hit_as_often_as_the_spot_s_width_predicts() {
    // A 2 cm pole 5 m ahead of a horizontal scanner at 1°: the beams are
    // 5 m · 1° = 8.73 cm apart there, the spot 5 m · 4.4 mrad = 2.2 cm
    // across. Stepped across one beam spacing, the pole is in some beam
    // (centre or rim) for a share (d + s) / spacing = 4.2 / 8.73 = 0.48 of
    // the places; a thin ray sees it for d / spacing = 0.23. Its edge
    // meets a rim sub-ray too obliquely to echo (0.8 · 0.15 · cos φ / 25
    // below 0.001) only within 2 % of its radius: the share is 0.475.
    let (d, s, spacing) = (0.02, 5.0 * 0.0044, 5.0 * 1f64.to_radians());
    let places = 200;
    let hit_share = |echo: EchoModel| {
        let mut config = laser(Variant::FOV180_RES1, Units::Mm, 0.0, 1.0, 1, false);
        config.echo = echo;
        let hits: usize = (0..places)
            .map(|k| {
                let y = spacing * (k as f64 + 0.5) / places as f64;
                let scene = AnalyticScene {
                    floor: None,
                    bodies: vec![Body {
                        shape: Shape::Cylinder {
                            x: 5.0,
                            y,
                            radius: 0.5 * d,
                            z_min: 0.0,
                            z_max: 2.0,
                        },
                        truth: HitTruth::Obstacle(9),
                        optics: PAINT,
                    }],
                };
                let scan = one_scan(scene, config, Pose2::default());
                (0..scan.beams.len())
                    .filter(|&i| {
                        scan.truth[i].hit == HitTruth::Obstacle(9)
                            && scan.beams[i].reading.range_m().is_some()
                    })
                    .count()
            })
            .sum();
        hits as f64 / places as f64
    };
    let real = hit_share(EchoModel::LMS200);
    let thin = hit_share(EchoModel::IDEAL);
    assert!((real - (d * 0.98 + s) / spacing).abs() < 0.02, "{real}");
    assert!((thin - d / spacing).abs() < 0.02, "{thin}");
}

/// A box 0.2 m deep whose front face stands 3 m ahead of a horizontal
/// scanner at 0.5 m, its top 3 mm above the scan plane, and a wall
/// `behind_m` behind its front face.
fn step_edge(behind_m: f64) -> AnalyticScene {
    AnalyticScene {
        floor: None,
        bodies: vec![
            Body {
                shape: Shape::Box {
                    min: Point3::new(3.0, -1.0, 0.0),
                    max: Point3::new(3.2, 1.0, 0.503),
                },
                truth: HitTruth::Obstacle(1),
                optics: PAINT,
            },
            wall_box(3.0 + behind_m, 0.8),
        ],
    }
}

#[test]
fn a_spot_straddling_a_step_edge_reads_between_the_two_surfaces() {
    // At 3 m the spot's rim lies 3 m · 2.2 mrad = 6.6 mm off the beam's
    // axis: the upper rim sub-ray (0.15 of the light) clears the box's top
    // and meets the wall behind; the other four (0.85) meet the box's
    // face, all at normal incidence on paint (0.8). Less than a pulse's
    // depth (0.5 m) apart, the echoes merge at their strength-weighted
    // range: with the wall 0.3 m behind,
    // (3.0 · 0.85 / 3.0² + 3.3 · 0.15 / 3.3²) / (0.85 / 3.0² + 0.15 / 3.3²)
    // = 3.0382 m. A wall 1 m behind is a separate echo: the box reads 3 m.
    let mut config = laser(Variant::FOV180_RES1, Units::Mm, 0.0, 0.5, 1, false);
    config.echo = EchoModel::LMS200;
    let (a, b) = (0.85 / 9.0, 0.15 / (3.3 * 3.3));
    let expected = (3.0 * a + 3.3 * b) / (a + b);
    let near = one_scan(step_edge(0.3), config, Pose2::default());
    assert!(near.truth[90].mixed);
    assert_eq!(near.truth[90].hit, HitTruth::Obstacle(1));
    assert!((near.truth[90].range_m.unwrap() - expected).abs() < 1e-4);
    assert!((near.beams[90].reading.range_m().unwrap() - expected).abs() <= 0.0006);
    let far = one_scan(step_edge(1.0), config, Pose2::default());
    assert!(!far.truth[90].mixed);
    assert!((far.beams[90].reading.range_m().unwrap() - 3.0).abs() <= 0.0005);
    // Thin rays never mix.
    config.echo = EchoModel::IDEAL;
    let thin = one_scan(step_edge(0.3), config, Pose2::default());
    assert!(!thin.truth[90].mixed);
    assert!((thin.beams[90].reading.range_m().unwrap() - 3.0).abs() <= 0.0005);
}

#[test]
fn braking_pitches_the_scan_plane_down_and_speeding_up_lifts_it() {
    // 4 m at 1 m/s from standing to standing at 0.5 m/s²: 2 s speeding up,
    // 2 s cruising, 2 s braking. At 0.5° per m/s² the body pitches ∓0.25°
    // about its reference point on the floor, so a scanner H above it (no
    // forward offset) sits at height H cos p and looks θ + p down: its
    // centre beam meets the floor at H cos p / sin(θ + p).
    use sim::AttitudeModel;
    let (theta, h) = (12f64.to_radians(), 1.1);
    let drive = Drive::along_accelerating(&[[0.0, 0.0], [4.0, 0.0]], 1.0, 1.0, None, 0.5).unwrap();
    assert!((drive.duration_s() - 6.0).abs() < 1e-9);
    let mut config = laser(Variant::FOV180_RES1, Units::Mm, 12.0, h, 1, false);
    config.echo = EchoModel::IDEAL;
    let centre_at = |t: f64| {
        let mut source = SimSource::new(
            floor_only(),
            config,
            drive.clone(),
            OdometryModel::default(),
            Some(10.0),
        )
        .with_attitude(AttitudeModel::typical());
        source.skip_to(t);
        let mut scan = Scan::with_variant(config.variant, config.units);
        source.next_scan(&mut scan).unwrap();
        scan.beams[90].reading.range_m().unwrap()
    };
    let expected = |pitch_deg: f64| {
        let p = pitch_deg.to_radians();
        h * p.cos() / (theta + p).sin()
    };
    assert!((centre_at(0.5) - expected(-0.25)).abs() <= 0.0006);
    assert!((centre_at(3.0) - expected(0.0)).abs() <= 0.0006);
    assert!((centre_at(5.0) - expected(0.25)).abs() <= 0.0006);
    // A rigid body reads the level range throughout.
    let rigid = SimSource::new(floor_only(), config, drive, OdometryModel::default(), None);
    assert_eq!(rigid.true_attitude_at(5.0), scan::Attitude::LEVEL);
    assert!(expected(0.25) < expected(0.0) - 0.1);
}

#[test]
fn an_imu_reports_the_body_s_attitude_with_its_own_noise() {
    use sim::{AttitudeModel, ImuModel};
    let drive = Drive::along_accelerating(&[[0.0, 0.0], [4.0, 0.0]], 1.0, 1.0, None, 0.5).unwrap();
    let config = laser(Variant::FOV180_RES1, Units::Mm, 12.0, 1.1, 1, false);
    let source = |imu| {
        SimSource::new(
            floor_only(),
            config,
            drive.clone(),
            OdometryModel::default(),
            None,
        )
        .with_attitude(AttitudeModel::typical())
        .with_imu(imu)
    };
    let mut scan = Scan::with_variant(config.variant, config.units);
    let mut none = source(None);
    none.next_scan(&mut scan).unwrap();
    assert_eq!(scan.attitude, None);
    let (mut exact, mut noisy) = (
        source(Some(ImuModel {
            sigma_rad: 0.0,
            correlation_s: 0.0,
        })),
        source(Some(ImuModel {
            sigma_rad: 0.1f64.to_radians(),
            correlation_s: 0.0,
        })),
    );
    let mut errors = Vec::new();
    for k in 0..200 {
        exact.next_scan(&mut scan).unwrap();
        let truth = scan.attitude.unwrap();
        let t_mid = scan.t_s + 0.5 * config.variant.scan_duration_s();
        assert_eq!(truth, exact.true_attitude_at(t_mid), "scan {k}");
        noisy.next_scan(&mut scan).unwrap();
        errors.push(scan.attitude.unwrap().pitch_rad - truth.pitch_rad);
    }
    // Speeding up: the nose lifts (negative pitch) by 0.25°.
    assert!((exact.true_attitude_at(1.0).pitch_rad + 0.25f64.to_radians()).abs() < 1e-12);
    let sd = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    assert!((sd.to_degrees() - 0.1).abs() < 0.02, "{}", sd.to_degrees());
}

#[test]
fn a_mirror_shows_what_it_faces_and_flashes_back_only_head_on() {
    // A mirror (reflectance 0.9) across x = 2 before a horizontal scanner,
    // a painted wall behind the scanner at x = −1. The beam at α meets the
    // mirror after 2 / sin α, is mirrored to (−sin α, −cos α) and meets the
    // wall 3 / sin α further: the device reads 5 / sin α and the truth is
    // the wall. Only the beam within 0.5° of the mirror's normal (90°)
    // comes straight back: it reads the mirror at 2 m.
    let mirror = Body {
        shape: Shape::Box {
            min: Point3::new(2.0, -20.0, 0.0),
            max: Point3::new(2.01, 20.0, 3.0),
        },
        truth: HitTruth::Obstacle(1),
        optics: Optics {
            mirror: 0.9,
            ..Optics::matt(0.02)
        },
    };
    let behind = Body {
        shape: Shape::Box {
            min: Point3::new(-1.2, -20.0, 0.0),
            max: Point3::new(-1.0, 20.0, 3.0),
        },
        truth: HitTruth::Obstacle(2),
        optics: PAINT,
    };
    let scene = || AnalyticScene {
        floor: None,
        bodies: vec![mirror, behind],
    };
    let config = laser(Variant::FOV180_RES1, Units::Mm, 0.0, 1.0, 1, false);
    let scan = one_scan(scene(), config, Pose2::default());
    for i in (50..=80).chain(100..=130) {
        let alpha = (i as f64).to_radians();
        assert_eq!(scan.truth[i].hit, HitTruth::Obstacle(2), "beam {i}");
        let r = scan.beams[i].reading.range_m().unwrap();
        assert!((r - 5.0 / alpha.sin()).abs() < 0.002, "beam {i}: {r}");
    }
    assert_eq!(scan.truth[90].hit, HitTruth::Obstacle(1));
    assert!((scan.beams[90].reading.range_m().unwrap() - 2.0).abs() < 0.001);
    // With glass (and mirrors) off, the mirror answers like any surface.
    let mut opaque = config;
    opaque.glass = false;
    let scan = one_scan(scene(), opaque, Pose2::default());
    assert_eq!(scan.truth[60].hit, HitTruth::Obstacle(1));
    let r = scan.beams[60].reading.range_m().unwrap();
    assert!((r - 2.0 / 60f64.to_radians().sin()).abs() < 0.002, "{r}");
}

#[test]
fn a_polished_floor_loses_its_echo_nearer_than_a_matt_one() {
    // From 1.1 m a floor of diffuse remission ρ answers while
    // ρ · (H / r) / r² ≥ 0.001, out to r = (1000 ρ H)^(1/3): a matt floor
    // of 0.45 to 7.91 m, a polished one (remission 0.40, specular share 0.5,
    // so 0.20 diffuse) to 6.04 m. Its specular part answers only within a
    // few degrees of the normal, never on a floor seen from 12° down.
    let floor = |optics: Optics| AnalyticScene {
        floor: Some(optics),
        bodies: vec![],
    };
    let (theta, h) = (12f64.to_radians(), 1.1);
    let config = laser(Variant::FOV180_RES05, Units::Mm, 12.0, h, 1, false);
    let reach = |rho: f64| (1000.0 * rho * h).powf(1.0 / 3.0);
    for (optics, diffuse) in [
        (Optics::matt(0.45), 0.45),
        (
            Optics {
                specular: 0.5,
                ..Optics::matt(0.40)
            },
            0.20,
        ),
    ] {
        let scan = one_scan(floor(optics), config, Pose2::default());
        let limit = reach(diffuse);
        for (i, beam) in scan.beams.iter().enumerate() {
            let alpha = beam.angle_rad;
            let r = h / (alpha.sin() * theta.sin());
            if !(alpha.sin() > 1e-9 && r < 8.18) {
                continue;
            }
            match beam.reading {
                Reading::Range(_) => assert!(r < limit + 0.05, "beam {i}: echo at {r} > {limit}"),
                _ => assert!(r > limit - 0.05, "beam {i}: none at {r} < {limit}"),
            }
        }
    }
    assert!((reach(0.20) - 6.04).abs() < 0.01);
}
