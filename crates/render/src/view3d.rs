//! The 3D view: the 2.5D map as lit columns, scan points, the robot and the
//! world's obstacles, in perspective.
//!
//! Geometry is built relative to the robot's position so that f32 keeps
//! millimetres wherever in the world the robot is.

use std::collections::HashMap;

use glam::{Mat4, Vec3, Vec4};

use crate::canvas::Canvas;
use crate::error::RenderError;
use crate::gpu::{Mesh, Vertex3, WorldLayer};
use crate::overlay::{self, Entry, Ink, Swatch};
use crate::scene::{Camera, CellClass, Grid, ObstacleMesh, Scene3d};
use crate::style::{ObstacleDraw, Style};
use raster::{FontAtlas, Rgba8, fade};

/// Scan points are drawn this many pixels in radius at any distance.
const POINT_RADIUS_PX: f32 = 3.0;
/// Faces meeting at more than this angle have their shared edge outlined.
const FEATURE_EDGE_COS: f32 = 0.94; // about 20°

const UP: [i8; 4] = [0, 0, 127, 0];
const UNLIT: [i8; 4] = [0; 4];

/// The pieces of a 3D frame.
pub(crate) struct Frame3d {
    pub world: WorldLayer,
    pub overlay: Canvas,
}

/// The camera resolved into matrices and a basis.
struct View {
    eye: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    view_proj: Mat4,
    /// World size of one pixel at unit distance along `forward`.
    px_at_unit_depth: f32,
    /// The six planes bounding what the camera sees, as (normal, offset)
    /// with the inside where `normal · p + offset ≥ 0`.
    frustum: [Vec4; 6],
}

impl View {
    /// Whether any of the sphere at `centre` of `radius` may be in view.
    fn may_see(&self, centre: Vec3, radius: f32) -> bool {
        self.frustum
            .iter()
            .all(|p| p.truncate().dot(centre) + p.w >= -radius * p.truncate().length())
    }
}

/// The frustum planes of a view-projection matrix with depth in 0–1
/// (Gribb and Hartmann's method).
fn frustum_planes(m: Mat4) -> [Vec4; 6] {
    let (r0, r1, r2, r3) = (m.row(0), m.row(1), m.row(2), m.row(3));
    [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2]
}

pub(crate) fn build(
    scene: &Scene3d,
    size: (u32, u32),
    style: &Style,
    atlas: &mut FontAtlas,
) -> Result<Frame3d, RenderError> {
    scene.grid.validate()?;
    scene.robot.validate()?;
    if !(scene.robot_height_m.is_finite() && scene.robot_height_m >= 0.0) {
        return Err(RenderError::InvalidScene(format!(
            "robot height {} m is not a non-negative number",
            scene.robot_height_m
        )));
    }
    let camera = scene
        .camera
        .unwrap_or_else(|| Camera::default_for(&scene.robot.pose));
    camera.validate()?;
    let origin = (scene.robot.pose.x_m, scene.robot.pose.y_m);
    let view = resolve_camera(&camera, origin, size, scene);

    let mut opaque = grid_mesh(&scene.grid, style, origin, |c, r| view.may_see(c, r));
    add_robot(&mut opaque, scene, style, origin);
    let mut markers = Mesh::default();
    add_scan_points(&mut markers, scene, &view, style, origin);
    let kinds = kind_colours(&scene.obstacles, style);
    let mut world = WorldLayer {
        view_proj: view.view_proj.to_cols_array_2d(),
        eye: view.eye.to_array(),
        light: light_direction(&view).to_array(),
        opaque,
        markers,
        lines: Vec::new(),
        translucent: Vec::new(),
        translucent_parts: Vec::new(),
    };
    match style.obstacles_3d {
        ObstacleDraw::Translucent => {
            add_translucent(&mut world, scene, &view, &kinds, style, origin)
        }
        ObstacleDraw::Outline => add_outlines(&mut world, scene, &kinds, origin),
        ObstacleDraw::Hidden => {}
    }

    let px = style.text_px_for(size);
    let mut canvas = Canvas::new(atlas);
    let ink = Ink {
        text: style.palette.text,
        panel: style.palette.panel,
    };
    let margin = style.margin_px.max(0.0);
    if style.show_legend {
        let entries = legend_entries(scene, style, &kinds);
        overlay::legend(&mut canvas, atlas, [margin, margin], px, ink, &entries);
    }
    if let Some(title) = &scene.title {
        overlay::title(&mut canvas, atlas, size.0, margin, px, ink, title);
    }
    Ok(Frame3d {
        world,
        overlay: canvas,
    })
}

