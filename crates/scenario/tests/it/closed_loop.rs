//! The closed loop: controllers that read the map, the robot's body
//! against the world, people who wait for it, and how a run ends.

use std::path::Path;

use scenario::{NoObserver, Outcome, OutcomeKind, Scenario, ScenarioReport, run};

/// A run from (0, 0) to (10, 0) at 0.5 m/s through `world` (a path
/// from `scenarios/`, or absolute) with `controller` and `extra` lines.
fn corridor_run(world: &str, controller: &str, extra: &str) -> Outcome {
    let text = format!(
        "world = \"{world}\"\n\
         [mount]\ntilt_deg = 12\nheight_m = 1.1\n\
         [path]\nwaypoints = [[0.0, 0.0], [10.0, 0.0]]\nspeed_mps = 0.5\n\
         [controller]\nkind = \"{controller}\"\n{extra}"
    );
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/corridor.toml");
    let scenario = Scenario::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    run(&scenario, Default::default(), &mut NoObserver).unwrap()
}

const BOX: &str = "../tests/data/box_in_path_world.toml";
const NURSE: &str = "../tests/data/walker_crossing_world.toml";

#[test]
fn the_open_loop_collides_when_its_front_meets_the_box() {
    // The box's near face is at x = 5.75; the robot's front is 0.3 m ahead
    // of its reference point, which reaches x = 5.45 after 1 s speeding up
    // (0.25 m) and 5.2 m at 0.5 m/s: at t = 11.4 s, at 0.5 m/s.
    let report = corridor_run(BOX, "open", "[expect]\nno_collision = true\n").report;
    assert_eq!(
        report.outcome,
        Some(OutcomeKind::Collided),
        "{}",
        report.table()
    );
    let [hit] = &report.collisions[..] else {
        panic!("{:?}", report.collisions)
    };
    assert_eq!((hit.with.as_str(), hit.kind), ("box", world::Kind::Box));
    assert!((hit.t_s - 11.4).abs() < 1e-4, "{hit:?}");
    assert!(
        (hit.xy[0] - 5.45).abs() < 1e-4 && hit.xy[1].abs() < 1e-9,
        "{hit:?}"
    );
    assert!((hit.speed_mps - 0.5).abs() < 1e-9, "{hit:?}");
    assert!(!report.passed);
    assert!(
        report
            .failures
            .iter()
            .any(|f| f.starts_with("the robot collided with `box` (box) at 11.40 s")),
        "{:?}",
        report.failures
    );
}

#[test]
fn the_stopping_controller_stands_before_the_box_until_it_gives_up() {
    let outcome = corridor_run(BOX, "stop", "[expect]\noutcome = \"reached_goal\"\n");
    let report = &outcome.report;
    assert_eq!(
        report.outcome,
        Some(OutcomeKind::Stopped),
        "{}",
        report.table()
    );
    assert!(report.collisions.is_empty());
    let stop = report.stopped.as_ref().unwrap();
    assert_eq!(stop.before.as_deref(), Some("box"));
    // It brakes once the box is within its braking distance (0.25 m at
    // 0.5 m/s and 0.5 m/s²) and 0.3 m margin of its front, half a second
    // (its reaction time) after the map shows it: it stands at least the
    // margin short, and nearer than the box was when first detected.
    let detected = report.obstacles.iter().find(|o| o.id == "box").unwrap();
    assert!(stop.clearance_m >= 0.3 - 0.05, "{stop:?}");
    assert!(
        stop.clearance_m < detected.warning_distance_m.unwrap(),
        "{stop:?}"
    );
    // It gave up 10 s after it came to stand.
    assert!(
        (report.duration_s - (stop.t_s + 10.0)).abs() < 0.2,
        "{stop:?} {}",
        report.duration_s
    );
    assert_eq!(outcome.stops.len(), 1);
    assert_eq!(
        report.failures,
        ["the run ended stopped, expected reached_goal"],
        "{}",
        report.table()
    );
}

#[test]
fn the_avoiding_controller_drives_round_the_box_to_the_goal() {
    let outcome = corridor_run(
        BOX,
        "avoid",
        "[expect]\noutcome = \"reached_goal\"\nno_collision = true\n",
    );
    let report = &outcome.report;
    assert!(report.passed, "{}", report.table());
    // It stands within the goal tolerance (0.1 m).
    assert!(
        report.goal_distance_m.unwrap() <= 0.1,
        "{:?}",
        report.goal_distance_m
    );
    // Beside the box (x 5.75..6.25, |y| ≤ 0.25) the 0.5 m wide robot's
    // reference point is more than 0.5 m off the path's line.
    let beside: Vec<_> = outcome
        .driven
        .iter()
        .filter(|p| (5.5..=6.5).contains(&p[0]))
        .collect();
    assert!(!beside.is_empty());
    assert!(beside.iter().all(|p| p[1].abs() > 0.5), "{beside:?}");
    // And back on it at the end, within 10 cm.
    let last = outcome.driven.last().unwrap();
    assert!(last[1].abs() < 0.1 && last[0] > 9.8, "{last:?}");
}

