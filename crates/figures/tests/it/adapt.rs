//! The adapters against truth worked out by hand: cell classes and
//! positions, obstacle ids and extents, outlines, scan points, and a run's
//! robot pose.

use std::f64::consts::FRAC_PI_2;
use std::path::Path;

use figures::{
    BUILDING_KINDS, Snapshot, View, convex_hull, figure_path, obstacle_meshes, obstacle_outlines,
    render_cell, render_grid, scan_plot, scan_points_world,
};
use map::{Class, MapConfig, Mapper, synth::Scene, synth::SceneBox};
use render::{Cell, CellClass};
use scan::{Beam, Motion, Mount, Pose2, Reading, Scan, StampedPose, Units, Variant};
use scenario::{NoObserver, RunOptions, Scenario};
use world::World;

fn mount() -> Mount {
    Mount::from_tilt_height_deg(12.0, 1.1).unwrap()
}

/// Three stationary scans at the origin of a scene.
fn mapped(scene: &Scene) -> Mapper {
    let mut mapper = Mapper::new(MapConfig::default(), mount()).unwrap();
    for i in 0..3u64 {
        let t = i as f64 * 0.03;
        let motion = Motion::stationary(Pose2::default(), t);
        mapper.integrate(&scene.scan(Variant::FOV180_RES05, Units::Mm, &mount(), motion, i, t));
    }
    mapper
}

#[test]
fn a_fresh_map_is_unseen_everywhere_and_placed_around_the_origin() {
    let mapper = Mapper::new(MapConfig::default(), mount()).unwrap();
    let grid = render_grid(mapper.grid());
    // 16 m at 5 cm: 320 cells a side, the window's centre cell (0, 0) at
    // index 160, so the window starts at world cell −160, −8 m.
    assert_eq!((grid.width, grid.height), (320, 320));
    assert_eq!(grid.resolution_m, 0.05);
    assert_eq!((grid.origin_x_m, grid.origin_y_m), (-8.0, -8.0));
    assert!(grid.cells.iter().all(|c| *c == Cell::UNSEEN));
    assert_eq!(render_cell(&map::Cell::default()), Cell::UNSEEN);
}

#[test]
fn a_cell_the_scanner_never_saw_is_unseen_and_the_floor_it_saw_is_floor() {
    let mapper = mapped(&Scene::default());
    let grid = render_grid(mapper.grid());
    // The 180° field looks ahead: nothing behind the sensor is ever reached.
    let (col, row) = grid.cell_at(-3.0, 0.5).unwrap();
    assert_eq!(grid.get(col, row), Some(&Cell::UNSEEN));
    // The tilted plane meets the floor 1.1 / tan 12° = 5.175 m ahead.
    let (col, row) = grid.cell_at(5.17, 0.0).unwrap();
    let floor = grid.get(col, row).unwrap();
    assert!(floor.known);
    assert_eq!(floor.class, CellClass::Floor);
    assert!(!floor.lethal);
    assert!(floor.elevation_m.abs() < 0.03, "{}", floor.elevation_m);
}

#[test]
fn an_obstacle_cell_is_an_obstacle_in_the_same_place_at_its_height() {
    // A box 0.6 m high whose face is 3.02 m ahead: the centre beam meets it
    // 1.1 − 3.02 tan 12° = 0.458 m up.
    let scene = Scene {
        boxes: vec![SceneBox::solid([3.02, -0.5, 0.0], [3.3, 0.5, 0.6])],
        ..Scene::default()
    };
    let mapper = mapped(&scene);
    let map_cell = mapper.grid().get(mapper.grid().cell_of(3.03, 0.0)).unwrap();
    assert_eq!(map_cell.class, Class::Obstacle);
    let grid = render_grid(mapper.grid());
    // World cell (floor(3.03 / 0.05), 0) = (60, 0) is column 60 + 160, row 160.
    assert_eq!(grid.cell_at(3.03, 0.0), Some((220, 160)));
    let cell = grid.get(220, 160).unwrap();
    assert!(cell.known && cell.lethal);
    assert_eq!(cell.class, CellClass::Obstacle);
    assert!(
        cell.elevation_m > 0.45 && cell.elevation_m < 0.62,
        "{}",
        cell.elevation_m
    );
    // The floor in front of the box was not hidden: floor.
    let (col, row) = grid.cell_at(2.0, 0.0).unwrap();
    let before = grid.get(col, row).unwrap();
    assert!(before.known && !before.lethal);
}

