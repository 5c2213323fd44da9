//! The top view: the map from above with the robot at the centre.
//!
//! Layout rule (tests rely on it): the robot's position is drawn at the
//! image centre `(W/2, H/2)`, world +x to the right and +y up, at
//! `s = min((W − 2m) / span_x, (H − 2m) / span_y)` pixels per metre, where
//! `m` is [`Style::margin_px`] and `span_x = 2·max(robot_x − min_x,
//! max_x − robot_x)` (likewise y) is the smallest window centred on the
//! robot that holds the whole grid. So a wider image of the same map shows
//! the same content at the same scale, centred, with wider margins.

use crate::canvas::{Anchor, Canvas, Vertex2};
use crate::error::RenderError;
use crate::overlay::{self, Entry, Ink, Swatch};
use crate::scene::{CellClass, Grid, TopScene};
use crate::style::{Colouring, Style};
use raster::{FontAtlas, Rgba8, fade};

/// Where world points land in the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TopLayout {
    pub centre_m: (f64, f64),
    pub centre_px: (f64, f64),
    pub px_per_m: f64,
}

impl TopLayout {
    pub fn new(scene: &TopScene, size: (u32, u32), style: &Style) -> TopLayout {
        let (x0, y0, x1, y1) = scene.grid.bounds();
        let (rx, ry) = (scene.robot.pose.x_m, scene.robot.pose.y_m);
        let span_x = 2.0 * (rx - x0).max(x1 - rx);
        let span_y = 2.0 * (ry - y0).max(y1 - ry);
        let margin = f64::from(style.margin_px.max(0.0));
        let avail_w = (f64::from(size.0) - 2.0 * margin).max(1.0);
        let avail_h = (f64::from(size.1) - 2.0 * margin).max(1.0);
        TopLayout {
            centre_m: (rx, ry),
            centre_px: (f64::from(size.0) / 2.0, f64::from(size.1) / 2.0),
            px_per_m: (avail_w / span_x).min(avail_h / span_y),
        }
    }

    /// The pixel position of world point `(x, y)`.
    pub fn px(&self, x_m: f64, y_m: f64) -> [f32; 2] {
        [
            (self.centre_px.0 + (x_m - self.centre_m.0) * self.px_per_m) as f32,
            (self.centre_px.1 - (y_m - self.centre_m.1) * self.px_per_m) as f32,
        ]
    }
}

/// The pieces of a top-view frame.
pub(crate) struct TopFrame {
    /// One RGBA texel per cell, rows in grid order.
    pub cells_rgba: Vec<u8>,
    pub quad: [Vertex2; 6],
    pub overlay: Canvas,
}

pub(crate) fn build(
    scene: &TopScene,
    size: (u32, u32),
    style: &Style,
    atlas: &mut FontAtlas,
) -> Result<TopFrame, RenderError> {
    scene.grid.validate()?;
    scene.robot.validate()?;
    let layout = TopLayout::new(scene, size, style);
    let px = style.text_px_for(size);
    let mut canvas = Canvas::new(atlas);
    draw_outlines(&mut canvas, scene, &layout, style);
    draw_paths(&mut canvas, scene, &layout, style);
    draw_scan_points(&mut canvas, scene, &layout, style, px);
    draw_robot(&mut canvas, scene, &layout, style, px);
    draw_marks(&mut canvas, scene, &layout, style, px);
    if style.label_outlines {
        label_outlines(&mut canvas, atlas, scene, &layout, style, px);
    }
    let ink = Ink {
        text: style.palette.text,
        panel: style.palette.panel,
    };
    let margin = style.margin_px.max(0.0);
    if style.show_scale_bar {
        let max_bar = (size.0 as f32 * 0.25).max(px * 3.0);
        overlay::scale_bar(
            &mut canvas,
            atlas,
            [margin, size.1 as f32 - margin],
            layout.px_per_m,
            max_bar,
            px,
            ink,
        );
    }
    if style.show_legend {
        overlay::legend(
            &mut canvas,
            atlas,
            [margin, margin],
            px,
            ink,
            &legend_entries(scene, style),
        );
    }
    if let Some(title) = &scene.title {
        overlay::title(&mut canvas, atlas, size.0, margin, px, ink, title);
    }
    Ok(TopFrame {
        cells_rgba: cell_texels(&scene.grid, style),
        quad: grid_quad(&scene.grid, &layout),
        overlay: canvas,
    })
}

fn cell_texels(grid: &Grid, style: &Style) -> Vec<u8> {
    grid.cells
        .iter()
        .flat_map(|c| style.cell_colour(c))
        .collect()
}

/// Two triangles covering the grid; texture v = 0 at the grid's minimum y
/// (the bottom of the image), because texture row 0 holds grid row 0.
fn grid_quad(grid: &Grid, layout: &TopLayout) -> [Vertex2; 6] {
    let (x0, y0, x1, y1) = grid.bounds();
    let corner = |x, y, u, v| Vertex2 {
        pos: layout.px(x, y),
        uv: [u, v],
        colour: [255; 4],
    };
    let bl = corner(x0, y0, 0.0, 0.0);
    let br = corner(x1, y0, 1.0, 0.0);
    let tr = corner(x1, y1, 1.0, 1.0);
    let tl = corner(x0, y1, 0.0, 1.0);
    [bl, br, tr, bl, tr, tl]
}

