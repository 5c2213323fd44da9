//! 2D drawing in pixel coordinates: triangles with a colour and a texture
//! coordinate into the font atlas (a white texel for plain fills).
//!
//! Pixel (i, j) covers `[i, i+1) × [j, j+1)`, y down, as in the PNG.

use bytemuck::{Pod, Zeroable};

use raster::{ATLAS_SIZE, FontAtlas, Rgba8};

/// A 2D vertex: pixel position, atlas texture coordinate, straight RGBA.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct Vertex2 {
    pub pos: [f32; 2],
    pub uv: [f32; 2],
    pub colour: [u8; 4],
}

/// Where a text box is attached to its anchor point: fractions of its width
/// and of its line height (0 = left / top, 0.5 = centre, 1 = right / bottom).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Anchor(pub f32, pub f32);

impl Anchor {
    pub const TOP_LEFT: Anchor = Anchor(0.0, 0.0);
    pub const LEFT_MIDDLE: Anchor = Anchor(0.0, 0.5);
}

/// A list of triangles to draw in order.
pub(crate) struct Canvas {
    pub vertices: Vec<Vertex2>,
    white: [f32; 2],
}

impl Canvas {
    pub fn new(atlas: &FontAtlas) -> Canvas {
        Canvas {
            vertices: Vec::new(),
            white: atlas.white_uv(),
        }
    }

    fn vertex(&self, p: [f32; 2], colour: Rgba8) -> Vertex2 {
        Vertex2 {
            pos: p,
            uv: self.white,
            colour,
        }
    }

    /// One filled triangle.
    pub fn triangle(&mut self, a: [f32; 2], b: [f32; 2], c: [f32; 2], colour: Rgba8) {
        let v = [
            self.vertex(a, colour),
            self.vertex(b, colour),
            self.vertex(c, colour),
        ];
        self.vertices.extend_from_slice(&v);
    }

    /// A filled convex polygon (a fan from its first corner).
    pub fn convex(&mut self, corners: &[[f32; 2]], colour: Rgba8) {
        for pair in corners.windows(2).skip(1) {
            self.triangle(corners[0], pair[0], pair[1], colour);
        }
    }