#[test]
fn a_walker_who_waits_lets_the_blind_robot_pass_and_one_who_does_not_is_hit() {
    let blind = corridor_run(NURSE, "open", "[people]\nreact = false\n").report;
    assert_eq!(
        blind.outcome,
        Some(OutcomeKind::Collided),
        "{}",
        blind.table()
    );
    let hit = &blind.collisions[0];
    assert_eq!(hit.with, "nurse");
    // She reaches the robot's side (y = 0.25) near t = 10 s, while it
    // passes (9.2 s to 11.8 s).
    assert!((9.2..=11.8).contains(&hit.t_s), "{hit:?}");
    let waiting = corridor_run(NURSE, "open", "[people]\nreact = true\n").report;
    assert_eq!(
        waiting.outcome,
        Some(OutcomeKind::ReachedGoal),
        "{}",
        waiting.table()
    );
    assert!(waiting.collisions.is_empty());
}

#[test]
fn the_stopping_controller_keeps_to_an_l_shaped_path_and_stands_at_its_end() {
    let text = "world = \"../tests/data/box_in_path_world.toml\"\n\
         [mount]\ntilt_deg = 12\nheight_m = 1.1\n\
         [path]\nwaypoints = [[0.0, 0.0], [3.0, 0.0], [3.0, 1.0]]\nspeed_mps = 0.5\n\
         [controller]\nkind = \"stop\"\n[expect]\noutcome = \"reached_goal\"\nno_collision = true\n";
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/corner.toml");
    let scenario = Scenario::parse(text, &path).unwrap_or_else(|e| panic!("{e}"));
    let outcome = run(&scenario, Default::default(), &mut NoObserver).unwrap();
    assert!(outcome.report.passed, "{}", outcome.report.table());
    // Every point driven lies within 3 cm of the path's two legs.
    for p in &outcome.driven {
        let off = if p[0] <= 3.0 {
            p[1].abs()
                .min((p[0] - 3.0).hypot(p[1] - p[1].clamp(0.0, 1.0)))
        } else {
            (p[0] - 3.0).abs()
        };
        assert!(off < 0.03, "{p:?} is {off} m off the path");
    }
    assert!(outcome.report.goal_distance_m.unwrap() < 0.1);
}

const DOCK: &str = "../tests/data/dock_edge_world.toml";

#[test]
fn over_a_dock_edge_the_open_loop_falls_and_the_closed_loops_stand_short() {
    // The front wheels (0.3 m ahead) reach the edge at x = 6 when the
    // reference point is at 5.7: 1 s and 0.25 m speeding up, then 5.45 m
    // at 0.5 m/s, at t = 11.9 s.
    let open = corridor_run(DOCK, "open", "").report;
    assert_eq!(
        open.outcome,
        Some(OutcomeKind::Collided),
        "{}",
        open.table()
    );
    let fall = &open.collisions[0];
    assert_eq!(
        (fall.with.as_str(), fall.kind),
        ("dock", world::Kind::DropOff)
    );
    assert!(
        (fall.t_s - 11.9).abs() < 1e-4 && (fall.xy[0] - 5.7).abs() < 1e-4,
        "{fall:?}"
    );
    for controller in ["stop", "avoid"] {
        let report = corridor_run(DOCK, controller, "give_up_s = 3\n").report;
        assert!(
            report.collisions.is_empty(),
            "{controller}: {}",
            report.table()
        );
        assert_eq!(
            report.outcome,
            Some(OutcomeKind::Stopped),
            "{controller}: {}",
            report.table()
        );
        let stop = report.stopped.as_ref().unwrap();
        assert_eq!(stop.before.as_deref(), Some("dock"), "{controller}");
        assert!(stop.clearance_m > 0.0, "{controller}: {stop:?}");
    }
}

#[test]
fn a_stopping_robot_stands_before_the_ghost_a_crossing_walker_leaves() {
    // The nurse crosses ahead, waits for the robot and steps aside; the
    // tilted scanner keeps her legs' trail across the corridor (it looks
    // over it from ever higher as the robot nears), and the robot stands
    // before that trail.
    let report = corridor_run(NURSE, "stop", "give_up_s = 3\n").report;
    assert!(report.collisions.is_empty(), "{}", report.table());
    assert_eq!(
        report.outcome,
        Some(OutcomeKind::Stopped),
        "{}",
        report.table()
    );
    let stop = report.stopped.as_ref().unwrap();
    // The cell it stands for is a ghost (the nurse may stand beside it
    // again by the end, when `before` names her).
    assert!(stop.ghost, "{stop:?}");
    assert!(
        matches!(stop.before.as_deref(), None | Some("nurse")),
        "{stop:?}"
    );
    assert!(report.ghost_cells_in_path > 0);
}

