//! The bundled worlds: they load, hold what worlds/README.md says, and
//! every obstacle in them can be seen by a beam.

use std::path::{Path, PathBuf};

use nalgebra::{Point3, Vector3};
use world::{Kind, ObstacleIndex, PartShape, Target, World};

fn bundled(name: &str) -> World {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../worlds")
        .join(name);
    World::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

const WORLDS: [&str; 6] = [
    "empty.toml",
    "nist_hallway.toml",
    "hospital_ward.toml",
    "glass_bridge.toml",
    "stairwell.toml",
    "accessible_building.toml",
];

#[test]
fn every_bundled_world_loads_and_the_ward_is_large() {
    for name in WORLDS {
        let w = bundled(name);
        assert_eq!(format!("{}.toml", w.name()), name);
    }
    assert!(bundled("hospital_ward.toml").obstacles().len() >= 150);
    assert!(bundled("empty.toml").obstacles().is_empty());
}

#[test]
fn the_empty_world_is_floor_to_forty_metres() {
    let w = bundled("empty.toml");
    assert_eq!(w.bounds_xy(), ([-40.0, -40.0], [40.0, 40.0]));
    // An 8 m beam from anywhere within 30 m of the centre meets the floor.
    let t = 8f64.to_radians();
    let hit = w
        .cast_ray(
            &Point3::new(30.0, -30.0, 1.1),
            &Vector3::new(t.cos(), 0.0, -t.sin()),
            9.0,
            None,
        )
        .unwrap();
    assert_eq!(hit.target, Target::Floor);
    assert!((hit.range_m - 1.1 / t.sin()).abs() < 1e-4);
}

/// Directions from which to look at a part: the axes and the diagonals.
fn directions() -> Vec<Vector3<f64>> {
    let mut dirs = Vec::new();
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                if (x, y, z) != (0, 0, 0) {
                    dirs.push(Vector3::new(x as f64, y as f64, z as f64).normalize());
                }
            }
        }
    }
    dirs
}

/// Points to aim at on a part: its centre and points 90 % of the way to
/// its faces along each of its axes, in world coordinates now.
fn aim_points(part: &world::Part, motion: &nalgebra::Isometry3<f64>) -> Vec<Point3<f64>> {
    let half = match part.shape {
        PartShape::Cuboid { half_extents } => half_extents,
        PartShape::Cylinder {
            radius,
            half_height,
        } => Vector3::new(radius, radius, half_height),
        PartShape::Sphere { radius } => Vector3::repeat(radius),
        PartShape::Capsule {
            radius,
            half_height,
        } => Vector3::new(radius, radius, half_height + radius),
        // A mesh's triangle: its centroid and 90 % of the way to each corner.
        PartShape::Triangle { vertices } => {
            let pose = motion * part.pose;
            let mut points = vec![pose * Point3::origin()];
            points.extend(vertices.iter().map(|v| pose * Point3::from(v.coords * 0.9)));
            return points;
        }
    };
    let pose = motion * part.pose;
    let mut points = vec![Point3::origin()];
    for axis in 0..3 {
        for s in [-0.9, 0.9] {
            let mut p = Point3::origin();
            p[axis] = s * half[axis];
            points.push(p);
        }
    }
    points.into_iter().map(|p| pose * p).collect()
}

/// Whether some beam aimed at a point of one of the obstacle's parts (from
/// 2.5 m away, in 26 directions) hits the obstacle first.
fn seen(w: &World, o: ObstacleIndex) -> bool {
    let motion = w.displacement(o);
    w.obstacles()[o as usize].parts.iter().any(|part| {
        aim_points(part, &motion).into_iter().any(|target| {
            directions().iter().any(|d| {
                let origin = target - d * 2.5;
                w.cast_ray(&origin, d, 5.0, None)
                    .is_some_and(|hit| hit.target == Target::Obstacle(o))
            })
        })
    })
}