fn local(origin: (f64, f64), x: f64, y: f64, z: f64) -> [f32; 3] {
    [(x - origin.0) as f32, (y - origin.1) as f32, z as f32]
}

fn resolve_camera(camera: &Camera, origin: (f64, f64), size: (u32, u32), scene: &Scene3d) -> View {
    let [ex, ey, ez] = camera.eye;
    let [tx, ty, tz] = camera.target;
    let eye = Vec3::from(local(origin, ex, ey, ez));
    let target = Vec3::from(local(origin, tx, ty, tz));
    let forward = (target - eye).normalize();
    // Looking straight down, "up" on screen is the robot's heading.
    let (s, c) = scene.robot.pose.yaw_rad.sin_cos();
    let world_up = if forward.z.abs() > 0.999 {
        Vec3::new(c as f32, s as f32, 0.0)
    } else {
        Vec3::Z
    };
    let right = forward.cross(world_up).normalize();
    let up = right.cross(forward);
    let aspect = size.0 as f32 / size.1 as f32;
    let fov = camera.fov_y_rad as f32;
    let far = far_distance(eye, scene, origin);
    let near = (far * 1e-4).max(0.02);
    // Right-handed, depth in [0, 1] as wgpu wants it.
    let view_proj = glam::camera::rh::proj::directx::perspective(fov, aspect, near, far)
        * glam::camera::rh::view::look_at_mat4(eye, target, world_up);
    View {
        eye,
        forward,
        right,
        up,
        view_proj,
        px_at_unit_depth: 2.0 * (fov / 2.0).tan() / size.1 as f32,
        frustum: frustum_planes(view_proj),
    }
}

/// Beyond everything in the scene, seen from `eye`.
fn far_distance(eye: Vec3, scene: &Scene3d, origin: (f64, f64)) -> f32 {
    let (x0, y0, x1, y1) = scene.grid.bounds();
    let tallest = scene
        .grid
        .cells
        .iter()
        .map(|c| c.elevation_m.abs())
        .filter(|e| e.is_finite())
        .fold(0.0f32, f32::max);
    let corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    let grid = corners
        .iter()
        .map(|&(x, y)| (Vec3::from(local(origin, x, y, 0.0)) - eye).length() + tallest)
        .fold(0.0f32, f32::max);
    let obstacles = scene
        .obstacles
        .iter()
        .flat_map(|o| &o.positions)
        .map(|p| Vec3::new(p[0] - origin.0 as f32, p[1] - origin.1 as f32, p[2]))
        .filter(|p| p.is_finite())
        .map(|p| (p - eye).length())
        .fold(0.0f32, f32::max);
    grid.max(obstacles).max(10.0) * 1.1
}

fn light_direction(view: &View) -> Vec3 {
    (view.right * 0.35 - view.forward * 0.5 + Vec3::Z * 0.8).normalize()
}

fn normal_i8(n: Vec3) -> [i8; 4] {
    let n = n.normalize_or_zero() * 127.0;
    [n.x.round() as i8, n.y.round() as i8, n.z.round() as i8, 0]
}

impl Mesh {
    fn quad(&mut self, corners: [[f32; 3]; 4], normal: [i8; 4], colour: Rgba8) {
        let base = self.vertices.len() as u32;
        self.vertices.extend(corners.iter().map(|&pos| Vertex3 {
            pos,
            normal,
            colour,
        }));
        self.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
}

/// How thick an overhang is drawn: the map knows its top, not its
/// underside, and the floor was seen below it.
const OVERHANG_SLAB_M: f32 = 0.05;

/// The part of a cell's column that is solid, as the 3D view draws it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Column {
    /// Solid from the floor (or from below it, for a drop-off) to `top`.
    Solid { top: f32 },
    /// A slab from `bottom` to `top`, floor beneath.
    Slab { bottom: f32, top: f32 },
}

