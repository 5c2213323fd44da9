//! Furniture and equipment: tables, water fountains, IV poles, carts,
//! wastebaskets, boxes.

use std::f64::consts::TAU;

use tomlread::{Check, Table};

use super::common::{Cx, Parts, length_up_to, placement};
use crate::part::{Frame, Part};
use crate::polygon;

/// Reads a `table`: a top on four legs, a pedestal, or a cantilever
/// (over-bed) base.
pub(crate) fn table(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let frame = placement(t);
    let size = t
        .get("size_m")
        .map_or(Some([1.2, 0.75]), |v| v.numbers::<2>(length_up_to(10.0)));
    let height = t.f64_or("height_m", 0.75, Check::range(0.2, 1.5));
    let top_t = t.f64_or("top_thickness_m", 0.03, length_up_to(0.2));
    let base = t.choice_or("base", &["legs", "pedestal", "cantilever"], "legs");
    let top = t.choice_or("top", &["rectangle", "round", "polygon"], "rectangle");
    let round = top == "round";
    if top != "rectangle" && base == "cantilever" {
        t.error(format!(
            "{} has a {top} top: its base is `legs` or `pedestal`",
            t.context()
        ));
        return None;
    }
    let leg = t.f64_or("leg_size_m", 0.05, length_up_to(0.3));
    let material = cx.material(t, "material", "wood");
    let leg_material = cx.material(t, "leg_material", "metal");
    if top == "polygon" {
        let outline = polygon_outline(t, leg);
        let frame = frame?;
        let under = height - top_t;
        let shape = TableShape {
            height,
            under,
            leg,
            base,
            material,
            leg_material,
        };
        return Some(polygon_table(&frame, &outline?, &shape));
    }
    let (frame, [length, width]) = (frame?, size?);
    if top_t >= height {
        t.error(format!(
            "the top of {} is thicker than the table is high",
            t.context()
        ));
        return None;
    }
    if leg * 2.0 + 0.06 > length.min(width) {
        t.error(format!(
            "{} is too small for legs {leg} m thick (size {length} × {width} m)",
            t.context()
        ));
        return None;
    }
    let under = height - top_t;
    if base != "legs" && under < 0.1 {
        t.error(format!(
            "{} stands only {under:.3} m under its top: too low for a {base} base",
            t.context()
        ));
        return None;
    }
    // A round top is a disc `length` across (its `size_m`'s first value);
    // its legs stand inside the rim, on the square inscribed in it.
    let (length, width) = if round {
        (
            length / std::f64::consts::SQRT_2,
            length / std::f64::consts::SQRT_2,
        )
    } else {
        (length, width)
    };
    let mut parts = vec![if round {
        Part::upright_cylinder(
            frame.xy(0.0, 0.0),
            height - top_t,
            height,
            length / std::f64::consts::SQRT_2,
            material,
        )
    } else {
        frame.cuboid(
            [0.0, 0.0, height - top_t / 2.0],
            [length, width, top_t],
            0.0,
            material,
        )
    }];
    let square = |x: f64, y: f64, z0: f64, z1: f64, sx: f64, sy: f64| {
        frame.cuboid(
            [x, y, (z0 + z1) / 2.0],
            [sx, sy, z1 - z0],
            0.0,
            leg_material,
        )
    };
    match base {
        "legs" => {
            let (lx, ly) = (
                length / 2.0 - 0.03 - leg / 2.0,
                width / 2.0 - 0.03 - leg / 2.0,
            );
            for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                parts.push(square(sx * lx, sy * ly, 0.0, under, leg, leg));
            }
        }
        "pedestal" => {
            let foot_t = 0.03;
            parts.push(Part::upright_cylinder(
                frame.xy(0.0, 0.0),
                foot_t,
                under,
                leg / 2.0,
                leg_material,
            ));
            parts.push(Part::upright_cylinder(
                frame.xy(0.0, 0.0),
                0.0,
                foot_t,
                0.4 * length.min(width),
                leg_material,
            ));
        }
        _ => {
            // An over-bed table: a column at one short end on a low U-shaped
            // foot whose arms run under the top (and under the bed).
            let (foot_h, bar) = (0.05, 0.05);
            let x_end = -length / 2.0;
            parts.push(square(x_end + leg / 2.0, 0.0, foot_h, under, leg, leg));
            parts.push(square(x_end + bar / 2.0, 0.0, 0.0, foot_h, bar, width));
            let arm = 0.7 * length;
            for y in [width / 2.0 - bar / 2.0, -width / 2.0 + bar / 2.0] {
                parts.push(square(x_end + arm / 2.0, y, 0.0, foot_h, arm, bar));
            }
        }
    }
    Some(parts)
}

