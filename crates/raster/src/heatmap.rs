//! Heatmaps: one metric over a grid of two parameters (a mount sweep's tilt
//! × height), with labelled axes, a value in every cell and a colour bar.
//!
//! Unlike the renderer's map views this figure is rasterised on the CPU:
//! everything in it is an axis-aligned rectangle or a line of text, so it
//! needs no GPU and no Vulkan driver (a sweep may run on cluster nodes that
//! have neither), and the same input gives the same pixels on every
//! machine. Text comes from the same DejaVu Sans atlas as the map views.
//!
//! Layout, top to bottom: the title; a line with the y axis label (above
//! the row labels) and the colour bar's label (above the bar); the cells,
//! row 0 at the bottom, column 0 on the left, one pixel of background
//! between cells; the column labels; the x axis label. The row labels sit
//! left of the cells, the colour bar right of them, with a legend of the
//! "missing" swatch (when a cell has no value), the hatching (when a cell
//! is hatched) and the marks under it.

use crate::{Rgba, RgbaImage};

use crate::colour::{Rgba8, mix};
use crate::error::RasterError;
use crate::scale::nice_length;
use crate::text::{ATLAS_SIZE, FontAtlas, text_px_for};

/// The colour ramp from the low to the high end of the value range: nine
/// stops of matplotlib's *viridis* (dark purple, blue, green, yellow), which
/// stays ordered in lightness and for colour-blind readers.
pub const HEATMAP_RAMP: [Rgba8; 9] = [
    [68, 1, 84, 255],
    [71, 45, 123, 255],
    [59, 82, 139, 255],
    [44, 114, 142, 255],
    [33, 145, 140, 255],
    [40, 174, 128, 255],
    [94, 201, 98, 255],
    [173, 220, 48, 255],
    [253, 231, 37, 255],
];

/// The colour of a cell without a value (not a colour of the ramp).
pub const HEATMAP_MISSING: Rgba8 = [205, 205, 205, 255];

/// The colour of the stripes over a hatched cell.
pub const HEATMAP_HATCH: Rgba8 = [255, 255, 255, 255];

/// Pixels from one hatching stripe to the next (along x), and a stripe's width.
const HATCH_PERIOD: i64 = 8;
const HATCH_WIDTH: i64 = 2;

/// A labelled value on the colour bar, drawn as a line across it (a
/// threshold such as the stopping distance).
#[derive(Clone, Debug, PartialEq)]
pub struct HeatmapMark {
    /// Where on the bar.
    pub value: f64,
    /// What it is, drawn beside the line.
    pub label: String,
}

/// How a heatmap looks: its text size, its margin and its two colours.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatmapStyle {
    /// Text height in pixels; `None` picks one from the image size (see
    /// [`text_px_for`]).
    pub text_px: Option<f32>,
    /// Free space kept between the figure and the image border, pixels.
    pub margin_px: f32,
    /// The image's background, also the lines between cells.
    pub background: Rgba8,
    /// Text, ticks and frames.
    pub ink: Rgba8,
}

impl Default for HeatmapStyle {
    /// White, dark grey ink, a 16-pixel margin, text sized to the image.
    fn default() -> HeatmapStyle {
        HeatmapStyle {
            text_px: None,
            margin_px: 16.0,
            background: [255, 255, 255, 255],
            ink: [30, 32, 36, 255],
        }
    }
}

/// One heatmap: `columns × rows` cells, each with an optional value.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Heatmap {
    /// The title at the top.
    pub title: String,
    /// The x axis label (under the column labels).
    pub x_label: String,
    /// The y axis label (above the row labels).
    pub y_label: String,
    /// One label per column, left to right.
    pub x_ticks: Vec<String>,
    /// One label per row, bottom to top.
    pub y_ticks: Vec<String>,
    /// Row-major values, row 0 (the bottom row) first; `None` is drawn in
    /// [`HEATMAP_MISSING`].
    pub values: Vec<Option<f64>>,
    /// The text written in each cell (same order as `values`), or empty
    /// for none. Text that does not fit its cell is left out.
    pub cell_text: Vec<String>,
    /// The values at the ends of the ramp; values outside are clamped.
    pub value_range: [f64; 2],
    /// The colour bar's label.
    pub bar_label: String,
    /// Values marked on the colour bar.
    pub marks: Vec<HeatmapMark>,
    /// What a cell without a value means (shown beside the swatch under
    /// the colour bar when there is such a cell).
    pub missing_label: String,
    /// Cells to hatch (same order as `values`), or empty for none: thin
    /// diagonal stripes of [`HEATMAP_HATCH`] over the fill, to flag a
    /// value that comes with a caveat. Text in a hatched cell sits on a
    /// plate of the plain fill.
    pub hatched: Vec<bool>,
    /// What hatching means (shown under the colour bar when a cell is hatched).
    pub hatch_label: String,
}

