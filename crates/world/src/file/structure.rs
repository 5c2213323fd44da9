//! The building: walls with doorways, doors with knobs, glass walls,
//! pillars, handrails, drop-offs.

use std::ops::Range;

use tomlread::{Check, Table};

use super::common::{ANGLE_DEG, COORD, Cx, Parts, direction, length_up_to, stations, yaw};
use crate::part::{Frame, Part};
use crate::{Hole, MaterialIndex, polygon};

/// Gap under a door leaf, metres.
const DOOR_UNDERCUT_M: f64 = 0.01;
/// Gap between a door leaf and the frame (jambs and head), metres.
const DOOR_GAP_M: f64 = 0.003;
/// Radius of a doorknob's shaft, metres.
const KNOB_SHAFT_RADIUS_M: f64 = 0.008;

/// One straight segment of a wall's centre line.
#[derive(Clone, Debug)]
pub(crate) struct Segment {
    start: [f64; 2],
    dir: [f64; 2],
    length: f64,
}

impl Segment {
    /// The point `s` metres along the segment, `n` metres to its left.
    fn point(&self, s: f64, n: f64) -> [f64; 2] {
        [
            self.start[0] + s * self.dir[0] - n * self.dir[1],
            self.start[1] + s * self.dir[1] + n * self.dir[0],
        ]
    }

    fn heading(&self) -> f64 {
        self.dir[1].atan2(self.dir[0])
    }
}

/// A named opening in a wall.
#[derive(Clone, Debug)]
pub(crate) struct Doorway {
    pub(crate) name: String,
    segment: usize,
    /// Distance of the doorway's centre from the segment's start, metres.
    center_m: f64,
    width_m: f64,
    height_m: f64,
}

/// What a door needs to know about its wall.
#[derive(Clone, Debug)]
pub(crate) struct WallInfo {
    segments: Vec<Segment>,
    thickness_m: f64,
    pub(crate) doorways: Vec<Doorway>,
}

/// Reads a `wall`: its parts, and what doors in it need.
pub(crate) fn wall(t: &Table<'_>, cx: &Cx<'_>) -> Option<(Vec<Part>, WallInfo)> {
    let points = t.req_points2("points", 2, COORD);
    let height = t.f64_or("height_m", 2.5, length_up_to(20.0));
    let thickness = t.f64_or("thickness_m", 0.12, length_up_to(2.0));
    let material = cx.material(t, "material", "paint");
    let doorway_tables = t.tables("doorways");

    let segments = points.as_ref().and_then(|p| wall_segments(t, p));
    let mut doorways = Vec::new();
    for mut d in doorway_tables {
        let name = d.req_str("name").unwrap_or("?").to_string();
        d.set_context(format!("doorway `{name}` of {}", t.context()));
        if let Some(doorway) = read_doorway(&d, &name, height, segments.as_deref()) {
            if doorways.iter().any(|o: &Doorway| o.name == doorway.name) {
                d.error(format!("{} has two doorways named `{name}`", t.context()));
            } else if let Some(other) = doorways.iter().find(|o| overlaps(o, &doorway)) {
                d.error(format!(
                    "doorway `{name}` overlaps doorway `{}`",
                    other.name
                ));
            } else {
                doorways.push(doorway);
            }
        }
        d.finish();
    }
    let segments = segments?;
    let closed = points.as_ref().is_some_and(|p| p.first() == p.last());
    let parts = wall_parts(&segments, &doorways, closed, height, thickness, material);
    let info = WallInfo {
        segments,
        thickness_m: thickness,
        doorways,
    };
    Some((parts, info))
}

fn wall_segments(t: &Table<'_>, points: &[[f64; 2]]) -> Option<Vec<Segment>> {
    let mut segments = Vec::new();
    for (i, w) in points.windows(2).enumerate() {
        let (dir, length) = direction(w[0], w[1]);
        if length < 1e-3 {
            t.error(format!(
                "`points[{}]` of {} repeats the point before it",
                i + 1,
                t.context()
            ));
            return None;
        }
        segments.push(Segment {
            start: w[0],
            dir,
            length,
        });
    }
    Some(segments)
}