impl Column {
    fn top(self) -> f32 {
        match self {
            Column::Solid { top } | Column::Slab { top, .. } => top,
        }
    }

    /// The height up to which this column hides a neighbour's side face.
    fn solid_to(self) -> f32 {
        match self {
            Column::Solid { top } => top,
            Column::Slab { .. } => 0.0,
        }
    }
}

/// A cell's column: its elevation if sensed, else the floor.
fn column(grid: &Grid, col: i64, row: i64) -> Option<Column> {
    if col < 0 || row < 0 {
        return None;
    }
    grid.get(col as u32, row as u32).map(|c| {
        let top = if c.known && c.elevation_m.is_finite() {
            c.elevation_m
        } else {
            0.0
        };
        if c.known && c.class == CellClass::Overhang && top > OVERHANG_SLAB_M {
            Column::Slab {
                bottom: top - OVERHANG_SLAB_M,
                top,
            }
        } else {
            Column::Solid { top }
        }
    })
}

/// Every cell as the top face of its column, with side faces wherever a
/// neighbour leaves them open (outside the grid counts as the floor);
/// overhangs are slabs with the floor drawn beneath. Cells whose bounding
/// sphere (`centre`, `radius`) `in_view` rejects are left out.
///
/// Faces are not merged across cells: every corner is computed from its
/// lattice index alone, so neighbouring faces share exact vertices and
/// leave no cracks (merged runs would meet their neighbours in T-junctions,
/// which rasterise with pinholes).
fn grid_mesh(
    grid: &Grid,
    style: &Style,
    origin: (f64, f64),
    in_view: impl Fn(Vec3, f32) -> bool,
) -> Mesh {
    let mut mesh = Mesh::default();
    let half = grid.resolution_m as f32 / 2.0;
    for row in 0..grid.height {
        for col in 0..grid.width {
            let (Some(cell), Some(kind)) = (
                grid.get(col, row),
                column(grid, i64::from(col), i64::from(row)),
            ) else {
                continue;
            };
            let (low, high) = (kind.top().min(0.0), kind.top().max(0.0));
            let corner = Vec3::from(lattice(grid, origin, col, row, f64::from(low)));
            let extent = Vec3::new(half, half, (high - low) / 2.0);
            if !in_view(corner + extent, extent.length()) {
                continue;
            }
            let colour = style.cell_colour(cell);
            add_sides(&mut mesh, grid, kind, colour, origin, (col, row));
            if !cell.known {
                // Unseen cells' tops are drawn in runs, below.
                continue;
            }
            let face = |z: f32| {
                let z = f64::from(z);
                [
                    lattice(grid, origin, col, row, z),
                    lattice(grid, origin, col + 1, row, z),
                    lattice(grid, origin, col + 1, row + 1, z),
                    lattice(grid, origin, col, row + 1, z),
                ]
            };
            mesh.quad(face(kind.top()), UP, colour);
            if let Column::Slab { bottom, .. } = kind {
                let [a, b, c, d] = face(bottom);
                mesh.quad([d, c, b, a], normal_i8(Vec3::NEG_Z), colour);
                mesh.quad(face(0.0), UP, style.palette.floor);
            }
        }
        add_unseen_runs(&mut mesh, grid, style, origin, row, &in_view);
    }
    mesh
}

fn unseen(grid: &Grid, col: u32, row: u32) -> bool {
    grid.get(col, row).is_some_and(|c| !c.known)
}