    /// An axis-aligned filled rectangle.
    pub fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, colour: Rgba8) {
        self.convex(&[[x, y], [x + w, y], [x + w, y + h], [x, y + h]], colour);
    }

    /// A filled disc.
    pub fn disc(&mut self, centre: [f32; 2], radius: f32, colour: Rgba8) {
        let n = ((radius * 2.0) as usize).clamp(8, 48);
        let at = |k: usize| {
            let a = k as f32 / n as f32 * std::f32::consts::TAU;
            [centre[0] + radius * a.cos(), centre[1] + radius * a.sin()]
        };
        for k in 0..n {
            self.triangle(centre, at(k), at(k + 1), colour);
        }
    }

    /// A straight line `width` pixels wide with square caps.
    pub fn line(&mut self, a: [f32; 2], b: [f32; 2], width: f32, colour: Rgba8) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len.is_nan() || len <= 1e-6 {
            return;
        }
        let h = width / 2.0;
        let (ux, uy) = (dx / len * h, dy / len * h);
        let (nx, ny) = (-uy, ux);
        self.convex(
            &[
                [a[0] - ux + nx, a[1] - uy + ny],
                [b[0] + ux + nx, b[1] + uy + ny],
                [b[0] + ux - nx, b[1] + uy - ny],
                [a[0] - ux - nx, a[1] - uy - ny],
            ],
            colour,
        );
    }

    /// Lines through the points, closed back to the first when `closed`.
    pub fn polyline(&mut self, points: &[[f32; 2]], closed: bool, width: f32, colour: Rgba8) {
        for pair in points.windows(2) {
            self.line(pair[0], pair[1], width, colour);
        }
        if closed && points.len() > 2 {
            self.line(points[points.len() - 1], points[0], width, colour);
        }
    }

    /// One line of text; returns its box `(x, y, w, h)`.
    pub fn text(
        &mut self,
        atlas: &mut FontAtlas,
        at: [f32; 2],
        anchor: Anchor,
        px: f32,
        colour: Rgba8,
        text: &str,
    ) -> [f32; 4] {
        let m = atlas.measure(text, px);
        let line_h = m.ascent + m.descent;
        let left = (at[0] - anchor.0 * m.width).round();
        let top = (at[1] - anchor.1 * line_h).round();
        let baseline = (top + m.ascent).round();
        let texel = 1.0 / ATLAS_SIZE as f32;
        for (pen, slot) in atlas.layout(text, px) {
            let x0 = (left + pen).round() + slot.offset[0] as f32;
            let y0 = baseline + slot.offset[1] as f32;
            let (w, h) = (slot.size[0] as f32, slot.size[1] as f32);
            let u0 = slot.atlas_xy[0] as f32 * texel;
            let v0 = slot.atlas_xy[1] as f32 * texel;
            let (u1, v1) = (u0 + w * texel, v0 + h * texel);
            let corner = |x: f32, y: f32, u: f32, v: f32| Vertex2 {
                pos: [x, y],
                uv: [u, v],
                colour,
            };
            let quad = [
                corner(x0, y0, u0, v0),
                corner(x0 + w, y0, u1, v0),
                corner(x0 + w, y0 + h, u1, v1),
                corner(x0, y0, u0, v0),
                corner(x0 + w, y0 + h, u1, v1),
                corner(x0, y0 + h, u0, v1),
            ];
            self.vertices.extend_from_slice(&quad);
        }
        [left, top, m.width, line_h]
    }

    /// Text on a panel-coloured box with `pad` pixels around it.
    #[allow(clippy::too_many_arguments)]
    pub fn label(
        &mut self,
        atlas: &mut FontAtlas,
        at: [f32; 2],
        anchor: Anchor,
        px: f32,
        colours: (Rgba8, Rgba8),
        pad: f32,
        text: &str,
    ) {
        let m = atlas.measure(text, px);
        let (w, h) = (m.width + 2.0 * pad, m.ascent + m.descent + 2.0 * pad);
        let x = at[0] - anchor.0 * w;
        let y = at[1] - anchor.1 * h;
        self.rect(x, y, w, h, colours.1);
        self.text(
            atlas,
            [x + pad, y + pad],
            Anchor::TOP_LEFT,
            px,
            colours.0,
            text,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_a_rectangle_around_its_axis() {
        let atlas = FontAtlas::new();
        let mut c = Canvas::new(&atlas);
        c.line([10.0, 10.0], [20.0, 10.0], 2.0, [0; 4]);
        assert_eq!(c.vertices.len(), 6);
        let xs: Vec<f32> = c.vertices.iter().map(|v| v.pos[0]).collect();
        let ys: Vec<f32> = c.vertices.iter().map(|v| v.pos[1]).collect();
        // Square caps extend half the width past each end.
        assert_eq!(xs.iter().cloned().fold(f32::MAX, f32::min), 9.0);
        assert_eq!(xs.iter().cloned().fold(f32::MIN, f32::max), 21.0);
        assert_eq!(ys.iter().cloned().fold(f32::MAX, f32::min), 9.0);
        assert_eq!(ys.iter().cloned().fold(f32::MIN, f32::max), 11.0);
    }

    #[test]
    fn a_degenerate_line_draws_nothing() {
        let atlas = FontAtlas::new();
        let mut c = Canvas::new(&atlas);
        c.line([5.0, 5.0], [5.0, 5.0], 2.0, [0; 4]);
        c.line([f32::NAN, 5.0], [5.0, 5.0], 2.0, [0; 4]);
        assert!(c.vertices.is_empty());
    }

    #[test]
    fn centred_text_straddles_its_anchor() {
        let mut atlas = FontAtlas::new();
        let mut c = Canvas::new(&atlas);
        let [x, y, w, h] = c.text(
            &mut atlas,
            [100.0, 50.0],
            Anchor(0.5, 0.5),
            16.0,
            [0; 4],
            "90°",
        );
        assert!((x + w / 2.0 - 100.0).abs() <= 1.0);
        assert!((y + h / 2.0 - 50.0).abs() <= 1.0);
        // Three visible glyphs, two triangles each.
        assert_eq!(c.vertices.len(), 18);
    }
}
