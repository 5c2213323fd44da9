//! Runs against an a priori map: the changes between what the scanner
//! saw and the plan, against where the two worlds put things.

use std::path::{Path, PathBuf};

use scenario::prior::{ChangeKind, PriorChange, plan_image};
use scenario::{NoObserver, RunError, Scenario, ScenarioReport, run};
use world::{Kind, PlanOptions, World};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(name)
}

/// The plan of a test world's walls and boxes.
fn walls_and_boxes(world: &str) -> map::OccupancyImage {
    let world = World::load(&data(world)).unwrap();
    let options = PlanOptions {
        kinds: vec![Kind::Wall, Kind::Box],
        ..PlanOptions::default()
    };
    plan_image(&world.plan(&options).unwrap())
}

/// Writes `image` as map_server's YAML and PGM in a folder of its own;
/// the YAML's path.
fn write_plan(image: &map::OccupancyImage, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cowcatcher-prior-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("plan.pgm"), image.pgm()).unwrap();
    let yaml = dir.join("plan.yaml");
    std::fs::write(&yaml, image.yaml("plan.pgm")).unwrap();
    yaml
}

/// The plan of the surveyed corridor (walls and the crate where it
/// stood), written.
fn surveyed_plan(tag: &str) -> PathBuf {
    write_plan(&walls_and_boxes("prior_corridor_before_world.toml"), tag)
}

