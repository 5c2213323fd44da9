//! Generic shapes placed freely: cuboids, cylinders, spheres, capsules.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use tomlread::Table;

use super::common::{ANGLE_DEG, COORD, Cx, Parts, length_up_to};
use crate::part::{Part, PartShape};
use crate::{Kind, MaterialIndex};

/// The generic kinds: shapes placed freely.
const GENERIC: [Kind; 4] = [Kind::Cuboid, Kind::Cylinder, Kind::Sphere, Kind::Capsule];

/// Reads a generic obstacle: one shape from the table's own keys, or
/// several from `parts = [{..}, ..]`, each of the obstacle's kind unless
/// its `shape` names another generic kind.
pub(crate) fn generic(t: &Table<'_>, kind: Kind, cx: &Cx<'_>) -> Parts {
    let material = cx.material(t, "material", "paint");
    if !t.contains("parts") {
        return Some(vec![shape(t, kind, material)?]);
    }
    let tables = t.tables("parts");
    if tables.is_empty() {
        t.error(format!("`parts` of {} holds no parts", t.context()));
        return None;
    }
    let mut parts = Vec::new();
    let mut ok = true;
    for (i, mut p) in tables.into_iter().enumerate() {
        p.set_context(format!("`parts[{i}]` of {}", t.context()));
        // A part without a material of its own takes the obstacle's.
        let part_material = if p.contains("material") {
            cx.material(&p, "material", "paint")
        } else {
            material
        };
        // A part may be a shape of another generic kind than the obstacle's.
        let names = GENERIC.map(Kind::as_str);
        let part_kind =
            Kind::from_name(p.choice_or("shape", &names, kind.as_str())).unwrap_or(kind);
        match shape(&p, part_kind, part_material) {
            Some(part) => parts.push(part),
            None => ok = false,
        }
        p.finish();
    }
    ok.then_some(parts)
}

/// One shape of `kind` from `center`, its dimensions and its angles.
fn shape(t: &Table<'_>, kind: Kind, material: MaterialIndex) -> Option<Part> {
    let center = t.req_point3("center", COORD);
    let rotation = UnitQuaternion::from_euler_angles(
        t.f64_or("roll_deg", 0.0, ANGLE_DEG).to_radians(),
        t.f64_or("pitch_deg", 0.0, ANGLE_DEG).to_radians(),
        t.f64_or("yaw_deg", 0.0, ANGLE_DEG).to_radians(),
    );
    let size = length_up_to(100.0);
    let shape = match kind {
        Kind::Cuboid => {
            t.req("size_m")
                .and_then(|v| v.numbers::<3>(size))
                .map(|s| PartShape::Cuboid {
                    half_extents: Vector3::new(s[0], s[1], s[2]) / 2.0,
                })
        }
        Kind::Sphere => t
            .req_f64("radius_m", size)
            .map(|radius| PartShape::Sphere { radius }),
        _ => {
            let radius = t.req_f64("radius_m", size);
            let height = t.req_f64("height_m", size);
            match (radius, height) {
                (Some(radius), Some(height)) if kind == Kind::Cylinder => {
                    Some(PartShape::Cylinder {
                        radius,
                        half_height: height / 2.0,
                    })
                }
                (Some(radius), Some(height)) if height >= 2.0 * radius => {
                    Some(PartShape::Capsule {
                        radius,
                        half_height: height / 2.0 - radius,
                    })
                }
                (Some(radius), Some(height)) => {
                    t.error(format!(
                        "{}: a capsule's `height_m` ({height}) is its whole length, caps included, \
                         so it must be at least twice `radius_m` ({radius})",
                        t.context()
                    ));
                    None
                }
                _ => None,
            }
        }
    };
    let (center, shape) = (center?, shape?);
    Some(Part {
        shape,
        pose: Isometry3::from_parts(Translation3::new(center[0], center[1], center[2]), rotation),
        material,
    })
}