fn read_doorway(
    d: &Table<'_>,
    name: &str,
    wall_height: f64,
    segments: Option<&[Segment]>,
) -> Option<Doorway> {
    let segment = d.i64_or("segment", 0, 0, 10_000) as usize;
    let center = d.req_f64("at_m", Check::NON_NEGATIVE);
    let width = d.f64_or("width_m", 0.9, length_up_to(20.0));
    let height = d.f64_or("height_m", 2.1, length_up_to(20.0));
    let (center, segments) = (center?, segments?);
    let Some(seg) = segments.get(segment) else {
        d.error(format!(
            "doorway `{name}` is on segment {segment}, but the wall has {} segment(s), numbered from 0",
            segments.len()
        ));
        return None;
    };
    if center - width / 2.0 < 0.0 || center + width / 2.0 > seg.length {
        d.error(format!(
            "doorway `{name}` ({width} m wide centred {center} m along segment {segment}) \
             does not fit in that segment, which is {:.3} m long",
            seg.length
        ));
        return None;
    }
    if height > wall_height {
        d.error(format!(
            "doorway `{name}` is {height} m high, higher than its wall ({wall_height} m)"
        ));
        return None;
    }
    Some(Doorway {
        name: name.to_string(),
        segment,
        center_m: center,
        width_m: width,
        height_m: height,
    })
}

fn overlaps(a: &Doorway, b: &Doorway) -> bool {
    a.segment == b.segment && (a.center_m - b.center_m).abs() < (a.width_m + b.width_m) / 2.0
}

/// The solid pieces of a wall: each segment less its doorways, plus a
/// lintel above each doorway. Segments are lengthened by half the
/// thickness at joints so corners close.
fn wall_parts(
    segments: &[Segment],
    doorways: &[Doorway],
    closed: bool,
    height: f64,
    thickness: f64,
    material: MaterialIndex,
) -> Vec<Part> {
    let last = segments.len() - 1;
    let mut parts = Vec::new();
    for (i, seg) in segments.iter().enumerate() {
        let start = if i > 0 || closed {
            -thickness / 2.0
        } else {
            0.0
        };
        let end = seg.length
            + if i < last || closed {
                thickness / 2.0
            } else {
                0.0
            };
        let mut openings: Vec<&Doorway> = doorways.iter().filter(|d| d.segment == i).collect();
        openings.sort_by(|a, b| a.center_m.total_cmp(&b.center_m));
        let mut from = start;
        for d in openings {
            let (d0, d1) = (d.center_m - d.width_m / 2.0, d.center_m + d.width_m / 2.0);
            push_wall_piece(&mut parts, seg, from..d0, 0.0..height, thickness, material);
            push_wall_piece(
                &mut parts,
                seg,
                d0..d1,
                d.height_m..height,
                thickness,
                material,
            );
            from = d1;
        }
        push_wall_piece(&mut parts, seg, from..end, 0.0..height, thickness, material);
    }
    parts
}

fn push_wall_piece(
    parts: &mut Vec<Part>,
    seg: &Segment,
    along: Range<f64>,
    z: Range<f64>,
    thickness: f64,
    material: MaterialIndex,
) {
    let (len, tall) = (along.end - along.start, z.end - z.start);
    if len < 1e-4 || tall < 1e-4 {
        return;
    }
    let mid = seg.point((along.start + along.end) / 2.0, 0.0);
    parts.push(Part::cuboid(
        [mid[0], mid[1], (z.start + z.end) / 2.0],
        [len, thickness, tall],
        seg.heading(),
        material,
    ));
}

/// A door as read from its table, before its wall is known.
#[derive(Clone, Debug)]
pub(crate) struct DoorSpec {
    pub(crate) wall: String,
    pub(crate) wall_span: Range<usize>,
    pub(crate) doorway: String,
    pub(crate) doorway_span: Range<usize>,
    open_rad: f64,
    hinge_at_start: bool,
    opens_left: bool,
    leaves: usize,
    thickness_m: f64,
    material: MaterialIndex,
    pub(crate) knob: Option<KnobSpec>,
}

