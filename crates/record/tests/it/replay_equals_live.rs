//! A scenario run recorded through the runner's observer hook, replayed
//! through a fresh mapper: the map comes out cell for cell the same; judged
//! again, the verdicts are the live run's.

use std::path::Path;

use map::Mapper;
use record::{JudgedReplay, MappedReplay, Replay, RunRecorder};
use scan::{Scan, ScanSource};
use scenario::{RunOptions, Scenario};

#[test]
fn a_replayed_scenario_maps_exactly_as_the_live_run_did() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/nist_hallway.toml");
    let scenario = Scenario::load(&file).unwrap();
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("record-live.mcap");
    let mut recorder = RunRecorder::start(&path, &scenario, "replay_equals_live").unwrap();
    let live = scenario::run(&scenario, RunOptions { until_s: Some(6.0) }, &mut recorder).unwrap();
    let totals = recorder.finished().unwrap();
    assert_eq!(totals.scans, live.report.scans);

    let mut replay = Replay::open(&path).unwrap();
    assert!(replay.truncation().is_none());
    assert!(replay.has_truth());
    let info = replay.info().clone();
    assert_eq!(info.mount, Some(scenario.mount));
    assert_eq!(info.program.as_deref(), Some("replay_equals_live"));
    assert_eq!(info.seed, Some(scenario.seed));
    assert!(info.world.unwrap().text.contains("nist_hallway"));
    let report: serde_json::Value =
        serde_json::from_str(info.report_json.as_deref().unwrap()).unwrap();
    assert_eq!(report["scans"], live.report.scans);

    let mut mapper = Mapper::new(info.map.unwrap(), info.mount.unwrap()).unwrap();
    let (variant, units) = replay.format();
    let mut scan = Scan::with_variant(variant, units);
    let mut scans = 0;
    let mut last = None;
    while replay.next_scan(&mut scan).unwrap() {
        assert!(scan.has_truth());
        mapper.integrate(&scan);
        scans += 1;
        last = Some(scan.clone());
    }
    assert_eq!(scans, live.report.scans);
    assert!(
        last.as_ref() == Some(&live.last_scan),
        "the last scan, bit for bit"
    );
    assert_eq!(replay.true_pose(), Some(live.true_pose));
    let (a, b) = (mapper.grid(), live.mapper.grid());
    assert_eq!(a.window(), b.window());
    let cells_equal = a
        .cells()
        .zip(b.cells())
        .all(|((i, x), (j, y))| i == j && x == y);
    assert!(
        cells_equal,
        "every cell of the replayed map equals the live one"
    );
    assert!(
        b.cells().any(|(_, c)| c.is_lethal()),
        "the run saw obstacles"
    );

    let mapped = MappedReplay::run(Replay::open(&path).unwrap(), scenario.mount).unwrap();
    assert_eq!(mapped.scans, live.report.scans);
    assert!(mapped.last_scan.as_ref() == Some(&live.last_scan));
    assert_eq!(mapped.census, b.census());
    assert!(mapped.census.lethal > 0);

    let replay = Replay::open(&path).unwrap();
    assert!(JudgedReplay::can_judge(&replay));
    let judged = JudgedReplay::run(replay).unwrap();
    assert_eq!(judged.scans, live.report.scans);
    assert!(
        judged.pose_disagreement_m < 1e-9,
        "{}",
        judged.pose_disagreement_m
    );
    assert_eq!(judged.outcome.report, live.report, "the live run's report");
    assert_eq!(judged.recorded_report.as_ref(), Some(&live.report));
    let diff = judged.diff_from_recorded().unwrap();
    assert!(diff.is_empty(), "{diff}");
}

#[test]
fn a_closed_loop_recording_maps_again_but_is_not_judged_again() {
    // The stopping controller's motion followed its map: the scenario file
    // does not rebuild it, so the replay maps the scans and says why it
    // does not judge them.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("closed-loop-record");
    std::fs::create_dir_all(&dir).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    std::fs::copy(data.join("box_in_path_world.toml"), dir.join("world.toml")).unwrap();
    let file = dir.join("stop.toml");
    std::fs::write(
        &file,
        "world = \"world.toml\"\n[mount]\ntilt_deg = 12\nheight_m = 1.1\n\
         [path]\nwaypoints = [[0.0, 0.0], [10.0, 0.0]]\n[controller]\nkind = \"stop\"\n",
    )
    .unwrap();
    let scenario = Scenario::load(&file).unwrap();
    let path = dir.join("stop.mcap");
    let mut recorder = RunRecorder::start(&path, &scenario, "closed_loop").unwrap();
    let live = scenario::run(&scenario, RunOptions { until_s: Some(3.0) }, &mut recorder).unwrap();
    recorder.finished().unwrap();
    let replay = Replay::open(&path).unwrap();
    assert!(replay.has_truth());
    assert!(!JudgedReplay::can_judge(&replay));
    let mapped = MappedReplay::run(Replay::open(&path).unwrap(), scenario.mount).unwrap();
    assert_eq!(mapped.scans, live.report.scans);
    let error = JudgedReplay::run(replay)
        .err()
        .expect("not judged")
        .to_string();
    assert!(
        error.ends_with(
            "stop.mcap was a closed loop (the `stop` controller): the robot's motion followed its map, so it cannot be rebuilt and judged again; its scans still replay and map (without judging)"
        ),
        "{error}"
    );
}