/// The floor of each run of unseen cells in `row` as one strip. So that it
/// meets its neighbours without T-junctions, each long edge carries a
/// vertex wherever a face of the neighbouring row has a corner: at every
/// boundary of a seen neighbour cell (unseen neighbours are runs too, and
/// their ends are such boundaries).
fn add_unseen_runs(
    mesh: &mut Mesh,
    grid: &Grid,
    style: &Style,
    origin: (f64, f64),
    row: u32,
    in_view: &impl Fn(Vec3, f32) -> bool,
) {
    let colour = style.palette.unknown;
    let mut start = 0;
    while start < grid.width {
        if !unseen(grid, start, row) {
            start += 1;
            continue;
        }
        let mut end = start + 1;
        while end < grid.width && unseen(grid, end, row) {
            end += 1;
        }
        let a = Vec3::from(lattice(grid, origin, start, row, 0.0));
        let b = Vec3::from(lattice(grid, origin, end, row + 1, 0.0));
        if in_view((a + b) / 2.0, (b - a).length() / 2.0) {
            let mut corners = |edge_row: u32, neighbour_row: Option<u32>| -> Vec<u32> {
                let seen_at = |col: u32| neighbour_row.is_some_and(|r| !unseen(grid, col, r));
                (start..=end)
                    .filter(|&k| k == start || k == end || seen_at(k - 1) || seen_at(k))
                    .map(|k| {
                        let index = mesh.vertices.len() as u32;
                        mesh.vertices.push(Vertex3 {
                            pos: lattice(grid, origin, k, edge_row, 0.0),
                            normal: UP,
                            colour,
                        });
                        index
                    })
                    .collect()
            };
            let below = corners(row, row.checked_sub(1));
            let above = corners(row + 1, (row + 1 < grid.height).then_some(row + 1));
            ladder(mesh, &below, &above);
        }
        start = end;
    }
}

/// Triangulates the strip between two rows of vertices (both running in +x
/// and sharing their first and last x) so that every segment of either row
/// is an edge of exactly one triangle; counter-clockwise seen from +z when
/// `below` has the smaller y.
fn ladder(mesh: &mut Mesh, below: &[u32], above: &[u32]) {
    let x = |i: u32| mesh.vertices[i as usize].pos[0];
    let (mut i, mut j) = (0, 0);
    while i + 1 < below.len() || j + 1 < above.len() {
        let advance_below =
            j + 1 == above.len() || (i + 1 < below.len() && x(below[i + 1]) <= x(above[j + 1]));
        let triangle = if advance_below {
            i += 1;
            [below[i - 1], below[i], above[j]]
        } else {
            j += 1;
            [below[i], above[j], above[j - 1]]
        };
        mesh.indices.extend_from_slice(&triangle);
    }
}

/// The corner of the cell lattice at column edge `col` and row edge `row`.
fn lattice(grid: &Grid, origin: (f64, f64), col: u32, row: u32, z: f64) -> [f32; 3] {
    let x = grid.origin_x_m + f64::from(col) * grid.resolution_m;
    let y = grid.origin_y_m + f64::from(row) * grid.resolution_m;
    local(origin, x, y, z)
}

/// The open part of a column's side facing a neighbour, as (low, high).
fn open_side(own: Column, neighbour: Option<Column>) -> Option<(f32, f32)> {
    let (low, high) = match (own, neighbour) {
        (Column::Solid { top }, None) => (top.min(0.0), top),
        (Column::Solid { top }, Some(n)) => (n.solid_to(), top),
        (Column::Slab { bottom, top }, None) => (bottom, top),
        (Column::Slab { bottom, top }, Some(Column::Solid { top: n })) => (bottom.max(n), top),
        (Column::Slab { bottom, top }, Some(Column::Slab { top: n, .. })) if n < top => {
            (bottom.max(n), top)
        }
        (Column::Slab { .. }, Some(Column::Slab { .. })) => return None,
    };
    (low < high).then_some((low, high))
}