/// A door's knobs, one obstacle per leaf.
#[derive(Clone, Debug)]
pub(crate) struct KnobSpec {
    /// One id per leaf.
    pub(crate) ids: Vec<String>,
    height_m: f64,
    proud_m: f64,
    radius_m: f64,
    backset_m: f64,
    material: MaterialIndex,
}

/// Reads a `door` (its wall is resolved later, when every wall is known).
pub(crate) fn door(t: &Table<'_>, id: &str, cx: &Cx<'_>) -> Option<DoorSpec> {
    let wall = t
        .req("wall")
        .and_then(|v| Some((v.str()?.to_string(), v.span())));
    let doorway = t
        .req("doorway")
        .and_then(|v| Some((v.str()?.to_string(), v.span())));
    let open = t
        .f64_or("open_deg", 0.0, Check::range(0.0, 180.0))
        .to_radians();
    let leaves = t.i64_or("leaves", 1, 1, 2) as usize;
    let hinge = if leaves == 2 && t.contains("hinge") {
        t.error(format!(
            "{} has two leaves, hinged at both jambs: remove `hinge`",
            t.context()
        ));
        "start"
    } else {
        t.choice_or("hinge", &["start", "end"], "start")
    };
    let opens = t.choice_or("opens", &["left", "right"], "left");
    let thickness = t.f64_or("thickness_m", 0.045, length_up_to(0.2));
    let material = cx.material(t, "material", "wood");
    let knob = knob(t, id, leaves, cx);
    let ((wall, wall_span), (doorway, doorway_span)) = (wall?, doorway?);
    Some(DoorSpec {
        wall,
        wall_span,
        doorway,
        doorway_span,
        open_rad: open,
        hinge_at_start: hinge == "start",
        opens_left: opens == "left",
        leaves,
        thickness_m: thickness,
        material,
        knob: knob?,
    })
}

/// `knob = false`, or a `knob` table, or nothing (a knob with defaults).
/// The outer `None` means errors.
fn knob(t: &Table<'_>, door_id: &str, leaves: usize, cx: &Cx<'_>) -> Option<Option<KnobSpec>> {
    let value = t.get("knob");
    if let Some(v) = value.as_ref().filter(|v| v.type_name() == "boolean") {
        if v.bool() == Some(true) {
            v.error("`knob = true` is the default: give a table to change the knob, or `knob = false` for none");
        }
        return Some(None);
    }
    let table = match &value {
        Some(v) => Some(v.table(format!("`knob` of {}", t.context()))?),
        None => None,
    };
    let spec = knob_spec(table.as_ref(), door_id, leaves, cx);
    if let Some(k) = table {
        k.finish();
    }
    if spec.radius_m * 2.0 > spec.proud_m {
        t.error(format!(
            "the knob of {} is {} m across but stands only {} m proud of the leaf",
            t.context(),
            2.0 * spec.radius_m,
            spec.proud_m
        ));
        return None;
    }
    Some(Some(spec))
}

/// A knob from its table, or the default knob without one.
fn knob_spec(k: Option<&Table<'_>>, door_id: &str, leaves: usize, cx: &Cx<'_>) -> KnobSpec {
    let get = |key: &str, default: f64, check: Check| {
        k.map_or(default, |k| k.f64_or(key, default, check))
    };
    let base = k
        .and_then(|k| k.opt_str("id"))
        .map_or_else(|| format!("{door_id}.knob"), str::to_string);
    let ids = if leaves == 1 {
        vec![base]
    } else {
        vec![format!("{base}.start"), format!("{base}.end")]
    };
    KnobSpec {
        ids,
        height_m: get("height_m", 0.95, Check::range(0.3, 1.8)),
        proud_m: get("proud_m", 0.06, Check::range(0.02, 0.15)),
        radius_m: get("radius_m", 0.028, Check::range(0.01, 0.05)),
        backset_m: get("backset_m", 0.065, Check::range(0.03, 0.3)),
        material: match k {
            Some(k) => cx.material(k, "material", "metal"),
            None => cx.materials.builtin("metal"),
        },
    }
}