/// What a polygonal table is made of besides its outline.
struct TableShape<'a> {
    height: f64,
    under: f64,
    leg: f64,
    base: &'a str,
    material: crate::MaterialIndex,
    leg_material: crate::MaterialIndex,
}

/// A polygonal top's `outline`, in the table's frame, counter-clockwise:
/// a polygon that does not cross itself, wide enough for its legs.
fn polygon_outline(t: &Table<'_>, leg: f64) -> Option<Vec<[f64; 2]>> {
    let outline = t.req_points2("outline", 3, super::common::COORD)?;
    let outline = super::common::simple_outline(t, outline)?;
    if polygon::narrowest_width(&outline) < 2.0 * leg + 0.06 {
        t.error(format!(
            "{}: the top is too narrow for legs {leg} m thick",
            t.context()
        ));
        return None;
    }
    Some(outline)
}

/// A table with a polygonal top: legs 3 cm in from its corners (toward
/// its centre), or a pedestal under its centre.
fn polygon_table(frame: &Frame, outline: &[[f64; 2]], shape: &TableShape<'_>) -> Vec<Part> {
    let world: Vec<[f64; 2]> = outline.iter().map(|p| frame.xy(p[0], p[1])).collect();
    let mut parts = crate::floor::prism(&world, shape.under, shape.height, shape.material);
    let n = outline.len() as f64;
    let centre = outline
        .iter()
        .fold([0.0, 0.0], |c, p| [c[0] + p[0] / n, c[1] + p[1] / n]);
    let leg = shape.leg;
    if shape.base == "pedestal" {
        let foot = 0.4 * polygon::narrowest_width(outline);
        let at = frame.xy(centre[0], centre[1]);
        parts.push(Part::upright_cylinder(
            at,
            0.03,
            shape.under,
            leg / 2.0,
            shape.leg_material,
        ));
        parts.push(Part::upright_cylinder(
            at,
            0.0,
            0.03,
            foot,
            shape.leg_material,
        ));
        return parts;
    }
    let inset = (leg / 2.0 + 0.03) * std::f64::consts::SQRT_2;
    for v in outline {
        let (dx, dy) = (centre[0] - v[0], centre[1] - v[1]);
        let d = dx.hypot(dy).max(1e-9);
        let at = [v[0] + dx / d * inset, v[1] + dy / d * inset];
        parts.push(frame.cuboid(
            [at[0], at[1], shape.under / 2.0],
            [leg, leg, shape.under],
            0.0,
            shape.leg_material,
        ));
    }
    parts
}

/// Reads a wall-mounted `water_fountain`: `at` is the middle of its back on
/// the wall, `yaw_deg` the way it faces (out of the wall); nothing below it.
pub(crate) fn water_fountain(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let frame = placement(t);
    let width = t.f64_or("width_m", 0.45, Check::range(0.1, 2.0));
    let depth = t.f64_or("depth_m", 0.45, Check::range(0.1, 1.5));
    let top = t.f64_or("top_m", 0.9, Check::range(0.2, 2.0));
    let underside = t.f64_or("underside_m", 0.68, Check::range(0.0, 2.0));
    let material = cx.material(t, "material", "metal");
    let frame = frame?;
    // The spout stands 4 cm proud of the basin, 10 cm behind its front.
    let spout = 0.04;
    if underside + spout + 0.05 > top {
        t.error(format!(
            "`underside_m` ({underside}) of {} must be at least 9 cm below `top_m` ({top})",
            t.context()
        ));
        return None;
    }
    let basin_top = top - spout;
    Some(vec![
        frame.cuboid(
            [depth / 2.0, 0.0, (underside + basin_top) / 2.0],
            [depth, width, basin_top - underside],
            0.0,
            material,
        ),
        Part::upright_cylinder(frame.xy(depth - 0.1, 0.0), basin_top, top, 0.015, material),
    ])
}

