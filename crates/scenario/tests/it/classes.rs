//! The type layer's object types against the world's truth: a corridor
//! with one of each type beside the path (`tests/data/types_corridor_world.toml`).

use std::path::Path;

use map::types::ObjectType;
use scenario::{NoObserver, Scenario, run};

/// The drive from x = 0 to 11 along y = 0 at 0.5 m/s, the seed's mount.
fn types_corridor() -> scenario::ScenarioReport {
    let text = "world = \"types_corridor_world.toml\"\n\
                [mount]\ntilt_deg = 12\nheight_m = 1.1\n\
                [path]\nwaypoints = [[0.0, 0.0], [11.0, 0.0]]\nspeed_mps = 0.5\n";
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/types_corridor.toml");
    let scenario = Scenario::parse(text, &file).unwrap_or_else(|e| panic!("{e}"));
    run(&scenario, Default::default(), &mut NoObserver)
        .unwrap()
        .report
}

#[test]
fn each_type_beside_the_path_is_found_where_it_stands() {
    let report = types_corridor();
    let classes = &report.classes;
    let json = serde_json::to_string_pretty(classes).unwrap();
    // Measured (precision, recall), and the floors each must stay above,
    // about a tenth below what was measured (a change of rules that loses
    // a tenth of an object's cells is a regression), with what each says:
    let floors = [
        // 0.983, 0.999: the floor is floor; what is taken for something
        // else is the edge of a thing a cell off.
        (ObjectType::Floor, 0.9, 0.9),
        // 0.989, 0.994: the walls, even those seen only high beside the
        // start and only low at the far end.
        (ObjectType::Wall, 0.9, 0.9),
        // 1.0, 1.0: the top and its legs, every cell and no other.
        (ObjectType::Table, 0.9, 0.9),
        // 0.976, 0.883: the fountain; its row against the wall reads as
        // the wall.
        (ObjectType::WallOverhang, 0.85, 0.75),
        // 0.968, 0.924: the box, and the IV pole's castored base.
        (ObjectType::LowObstacle, 0.85, 0.8),
        // 1.0, 0.793: the hole; its cells the scanner saw only as floor
        // at its near edge (grazed) are missed.
        (ObjectType::DropOff, 0.9, 0.65),
    ];
    for (t, precision, recall) in floors {
        let s = classes.get(t).unwrap();
        assert!(
            s.precision >= precision && s.recall >= recall,
            "{t}: {} and {} against {precision} and {recall}\n{json}",
            s.precision,
            s.recall
        );
    }
    // The IV pole's upright is 4 cells of truth (2.5 cm across, touching
    // four): measured 3 found, 3 strays elsewhere (where the walls beside
    // the start go from seen high to seen from their foot). At least half
    // of it found, and no more strays than pole.
    let pole = classes.get(ObjectType::Pole).unwrap();
    assert!(
        pole.true_positive >= 2 && pole.precision >= 0.3,
        "{pole:?}\n{json}"
    );
    // Nothing moves, and there is no glass: at most a handful of stray
    // cells (measured 0 and 0; one `other`).
    for t in [ObjectType::Moving, ObjectType::Glass, ObjectType::Other] {
        let s = classes.get(t).unwrap();
        assert!(s.truly == 0 && s.predicted <= 5, "{t}: {s:?}\n{json}");
    }
    assert!(classes.unpredicted <= 20, "{json}");
}

#[test]
fn a_nurse_crossing_ahead_leaves_moving_cells_and_is_scored_as_moving() {
    // The robot drives to x = 3.5 and stands there 8 s while the nurse
    // walks back and forth across the corridor at x = 5.
    let text = "world = \"walker_crossing_world.toml\"\n\
                [mount]\ntilt_deg = 12\nheight_m = 1.1\n\
                [path]\nwaypoints = [[0.0, 0.0], [3.5, 0.0]]\nspeed_mps = 0.5\nlinger_s = 8.0\n";
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/nurse_ahead.toml");
    let scenario = Scenario::parse(text, &file).unwrap_or_else(|e| panic!("{e}"));
    let report = run(&scenario, Default::default(), &mut NoObserver)
        .unwrap()
        .report;
    let json = serde_json::to_string_pretty(&report.classes).unwrap();
    // Measured: 79 cells called moving, 74 of them where she walked
    // (precision 0.937); of the 259 cells she stood in when they were
    // last seen, or left a moment before and the layer called moving,
    // 74 (recall 0.286): while she stands in a cell it reads by its
    // shape (the world has no table, pole or wall overhang, yet 23, 26
    // and 62 cells were called so: her, and what the map kept of her),
    // and only her trail, the lethal evidence that came and went, as
    // moving. What is called
    // moving must be where she walked (at least 0.8), and a fifth of her
    // cells at least must be found moving.
    let moving = report.classes.get(ObjectType::Moving).unwrap();
    assert!(
        moving.predicted >= 40 && moving.precision >= 0.8 && moving.recall >= 0.2,
        "{moving:?}\n{json}"
    );
    // The walls are walls all the same (measured 0.891 and 0.974).
    let wall = report.classes.get(ObjectType::Wall).unwrap();
    assert!(
        wall.precision >= 0.8 && wall.recall >= 0.9,
        "{wall:?}\n{json}"
    );
}
