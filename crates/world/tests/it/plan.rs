//! A world's building plan against cells counted by hand.

use std::path::Path;

use world::{Kind, PlanCell, PlanOptions, World};

fn world(text: &str) -> World {
    World::parse(text, Path::new("plan.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// A 16 m × 4 m corridor: two walls 0.1 m thick on y = ±1.5, a 0.5 m box
/// at (6, 0), a standing person at (9, 0) and a 1 m × 0.5 m hole at x = 11.
const CORRIDOR: &str = r#"
[floor]
bounds = { min = [-2, -2], max = [14, 2] }

[[obstacle]]
id = "left_wall"
kind = "wall"
points = [[-2, 1.5], [14, 1.5]]
height_m = 2.0
thickness_m = 0.1

[[obstacle]]
id = "right_wall"
kind = "wall"
points = [[-2, -1.5], [14, -1.5]]
height_m = 2.0
thickness_m = 0.1

[[obstacle]]
id = "box"
kind = "box"
at = [6, 0]
size_m = [0.5, 0.5, 0.5]

[[obstacle]]
id = "pit"
kind = "drop_off"
min = [11, -0.25]
max = [12, 0.25]
depth_m = 2

[[obstacle]]
id = "someone"
kind = "person"
at = [9, 0]
"#;

#[test]
fn a_plan_draws_the_structure_cell_for_cell_and_leaves_furniture_and_people_out() {
    let w = world(CORRIDOR);
    let plan = w.plan(&PlanOptions::default()).unwrap();
    // 16 m × 4 m at 5 cm, its corner on the floor's.
    assert_eq!((plan.width, plan.height), (320, 80));
    assert_eq!(plan.origin_m, [-2.0, -2.0]);
    // Each wall fills the two rows of cells between y = 1.45 and 1.55
    // (on cell sides: no third row) along the whole 16 m: 2 × 320 × 2;
    // the hole 20 × 10 cells.
    assert_eq!(plan.occupied_cells(), 2 * 320 * 2 + 200);
    assert_eq!(plan.at(3.0, 1.47), PlanCell::Occupied);
    assert_eq!(plan.at(3.0, 1.43), PlanCell::Free);
    assert_eq!(plan.at(3.0, 1.57), PlanCell::Free);
    assert_eq!(plan.at(11.5, 0.0), PlanCell::Occupied);
    // Neither the box nor the person is structure.
    assert_eq!(plan.at(6.0, 0.0), PlanCell::Free);
    assert_eq!(plan.at(9.0, 0.0), PlanCell::Free);
    assert_eq!(plan.at(15.0, 0.0), PlanCell::Off);
    // Drawing boxes too adds the box's 10 × 10 cells, never the person.
    let mut options = PlanOptions::default();
    options.kinds.extend([Kind::Box, Kind::Person]);
    let plan = w.plan(&options).unwrap();
    assert_eq!(plan.occupied_cells(), 2 * 320 * 2 + 200 + 100);
    assert_eq!(plan.at(6.2, 0.2), PlanCell::Occupied);
    assert_eq!(plan.at(9.0, 0.0), PlanCell::Free);
}

#[test]
fn a_plan_below_a_table_top_does_not_draw_it_and_bad_resolutions_draw_nothing() {
    let w = world(CORRIDOR);
    // Drawn up to 0.4 m the 0.5 m box still stands in its cells.
    let options = PlanOptions {
        kinds: vec![Kind::Box],
        top_m: 0.4,
        ..PlanOptions::default()
    };
    assert_eq!(w.plan(&options).unwrap().occupied_cells(), 100);
    for resolution_m in [0.0, -0.05, f64::NAN, 1e-5] {
        let options = PlanOptions {
            resolution_m,
            ..PlanOptions::default()
        };
        assert!(w.plan(&options).is_none(), "{resolution_m}");
    }
}
