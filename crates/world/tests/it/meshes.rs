//! `mesh` obstacles from OBJ, STL and glTF files: the same geometry as
//! the boxes they are made of, placed as their keys say; bad files refused.

use std::path::{Path, PathBuf};

use nalgebra::{Point3, Vector3};
use world::{Target, World};

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("world-meshes")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A 0.4 × 0.3 × 0.5 m box about the origin as an OBJ of quads.
const BOX_OBJ: &str = "o crate\n\
    v -0.2 -0.15 -0.25\nv -0.2 -0.15 0.25\nv -0.2 0.15 -0.25\nv -0.2 0.15 0.25\n\
    v 0.2 -0.15 -0.25\nv 0.2 -0.15 0.25\nv 0.2 0.15 -0.25\nv 0.2 0.15 0.25\n\
    f 1 2 4 3\nf 5 7 8 6\nf 1 5 6 2\nf 3 4 8 7\nf 1 3 7 5\nf 2 6 8 4\n";

fn world_in(dir: &Path, text: &str) -> Result<World, String> {
    let path = dir.join("w.toml");
    std::fs::write(&path, text).unwrap();
    World::load(&path).map_err(|e| e.to_string())
}

#[test]
fn a_mesh_box_answers_every_ray_like_the_box_it_is() {
    let dir = scratch("box");
    std::fs::write(dir.join("crate.obj"), BOX_OBJ).unwrap();
    // The mesh stands on the floor (its lowest point lifted to z = 0),
    // turned 30°, at (5, 1); the cuboid is the same box.
    let mesh = world_in(
        &dir,
        "[[obstacle]]\nid = \"m\"\nkind = \"mesh\"\nfile = \"crate.obj\"\nat = [5, 1]\nyaw_deg = 30\n",
    )
    .unwrap();
    let cuboid = world_in(
        &dir,
        "[[obstacle]]\nid = \"c\"\nkind = \"cuboid\"\ncenter = [5, 1, 0.25]\nsize_m = [0.4, 0.3, 0.5]\nyaw_deg = 30\n",
    )
    .unwrap();
    assert_eq!(mesh.obstacles()[0].parts.len(), 12);
    assert_rays_alike(&mesh, &cuboid);
    // The true height field sees its top (off the diagonal its two top
    // triangles share).
    assert!((mesh.surface_height_at(5.05, 1.02) - 0.5).abs() < 1e-5);
}

/// Checks 400 rays about (5, 1, 0.25), from 3 m away at heights 0.05 to
/// 0.45 m, meet `mesh` where they meet `cuboid`, and most meet them.
fn assert_rays_alike(mesh: &World, cuboid: &World) {
    let mut hits = 0;
    for k in 0..400 {
        let a = k as f64 * 0.0157;
        let origin = Point3::new(
            5.0 - 3.0 * a.cos(),
            1.0 - 3.0 * a.sin(),
            0.05 + 0.001 * k as f64,
        );
        let dir = (Point3::new(5.0, 1.0, 0.25) - origin).normalize();
        let dir = Vector3::new(dir.x + 0.02 * (a * 7.0).sin(), dir.y, dir.z).normalize();
        let m = mesh.cast_ray(&origin, &dir, 10.0, None);
        let c = cuboid.cast_ray(&origin, &dir, 10.0, None);
        match (m, c) {
            (Some(m), Some(c)) => {
                hits += 1;
                assert_eq!(m.target, Target::Obstacle(0));
                assert!(
                    (m.range_m - c.range_m).abs() < 2e-5,
                    "{k}: {} vs {}",
                    m.range_m,
                    c.range_m
                );
            }
            (None, None) => {}
            (m, c) => panic!("ray {k}: mesh {m:?}, box {c:?}"),
        }
    }
    assert!(hits > 300, "{hits}");
}

