//! Floors that slope and step: `[[floor]]` patches over the ground floor,
//! holes at any yaw, and the errors their keys give. Every height below is
//! worked out by hand from the file's numbers.

use std::path::Path;

use nalgebra::{Point3, Vector3};
use world::{Kind, Target, World};

/// A ground floor 20 × 10 m; a 1:12 ramp (rise 0.5 m over a run of 6 m)
/// from x = 4 to x = 10 across y = −1..1 rising toward +x; a landing at
/// 0.5 m beyond it; a 13 mm threshold strip turned 90° at x = 2.
const RAMP: &str = r#"
[[floor]]
bounds = { min = [0, -5], max = [20, 5] }

[[floor]]
id = "ramp"
polygon = [[4, -1], [10, -1], [10, 1], [4, 1]]
rise_m = 0.5
run_m = 6

[[floor]]
id = "landing"
at = [11.5, 0]
size = [3, 2]
z_m = 0.5

[[floor]]
id = "threshold"
at = [2, 0]
size = [2, 0.1]
yaw_deg = 90
z_m = 0.013
material = "brushed_steel"
"#;

fn world(text: &str) -> World {
    World::parse(text, Path::new("floors.toml")).unwrap()
}

fn down(w: &World, x: f64, y: f64) -> f64 {
    let hit = w
        .cast_ray(&Point3::new(x, y, 5.0), &-Vector3::z(), 20.0, None)
        .unwrap();
    5.0 - hit.range_m
}

#[test]
fn a_ramp_rises_by_its_rise_over_its_run_and_its_patches_are_obstacles() {
    let w = world(RAMP);
    let ramp = w.find("ramp").unwrap();
    assert_eq!(w.obstacles()[ramp as usize].kind, Kind::Floor);
    // Halfway up: 0.25 m; the gradient is 1/12 along +x.
    let mid = w.floor_at(7.0, 0.3).unwrap();
    assert!((mid.z_m - 0.25).abs() < 1e-12);
    assert!((mid.gradient[0] - 0.5 / 6.0).abs() < 1e-12 && mid.gradient[1] == 0.0);
    assert_eq!(mid.patch, Some(ramp));
    // The surface the scanner sees is the same.
    assert!((down(&w, 7.0, 0.3) - 0.25).abs() < 1e-5);
    assert!((down(&w, 9.5, -0.5) - 0.5 * 5.5 / 6.0).abs() < 1e-5);
    let hit = w
        .cast_ray(&Point3::new(7.0, 0.3, 5.0), &-Vector3::z(), 20.0, None)
        .unwrap();
    assert_eq!(hit.target, Target::Obstacle(ramp));
    // Beside the ramp, the ground floor; the landing is level at 0.5 m.
    assert_eq!(w.floor_at(7.0, 2.0).unwrap().z_m, 0.0);
    assert!((down(&w, 7.0, 2.0)).abs() < 1e-5);
    assert!((down(&w, 12.0, 0.5) - 0.5).abs() < 1e-5);
    // The threshold, turned 90°, runs 2 m along y and 0.1 m along x.
    assert!((down(&w, 2.0, 0.9) - 0.013).abs() < 1e-5);
    assert!(down(&w, 2.07, 0.0).abs() < 1e-5);
}

#[test]
fn a_level_beam_meets_the_ramp_where_it_has_risen_to_the_beam_and_the_sides_of_both() {
    let w = world(RAMP);
    // At 0.2 m the ramp has risen to the beam at x = 4 + 0.2 · 12 = 6.4.
    let hit = w
        .cast_ray(&Point3::new(0.5, 0.5, 0.2), &Vector3::x(), 30.0, None)
        .unwrap();
    assert!((hit.point.x - 6.4).abs() < 1e-4, "{hit:?}");
    // The ramp meets the landing flush (no riser at x = 10); from beside,
    // a beam at 0.3 m meets the landing's side at y = 1.
    let hit = w
        .cast_ray(&Point3::new(12.0, 3.0, 0.3), &-Vector3::y(), 30.0, None)
        .unwrap();
    assert!((hit.point.y - 1.0).abs() < 1e-4, "{hit:?}");
    assert_eq!(hit.target, Target::Obstacle(w.find("landing").unwrap()));
    // Across the ramp at 0.25 m, 1 m beyond its half-way point, the beam
    // meets the ramp's side at y = −1 (the side drop a robot must not take).
    let hit = w
        .cast_ray(&Point3::new(8.0, -3.0, 0.25), &Vector3::y(), 30.0, None)
        .unwrap();
    assert!((hit.point.y + 1.0).abs() < 1e-4, "{hit:?}");
}

