//! The floor's own edge is a drop-off: a map that marks the missing floor
//! beyond it is right, not false.

use std::path::Path;

use scenario::{NoObserver, Scenario, Status, run};

#[test]
fn a_bare_floor_with_one_chair_has_no_false_positives_beyond_its_edge() {
    // 16 × 6 m of floor and nothing around it: the tilted scanner's side
    // beams run off the floor's edge and return nothing (or from below),
    // and the mapper rightly marks the floor missing there. Those cells
    // are the floor's edge, a drop-off, not false positives; the chair is
    // caught as before.
    let text = "world = \"../tests/data/bare_floor_chair_world.toml\"\n\
                [mount]\ntilt_deg = 12\nheight_m = 1.1\n\
                [path]\nwaypoints = [[0.0, 0.0], [8.0, 0.0]]\n\
                [expect]\nothers = \"any\"\n\
                [[expect.obstacle]]\nid = \"chair\"\nstatus = \"detected\"\nmin_warning_m = 1.0\n";
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/bare_floor.toml");
    let scenario = Scenario::parse(text, &path).unwrap_or_else(|e| panic!("{e}"));
    let report = run(&scenario, Default::default(), &mut NoObserver)
        .unwrap()
        .report;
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
