//! Furniture shared by the views: legend, scale bar, title.

use crate::canvas::{Anchor, Canvas};
use raster::{FontAtlas, Rgba8, mix, nice_length};

/// What a legend row shows beside its label.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Swatch {
    /// A filled square.
    Fill(Rgba8),
    /// A dot.
    Dot(Rgba8),
    /// A short thick line.
    Line(Rgba8),
    /// A triangle pointing right (the robot).
    Arrow(Rgba8),
    /// A colour ramp of three stops, left to right.
    Ramp([Rgba8; 3]),
}

/// One legend row.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Entry {
    pub swatch: Swatch,
    pub label: String,
}

impl Entry {
    pub fn new(swatch: Swatch, label: impl Into<String>) -> Entry {
        Entry {
            swatch,
            label: label.into(),
        }
    }
}

/// Text and panel colours.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ink {
    pub text: Rgba8,
    pub panel: Rgba8,
}

/// Draws the legend with its top-left corner at `at`; returns its size.
pub(crate) fn legend(
    canvas: &mut Canvas,
    atlas: &mut FontAtlas,
    at: [f32; 2],
    px: f32,
    ink: Ink,
    entries: &[Entry],
) -> [f32; 2] {
    if entries.is_empty() {
        return [0.0, 0.0];
    }
    let pad = (px * 0.5).round();
    let row = (px * 1.45).round();
    let swatch_w = (px * 1.6).round();
    let gap = (px * 0.5).round();
    let text_w = entries
        .iter()
        .map(|e| atlas.measure(&e.label, px).width)
        .fold(0.0, f32::max);
    let w = pad * 2.0 + swatch_w + gap + text_w.ceil();
    let h = pad * 2.0 + row * entries.len() as f32;
    canvas.rect(at[0], at[1], w, h, ink.panel);
    for (i, entry) in entries.iter().enumerate() {
        let top = at[1] + pad + row * i as f32;
        let mid = top + row / 2.0;
        let x = at[0] + pad;
        draw_swatch(canvas, &entry.swatch, [x, mid], [swatch_w, px * 0.8]);
        canvas.text(
            atlas,
            [x + swatch_w + gap, mid],
            Anchor::LEFT_MIDDLE,
            px,
            ink.text,
            &entry.label,
        );
    }
    [w, h]
}

fn draw_swatch(canvas: &mut Canvas, swatch: &Swatch, [x, mid]: [f32; 2], [w, h]: [f32; 2]) {
    let top = mid - h / 2.0;
    match swatch {
        Swatch::Fill(c) => canvas.rect(x + (w - h) / 2.0, top, h, h, *c),
        Swatch::Dot(c) => canvas.disc([x + w / 2.0, mid], h * 0.3, *c),
        Swatch::Line(c) => canvas.line([x, mid], [x + w, mid], (h * 0.25).max(2.0), *c),
        Swatch::Arrow(c) => canvas.triangle(
            [x + w * 0.2, top],
            [x + w * 0.8, mid],
            [x + w * 0.2, top + h],
            *c,
        ),
        Swatch::Ramp(stops) => {
            let steps = 16;
            for k in 0..steps {
                let f = (k as f32 + 0.5) / steps as f32;
                let c = if f <= 0.5 {
                    mix(stops[0], stops[1], f * 2.0)
                } else {
                    mix(stops[1], stops[2], f * 2.0 - 1.0)
                };
                let sx = x + w * k as f32 / steps as f32;
                canvas.rect(sx, top, w / steps as f32 + 0.05, h, c);
            }
        }
    }
}

/// A length for a label: "2 m", "1.5 m", "50 cm", "5 mm".
pub(crate) fn length_label(m: f64) -> String {
    let trim = |v: f64| {
        let s = format!("{v:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    };
    if m >= 1.0 {
        format!("{} m", trim(m))
    } else if m >= 0.01 {
        format!("{} cm", trim(m * 100.0))
    } else {
        format!("{} mm", trim(m * 1000.0))
    }
}

/// A scale bar of a nice length no longer than `max_px`, its bottom-left
/// corner at `at`.
pub(crate) fn scale_bar(
    canvas: &mut Canvas,
    atlas: &mut FontAtlas,
    at: [f32; 2],
    px_per_m: f64,
    max_px: f32,
    px: f32,
    ink: Ink,
) {
    if !(px_per_m.is_finite() && px_per_m > 0.0) {
        return;
    }
    let metres = nice_length(f64::from(max_px) / px_per_m);
    let bar = (metres * px_per_m) as f32;
    let pad = (px * 0.5).round();
    let label = length_label(metres);
    let text_w = atlas.measure(&label, px).width;
    let thick = (px / 5.0).max(3.0).round();
    let w = pad * 2.0 + bar.max(text_w);
    let h = pad * 3.0 + px * 1.2 + thick;
    let (x, y) = (at[0], at[1] - h);
    canvas.rect(x, y, w, h, ink.panel);
    let bar_y = y + h - pad - thick;
    let x0 = x + pad;
    canvas.rect(x0, bar_y, bar, thick, ink.text);
    canvas.rect(x0, bar_y - thick, 2.0, thick * 2.0, ink.text);
    canvas.rect(x0 + bar - 2.0, bar_y - thick, 2.0, thick * 2.0, ink.text);
    canvas.text(
        atlas,
        [x0 + bar / 2.0, y + pad],
        Anchor(0.5, 0.0),
        px,
        ink.text,
        &label,
    );
}

/// A title centred at the top of the image.
pub(crate) fn title(
    canvas: &mut Canvas,
    atlas: &mut FontAtlas,
    width: u32,
    margin: f32,
    px: f32,
    ink: Ink,
    text: &str,
) {
    if text.is_empty() {
        return;
    }
    canvas.label(
        atlas,
        [width as f32 / 2.0, margin / 2.0],
        Anchor(0.5, 0.0),
        px,
        (ink.text, ink.panel),
        (px * 0.4).round(),
        text,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_labels_pick_a_unit() {
        assert_eq!(length_label(2.0), "2 m");
        assert_eq!(length_label(1.5), "1.5 m");
        assert_eq!(length_label(0.5), "50 cm");
        assert_eq!(length_label(0.05), "5 cm");
        assert_eq!(length_label(0.005), "5 mm");
        assert_eq!(length_label(20.0), "20 m");
    }
}
