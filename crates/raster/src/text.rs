//! Text: DejaVu Sans rasterised by ab_glyph into an atlas, an RGBA image
//! that CPU drawing reads glyph coverage from and a GPU renderer uploads as
//! a texture.
//!
//! Glyphs are rasterised once per (character, pixel size) at the exact size
//! they are drawn and placed on whole pixels, so text is as crisp as the
//! font's hinting-free outlines allow.

use std::collections::HashMap;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};

/// Edge length of the square atlas texture, pixels.
pub const ATLAS_SIZE: u32 = 1024;
/// The atlas keeps a solid white block here for untextured geometry.
const WHITE_BLOCK: u32 = 4;
/// Empty space around every glyph so linear filtering never bleeds.
const PAD: u32 = 1;

/// Where a rasterised glyph sits in the atlas and how it is placed.
#[derive(Clone, Copy, Debug)]
pub struct GlyphSlot {
    /// Top-left texel in the atlas.
    pub atlas_xy: [u32; 2],
    /// Size in pixels.
    pub size: [u32; 2],
    /// Offset of the bitmap's top-left from the pen position on the baseline.
    pub offset: [i32; 2],
}

/// Horizontal metrics of a laid-out line of text.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineMetrics {
    /// Advance width, pixels.
    pub width: f32,
    /// Height above the baseline, pixels.
    pub ascent: f32,
    /// Depth below the baseline, pixels (positive).
    pub descent: f32,
}

/// The glyph cache and its RGBA texels, [`ATLAS_SIZE`] on a side.
pub struct FontAtlas {
    font: FontRef<'static>,
    /// RGBA texels: white, with the glyph coverage in alpha.
    pub pixels: Vec<u8>,
    slots: HashMap<(char, u32), Option<GlyphSlot>>,
    cursor: [u32; 2],
    row_height: u32,
    /// Whether `pixels` changed since the last upload.
    pub dirty: bool,
}

impl Default for FontAtlas {
    fn default() -> FontAtlas {
        FontAtlas::new()
    }
}

impl FontAtlas {
    /// An atlas holding only the white block.
    pub fn new() -> FontAtlas {
        let font = FontRef::try_from_slice(dejavu::sans::regular())
            .expect("the DejaVu Sans font embedded by the dejavu crate parses");
        let mut atlas = FontAtlas {
            font,
            pixels: Vec::new(),
            slots: HashMap::new(),
            cursor: [0, 0],
            row_height: 0,
            dirty: true,
        };
        atlas.clear();
        atlas
    }

    /// Forgets every glyph (used when the atlas is nearly full).
    pub fn clear(&mut self) {
        self.pixels = vec![0; (ATLAS_SIZE * ATLAS_SIZE * 4) as usize];
        for y in 0..WHITE_BLOCK {
            for x in 0..WHITE_BLOCK {
                let i = ((y * ATLAS_SIZE + x) * 4) as usize;
                self.pixels[i..i + 4].copy_from_slice(&[255; 4]);
            }
        }
        self.slots.clear();
        self.cursor = [WHITE_BLOCK + PAD, 0];
        self.row_height = WHITE_BLOCK;
        self.dirty = true;
    }

    /// Clears the atlas if more than three quarters of its rows are used,
    /// so one frame's text always fits. Call between frames only.
    pub fn trim(&mut self) {
        if self.cursor[1] > ATLAS_SIZE * 3 / 4 {
            self.clear();
        }
    }

    /// The texture coordinate of a white texel.
    pub fn white_uv(&self) -> [f32; 2] {
        let c = WHITE_BLOCK as f32 / 2.0 / ATLAS_SIZE as f32;
        [c, c]
    }

    /// Measures one line of text at `px` pixels.
    pub fn measure(&self, text: &str, px: f32) -> LineMetrics {
        let scaled = self.font.as_scaled(PxScale::from(px));
        let mut width = 0.0;
        let mut previous = None;
        for ch in text.chars() {
            let id = scaled.glyph_id(ch);
            if let Some(p) = previous {
                width += scaled.kern(p, id);
            }
            width += scaled.h_advance(id);
            previous = Some(id);
        }
        LineMetrics {
            width,
            ascent: scaled.ascent(),
            descent: -scaled.descent(),
        }
    }

    /// Lays out one line: the pen x (relative to the line start) of each
    /// character that has a visible glyph, with its slot.
    pub fn layout(&mut self, text: &str, px: f32) -> Vec<(f32, GlyphSlot)> {
        let size_key = (px * 4.0).round() as u32;
        let px = size_key as f32 / 4.0;
        let mut placed = Vec::with_capacity(text.len());
        let mut pen = 0.0;
        let mut previous = None;
        for ch in text.chars() {
            let (advance, kern, id) = {
                let scaled = self.font.as_scaled(PxScale::from(px));
                let id = scaled.glyph_id(ch);
                let kern = previous.map_or(0.0, |p| scaled.kern(p, id));
                (scaled.h_advance(id), kern, id)
            };
            pen += kern;
            if let Some(slot) = self.slot(ch, size_key) {
                placed.push((pen, slot));
            }
            pen += advance;
            previous = Some(id);
        }
        placed
    }