#[test]
fn every_obstacle_of_every_bundled_world_casts_hits() {
    for name in WORLDS {
        let w = bundled(name);
        let hidden: Vec<&str> = (0..w.obstacles().len() as ObstacleIndex)
            .filter(|&o| !seen(&w, o))
            .map(|o| w.obstacles()[o as usize].id.as_str())
            .collect();
        assert!(hidden.is_empty(), "{name}: no beam reaches {hidden:?}");
    }
}

#[test]
fn every_kind_appears_in_the_bundled_worlds() {
    let worlds: Vec<World> = WORLDS.iter().map(|n| bundled(n)).collect();
    for kind in Kind::ALL {
        assert!(
            worlds
                .iter()
                .any(|w| w.obstacles().iter().any(|o| o.kind == kind)),
            "no bundled world holds a {kind}"
        );
    }
}

/// Whether any obstacle other than people occupies the robot's lane,
/// `|y| ≤ half_width` from `x0` to `x1`, between 2 cm and 2 m.
fn lane_blockers(w: &World, x0: f64, x1: f64, half_width: f64) -> Vec<String> {
    (0..w.obstacles().len() as ObstacleIndex)
        .filter(|&o| w.obstacles()[o as usize].kind != Kind::Person)
        .filter(|&o| w.occupies(o, [x0, -half_width], [x1, half_width], 0.02, 2.0))
        .map(|o| w.obstacles()[o as usize].id.clone())
        .collect()
}

#[test]
fn the_intended_paths_are_clear_of_standing_obstacles() {
    // worlds/README.md: the robot drives along y = 0 from x = 0.5.
    let nist = bundled("nist_hallway.toml");
    assert_eq!(lane_blockers(&nist, 0.2, 24.5, 0.3), Vec::<String>::new());
    let ward = bundled("hospital_ward.toml");
    assert_eq!(lane_blockers(&ward, 0.2, 40.0, 0.3), Vec::<String>::new());
    let bridge = bundled("glass_bridge.toml");
    assert_eq!(lane_blockers(&bridge, 0.2, 30.0, 0.4), Vec::<String>::new());
    let stairs = bundled("stairwell.toml");
    assert_eq!(lane_blockers(&stairs, 0.2, 11.8, 0.3), Vec::<String>::new());
    // The threshold (13 mm) and the expansion joint lie in the lane, below
    // the 2 cm the lane test starts at.
    let building = bundled("accessible_building.toml");
    assert_eq!(
        lane_blockers(&building, 0.2, 20.2, 0.3),
        Vec::<String>::new()
    );
    // ... and on each the start is bare floor.
    for w in [&nist, &ward, &bridge, &stairs, &building] {
        assert!(w.surface_height_at(0.5, 0.0).abs() < 1e-5, "{}", w.name());
    }
}

