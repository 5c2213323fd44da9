//! An RGBA picture in memory, and PNG files of it.
//!
//! A figure is a width × height array of 8-bit RGBA pixels, row by row from
//! the top left. That is all the figures need, so this crate keeps its own
//! small type instead of linking a general image library (with its colour
//! management and codecs); PNG coding is the `png` crate's.

use std::fs::File;
use std::io::{BufReader, BufWriter};
use std::path::Path;

use crate::RasterError;

/// One pixel: red, green, blue, alpha, 0–255 each (not premultiplied).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgba(pub [u8; 4]);

/// An RGBA image: `width × height` pixels, rows from the top.
#[derive(Clone, PartialEq, Eq)]
pub struct RgbaImage {
    width: u32,
    height: u32,
    /// Four bytes per pixel, row-major from the top-left corner.
    data: Vec<u8>,
}

impl std::fmt::Debug for RgbaImage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "RgbaImage({}×{})", self.width, self.height)
    }
}

impl RgbaImage {
    /// An image of `width × height` pixels, all of them `pixel`.
    pub fn from_pixel(width: u32, height: u32, pixel: Rgba) -> Self {
        let data = pixel.0.repeat(width as usize * height as usize);
        Self {
            width,
            height,
            data,
        }
    }

    /// An image over `data` (four bytes per pixel, rows from the top), or
    /// `None` if `data` does not hold exactly `width × height` pixels.
    pub fn from_raw(width: u32, height: u32, data: Vec<u8>) -> Option<Self> {
        let pixels = (width as usize).checked_mul(height as usize)?;
        (pixels.checked_mul(4)? == data.len()).then_some(Self {
            width,
            height,
            data,
        })
    }

    /// Width, pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height, pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// `(width, height)`, pixels.
    pub fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The pixel in column `x`, row `y` (from the top left).
    ///
    /// # Panics
    /// If `(x, y)` is outside the image.
    pub fn get_pixel(&self, x: u32, y: u32) -> Rgba {
        let i = self.offset(x, y);
        Rgba([
            self.data[i],
            self.data[i + 1],
            self.data[i + 2],
            self.data[i + 3],
        ])
    }

    /// Sets the pixel in column `x`, row `y`.
    ///
    /// # Panics
    /// If `(x, y)` is outside the image.
    pub fn put_pixel(&mut self, x: u32, y: u32, pixel: Rgba) {
        let i = self.offset(x, y);
        self.data[i..i + 4].copy_from_slice(&pixel.0);
    }

    /// Every pixel, row by row from the top left.
    pub fn pixels(&self) -> impl ExactSizeIterator<Item = Rgba> + '_ {
        self.data
            .chunks_exact(4)
            .map(|p| Rgba([p[0], p[1], p[2], p[3]]))
    }

    /// The pixels' bytes, four per pixel, rows from the top.
    pub fn as_raw(&self) -> &[u8] {
        &self.data
    }

    fn offset(&self, x: u32, y: u32) -> usize {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) is outside the {}×{} image",
            self.width,
            self.height
        );
        (y as usize * self.width as usize + x as usize) * 4
    }
}

/// Writes an image as an 8-bit RGBA PNG (fast compression, adaptive
/// filtering).
pub fn save_png(img: &RgbaImage, path: &Path) -> Result<(), RasterError> {
    let save_error = |source: std::io::Error| RasterError::Save {
        path: path.to_owned(),
        source,
    };
    let file = File::create(path).map_err(save_error)?;
    let mut encoder = png::Encoder::new(BufWriter::new(file), img.width, img.height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::Filter::Adaptive);
    let mut writer = encoder.write_header().map_err(|e| save_error(e.into()))?;
    writer
        .write_image_data(&img.data)
        .map_err(|e| save_error(e.into()))?;
    writer.finish().map_err(|e| save_error(e.into()))
}

