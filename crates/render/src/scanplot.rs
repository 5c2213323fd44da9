//! The scan plot: one scan in its own plane, the sensor at the origin,
//! 90° straight up, range rings and angle labels.
//!
//! The view always shows the upper half-plane out to the outer range ring,
//! centred in the image; points below the sensor's baseline (angles outside
//! 0°–180°) are drawn only where they still fall inside the image.

use crate::canvas::{Anchor, Canvas};
use crate::error::RenderError;
use crate::overlay::{self, Entry, Ink, Swatch};
use crate::scene::ScanPlot;
use crate::style::Style;
use raster::{FontAtlas, fade, nice_length};

/// Where plane points land in the image.
struct PlotLayout {
    sensor_px: [f64; 2],
    px_per_m: f64,
    outer_m: f64,
}

impl PlotLayout {
    fn px(&self, angle_rad: f64, range_m: f64) -> [f32; 2] {
        let (s, c) = angle_rad.sin_cos();
        [
            (self.sensor_px[0] + c * range_m * self.px_per_m) as f32,
            (self.sensor_px[1] - s * range_m * self.px_per_m) as f32,
        ]
    }
}

pub(crate) fn build(
    plot: &ScanPlot,
    size: (u32, u32),
    style: &Style,
    atlas: &mut FontAtlas,
) -> Result<Canvas, RenderError> {
    plot.validate()?;
    let px = style.text_px_for(size);
    let layout = layout(plot, size, style, px, atlas);
    let p = &style.palette;
    let mut canvas = Canvas::new(atlas);
    let ring_step = ring_step(layout.outer_m);
    draw_grid(&mut canvas, &layout, ring_step, style);
    let miss_radius = (px / 8.0).clamp(1.5, 3.0);
    for angle in plot.misses() {
        canvas.disc(
            layout.px(angle, layout.outer_m),
            miss_radius,
            fade(p.plot_miss, 0.8),
        );
    }
    let point_radius = (px / 6.0).clamp(2.0, 4.0);
    for (angle, range) in plot.echoes() {
        canvas.disc(layout.px(angle, range), point_radius, p.plot_point);
    }
    let sensor = layout.px(0.0, 0.0);
    let half = (px * 0.35).max(4.0);
    canvas.rect(
        sensor[0] - half,
        sensor[1] - half,
        2.0 * half,
        2.0 * half,
        p.robot,
    );
    label_axes(&mut canvas, atlas, &layout, ring_step, style, px);
    let ink = Ink {
        text: p.plot_ink,
        panel: fade(p.plot_background, 0.85),
    };
    let margin = style.margin_px.max(0.0);
    if style.show_legend {
        let echoes = plot.echoes().count();
        let misses = plot.misses().count();
        let mut entries = vec![
            Entry::new(Swatch::Dot(p.plot_point), format!("echo ({echoes})")),
            Entry::new(Swatch::Fill(p.robot), "sensor"),
        ];
        if misses > 0 {
            entries.insert(
                1,
                Entry::new(Swatch::Dot(p.plot_miss), format!("no echo ({misses})")),
            );
        }
        overlay::legend(&mut canvas, atlas, [margin, margin], px, ink, &entries);
    }
    if let Some(title) = &plot.title {
        let title_ink = Ink {
            text: p.plot_ink,
            panel: p.plot_background,
        };
        overlay::title(&mut canvas, atlas, size.0, margin, px, title_ink, title);
    }
    Ok(canvas)
}

/// Fits the half disc of the outer ring between the margins, leaving room
/// for the angle labels beside and above it and the ring labels below.
fn layout(
    plot: &ScanPlot,
    size: (u32, u32),
    style: &Style,
    px: f32,
    atlas: &FontAtlas,
) -> PlotLayout {
    let outer_m = plot.outer_range_m();
    let margin = f64::from(style.margin_px.max(0.0));
    let line = f64::from(px) * 1.6;
    let side_label = f64::from(atlas.measure("180°", px).width) + f64::from(px);
    let title = if plot.title.is_some() { line } else { 0.0 };
    let avail_w = (f64::from(size.0) - 2.0 * margin - 2.0 * side_label).max(1.0);
    let avail_h = (f64::from(size.1) - 2.0 * margin - title - 2.0 * line).max(1.0);
    let px_per_m = (avail_w / (2.0 * outer_m)).min(avail_h / outer_m);
    let used_h = title + line + outer_m * px_per_m + line;
    let top = (f64::from(size.1) - used_h) / 2.0;
    PlotLayout {
        sensor_px: [
            f64::from(size.0) / 2.0,
            top + title + line + outer_m * px_per_m,
        ],
        px_per_m,
        outer_m,
    }
}