#[test]
fn the_nist_hallway_holds_what_its_readme_says() {
    let w = bundled("nist_hallway.toml");
    let at = |id: &str| {
        let o = w.find(id).unwrap_or_else(|| panic!("no {id}"));
        let (lo, hi) = w.footprint_aabb(o);
        (
            [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0],
            w.height_span(o),
        )
    };
    // The hallway is 2 m wide: a beam to the left from the centre line meets
    // the wall at 1 m, and the far wall is ahead at x = 24.94.
    let left = w
        .cast_ray(&Point3::new(3.0, 0.0, 1.0), &Vector3::y(), 5.0, None)
        .unwrap();
    assert!((left.range_m - 1.0).abs() < 1e-5);
    let ahead = w
        .cast_ray(&Point3::new(0.5, 0.0, 1.0), &Vector3::x(), 30.0, None)
        .unwrap();
    assert_eq!(ahead.target, Target::Obstacle(w.find("far_wall").unwrap()));
    assert!((ahead.point.x - 24.94).abs() < 1e-4);
    // Through the lab doorway (x 7.5..8.5) to the lab's back wall at y = 5.0.
    let lab = w
        .cast_ray(&Point3::new(8.0, 0.0, 1.2), &Vector3::y(), 10.0, None)
        .unwrap();
    assert_eq!(lab.target, Target::Obstacle(w.find("lab_walls").unwrap()));
    assert!((lab.point.y - 5.0).abs() < 1e-4);
    let (xy, (_, top)) = at("wastebasket");
    assert!((xy[0] - 6.0).abs() < 1e-9 && (xy[1] + 0.78).abs() < 1e-9 && (top - 0.4).abs() < 1e-9);
    let (xy, (bottom, top)) = at("water_fountain");
    assert!((xy[0] - 11.0).abs() < 1e-9 && bottom == 0.68 && top == 0.9);
    let (_, (bottom, top)) = at("wall_cabinet");
    assert!(bottom > 1.1 && (bottom - 1.4).abs() < 1e-9 && (top - 1.9).abs() < 1e-9);
    // The storage door's knob stands 6 cm proud of the hallway face (y = -1.0).
    let knob = w.find("storage_door.knob").unwrap();
    let (_, hi) = w.footprint_aabb(knob);
    assert!((hi[1] + 0.94).abs() < 1e-9, "{hi:?}");
    assert!((w.height_span(knob).0 - (0.95 - 0.028)).abs() < 1e-9);
    for id in [
        "office_door.knob",
        "double_door.knob.start",
        "double_door.knob.end",
    ] {
        assert_eq!(
            w.obstacles()[w.find(id).unwrap() as usize].kind,
            Kind::Doorknob
        );
    }
}

#[test]
fn the_stairwell_drops_beside_and_ahead() {
    let w = bundled("stairwell.toml");
    assert!((w.surface_height_at(6.5, 1.0) + 3.0).abs() < 1e-5);
    assert!((w.surface_height_at(13.5, 0.0) + 3.0).abs() < 1e-5);
    assert!(w.surface_height_at(6.5, 0.2).abs() < 1e-5);
    // Across the drop ahead, the wall behind it at x = 15.0.
    let hit = w
        .cast_ray(&Point3::new(10.0, 0.0, 1.0), &Vector3::x(), 10.0, None)
        .unwrap();
    assert_eq!(hit.target, Target::Obstacle(w.find("back_wall").unwrap()));
    assert!((hit.point.x - 15.0).abs() < 1e-4);
}

#[test]
fn the_accessible_building_is_built_to_its_code_dimensions() {
    let w = bundled("accessible_building.toml");
    // The ramp rises 1:12 from x = 16: 0.45 m at its top, x = 21.4.
    let at = |x: f64, y: f64| w.floor_at(x, y).unwrap().z_m;
    assert!((at(18.7, -2.8) - 2.7 / 12.0).abs() < 1e-12);
    let ramp = w.floor_at(18.7, -2.8).unwrap();
    assert!((ramp.gradient[0] - 1.0 / 12.0).abs() < 1e-12);
    assert!((w.surface_height_at(21.3, -2.8) - 5.3 / 12.0).abs() < 1e-5);
    // The mezzanine at 0.45 m, the steps at 0.15 and 0.30, the threshold
    // at 13 mm, and the joint 6 cm wide across the corridor.
    assert!((w.surface_height_at(24.0, 0.0) - 0.45).abs() < 1e-5);
    assert!((w.surface_height_at(21.0, 2.0) - 0.15).abs() < 1e-5);
    assert!((w.surface_height_at(21.3, 2.0) - 0.30).abs() < 1e-5);
    assert!((w.surface_height_at(10.08, 0.0) - 0.013).abs() < 1e-5);
    assert!(w.floor_at(7.03, 0.0).is_none());
    assert!(
        (w.find("expansion_joint")
            .map(|j| {
                w.obstacles()[j as usize]
                    .hole
                    .as_ref()
                    .unwrap()
                    .narrowest_width_m()
            })
            .unwrap()
            - 0.06)
            .abs()
            < 1e-9
    );
    // A level beam at 0.3 m along the path meets the mezzanine's open
    // edge at x = 21.4, through the 915 mm doorway.
    let hit = w
        .cast_ray(&Point3::new(0.5, 0.0, 0.3), &Vector3::x(), 30.0, None)
        .unwrap();
    assert_eq!(hit.target, Target::Obstacle(w.find("mezzanine").unwrap()));
    assert!((hit.point.x - 21.4).abs() < 1e-4, "{hit:?}");
    let jamb = |dir: f64| {
        w.cast_ray(
            &Point3::new(10.0, 0.0, 1.0),
            &(Vector3::y() * dir),
            5.0,
            None,
        )
        .unwrap()
        .range_m
    };
    assert!((jamb(1.0) + jamb(-1.0) - 0.915).abs() < 1e-4);
}

