//! The world's obstacles as the renderer draws them: triangle meshes for
//! the 3D view and plan outlines for the top view.

use std::f64::consts::TAU;

use nalgebra::Point3;
use render::{ObstacleMesh, Outline};
use world::{ObstacleIndex, Part, PartShape, World};

use crate::FigureError;

/// Every obstacle of the world where it is now, as a triangle mesh with
/// its id and kind, in the world's order.
///
/// The triangles are the world's own ([`World::write_obj`], the geometry
/// `cowcatcher world export` writes), read back from its OBJ text: one
/// triangulation of the parts for export and figures. The floor is left out.
pub fn obstacle_meshes(world: &World) -> Result<Vec<ObstacleMesh>, FigureError> {
    let mut obj = Vec::new();
    world
        .write_obj(&mut obj)
        .map_err(|e| mesh_error(0, format!("cannot write the world's OBJ: {e}")))?;
    let text = String::from_utf8(obj).map_err(|e| mesh_error(0, e.to_string()))?;
    let objects = parse_obj(&text)?;
    let obstacles = world.obstacles();
    // The first object is the floor, then one per obstacle in order.
    let meshes = objects.get(1..).unwrap_or_default();
    if meshes.len() != obstacles.len() {
        return Err(mesh_error(
            0,
            format!(
                "the OBJ holds {} obstacle objects for {} obstacles",
                meshes.len(),
                obstacles.len()
            ),
        ));
    }
    meshes
        .iter()
        .zip(obstacles)
        .map(|(object, obstacle)| {
            let expected = obstacle.id.replace(char::is_whitespace, "_");
            if object.name != expected {
                return Err(mesh_error(
                    object.line,
                    format!("object {:?} where {expected:?} was due", object.name),
                ));
            }
            Ok(ObstacleMesh {
                id: obstacle.id.clone(),
                kind: obstacle.kind.as_str().to_owned(),
                positions: object.positions.clone(),
                indices: object.triangles.clone(),
            })
        })
        .collect()
}

fn mesh_error(line: usize, message: String) -> FigureError {
    FigureError::WorldMesh { line, message }
}

/// One `o` object of an OBJ file: its vertices and its triangles, indexed
/// within the object.
struct ObjObject {
    name: String,
    line: usize,
    positions: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
}

/// Reads the subset of OBJ that [`World::write_obj`] writes: `o`, `v`,
/// `vn` (ignored) and triangular `f a//a b//b c//c` lines with global
/// 1-based indices, each face referring to its own object's vertices.
fn parse_obj(text: &str) -> Result<Vec<ObjObject>, FigureError> {
    let mut objects: Vec<ObjObject> = Vec::new();
    let mut vertices_before = 0usize;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let mut words = line.split_ascii_whitespace();
        let bad = |what: &str| mesh_error(line_no, format!("{what}: {line:?}"));
        match words.next() {
            Some("o") => {
                if let Some(last) = objects.last() {
                    vertices_before += last.positions.len();
                }
                objects.push(ObjObject {
                    name: words.collect::<Vec<_>>().join(" "),
                    line: line_no,
                    positions: Vec::new(),
                    triangles: Vec::new(),
                });
            }
            Some("v") => {
                let object = objects
                    .last_mut()
                    .ok_or_else(|| bad("vertex before any object"))?;
                let mut p = [0f32; 3];
                for v in &mut p {
                    *v = words
                        .next()
                        .and_then(|w| w.parse::<f32>().ok())
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| bad("vertex without three finite coordinates"))?;
                }
                object.positions.push(p);
            }
            Some("f") => {
                let object = objects
                    .last_mut()
                    .ok_or_else(|| bad("face before any object"))?;
                let mut t = [0u32; 3];
                for v in &mut t {
                    let global = words
                        .next()
                        .and_then(|w| w.split('/').next())
                        .and_then(|w| w.parse::<usize>().ok())
                        .ok_or_else(|| bad("face without three vertex indices"))?;
                    let local = global
                        .checked_sub(vertices_before + 1)
                        .filter(|&l| l < object.positions.len())
                        .ok_or_else(|| bad("face refers to a vertex of another object"))?;
                    *v = u32::try_from(local).map_err(|_| bad("vertex index too large"))?;
                }
                object.triangles.push(t);
            }
            _ => {}
        }
    }
    Ok(objects)
}

/// How many corners a round part's plan outline has.
const ROUND_SEGMENTS: usize = 24;

/// The true obstacles' plan outlines: [`outlines_of`] every obstacle whose
/// footprint meets `window` (`(min_x, min_y, max_x, max_y)`, metres).
pub fn obstacle_outlines(world: &World, window: (f64, f64, f64, f64)) -> Vec<Outline> {
    (0..world.obstacles().len() as ObstacleIndex)
        .filter(|&o| footprint_meets(world, o, window))
        .flat_map(|o| outlines_of(world, o))
        .collect()
}