/// A nice ring spacing giving two to five rings inside the outer one.
fn ring_step(outer_m: f64) -> f64 {
    // A 1-2-5 step is at least 2/5 of its bound, so floor(outer / step) ≤ 5.
    nice_length(outer_m / 2.0)
}

/// The rings inside the outer one, leaving out one closer to it than half
/// a step (its label would collide with the outer ring's).
fn inner_rings(outer_m: f64, step: f64) -> impl Iterator<Item = f64> {
    (1..)
        .map(move |k| f64::from(k) * step)
        .take_while(move |&r| r < outer_m - step / 2.0)
}

fn arc(layout: &PlotLayout, radius_m: f64) -> Vec<[f32; 2]> {
    let n = 96;
    (0..=n)
        .map(|k| layout.px(std::f64::consts::PI * f64::from(k) / f64::from(n), radius_m))
        .collect()
}

fn draw_grid(canvas: &mut Canvas, layout: &PlotLayout, step: f64, style: &Style) {
    let mut field = arc(layout, layout.outer_m);
    field.push(layout.px(0.0, 0.0));
    canvas.convex(&field, style.palette.plot_field);
    let grid = style.palette.plot_grid;
    for r in inner_rings(layout.outer_m, step) {
        canvas.polyline(&arc(layout, r), false, 1.0, grid);
    }
    canvas.polyline(&arc(layout, layout.outer_m), false, 2.0, grid);
    for deg in [0.0f64, 45.0, 90.0, 135.0, 180.0] {
        canvas.line(
            layout.px(0.0, 0.0),
            layout.px(deg.to_radians(), layout.outer_m),
            1.0,
            grid,
        );
    }
}

fn label_axes(
    canvas: &mut Canvas,
    atlas: &mut FontAtlas,
    layout: &PlotLayout,
    step: f64,
    style: &Style,
    px: f32,
) {
    let ink = style.palette.plot_ink;
    let gap = px * 0.5;
    let [rx, ry] = layout.px(0.0, layout.outer_m);
    canvas.text(atlas, [rx + gap, ry], Anchor(0.0, 0.5), px, ink, "0°");
    let [tx, ty] = layout.px(std::f64::consts::FRAC_PI_2, layout.outer_m);
    canvas.text(atlas, [tx, ty - gap], Anchor(0.5, 1.0), px, ink, "90°");
    let [lx, ly] = layout.px(std::f64::consts::PI, layout.outer_m);
    canvas.text(atlas, [lx - gap, ly], Anchor(1.0, 0.5), px, ink, "180°");
    let small = (px * 0.85).round();
    for r in inner_rings(layout.outer_m, step) {
        let [x, y] = layout.px(0.0, r);
        canvas.text(
            atlas,
            [x, y + gap * 0.5],
            Anchor(0.5, 0.0),
            small,
            ink,
            &overlay::length_label(r),
        );
    }
    let [x, y] = layout.px(0.0, layout.outer_m);
    let outer = overlay::length_label((layout.outer_m * 100.0).round() / 100.0);
    canvas.text(
        atlas,
        [x, y + gap * 0.5],
        Anchor(0.5, 0.0),
        small,
        ink,
        &outer,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_steps_give_two_to_five_rings() {
        for outer in [0.5, 1.0, 3.0, 8.183, 20.0, 81.91] {
            let step = ring_step(outer);
            let rings = (outer / step).floor();
            assert!(
                (2.0..=5.0).contains(&rings),
                "{outer} m: step {step}, {rings} rings"
            );
        }
    }

    #[test]
    fn a_ring_next_to_the_outer_one_is_left_out() {
        let rings: Vec<f64> = inner_rings(8.183, 2.0).collect();
        assert_eq!(rings, [2.0, 4.0, 6.0]);
        let rings: Vec<f64> = inner_rings(9.5, 2.0).collect();
        assert_eq!(rings, [2.0, 4.0, 6.0, 8.0]);
    }

    #[test]
    fn ninety_degrees_is_straight_up_and_zero_is_right() {
        let layout = PlotLayout {
            sensor_px: [100.0, 200.0],
            px_per_m: 10.0,
            outer_m: 8.0,
        };
        let up = layout.px(std::f64::consts::FRAC_PI_2, 5.0);
        assert!((up[0] - 100.0).abs() < 1e-4 && (up[1] - 150.0).abs() < 1e-4);
        assert_eq!(layout.px(0.0, 5.0), [150.0, 200.0]);
    }
}
