//! CPU drawing for the cowcatcher's figures: what needs no GPU.
//!
//! - [`FontAtlas`]: DejaVu Sans (embedded) rasterised by ab_glyph at the
//!   size it is drawn, cached in an RGBA atlas; the `render` crate uploads
//!   the same atlas as its text texture.
//! - Colours ([`Rgba8`], [`mix`], [`fade`]) and round numbers for scales
//!   ([`nice_length`]).
//! - [`heatmap`]: one metric over a grid of two parameters (a mount sweep's
//!   tilt × height), drawn pixel by pixel, so the same input gives the same
//!   pixels on every machine, with or without a GPU.
//! - [`RgbaImage`]: the picture itself, with [`save_png`] and [`read_png`]
//!   for PNG files.
//!
//! The mount sweeps draw their heatmaps with this crate alone, so they link
//! neither wgpu nor a Vulkan driver.
//!
//! # Example
//! ```
//! use raster::{Heatmap, HeatmapStyle, heatmap, heatmap_cell_box, ramp_colour};
//!
//! // Two tilts × one height: nothing detected at 0°, everything at 10°.
//! let map = Heatmap {
//!     x_ticks: vec!["0".into(), "10".into()],
//!     y_ticks: vec!["0.50".into()],
//!     values: vec![Some(0.0), Some(1.0)],
//!     value_range: [0.0, 1.0],
//!     ..Heatmap::default()
//! };
//! let style = HeatmapStyle::default();
//! let image = heatmap(&map, (640, 400), &style)?;
//! let [left, top, _, _] = heatmap_cell_box(&map, (640, 400), &style, 1, 0)?;
//! assert_eq!(image.get_pixel(left as u32 + 2, top as u32 + 2).0, ramp_colour(1.0));
//! # Ok::<(), raster::RasterError>(())
//! ```

mod colour;
mod error;
mod heatmap;
mod picture;
mod scale;
mod text;

pub use picture::{Rgba, RgbaImage, read_png, save_png};

pub use colour::{Rgba8, fade, mix};
pub use error::RasterError;
pub use heatmap::{
    HEATMAP_HATCH, HEATMAP_MISSING, HEATMAP_RAMP, Heatmap, HeatmapMark, HeatmapStyle, PixelBox,
    heatmap, heatmap_cell_box, ramp_colour,
};
pub use scale::nice_length;
pub use text::{ATLAS_SIZE, FontAtlas, GlyphSlot, LineMetrics, text_px_for};
