//! `mesh` obstacles: triangles from an OBJ, STL or glTF file, scaled and
//! placed.

use nalgebra::{Point3, UnitQuaternion, Vector3};
use tomlread::{Check, Table};

use super::common::{ANGLE_DEG, COORD, Cx, Parts, length_up_to};
use crate::Kind;
use crate::meshfile;
use crate::part::Part;

/// The kinds a mesh may stand for with `as_kind`, in [`Kind::ALL`]'s
/// order: those whose meaning is their shape (not a hole, a door on its
/// wall, a knob on its door, a person who may walk, or the generic shapes,
/// which a mesh already is).
pub(crate) fn mesh_kinds() -> impl Iterator<Item = Kind> {
    Kind::ALL.into_iter().filter(|k| {
        !matches!(
            k,
            Kind::Door
                | Kind::Doorknob
                | Kind::Person
                | Kind::DropOff
                | Kind::Cuboid
                | Kind::Cylinder
                | Kind::Sphere
                | Kind::Capsule
                | Kind::Floor
        )
    })
}

/// `as_kind`: what a mesh stands for (the judge and the figures take it
/// for that kind), when given; `None` inside for a plain mesh.
pub(crate) fn as_kind(t: &Table<'_>) -> Option<Option<Kind>> {
    let Some(value) = t.get("as_kind") else {
        return Some(None);
    };
    let names: Vec<&'static str> = mesh_kinds().map(Kind::as_str).collect();
    value.choice(&names).and_then(Kind::from_name).map(Some)
}

/// Reads a `mesh`: `file` (relative to the world file), optionally one
/// `object` of it, scaled by `scale`, turned from the file's `up` axis
/// (default y for glTF, z for OBJ and STL) to z, rotated by `roll_deg`,
/// `pitch_deg`, `yaw_deg` about its origin, and placed with its origin at
/// `at` (x, y) and `z_m` up, or (`ground = true`, the default) with its
/// lowest point on the floor plus `z_m`.
pub(crate) fn mesh(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let file = t.req("file");
    let name = file.as_ref().and_then(|f| f.str());
    let object = t.opt_str("object");
    let at = t.req_point2("at", COORD);
    let z = t.f64_or("z_m", 0.0, Check::range(-100.0, 100.0));
    let ground = t.bool_or("ground", true);
    let default_up = name.map_or("z", |n| meshfile::default_up(std::path::Path::new(n)));
    let up = t.choice_or("up", &["z", "y"], default_up);
    let scale = match t.get("scale") {
        None => Some([1.0; 3]),
        Some(v) if v.type_name() == "array" => v.numbers::<3>(length_up_to(1000.0)),
        Some(v) => v.f64(length_up_to(1000.0)).map(|s| [s; 3]),
    };
    let rotation = UnitQuaternion::from_euler_angles(
        t.f64_or("roll_deg", 0.0, ANGLE_DEG).to_radians(),
        t.f64_or("pitch_deg", 0.0, ANGLE_DEG).to_radians(),
        t.f64_or("yaw_deg", 0.0, ANGLE_DEG).to_radians(),
    );
    let material = cx.material(t, "material", "plastic");
    let (file, name, at, scale) = (file?, name?, at?, scale?);
    let folder = t
        .reader()
        .document()
        .path()
        .parent()
        .unwrap_or(std::path::Path::new("."));
    let mesh = match meshfile::read(&folder.join(name)) {
        Ok(mesh) => mesh,
        Err(why) => {
            file.error(why);
            return None;
        }
    };
    let Some(triangles) = mesh.triangles(object) else {
        let names: Vec<&str> = mesh.objects.iter().map(|(n, _)| n.as_str()).collect();
        t.error(format!(
            "{}: `{name}` has no object `{}`; it holds: {}",
            t.context(),
            object.unwrap_or_default(),
            names.join(", ")
        ));
        return None;
    };
    // y up (glTF's and most tools' axes) to z up: (x, y, z) → (x, −z, y).
    let to_z_up = |p: &Point3<f64>| match up {
        "y" => Point3::new(p.x, -p.z, p.y),
        _ => *p,
    };
    let placed: Vec<[Point3<f64>; 3]> = triangles
        .iter()
        .map(|tri| {
            tri.map(|p| {
                let p = to_z_up(&p);
                rotation * Point3::new(p.x * scale[0], p.y * scale[1], p.z * scale[2])
            })
        })
        .collect();
    let lowest = placed
        .iter()
        .flatten()
        .map(|p| p.z)
        .fold(f64::INFINITY, f64::min);
    let lift = if ground { z - lowest } else { z };
    let shift = Vector3::new(at[0], at[1], lift);
    Some(
        placed
            .iter()
            .filter(|tri| (tri[1] - tri[0]).cross(&(tri[2] - tri[0])).norm() > 1e-12)
            .map(|tri| Part::triangle(tri.map(|p| p + shift), material))
            .collect(),
    )
}