fn finite_px(layout: &TopLayout, [x, y]: [f64; 2]) -> Option<[f32; 2]> {
    (x.is_finite() && y.is_finite()).then(|| layout.px(x, y))
}

fn draw_outlines(canvas: &mut Canvas, scene: &TopScene, layout: &TopLayout, style: &Style) {
    let halo = [
        style.palette.panel[0],
        style.palette.panel[1],
        style.palette.panel[2],
        255,
    ];
    for outline in &scene.outlines {
        let points: Vec<[f32; 2]> = outline
            .points_xy
            .iter()
            .filter_map(|&p| finite_px(layout, p))
            .collect();
        canvas.polyline(&points, true, 4.0, halo);
        canvas.polyline(&points, true, 2.0, style.palette.truth_outline);
    }
}

/// The most dashes one leg of the planned path is drawn in (a 2.5 km leg).
const MOST_DASHES: usize = 5000;

/// The planned path dashed (0.25 m on, 0.25 m off), the driven one solid
/// over it.
fn draw_paths(canvas: &mut Canvas, scene: &TopScene, layout: &TopLayout, style: &Style) {
    let dash_m = 0.25;
    for leg in scene.planned_path_xy.windows(2) {
        let (a, b) = (leg[0], leg[1]);
        let length = (b[0] - a[0]).hypot(b[1] - a[1]);
        if !length.is_finite() {
            continue;
        }
        let dashes = (length / (2.0 * dash_m)).ceil() as usize;
        if dashes > MOST_DASHES {
            // Farther than any map shows: a plain line.
            canvas.line(
                layout.px(a[0], a[1]),
                layout.px(b[0], b[1]),
                2.0,
                style.palette.planned_path,
            );
            continue;
        }
        for k in 0..dashes {
            let (f0, f1) = (
                (2 * k) as f64 * dash_m / length,
                (((2 * k + 1) as f64 * dash_m) / length).min(1.0),
            );
            let at = |f: f64| layout.px(a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f);
            canvas.line(at(f0), at(f1), 2.0, style.palette.planned_path);
        }
    }
    let driven: Vec<[f32; 2]> = scene
        .driven_path_xy
        .iter()
        .filter_map(|&p| finite_px(layout, p))
        .collect();
    canvas.polyline(&driven, false, 2.0, style.palette.driven_path);
}

/// A ring where the robot stood, a cross where it collided.
fn draw_marks(canvas: &mut Canvas, scene: &TopScene, layout: &TopLayout, style: &Style, px: f32) {
    let size = (px * 0.6).max(6.0);
    for &p in &scene.stops_xy {
        if let Some(c) = finite_px(layout, p) {
            let ring: Vec<[f32; 2]> = (0..24)
                .map(|k| {
                    let a = k as f32 / 24.0 * std::f32::consts::TAU;
                    [c[0] + size * a.cos(), c[1] + size * a.sin()]
                })
                .collect();
            canvas.polyline(&ring, true, 3.0, style.palette.stop_mark);
        }
    }
    for &p in &scene.collisions_xy {
        if let Some([x, y]) = finite_px(layout, p) {
            let colour = style.palette.collision_mark;
            canvas.line([x - size, y - size], [x + size, y + size], 3.0, colour);
            canvas.line([x - size, y + size], [x + size, y - size], 3.0, colour);
        }
    }
}

fn draw_scan_points(
    canvas: &mut Canvas,
    scene: &TopScene,
    layout: &TopLayout,
    style: &Style,
    px: f32,
) {
    let radius = (px / 7.0).clamp(1.5, 3.5);
    for &p in &scene.scan_points_xy {
        if let Some(c) = finite_px(layout, p) {
            canvas.disc(c, radius, style.palette.scan_point);
        }
    }
}

fn draw_robot(canvas: &mut Canvas, scene: &TopScene, layout: &TopLayout, style: &Style, px: f32) {
    let robot = &scene.robot;
    let corners: Vec<[f32; 2]> = robot
        .footprint
        .corners(&robot.pose)
        .iter()
        .map(|&(x, y)| layout.px(x, y))
        .collect();
    canvas.convex(&corners, fade(style.palette.footprint, 0.25));
    canvas.polyline(&corners, true, 2.0, style.palette.footprint);
    let centre = layout.px(robot.pose.x_m, robot.pose.y_m);
    let length = (px * 1.8).max(20.0);
    robot_icon(
        canvas,
        centre,
        robot.pose.yaw_rad,
        length * 1.3,
        [255, 255, 255, 255],
    );
    robot_icon(
        canvas,
        centre,
        robot.pose.yaw_rad,
        length,
        style.palette.robot,
    );
}

