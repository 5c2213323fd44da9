//! Scenario files: what a good one reads as, and what a bad one is told.

use std::path::{Path, PathBuf};

use scenario::{Expected, NoObserver, RunError, RunOptions, Scenario, ScenarioError, run};
use tomlread::Document;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A scenario file placed in `scenarios/` (so `../worlds/...` resolves).
fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    let doc = Document::new(repo().join("scenarios/test.toml"), text);
    Scenario::parse(&doc)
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
