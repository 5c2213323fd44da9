//! `[floor]` (the ground floor alone) or `[[floor]]` (the ground floor
//! and patches laid over it: levels, ramps, steps, thresholds).

use std::ops::Range;

use tomlread::{Check, Table};

use super::common::{ANGLE_DEG, COORD, Cx, length_up_to, simple_outline};
use crate::MaterialIndex;
use crate::floor::Plane;
use crate::part::Frame;
use crate::polygon;

/// The ground floor's bounds: (min, max).
pub(crate) type Bounds = ([f64; 2], [f64; 2]);

/// The steepest a floor patch may be, degrees: a steeper surface is a
/// wall or a flight of stairs (patches of their own).
pub(crate) const MAX_SLOPE_DEG: f64 = 60.0;

/// The smallest area a patch may have, square metres.
const MIN_PATCH_AREA_M2: f64 = 1e-4;

/// A floor patch as read, before the world gives it its obstacle index.
#[derive(Clone, Debug)]
pub(crate) struct PatchSpec {
    pub(crate) id: String,
    pub(crate) outline: Vec<[f64; 2]>,
    pub(crate) plane: Plane,
    pub(crate) material: MaterialIndex,
    pub(crate) line: usize,
    pub(crate) column: usize,
    /// Where its id is, for the id's uniqueness among obstacles.
    pub(crate) id_span: Range<usize>,
}

/// What the floor tables say.
#[derive(Clone, Debug)]
pub(crate) struct FloorSpec {
    pub(crate) bounds: Option<Bounds>,
    pub(crate) material: MaterialIndex,
    pub(crate) patches: Vec<PatchSpec>,
}

impl FloorSpec {
    /// The height of the floor's surface at `xy` as the patches make it:
    /// the topmost patch's there, else the ground floor's 0 (holes aside).
    pub(crate) fn height_at(&self, xy: [f64; 2]) -> f64 {
        self.patches
            .iter()
            .rev()
            .find(|p| crate::polygon::contains(&p.outline, xy))
            .map_or(0.0, |p| p.plane.z_at(xy))
    }
}

/// Reads `floor` in either form; `None` after an error.
pub(crate) fn read(top: &Table<'_>, cx: &Cx<'_>) -> Option<FloorSpec> {
    let default = cx.materials.builtin("vinyl_floor");
    let Some(value) = top.get("floor") else {
        return Some(FloorSpec {
            bounds: None,
            material: default,
            patches: Vec::new(),
        });
    };
    if value.type_name() != "array" {
        let floor = top.opt_table("floor", "`floor`")?;
        let ground = ground(&floor, cx);
        floor.finish();
        let (bounds, material) = ground?;
        return Some(FloorSpec {
            bounds,
            material,
            patches: Vec::new(),
        });
    }
    let tables = top.tables("floor");
    let (grounds, patches): (Vec<_>, Vec<_>) = tables
        .into_iter()
        .enumerate()
        .partition(|(_, t)| !t.contains("polygon") && !t.contains("size"));
    let mut spec = FloorSpec {
        bounds: None,
        material: default,
        patches: Vec::new(),
    };
    let mut ok = true;
    for (n, (_, mut t)) in grounds.into_iter().enumerate() {
        t.set_context("the ground floor");
        if n > 0 {
            t.error(
                "only one `[[floor]]` may be the ground floor (one with neither `polygon` nor `size`)",
            );
            ok = false;
        }
        match ground(&t, cx) {
            Some((bounds, material)) => (spec.bounds, spec.material) = (bounds, material),
            None => ok = false,
        }
        t.finish();
    }
    for (i, mut t) in patches {
        t.set_context(format!("floor #{}", i + 1));
        match patch(&mut t, cx, spec.material) {
            Some(p) => spec.patches.push(p),
            None => ok = false,
        }
        t.finish();
    }
    ok.then_some(spec)
}

/// The ground floor's optional `bounds = { min = [x, y], max = [x, y] }`
/// and `material`.
fn ground(floor: &Table<'_>, cx: &Cx<'_>) -> Option<(Option<Bounds>, MaterialIndex)> {
    let material = cx.material(floor, "material", "vinyl_floor");
    let _id = floor.opt_str("id");
    let bounds = match floor.opt_table("bounds", "`floor.bounds`") {
        Some(b) => {
            let (min, max) = (b.req_point2("min", COORD), b.req_point2("max", COORD));
            b.finish();
            let (min, max) = (min?, max?);
            if !(max[0] - min[0] >= 1.0 && max[1] - min[1] >= 1.0) {
                floor.error("`floor.bounds`: `max` must exceed `min` by at least 1 m in x and y");
                return None;
            }
            Some((min, max))
        }
        None if floor.contains("bounds") => return None,
        None => None,
    };
    Some((bounds, material))
}