fn add_sides(
    mesh: &mut Mesh,
    grid: &Grid,
    own: Column,
    colour: Rgba8,
    origin: (f64, f64),
    (col, row): (u32, u32),
) {
    let (c, r) = (i64::from(col), i64::from(row));
    // (neighbour, the shared edge's lattice corners from a to b as seen
    // from outside, outward normal)
    let sides = [
        ((c + 1, r), (col + 1, row), (col + 1, row + 1), Vec3::X),
        ((c - 1, r), (col, row + 1), (col, row), Vec3::NEG_X),
        ((c, r + 1), (col + 1, row + 1), (col, row + 1), Vec3::Y),
        ((c, r - 1), (col, row), (col + 1, row), Vec3::NEG_Y),
    ];
    for ((nc, nr), a, b, normal) in sides {
        if let Some((lo, hi)) = open_side(own, column(grid, nc, nr)) {
            let (lo, hi) = (f64::from(lo), f64::from(hi));
            mesh.quad(
                [
                    lattice(grid, origin, a.0, a.1, lo),
                    lattice(grid, origin, b.0, b.1, lo),
                    lattice(grid, origin, b.0, b.1, hi),
                    lattice(grid, origin, a.0, a.1, hi),
                ],
                normal_i8(normal),
                colour,
            );
        }
    }
}

/// The robot as a box on its footprint with a white heading arrow on top.
fn add_robot(mesh: &mut Mesh, scene: &Scene3d, style: &Style, origin: (f64, f64)) {
    let robot = &scene.robot;
    let h = scene.robot_height_m.max(0.02);
    let corners = robot.footprint.corners(&robot.pose);
    let at = |i: usize, z: f64| local(origin, corners[i % 4].0, corners[i % 4].1, z);
    let colour = style.palette.robot;
    for i in 0..4 {
        let a = Vec3::from(at(i, 0.0));
        let b = Vec3::from(at(i + 1, 0.0));
        let outward = (b - a).cross(Vec3::Z);
        mesh.quad(
            [at(i, 0.0), at(i + 1, 0.0), at(i + 1, h), at(i, h)],
            normal_i8(outward),
            colour,
        );
    }
    mesh.quad([at(0, h), at(1, h), at(2, h), at(3, h)], UP, colour);
    let pose = &robot.pose;
    let fp = &robot.footprint;
    let lift = h + 0.005;
    let arrow = |forward: f64, left: f64| {
        let (x, y) = pose.to_world(
            fp.offset_m + forward * fp.length_m / 2.0,
            left * fp.width_m / 2.0,
        );
        local(origin, x, y, lift)
    };
    let tip = arrow(0.8, 0.0);
    mesh.quad(
        [arrow(-0.5, -0.6), tip, tip, arrow(-0.5, 0.6)],
        UP,
        [255, 255, 255, 255],
    );
}

/// Each point as a small square facing the camera, a constant number of
/// pixels across.
fn add_scan_points(
    mesh: &mut Mesh,
    scene: &Scene3d,
    view: &View,
    style: &Style,
    origin: (f64, f64),
) {
    for p in &scene.scan_points {
        if !p.iter().all(|v| v.is_finite()) {
            continue;
        }
        let centre = Vec3::from(local(origin, p[0], p[1], p[2]));
        let depth = (centre - view.eye).dot(view.forward);
        if depth <= 0.0 {
            continue;
        }
        let h = depth * view.px_at_unit_depth * POINT_RADIUS_PX;
        let (r, u) = (view.right * h, view.up * h);
        mesh.quad(
            [
                centre - r - u,
                centre + r - u,
                centre + r + u,
                centre - r + u,
            ]
            .map(|v| v.to_array()),
            UNLIT,
            style.palette.scan_point,
        );
    }
}

/// One colour per kind, in order of first appearance.
fn kind_colours(obstacles: &[ObstacleMesh], style: &Style) -> Vec<(String, Rgba8)> {
    let mut kinds: Vec<(String, Rgba8)> = Vec::new();
    for o in obstacles {
        if !kinds.iter().any(|(k, _)| *k == o.kind) {
            let colour = style.palette.kinds[kinds.len() % style.palette.kinds.len()];
            kinds.push((o.kind.clone(), colour));
        }
    }
    kinds
}

fn colour_of(kinds: &[(String, Rgba8)], kind: &str) -> Rgba8 {
    kinds
        .iter()
        .find(|(k, _)| k == kind)
        .map_or([255; 4], |(_, c)| *c)
}