#[test]
fn stl_files_ascii_and_binary_and_obj_objects_place_as_told() {
    let dir = scratch("stl");
    let tri = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let mut binary = vec![0u8; 80];
    binary.extend(1u32.to_le_bytes());
    binary.extend([0u8; 12]);
    for v in tri {
        for c in v {
            binary.extend(c.to_le_bytes());
        }
    }
    binary.extend([0u8; 2]);
    std::fs::write(dir.join("tri.stl"), &binary).unwrap();
    std::fs::write(
        dir.join("tri_ascii.stl"),
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
    )
    .unwrap();
    for file in ["tri.stl", "tri_ascii.stl"] {
        // A flat triangle 2 m up (ground = false: its origin at z_m),
        // scaled 2: it covers (3, 3)…(5, 3)…(3, 5).
        let w = world_in(
            &dir,
            &format!("[[obstacle]]\nid = \"t\"\nkind = \"mesh\"\nfile = \"{file}\"\nat = [3, 3]\nz_m = 2\nground = false\nscale = 2\n"),
        )
        .unwrap();
        let up = w
            .cast_ray(&Point3::new(3.5, 3.5, 1.0), &Vector3::z(), 5.0, None)
            .unwrap();
        assert!((up.range_m - 1.0).abs() < 1e-5, "{file}");
        assert!(
            w.cast_ray(&Point3::new(4.6, 4.6, 1.0), &Vector3::z(), 5.0, None)
                .is_none()
        );
    }
    // One object of an OBJ file, y up as most tools write it.
    std::fs::write(
        dir.join("two.obj"),
        format!("{BOX_OBJ}o flat\nv 0 0 0\nv 1 0 0\nv 0 0 -1\nf 9 10 11\n"),
    )
    .unwrap();
    let w = world_in(
        &dir,
        "[[obstacle]]\nid = \"f\"\nkind = \"mesh\"\nfile = \"two.obj\"\nobject = \"flat\"\nup = \"y\"\nat = [0, 0]\nz_m = 0.1\n",
    )
    .unwrap();
    // y up: (x, y, z) → (x, −z, y), so the triangle lies flat, lifted to
    // z_m = 0.1 (its lowest point, ground = true).
    assert_eq!(w.obstacles()[0].parts.len(), 1);
    let down = w
        .cast_ray(&Point3::new(0.2, 0.2, 1.0), &-Vector3::z(), 5.0, None)
        .unwrap();
    assert_eq!(down.target, Target::Obstacle(0));
}

/// The unit cube [0, 1]³ as a glTF buffer: its 8 corners as f32s (corner
/// v at (v & 1, v >> 1 & 1, v >> 2 & 1); 96 bytes), then its 6 faces as
/// 12 triangles of u16 indices (72 bytes).
fn cube_bin() -> Vec<u8> {
    let mut bin: Vec<u8> = (0..8u16)
        .flat_map(|v| [v & 1, v >> 1 & 1, v >> 2 & 1])
        .flat_map(|c| f32::from(c).to_le_bytes())
        .collect();
    let faces = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    for [a, b, c, d] in faces {
        for i in [a, b, c, a, c, d] {
            bin.extend(u16::to_le_bytes(i));
        }
    }
    bin
}

/// A .gltf of the cube, its buffer at `uri`, its node "crate" placing it
/// by `node` (JSON members).
fn cube_gltf(uri: &str, node: &str) -> String {
    format!(
        r#"{{"asset": {{"version": "2.0"}},
  "scene": 0, "scenes": [{{"nodes": [0]}}],
  "nodes": [{{"name": "crate", "mesh": 0, {node}}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3"}},
                {{"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"}}],
  "bufferViews": [{{"buffer": 0, "byteLength": 96}}, {{"buffer": 0, "byteOffset": 96, "byteLength": 72}}],
  "buffers": [{{"byteLength": 168, "uri": "{uri}"}}]}}"#
    )
}

/// The cube's node: scaled to 0.4 × 0.5 × 0.3, a quarter turn about +y
/// ((x, y, z) → (z, y, −x)), moved: x −0.15..0.15, y (up) 0.1..0.6,
/// z −0.2..0.2.
const CRATE_NODE: &str = r#""translation": [-0.15, 0.1, 0.2], "rotation": [0, 0.7071067811865476, 0, 0.7071067811865476], "scale": [0.4, 0.5, 0.3]"#;