/// A patch: `id`; `polygon = [[x, y], ..]` or `at`, `size = [l, w]` and
/// `yaw_deg`; `z_m`; `slope_deg` or `rise_m` over `run_m`, toward
/// `uphill_deg`; `material`.
fn patch(t: &mut Table<'_>, cx: &Cx<'_>, ground: MaterialIndex) -> Option<PatchSpec> {
    let id = t.req("id");
    let id_text = id.as_ref().and_then(|v| v.str()).map(str::to_string);
    if let Some(id) = &id_text {
        t.set_context(format!("floor `{id}`"));
    }
    let outline = outline(t);
    let z = t.f64_or("z_m", 0.0, Check::range(-50.0, 50.0));
    let slope = slope_rad(t);
    let uphill = t.f64_or("uphill_deg", 0.0, ANGLE_DEG).to_radians();
    let material = match t.get("material") {
        Some(_) => cx.material(t, "material", "vinyl_floor"),
        None => ground,
    };
    let (id, id_span) = (id_text?, id?.span());
    if !crate::material::valid_name(&id) {
        t.error(format!(
            "id \"{id}\" may only hold letters, digits, `_`, `-` and `.`"
        ));
        return None;
    }
    let outline = outline?;
    let (line, column) = t.reader().document().line_column(t.span().start);
    Some(PatchSpec {
        plane: Plane::sloped(&outline, z, slope?, uphill),
        id,
        outline,
        material,
        line,
        column,
        id_span,
    })
}

/// The patch's outline, counter-clockwise, checked to be a simple polygon.
fn outline(t: &Table<'_>) -> Option<Vec<[f64; 2]>> {
    let points = if t.contains("polygon") {
        for key in ["at", "size", "yaw_deg"] {
            if t.contains(key) {
                t.error(format!(
                    "{}: give `polygon` or `at`, `size` and `yaw_deg`, not both",
                    t.context()
                ));
                return None;
            }
        }
        t.req_points2("polygon", 3, COORD)?
    } else {
        let at = t.req_point2("at", COORD);
        let size = t.req("size").and_then(|v| v.point2(length_up_to(2000.0)));
        let yaw = t.f64_or("yaw_deg", 0.0, ANGLE_DEG).to_radians();
        rectangle(at?, size?, yaw).to_vec()
    };
    let points = simple_outline(t, points)?;
    if 0.5 * polygon::twice_signed_area(&points) < MIN_PATCH_AREA_M2 {
        t.error(format!("{}: its outline encloses no area", t.context()));
        return None;
    }
    Some(points)
}

/// The rectangle of full `size` centred on `at`, turned by `yaw`.
pub(crate) fn rectangle(at: [f64; 2], size: [f64; 2], yaw: f64) -> [[f64; 2]; 4] {
    let frame = Frame::new(at, yaw);
    let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
    [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]].map(|[x, y]| frame.xy(x, y))
}

/// `slope_deg`, or `rise_m` over `run_m`, as radians (0 when neither).
fn slope_rad(t: &Table<'_>) -> Option<f64> {
    let slope = Check::range(0.0, MAX_SLOPE_DEG);
    if t.contains("slope_deg") {
        if t.contains("rise_m") || t.contains("run_m") {
            t.error(format!(
                "{}: give `slope_deg` or `rise_m` and `run_m`, not both",
                t.context()
            ));
            return None;
        }
        return t.req_f64("slope_deg", slope).map(f64::to_radians);
    }
    if !(t.contains("rise_m") || t.contains("run_m")) {
        return Some(0.0);
    }
    let rise = t.req_f64("rise_m", Check::range(0.0, 50.0));
    let run = t.req_f64("run_m", length_up_to(1000.0));
    let angle = rise?.atan2(run?);
    if angle.to_degrees() > MAX_SLOPE_DEG {
        t.error(format!(
            "{}: a rise of {} m over a run of {} m is steeper than {MAX_SLOPE_DEG}°",
            t.context(),
            rise?,
            run?
        ));
        return None;
    }
    Some(angle)
}