/// Whether obstacle `o`'s footprint where it is now meets `window`
/// (`(min_x, min_y, max_x, max_y)`, metres).
pub fn footprint_meets(world: &World, o: ObstacleIndex, window: (f64, f64, f64, f64)) -> bool {
    let (min, max) = world.footprint_aabb(o);
    let (x0, y0, x1, y1) = window;
    min[0] <= x1 && max[0] >= x0 && min[1] <= y1 && max[1] >= y0
}

/// Obstacle `o`'s plan outlines where it is now: the convex hull of each
/// of its parts seen from above ([`plan_hull`]); a drop-off's outline is
/// its hole. A part whose outline lies inside another part's (a table's
/// legs under its top) is left out, and only the largest outline carries
/// the obstacle's id as its label. An unknown index has none.
pub fn outlines_of(world: &World, o: ObstacleIndex) -> Vec<Outline> {
    let Some(obstacle) = world.obstacles().get(o as usize) else {
        return Vec::new();
    };
    let polygons: Vec<Vec<[f64; 2]>> = match &obstacle.hole {
        Some(hole) => vec![vec![
            [hole.min[0], hole.min[1]],
            [hole.max[0], hole.min[1]],
            [hole.max[0], hole.max[1]],
            [hole.min[0], hole.max[1]],
        ]],
        None => {
            let hulls: Vec<Vec<[f64; 2]>> = world
                .parts_now(o)
                .map(|part| plan_hull(&part))
                .filter(|hull| hull.len() >= 3)
                .collect();
            outermost(hulls)
        }
    };
    let largest = polygons
        .iter()
        .enumerate()
        .max_by(|a, b| area(a.1).total_cmp(&area(b.1)))
        .map(|(i, _)| i);
    polygons
        .into_iter()
        .enumerate()
        .map(|(i, points_xy)| Outline {
            label: if Some(i) == largest {
                obstacle.id.clone()
            } else {
                String::new()
            },
            points_xy,
        })
        .collect()
}

/// The part of a convex outline inside `window` (`(min_x, min_y, max_x,
/// max_y)`, metres), keeping its label; `None` when nothing of it is.
pub fn clip_outline(outline: Outline, window: (f64, f64, f64, f64)) -> Option<Outline> {
    let (x0, y0, x1, y1) = window;
    // Sutherland–Hodgman against each edge: (axis, bound, keep when above).
    let edges = [(0, x0, true), (0, x1, false), (1, y0, true), (1, y1, false)];
    let points = edges
        .iter()
        .fold(outline.points_xy, |polygon, &(axis, bound, above)| {
            let inside = |p: &[f64; 2]| {
                if above {
                    p[axis] >= bound
                } else {
                    p[axis] <= bound
                }
            };
            let n = polygon.len();
            let mut kept = Vec::with_capacity(n + 2);
            for i in 0..n {
                let (a, b) = (polygon[i], polygon[(i + 1) % n]);
                if inside(&a) {
                    kept.push(a);
                }
                if inside(&a) != inside(&b) {
                    let f = (bound - a[axis]) / (b[axis] - a[axis]);
                    kept.push([a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f]);
                }
            }
            kept
        });
    (points.len() >= 3).then_some(Outline {
        label: outline.label,
        points_xy: points,
    })
}

/// The hulls that do not lie inside another one (of two equal hulls, the first).
fn outermost(hulls: Vec<Vec<[f64; 2]>>) -> Vec<Vec<[f64; 2]>> {
    let inside_other = |i: usize| {
        hulls.iter().enumerate().any(|(j, other)| {
            j != i
                && hulls[i].iter().all(|&p| contains(other, p))
                && (j < i || !hulls[j].iter().all(|&p| contains(&hulls[i], p)))
        })
    };
    let keep: Vec<bool> = (0..hulls.len()).map(|i| !inside_other(i)).collect();
    hulls
        .into_iter()
        .zip(keep)
        .filter_map(|(h, k)| k.then_some(h))
        .collect()
}

/// A part's outline seen from above: the convex hull of its shape
/// projected on the floor (round shapes as 24-gons).
pub fn plan_hull(part: &Part) -> Vec<[f64; 2]> {
    let world_xy = |x: f64, y: f64, z: f64| {
        let p = part.pose * Point3::new(x, y, z);
        [p.x, p.y]
    };
    let circle = |r: f64, z: f64| {
        (0..ROUND_SEGMENTS).map(move |k| {
            let (s, c) = (TAU * k as f64 / ROUND_SEGMENTS as f64).sin_cos();
            (r * c, r * s, z)
        })
    };
    let points: Vec<[f64; 2]> = match part.shape {
        PartShape::Cuboid { half_extents: h } => (0..8)
            .map(|i| {
                let sign = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
                world_xy(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z)
            })
            .collect(),
        PartShape::Cylinder {
            radius,
            half_height,
        } => circle(radius, -half_height)
            .chain(circle(radius, half_height))
            .map(|(x, y, z)| world_xy(x, y, z))
            .collect(),
        // A ball's outline is a circle about its centre's plan position
        // (whatever the pose's rotation); a capsule's is the hull of its
        // two end balls' circles.
        PartShape::Sphere { radius } => ball_circles(part, radius, &[0.0]),
        PartShape::Capsule {
            radius,
            half_height,
        } => ball_circles(part, radius, &[-half_height, half_height]),
        PartShape::Triangle { vertices } => vertices
            .iter()
            .map(|v| {
                let w = part.pose * v;
                [w.x, w.y]
            })
            .collect(),
    };
    convex_hull(points)
}