/// The mesh's valid triangles, relative to the origin.
fn triangles(mesh: &ObstacleMesh, origin: (f64, f64)) -> impl Iterator<Item = [Vec3; 3]> + '_ {
    let shift = Vec3::new(origin.0 as f32, origin.1 as f32, 0.0);
    mesh.indices.iter().filter_map(move |tri| {
        let corner = |i: u32| {
            mesh.positions
                .get(i as usize)
                .map(|p| Vec3::from(*p) - shift)
        };
        let t = [corner(tri[0])?, corner(tri[1])?, corner(tri[2])?];
        t.iter().all(|v| v.is_finite()).then_some(t)
    })
}

fn add_translucent(
    world: &mut WorldLayer,
    scene: &Scene3d,
    view: &View,
    kinds: &[(String, Rgba8)],
    style: &Style,
    origin: (f64, f64),
) {
    // Far obstacles first, so nearer ones blend over them.
    let mut order: Vec<(f32, &ObstacleMesh)> = scene
        .obstacles
        .iter()
        .map(|o| {
            let (sum, n) = triangles(o, origin).fold((Vec3::ZERO, 0u32), |(s, n), t| {
                (s + t[0] + t[1] + t[2], n + 3)
            });
            let centre = if n > 0 { sum / n as f32 } else { view.eye };
            ((centre - view.eye).length(), o)
        })
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, obstacle) in order {
        let colour = fade(colour_of(kinds, &obstacle.kind), style.obstacle_opacity);
        let start = world.translucent.len() as u32;
        for [a, b, c] in triangles(obstacle, origin) {
            let n = (b - a).cross(c - a);
            if n.length_squared() <= 0.0 {
                continue;
            }
            let normal = normal_i8(n);
            world.translucent.extend([a, b, c].map(|p| Vertex3 {
                pos: p.to_array(),
                normal,
                colour,
            }));
        }
        let end = world.translucent.len() as u32;
        if end > start {
            world.translucent_parts.push(start..end);
        }
    }
}

/// Feature edges: edges on one face only, or between faces at an angle.
fn add_outlines(
    world: &mut WorldLayer,
    scene: &Scene3d,
    kinds: &[(String, Rgba8)],
    origin: (f64, f64),
) {
    for obstacle in &scene.obstacles {
        let colour = colour_of(kinds, &obstacle.kind);
        for [a, b] in feature_edges(triangles(obstacle, origin)) {
            world.lines.extend([a, b].map(|p| Vertex3 {
                pos: p.to_array(),
                normal: UNLIT,
                colour,
            }));
        }
    }
}

/// An edge by its two corners' positions on a 0.1 mm lattice, lower first.
type EdgeKey = ([i32; 3], [i32; 3]);
/// An edge's corners and the normals of the faces that share it.
type SharedEdge = (Vec3, Vec3, Vec<Vec3>);