#[test]
fn every_map_class_has_its_render_class() {
    use figures::render_class;
    let pairs = [
        (Class::Unknown, CellClass::Unknown),
        (Class::Floor, CellClass::Floor),
        (Class::Obstacle, CellClass::Obstacle),
        (Class::Overhang, CellClass::Overhang),
        (Class::DropOff, CellClass::DropOff),
    ];
    for (map_class, render_class_) in pairs {
        assert_eq!(render_class(map_class), render_class_);
    }
}

const WORLD: &str = r#"
[[obstacle]]
id = "crate"
kind = "box"
at = [2, 1]
yaw_deg = 30
size_m = [0.4, 0.2, 0.5]

[[obstacle]]
id = "desk"
kind = "table"
at = [4, -1]
size_m = [1.2, 0.6]
height_m = 0.75

[[obstacle]]
id = "post"
kind = "pillar"
shape = "round"
at = [-3, 0]
width_m = 0.4
height_m = 2

[[obstacle]]
id = "far_away"
kind = "box"
at = [50, 50]
"#;

fn world() -> World {
    World::parse(WORLD, Path::new("figures-test.toml")).unwrap()
}

#[test]
fn meshes_carry_their_obstacles_ids_kinds_and_extents() {
    let world = world();
    let meshes = obstacle_meshes(&world).unwrap();
    let ids: Vec<&str> = meshes.iter().map(|m| m.id.as_str()).collect();
    assert_eq!(ids, ["crate", "desk", "post", "far_away"]);
    let kinds: Vec<&str> = meshes.iter().map(|m| m.kind.as_str()).collect();
    assert_eq!(kinds, ["box", "table", "pillar", "box"]);
    let bounds = |i: usize| {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &meshes[i].positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    };
    let close = |a: f32, b: f64| (f64::from(a) - b).abs() < 1e-5;
    // The desk: 1.2 × 0.6 centred on (4, −1), its top's surface at 0.75 m.
    let (lo, hi) = bounds(1);
    assert!(close(lo[0], 3.4) && close(hi[0], 4.6), "{lo:?} {hi:?}");
    assert!(close(lo[1], -1.3) && close(hi[1], -0.7), "{lo:?} {hi:?}");
    assert!(close(lo[2], 0.0) && close(hi[2], 0.75), "{lo:?} {hi:?}");
    // The crate turned 30°: its corners reach 0.2 cos 30° + 0.1 sin 30° =
    // 0.2232 along x and 0.2 sin 30° + 0.1 cos 30° = 0.1866 along y.
    let (lo, hi) = bounds(0);
    let (hx, hy) = (
        0.2 * 30f64.to_radians().cos() + 0.1 * 30f64.to_radians().sin(),
        0.2 * 30f64.to_radians().sin() + 0.1 * 30f64.to_radians().cos(),
    );
    assert!(
        close(lo[0], 2.0 - hx) && close(hi[0], 2.0 + hx),
        "{lo:?} {hi:?}"
    );
    assert!(
        close(lo[1], 1.0 - hy) && close(hi[1], 1.0 + hy),
        "{lo:?} {hi:?}"
    );
    assert!(close(hi[2], 0.5));
    for mesh in &meshes {
        assert!(!mesh.indices.is_empty(), "{}", mesh.id);
        let n = mesh.positions.len() as u32;
        assert!(mesh.indices.iter().flatten().all(|&i| i < n), "{}", mesh.id);
    }
}