#[test]
fn a_later_patch_lies_on_top_and_a_turned_hole_cuts_every_floor() {
    let text = r#"
[[floor]]
id = "dock"
polygon = [[0, 0], [6, 0], [6, 4], [0, 4]]
z_m = 1.2

[[floor]]
id = "pit_floor"
polygon = [[2, 1], [4, 1], [4, 3], [2, 3]]
z_m = -0.3

[[obstacle]]
id = "shaft"
kind = "drop_off"
min = [10, -1]
max = [12, 1]
yaw_deg = 45
depth_m = 2
"#;
    let w = world(text);
    assert!((down(&w, 1.0, 1.0) - 1.2).abs() < 1e-5);
    assert!((down(&w, 3.0, 2.0) + 0.3).abs() < 1e-5);
    assert_eq!(w.floor().bottom_z(), -0.35);
    // The hole is a square of side 2 turned 45° about (11, 0): its corners
    // lie √2 from the centre along x and y, and its bounding box's corner
    // (10.1, 0.9) is outside it, on the floor.
    assert!(w.floor_at(11.0 + 1.3, 0.0).is_none());
    assert!(w.floor_at(10.1, 0.9).is_some());
    assert!(down(&w, 10.1, 0.9).abs() < 1e-5);
    assert!((down(&w, 12.3, 0.0) + 2.0).abs() < 1e-5);
    let shaft = w.find("shaft").unwrap();
    // Its hazard is the hole, not its bounding box.
    assert!(w.occupies(shaft, [12.2, -0.05], [12.3, 0.05], -1.0, -0.1));
    assert!(!w.occupies(shaft, [10.0, 0.8], [10.2, 1.0], -1.0, -0.1));
}

#[test]
fn a_flat_floor_is_built_as_before_from_boxes() {
    let w = world(
        "[floor]\nbounds = { min = [0, 0], max = [10, 10] }\n\n\
         [[obstacle]]\nid = \"h\"\nkind = \"drop_off\"\nmin = [2, 3]\nmax = [4, 7]\n",
    );
    let parts: Vec<_> = w.floor_parts().collect();
    assert_eq!(parts.len(), 4);
    assert!(
        parts
            .iter()
            .all(|p| matches!(p.shape, world::PartShape::Cuboid { .. }))
    );
    let area: f64 = parts
        .iter()
        .map(|p| match p.shape {
            world::PartShape::Cuboid { half_extents } => 4.0 * half_extents.x * half_extents.y,
            _ => 0.0,
        })
        .sum();
    assert!((area - (100.0 - 8.0)).abs() < 1e-9);
}

