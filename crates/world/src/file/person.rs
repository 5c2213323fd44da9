//! People, standing or walking.

use tomlread::{Check, Table};

use super::common::{COORD, Cx, length_up_to, placement};
use crate::part::{Frame, Part};
use crate::walk::{Walk, WalkMode};

/// Reads a `person`: its parts where it is at t = 0, and its walk if any.
pub(crate) fn person(t: &Table<'_>, cx: &Cx<'_>) -> Option<(Vec<Part>, Option<Walk>)> {
    let height = t.f64_or("height_m", 1.7, Check::range(0.5, 2.3));
    let body = cx.material(t, "material", "clothing");
    let head = cx.material(t, "head_material", "skin");
    let walk_table = t.opt_table("walk", format!("`walk` of {}", t.context()));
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
            let walk = walk?;
            let (xy, heading) = walk.pose_at(0.0);
            (Frame::new(xy, heading), Some(walk))
        }
        None => (placement(t)?, None),
    };
    Some((body_parts(&frame, height, body, head), walk))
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
    Some(Walk {
        path,
        speed_mps: speed,
        mode,
        start_m: start,
    })
}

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
