//! `[errors]` against geometry worked out by hand: a scanner mounted off
//! its nominal pose puts the floor where the nominal mount says it is not.

use std::path::Path;

use scan::{HitTruth, Pose2, Reading, Scan, ScanSource};
use scenario::{Offset, Scenario, load_world, sim_source};

/// A robot standing at the origin of the empty world, its scanner told
/// to be 12° down at 1.1 m, with `errors` as the scenario's `[errors]`.
fn standing(errors: &str) -> Scenario {
    let text = format!(
        "world = \"../worlds/empty.toml\"\n\
         [mount]\ntilt_deg = 12\nheight_m = 1.1\n\
         [path]\nwaypoints = [[0, 0]]\n\
         [noise]\nrange = false\n\
         [errors]\n{errors}\n"
    );
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/standing.toml");
    Scenario::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

/// The first scan, and where the nominal mount puts each floor echo's end
/// (beam index, z).
fn floor_heights(scenario: &Scenario) -> Vec<(usize, f64)> {
    let world = load_world(scenario).unwrap();
    let mut source = sim_source(scenario, world).unwrap();
    let mut scan = Scan::with_variant(scenario.variant, scenario.units);
    assert!(source.next_scan(&mut scan).unwrap());
    (0..scan.beams.len())
        .filter_map(|i| {
            let beam = scan.beams[i];
            let Reading::Range(r) = beam.reading else {
                return None;
            };
            (scan.truth[i].hit == HitTruth::Floor).then(|| {
                let end =
                    map::beam_endpoint_world(&Pose2::default(), &scenario.mount, beam.angle_rad, r);
                (i, end.z)
            })
        })
        .collect()
}

#[test]
fn a_scanner_tilted_half_a_degree_more_than_told_puts_the_floor_off_by_the_predicted_height() {
    // Truly tilted θ + δ at H, a beam at α meets the floor at
    // r = H / (sin α · sin(θ + δ)); the nominal mount puts its end at
    // z = H − r · sin α · sin θ = H (1 − sin θ / sin(θ + δ)) on every beam:
    // 1.1 · (1 − sin 12° / sin 12.5°) = 4.33 cm above the floor.
    let (h, theta, delta) = (1.1f64, 12f64.to_radians(), 0.5f64.to_radians());
    let predicted = h * (1.0 - theta.sin() / (theta + delta).sin());
    assert!((predicted - 0.0433).abs() < 1e-4);
    let heights = floor_heights(&standing("tilt_deg = 0.5"));
    assert!(heights.len() > 150, "{}", heights.len());
    for (i, z) in &heights {
        // A millimetre of range (quantisation and the spot) is 0.2 mm of height.
        assert!(
            (z - predicted).abs() < 0.0005,
            "beam {i}: {z} vs {predicted}"
        );
    }
    // Told the truth, the floor is where it is.
    for (i, z) in floor_heights(&standing("")) {
        assert!(z.abs() < 0.0005, "beam {i}: {z}");
    }
}

#[test]
fn a_scanner_2_cm_higher_than_told_puts_the_floor_2_cm_low() {
    // r = (H + e) / (sin α sin θ), z = H − r sin α sin θ = −e.
    for (i, z) in floor_heights(&standing("height_m = 0.02")) {
        assert!((z + 0.02).abs() < 0.0005, "beam {i}: {z}");
    }
}

#[test]
fn drawn_offsets_stay_within_their_bounds_and_differ_by_trial_but_not_by_run() {
    let mut scenario = standing("tilt_deg = { max = 0.5 }\nheight_m = { sigma = 0.01 }");
    assert_eq!(
        scenario.errors.mount.tilt,
        Offset::Within(0.5f64.to_radians())
    );
    assert_eq!(scenario.errors.mount.height, Offset::Sigma(0.01));
    let mut tilts = Vec::new();
    for trial in 0..200 {
        scenario.errors.trial = trial;
        let o = scenario.errors.offsets(scenario.seed);
        assert!(o.tilt_deg.abs() <= 0.5);
        assert_eq!(o, scenario.errors.offsets(scenario.seed));
        tilts.push(o.tilt_deg);
    }
    // Uniform within ±0.5°: a mean near 0 and a spread near 0.5 / √3.
    let mean = tilts.iter().sum::<f64>() / 200.0;
    let sd = (tilts.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / 199.0).sqrt();
    assert!(mean.abs() < 0.06, "{mean}");
    assert!((sd - 0.5 / 3f64.sqrt()).abs() < 0.04, "{sd}");
    // Ideal: no offsets at all.
    scenario.errors.ideal = true;
    assert_eq!(scenario.errors.offsets(scenario.seed), Default::default());
    assert_eq!(scenario.true_mount(), scenario.mount);
}

#[test]
fn bad_errors_are_refused_with_their_line_and_column() {
    let text = "world = \"../worlds/empty.toml\"\n[mount]\ntilt_deg = 12\nheight_m = 1.1\n\
                [path]\nwaypoints = [[0, 0]]\n[errors]\ntilt_deg = { max = 0.5, sigma = 0.1 }\n\
                height_m = 5\nimu = 3\n";
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/bad.toml");
    let err = Scenario::parse(text, &path).unwrap_err().to_string();
    assert!(err.contains("bad.toml:8:"), "{err}");
    assert!(err.contains("`max` or `sigma`, not both"), "{err}");
    assert!(err.contains("bad.toml:9:12"), "{err}");
    assert!(err.contains("bad.toml:10:7"), "{err}");
}

/// A robot that speeds up to 1 m/s and brakes over 4 m at 1 m/s², its
/// body pitching 3° per m/s², with or without an IMU.
fn braking(imu: bool) -> scenario::ScenarioReport {
    let text = format!(
        "world = \"../tests/data/crate_ahead_world.toml\"\n\
         [mount]\ntilt_deg = 12\nheight_m = 1.1\n\
         [robot]\naccel_mps2 = 1.0\n\
         [path]\nwaypoints = [[0.5, 0.0], [4.5, 0.0]]\nspeed_mps = 1.0\nlinger_s = 1\n\
         [errors]\npitch_deg_per_mps2 = 3\nimu = {imu}\n"
    );
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/braking.toml");
    let scenario = Scenario::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    scenario::run(&scenario, Default::default(), &mut scenario::NoObserver)
        .unwrap()
        .report
}

#[test]
fn a_pitching_body_smears_the_floor_unless_the_mapper_has_an_imu() {
    // ±3° while speeding up and braking: the floor 5 m ahead reads
    // 5 m · sin 3° ≈ 26 cm off, far beyond the map's floor tolerance, so
    // a mapper that takes the body as level marks floor as obstacles and
    // drop-offs; with the IMU's pitch (σ 0.1°, 1 cm at 5 m) it does not.
    let (level, imu) = (braking(false), braking(true));
    assert!(!level.errors.imu && imu.errors.imu);
    assert!(
        level.false_positive_cells > 20 * imu.false_positive_cells.max(1),
        "{} vs {}",
        level.false_positive_cells,
        imu.false_positive_cells
    );
    assert!(level.elevation_rmse_m > 3.0 * imu.elevation_rmse_m);
    // Over open floor, apart from edges: millimetres with the IMU, the
    // smear without it.
    let (level_floor, imu_floor) = (
        &level.elevation_error_m.open_floor,
        &imu.elevation_error_m.open_floor,
    );
    assert!(
        imu_floor.cells > 1000 && imu_floor.median_m < 0.01,
        "{imu_floor:?}"
    );
    assert!(
        level_floor.p95_m > 3.0 * imu_floor.p95_m,
        "{level_floor:?} vs {imu_floor:?}"
    );
    assert!(imu.passed, "{}", imu.table());
    assert!(!level.passed);
}