pub(crate) fn feature_edges(tris: impl Iterator<Item = [Vec3; 3]>) -> Vec<[Vec3; 2]> {
    // Vertices are matched by position (to 0.1 mm), since meshes often
    // repeat corners per face.
    let key = |v: Vec3| (v * 1e4).round().as_ivec3().to_array();
    let mut edges: HashMap<EdgeKey, SharedEdge> = HashMap::new();
    for t in tris {
        let n = (t[1] - t[0]).cross(t[2] - t[0]);
        if n.length_squared() <= 0.0 {
            continue;
        }
        let n = n.normalize();
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let (ka, kb) = (key(a), key(b));
            let id = if ka <= kb { (ka, kb) } else { (kb, ka) };
            edges
                .entry(id)
                .or_insert_with(|| (a, b, Vec::new()))
                .2
                .push(n);
        }
    }
    let mut out: Vec<[Vec3; 2]> = edges
        .into_values()
        .filter(|(_, _, normals)| {
            normals.len() == 1 || normals.iter().any(|n| n.dot(normals[0]) < FEATURE_EDGE_COS)
        })
        .map(|(a, b, _)| [a, b])
        .collect();
    // Deterministic draw order whatever the hash map did.
    out.sort_by(|p, q| {
        let k = |e: &[Vec3; 2]| [e[0].x, e[0].y, e[0].z, e[1].x, e[1].y, e[1].z];
        k(p).iter()
            .zip(k(q).iter())
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    out
}

fn legend_entries(scene: &Scene3d, style: &Style, kinds: &[(String, Rgba8)]) -> Vec<Entry> {
    let p = &style.palette;
    let mut entries = vec![
        Entry::new(Swatch::Fill(p.unknown), "unknown"),
        Entry::new(Swatch::Fill(p.floor), "floor"),
        Entry::new(Swatch::Fill(p.obstacle), "obstacle"),
        Entry::new(Swatch::Fill(p.overhang), "overhang"),
        Entry::new(Swatch::Fill(p.drop_off), "drop-off"),
    ];
    if let crate::style::Colouring::ByHeight = style.colouring {
        entries[2] = Entry::new(Swatch::Ramp(p.height_ramp), "obstacle (by height)");
    }
    if !scene.scan_points.is_empty() {
        entries.push(Entry::new(Swatch::Dot(p.scan_point), "scan points"));
    }
    entries.push(Entry::new(Swatch::Fill(p.robot), "robot"));
    if style.obstacles_3d != ObstacleDraw::Hidden {
        let shown = 4;
        for (kind, colour) in kinds.iter().take(shown) {
            let label = if kind.is_empty() {
                "obstacle (truth)".to_owned()
            } else {
                format!("{kind} (truth)")
            };
            let swatch = match style.obstacles_3d {
                ObstacleDraw::Outline => Swatch::Line(*colour),
                _ => Swatch::Fill(*colour),
            };
            entries.push(Entry::new(swatch, label));
        }
        if kinds.len() > shown {
            entries.push(Entry::new(
                Swatch::Fill(p.panel),
                format!("+{} more kinds", kinds.len() - shown),
            ));
        }
    }
    entries
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frustum_holds_what_is_ahead_and_not_what_is_behind() {
        let scene = Scene3d::default();
        let camera = Camera {
            eye: [0.0, 0.0, 1.0],
            target: [5.0, 0.0, 1.0],
            fov_y_rad: 1.0,
        };
        let view = resolve_camera(&camera, (0.0, 0.0), (400, 300), &scene);
        assert!(view.may_see(Vec3::new(3.0, 0.0, 1.0), 0.01));
        assert!(!view.may_see(Vec3::new(-3.0, 0.0, 1.0), 0.5), "behind");
        // 60° to the side of a view 76° wide.
        assert!(
            !view.may_see(Vec3::new(1.0, 1.8, 1.0), 0.1),
            "left of the view"
        );
        // A big sphere behind still reaches into view.
        assert!(view.may_see(Vec3::new(-1.0, 0.0, 1.0), 1.5));
    }

    #[test]
    fn a_box_has_twelve_feature_edges() {
        let mesh = ObstacleMesh::cuboid("b", "box", [0.0, 0.0, 0.0], [1.0, 2.0, 0.5]);
        let edges = feature_edges(triangles(&mesh, (0.0, 0.0)));
        // The face diagonals lie between coplanar triangles and are dropped.
        assert_eq!(edges.len(), 12);
        for [a, b] in edges {
            let d = (b - a).abs();
            let axes = [d.x, d.y, d.z].iter().filter(|&&c| c > 1e-6).count();
            assert_eq!(axes, 1, "edge {a} to {b} is not along an axis");
        }
    }

    #[test]
    fn an_open_quad_outlines_its_border() {
        let mesh = ObstacleMesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            indices: vec![[0, 1, 2], [0, 2, 3], [0, 9, 1]],
            ..Default::default()
        };
        // The out-of-range triangle is skipped; the diagonal is interior.
        assert_eq!(feature_edges(triangles(&mesh, (0.0, 0.0))).len(), 4);
    }

    #[test]
    fn sides_are_open_where_the_neighbour_leaves_them_open() {
        let solid = |top| Column::Solid { top };
        let slab = |top| Column::Slab {
            bottom: top - 0.05,
            top,
        };
        // A box beside the floor shows its whole side, beside a taller box none.
        assert_eq!(open_side(solid(0.5), Some(solid(0.0))), Some((0.0, 0.5)));
        assert_eq!(open_side(solid(0.5), Some(solid(0.8))), None);
        // Next to a table top, a box is open from the floor up (there is
        // room under the table).
        assert_eq!(open_side(solid(0.5), Some(slab(0.75))), Some((0.0, 0.5)));
        // A table top beside the floor shows its slab edge only.
        assert_eq!(open_side(slab(0.75), Some(solid(0.0))), Some((0.7, 0.75)));
        assert_eq!(open_side(slab(0.75), Some(slab(0.75))), None);
        // A drop-off at the grid's edge has no wall up to the floor.
        assert_eq!(open_side(solid(-0.3), None), None);
        // The floor beside a drop-off shows the step down.
        assert_eq!(open_side(solid(0.0), Some(solid(-0.3))), Some((-0.3, 0.0)));
    }

    #[test]
    fn a_lone_raised_cell_gets_four_sides_and_a_top() {
        use crate::scene::Cell;
        let mut grid = Grid::unseen(0.0, 0.0, 0.1, 3, 3);
        for c in grid.cells.iter_mut() {
            *c = Cell::sensed(CellClass::Floor, 0.0);
        }
        *grid.get_mut(1, 1).unwrap() = Cell::sensed(CellClass::Obstacle, 0.5);
        let mesh = grid_mesh(&grid, &Style::default(), (0.0, 0.0), |_, _| true);
        // Nine tops, and the obstacle's four sides; the floor at the grid's
        // edge has no sides (outside counts as floor).
        assert_eq!(mesh.indices.len(), (9 + 4) * 6);
        let highest = mesh
            .vertices
            .iter()
            .map(|v| v.pos[2])
            .fold(f32::MIN, f32::max);
        assert_eq!(highest, 0.5);
    }

    #[test]
    fn unseen_runs_meet_their_neighbours_corner_to_corner() {
        use crate::scene::Cell;
        // Row 1 is unseen except its last cell; row 0 has a seen cell at
        // column 2; row 2 is all unseen.
        let mut grid = Grid::unseen(0.0, 0.0, 1.0, 6, 3);
        *grid.get_mut(2, 0).unwrap() = Cell::sensed(CellClass::Floor, 0.0);
        *grid.get_mut(5, 1).unwrap() = Cell::sensed(CellClass::Floor, 0.0);
        let mut mesh = Mesh::default();
        add_unseen_runs(
            &mut mesh,
            &grid,
            &Style::default(),
            (0.0, 0.0),
            1,
            &|_, _| true,
        );
        // The run covers columns 0..5. Its lower edge needs corners at
        // x = 0, 2, 3 (the seen cell below), 5; its upper edge at 0 and 5
        // only: above it, row 2 is unseen throughout.
        let xs = |y: f32| {
            let mut v: Vec<f32> = mesh
                .vertices
                .iter()
                .filter(|v| v.pos[1] == y)
                .map(|v| v.pos[0])
                .collect();
            v.sort_by(f32::total_cmp);
            v
        };
        assert_eq!(xs(1.0), [0.0, 2.0, 3.0, 5.0]);
        assert_eq!(xs(2.0), [0.0, 5.0]);
        // 4 + 2 corners make a strip of 4 + 2 − 2 = 4 triangles covering
        // 5 m², each counter-clockwise from above.
        assert_eq!(mesh.indices.len(), 12);
        let mut area = 0.0;
        for t in mesh.indices.chunks(3) {
            let p = |i: u32| Vec3::from(mesh.vertices[i as usize].pos);
            let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
            assert!(n.z > 0.0, "clockwise triangle {t:?}");
            area += n.z / 2.0;
        }
        assert!((area - 5.0).abs() < 1e-5, "area {area}");
    }
}