#[test]
fn trees_are_seen_through_the_bridge_glass() {
    let w = bundled("glass_bridge.toml");
    // Level at 1.5 m towards tree 2's crown (x 9, y 5.5, r 1.6), between
    // the pillars at x = 9 and 12: the pane first, then, stepping past it,
    // the crown.
    let origin = Point3::new(9.5, 0.0, 1.5);
    let pane = w.cast_ray(&origin, &Vector3::y(), 10.0, None).unwrap();
    assert_eq!(
        pane.target,
        Target::Obstacle(w.find("glass_north").unwrap())
    );
    assert!(w.material(pane.material).glass.is_some());
    let beyond = w
        .cast_ray(&pane.point, &Vector3::y(), 10.0, Some(pane.collider))
        .unwrap();
    assert_eq!(
        beyond.target,
        Target::Obstacle(w.find("tree2.crown").unwrap())
    );
    // Under the glass (the 0.3 m gap), between the pillars at x = 9 and 12,
    // a beam aimed at the trunk's axis reaches it directly: at its distance
    // less its radius (0.15 m).
    let origin = Point3::new(10.5, 0.0, 0.15);
    let to_axis = Vector3::new(9.0 - 10.5, 5.5, 0.0);
    let low = w
        .cast_ray(&origin, &to_axis.normalize(), 10.0, None)
        .unwrap();
    assert_eq!(low.target, Target::Obstacle(w.find("tree2.trunk").unwrap()));
    assert!(
        (low.range_m - (to_axis.norm() - 0.15)).abs() < 1e-4,
        "{low:?}"
    );
    let rail = w.find("rail_north_4").unwrap();
    assert!((w.height_span(rail).1 - 0.9).abs() < 1e-9);
}

#[test]
fn bundled_worlds_export_one_object_per_obstacle() {
    for name in [
        "nist_hallway.toml",
        "stairwell.toml",
        "accessible_building.toml",
    ] {
        let w = bundled(name);
        let mut obj = Vec::new();
        w.write_obj(&mut obj).unwrap();
        let text = String::from_utf8(obj).unwrap();
        let objects: Vec<&str> = text.lines().filter_map(|l| l.strip_prefix("o ")).collect();
        let mut expected = vec!["floor"];
        expected.extend(w.obstacles().iter().map(|o| o.id.as_str()));
        assert_eq!(objects, expected);
        // Every face refers to vertices that exist.
        let vertices = text.lines().filter(|l| l.starts_with("v ")).count();
        for face in text.lines().filter_map(|l| l.strip_prefix("f ")) {
            for corner in face.split(' ') {
                let v: usize = corner.split("//").next().unwrap().parse().unwrap();
                assert!(v >= 1 && v <= vertices);
            }
        }
    }
}

