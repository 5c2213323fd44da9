//! What hangs overhead: ceilings, signs on cables, cables.

use tomlread::{Check, Table};

use super::common::{COORD, Cx, Parts, length_up_to, placement};
use crate::part::Part;

/// Reads a `ceiling`: a slab over the rectangle `min`..`max`, turned by
/// `yaw_deg` about its centre, its underside at `height_m`.
pub(crate) fn ceiling(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let min = t.req_point2("min", COORD);
    let max = t.req_point2("max", COORD);
    let height = t.f64_or("height_m", 2.7, Check::range(1.0, 20.0));
    let thickness = t.f64_or("thickness_m", 0.1, length_up_to(2.0));
    let yaw = super::common::yaw(t, "yaw_deg");
    let material = cx.material(t, "material", "paint");
    let (min, max) = (min?, max?);
    if min[0] >= max[0] || min[1] >= max[1] {
        t.error(format!(
            "{}: `min` must lie below and left of `max`",
            t.context()
        ));
        return None;
    }
    let centre = [
        (min[0] + max[0]) / 2.0,
        (min[1] + max[1]) / 2.0,
        height + thickness / 2.0,
    ];
    let size = [max[0] - min[0], max[1] - min[1], thickness];
    Some(vec![Part::cuboid(centre, size, yaw, material)])
}

/// Reads a `sign`: a board `width_m` × `height_m` hanging at `at` (its
/// middle), its lower edge `bottom_m` above the floor, on two cables from
/// the ceiling at `hung_from_m`, `yaw_deg` turning its face (the board
/// runs along its local y).
pub(crate) fn sign(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let frame = placement(t);
    let width = t.f64_or("width_m", 0.9, Check::range(0.05, 10.0));
    let board = t.f64_or("height_m", 0.3, Check::range(0.02, 5.0));
    let thickness = t.f64_or("thickness_m", 0.02, length_up_to(0.5));
    let bottom = t.f64_or("bottom_m", 2.1, Check::range(0.1, 20.0));
    let hung = t.f64_or("hung_from_m", 2.7, Check::range(0.2, 20.0));
    let cable_r = t.f64_or("cable_radius_m", 0.002, length_up_to(0.05));
    let material = cx.material(t, "material", "white_plastic");
    let cable_material = cx.material(t, "cable_material", "metal");
    let frame = frame?;
    let top = bottom + board;
    if top > hung {
        t.error(format!(
            "{} reaches {top} m, above the {hung} m it hangs from",
            t.context()
        ));
        return None;
    }
    let mut parts = vec![frame.cuboid(
        [0.0, 0.0, bottom + board / 2.0],
        [thickness, width, board],
        0.0,
        material,
    )];
    if hung > top {
        for y in [0.4 * width, -0.4 * width] {
            parts.push(frame.rod([0.0, y, top], [0.0, y, hung], cable_r, cable_material));
        }
    }
    Some(parts)
}

/// Reads a `cable`: a thin rod from `from` to `to`, points in space.
pub(crate) fn cable(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let from = t.req_point3("from", COORD);
    let to = t.req_point3("to", COORD);
    let radius = t.f64_or("radius_m", 0.005, length_up_to(0.2));
    let material = cx.material(t, "material", "dark_rubber");
    let (from, to) = (from?, to?);
    let length = (0..3)
        .map(|i| (to[i] - from[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    if length < 1e-3 {
        t.error(format!(
            "{}: `from` and `to` are the same point",
            t.context()
        ));
        return None;
    }
    Some(vec![Part::rod(from, to, radius, material)])
}
