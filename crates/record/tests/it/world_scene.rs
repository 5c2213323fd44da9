//! The world's obstacles as `foxglove.SceneUpdate`, and the truth naming them.

use crate::common;
use std::path::Path;

use crate::common::{VARIANT, scratch};
use foxglove::Decode;
use foxglove::messages::SceneUpdate;
use record::{Frame, RecordOptions, Recorder, RunInfo};
use scan::{BeamTruth, HitTruth, Units};
use world::World;

const WORLD: &str = r#"
name = "shapes"

[[obstacle]]
id = "crate"
kind = "cuboid"
center = [3, 0, 0.25]
size_m = [0.4, 0.6, 0.5]

[[obstacle]]
id = "pane"
kind = "cuboid"
center = [5, 0, 1]
size_m = [0.01, 2, 2]
material = "glass"

[[obstacle]]
id = "drum"
kind = "cylinder"
center = [3, 2, 0.45]
radius_m = 0.3
height_m = 0.9

[[obstacle]]
id = "ball"
kind = "sphere"
center = [2, -2, 0.2]
radius_m = 0.2

[[obstacle]]
id = "post"
kind = "capsule"
center = [4, -1, 0.6]
radius_m = 0.1
height_m = 1.2

[[obstacle]]
id = "walker"
kind = "person"
walk = { path = [[1, 3], [8, 3]], speed_mps = 1.0, mode = "back_and_forth" }
"#;

fn scenes(path: &Path) -> Vec<(u64, SceneUpdate)> {
    common::messages(path)
        .into_iter()
        .filter(|(topic, ..)| topic == "/world")
        .map(|(_, schema, t, data)| {
            assert_eq!(schema, "foxglove.SceneUpdate");
            (t, SceneUpdate::decode(&data[..]).unwrap())
        })
        .collect()
}

#[test]
fn obstacles_are_entities_with_their_ids_kinds_and_shapes() {
    let mut world = World::parse(WORLD, Path::new("shapes.toml")).unwrap();
    let path = scratch("scene");
    let info = RunInfo::new("simulation", VARIANT, Units::Mm, common::mount());
    let mut recorder = Recorder::create(&path, &info, RecordOptions::default()).unwrap();
    let scene = map::synth::Scene::hallway_with_table();
    // 1.5 s of scans: full scenes at 0 and 1 s, the walker every 0.25 s.
    let n = (1.5 / VARIANT.scan_duration_s()) as u64;
    for i in 0..n {
        let mut scan = common::scan(&scene, i);
        world.set_time(scan.t_s);
        // Beam 0 hit the drum (obstacle index 2), beam 1 the floor.
        scan.truth[0] = BeamTruth {
            hit: HitTruth::Obstacle(2),
            range_m: Some(3.0),
            ..BeamTruth::default()
        };
        scan.truth[1] = BeamTruth {
            hit: HitTruth::Floor,
            range_m: Some(5.2),
            ..BeamTruth::default()
        };
        recorder
            .scan(&Frame {
                world: Some(&world),
                ..Frame::scan(&scan)
            })
            .unwrap();
    }
    recorder.finish::<()>(None).unwrap();

    let updates = scenes(&path);
    let full: Vec<&SceneUpdate> = updates
        .iter()
        .map(|(_, u)| u)
        .filter(|u| u.entities.len() == 6)
        .collect();
    assert_eq!(full.len(), 2, "a full scene at 0 s and at 1 s");
    let first = full[0];
    let entity = |id: &str| {
        first
            .entities
            .iter()
            .find(|e| e.id == id)
            .unwrap_or_else(|| panic!("{id}"))
    };
    let meta = |id: &str, key: &str| {
        entity(id)
            .metadata
            .iter()
            .find(|kv| kv.key == key)
            .map(|kv| kv.value.clone())
    };
    for (id, kind, index) in [
        ("crate", "cuboid", 0),
        ("pane", "cuboid", 1),
        ("drum", "cylinder", 2),
        ("ball", "sphere", 3),
        ("post", "capsule", 4),
        ("walker", "person", 5),
    ] {
        assert_eq!(meta(id, "kind").as_deref(), Some(kind), "{id}");
        assert_eq!(meta(id, "index"), Some(index.to_string()), "{id}");
        assert_eq!(entity(id).frame_id, "world");
    }
    let crate_ = &entity("crate").cubes[..];
    assert_eq!(crate_.len(), 1);
    let size = crate_[0].size.unwrap();
    assert_eq!((size.x, size.y, size.z), (0.4, 0.6, 0.5));
    let centre = crate_[0].pose.unwrap().position.unwrap();
    assert_eq!((centre.x, centre.y, centre.z), (3.0, 0.0, 0.25));
    assert!(
        entity("pane").cubes[0].color.unwrap().a < 0.5,
        "glass is see-through"
    );
    let drum = &entity("drum").cylinders[0];
    let size = drum.size.unwrap();
    assert_eq!((size.x, size.y, size.z), (0.6, 0.6, 0.9));
    assert_eq!(entity("ball").spheres[0].size.unwrap().x, 0.4);
    // A capsule 1.2 m long of radius 0.1: a 1.0 m cylinder and two balls
    // whose centres are 0.5 m above and below its centre.
    let post = entity("post");
    assert_eq!(post.cylinders[0].size.unwrap().z, 1.0);
    let ends: Vec<f64> = post
        .spheres
        .iter()
        .map(|s| s.pose.unwrap().position.unwrap().z)
        .collect();
    assert_eq!(ends.len(), 2);
    assert!(
        (ends[0] - 0.1).abs() < 1e-12 && (ends[1] - 1.1).abs() < 1e-12,
        "{ends:?}"
    );

    // In between, the walker alone, moving.
    let walker_x: Vec<f64> = updates
        .iter()
        .filter_map(|(_, u)| u.entities.iter().find(|e| e.id == "walker"))
        .map(|e| e.cylinders[0].pose.unwrap().position.unwrap().x)
        .collect();
    assert!(walker_x.len() >= 6, "{walker_x:?}");
    assert!(
        walker_x.windows(2).all(|w| w[1] > w[0]),
        "walking +x at 1 m/s: {walker_x:?}"
    );
    assert!(updates.iter().any(|(_, u)| u.entities.len() == 1));

    // The truth names what beam 0 hit by its id.
    let (_, _, _, data) = common::messages(&path)
        .into_iter()
        .find(|(t, ..)| t == "/truth")
        .unwrap();
    let truth: serde_json::Value = serde_json::from_slice(&data).unwrap();
    assert_eq!(truth["hit"][0], "obstacle");
    assert_eq!(truth["obstacle_index"][0], 2);
    assert_eq!(truth["obstacle_id"][0], "drum");
    assert_eq!(truth["hit"][1], "floor");
    assert!(truth["obstacle_id"][1].is_null());
    assert_eq!(truth["range_m"][1], 5.2);
}