/// The x-y-z box of a person's upright part where it is now, 1 mm smaller
/// each way (so that touching is not counted).
fn upright_part_box(part: &world::Part, motion: &nalgebra::Isometry3<f64>) -> ([f64; 3], [f64; 3]) {
    let (r, h) = match part.shape {
        PartShape::Cylinder {
            radius,
            half_height,
        } => (radius, half_height),
        PartShape::Capsule {
            radius,
            half_height,
        } => (radius, half_height + radius),
        PartShape::Sphere { radius } => (radius, radius),
        PartShape::Cuboid { half_extents } => (half_extents.x.max(half_extents.y), half_extents.z),
        PartShape::Triangle { .. } => unreachable!("a person has no triangles"),
    };
    let c = (motion * part.pose).translation.vector;
    let e = 1e-3;
    (
        [c.x - r + e, c.y - r + e, c.z - h + e],
        [c.x + r - e, c.y + r - e, c.z + h - e],
    )
}

/// An obstacle's x-y bounds: (min, max).
type Footprint = ([f64; 2], [f64; 2]);

#[test]
fn walkers_keep_clear_of_everything_standing() {
    for name in WORLDS {
        let mut w = bundled(name);
        let standing: Vec<(ObstacleIndex, Footprint)> = (0..w.obstacles().len() as ObstacleIndex)
            .filter(|&o| w.obstacles()[o as usize].kind != Kind::Person)
            .map(|o| (o, w.footprint_aabb(o)))
            .collect();
        let walkers: Vec<ObstacleIndex> = (0..w.obstacles().len() as ObstacleIndex)
            .filter(|&o| w.obstacles()[o as usize].walk.is_some())
            .collect();
        for p in walkers {
            let walk = w.obstacles()[p as usize].walk.clone().unwrap();
            let duration = walk.circuit_m() / walk.speed_mps;
            for step in 0..=(duration / 0.25) as usize {
                w.set_time(step as f64 * 0.25);
                let motion = w.displacement(p);
                for part in &w.obstacles()[p as usize].parts {
                    let (lo, hi) = upright_part_box(part, &motion);
                    for &(o, (flo, fhi)) in &standing {
                        let near = lo[0] <= fhi[0]
                            && flo[0] <= hi[0]
                            && lo[1] <= fhi[1]
                            && flo[1] <= hi[1];
                        assert!(
                            !(near && w.occupies(o, [lo[0], lo[1]], [hi[0], hi[1]], lo[2], hi[2])),
                            "{name}: {} walks into {} at t = {} s",
                            w.obstacles()[p as usize].id,
                            w.obstacles()[o as usize].id,
                            w.time_s()
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn the_example_in_the_worlds_readme_loads() {
    // The key reference's example must be a world the format accepts.
    let readme = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../worlds/README.md"),
    )
    .unwrap();
    let start = readme
        .find("```toml\nname = \"example\"")
        .expect("the example")
        + 8;
    let end = start + readme[start..].find("```").unwrap();
    // As a world beside the README (its mesh file is there).
    let beside = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../worlds/example.toml");
    let w = World::parse(&readme[start..end], &beside).unwrap_or_else(|e| panic!("{e}"));
    for kind in ["sign", "ceiling", "person", "drop_off", "table", "mesh"] {
        assert!(
            w.obstacles().iter().any(|o| o.kind.as_str() == kind),
            "{kind}"
        );
    }
    // Every other TOML block in it is a world too (the floors' example).
    let blocks: Vec<&str> = readme.split("```toml\n").skip(1).collect();
    assert!(blocks.len() >= 2);
    for block in blocks {
        let text = &block[..block.find("```").unwrap()];
        World::parse(text, &beside).unwrap_or_else(|e| panic!("{e}\n{text}"));
    }
    let floors = readme.split("```toml\n").nth(1).unwrap();
    let w = World::parse(&floors[..floors.find("```").unwrap()], &beside).unwrap();
    assert!((w.floor_at(13.0, 0.0).unwrap().z_m - 0.25).abs() < 1e-12);
    assert_eq!(w.floor_at(17.5, 1.0).unwrap().z_m, 0.5);
}