#[test]
fn outlines_are_the_parts_plan_shapes_with_the_id_on_the_largest() {
    let world = world();
    let outlines = obstacle_outlines(&world, (-8.0, -8.0, 8.0, 8.0));
    // The far box lies outside the window; the desk's legs lie under its top.
    let labels: Vec<&str> = outlines
        .iter()
        .map(|o| o.label.as_str())
        .filter(|l| !l.is_empty())
        .collect();
    assert_eq!(labels, ["crate", "desk", "post"]);
    assert_eq!(outlines.len(), 3, "one outline per obstacle here");

    // The crate: a 0.4 × 0.2 rectangle turned 30° about (2, 1).
    let crate_ = &outlines[0];
    assert_eq!(crate_.points_xy.len(), 4);
    let (s, c) = 30f64.to_radians().sin_cos();
    for (lx, ly) in [(0.2, 0.1), (-0.2, 0.1), (-0.2, -0.1), (0.2, -0.1)] {
        let corner = [2.0 + c * lx - s * ly, 1.0 + s * lx + c * ly];
        assert!(
            crate_
                .points_xy
                .iter()
                .any(|p| (p[0] - corner[0]).hypot(p[1] - corner[1]) < 1e-9),
            "corner {corner:?} not in {:?}",
            crate_.points_xy
        );
    }
    // The desk's top: 1.2 × 0.6 about (4, −1).
    let desk = &outlines[1];
    let xs = desk.points_xy.iter().map(|p| p[0]);
    let ys = desk.points_xy.iter().map(|p| p[1]);
    assert!((xs.clone().fold(f64::INFINITY, f64::min) - 3.4).abs() < 1e-9);
    assert!((xs.fold(f64::NEG_INFINITY, f64::max) - 4.6).abs() < 1e-9);
    assert!((ys.clone().fold(f64::INFINITY, f64::min) + 1.3).abs() < 1e-9);
    assert!((ys.fold(f64::NEG_INFINITY, f64::max) + 0.7).abs() < 1e-9);
    // The round pillar: a 24-gon of radius 0.2 about (−3, 0).
    let post = &outlines[2];
    assert_eq!(post.points_xy.len(), 24);
    for p in &post.points_xy {
        assert!(((p[0] + 3.0).hypot(p[1]) - 0.2).abs() < 1e-9, "{p:?}");
    }
}