    fn slot(&mut self, ch: char, size_key: u32) -> Option<GlyphSlot> {
        if let Some(slot) = self.slots.get(&(ch, size_key)) {
            return *slot;
        }
        // A glyph that did not fit is not remembered: it gets another
        // chance after the next trim.
        let slot = self.rasterise(ch, size_key as f32 / 4.0).ok()?;
        self.slots.insert((ch, size_key), slot);
        slot
    }

    /// The glyph's slot, `Ok(None)` for a glyph with no pixels (a space),
    /// `Err(())` when the atlas is full.
    fn rasterise(&mut self, ch: char, px: f32) -> Result<Option<GlyphSlot>, ()> {
        let glyph = self
            .font
            .glyph_id(ch)
            .with_scale_and_position(PxScale::from(px), point(0.0, 0.0));
        let Some(outlined) = self.font.outline_glyph(glyph) else {
            return Ok(None);
        };
        let bounds = outlined.px_bounds();
        let w = bounds.width().ceil() as u32;
        let h = bounds.height().ceil() as u32;
        if w == 0 || h == 0 {
            return Ok(None);
        }
        let atlas_xy = self.allocate(w, h).ok_or(())?;
        outlined.draw(|x, y, coverage| {
            if x < w && y < h {
                let i = (((atlas_xy[1] + y) * ATLAS_SIZE + atlas_xy[0] + x) * 4) as usize;
                self.pixels[i..i + 3].copy_from_slice(&[255, 255, 255]);
                self.pixels[i + 3] = (coverage.clamp(0.0, 1.0) * 255.0).round() as u8;
            }
        });
        self.dirty = true;
        Ok(Some(GlyphSlot {
            atlas_xy,
            size: [w, h],
            offset: [bounds.min.x.floor() as i32, bounds.min.y.floor() as i32],
        }))
    }

    /// Shelf packing: left to right, rows top to bottom.
    fn allocate(&mut self, w: u32, h: u32) -> Option<[u32; 2]> {
        if w + 2 * PAD > ATLAS_SIZE {
            return None;
        }
        if self.cursor[0] + w + PAD > ATLAS_SIZE {
            self.cursor = [0, self.cursor[1] + self.row_height + PAD];
            self.row_height = 0;
        }
        if self.cursor[1] + h + PAD > ATLAS_SIZE {
            return None;
        }
        let xy = self.cursor;
        self.cursor[0] += w + PAD;
        self.row_height = self.row_height.max(h);
        Some(xy)
    }
}

/// The text height for an image of `size` pixels: `px` when it is given
/// as a finite height of at least 4 pixels (at most 200), otherwise
/// `min(width, height) / 50`, between 11 and 30.
pub fn text_px_for(px: Option<f32>, size: (u32, u32)) -> f32 {
    match px {
        Some(px) if px.is_finite() && px >= 4.0 => px.min(200.0),
        _ => (size.0.min(size.1) as f32 / 50.0).clamp(11.0, 30.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wider_text_measures_wider_and_space_has_no_glyph() {
        let mut atlas = FontAtlas::new();
        let short = atlas.measure("1 m", 16.0);
        let long = atlas.measure("10 m", 16.0);
        assert!(long.width > short.width);
        assert!(short.ascent > 8.0 && short.descent > 0.0);
        // "a b": two visible glyphs, the space advances the pen only.
        let placed = atlas.layout("a b", 16.0);
        assert_eq!(placed.len(), 2);
        assert!(placed[1].0 > placed[0].0 + 8.0);
    }

    #[test]
    fn glyphs_are_cached_and_have_coverage() {
        let mut atlas = FontAtlas::new();
        let first = atlas.layout("M", 20.0)[0].1;
        let again = atlas.layout("M", 20.0)[0].1;
        assert_eq!(first.atlas_xy, again.atlas_xy);
        let [x0, y0] = first.atlas_xy;
        let covered = (0..first.size[1])
            .flat_map(|y| (0..first.size[0]).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                atlas.pixels[(((y0 + y) * ATLAS_SIZE + x0 + x) * 4 + 3) as usize] > 200
            })
            .count();
        // An M at 20 px covers a good part of its box, not all of it.
        let area = (first.size[0] * first.size[1]) as usize;
        assert!(covered > area / 5 && covered < area, "{covered} of {area}");
    }

    #[test]
    fn a_text_height_is_taken_when_sensible_and_else_follows_the_image() {
        assert_eq!(text_px_for(Some(14.0), (640, 400)), 14.0);
        assert_eq!(text_px_for(Some(900.0), (640, 400)), 200.0);
        // 400 / 50 = 8, below the floor of 11; 1000 / 50 = 20.
        assert_eq!(text_px_for(None, (640, 400)), 11.0);
        assert_eq!(text_px_for(Some(f32::NAN), (1600, 1000)), 20.0);
        assert_eq!(text_px_for(Some(3.0), (4000, 4000)), 30.0);
    }

    #[test]
    fn every_frame_gets_all_its_glyphs_however_many_sizes_came_before() {
        let mut atlas = FontAtlas::new();
        // 94 printable ASCII characters, none of them blank.
        let text: String = ('!'..='~').collect();
        for px in 12..40 {
            atlas.trim();
            assert_eq!(atlas.layout(&text, px as f32).len(), 94, "at {px} px");
        }
    }
}
