//! People, standing or walking.

use tomlread::{Check, Table, Value};

use super::common::{COORD, Cx, length_up_to, placement};
use crate::part::{Frame, Part};
use crate::walk::{Gait, Walk, WalkMode};

/// Reads a `person`: its parts where it is at t = 0, and its walk if any.
pub(crate) fn person(t: &Table<'_>, cx: &Cx<'_>) -> Option<(Vec<Part>, Option<Walk>)> {
    let height = t.f64_or("height_m", 1.7, Check::range(0.5, 2.3));
    let body = cx.material(t, "material", "clothing");
    let head = cx.material(t, "head_material", "skin");
    let walk_table = t.opt_table("walk", format!("`walk` of {}", t.context()));
    let swing = t.bool_or("swing_legs", true);
    let (frame, walk) = match walk_table {
        Some(w) => {
            if t.contains("at") || t.contains("yaw_deg") {
                t.error(format!(
                    "{} walks: it starts on its path and faces the way it goes, so it takes no `at` or `yaw_deg`",
                    t.context()
                ));
            }
            let walk = read_walk(&w);
            w.finish();
            let mut walk = walk?;
            if swing {
                walk.gait = Some(Gait::of_height(height, HIP_FRACTION * height, [0, 1]));
            }
            let (xy, heading) = walk.pose_at(0.0);
            (Frame::new(xy, heading), Some(walk))
        }
        None => (placement(t)?, None),
    };
    if let Some(g) = t.opt_table("group", format!("`group` of {}", t.context())) {
        let group = read_group(&g, walk.is_some());
        g.finish();
        let (count, radius) = group?;
        return Some((group_parts(&frame, count, radius, height, body, head), None));
    }
    Some((body_parts(&frame, height, body, head), walk))
}

/// `group = { count, radius_m }`: several people standing in a ring.
fn read_group(g: &Table<'_>, walks: bool) -> Option<(usize, f64)> {
    if walks {
        g.error(format!(
            "{} walks: a group stands (give the group its `at` instead of `walk`)",
            g.context()
        ));
        return None;
    }
    let count = g.i64_or("count", 3, 2, 12) as usize;
    let radius = g.f64_or("radius_m", 0.5, Check::range(0.25, 5.0));
    Some((count, radius))
}

/// `count` people standing evenly round a ring of `radius` about the
/// frame's origin, each facing its centre, the first on the frame's x axis.
fn group_parts(
    frame: &Frame,
    count: usize,
    radius: f64,
    height: f64,
    body: u32,
    head: u32,
) -> Vec<Part> {
    (0..count)
        .flat_map(|k| {
            let a = frame.yaw + std::f64::consts::TAU * k as f64 / count as f64;
            let at = [frame.x + radius * a.cos(), frame.y + radius * a.sin()];
            body_parts(
                &Frame::new(at, a + std::f64::consts::PI),
                height,
                body,
                head,
            )
        })
        .collect()
}

fn read_walk(w: &Table<'_>) -> Option<Walk> {
    let path = w.req_points2("path", 2, COORD);
    let speed = w.f64_or("speed_mps", 1.2, length_up_to(5.0));
    let mode = match w.choice_or("mode", &["loop", "back_and_forth"], "loop") {
        "loop" => WalkMode::Loop,
        _ => WalkMode::BackAndForth,
    };
    let start = w.f64_or("start_m", 0.0, Check::range(0.0, 100_000.0));
    let path = path?;
    let mode_legs = match mode {
        WalkMode::Loop => path.len(),
        WalkMode::BackAndForth => path.len() - 1,
    };
    let leg_speeds = w
        .get("leg_speeds_mps")
        .and_then(|v| per_item(&v, mode_legs, "leg", length_up_to(5.0)))
        .unwrap_or_default();
    let pauses = match w.get("pause_s") {
        None => Vec::new(),
        Some(v) if v.type_name() == "array" => {
            per_item(&v, path.len(), "path point", Check::range(0.0, 3600.0)).unwrap_or_default()
        }
        Some(v) => v
            .f64(Check::range(0.0, 3600.0))
            .map_or_else(Vec::new, |p| vec![p; path.len()]),
    };
    if let Some(i) = (1..path.len()).find(|&i| {
        let (a, b) = (path[i - 1], path[i]);
        (b[0] - a[0]).hypot(b[1] - a[1]) < 1e-3
    }) {
        w.error(format!(
            "`path[{i}]` of {} repeats the point before it",
            w.context()
        ));
        return None;
    }
    let mut walk = Walk::steady(path, speed, mode, start);
    walk.leg_speeds_mps = leg_speeds;
    walk.pause_s = pauses;
    Some(walk)
}

/// An array of exactly `count` numbers, one per `what`.
fn per_item(v: &Value<'_>, count: usize, what: &str, check: Check) -> Option<Vec<f64>> {
    let items = v.array()?;
    if items.len() != count {
        v.error(format!(
            "{} needs one value per {what}: {count}, found {}",
            v.name(),
            items.len()
        ));
        return None;
    }
    items.iter().map(|item| item.f64(check)).collect()
}

/// The hips' height as a share of a person's height (the legs' length).
const HIP_FRACTION: f64 = 0.8 / 1.7;

/// A body `height` tall in the frame (feet at its origin, facing +x): two
/// legs, a torso, two arms and a head.
fn body_parts(frame: &Frame, height: f64, body: u32, head: u32) -> Vec<Part> {
    let k = height / 1.7;
    let mut parts = Vec::new();
    for y in [0.1, -0.1] {
        parts.push(Part::upright_cylinder(
            frame.xy(0.0, y),
            0.0,
            0.8 * k,
            0.075,
            body,
        ));
    }
    parts.push(Part::upright_capsule(
        frame.xy(0.0, 0.0),
        0.8 * k,
        1.49 * k,
        0.14,
        body,
    ));
    for y in [0.19, -0.19] {
        parts.push(Part::upright_cylinder(
            frame.xy(0.0, y),
            0.78 * k,
            1.42 * k,
            0.045,
            body,
        ));
    }
    let r = 0.11;
    parts.push(Part::sphere(frame.point(0.0, 0.0, height - r), r, head));
    parts
}