impl Heatmap {
    /// Number of columns (x values).
    pub fn columns(&self) -> usize {
        self.x_ticks.len()
    }

    /// Number of rows (y values).
    pub fn rows(&self) -> usize {
        self.y_ticks.len()
    }

    /// The value of cell `(col, row)`, if it has one.
    pub fn value(&self, col: usize, row: usize) -> Option<f64> {
        if col >= self.columns() {
            return None;
        }
        self.values
            .get(row * self.columns() + col)
            .copied()
            .flatten()
    }

    /// Checks the heatmap is drawable: at least one column and row, one
    /// value per cell, cell text and hatching for every cell or none, finite values and
    /// range with `low ≤ high`, finite marks.
    pub fn validate(&self) -> Result<(), RasterError> {
        let bad = |why: String| Err(RasterError::InvalidHeatmap(why));
        let (cols, rows) = (self.columns(), self.rows());
        if cols == 0 || rows == 0 {
            return bad(format!("{cols} × {rows} cells is empty"));
        }
        if self.values.len() != cols * rows {
            return bad(format!(
                "{} values given for {cols} × {rows} = {} cells",
                self.values.len(),
                cols * rows
            ));
        }
        if !self.cell_text.is_empty() && self.cell_text.len() != self.values.len() {
            return bad(format!(
                "{} cell texts given for {} cells",
                self.cell_text.len(),
                self.values.len()
            ));
        }
        if !self.hatched.is_empty() && self.hatched.len() != self.values.len() {
            return bad(format!(
                "{} hatching flags given for {} cells",
                self.hatched.len(),
                self.values.len()
            ));
        }
        if let Some(i) = self
            .values
            .iter()
            .position(|v| v.is_some_and(|v| !v.is_finite()))
        {
            return bad(format!("value {i} is not finite"));
        }
        let [lo, hi] = self.value_range;
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return bad(format!(
                "value range [{lo}, {hi}] is not an ordered pair of finite numbers"
            ));
        }
        if let Some(m) = self.marks.iter().find(|m| !m.value.is_finite()) {
            return bad(format!("mark `{}` is at {}", m.label, m.value));
        }
        Ok(())
    }

    /// Whether cell `(col, row)` is hatched.
    pub fn is_hatched(&self, col: usize, row: usize) -> bool {
        col < self.columns()
            && self
                .hatched
                .get(row * self.columns() + col)
                .copied()
                .unwrap_or(false)
    }

    /// Where a value falls on the ramp, 0 (low end) to 1 (high end); the
    /// middle when the range is a single value.
    pub fn ramp_position(&self, value: f64) -> f64 {
        let [lo, hi] = self.value_range;
        if hi > lo {
            ((value - lo) / (hi - lo)).clamp(0.0, 1.0)
        } else {
            0.5
        }
    }

    /// The colour a cell with this value is filled with.
    pub fn colour_of(&self, value: Option<f64>) -> Rgba8 {
        value.map_or(HEATMAP_MISSING, |v| ramp_colour(self.ramp_position(v)))
    }
}

/// The ramp's colour at `t` (0–1), linear between its stops.
pub fn ramp_colour(t: f64) -> Rgba8 {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let segments = (HEATMAP_RAMP.len() - 1) as f64;
    let at = t * segments;
    let i = (at.floor() as usize).min(HEATMAP_RAMP.len() - 2);
    mix(HEATMAP_RAMP[i], HEATMAP_RAMP[i + 1], (at - i as f64) as f32)
}

/// A pixel rectangle: left, top, right, bottom (right and bottom exclusive).
pub type PixelBox = [i64; 4];

/// Where everything goes in the image.
#[derive(Clone, Debug, PartialEq)]
struct Layout {
    px: f32,
    /// Column edges, left to right (`columns + 1`).
    col_edges: Vec<i64>,
    /// Row edges, top to bottom (`rows + 1`): row `rows − 1` is on top.
    row_edges: Vec<i64>,
    bar: PixelBox,
    title_top: f32,
    labels_top: f32,
    row_labels_right: f32,
    x_ticks_top: f32,
    x_label_top: f32,
    bar_labels_left: f32,
    line: f32,
}