/// Whether a door's knobs fit its leaves in this doorway.
pub(crate) fn check_knob_fits(spec: &DoorSpec, doorway: &Doorway) -> Result<(), String> {
    let Some(k) = &spec.knob else {
        return Ok(());
    };
    let leaf_width = doorway.width_m / spec.leaves as f64 - 2.0 * DOOR_GAP_M;
    let leaf_top = doorway.height_m - DOOR_GAP_M;
    if k.height_m + k.radius_m > leaf_top {
        return Err(format!(
            "its knob ({} m up) does not fit a leaf {leaf_top:.3} m high",
            k.height_m
        ));
    }
    if k.backset_m + k.radius_m > leaf_width {
        return Err(format!(
            "its knob ({} m from the leaf's edge) does not fit a leaf {leaf_width:.3} m wide",
            k.backset_m
        ));
    }
    Ok(())
}

/// The parts of a door's leaves, and of each leaf's knob.
pub(crate) fn door_parts(
    spec: &DoorSpec,
    wall: &WallInfo,
    doorway: &Doorway,
) -> (Vec<Part>, Vec<Vec<Part>>) {
    let seg = &wall.segments[doorway.segment];
    let side = if spec.opens_left { 1.0 } else { -1.0 };
    let jambs = [
        doorway.center_m - doorway.width_m / 2.0,
        doorway.center_m + doorway.width_m / 2.0,
    ];
    let leaf_width = doorway.width_m / spec.leaves as f64;
    // (jamb position along the segment, +1 if the leaf extends along +u)
    let hinges: Vec<(f64, f64)> = if spec.leaves == 2 {
        vec![(jambs[0], 1.0), (jambs[1], -1.0)]
    } else if spec.hinge_at_start {
        vec![(jambs[0], 1.0)]
    } else {
        vec![(jambs[1], -1.0)]
    };
    let (mut leaves, mut knobs) = (Vec::new(), Vec::new());
    for (s, along) in hinges {
        let hinge = seg.point(s, side * wall.thickness_m / 2.0);
        // The leaf turns about the hinge towards the side it opens to.
        let turn = along * side * spec.open_rad;
        let leaf_dir = seg.heading()
            + if along > 0.0 {
                0.0
            } else {
                std::f64::consts::PI
            }
            + turn;
        // Leaf frame: origin at the hinge, x along the leaf, y away from the
        // wall on the side the door opens to.
        let y_sign = along * side;
        let frame = Frame::new(hinge, leaf_dir);
        let t = spec.thickness_m;
        let z0 = DOOR_UNDERCUT_M;
        let z1 = doorway.height_m - DOOR_GAP_M;
        let x0 = DOOR_GAP_M;
        let x1 = leaf_width - DOOR_GAP_M;
        leaves.push(frame.cuboid(
            [(x0 + x1) / 2.0, -y_sign * t / 2.0, (z0 + z1) / 2.0],
            [x1 - x0, t, z1 - z0],
            0.0,
            spec.material,
        ));
        if let Some(k) = &spec.knob {
            knobs.push(knob_parts(&frame, k, x1 - k.backset_m, y_sign, t));
        }
    }
    (leaves, knobs)
}

/// A knob on both faces of a leaf: a ball on a short shaft each side.
fn knob_parts(frame: &Frame, k: &KnobSpec, x: f64, y_sign: f64, leaf_t: f64) -> Vec<Part> {
    let z = k.height_m;
    let mut parts = Vec::new();
    // Face at y = 0 (outward +y_sign) and face at y = -y_sign·t (outward -y_sign).
    for (face, out) in [(0.0, y_sign), (-y_sign * leaf_t, -y_sign)] {
        let ball = face + out * (k.proud_m - k.radius_m);
        parts.push(frame.rod([x, face, z], [x, ball, z], KNOB_SHAFT_RADIUS_M, k.material));
        let c = frame.point(x, ball, z);
        parts.push(Part::sphere(c, k.radius_m, k.material));
    }
    parts
}

