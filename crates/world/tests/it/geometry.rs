//! Ray casts, occupancy and motion against geometry worked out by hand.

use std::path::Path;

use nalgebra::{Point3, Vector3};
use world::{Kind, Target, World};

#[test]
fn a_world_can_be_cloned_and_shared_between_threads() {
    fn shareable<T: Clone + Send + Sync>() {}
    shareable::<World>();
    let w = world(WALL_AT_5);
    let copy = w.clone();
    let range = std::thread::spawn(move || {
        copy.cast_ray(&Point3::new(0.5, 0.0, 1.0), &Vector3::x(), 20.0, None)
            .map(|h| h.range_m)
    })
    .join()
    .unwrap();
    assert_eq!(
        range,
        w.cast_ray(&Point3::new(0.5, 0.0, 1.0), &Vector3::x(), 20.0, None)
            .map(|h| h.range_m)
    );
}

fn world(text: &str) -> World {
    World::parse(text, Path::new("test.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn unit(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z).normalize()
}

/// The id of what a ray hits, "floor", or "" for nothing.
fn hit_id(w: &World, origin: [f64; 3], dir: Vector3<f64>) -> (String, f64) {
    match w.cast_ray(&Point3::from(origin), &dir, 50.0, None) {
        None => (String::new(), f64::INFINITY),
        Some(hit) => {
            let id = match hit.target {
                Target::Floor => "floor".to_string(),
                Target::Obstacle(o) => w.obstacles()[o as usize].id.clone(),
            };
            (id, hit.range_m)
        }
    }
}

fn assert_hit(w: &World, origin: [f64; 3], dir: Vector3<f64>, id: &str, range: f64) {
    let (got, r) = hit_id(w, origin, dir);
    assert_eq!(got, id, "ray from {origin:?} along {dir:?}");
    assert!(
        (r - range).abs() < 2e-5,
        "ray from {origin:?}: range {r}, expected {range}"
    );
}

fn assert_miss(w: &World, origin: [f64; 3], dir: Vector3<f64>) {
    let (got, r) = hit_id(w, origin, dir);
    assert_eq!(got, "", "ray from {origin:?} along {dir:?} hit at {r}");
}

const WALL_AT_5: &str = r#"
[[obstacle]]
id = "w"
kind = "wall"
points = [[5, -4], [5, 4]]
thickness_m = 0.2
height_m = 2.5
"#;

#[test]
fn a_wall_at_a_known_distance() {
    let w = world(WALL_AT_5);
    // Face at x = 4.9; from x = 0.5: 4.4 m.
    assert_hit(&w, [0.5, 0.0, 1.0], Vector3::x(), "w", 4.4);
    // 30° to the left: 4.4 / cos 30°, meeting the face at y = 4.4 tan 30° = 2.54.
    let a = 30f64.to_radians();
    assert_hit(
        &w,
        [0.5, 0.0, 1.0],
        unit(a.cos(), a.sin(), 0.0),
        "w",
        4.4 / a.cos(),
    );
    let hit = w
        .cast_ray(&Point3::new(0.5, 0.0, 1.0), &Vector3::x(), 20.0, None)
        .unwrap();
    assert!((hit.normal - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-6);
    assert!((hit.point - Point3::new(4.9, 0.0, 1.0)).norm() < 1e-5);
    // Over the top (2.5 m) and past its end (y = 4): nothing.
    assert_miss(&w, [0.5, 0.0, 2.6], Vector3::x());
    assert_miss(&w, [0.5, 4.2, 1.0], Vector3::x());
    // Out of range.
    assert!(
        w.cast_ray(&Point3::new(0.5, 0.0, 1.0), &Vector3::x(), 4.0, None)
            .is_none()
    );
}

#[test]
fn the_floor_is_at_z_0() {
    let w = world(WALL_AT_5);
    // The LMS 200 tilted 12° at 1.1 m: the centre beam meets the floor at
    // 1.1 / sin 12° = 5.2906 m (before the wall: 1.1 / tan 12° = 5.175 m
    // ahead of x = -1).
    let t = 12f64.to_radians();
    let (id, r) = hit_id(&w, [-1.0, 0.0, 1.1], unit(t.cos(), 0.0, -t.sin()));
    assert_eq!(id, "floor");
    assert!((r - 1.1 / t.sin()).abs() < 2e-5, "{r}");
    let hit = w
        .cast_ray(&Point3::new(0.0, 0.0, 1.0), &-Vector3::z(), 5.0, None)
        .unwrap();
    assert_eq!(hit.target, Target::Floor);
    assert_eq!(hit.material, w.floor_material());
    assert_eq!(w.material(hit.material).name, "vinyl_floor");
    assert!((hit.normal - Vector3::z()).norm() < 1e-6);
    // The floor covers the obstacles plus 10 m.
    let (min, max) = w.bounds_xy();
    assert!(
        (min[0] - (4.9 - 10.0)).abs() < 1e-9 && (max[1] - 14.0).abs() < 1e-9,
        "{min:?} {max:?}"
    );
    // Past its edge, nothing.
    assert_eq!(w.surface_height_at(30.0, 0.0), f64::NEG_INFINITY);
}

const TABLE: &str = r#"
[[obstacle]]
id = "t"
kind = "table"
at = [2, 3]
size_m = [1.2, 0.75]
height_m = 0.75
top_thickness_m = 0.03
leg_size_m = 0.05
"#;

#[test]
fn a_table_top_and_the_space_between_its_legs() {
    let w = world(TABLE);
    // Down onto the top from 2 m: 1.25 m.
    assert_hit(&w, [2.0, 3.0, 2.0], -Vector3::z(), "t", 1.25);
    assert!((w.surface_height_at(2.0, 3.0) - 0.75).abs() < 1e-5);
    // Level with the top's edge (x = 2 - 0.6 = 1.4), from x = 0: 1.4 m.
    assert_hit(&w, [0.0, 3.0, 0.74], Vector3::x(), "t", 1.4);
    // Under the top, between the legs (at y = 3 ± 0.32): straight through.
    assert_miss(&w, [0.0, 3.0, 0.4], Vector3::x());
    // Into a leg: legs at x = 2 ± (0.6 - 0.03 - 0.025), faces 0.025 nearer.
    assert_hit(
        &w,
        [0.0, 3.0 + 0.32, 0.4],
        Vector3::x(),
        "t",
        2.0 - 0.545 - 0.025,
    );
    assert_eq!(w.height_span(0), (0.0, 0.75));
    let (lo, hi) = w.footprint_aabb(0);
    assert!((lo[0] - 1.4).abs() < 1e-12 && (hi[1] - 3.375).abs() < 1e-12);
}

#[test]
fn occupies_is_exact_for_a_table() {
    let w = world(TABLE);
    let t = w.find("t").unwrap();
    // A prism over the top, 0.7–0.8 m: the top (0.72–0.75) is in it.
    assert!(w.occupies(t, [1.9, 2.9], [2.1, 3.1], 0.7, 0.8));
    // The same cell 0.1–0.6 m: between the legs, nothing.
    assert!(!w.occupies(t, [1.9, 2.9], [2.1, 3.1], 0.1, 0.6));
    // Over a leg (x = 2.545, y = 3.32), 0.1–0.6 m: the leg.
    assert!(w.occupies(t, [2.5, 3.3], [2.6, 3.35], 0.1, 0.6));
    // Beside the table: nothing at any height.
    assert!(!w.occupies(t, [0.0, 0.0], [1.0, 1.0], 0.0, 2.0));
    // Nonsense prisms occupy nothing.
    assert!(!w.occupies(t, [2.1, 3.1], [1.9, 2.9], 0.7, 0.8));
    assert!(!w.occupies(t, [1.9, 2.9], [2.1, 3.1], f64::NAN, 0.8));
    assert!(!w.occupies(99, [1.9, 2.9], [2.1, 3.1], 0.7, 0.8));
}

const DOORWAY: &str = r#"
[[obstacle]]
id = "w"
kind = "wall"
points = [[0, 1], [10, 1]]
thickness_m = 0.12
height_m = 2.5
doorways = [{ name = "lab", at_m = 5.0, width_m = 0.9, height_m = 2.1 }]
"#;

#[test]
fn a_doorway_lets_beams_through_below_its_lintel() {
    let w = world(DOORWAY);
    // The doorway spans x 4.55..5.45 up to 2.1 m.
    assert_miss(&w, [5.0, 0.0, 1.0], Vector3::y());
    assert_miss(&w, [4.56, 0.0, 2.09], Vector3::y());
    // The lintel above 2.1 m, and the wall beside it; its face at y = 0.94.
    assert_hit(&w, [5.0, 0.0, 2.3], Vector3::y(), "w", 0.94);
    assert_hit(&w, [4.5, 0.0, 1.0], Vector3::y(), "w", 0.94);
    assert_hit(&w, [5.5, 0.0, 1.0], Vector3::y(), "w", 0.94);
}

fn door_world(door: &str) -> World {
    world(&format!(
        "{DOORWAY}\n[[obstacle]]\nid = \"d\"\nkind = \"door\"\nwall = \"w\"\ndoorway = \"lab\"\n{door}\n"
    ))
}

#[test]
fn a_closed_door_stops_beams_and_its_knob_faces_the_hallway() {
    // Opening to the left of the wall's direction (+x): to +y. The leaf,
    // 45 mm thick, is flush with the +y face (y = 1.06): y 1.015..1.06.
    let w = door_world("open_deg = 0\nthickness_m = 0.045");
    assert_hit(&w, [5.0, 0.0, 1.0], Vector3::y(), "d", 1.015);
    // Above the leaf (2.1 - 3 mm) is the lintel.
    assert_hit(&w, [5.0, 0.0, 2.2], Vector3::y(), "w", 0.94);
    // The knob: 65 mm in from the latch edge (x = 4.55 + 0.9 - 0.003 - 0.065),
    // 0.95 m up, its ball (r 28 mm) 60 mm proud of the -y face at 1.015.
    let knob_x = 4.55 + 0.9 - 0.003 - 0.065;
    assert_hit(
        &w,
        [knob_x, 0.0, 0.95],
        Vector3::y(),
        "d.knob",
        1.015 - 0.06,
    );
    // And on the other face, from beyond.
    assert_hit(
        &w,
        [knob_x, 3.0, 0.95],
        -Vector3::y(),
        "d.knob",
        3.0 - 1.06 - 0.06,
    );
    let knob = w.find("d.knob").unwrap();
    assert_eq!(w.obstacles()[knob as usize].kind, Kind::Doorknob);
    assert_eq!(w.obstacles()[knob as usize].attached_to, w.find("d"));
    assert_eq!(
        w.obstacles()[w.find("d").unwrap() as usize].attached_to,
        w.find("w")
    );
}

#[test]
fn a_door_opening_the_other_way_sits_on_the_other_face() {
    let w = door_world("opens = \"right\"\nthickness_m = 0.045");
    assert_hit(&w, [5.0, 0.0, 1.0], Vector3::y(), "d", 0.94);
}

#[test]
fn an_open_door_lets_beams_through() {
    // Opened 90° about its hinge at x = 4.55 (the start jamb), the leaf
    // stands out from the +y face along +y, occupying x 4.55..4.595.
    let w = door_world("open_deg = 90\nthickness_m = 0.045");
    assert_miss(&w, [5.0, 0.0, 1.0], Vector3::y());
    // Into the leaf's edge: it starts 3 mm out from the face at 1.06.
    assert_hit(&w, [4.57, 0.0, 1.0], Vector3::y(), "d", 1.063);
    // A double door opened fully lets the middle through too.
    let w = door_world("leaves = 2\nopen_deg = 90");
    assert_miss(&w, [5.0, 0.0, 1.0], Vector3::y());
    assert!(w.find("d.knob.start").is_some() && w.find("d.knob.end").is_some());
    // A door without a knob has none.
    let w = door_world("knob = false");
    assert!(w.find("d.knob").is_none());
}

#[test]
fn under_a_water_fountain_beams_pass_below_its_underside() {
    // On the -y face of the wall (y = 0.94), facing -y, 0.45 m deep:
    // its front at y = 0.49, from 0.68 m up to 0.86 m (the spout to 0.9 m).
    let w = world(&format!(
        "{DOORWAY}\n[[obstacle]]\nid = \"f\"\nkind = \"water_fountain\"\nat = [3, 0.94]\nyaw_deg = -90\n"
    ));
    assert_hit(&w, [3.0, -1.0, 0.5], Vector3::y(), "w", 1.94);
    assert_hit(&w, [3.0, -1.0, 0.8], Vector3::y(), "f", 1.49);
    assert_hit(&w, [3.0, 0.7, 2.0], -Vector3::z(), "f", 2.0 - 0.86);
    let f = w.find("f").unwrap();
    let (z0, z1) = w.height_span(f);
    assert!((z0 - 0.68).abs() < 1e-12 && (z1 - 0.9).abs() < 1e-12);
    // Nothing below it: a knee-height prism under it is empty.
    assert!(!w.occupies(f, [2.9, 0.6], [3.1, 0.8], 0.0, 0.6));
    assert!(w.occupies(f, [2.9, 0.6], [3.1, 0.8], 0.6, 0.7));
}

const DROP_OFF: &str = r#"
[[obstacle]]
id = "hole"
kind = "drop_off"
min = [2, -1]
max = [4, 1]
depth_m = 3
"#;

#[test]
fn a_beam_into_a_drop_off_returns_from_the_pit_bottom() {
    let w = world(DROP_OFF);
    // From (2, 0, 1) towards (3.5, 0, -3): it crosses z = 0 at x = 2.375,
    // inside the hole, and meets the bottom at range √(1.5² + 4²).
    let (id, r) = hit_id(&w, [2.0, 0.0, 1.0], unit(1.5, 0.0, -4.0));
    assert_eq!(id, "hole");
    assert!((r - (1.5f64.powi(2) + 16.0).sqrt()).abs() < 2e-5, "{r}");
    // Beside the hole the floor is there.
    assert_hit(&w, [1.0, 0.0, 1.0], -Vector3::z(), "floor", 1.0);
    assert!((w.surface_height_at(3.0, 0.0) + 3.0).abs() < 1e-5);
    assert!(w.surface_height_at(1.9, 0.0).abs() < 1e-5);
    // Level under the floor, across the pit: its far wall, at x = 4.
    assert_hit(&w, [2.5, 0.0, -1.0], Vector3::x(), "hole", 1.5);
    let o = w.find("hole").unwrap();
    assert_eq!(w.height_span(o), (-3.0, 0.0));
    assert_eq!(w.footprint_aabb(o), ([2.0, -1.0], [4.0, 1.0]));
    assert!(w.occupies(o, [3.0, 0.0], [3.1, 0.1], -0.5, -0.1));
    assert!(!w.occupies(o, [3.0, 0.0], [3.1, 0.1], 0.05, 1.0));
    assert!(!w.occupies(o, [5.0, 0.0], [5.1, 0.1], -0.5, -0.1));
}

const WALKER: &str = r#"
[[obstacle]]
id = "p"
kind = "person"
height_m = 1.7
walk = { path = [[0, -5], [4, -5]], speed_mps = 1.0, mode = "loop" }

[[obstacle]]
id = "q"
kind = "person"
walk = { path = [[0, 5], [4, 5]], speed_mps = 0.5, mode = "back_and_forth" }
"#;

/// The x of a person's centre, from its footprint.
fn torso_x(w: &World, id: &str) -> f64 {
    let (lo, hi) = w.footprint_aabb(w.find(id).unwrap());
    (lo[0] + hi[0]) / 2.0
}

#[test]
fn people_walk_their_paths() {
    let mut w = world(WALKER);
    // p walks 4 m east, then 4 m back (the loop's closing leg) at 1 m/s.
    assert!((torso_x(&w, "p") - 0.0).abs() < 1e-9);
    w.set_time(2.0);
    assert_eq!(w.time_s(), 2.0);
    assert!((torso_x(&w, "p") - 2.0).abs() < 1e-9);
    // Facing east at (2, -5): a level ray from the east at chest height
    // meets the torso (radius 0.14) at x = 2.14.
    assert_hit(&w, [10.0, -5.0, 1.2], -Vector3::x(), "p", 10.0 - 2.14);
    // From the side it meets the left arm (0.19 m out, radius 0.045).
    assert_hit(&w, [2.0, 0.0, 1.2], -Vector3::y(), "p", 5.0 - 0.19 - 0.045);
    w.set_time(5.0);
    assert!((torso_x(&w, "p") - 3.0).abs() < 1e-9);
    assert_miss(&w, [2.0, 0.0, 1.2], -Vector3::y());
    // On the closing leg, 2 m back towards the start, facing west.
    w.set_time(6.0);
    assert!((torso_x(&w, "p") - 2.0).abs() < 1e-9);
    assert_hit(&w, [2.0, 0.0, 1.2], -Vector3::y(), "p", 5.0 - 0.19 - 0.045);
    // q, at 0.5 m/s back and forth: 8 s out to x = 4, then back: x = 3 at 10 s.
    w.set_time(10.0);
    assert!((torso_x(&w, "q") - 3.0).abs() < 1e-9);
    assert_hit(
        &w,
        [10.0, 5.0, 1.2],
        -Vector3::x(),
        "q",
        10.0 - (3.0 + 0.14),
    );
    // The head is the top: 1.7 m.
    assert!((w.surface_height_at(3.0, 5.0) - 1.7).abs() < 1e-5);
    // Back to t = 2: p is at x = 2 again.
    w.set_time(2.0);
    assert_hit(&w, [10.0, -5.0, 1.2], -Vector3::x(), "p", 10.0 - 2.14);
    let d = w.displacement(w.find("p").unwrap());
    assert!((d.translation.vector - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-12);
}

#[test]
fn generic_shapes_go_where_they_are_put() {
    let w = world(
        r#"
[[obstacle]]
id = "trunk"
kind = "cylinder"
center = [10, 0, 1.5]
radius_m = 0.2
height_m = 3

[[obstacle]]
id = "crown"
kind = "sphere"
center = [10, 0, 4]
radius_m = 1.2
material = "foliage"

[[obstacle]]
id = "shelf"
kind = "cuboid"
parts = [
  { center = [0, 3, 1.5], size_m = [1, 0.3, 0.02] },
  { center = [0, 3, 1.0], size_m = [1, 0.3, 0.02], material = "metal" },
]

[[obstacle]]
id = "bar"
kind = "capsule"
center = [0, -3, 1]
radius_m = 0.05
height_m = 1
pitch_deg = 90
"#,
    );
    assert_hit(&w, [5.0, 0.0, 1.0], Vector3::x(), "trunk", 4.8);
    let hit = w
        .cast_ray(&Point3::new(5.0, 0.0, 4.0), &Vector3::x(), 20.0, None)
        .unwrap();
    assert!((hit.range_m - 3.8).abs() < 1e-5);
    assert_eq!(w.material(hit.material).name, "foliage");
    assert_hit(&w, [0.0, 3.0, 0.1], Vector3::z(), "shelf", 0.89);
    let lower = w
        .cast_ray(&Point3::new(0.0, 3.0, 0.1), &Vector3::z(), 5.0, None)
        .unwrap();
    assert_eq!(w.material(lower.material).name, "metal");
    assert_hit(&w, [0.0, 3.0, 1.2], Vector3::z(), "shelf", 0.29);
    // Pitched 90°, the capsule lies along x: 1 m long end to end.
    assert_hit(&w, [-2.0, -3.0, 1.0], Vector3::x(), "bar", 1.5);
    assert_hit(&w, [0.0, -3.0, 2.0], -Vector3::z(), "bar", 0.95);
}

#[test]
fn excluding_a_collider_continues_the_beam() {
    let w = world(
        r#"
[[obstacle]]
id = "pane"
kind = "glass_wall"
from = [2, -3]
to = [2, 3]
height_m = 2.0

[[obstacle]]
id = "tree"
kind = "cylinder"
center = [6, 0, 1.5]
radius_m = 0.3
height_m = 3
"#,
    );
    let origin = Point3::new(0.0, 0.0, 1.0);
    let pane = w.cast_ray(&origin, &Vector3::x(), 20.0, None).unwrap();
    assert!((pane.range_m - 1.995).abs() < 2e-5);
    let glass = w.material(pane.material).glass.expect("glass");
    assert_eq!(glass, world::Glass::CLEAR);
    let beyond = w
        .cast_ray(&pane.point, &Vector3::x(), 20.0, Some(pane.collider))
        .unwrap();
    assert_eq!(beyond.target, Target::Obstacle(w.find("tree").unwrap()));
    assert!((beyond.point.x - 5.7).abs() < 2e-5);
}

#[test]
fn the_highest_surface_over_a_cell_counts_whatever_covers_part_of_it() {
    let w = world(TABLE);
    let over = |x0: f64, y0: f64| w.surface_height_over([x0, y0], [x0 + 0.05, y0 + 0.05]);
    // The top spans x = 1.4 to 2.6: a cell reaching 2 cm onto it has the
    // top's height, one 5 cm short of it the floor's, one touching its
    // edge too.
    assert!((over(1.37, 2.9) - 0.75).abs() < 1e-5, "{}", over(1.37, 2.9));
    assert!(over(1.30, 2.9).abs() < 1e-5, "{}", over(1.30, 2.9));
    assert!(over(1.35, 2.9).abs() < 1e-5, "{}", over(1.35, 2.9));
    // Nothing over an empty or non-finite rectangle, or off the floor.
    assert_eq!(
        w.surface_height_over([2.0, 3.0], [2.0, 3.1]),
        f64::NEG_INFINITY
    );
    assert_eq!(
        w.surface_height_over([f64::NAN, 3.0], [2.0, 3.1]),
        f64::NEG_INFINITY
    );
    assert_eq!(over(30.0, 0.0), f64::NEG_INFINITY);

    // A drop-off (x = 2 to 4): a cell wholly over the pit has its bottom,
    // one straddling the edge the floor beside it.
    let w = world(DROP_OFF);
    assert!((w.surface_height_over([2.9, 0.0], [3.0, 0.1]) + 3.0).abs() < 1e-5);
    assert!(w.surface_height_over([1.95, 0.0], [2.05, 0.1]).abs() < 1e-5);
}