#[test]
fn the_hull_of_a_square_with_inner_and_edge_points_is_its_corners() {
    let hull = convex_hull(vec![
        [0.0, 0.0],
        [1.0, 0.0],
        [0.5, 0.0],
        [1.0, 1.0],
        [0.5, 0.5],
        [0.0, 1.0],
        [0.0, 1.0],
        [f64::NAN, 3.0],
    ]);
    assert_eq!(hull, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
}

fn beam(angle_deg: f64, t_s: f64, reading: Reading) -> Beam {
    Beam {
        angle_rad: angle_deg.to_radians(),
        t_s,
        reading,
    }
}

#[test]
fn scan_points_are_placed_from_each_beams_own_pose() {
    let mut mount = mount();
    mount.forward_m = 0.3;
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
    // The vehicle drives 1 m along +x during the scan (over 1 s, for round numbers).
    scan.motion = Motion {
        start: StampedPose {
            t_s: 0.0,
            pose: Pose2::new(0.0, 0.0, 0.0),
        },
        end: StampedPose {
            t_s: 1.0,
            pose: Pose2::new(1.0, 0.0, 0.0),
        },
    };
    scan.beams = vec![
        beam(0.0, 0.0, Reading::Range(2.0)),
        beam(45.0, 0.25, Reading::NoEcho),
        beam(90.0, 0.5, Reading::Range(4.0)),
        beam(180.0, 1.0, Reading::Dazzled),
    ];
    let points = scan_points_world(&scan, &mount);
    assert_eq!(points.len(), 2);
    // The 0° beam points right (−y), level in the tilted plane: from the
    // sensor at (0.3, 0, 1.1) it ends 2 m to the right.
    let close = |p: [f64; 3], q: [f64; 3]| (0..3).all(|k| (p[k] - q[k]).abs() < 1e-9);
    assert!(close(points[0], [0.3, -2.0, 1.1]), "{:?}", points[0]);
    // The 90° beam at t = 0.5 s leaves from x = 0.5 + 0.3, 12° down.
    let (s, c) = 12f64.to_radians().sin_cos();
    assert!(
        close(points[1], [0.8 + 4.0 * c, 0.0, 1.1 - 4.0 * s]),
        "{:?}",
        points[1]
    );

    // Turned by 90°, the vehicle's forward is world +y.
    scan.motion = Motion::stationary(Pose2::new(2.0, 3.0, FRAC_PI_2), 0.0);
    let points = scan_points_world(&scan, &mount);
    assert!(
        close(points[1], [2.0, 3.0 + 0.3 + 4.0 * c, 1.1 - 4.0 * s]),
        "{:?}",
        points[1]
    );
}

#[test]
fn the_scan_plot_keeps_angles_and_ranges_and_rings_at_the_range_limit() {
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
    scan.beams = vec![
        beam(0.0, 0.0, Reading::Range(2.5)),
        beam(1.0, 0.0, Reading::NoEcho),
        beam(2.0, 0.0, Reading::Invalid),
        beam(3.0, 0.0, Reading::Range(5.25)),
    ];
    let plot = scan_plot(&scan, Some("t".into()));
    assert_eq!(
        plot.angles_rad,
        [0.0, 1f64.to_radians(), 2f64.to_radians(), 3f64.to_radians()]
    );
    assert_eq!(plot.ranges_m, [Some(2.5), None, None, Some(5.25)]);
    // mm mode: the no-echo code 8183 at 1 mm is 8.183 m.
    assert_eq!(plot.max_range_m, 8.183);
    assert_eq!(plot.title.as_deref(), Some("t"));
}

#[test]
fn views_have_their_names_and_paths() {
    let names: Vec<String> = View::ALL.iter().map(|v| v.to_string()).collect();
    assert_eq!(names, ["top", "3d", "scan", "types"]);
    for view in View::ALL {
        assert_eq!(view.name().parse::<View>().unwrap(), view);
    }
    assert!("side".parse::<View>().is_err());
    assert_eq!(
        figure_path(Path::new("out"), "hall", View::ThreeD),
        Path::new("out/hall-3d.png")
    );
}

#[test]
fn a_run_snapshot_has_the_robot_where_the_map_put_it() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/nist_hallway.toml");
    let scenario = Scenario::load(&path).unwrap();
    let outcome = scenario::run(
        &scenario,
        RunOptions { until_s: Some(1.0) },
        &mut NoObserver,
    )
    .unwrap();
    let snapshot = Snapshot::of_run(&scenario, &outcome);
    let end = outcome.last_scan.motion.end;
    // The odometry pose passes through untouched; without odometry noise
    // it is the true pose: from (0.5, 0) heading +x, 1 s speeding up at
    // 0.5 m/s² (0.25 m), then at 0.5 m/s.
    assert_eq!(snapshot.robot.pose.x_m, end.pose.x);
    assert_eq!(snapshot.robot.pose.y_m, end.pose.y);
    assert_eq!(snapshot.robot.pose.yaw_rad, end.pose.yaw);
    assert!(end.t_s > 1.0);
    assert!(
        (end.pose.x - (0.75 + 0.5 * (end.t_s - 1.0))).abs() < 1e-6,
        "{end:?}"
    );
    assert!((end.pose.x - outcome.true_pose.x).abs() < 1e-9);
    assert_eq!(snapshot.robot.footprint.length_m, 0.6);
    assert_eq!(snapshot.robot.footprint.width_m, 0.5);
    assert_eq!(snapshot.robot_height_m, 1.6);

    let top = snapshot.top_scene();
    assert_eq!(top.robot, snapshot.robot);
    let title = top.title.unwrap();
    assert!(title.starts_with("nist_hallway"), "{title}");
    // The robot's cell is the map window's centre cell.
    assert_eq!(top.grid.cell_at(end.pose.x, end.pose.y), Some((160, 160)));
    // The wastebasket 5 m ahead is in the window and outlined; the walls
    // are the building, shown by the map alone.
    assert!(top.outlines.iter().any(|o| o.label == "wastebasket"));
    assert!(!top.outlines.iter().any(|o| o.label.ends_with("_wall")));
    let scene = snapshot.scene_3d().unwrap();
    let things: Vec<&str> = outcome
        .world
        .obstacles()
        .iter()
        .filter(|o| !BUILDING_KINDS.contains(&o.kind))
        .map(|o| o.id.as_str())
        .collect();
    let drawn: Vec<&str> = scene.obstacles.iter().map(|m| m.id.as_str()).collect();
    assert_eq!(drawn, things);
    assert!(drawn.contains(&"wastebasket") && drawn.contains(&"wall_cabinet"));
    assert!(!drawn.contains(&"north_wall"));
    assert_eq!(scene.scan_points.len(), top.scan_points_xy.len());
}