/// Reads a PNG file of any colour type and bit depth as 8-bit RGBA (grey
/// and RGB gain an opaque alpha, palettes are expanded, 16-bit channels
/// keep their high byte).
pub fn read_png(path: &Path) -> Result<RgbaImage, RasterError> {
    let read_error = |reason: String| RasterError::Read {
        path: path.to_owned(),
        reason,
    };
    let file = File::open(path).map_err(|e| read_error(e.to_string()))?;
    let mut decoder = png::Decoder::new(BufReader::new(file));
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info().map_err(|e| read_error(e.to_string()))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| read_error("the image is too large to hold in memory".into()))?;
    let mut buffer = vec![0; size];
    let frame = reader
        .next_frame(&mut buffer)
        .map_err(|e| read_error(e.to_string()))?;
    buffer.truncate(frame.buffer_size());
    let data = match frame.color_type {
        png::ColorType::Rgba => buffer,
        png::ColorType::Rgb => expand(&buffer, 3, |p| [p[0], p[1], p[2], 255]),
        png::ColorType::GrayscaleAlpha => expand(&buffer, 2, |p| [p[0], p[0], p[0], p[1]]),
        png::ColorType::Grayscale => expand(&buffer, 1, |p| [p[0], p[0], p[0], 255]),
        png::ColorType::Indexed => {
            return Err(read_error("a palette that did not expand".into()));
        }
    };
    RgbaImage::from_raw(frame.width, frame.height, data)
        .ok_or_else(|| read_error("the pixel data does not match the image's size".into()))
}

/// Widens pixels of `channels` bytes each to RGBA by `to_rgba`.
fn expand(bytes: &[u8], channels: usize, to_rgba: impl Fn(&[u8]) -> [u8; 4]) -> Vec<u8> {
    bytes.chunks_exact(channels).flat_map(to_rgba).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixels_are_stored_row_by_row_from_the_top_left() {
        let mut img = RgbaImage::from_pixel(3, 2, Rgba([0, 0, 0, 255]));
        img.put_pixel(2, 1, Rgba([9, 8, 7, 6]));
        assert_eq!(&img.as_raw()[20..24], &[9, 8, 7, 6]);
        assert_eq!(img.get_pixel(2, 1), Rgba([9, 8, 7, 6]));
        assert_eq!(img.pixels().len(), 6);
        assert_eq!(img.pixels().filter(|p| p.0 == [9, 8, 7, 6]).count(), 1);
    }

    #[test]
    fn raw_data_of_the_wrong_length_is_refused() {
        assert!(RgbaImage::from_raw(2, 2, vec![0; 16]).is_some());
        assert!(RgbaImage::from_raw(2, 2, vec![0; 15]).is_none());
        assert!(RgbaImage::from_raw(u32::MAX, u32::MAX, Vec::new()).is_none());
    }

    #[test]
    #[should_panic(expected = "outside the 3×2 image")]
    fn a_pixel_outside_the_image_is_a_panic_naming_both() {
        RgbaImage::from_pixel(3, 2, Rgba([0; 4])).get_pixel(3, 0);
    }

    #[test]
    fn grey_and_rgb_pngs_read_as_opaque_rgba() {
        let dir = std::env::temp_dir();
        for (colour, bytes, expected) in [
            (
                png::ColorType::Grayscale,
                vec![7u8, 200],
                [[7, 7, 7, 255], [200, 200, 200, 255]],
            ),
            (
                png::ColorType::Rgb,
                vec![1, 2, 3, 4, 5, 6],
                [[1, 2, 3, 255], [4, 5, 6, 255]],
            ),
        ] {
            let path = dir.join(format!("raster-read-{colour:?}-{}.png", std::process::id()));
            let file = BufWriter::new(File::create(&path).expect("creates"));
            let mut encoder = png::Encoder::new(file, 2, 1);
            encoder.set_color(colour);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header().expect("header");
            writer.write_image_data(&bytes).expect("writes");
            writer.finish().expect("finishes");
            let img = read_png(&path).expect("reads");
            std::fs::remove_file(&path).ok();
            assert_eq!(img.dimensions(), (2, 1));
            assert_eq!(img.get_pixel(0, 0).0, expected[0]);
            assert_eq!(img.get_pixel(1, 0).0, expected[1]);
        }
    }

    #[test]
    fn a_file_that_is_not_a_png_is_an_error_naming_it() {
        let path = std::env::temp_dir().join(format!("raster-not-png-{}.png", std::process::id()));
        std::fs::write(&path, b"GIF89a, not a PNG").expect("writes");
        let e = read_png(&path).unwrap_err();
        std::fs::remove_file(&path).ok();
        assert!(e.to_string().contains(&*path.to_string_lossy()), "{e}");
    }
}
