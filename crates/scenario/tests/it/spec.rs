//! Scenario files: what a good one reads as, and what a bad one is told.

use std::path::{Path, PathBuf};

use scenario::{Expected, NoObserver, RunError, RunOptions, Scenario, ScenarioError, run};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A scenario file placed in `scenarios/` (so `../worlds/...` resolves).
fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::parse(text, &repo().join("scenarios/test.toml"))
}

fn errors(text: &str) -> Vec<String> {
    match parse(text) {
        Ok(_) => panic!("expected errors"),
        Err(ScenarioError::File(errors)) => errors
            .iter()
            .map(|e| format!("{}:{}: {}", e.line, e.column, e.message))
            .collect(),
        Err(other) => vec![other.to_string()],
    }
}

const GOOD: &str = r#"
world = "../worlds/empty.toml"
seed = 7

[mount]
tilt_deg = 12
height_m = 1.1

[path]
waypoints = [[0, 0], [2, 0]]
speed_mps = 0.5

[[expect.obstacle]]
id = "nothing"
status = "detected"
min_warning_m = 1.0
"#;

#[test]
fn a_minimal_scenario_takes_the_documented_defaults() {
    let s = parse(GOOD).unwrap();
    assert_eq!(s.name, "test");
    assert_eq!(s.seed, 7);
    assert_eq!(s.variant, scan::Variant::FOV180_RES05);
    assert_eq!(s.units, scan::Units::Mm);
    assert!((s.mount.tilt_deg() - 12.0).abs() < 1e-12);
    assert_eq!(s.map.resolution_m, 0.05);
    assert_eq!(s.map.size_m, 16.0);
    assert_eq!(s.robot.step_height_m, 0.03);
    assert_eq!(s.expect.max_false_positive_fraction, 0.02);
    assert_eq!(s.expect.obstacles[0].status, Expected::Detected);
    assert_eq!(s.expect.obstacles[0].at, (14, 6));
    assert!(s.world.ends_with("worlds/empty.toml"));
    // 0.5 m/s with 0.5 s reaction and 0.5 m/s² braking: 0.25 + 0.25 m.
    assert!((s.robot.stopping_distance_m(0.5) - 0.5).abs() < 1e-12);
}

#[test]
fn unknown_keys_are_named_where_they_stand() {
    let text = GOOD.replace("tilt_deg = 12", "tilt_deg = 12\ntitl_deg = 3");
    let e = errors(&text);
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(e[0].starts_with("7:1: unknown key `titl_deg`"), "{e:?}");
    assert!(e[0].contains("tilt_deg"), "{e:?}");
}

#[test]
fn nonsense_values_are_refused_at_their_position() {
    let text = GOOD
        .replace("height_m = 1.1", "height_m = -1.1")
        .replace("speed_mps = 0.5", "speed_mps = nan");
    let e = errors(&text);
    assert_eq!(e.len(), 2, "{e:?}");
    assert!(e[0].starts_with("7:12: `height_m` must be"), "{e:?}");
    assert!(e[1].starts_with("11:13: `speed_mps` must be"), "{e:?}");
    let steep = GOOD.replace("tilt_deg = 12", "tilt_deg = 95");
    assert!(errors(&steep)[0].contains("`tilt_deg` must be between -89.9 and 89.9"));
    let variant = format!("{GOOD}[scanner]\nvariant = \"180/0.25\"\n");
    let e = errors(&variant);
    assert!(
        e[0].starts_with("18:11: `180/0.25` is not an LMS 200 variant"),
        "{e:?}"
    );
}

#[test]
fn a_missing_section_or_a_syntax_error_says_so() {
    let e = errors("world = \"x.toml\"\n[path]\nwaypoints = [[0, 0]]\n");
    assert!(e.iter().any(|m| m.contains("`mount`")), "{e:?}");
    let e = errors("world = \"x.toml\"\n[mount\n");
    assert!(e[0].starts_with("2:"), "{e:?}");
}

#[test]
fn no_input_makes_the_reader_panic() {
    let mut text = GOOD.as_bytes().to_vec();
    for i in 0..text.len() {
        let saved = text[i];
        for b in [b'[', b']', b'"', b'=', b'\n', b'x', b'0', 0xff] {
            text[i] = b;
            if let Ok(s) = std::str::from_utf8(&text) {
                let _ = parse(s);
            }
        }
        text[i] = saved;
        let _ = parse(std::str::from_utf8(&text[..i]).unwrap_or(""));
    }
}

#[test]
fn a_missing_world_and_an_unknown_obstacle_are_named() {
    let missing = parse(&GOOD.replace("empty.toml", "nowhere.toml")).unwrap();
    let Err(err) = run(&missing, RunOptions::default(), &mut NoObserver) else {
        panic!("ran without a world");
    };
    let message = format!("{err:#}");
    assert!(message.contains("test.toml:2:9"), "{message}");
    assert!(message.contains("nowhere.toml"), "{message}");

    let unknown = parse(GOOD).unwrap();
    match run(&unknown, RunOptions::default(), &mut NoObserver) {
        Err(RunError::UnknownObstacle { at, id, .. }) => {
            assert!(at.ends_with("test.toml:14:6"), "{at}");
            assert_eq!(id, "nothing");
        }
        Err(other) => panic!("{other}"),
        Ok(_) => panic!("ran with an unknown obstacle"),
    }
}