#[test]
fn a_mapper_snapshot_puts_the_robot_at_the_last_scans_end_pose() {
    let mut mapper = Mapper::new(MapConfig::default(), mount()).unwrap();
    let motion = Motion {
        start: StampedPose {
            t_s: 0.0,
            pose: Pose2::new(0.0, 0.0, 0.0),
        },
        end: StampedPose {
            t_s: 0.0266,
            pose: Pose2::new(0.02, 0.01, 0.1),
        },
    };
    let scan = Scene::default().scan(Variant::FOV180_RES05, Units::Mm, &mount(), motion, 0, 0.0);
    mapper.integrate(&scan);
    let snapshot = Snapshot::of_mapper("device", &mapper, &scan, None, None);
    assert_eq!(
        (
            snapshot.robot.pose.x_m,
            snapshot.robot.pose.y_m,
            snapshot.robot.pose.yaw_rad
        ),
        (0.02, 0.01, 0.1)
    );
    assert_eq!(snapshot.robot.footprint, render::Footprint::default());
    // The map's own robot (1.2 m by default) when no scenario says.
    assert_eq!(snapshot.robot_height_m, 1.2);
    assert_eq!(snapshot.mount, mount());
    assert!(snapshot.top_scene().outlines.is_empty());
    assert!(snapshot.scene_3d().unwrap().obstacles.is_empty());
    assert_eq!(snapshot.t_s(), 0.0266);
}

#[test]
fn the_types_view_colours_cells_by_the_type_layer_and_only_a_run_has_one() {
    // The corridor with one of each type: its south wall's face at
    // y = −1.5 from x = −1 to 14.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/types_corridor.toml");
    let scenario = Scenario::load(&path).unwrap();
    let outcome = scenario::run(
        &scenario,
        RunOptions { until_s: Some(8.0) },
        &mut NoObserver,
    )
    .unwrap();
    let snapshot = Snapshot::of_run(&scenario, &outcome);
    let scene = snapshot.types_scene().expect("a run keeps a type layer");
    assert_eq!(scene.type_names[1], "wall");
    assert_eq!(scene.type_names.len(), map::types::ObjectType::ALL.len());
    let g = &scene.grid;
    let at = |x: f64, y: f64| {
        let col = ((x - g.origin_x_m) / g.resolution_m).floor() as usize;
        let row = ((y - g.origin_y_m) / g.resolution_m).floor() as usize;
        g.cells[row * g.width as usize + col]
    };
    // The wall's face cell is a wall; the open floor has no type drawn.
    assert_eq!(at(4.0, -1.52).object_type, Some(1));
    assert_eq!(at(4.0, 0.0).object_type, None);
    assert!(at(4.0, 0.0).known);
    // The plain top view draws no types; a replay's snapshot has no layer.
    assert!(
        snapshot
            .top_scene()
            .grid
            .cells
            .iter()
            .all(|c| c.object_type.is_none())
    );
    let bare = Snapshot::of_mapper("m", &outcome.mapper, &outcome.last_scan, None, None);
    assert!(bare.types_scene().is_none());
}