#[test]
fn people_who_make_way_for_an_open_loop_make_it_again_in_the_replay() {
    // The nurse stops and steps aside for the robot driving past: the
    // replay rebuilds the robot's drive, so she does the same, and the
    // judged replay's report is the live run's.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("making-way-record");
    std::fs::create_dir_all(&dir).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    std::fs::copy(
        data.join("walker_crossing_world.toml"),
        dir.join("world.toml"),
    )
    .unwrap();
    let file = dir.join("open.toml");
    std::fs::write(
        &file,
        "world = \"world.toml\"\n[mount]\ntilt_deg = 12\nheight_m = 1.1\n\
         [path]\nwaypoints = [[0.0, 0.0], [10.0, 0.0]]\nspeed_mps = 0.5\n",
    )
    .unwrap();
    let scenario = Scenario::load(&file).unwrap();
    assert!(scenario.people.react);
    let path = dir.join("open.mcap");
    let mut recorder = RunRecorder::start(&path, &scenario, "making_way").unwrap();
    let live = scenario::run(&scenario, RunOptions::default(), &mut recorder).unwrap();
    recorder.finished().unwrap();
    assert!(live.report.collisions.is_empty(), "{}", live.report.table());
    let nurse = live.world.find("nurse").unwrap();
    assert!(live.world.detour(nurse).waited_s > 0.5, "she waited");
    let replay = Replay::open(&path).unwrap();
    assert!(JudgedReplay::can_judge(&replay));
    let judged = JudgedReplay::run(replay).unwrap();
    assert_eq!(judged.outcome.report, live.report);
    assert_eq!(judged.outcome.world.detour(nurse), live.world.detour(nurse));
}

#[test]
fn every_map_frame_comes_with_the_corridor_ahead_of_the_robot() {
    // The walls' inner faces stand at y = ±1.45: the corridor is 2.9 m
    // wide, less at most a cell at each wall (a face's returns fall into
    // the floor cell before it), centred on y = 0, and it ends before the
    // box whose near face is at x = 5.75.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("hallway-layer-record");
    std::fs::create_dir_all(&dir).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    std::fs::copy(data.join("box_in_path_world.toml"), dir.join("world.toml")).unwrap();
    let file = dir.join("corridor.toml");
    std::fs::write(
        &file,
        "world = \"world.toml\"\n[mount]\ntilt_deg = 12\nheight_m = 1.1\n\
         [path]\nwaypoints = [[-1.5, 0.0], [4.0, 0.0]]\nspeed_mps = 0.5\n",
    )
    .unwrap();
    let scenario = Scenario::load(&file).unwrap();
    let path = dir.join("corridor.mcap");
    let mut recorder = RunRecorder::start(&path, &scenario, "hallway_layer").unwrap();
    scenario::run(&scenario, RunOptions::default(), &mut recorder).unwrap();
    recorder.finished().unwrap();
    let messages = crate::common::messages(&path);
    let maps = messages
        .iter()
        .filter(|(topic, ..)| topic == "/map")
        .count();
    let hallways: Vec<record::HallwayRecord> = messages
        .into_iter()
        .filter(|(topic, ..)| topic == "/hallway")
        .map(|(_, schema, _, data)| {
            assert_eq!(schema, "cowcatcher.Hallway");
            serde_json::from_slice(&data).unwrap()
        })
        .collect();
    // One with each map frame taken as a scan came in; the final map
    // (recorded when the run ends, without a pose) has none.
    assert!(
        maps >= hallways.len() && maps <= hallways.len() + 1,
        "{maps} maps, {} hallways",
        hallways.len()
    );
    // Cruising from x = 2 to 3 (before it brakes and pitches at the end):
    // the floor the scan plane has swept runs from x = 3.7 (5.2 m ahead of
    // the start) to the box, whose face is at x = 5.75; the corridor is the
    // hallway there, and goes round the box on its left (1.2 m between
    // its side at y = 0.25 and the wall's face at 1.45, less a cell) once
    // the box is known.
    let cruising: Vec<_> = hallways
        .iter()
        .filter(|h| (2.0..3.0).contains(&h.pose[0]))
        .collect();
    assert!(!cruising.is_empty());
    let mut went_round = 0;
    for h in cruising {
        assert!(!h.stations.is_empty(), "{h:?}");
        let mut round = 0;
        for s in &h.stations {
            if s.centre[0] < 5.7 {
                assert!((2.79..=2.9).contains(&s.width_m), "{s:?}");
                assert!(s.centre[1].abs() <= 0.05, "{s:?}");
            } else if s.centre[0] <= 6.25 {
                assert!((1.1..=1.2).contains(&s.width_m), "{s:?}");
                assert!((0.25..1.45).contains(&s.centre[1]), "{s:?}");
                round += 1;
            }
        }
        // Before the box's top is seen, the cell behind its face is unknown:
        // the corridor ends at the face; after, it goes round.
        let end = h.pose[0] + h.stations.last().unwrap().ahead_m;
        assert!(
            round > 0 || (5.25..5.75).contains(&end),
            "the corridor ends at x = {end}: {h:?}"
        );
        went_round += usize::from(round > 0);
    }
    assert!(went_round > 0, "no corridor went round the box");
}