impl Layout {
    fn cell(&self, col: usize, row: usize) -> PixelBox {
        let rows = self.row_edges.len() - 1;
        let r = rows - 1 - row;
        [
            self.col_edges[col],
            self.row_edges[r],
            self.col_edges[col + 1],
            self.row_edges[r + 1],
        ]
    }

    fn plot(&self) -> PixelBox {
        [
            self.col_edges[0],
            self.row_edges[0],
            *self.col_edges.last().unwrap_or(&0),
            *self.row_edges.last().unwrap_or(&0),
        ]
    }
}

fn layout(
    map: &Heatmap,
    size: (u32, u32),
    style: &HeatmapStyle,
    atlas: &FontAtlas,
) -> Result<Layout, RasterError> {
    let px = text_px_for(style.text_px, size);
    let margin = style.margin_px.max(0.0);
    let line = (px * 1.6).round();
    let gap = (px * 0.6).round();
    let widest = |labels: &mut dyn Iterator<Item = &str>| {
        labels
            .map(|l| atlas.measure(l, px).width.ceil())
            .fold(0.0f32, f32::max)
    };
    let row_labels_w = widest(&mut map.y_ticks.iter().map(String::as_str));
    let bar_ticks = bar_ticks(map);
    let bar_text_w = widest(&mut bar_ticks.iter().map(|(_, l)| l.as_str()))
        .max(widest(&mut map.marks.iter().map(|m| m.label.as_str())));
    let bar_w = (px * 1.4).round();
    let legend = legend_entries(map);
    let legend_w = widest(&mut legend.iter().map(|(_, l)| *l)) + bar_w + gap;
    let right_w = (bar_w + gap + bar_text_w)
        .max(atlas.measure(&map.bar_label, px).width.ceil())
        .max(if legend.is_empty() { 0.0 } else { legend_w });
    let title_top = margin;
    let labels_top = title_top
        + if map.title.is_empty() {
            0.0
        } else {
            line + gap
        };
    let plot_top = labels_top + line;
    let plot_left = margin + row_labels_w + gap;
    let plot_right = size.0 as f32 - margin - right_w - 2.0 * gap;
    let x_label_h = if map.x_label.is_empty() { 0.0 } else { line };
    let legend_h = if legend.is_empty() {
        0.0
    } else {
        legend.len() as f32 * line + gap
    };
    let plot_bottom = size.1 as f32 - margin - line - x_label_h;
    let (cols, rows) = (map.columns() as f32, map.rows() as f32);
    let (plot_w, plot_h) = (plot_right - plot_left, plot_bottom - plot_top);
    if plot_w < 3.0 * cols || plot_h < 3.0 * rows || plot_h < legend_h + 2.0 * px {
        return Err(RasterError::InvalidSize {
            width: size.0,
            height: size.1,
            reason: format!(
                "too small for a {} × {} heatmap with its labels at {px} px text",
                map.columns(),
                map.rows()
            ),
        });
    }
    let edges = |start: f32, span: f32, n: usize| -> Vec<i64> {
        (0..=n)
            .map(|i| (start + span * i as f32 / n as f32).round() as i64)
            .collect()
    };
    let bar_left = (plot_right + 2.0 * gap).round() as i64;
    Ok(Layout {
        px,
        col_edges: edges(plot_left, plot_w, map.columns()),
        row_edges: edges(plot_top, plot_h, map.rows()),
        bar: [
            bar_left,
            (plot_top + px * 0.5).round() as i64,
            bar_left + bar_w as i64,
            (plot_bottom - legend_h - px * 0.5).round() as i64,
        ],
        title_top,
        labels_top,
        row_labels_right: plot_left - gap,
        x_ticks_top: plot_bottom + gap * 0.5,
        x_label_top: plot_bottom + line,
        bar_labels_left: (bar_left + bar_w as i64) as f32 + gap * 0.5,
        line,
    })
}