/// A dart (an arrowhead with a notched back) pointing along `yaw` (world,
/// counter-clockwise from +x), `length` pixels long (wing to tip), whose
/// centroid is `centre`: tip at 0.6 L, wings at −0.4 L, notch at −0.2 L, so
/// (0.6 − 0.4 − 0.2) / 3 = 0.
pub(crate) fn robot_icon(
    canvas: &mut Canvas,
    centre: [f32; 2],
    yaw_rad: f64,
    length: f32,
    colour: Rgba8,
) {
    let (s, c) = yaw_rad.sin_cos();
    // Image y runs down, so the world heading (c, s) is (c, −s) on screen.
    let d = [c as f32, -s as f32];
    let n = [-d[1], d[0]];
    let at = |forward: f32, side: f32| {
        [
            centre[0] + (d[0] * forward + n[0] * side) * length,
            centre[1] + (d[1] * forward + n[1] * side) * length,
        ]
    };
    let (tip, notch) = (at(0.6, 0.0), at(-0.2, 0.0));
    canvas.triangle(tip, at(-0.4, 0.45), notch, colour);
    canvas.triangle(tip, notch, at(-0.4, -0.45), colour);
}

fn label_outlines(
    canvas: &mut Canvas,
    atlas: &mut FontAtlas,
    scene: &TopScene,
    layout: &TopLayout,
    style: &Style,
    px: f32,
) {
    for outline in scene.outlines.iter().filter(|o| !o.label.is_empty()) {
        let points: Vec<[f64; 2]> = outline
            .points_xy
            .iter()
            .copied()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
            .collect();
        if points.is_empty() {
            continue;
        }
        // Just above the outline, centred on it, so the label hides none
        // of the cells inside.
        let min_x = points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
        let max_x = points
            .iter()
            .map(|p| p[0])
            .fold(f64::NEG_INFINITY, f64::max);
        let top = points
            .iter()
            .map(|p| p[1])
            .fold(f64::NEG_INFINITY, f64::max);
        let [x, y] = layout.px((min_x + max_x) / 2.0, top);
        canvas.label(
            atlas,
            [x, y - 3.0],
            Anchor(0.5, 1.0),
            (px * 0.8).round(),
            (style.palette.truth_outline, style.palette.panel),
            2.0,
            &outline.label,
        );
    }
}

/// The legend's rows for the object types the grid's cells hold, in type order.
fn type_entries(scene: &TopScene, style: &Style) -> Vec<Entry> {
    let mut present: Vec<u8> = scene
        .grid
        .cells
        .iter()
        .filter(|c| c.known)
        .filter_map(|c| c.object_type)
        .collect();
    present.sort_unstable();
    present.dedup();
    let colours = &style.palette.types;
    present
        .into_iter()
        .map(|t| {
            let name = scene
                .type_names
                .get(usize::from(t))
                .cloned()
                .unwrap_or_else(|| format!("type {t}"));
            Entry::new(Swatch::Fill(colours[usize::from(t) % colours.len()]), name)
        })
        .collect()
}

fn legend_entries(scene: &TopScene, style: &Style) -> Vec<Entry> {
    let p = &style.palette;
    let has = |class: CellClass| scene.grid.cells.iter().any(|c| c.known && c.class == class);
    let mut entries = vec![
        Entry::new(Swatch::Fill(p.unknown), "unknown"),
        Entry::new(Swatch::Fill(p.floor), "floor"),
    ];
    if has(CellClass::Unknown) {
        entries.push(Entry::new(Swatch::Fill(p.unclassified), "unclassified"));
    }
    if style.colouring == Colouring::ByType {
        entries.extend(type_entries(scene, style));
    }
    entries.push(match style.colouring {
        Colouring::ByClass | Colouring::ByType => Entry::new(Swatch::Fill(p.obstacle), "obstacle"),
        Colouring::ByHeight => Entry::new(
            Swatch::Ramp(p.height_ramp),
            format!(
                "obstacle {:.1}–{:.1} m high",
                style.height_range_m[0], style.height_range_m[1]
            ),
        ),
    });
    entries.push(Entry::new(Swatch::Fill(p.overhang), "overhang"));
    entries.push(Entry::new(Swatch::Fill(p.drop_off), "drop-off"));
    if style.mark_lethal && scene.grid.cells.iter().any(|c| c.known && c.lethal) {
        entries.push(Entry::new(Swatch::Fill(p.lethal), "lethal"));
    }
    if !scene.scan_points_xy.is_empty() {
        entries.push(Entry::new(Swatch::Dot(p.scan_point), "scan points"));
    }
    if !scene.outlines.is_empty() {
        entries.push(Entry::new(Swatch::Line(p.truth_outline), "true obstacles"));
    }
    if !scene.planned_path_xy.is_empty() {
        entries.push(Entry::new(Swatch::Line(p.planned_path), "planned path"));
    }
    if !scene.driven_path_xy.is_empty() {
        entries.push(Entry::new(Swatch::Line(p.driven_path), "driven path"));
    }
    if !scene.stops_xy.is_empty() {
        entries.push(Entry::new(Swatch::Dot(p.stop_mark), "stopped"));
    }
    if !scene.collisions_xy.is_empty() {
        entries.push(Entry::new(Swatch::Dot(p.collision_mark), "collision"));
    }
    entries.push(Entry::new(Swatch::Arrow(p.robot), "robot"));
    entries
}