fn error_of(text: &str) -> String {
    World::parse(text, Path::new("bad.toml"))
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_floors_are_refused_at_their_file_line_and_column() {
    let steep = "[[floor]]\nid = \"r\"\npolygon = [[0, 0], [1, 0], [1, 1]]\nslope_deg = 95\n";
    assert_eq!(
        error_of(steep),
        "bad.toml:4:13: `slope_deg` must be between 0 and 60, found 95"
    );
    let crossing = "[[floor]]\nid = \"r\"\npolygon = [[0, 0], [2, 2], [2, 0], [0, 2]]\n";
    let err = error_of(crossing);
    assert!(
        err.starts_with("bad.toml:1:1: floor `r`: the outline's edges 1 and 3 cross"),
        "{err}"
    );
    let both = "[[floor]]\nid = \"r\"\nat = [0, 0]\nsize = [1, 1]\nslope_deg = 3\nrise_m = 1\nrun_m = 12\n";
    assert!(error_of(both).contains("give `slope_deg` or `rise_m` and `run_m`, not both"));
    let too_steep = "[[floor]]\nid = \"r\"\nat = [0, 0]\nsize = [1, 1]\nrise_m = 2\nrun_m = 1\n";
    assert!(error_of(too_steep).contains("steeper than 60°"));
    let two_grounds = "[[floor]]\n\n[[floor]]\nmaterial = \"carpet\"\n";
    assert!(
        error_of(two_grounds)
            .starts_with("bad.toml:3:1: only one `[[floor]]` may be the ground floor")
    );
    let as_obstacle = "[[obstacle]]\nid = \"f\"\nkind = \"floor\"\n";
    assert!(error_of(as_obstacle).contains("floors are `[[floor]]` tables of their own"));
    let same_id = "[[floor]]\nid = \"x\"\nat = [0, 0]\nsize = [1, 1]\n\n\
                   [[obstacle]]\nid = \"x\"\nkind = \"box\"\nat = [5, 5]\n";
    assert!(error_of(same_id).contains("duplicate id `x`"));
}

#[test]
fn turned_holes_that_overlap_are_refused_and_those_that_touch_are_not() {
    // Two squares turned 45°, centres 2 m apart along x: their corners
    // reach √2 ≈ 1.41 m out, so they overlap; 2√2 apart they touch.
    let pits = |dx: f64| {
        format!(
            "[[obstacle]]\nid = \"a\"\nkind = \"drop_off\"\nmin = [-1, -1]\nmax = [1, 1]\nyaw_deg = 45\n\n\
             [[obstacle]]\nid = \"b\"\nkind = \"drop_off\"\nmin = [{}, -1]\nmax = [{}, 1]\nyaw_deg = 45\n",
            dx - 1.0,
            dx + 1.0
        )
    };
    let err = World::parse(&pits(2.0), Path::new("p.toml"))
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("p.toml:8:1:"), "{err}");
    assert!(
        err.contains("overlaps the hole of drop-off `a` (line 1, column 1)"),
        "{err}"
    );
    assert!(World::parse(&pits(2.0 * 2f64.sqrt() + 1e-6), Path::new("p.toml")).is_ok());
    let polygon =
        "[[obstacle]]\nid = \"tri\"\nkind = \"drop_off\"\npolygon = [[0, 0], [3, 0], [0, 3]]\n";
    let w = World::parse(polygon, Path::new("p.toml")).unwrap();
    assert!(w.floor_at(0.5, 0.5).is_none() && w.floor_at(2.0, 2.0).is_some());
}

#[test]
fn a_polygonal_table_top_is_its_outline_turned_and_placed() {
    // A hexagon of circumradius 0.6 (flat sides 0.52 from its centre),
    // turned 30° so that a corner points along +y, at (5, 0), top at
    // 0.75 m; legs 3 cm in from its corners.
    let corners: Vec<String> = (0..6)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_3 * f64::from(k);
            format!("[{:.6}, {:.6}]", 0.6 * a.cos(), 0.6 * a.sin())
        })
        .collect();
    let text = format!(
        "[[obstacle]]\nid = \"hex\"\nkind = \"table\"\ntop = \"polygon\"\noutline = [{}]\n\
         at = [5, 0]\nyaw_deg = 30\nheight_m = 0.75\n",
        corners.join(", ")
    );
    let w = world(&text);
    // Turned 30°, a flat side faces −x: a level beam at 0.74 m along +x
    // meets it 0.6 cos 30° = 0.5196 m before the centre.
    let hit = w
        .cast_ray(&Point3::new(3.0, 0.0, 0.74), &Vector3::x(), 5.0, None)
        .unwrap();
    assert!(
        (hit.point.x - (5.0 - 0.6 * 30f64.to_radians().cos())).abs() < 1e-4,
        "{hit:?}"
    );
    // From above: the top at 0.75 m at the centre and out to its corner
    // on +y (0.6 m), not past it.
    assert!((down(&w, 5.0, 0.0) - 0.75).abs() < 1e-5);
    assert!((down(&w, 5.0, 0.58) - 0.75).abs() < 1e-5);
    assert!(down(&w, 5.0, 0.62).abs() < 1e-5);
    // Six legs under the top, its parts beside.
    let hex = &w.obstacles()[w.find("hex").unwrap() as usize];
    let legs = hex
        .parts
        .iter()
        .filter(|p| p.pose.translation.z < 0.5)
        .count();
    assert_eq!(legs, 6);
    let bowtie = "[[obstacle]]\nid = \"t\"\nkind = \"table\"\ntop = \"polygon\"\n\
                  outline = [[0, 0], [1, 1], [1, 0], [0, 1]]\nat = [0, 0]\n";
    assert!(error_of(bowtie).contains("the outline's edges 1 and 3 cross"));
}