/// Ticks on the colour bar: multiples of a 1-2-5 step, about four of them,
/// labelled with as many decimals as the step needs.
fn bar_ticks(map: &Heatmap) -> Vec<(f64, String)> {
    let [lo, hi] = map.value_range;
    if !(lo.is_finite() && hi.is_finite()) || hi < lo {
        return Vec::new();
    }
    if hi == lo {
        return vec![(lo, format!("{lo}"))];
    }
    let step = nice_length((hi - lo) / 4.0);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let first = (lo / step).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last)
        .take(50)
        .map(|k| {
            let v = k as f64 * step;
            (v, format!("{v:.decimals$}"))
        })
        .collect()
}

/// Draws a heatmap into an image of `size` pixels in `style`.
pub fn heatmap(
    map: &Heatmap,
    size: (u32, u32),
    style: &HeatmapStyle,
) -> Result<RgbaImage, RasterError> {
    map.validate()?;
    if size.0 == 0 || size.1 == 0 || size.0 > 16384 || size.1 > 16384 {
        return Err(RasterError::InvalidSize {
            width: size.0,
            height: size.1,
            reason: "a heatmap is 1 to 16384 pixels on each side".to_string(),
        });
    }
    let mut atlas = FontAtlas::new();
    let layout = layout(map, size, style, &atlas)?;
    let background = style.background;
    let mut raster = Raster {
        image: RgbaImage::from_pixel(size.0, size.1, Rgba(background)),
        atlas: &mut atlas,
    };
    draw_cells(&mut raster, map, &layout, background);
    draw_axes(&mut raster, map, &layout, style);
    draw_bar(&mut raster, map, &layout, style);
    Ok(raster.image)
}

/// The pixel box of cell `(col, row)` in the image [`heatmap`] draws at
/// this size and style, background separator included (the cell's fill
/// leaves its last column and row of pixels to the background).
pub fn heatmap_cell_box(
    map: &Heatmap,
    size: (u32, u32),
    style: &HeatmapStyle,
    col: usize,
    row: usize,
) -> Result<PixelBox, RasterError> {
    map.validate()?;
    if col >= map.columns() || row >= map.rows() {
        return Err(RasterError::InvalidHeatmap(format!(
            "no cell ({col}, {row}) in {} × {}",
            map.columns(),
            map.rows()
        )));
    }
    let atlas = FontAtlas::new();
    Ok(layout(map, size, style, &atlas)?.cell(col, row))
}

fn draw_cells(raster: &mut Raster<'_>, map: &Heatmap, layout: &Layout, background: Rgba8) {
    let [l, t, r, b] = layout.plot();
    raster.fill([l - 1, t - 1, r, b], background);
    for row in 0..map.rows() {
        for col in 0..map.columns() {
            let [x0, y0, x1, y1] = layout.cell(col, row);
            let fill = map.colour_of(map.value(col, row));
            raster.fill([x0, y0, x1 - 1, y1 - 1], fill);
            if map.is_hatched(col, row) {
                raster.hatch([x0, y0, x1 - 1, y1 - 1]);
            }
            let text = map
                .cell_text
                .get(row * map.columns() + col)
                .map_or("", String::as_str);
            if text.is_empty() {
                continue;
            }
            let m = raster.atlas.measure(text, layout.px);
            let (w, h) = (m.width + 8.0, m.ascent + m.descent + 2.0);
            if w <= (x1 - x0) as f32 && h <= (y1 - y0) as f32 {
                let centre = [(x0 + x1 - 1) as f32 / 2.0, (y0 + y1 - 1) as f32 / 2.0];
                if map.is_hatched(col, row) {
                    // A plate of the plain fill keeps the text off the stripes.
                    let plate = [
                        (centre[0] - w / 2.0).floor() as i64,
                        (centre[1] - h / 2.0).floor() as i64,
                        (centre[0] + w / 2.0).ceil() as i64,
                        (centre[1] + h / 2.0).ceil() as i64,
                    ];
                    raster.fill(plate, fill);
                }
                raster.text(centre, (0.5, 0.5), layout.px, ink_on(fill), text);
            }
        }
    }
}