/// Reads a `glass_wall`: panes between pillars (or one pane without them).
pub(crate) fn glass_wall(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let from = t.req_point2("from", COORD);
    let to = t.req_point2("to", COORD);
    let top = t.f64_or("height_m", 2.2, length_up_to(20.0));
    let gap = t.f64_or("gap_below_m", 0.0, Check::range(0.0, 5.0));
    let pane_t = t.f64_or("pane_thickness_m", 0.01, length_up_to(0.1));
    let glass = cx.material(t, "material", "glass");
    let spacing = t.opt_f64("pillar_spacing_m", length_up_to(100.0));
    let pillar = t.f64_or("pillar_size_m", 0.2, length_up_to(2.0));
    let pillar_top = t.f64_or("pillar_height_m", top, length_up_to(30.0));
    let pillar_material = cx.material(t, "pillar_material", "concrete");
    let (from, to) = (from?, to?);
    let (dir, length) = direction(from, to);
    if length < 0.05 {
        t.error(format!("{} is shorter than 5 cm", t.context()));
        return None;
    }
    if gap >= top {
        t.error(format!(
            "`gap_below_m` ({gap}) must be below the glass top `height_m` ({top})"
        ));
        return None;
    }
    let frame = Frame::new(from, dir[1].atan2(dir[0]));
    let pane = |a: f64, b: f64| {
        frame.cuboid(
            [(a + b) / 2.0, 0.0, (gap + top) / 2.0],
            [b - a, pane_t, top - gap],
            0.0,
            glass,
        )
    };
    let Some(spacing) = spacing else {
        return Some(vec![pane(0.0, length)]);
    };
    let at = stations(length, spacing);
    let apart = at[1] - at[0];
    if apart <= pillar + 0.01 {
        t.error(format!(
            "pillars {pillar} m wide every {apart:.3} m (`pillar_spacing_m` = {spacing}) leave no room for glass"
        ));
        return None;
    }
    let mut parts: Vec<Part> = at
        .iter()
        .map(|&s| {
            frame.cuboid(
                [s, 0.0, pillar_top / 2.0],
                [pillar, pillar, pillar_top],
                0.0,
                pillar_material,
            )
        })
        .collect();
    parts.extend(
        at.windows(2)
            .map(|w| pane(w[0] + pillar / 2.0, w[1] - pillar / 2.0)),
    );
    Some(parts)
}

/// Reads a free-standing `pillar`.
pub(crate) fn pillar(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let at = t.req_point2("at", COORD);
    let round = t.choice_or("shape", &["square", "round"], "square") == "round";
    let width = t.f64_or("width_m", 0.3, length_up_to(5.0));
    let height = t.f64_or("height_m", 2.7, length_up_to(30.0));
    let turn = yaw(t, "yaw_deg");
    let material = cx.material(t, "material", "concrete");
    let at = at?;
    Some(vec![if round {
        Part::upright_cylinder(at, 0.0, height, width / 2.0, material)
    } else {
        Part::cuboid(
            [at[0], at[1], height / 2.0],
            [width, width, height],
            turn,
            material,
        )
    }])
}

/// Reads a `handrail`: a round rail whose top is at `height_m`, on posts.
pub(crate) fn handrail(t: &Table<'_>, cx: &Cx<'_>) -> Parts {
    let from = t.req_point2("from", COORD);
    let to = t.req_point2("to", COORD);
    let height = t.f64_or("height_m", 0.9, Check::range(0.3, 1.5));
    let rail_r = t.f64_or("rail_radius_m", 0.02, length_up_to(0.1));
    let posts = t.bool_or("posts", true);
    let spacing = t.f64_or("post_spacing_m", 1.5, Check::range(0.2, 10.0));
    let post_r = t.f64_or("post_radius_m", 0.02, length_up_to(0.1));
    let material = cx.material(t, "material", "metal");
    let (from, to) = (from?, to?);
    let (dir, length) = direction(from, to);
    if length < 0.05 {
        t.error(format!("{} is shorter than 5 cm", t.context()));
        return None;
    }
    let z = height - rail_r;
    let frame = Frame::new(from, dir[1].atan2(dir[0]));
    let mut parts = vec![frame.rod([0.0, 0.0, z], [length, 0.0, z], rail_r, material)];
    if posts {
        parts.extend(
            stations(length, spacing)
                .into_iter()
                .map(|s| Part::upright_cylinder(frame.xy(s, 0.0), 0.0, z, post_r, material)),
        );
    }
    Some(parts)
}