#[test]
fn a_generic_obstacle_may_mix_shapes() {
    // A stool: a cylinder seat on a box, one obstacle.
    let text = "[[obstacle]]\nid = \"stool\"\nkind = \"cuboid\"\nparts = [\n\
                { center = [2, 0, 0.2], size_m = [0.3, 0.3, 0.4] },\n\
                { shape = \"cylinder\", center = [2, 0, 0.425], radius_m = 0.2, height_m = 0.05 },\n]\n";
    let w = world(text);
    let stool = &w.obstacles()[w.find("stool").unwrap() as usize];
    assert!(matches!(
        stool.parts[1].shape,
        world::PartShape::Cylinder { .. }
    ));
    // The seat overhangs the box: 0.2 m from the centre at 0.43 m.
    assert!((down(&w, 2.0, 0.18) - 0.45).abs() < 1e-5);
    assert!(error_of(&text.replace("\"cylinder\"", "\"cone\"")).contains("`shape`"));
}

#[test]
fn things_set_down_stand_on_the_floor_under_them_and_hanging_ones_keep_their_height() {
    // On the RAMP world: a 0.4 m box on the landing (0.5 m up), the same
    // box on the ground floor, a wastebasket halfway up the ramp (0.25 m
    // up under its middle), and a generic cuboid over the landing whose
    // centre is given in space.
    let text = format!(
        "{RAMP}{}",
        r#"
[[obstacle]]
id = "on_landing"
kind = "box"
at = [11.5, 0]
size_m = [0.4, 0.4, 0.4]

[[obstacle]]
id = "on_ground"
kind = "box"
at = [15, 3]
size_m = [0.4, 0.4, 0.4]

[[obstacle]]
id = "on_ramp"
kind = "wastebasket"
at = [7, 0]

[[obstacle]]
id = "in_space"
kind = "cuboid"
center = [12.5, 0.5, 1.0]
size_m = [0.2, 0.2, 0.2]
"#
    );
    let w = world(&text);
    let top = |id: &str| w.height_span(w.find(id).unwrap());
    let (lo, hi) = top("on_landing");
    assert!(
        (lo - 0.5).abs() < 1e-9 && (hi - 0.9).abs() < 1e-9,
        "{lo}..{hi}"
    );
    assert!((down(&w, 11.5, 0.0) - 0.9).abs() < 1e-5);
    let (lo, hi) = top("on_ground");
    assert!(lo.abs() < 1e-9 && (hi - 0.4).abs() < 1e-9, "{lo}..{hi}");
    let (lo, _) = top("on_ramp");
    assert!((lo - 0.25).abs() < 1e-9, "{lo}");
    let (lo, hi) = top("in_space");
    assert!(
        (lo - 0.9).abs() < 1e-9 && (hi - 1.1).abs() < 1e-9,
        "{lo}..{hi}"
    );
}