#[test]
fn a_gltf_box_placed_by_its_node_answers_every_ray_like_the_box_it_is() {
    let dir = scratch("gltf");
    std::fs::write(dir.join("crate data.bin"), cube_bin()).unwrap();
    std::fs::write(
        dir.join("crate.gltf"),
        cube_gltf("crate%20data.bin", CRATE_NODE),
    )
    .unwrap();
    // y up by default for glTF: (x, y, z) → (x, −z, y), so the crate
    // spans x −0.15..0.15, y −0.2..0.2, z 0.1..0.6 about (5, 1).
    let mesh = world_in(
        &dir,
        "[[obstacle]]\nid = \"m\"\nkind = \"mesh\"\nfile = \"crate.gltf\"\nat = [5, 1]\nground = false\n",
    )
    .unwrap();
    let cuboid = world_in(
        &dir,
        "[[obstacle]]\nid = \"c\"\nkind = \"cuboid\"\ncenter = [5, 1, 0.35]\nsize_m = [0.3, 0.4, 0.5]\n",
    )
    .unwrap();
    assert_eq!(mesh.obstacles()[0].parts.len(), 12);
    assert_rays_alike(&mesh, &cuboid);
    assert!((mesh.surface_height_at(5.05, 1.02) - 0.6).abs() < 1e-5);
    // Up from 0.05 m: the bottom 0.05 m above where the turned crate is
    // 0.4 m wide (y), nothing where it is only 0.3 m deep (x).
    let up = |x: f64, y: f64| mesh.cast_ray(&Point3::new(x, y, 0.05), &Vector3::z(), 5.0, None);
    assert!((up(5.02, 1.18).unwrap().range_m - 0.05).abs() < 1e-5);
    assert!(up(5.18, 1.02).is_none());
}

#[test]
fn gltf_is_y_up_unless_told_and_a_glb_reads_the_same() {
    let dir = scratch("gltf_up");
    std::fs::write(dir.join("crate.bin"), cube_bin()).unwrap();
    let json = cube_gltf("crate.bin", CRATE_NODE);
    std::fs::write(dir.join("crate.gltf"), &json).unwrap();
    // A GLB of the JSON chunk alone, its buffer the same file.
    let mut chunk = json.into_bytes();
    chunk.resize(chunk.len().next_multiple_of(4), b' ');
    let mut glb = b"glTF".to_vec();
    for word in [2, 20 + chunk.len() as u32, chunk.len() as u32] {
        glb.extend(word.to_le_bytes());
    }
    glb.extend(b"JSON");
    glb.extend(chunk);
    std::fs::write(dir.join("crate.glb"), glb).unwrap();
    let height = |file: &str, keys: &str, x: f64, y: f64| {
        world_in(
            &dir,
            &format!("[[obstacle]]\nid = \"m\"\nkind = \"mesh\"\nfile = \"{file}\"\nat = [5, 1]\n{keys}\n"),
        )
        .unwrap()
        .surface_height_at(x, y)
    };
    for file in ["crate.gltf", "crate.glb"] {
        // Standing on the floor: its 0.5 m height, z 0..0.5.
        assert!((height(file, "", 5.05, 1.02) - 0.5).abs() < 1e-5, "{file}");
        // Read z up, the file's y is the world's: y 1.1..1.6, z −0.2..0.2
        // (off the diagonal its top triangles share).
        let z_up = height(file, "up = \"z\"\nground = false", 5.05, 1.3);
        assert!((z_up - 0.2).abs() < 1e-5, "{file}: {z_up}");
    }
}

#[test]
fn missing_or_malformed_mesh_files_are_errors_with_file_line_and_column() {
    let dir = scratch("bad");
    std::fs::write(dir.join("bad.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 x\nf 1 2 3\n").unwrap();
    std::fs::write(dir.join("short.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    // A binary STL whose header promises 2 triangles (184 bytes), cut at 90.
    let mut cut = vec![0u8; 90];
    cut[80] = 2;
    std::fs::write(dir.join("cut.stl"), cut).unwrap();
    std::fs::write(
        dir.join("bad.gltf"),
        "{\"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [}\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("nobin.gltf"),
        cube_gltf("cube.bin", "\"scale\": [1, 1, 1]"),
    )
    .unwrap();
    for (file, why) in [
        ("none.obj", "cannot read"),
        (
            "bad.obj",
            "bad.obj:3: `v 0 1 x`: a vertex needs three finite numbers",
        ),
        (
            "short.obj",
            "short.obj:3: `f 1 2 3`: a face needs three or more indices",
        ),
        ("cut.stl", "cut short at byte 90"),
        ("none.glb", "cannot read"),
        ("bad.gltf", "bad.gltf:2:13: expected value"),
        ("nobin.gltf", "nobin.gltf: buffer 0: cannot read"),
        ("chair.fbx", "must be .obj, .stl, .gltf or .glb"),
    ] {
        let err = world_in(
            &dir,
            &format!("[[obstacle]]\nid = \"m\"\nkind = \"mesh\"\nfile = \"{file}\"\nat = [0, 0]\n"),
        )
        .unwrap_err();
        assert!(err.contains("w.toml:4:8"), "{file}: {err}");
        assert!(err.contains(why), "{file}: {err}");
    }
}
