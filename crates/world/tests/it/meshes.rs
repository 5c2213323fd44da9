//! `mesh` obstacles from OBJ and STL files: the same geometry as the
//! boxes they are made of, placed as their keys say; bad files refused.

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
    // The true height field sees its top (off the diagonal its two top
    // triangles share).
    assert!((mesh.surface_height_at(5.05, 1.02) - 0.5).abs() < 1e-5);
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

#[test]
fn missing_or_malformed_mesh_files_are_errors_with_file_line_and_column() {
    let dir = scratch("bad");
    std::fs::write(dir.join("bad.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 x\nf 1 2 3\n").unwrap();
    std::fs::write(dir.join("short.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    // A binary STL whose header promises 2 triangles (184 bytes), cut at 90.
    let mut cut = vec![0u8; 90];
    cut[80] = 2;
    std::fs::write(dir.join("cut.stl"), cut).unwrap();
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
        ("chair.gltf", "must be .obj or .stl"),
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