/// Thickness of a pit's side walls and bottom, metres.
const PIT_WALL_M: f64 = 0.2;

/// Reads a `drop_off`: a hole in the floor (`min` and `max`, turned by
/// `yaw_deg` about its centre, or any `polygon`) and the pit under it.
pub(crate) fn drop_off(
    t: &Table<'_>,
    cx: &Cx<'_>,
    floor_thickness_m: f64,
) -> Option<(Vec<Part>, Hole)> {
    let outline = hole_outline(t);
    let depth = t.f64_or("depth_m", 3.0, Check::range(0.1, 50.0));
    let material = cx.material(t, "material", "concrete");
    let outline = super::common::simple_outline(t, outline?)?;
    if polygon::narrowest_width(&outline) < 0.05 {
        t.error(format!(
            "the hole of {} must be at least 5 cm across every way",
            t.context()
        ));
        return None;
    }
    let (min, max) = polygon::bounds(&outline);
    let hole = Hole {
        outline,
        min,
        max,
        depth_m: depth,
    };
    Some((pit_parts(&hole, floor_thickness_m, material), hole))
}

/// A hole's outline: `polygon`, or the rectangle `min`–`max` turned by
/// `yaw_deg` about its centre.
fn hole_outline(t: &Table<'_>) -> Option<Vec<[f64; 2]>> {
    if t.contains("polygon") {
        if let Some(key) = ["min", "max", "yaw_deg"]
            .into_iter()
            .find(|k| t.contains(k))
        {
            t.error(format!(
                "{}: give `polygon` or `min` and `max`, not both (`{key}` as well)",
                t.context()
            ));
            return None;
        }
        return t.req_points2("polygon", 3, COORD);
    }
    let min = t.req_point2("min", COORD);
    let max = t.req_point2("max", COORD);
    let yaw = t.f64_or("yaw_deg", 0.0, ANGLE_DEG).to_radians();
    let (min, max) = (min?, max?);
    if !(max[0] - min[0] >= 0.05 && max[1] - min[1] >= 0.05) {
        t.error(format!(
            "the hole of {} must be at least 5 cm each way: `max` must exceed `min` in x and y",
            t.context()
        ));
        return None;
    }
    if yaw == 0.0 {
        return Some(vec![min, [max[0], min[1]], max, [min[0], max[1]]]);
    }
    let centre = [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0];
    let size = [max[0] - min[0], max[1] - min[1]];
    Some(super::floor::rectangle(centre, size, yaw).to_vec())
}

/// Side walls below the floor slab's edge and a bottom `depth` down.
fn pit_parts(pit: &Hole, floor_thickness_m: f64, material: MaterialIndex) -> Vec<Part> {
    let ([x0, y0], [x1, y1], d, w) = (pit.min, pit.max, pit.depth_m, PIT_WALL_M);
    let top = -floor_thickness_m;
    let mut parts = vec![Part::aabb_box(
        [x0 - w, y0 - w, -d - w],
        [x1 + w, y1 + w, -d],
        material,
    )];
    if d <= floor_thickness_m {
        return parts;
    }
    if polygon::is_axis_rectangle(&pit.outline) {
        parts.extend([
            Part::aabb_box([x0 - w, y0 - w, -d], [x0, y1 + w, top], material),
            Part::aabb_box([x1, y0 - w, -d], [x1 + w, y1 + w, top], material),
            Part::aabb_box([x0, y0 - w, -d], [x1, y0, top], material),
            Part::aabb_box([x0, y1, -d], [x1, y1 + w, top], material),
        ]);
        return parts;
    }
    // Each edge's wall stands outside it (the outline runs
    // counter-clockwise, so outside is to the right).
    for (a, b) in polygon::edges(&pit.outline) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        if len < 1e-9 {
            continue;
        }
        let out = [dy / len * w / 2.0, -dx / len * w / 2.0];
        let centre = [
            (a[0] + b[0]) / 2.0 + out[0],
            (a[1] + b[1]) / 2.0 + out[1],
            (top - d) / 2.0,
        ];
        parts.push(Part::cuboid(
            centre,
            [len, w, top + d],
            dy.atan2(dx),
            material,
        ));
    }
    parts
}