fn draw_axes(raster: &mut Raster<'_>, map: &Heatmap, layout: &Layout, style: &HeatmapStyle) {
    let ink = style.ink;
    let px = layout.px;
    if !map.title.is_empty() {
        let centre = raster.image.width() as f32 / 2.0;
        raster.text(
            [centre, layout.title_top],
            (0.5, 0.0),
            px * 1.15,
            ink,
            &map.title,
        );
    }
    let [plot_left, _, plot_right, _] = layout.plot();
    raster.text(
        [style.margin_px.max(0.0), layout.labels_top],
        (0.0, 0.0),
        px,
        ink,
        &map.y_label,
    );
    for (row, label) in map.y_ticks.iter().enumerate() {
        let [_, y0, _, y1] = layout.cell(0, row);
        raster.text(
            [layout.row_labels_right, (y0 + y1) as f32 / 2.0],
            (1.0, 0.5),
            px,
            ink,
            label,
        );
    }
    for (col, label) in map.x_ticks.iter().enumerate() {
        let [x0, _, x1, _] = layout.cell(col, 0);
        raster.text(
            [(x0 + x1) as f32 / 2.0, layout.x_ticks_top],
            (0.5, 0.0),
            px,
            ink,
            label,
        );
    }
    let centre = (plot_left + plot_right) as f32 / 2.0;
    raster.text(
        [centre, layout.x_label_top],
        (0.5, 0.0),
        px,
        ink,
        &map.x_label,
    );
}

fn draw_bar(raster: &mut Raster<'_>, map: &Heatmap, layout: &Layout, style: &HeatmapStyle) {
    let ink = style.ink;
    let px = layout.px;
    let [l, t, r, b] = layout.bar;
    raster.text(
        [l as f32, layout.labels_top],
        (0.0, 0.0),
        px,
        ink,
        &map.bar_label,
    );
    let height = (b - t).max(1);
    for y in t..b {
        let f = 1.0 - ((y - t) as f64 + 0.5) / height as f64;
        raster.fill([l, y, r, y + 1], ramp_colour(f));
    }
    raster.outline([l - 1, t - 1, r + 1, b + 1], ink);
    let bar_y = |v: f64| {
        let f = map.ramp_position(v);
        (b as f64 - f * height as f64).round() as i64
    };
    for (v, label) in bar_ticks(map) {
        let y = bar_y(v);
        raster.fill([r, y, r + (px * 0.3) as i64, y + 1], ink);
        raster.text(
            [layout.bar_labels_left, y as f32],
            (0.0, 0.5),
            px,
            ink,
            &label,
        );
    }
    for mark in &map.marks {
        let y = bar_y(mark.value);
        let over = (px * 0.3) as i64;
        raster.fill([l - over, y - 1, r + over, y + 1], MARK_COLOUR);
    }
    let side = (px * 0.9) as i64;
    for (i, (swatch, label)) in legend_entries(map).into_iter().enumerate() {
        let top = b + (px * 1.2) as i64 + (i as f32 * layout.line) as i64;
        let mid = top + side / 2;
        match swatch {
            LegendSwatch::Missing => {
                raster.fill([l, top, l + side, top + side], HEATMAP_MISSING);
                raster.outline([l - 1, top - 1, l + side + 1, top + side + 1], ink);
            }
            LegendSwatch::Mark => raster.fill([l - 1, mid - 1, l + side + 1, mid + 1], MARK_COLOUR),
            LegendSwatch::Hatch => {
                raster.fill([l, top, l + side, top + side], ramp_colour(0.5));
                raster.hatch([l, top, l + side, top + side]);
                raster.outline([l - 1, top - 1, l + side + 1, top + side + 1], ink);
            }
        }
        raster.text(
            [(l + side) as f32 + px * 0.5, mid as f32],
            (0.0, 0.5),
            px,
            ink,
            label,
        );
    }
}

/// The colour of marks on the colour bar.
const MARK_COLOUR: Rgba8 = [220, 30, 40, 255];

/// What a row of the legend under the colour bar shows.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum LegendSwatch {
    /// The missing-value fill.
    Missing,
    /// A mark's line.
    Mark,
    /// Hatching over a mid-ramp fill.
    Hatch,
}

/// The legend under the colour bar: the missing-value swatch when a cell
/// has no value, the hatching when a cell is hatched, then every mark.
fn legend_entries(map: &Heatmap) -> Vec<(LegendSwatch, &str)> {
    let missing = map
        .values
        .iter()
        .any(Option::is_none)
        .then_some((LegendSwatch::Missing, map.missing_label.as_str()));
    let hatched = map
        .hatched
        .iter()
        .any(|&h| h)
        .then_some((LegendSwatch::Hatch, map.hatch_label.as_str()));
    let marks = map
        .marks
        .iter()
        .map(|m| (LegendSwatch::Mark, m.label.as_str()));
    missing.into_iter().chain(hatched).chain(marks).collect()
}

