//! The floor's own edge is a drop-off: a map that marks the missing floor
//! beyond it is right, not false.

use std::path::Path;

use scenario::{NoObserver, Scenario, Status, run};

fn bare_floor_run(world: &str) -> scenario::ScenarioReport {
    let text = format!(
        "world = \"../tests/data/{world}\"\n\
         [mount]\ntilt_deg = 12\nheight_m = 1.1\n\
         [path]\nwaypoints = [[0.0, 0.0], [8.0, 0.0]]\n\
         [expect]\nothers = \"any\"\n\
         [[expect.obstacle]]\nid = \"chair\"\nstatus = \"detected\"\nmin_warning_m = 1.0\n"
    );
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/bare_floor.toml");
    let scenario = Scenario::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    run(&scenario, Default::default(), &mut NoObserver)
        .unwrap()
        .report
}

#[test]
fn a_mesh_chair_is_detected_like_the_same_chair_of_boxes() {
    let (boxes, mesh) = (
        bare_floor_run("bare_floor_chair_world.toml"),
        bare_floor_run("bare_floor_mesh_chair_world.toml"),
    );
    let warning = |r: &scenario::ScenarioReport| {
        let chair = r.obstacles.iter().find(|o| o.id == "chair").unwrap();
        assert_eq!(chair.status, Status::Detected, "{}", r.table());
        chair.warning_distance_m.unwrap()
    };
    assert!(mesh.passed, "{}", mesh.table());
    assert!(
        (warning(&boxes) - warning(&mesh)).abs() < 0.3,
        "{} vs {}",
        warning(&boxes),
        warning(&mesh)
    );
}

#[test]
fn a_bare_floor_with_one_chair_has_no_false_positives_beyond_its_edge() {
    // 16 × 6 m of floor and nothing around it: the tilted scanner's side
    // beams run off the floor's edge and return nothing (or from below),
    // and the mapper rightly marks the floor missing there. Those cells
    // are the floor's edge, a drop-off, not false positives; the chair is
    // caught as before.
    let report = bare_floor_run("bare_floor_chair_world.toml");
    assert!(report.passed, "{}", report.table());
    assert!(report.observed_cells > 10_000);
    assert!(
        report.false_positive_fraction < 0.005,
        "{}",
        report.false_positive_fraction
    );
    let chair = report.obstacles.iter().find(|o| o.id == "chair").unwrap();
    assert_eq!(chair.status, Status::Detected);
}