fn ball_circles(part: &Part, radius: f64, centres_z: &[f64]) -> Vec<[f64; 2]> {
    centres_z
        .iter()
        .flat_map(|&z| {
            let c = part.pose * Point3::new(0.0, 0.0, z);
            (0..ROUND_SEGMENTS).map(move |k| {
                let (s, co) = (TAU * k as f64 / ROUND_SEGMENTS as f64).sin_cos();
                [c.x + radius * co, c.y + radius * s]
            })
        })
        .collect()
}

/// The convex hull (Andrew's monotone chain), counter-clockwise, without
/// collinear points; fewer than three points come back as they are.
pub fn convex_hull(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    points.retain(|p| p[0].is_finite() && p[1].is_finite());
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(points.len() * 2);
    for pass in [points.clone(), points.into_iter().rev().collect()] {
        let start = hull.len();
        for p in pass {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// The area of a simple polygon (shoelace), positive counter-clockwise.
fn area(polygon: &[[f64; 2]]) -> f64 {
    let n = polygon.len();
    (0..n)
        .map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}

/// Whether `p` lies inside or on the counter-clockwise convex polygon.
fn contains(polygon: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = polygon.len();
    n >= 3
        && (0..n).all(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= -1e-9
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_index_their_own_objects_vertices_from_one() {
        let text = "o floor\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//2 3//3\n\
                    o a\nvn 0 0 1\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 4//4 5//5 6//6\n";
        let objects = parse_obj(text).unwrap();
        assert_eq!(objects.len(), 2);
        assert_eq!(objects[1].name, "a");
        assert_eq!(objects[1].positions[2], [0.0, 1.0, 1.0]);
        assert_eq!(objects[1].triangles, [[0, 1, 2]]);
    }

    #[test]
    fn bad_obj_text_is_an_error_that_names_its_line() {
        let cases = [
            ("v 0 0 0\n", 1),
            ("o a\nv 0 0\n", 2),
            ("o a\nv 0 0 nan\n", 2),
            ("o a\nv 0 0 0\nf 1 2 3\n", 3),
            ("o a\nv 0 0 0\no b\nv 0 0 0\nf 1 2 2\n", 5),
            ("o a\nf 0 0 0\n", 2),
        ];
        for (text, line) in cases {
            match parse_obj(text) {
                Err(FigureError::WorldMesh { line: l, .. }) => assert_eq!(l, line, "{text:?}"),
                other => panic!("{text:?} gave {:?}", other.map(|o| o.len())),
            }
        }
    }

    #[test]
    fn an_outline_is_cut_at_the_window_edge() {
        let square = |x0: f64, y0: f64, x1: f64, y1: f64| Outline {
            label: "s".into(),
            points_xy: vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
        };
        let window = (0.0, 0.0, 10.0, 10.0);
        // Half across the right edge: the inner half is left.
        let cut = clip_outline(square(8.0, 2.0, 12.0, 4.0), window).unwrap();
        assert_eq!(cut.label, "s");
        assert!((area(&cut.points_xy) - 4.0).abs() < 1e-12, "{cut:?}");
        assert!(cut.points_xy.iter().all(|p| p[0] <= 10.0));
        // Over a corner: a 1 × 1 square is left.
        let cut = clip_outline(square(9.0, 9.0, 11.0, 11.0), window).unwrap();
        assert!((area(&cut.points_xy) - 1.0).abs() < 1e-12, "{cut:?}");
        // Inside: untouched; outside: nothing.
        let inside = square(1.0, 1.0, 2.0, 2.0);
        assert_eq!(clip_outline(inside.clone(), window), Some(inside));
        assert_eq!(clip_outline(square(11.0, 1.0, 12.0, 2.0), window), None);
    }

    #[test]
    fn garbage_never_panics() {
        // A fixed pseudo-random stream of OBJ-ish characters: the same every run.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..200 {
            let text: String = (0..200)
                .map(|_| {
                    state = state
                        .wrapping_mul(6_364_136_223_846_793_005)
                        .wrapping_add(1);
                    b"ofv /0123456789.-\n e"[(state >> 59) as usize % 20] as char
                })
                .collect();
            let _ = parse_obj(&text);
        }
    }
}