/// Black or white text, whichever reads better on `fill`.
fn ink_on(fill: Rgba8) -> Rgba8 {
    let luma = 0.299 * f32::from(fill[0]) + 0.587 * f32::from(fill[1]) + 0.114 * f32::from(fill[2]);
    if luma > 140.0 {
        [20, 20, 24, 255]
    } else {
        [255, 255, 255, 255]
    }
}

/// An image with rectangles and text drawn onto it.
struct Raster<'a> {
    image: RgbaImage,
    atlas: &'a mut FontAtlas,
}

impl Raster<'_> {
    /// Fills `[left, top, right, bottom)` (clipped to the image).
    fn fill(&mut self, [l, t, r, b]: PixelBox, colour: Rgba8) {
        let (w, h) = (
            i64::from(self.image.width()),
            i64::from(self.image.height()),
        );
        for y in t.max(0)..b.min(h) {
            for x in l.max(0)..r.min(w) {
                self.blend(x, y, colour, 255);
            }
        }
    }

    /// Diagonal stripes (rising to the right) over `[left, top, right, bottom)`.
    fn hatch(&mut self, [l, t, r, b]: PixelBox) {
        for y in t.max(0)..b {
            for x in l.max(0)..r {
                if (x + y).rem_euclid(HATCH_PERIOD) < HATCH_WIDTH {
                    self.blend(x, y, HEATMAP_HATCH, 255);
                }
            }
        }
    }

    /// A one-pixel frame just inside `[left, top, right, bottom)`.
    fn outline(&mut self, [l, t, r, b]: PixelBox, colour: Rgba8) {
        self.fill([l, t, r, t + 1], colour);
        self.fill([l, b - 1, r, b], colour);
        self.fill([l, t, l + 1, b], colour);
        self.fill([r - 1, t, r, b], colour);
    }

    fn blend(&mut self, x: i64, y: i64, colour: Rgba8, coverage: u8) {
        let (Ok(x), Ok(y)) = (u32::try_from(x), u32::try_from(y)) else {
            return;
        };
        if x >= self.image.width() || y >= self.image.height() {
            return;
        }
        let alpha = u32::from(colour[3]) * u32::from(coverage) / 255;
        let mut pixel = self.image.get_pixel(x, y);
        for (dst, &src) in pixel.0.iter_mut().zip(&colour).take(3) {
            let (src, old) = (u32::from(src), u32::from(*dst));
            *dst = ((src * alpha + old * (255 - alpha) + 127) / 255) as u8;
        }
        pixel.0[3] = 255;
        self.image.put_pixel(x, y, pixel);
    }

    /// One line of text with the point `anchor` (fractions of its width
    /// and line height) of its box at `at`.
    fn text(&mut self, at: [f32; 2], anchor: (f32, f32), px: f32, colour: Rgba8, text: &str) {
        if text.is_empty() {
            return;
        }
        self.atlas.trim();
        let m = self.atlas.measure(text, px);
        let left = (at[0] - anchor.0 * m.width).round();
        let top = (at[1] - anchor.1 * (m.ascent + m.descent)).round();
        let baseline = (top + m.ascent).round();
        for (pen, slot) in self.atlas.layout(text, px) {
            let x0 = (left + pen).round() as i64 + i64::from(slot.offset[0]);
            let y0 = baseline as i64 + i64::from(slot.offset[1]);
            for gy in 0..slot.size[1] {
                for gx in 0..slot.size[0] {
                    let ax = slot.atlas_xy[0] + gx;
                    let ay = slot.atlas_xy[1] + gy;
                    let i = ((ay * ATLAS_SIZE + ax) * 4 + 3) as usize;
                    let coverage = self.atlas.pixels[i];
                    if coverage > 0 {
                        self.blend(x0 + i64::from(gx), y0 + i64::from(gy), colour, coverage);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_by_three() -> Heatmap {
        Heatmap {
            title: "detected fraction".into(),
            x_label: "tilt (°)".into(),
            y_label: "height (m)".into(),
            x_ticks: vec!["0".into(), "10".into(), "20".into()],
            y_ticks: vec!["0.50".into(), "1.10".into()],
            // Bottom row (0.5 m) then top row (1.1 m).
            values: vec![
                Some(0.0),
                Some(0.5),
                Some(1.0),
                None,
                Some(0.25),
                Some(0.75),
            ],
            cell_text: vec![
                "0/4".into(),
                "2/4".into(),
                "4/4".into(),
                "–".into(),
                "1/4".into(),
                "3/4".into(),
            ],
            value_range: [0.0, 1.0],
            bar_label: "detected".into(),
            marks: vec![HeatmapMark {
                value: 0.5,
                label: "half".into(),
            }],
            missing_label: "no run".into(),
            hatched: Vec::new(),
            hatch_label: String::new(),
        }
    }

    fn pixel(img: &RgbaImage, x: i64, y: i64) -> Rgba8 {
        img.get_pixel(x as u32, y as u32).0
    }

    #[test]
    fn the_ramp_runs_from_its_first_stop_to_its_last_through_the_middle_one() {
        assert_eq!(ramp_colour(0.0), HEATMAP_RAMP[0]);
        assert_eq!(ramp_colour(0.5), HEATMAP_RAMP[4]);
        assert_eq!(ramp_colour(1.0), HEATMAP_RAMP[8]);
        assert_eq!(ramp_colour(7.0), HEATMAP_RAMP[8]);
        assert_eq!(ramp_colour(f64::NAN), HEATMAP_RAMP[0]);
        // Halfway between the first two stops.
        assert_eq!(ramp_colour(1.0 / 16.0), [70, 23, 104, 255]);
    }

    #[test]
    fn each_cell_is_filled_with_its_value_s_colour_bottom_row_first() {
        let map = two_by_three();
        let style = HeatmapStyle::default();
        let size = (640, 400);
        let img = heatmap(&map, size, &style).unwrap();
        assert_eq!(img.dimensions(), size);
        let expected = [
            (0, 0, HEATMAP_RAMP[0]),
            (1, 0, HEATMAP_RAMP[4]),
            (2, 0, HEATMAP_RAMP[8]),
            (0, 1, HEATMAP_MISSING),
            (1, 1, HEATMAP_RAMP[2]),
            (2, 1, HEATMAP_RAMP[6]),
        ];
        for (col, row, colour) in expected {
            let [x0, y0, x1, y1] = heatmap_cell_box(&map, size, &style, col, row).unwrap();
            // A corner of the cell, away from its centred text.
            assert_eq!(pixel(&img, x0 + 2, y0 + 2), colour, "cell ({col}, {row})");
            assert_eq!(pixel(&img, x1 - 3, y1 - 3), colour, "cell ({col}, {row})");
            // The separator to the right is background.
            assert_eq!(pixel(&img, x1 - 1, y0 + 2), style.background);
        }
        // Row 1 is above row 0.
        let bottom = heatmap_cell_box(&map, size, &style, 0, 0).unwrap();
        let top = heatmap_cell_box(&map, size, &style, 0, 1).unwrap();
        assert_eq!(top[3], bottom[1]);
    }

    #[test]
    fn cell_text_is_drawn_in_the_cell_and_labels_outside_it() {
        let map = two_by_three();
        let style = HeatmapStyle::default();
        let size = (640, 400);
        let img = heatmap(&map, size, &style).unwrap();
        let [x0, y0, x1, y1] = heatmap_cell_box(&map, size, &style, 0, 0).unwrap();
        // White text on the dark first stop: some pixels inside the cell are
        // neither the fill nor the background.
        let fill = HEATMAP_RAMP[0];
        let lit = (y0..y1 - 1)
            .flat_map(|y| (x0..x1 - 1).map(move |x| (x, y)))
            .filter(|&(x, y)| pixel(&img, x, y) != fill)
            .count();
        assert!(lit > 20, "{lit} text pixels in the cell");
        // Without text the cell is uniform.
        let plain = Heatmap {
            cell_text: Vec::new(),
            ..map.clone()
        };
        let img = heatmap(&plain, size, &style).unwrap();
        let lit = (y0..y1 - 1)
            .flat_map(|y| (x0..x1 - 1).map(move |x| (x, y)))
            .filter(|&(x, y)| pixel(&img, x, y) != fill)
            .count();
        assert_eq!(lit, 0);
        // Row labels sit left of the cells: dark ink on the white
        // background left of column 0.
        let ink_left = (y0..y1)
            .flat_map(|y| (0..x0 - 1).map(move |x| (x, y)))
            .filter(|&(x, y)| pixel(&img, x, y)[0] < 128)
            .count();
        assert!(ink_left > 10, "{ink_left}");
    }

    #[test]
    fn the_colour_bar_runs_from_low_at_the_bottom_to_high_at_the_top() {
        let map = two_by_three();
        let style = HeatmapStyle::default();
        let atlas = FontAtlas::new();
        let layout = layout(&map, (640, 400), &style, &atlas).unwrap();
        let img = heatmap(&map, (640, 400), &style).unwrap();
        let [l, t, r, b] = layout.bar;
        let x = (l + r) / 2;
        assert_eq!(
            pixel(&img, x, t + 2),
            ramp_colour(1.0 - 2.5 / (b - t) as f64)
        );
        assert_eq!(pixel(&img, x, b - 1), ramp_colour(0.5 / (b - t) as f64));
    }

    #[test]
    fn bar_ticks_are_round_numbers_inside_the_range() {
        let map = Heatmap {
            value_range: [0.0, 1.0],
            ..Heatmap::default()
        };
        let ticks: Vec<String> = bar_ticks(&map).into_iter().map(|(_, l)| l).collect();
        assert_eq!(ticks, ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let map = Heatmap {
            value_range: [0.3, 5.3],
            ..Heatmap::default()
        };
        let ticks: Vec<String> = bar_ticks(&map).into_iter().map(|(_, l)| l).collect();
        assert_eq!(ticks, ["1", "2", "3", "4", "5"]);
    }

    #[test]
    fn bad_heatmaps_and_sizes_are_refused_with_the_reason() {
        let good = two_by_three();
        let style = HeatmapStyle::default();
        let short = Heatmap {
            values: vec![Some(1.0)],
            ..good.clone()
        };
        let e = heatmap(&short, (640, 400), &style).unwrap_err().to_string();
        assert!(e.contains("1 values given for 3 × 2"), "{e}");
        let nan = Heatmap {
            values: vec![Some(f64::NAN); 6],
            ..good.clone()
        };
        assert!(heatmap(&nan, (640, 400), &style).is_err());
        let backwards = Heatmap {
            value_range: [1.0, 0.0],
            ..good.clone()
        };
        assert!(heatmap(&backwards, (640, 400), &style).is_err());
        let e = heatmap(&good, (40, 30), &style).unwrap_err().to_string();
        assert!(e.contains("too small"), "{e}");
        assert!(heatmap(&good, (0, 30), &style).is_err());
        assert!(heatmap_cell_box(&good, (640, 400), &style, 3, 0).is_err());
    }

    #[test]
    fn hatched_cells_are_striped_and_the_others_are_not() {
        let map = Heatmap {
            cell_text: Vec::new(),
            hatched: vec![false, true, false, false, false, false],
            hatch_label: "with a caveat".into(),
            ..two_by_three()
        };
        let style = HeatmapStyle::default();
        let size = (640, 400);
        let img = heatmap(&map, size, &style).unwrap();
        let count = |col: usize, colour: Rgba8| {
            let [x0, y0, x1, y1] = heatmap_cell_box(&map, size, &style, col, 0).unwrap();
            (y0..y1 - 1)
                .flat_map(|y| (x0..x1 - 1).map(move |x| (x, y)))
                .filter(|&(x, y)| pixel(&img, x, y) == colour)
                .count()
        };
        let [x0, y0, x1, y1] = heatmap_cell_box(&map, size, &style, 1, 0).unwrap();
        let area = ((x1 - 1 - x0) * (y1 - 1 - y0)) as usize;
        // Two of every eight diagonals are stripes: a quarter of the cell.
        let stripes = count(1, HEATMAP_HATCH);
        assert!(
            stripes.abs_diff(area / 4) < area / 50,
            "{stripes} of {area}"
        );
        assert_eq!(count(1, HEATMAP_RAMP[4]) + stripes, area);
        assert_eq!(count(0, HEATMAP_HATCH), 0);
        let wrong = Heatmap {
            hatched: vec![true],
            ..map
        };
        assert!(heatmap(&wrong, size, &style).is_err());
    }

    #[test]
    fn the_same_heatmap_gives_the_same_pixels() {
        let map = two_by_three();
        let a = heatmap(&map, (500, 320), &HeatmapStyle::default()).unwrap();
        let b = heatmap(&map, (500, 320), &HeatmapStyle::default()).unwrap();
        assert!(a.as_raw() == b.as_raw());
    }
}