#[test]
fn a_closed_loop_out_of_time_before_anything_stopped_it_is_stuck() {
    // Its first command reaches the wheels after its 0.5 s reaction time;
    // then 1 s speeding up (0.25 m) and 3.5 s at 0.5 m/s: 2 m of the 10 m
    // in 5 s, nowhere near the box at 6 m.
    let outcome = corridor_run(
        BOX,
        "stop",
        "time_limit_s = 5\n[expect]\noutcome = \"reached_goal\"\n",
    );
    let report = &outcome.report;
    assert_eq!(
        report.outcome,
        Some(OutcomeKind::Stuck),
        "{}",
        report.table()
    );
    assert!(report.stopped.is_none() && report.collisions.is_empty());
    assert!(
        (report.duration_s - 5.0).abs() < 0.05,
        "{}",
        report.duration_s
    );
    let last = outcome.driven.last().unwrap();
    assert!((last[0] - 2.0).abs() < 0.1, "{last:?}");
    assert_eq!(
        report.failures,
        ["the run ended stuck, expected reached_goal"]
    );
}

#[test]
fn a_groove_the_wheels_roll_across_is_no_collision_and_a_wider_gap_is() {
    // 0.2 m wheels with a 3 cm step roll across 2·√(0.1² − 0.07²) =
    // 0.143 m: a 10 cm groove across the path is crossed, a 30 cm one
    // swallows the front wheels when they reach its near edge at x = 6
    // (the reference point at 5.7, t = 11.9 s).
    // (Wheels are the footprint's corners, 0.3 m either side of the
    // reference point.)
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("grooves");
    std::fs::create_dir_all(&dir).unwrap();
    let groove = |width: f64| {
        let file = dir.join(format!("groove_{width}.toml"));
        std::fs::write(
            &file,
            format!(
                "[floor]\nbounds = {{ min = [-2, -2], max = [14, 2] }}\n\
                 [[obstacle]]\nid = \"groove\"\nkind = \"drop_off\"\n\
                 min = [6.0, -2.0]\nmax = [{}, 2.0]\ndepth_m = 0.2\n",
                6.0 + width
            ),
        )
        .unwrap();
        corridor_run(file.to_str().unwrap(), "open", "").report
    };
    let narrow = groove(0.1);
    assert!(narrow.collisions.is_empty(), "{:?}", narrow.collisions);
    assert_eq!(narrow.outcome, Some(OutcomeKind::ReachedGoal));
    // The robot rolls on (the simulation has no fall): the rear wheels
    // reach the edge 0.6 m later, at 13.1 s, a contact of their own.
    let wide = groove(0.3);
    let [front, rear] = &wide.collisions[..] else {
        panic!("{:?}", wide.collisions)
    };
    assert_eq!(
        (front.with.as_str(), rear.with.as_str()),
        ("groove", "groove")
    );
    assert!((front.t_s - 11.9).abs() < 1e-4, "{front:?}");
    assert!((rear.t_s - 13.1).abs() < 1e-4, "{rear:?}");
}

#[test]
fn an_obstacle_far_outside_the_corridor_changes_no_verdict_or_outcome() {
    // The box corridor, and the same with a crate behind the left wall
    // (x = 9, y = 1.8), where no beam from the corridor reaches.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("far-obstacle");
    std::fs::create_dir_all(&dir).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    let text = std::fs::read_to_string(data.join("box_in_path_world.toml")).unwrap();
    let file = dir.join("far.toml");
    std::fs::write(
        &file,
        format!("{text}\n[[obstacle]]\nid = \"far\"\nkind = \"box\"\nat = [9, 1.8]\nsize_m = [0.3, 0.3, 0.3]\n"),
    )
    .unwrap();
    for controller in ["open", "stop", "avoid"] {
        let (near, far) = (
            corridor_run(BOX, controller, "").report,
            corridor_run(file.to_str().unwrap(), controller, "").report,
        );
        let verdicts = |r: &ScenarioReport| -> Vec<_> {
            r.obstacles
                .iter()
                .filter(|o| o.id != "far")
                .map(|o| {
                    (
                        o.id.clone(),
                        o.status,
                        o.first_detected_s,
                        o.warning_distance_m,
                    )
                })
                .collect()
        };
        assert_eq!(verdicts(&near), verdicts(&far), "{controller}");
        assert_eq!(
            (near.outcome, &near.collisions, &near.stopped),
            (far.outcome, &far.collisions, &far.stopped),
            "{controller}"
        );
    }
}