#[test]
fn statuses_and_expectations_serialise_as_the_words_of_files_and_reports() {
    use scenario::Status;
    let expected = [
        (Expected::Detected, "detected"),
        (Expected::Missed, "missed"),
        (Expected::Unobservable, "unobservable"),
        (Expected::NotDetected, "not_detected"),
        (Expected::Any, "any"),
    ];
    for (e, word) in expected {
        assert_eq!(e.name(), word);
        assert_eq!(serde_json::to_string(&e).unwrap(), format!("\"{word}\""));
        assert_eq!(
            serde_json::from_str::<Expected>(&format!("\"{word}\"")).unwrap(),
            e
        );
    }
    assert_eq!(Expected::NAMES, expected.map(|(_, word)| word));
    for (s, word) in [
        (Status::Detected, "detected"),
        (Status::Missed, "missed"),
        (Status::Unobservable, "unobservable"),
    ] {
        assert_eq!(s.name(), word);
        assert_eq!(serde_json::to_string(&s).unwrap(), format!("\"{word}\""));
    }
}

#[test]
fn an_obstacle_is_held_to_its_own_expectation_or_the_others_and_to_the_stopping_distance() {
    let text = GOOD.replace(
        "[[expect.obstacle]]",
        "[expect]\nothers = \"not_detected\"\nothers_min_warning_m = 0.2\n\n[[expect.obstacle]]",
    );
    let s = parse(&text).unwrap();
    let listed = s.expect.for_obstacle("nothing");
    assert_eq!(listed.status, Expected::Detected);
    assert_eq!(listed.min_warning_m, Some(1.0));
    let other = s.expect.for_obstacle("anything else");
    assert_eq!(other.status, Expected::NotDetected);
    assert_eq!(other.min_warning_m, Some(0.2));
    // Without `stop_in_time` only what the file asks for counts.
    assert_eq!(s.stopping_requirement_m(), None);
    assert_eq!(s.required_warning_m("nothing"), Some(1.0));
    assert_eq!(s.required_warning_m("anything else"), Some(0.2));
    // With it, the 0.5 m stopping distance at 0.5 m/s when that is larger.
    let stopping = parse(&text.replace("[expect]", "[expect]\nstop_in_time = true")).unwrap();
    assert_eq!(stopping.stopping_requirement_m(), Some(0.5));
    assert_eq!(stopping.required_warning_m("nothing"), Some(1.0));
    assert_eq!(stopping.required_warning_m("anything else"), Some(0.5));
    let none = scenario::Expectation {
        status: Expected::Detected,
        min_warning_m: None,
    };
    assert_eq!(none.required_warning_m(None), None);
    assert_eq!(none.required_warning_m(Some(0.7)), Some(0.7));
}

#[test]
fn the_judge_is_configured_from_the_map_the_robot_and_the_judge_tables() {
    let text = GOOD.replace(
        "[[expect.obstacle]]",
        "[map]\nresolution_m = 0.1\n\n[robot]\nheight_m = 0.9\n\n[judge]\ndetect_fraction = 0.4\nmin_swept_share = 0.3\ngrace_s = 2.0\n\n[[expect.obstacle]]",
    );
    let s = parse(&text).unwrap();
    let config = s.judge_config();
    assert_eq!(config.resolution_m, 0.1);
    assert_eq!(config.robot, s.robot);
    assert_eq!(config.robot.height_m, 0.9);
    assert_eq!(config.detect_fraction, 0.4);
    assert_eq!(config.min_swept_share, 0.3);
    assert_eq!(config.grace_s, 2.0);
}

#[test]
fn a_scenario_parsed_from_text_is_named_after_its_path_and_finds_its_world_beside_it() {
    let s = Scenario::parse(GOOD, Path::new("/somewhere/suite/corridor.toml")).unwrap();
    assert_eq!(s.name, "corridor");
    assert_eq!(s.file, Path::new("/somewhere/suite/corridor.toml"));
    assert_eq!(s.world, Path::new("/somewhere/suite/../worlds/empty.toml"));
    let loaded = Scenario::load(&repo().join("scenarios/nist_hallway.toml")).unwrap();
    let text = std::fs::read_to_string(&loaded.file).unwrap();
    assert_eq!(Scenario::parse(&text, &loaded.file).unwrap(), loaded);
}

#[test]
fn the_controller_and_people_take_their_defaults_and_bad_values_are_named() {
    let open = parse(GOOD).unwrap();
    assert_eq!(open.controller, scenario::ControllerSpec::OPEN);
    assert!(open.people.react, "people make way by default");
    assert_eq!(open.expect.outcome, None);
    assert!(!open.expect.no_collision);
    let text = format!(
        "{GOOD}\n[controller]\nkind = \"avoid\"\nmargin_m = 0.5\n[people]\nreact = false\nyield_distance_m = 2.0\n"
    );
    let closed = parse(&text).unwrap();
    assert_eq!(closed.controller.kind, scenario::ControllerKind::Avoid);
    assert_eq!(closed.controller.margin_m, 0.5);
    assert!(!closed.people.react);
    assert_eq!(closed.people.yield_distance_m, 2.0);
    let bad = GOOD.replace(
        "[[expect.obstacle]]",
        "[controller]\nkind = \"drift\"\ngive_up_s = -1\n[expect]\noutcome = \"arrived\"\nno_collision = 1\n[[expect.obstacle]]",
    );
    assert_eq!(
        errors(&bad),
        [
            "14:8: `kind` must be one of \"open\", \"stop\", \"avoid\", found \"drift\"",
            "15:13: `give_up_s` must be greater than 0 and at most 10000, found -1",
            "17:11: `outcome` must be one of \"reached_goal\", \"stopped\", \"collided\", \"stuck\", found \"arrived\"",
            "18:16: `no_collision` must be true or false, found integer",
        ]
    );
}