/// A drive down the corridor as it is today, from x = 0 to 15 at 0.5 m/s.
fn scenario_today(prior: &str) -> Scenario {
    let text = format!(
        "world = \"prior_corridor_after_world.toml\"\n\
         [mount]\ntilt_deg = 12\nheight_m = 1.1\n\
         [path]\nwaypoints = [[0.0, 0.0], [15.0, 0.0]]\nspeed_mps = 0.5\n{prior}"
    );
    Scenario::parse(&text, &data("prior_today.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn inside(c: &PriorChange, lo: [f64; 2], hi: [f64; 2]) -> bool {
    (0..2).all(|i| c.min_xy[i] >= lo[i] - 1e-9 && c.max_xy[i] <= hi[i] + 1e-9)
}

#[test]
fn a_moved_crate_and_a_new_partition_are_the_changes_from_the_plan() {
    let plan = surveyed_plan("changes");
    let scenario = scenario_today(&format!(
        "[prior]\nmap = {:?}\n",
        plan.display().to_string()
    ));
    let report = run(&scenario, Default::default(), &mut NoObserver)
        .unwrap()
        .report;
    let prior = report.prior.as_ref().expect("a prior report");
    assert_eq!(prior.map, plan.display().to_string());
    let [gone, crate_now, partition] = &prior.changes[..] else {
        panic!("{:#?}", prior.changes);
    };
    // The crate stood on [6.7, 7.3] × [−1.2, −0.6]: its floor, seen open
    // now, less the 0.1 m margin round the plan's free cells.
    assert_eq!(gone.kind, ChangeKind::Vanished);
    assert!(inside(gone, [6.8, -1.1], [7.2, -0.7]), "{gone:?}");
    assert!(gone.cells >= 40, "{gone:?}");
    assert_eq!(gone.obstacle, None);
    // It stands on [9.7, 10.3] × [−1.2, −0.6] now (its cells as the map
    // holds them: a cell or so round its faces).
    assert_eq!(crate_now.kind, ChangeKind::Appeared);
    assert_eq!(crate_now.obstacle.as_deref(), Some("crate"));
    assert!(
        inside(crate_now, [9.55, -1.35], [10.45, -0.45]),
        "{crate_now:?}"
    );
    assert!((crate_now.centre_xy[0] - 10.0).abs() < 0.1, "{crate_now:?}");
    // The partition: x 12.45..12.55 from y 0.7 to the wall's face, less
    // the margin by the wall the plan draws.
    assert_eq!(partition.kind, ChangeKind::Appeared);
    assert_eq!(partition.obstacle.as_deref(), Some("partition"));
    assert!(
        inside(partition, [12.35, 0.6], [12.65, 1.4]),
        "{partition:?}"
    );
    // Seen in the order the robot came upon them.
    assert!(gone.first_seen_s < crate_now.first_seen_s);
    assert!(crate_now.first_seen_s < partition.first_seen_s);
    assert!(prior.cells_agreeing < prior.cells_compared);
    assert!(
        prior.cells_agreeing as f64 > 0.95 * prior.cells_compared as f64,
        "{prior:?}"
    );
    std::fs::remove_dir_all(plan.parent().unwrap()).unwrap();
}

#[test]
fn without_a_prior_the_report_has_no_prior_block() {
    let mut scenario = scenario_today("");
    scenario.path.waypoints = vec![[0.0, 0.0], [2.0, 0.0]];
    let report: ScenarioReport = run(&scenario, Default::default(), &mut NoObserver)
        .unwrap()
        .report;
    assert!(report.prior.is_none());
    let json = serde_json::to_string(&report).unwrap();
    assert!(!json.contains("\"prior\""), "{json}");
}

#[test]
fn a_missing_prior_names_where_the_scenario_named_it() {
    let scenario = scenario_today("[prior]\nmap = \"no_such_plan.yaml\"\n");
    let Err(err) = run(&scenario, Default::default(), &mut NoObserver) else {
        panic!("ran without its prior");
    };
    assert!(matches!(err, RunError::Prior { .. }), "{err}");
    let message = err.to_string();
    assert!(
        message.ends_with("prior_today.toml:9:7: the prior map could not be read"),
        "{message}"
    );
    let why = std::error::Error::source(&err).unwrap().to_string();
    assert!(
        why.starts_with("cannot read ") && why.ends_with("no_such_plan.yaml"),
        "{why}"
    );
}

/// The plan of the corridor as it is today, with a block drawn across the
/// path on [6.0, 6.5] × [−0.5, 0.5] that is not there (the tilted scan
/// line, 5.2 m ahead, sweeps it from x = 0.8 on).
fn plan_with_a_phantom_block(tag: &str) -> PathBuf {
    let mut image = walls_and_boxes("prior_corridor_after_world.toml");
    for row in 0..image.height {
        for col in 0..image.width {
            let (x, y) = image.pixel_centre(col, row);
            if (6.0..6.5).contains(&x) && (-0.5..0.5).contains(&y) {
                image.pixels[row * image.width + col] = map::OCCUPIED;
            }
        }
    }
    write_plan(&image, tag)
}

fn stopping_run(plan: &Path, weight: f64) -> ScenarioReport {
    let mut scenario = scenario_today(&format!(
        "[controller]\nkind = \"stop\"\ngive_up_s = 3\n\
         [prior]\nmap = {:?}\nweight = {weight}\nlocalise = false\n",
        plan.display().to_string()
    ));
    scenario.path.waypoints = vec![[0.0, 0.0], [9.0, 0.0]];
    run(&scenario, Default::default(), &mut NoObserver)
        .unwrap()
        .report
}

#[test]
fn the_robot_believes_the_plan_as_far_as_its_weight_against_what_it_sees() {
    let plan = plan_with_a_phantom_block("weight");
    // Weighted as one return, the plan's block gives way to the floor the
    // scanner sees there long before the robot comes near: it drives on
    // to the goal, and the block is a change.
    let light = stopping_run(&plan, 1.0);
    assert_eq!(
        light.outcome,
        Some(scenario::OutcomeKind::ReachedGoal),
        "{}",
        light.table()
    );
    let changes = &light.prior.as_ref().unwrap().changes;
    let block = changes
        .iter()
        .find(|c| c.kind == ChangeKind::Vanished)
        .unwrap_or_else(|| panic!("{changes:#?}"));
    assert!(inside(block, [6.0, -0.5], [6.5, 0.5]), "{block:?}");
    // Weighted as a hundred returns, the plan outweighs anything the
    // scanner sees: the robot stands before the block (its front 0.3 m
    // ahead of its reference point) until it gives up.
    let heavy = stopping_run(&plan, 100.0);
    assert_eq!(
        heavy.outcome,
        Some(scenario::OutcomeKind::Stopped),
        "{}",
        heavy.table()
    );
    let stop = heavy.stopped.as_ref().unwrap();
    assert_eq!(stop.before, None);
    assert!(stop.clearance_m > 0.0 && stop.clearance_m < 1.0, "{stop:?}");
    // Its front stands `clearance_m` short of the block's face at x = 6.
    let front_x = 9.0 - heavy.goal_distance_m.unwrap() + 0.3;
    assert!(
        (front_x + stop.clearance_m - 6.0).abs() < 0.06,
        "front at {front_x}: {stop:?}"
    );
    std::fs::remove_dir_all(plan.parent().unwrap()).unwrap();
}

/// The corridor today, its odometry drifting 0.5° a metre, against the
/// plan of the corridor as it is (walls and the partition; no crate).
fn drifting_run(localise: bool) -> ScenarioReport {
    let scenario = scenario_today(&format!(
        "[noise.odometry]\nyaw_drift_deg_per_m = 0.5\n\
         [prior]\nmap = \"prior_corridor_after_world.toml\"\nlocalise = {localise}\n"
    ));
    run(&scenario, Default::default(), &mut NoObserver)
        .unwrap()
        .report
}

#[test]
fn localising_against_the_plan_keeps_a_drifting_robot_s_map_on_the_world() {
    let localised = drifting_run(true);
    let l = localised
        .prior
        .as_ref()
        .and_then(|p| p.localisation.as_ref())
        .expect("a localisation report");
    // The odometry's heading errs 0.5° a metre: 7.5° after 15 m, and its
    // position ∫ sin(0.5° s) ds ≈ 0.5° · 15² / 2 = 0.98 m to the side.
    assert!(
        (l.odometry_heading_error_deg.max - 7.5).abs() < 0.01,
        "{l:?}"
    );
    assert!((l.odometry_error_m.last - 0.98).abs() < 0.02, "{l:?}");
    // Registered against the plan's walls, the pose stays within 10 cm
    // and half a degree all the way.
    assert!(l.pose_error_m.max < 0.1, "{l:?}");
    assert!(l.heading_error_deg.max < 0.5, "{l:?}");
    assert!(l.accepted > 0 && l.accepted <= l.matches, "{l:?}");
    // So its map lies on the world: no false positives, every obstacle
    // caught, and the one change from the plan the crate it lacks.
    assert!(localised.passed, "{}", localised.table());
    assert_eq!(localised.false_positive_cells, 0, "{}", localised.table());
    let changes: Vec<_> = localised
        .prior
        .as_ref()
        .unwrap()
        .changes
        .iter()
        .map(|c| (c.kind, c.obstacle.as_deref()))
        .collect();
    assert_eq!(changes, [(ChangeKind::Appeared, Some("crate"))]);
    // Without, the same drive maps the walls where the drifting odometry
    // puts them: false positives along them, the partition smeared.
    let adrift = drifting_run(false);
    assert!(adrift.prior.as_ref().unwrap().localisation.is_none());
    assert!(adrift.false_positive_fraction > 0.05, "{}", adrift.table());
    assert!(!adrift.passed);
}

#[test]
fn a_pose_error_expectation_fails_a_run_that_strays_or_cannot_localise() {
    let strict = scenario_today(
        "[noise.odometry]\nyaw_drift_deg_per_m = 0.5\n\
         [prior]\nmap = \"prior_corridor_after_world.toml\"\n\
         [expect]\nmax_pose_error_m = 0.001\n",
    );
    let report = run(&strict, Default::default(), &mut NoObserver)
        .unwrap()
        .report;
    assert!(!report.passed);
    assert!(
        report
            .failures
            .iter()
            .any(|f| f.starts_with("the localised pose strayed")),
        "{:?}",
        report.failures
    );
    let mut unlocalised = strict.clone();
    unlocalised.prior = None;
    unlocalised.path.waypoints = vec![[0.0, 0.0], [2.0, 0.0]];
    let report = run(&unlocalised, Default::default(), &mut NoObserver)
        .unwrap()
        .report;
    assert!(
        report
            .failures
            .iter()
            .any(|f| f.starts_with("no localisation to judge")),
        "{:?}",
        report.failures
    );
}