/// Reads an `iv_pole`: a slender pole with a hook bar (and a bag) on a low
/// base of castored legs.
pub(crate) fn iv_pole(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let frame = placement(t);
    let height = t.f64_or("height_m", 1.9, Check::range(0.5, 3.0));
    let pole_r = t.f64_or("pole_radius_m", 0.0125, length_up_to(0.05));
    let base_d = t.f64_or("base_diameter_m", 0.6, Check::range(0.2, 1.2));
    let base_h = t.f64_or("base_height_m", 0.12, Check::range(0.03, 0.15));
    let legs = t.i64_or("legs", 5, 3, 8);
    let bag = t.bool_or("bag", true);
    let material = cx.material(t, "material", "metal");
    let frame = frame?;
    let castor_h = 0.55 * base_h;
    let castor_r = (0.025f64).min(base_d / 10.0);
    let reach = base_d / 2.0 - castor_r;
    let hub = frame.xy(0.0, 0.0);
    let mut parts = vec![
        Part::upright_cylinder(hub, castor_h, base_h + 0.03, 0.035, material),
        Part::upright_cylinder(hub, base_h + 0.03, height, pole_r, material),
        // Hook bar across the top.
        frame.rod(
            [0.0, -0.15, height - 0.02],
            [0.0, 0.15, height - 0.02],
            0.008,
            material,
        ),
    ];
    for k in 0..legs {
        let a = TAU * k as f64 / legs as f64;
        let (s, c) = a.sin_cos();
        parts.push(frame.cuboid(
            [c * reach / 2.0, s * reach / 2.0, (castor_h + base_h) / 2.0],
            [reach, 0.03, base_h - castor_h],
            a,
            material,
        ));
        parts.push(Part::upright_cylinder(
            frame.xy(c * reach, s * reach),
            0.0,
            castor_h,
            castor_r,
            material,
        ));
    }
    if bag {
        let bag_material = cx.materials.builtin("white_plastic");
        parts.push(frame.cuboid(
            [0.0, 0.13, height - 0.25],
            [0.04, 0.12, 0.2],
            0.0,
            bag_material,
        ));
    }
    Some(parts)
}

/// Reads a `cart`: four corner posts on castors and shelves; open sides.
pub(crate) fn cart(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let frame = placement(t);
    let size = t
        .get("size_m")
        .map_or(Some([0.9, 0.5]), |v| v.numbers::<2>(Check::range(0.2, 5.0)));
    let height = t.f64_or("height_m", 1.0, Check::range(0.3, 2.5));
    let shelves = t.i64_or("shelves", 3, 1, 10) as usize;
    let bottom = t.f64_or("bottom_shelf_m", 0.15, Check::range(0.05, 2.0));
    let post = t.f64_or("post_size_m", 0.025, length_up_to(0.1));
    let shelf_t = t.f64_or("shelf_thickness_m", 0.02, length_up_to(0.1));
    let castor_h = t.f64_or("castor_height_m", 0.1, Check::range(0.02, 0.3));
    let material = cx.material(t, "material", "metal");
    let (frame, [length, width]) = (frame?, size?);
    if castor_h + shelf_t > bottom || bottom + shelf_t > height {
        t.error(format!(
            "the shelves of {} must lie between its castors ({castor_h} m) and its height ({height} m)",
            t.context()
        ));
        return None;
    }
    let (px, py) = (length / 2.0 - post / 2.0, width / 2.0 - post / 2.0);
    let mut parts = Vec::new();
    for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        let (x, y) = (sx * px, sy * py);
        parts.push(frame.cuboid(
            [x, y, (castor_h + height) / 2.0],
            [post, post, height - castor_h],
            0.0,
            material,
        ));
        parts.push(Part::upright_cylinder(
            frame.xy(x, y),
            0.0,
            castor_h,
            0.035,
            cx.materials.builtin("dark_rubber"),
        ));
    }
    for k in 0..shelves {
        let f = if shelves == 1 {
            1.0
        } else {
            k as f64 / (shelves - 1) as f64
        };
        let top = bottom + f * (height - bottom);
        parts.push(frame.cuboid(
            [0.0, 0.0, top - shelf_t / 2.0],
            [length, width, shelf_t],
            0.0,
            material,
        ));
    }
    Some(parts)
}

/// Reads a `wastebasket` (modelled solid up to its rim).
pub(crate) fn wastebasket(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let frame = placement(t);
    let round = t.choice_or("shape", &["round", "square"], "round") == "round";
    let width = t.f64_or("width_m", 0.3, Check::range(0.1, 1.0));
    let height = t.f64_or("height_m", 0.4, Check::range(0.1, 1.2));
    let material = cx.material(t, "material", "plastic");
    let frame = frame?;
    Some(vec![if round {
        Part::upright_cylinder(frame.xy(0.0, 0.0), 0.0, height, width / 2.0, material)
    } else {
        frame.cuboid(
            [0.0, 0.0, height / 2.0],
            [width, width, height],
            0.0,
            material,
        )
    }])
}

/// Reads a `box` standing on the floor.
pub(crate) fn box_(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let frame = placement(t);
    let size = t.get("size_m").map_or(Some([0.4, 0.3, 0.3]), |v| {
        v.numbers::<3>(length_up_to(20.0))
    });
    let material = cx.material(t, "material", "cardboard");
    let (frame, size) = (frame?, size?);
    Some(vec![frame.cuboid(
        [0.0, 0.0, size[2] / 2.0],
        size,
        0.0,
        material,
    )])
}
