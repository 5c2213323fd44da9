//! The map's traversability as ROS's `map_server` (nav2) loads a map: a
//! greyscale PGM image and a YAML file that says how to read it.
//!
//! Each known cell the robot must not enter ([`Cell::is_lethal`]) is
//! black ([`OCCUPIED`]), every other known cell white ([`FREE`]) and an
//! unknown cell grey ([`UNKNOWN`]), the values `map_saver` writes. With
//! `negate: 0` map_server reads a pixel `p` as the occupancy `(255 − p) /
//! 255`: 1 for black (above `occupied_thresh`, 0.65), 0.004 for white
//! (below `free_thresh`, 0.196) and 0.196 08 for grey (between the two:
//! unknown), in its `trinary` mode. The image is cropped to the known
//! cells; its first row is the map's highest y (an image's top), and
//! `origin` is the world position of its lower-left corner, with yaw 0.
//!
//! [`ElevationImage`] is the elevation layer beside it, as a 16-bit image
//! grid_map can load as a layer.
//!
//! Nothing here writes files: the images' `pgm` and `yaml` methods
//! give the bytes, the caller puts them where it
//! wants (the YAML names the image file).

use crate::Grid;
use crate::cell::Cell;

/// The pixel of a cell the robot must not enter.
pub const OCCUPIED: u8 = 0;
/// The pixel of a known cell the robot may enter.
pub const FREE: u8 = 254;
/// The pixel of a cell no beam has classified.
pub const UNKNOWN: u8 = 205;

/// map_server's threshold above which a pixel's occupancy is occupied.
pub const OCCUPIED_THRESH: f64 = 0.65;
/// map_server's threshold below which a pixel's occupancy is free.
pub const FREE_THRESH: f64 = 0.196;

/// A map as an image: one pixel per cell, `width × height` pixels, row 0
/// on top, cropped to the known cells.
#[derive(Clone, Debug, PartialEq)]
pub struct GridImage<T> {
    /// Pixels per row (cells along x).
    pub width: usize,
    /// Rows (cells along y).
    pub height: usize,
    /// The pixels, row by row from the highest y down, each row from the
    /// lowest x up.
    pub pixels: Vec<T>,
    /// The side of a pixel (a cell), metres.
    pub resolution_m: f64,
    /// The world (x, y) of the image's lower-left corner, metres.
    pub origin_m: [f64; 2],
}

/// The map's traversability as map_server's image ([`FREE`],
/// [`OCCUPIED`], [`UNKNOWN`]).
pub type OccupancyImage = GridImage<u8>;

/// The pixel of one cell.
fn pixel(cell: &Cell) -> u8 {
    if !cell.is_known() {
        UNKNOWN
    } else if cell.is_lethal() {
        OCCUPIED
    } else {
        FREE
    }
}

impl<T: Copy> GridImage<T> {
    /// The grid's known cells (the whole map, when the grid keeps it:
    /// [`Grid::keep_whole_map`]) as an image cropped to them, each pixel
    /// `value` of its cell and `unknown` where no cell is known; `None`
    /// when the grid knows no cell.
    pub fn of_known_cells(
        grid: &Grid,
        unknown: T,
        value: impl Fn(&Cell) -> T,
    ) -> Option<GridImage<T>> {
        let (mut min_x, mut max_x) = (i64::MAX, i64::MIN);
        let (mut min_y, mut max_y) = (i64::MAX, i64::MIN);
        for (c, _) in grid.known_cells() {
            (min_x, max_x) = (min_x.min(c.x), max_x.max(c.x));
            (min_y, max_y) = (min_y.min(c.y), max_y.max(c.y));
        }
        if min_x > max_x {
            return None;
        }
        let (width, height) = ((max_x - min_x + 1) as usize, (max_y - min_y + 1) as usize);
        let mut pixels = vec![unknown; width * height];
        for (c, cell) in grid.known_cells() {
            let row = (max_y - c.y) as usize;
            pixels[row * width + (c.x - min_x) as usize] = value(cell);
        }
        let res = grid.resolution_m();
        Some(GridImage {
            width,
            height,
            pixels,
            resolution_m: res,
            origin_m: [min_x as f64 * res, min_y as f64 * res],
        })
    }

    /// The pixel at column `x` (from the left) and row `y` (from the top).
    pub fn at(&self, x: usize, y: usize) -> T {
        self.pixels[y * self.width + x]
    }
}

impl GridImage<u8> {
    /// The grid's traversability, cropped to its known cells.
    pub fn of_grid(grid: &Grid) -> Option<OccupancyImage> {
        GridImage::of_known_cells(grid, UNKNOWN, pixel)
    }

    /// The image as a binary greyscale PGM (`P5`, maximum 255).
    pub fn pgm(&self) -> Vec<u8> {
        let header = format!(
            "P5\n# cowcatcher traversability, {} m per pixel\n{} {}\n255\n",
            self.resolution_m, self.width, self.height
        );
        let mut bytes = header.into_bytes();
        bytes.extend_from_slice(&self.pixels);
        bytes
    }

    /// map_server's YAML for the image saved as `image_file` (a path
    /// relative to the YAML file's folder, or absolute).
    pub fn yaml(&self, image_file: &str) -> String {
        format!(
            "image: {image}\nmode: trinary\nresolution: {res}\norigin: [{x}, {y}, 0.0]\n\
             negate: 0\noccupied_thresh: {OCCUPIED_THRESH}\nfree_thresh: {FREE_THRESH}\n",
            image = yaml_string(image_file),
            res = yaml_number(self.resolution_m),
            x = yaml_number(self.origin_m[0]),
            y = yaml_number(self.origin_m[1]),
        )
    }
}

/// `v` as a YAML float: the shortest text that reads back as `v`, with a
/// decimal point so that no reader takes it for an integer.
fn yaml_number(v: f64) -> String {
    let text = v.to_string();
    if text.contains(['.', 'e', 'N', 'i']) {
        text
    } else {
        format!("{text}.0")
    }
}

/// `text` as a YAML scalar: plain when that is safe, else double-quoted.
fn yaml_string(text: &str) -> String {
    let plain = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._-/".contains(c));
    if plain {
        text.to_string()
    } else {
        format!("{text:?}")
    }
}

/// The sample of a cell with no elevation in an [`ElevationImage`]'s PGM.
pub const NO_ELEVATION: u16 = 0;

/// The elevation layer (each cell's weighted mean height, metres) as a
/// 16-bit greyscale image with a YAML beside it, the way grid_map loads a
/// layer from an image (`GridMapRosConverter::addLayerFromImage` maps
/// intensities linearly between a lower and an upper value): sample 0 is
/// a cell with no elevation, samples 1 to 65535 run linearly from
/// `min_m` to `max_m`, a step of (max − min) / 65534 (0.06 mm for 4 m of
/// heights). A PGM because map_server's tools, image viewers and numpy
/// all read it without a codec; 16 bits so that the step is far below the
/// sensor's noise.
#[derive(Clone, Debug, PartialEq)]
pub struct ElevationImage {
    /// The heights, NaN where none is known.
    pub image: GridImage<f32>,
    /// The lowest height, metres.
    pub min_m: f32,
    /// The highest height, metres.
    pub max_m: f32,
}

impl ElevationImage {
    /// The grid's elevation over its known cells; `None` when no known
    /// cell has an elevation.
    pub fn of_grid(grid: &Grid) -> Option<ElevationImage> {
        let image = GridImage::of_known_cells(grid, f32::NAN, |cell| cell.elevation_mean_m)?;
        let heights = image.pixels.iter().copied().filter(|z| z.is_finite());
        let (min_m, max_m) = heights.fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), z| {
            (lo.min(z), hi.max(z))
        });
        (min_m <= max_m).then_some(ElevationImage {
            image,
            min_m,
            max_m,
        })
    }

    /// The PGM sample of height `z` ([`NO_ELEVATION`] for NaN).
    pub fn sample(&self, z: f32) -> u16 {
        if !z.is_finite() {
            return NO_ELEVATION;
        }
        let span = f64::from(self.max_m) - f64::from(self.min_m);
        let share = if span > 0.0 {
            (f64::from(z) - f64::from(self.min_m)) / span
        } else {
            0.0
        };
        (1.0 + (share.clamp(0.0, 1.0) * 65534.0).round()) as u16
    }

    /// The height a PGM sample stands for (NaN for [`NO_ELEVATION`]).
    pub fn height_of(&self, sample: u16) -> f64 {
        if sample == NO_ELEVATION {
            return f64::NAN;
        }
        let span = f64::from(self.max_m) - f64::from(self.min_m);
        f64::from(self.min_m) + f64::from(sample - 1) / 65534.0 * span
    }

    /// The image as a 16-bit binary PGM (`P5`, maximum 65535, samples
    /// big-endian as Netpbm says).
    pub fn pgm(&self) -> Vec<u8> {
        let image = &self.image;
        let header = format!(
            "P5\n# cowcatcher elevation, {} m per pixel, 0 unknown, 1..65535 from {} m to {} m\n{} {}\n65535\n",
            image.resolution_m, self.min_m, self.max_m, image.width, image.height
        );
        let mut bytes = header.into_bytes();
        for &z in &image.pixels {
            bytes.extend_from_slice(&self.sample(z).to_be_bytes());
        }
        bytes
    }

    /// The YAML that says how to read the image saved as `image_file`.
    pub fn yaml(&self, image_file: &str) -> String {
        format!(
            "image: {image}\nlayer: elevation\nresolution: {res}\norigin: [{x}, {y}, 0.0]\n\
             encoding: mono16\nunknown_value: {NO_ELEVATION}\nmin_value: 1\nmax_value: 65535\n\
             min_m: {lo}\nmax_m: {hi}\n",
            image = yaml_string(image_file),
            res = yaml_number(self.image.resolution_m),
            x = yaml_number(self.image.origin_m[0]),
            y = yaml_number(self.image.origin_m[1]),
            lo = yaml_number(f64::from(self.min_m)),
            hi = yaml_number(f64::from(self.max_m)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::{COST_FREE, COST_LETHAL};
    use crate::{CellIndex, Class};

    fn set(grid: &mut Grid, x: i64, y: i64, class: Class, cost: u8) {
        let cell = grid.cell_mut(CellIndex::new(x, y)).expect("in the window");
        cell.class = class;
        cell.cost = cost;
    }

    #[test]
    fn an_unknown_grid_has_no_image() {
        assert_eq!(OccupancyImage::of_grid(&Grid::new(0.1, 8)), None);
    }

    #[test]
    fn the_image_is_cropped_to_the_known_cells_with_the_highest_row_on_top() {
        // 0.5 m cells, window cells -4..=3 on each axis. Known: floor at
        // (-2, 1), an obstacle at (1, -1), a drop-off at (1, 1).
        let mut grid = Grid::new(0.5, 8);
        set(&mut grid, -2, 1, Class::Floor, COST_FREE);
        set(&mut grid, 1, -1, Class::Obstacle, COST_LETHAL);
        set(&mut grid, 1, 1, Class::DropOff, COST_LETHAL);
        let image = OccupancyImage::of_grid(&grid).unwrap();
        // Columns x = -2..=1 (4), rows y = 1 down to -1 (3).
        assert_eq!((image.width, image.height), (4, 3));
        // Top row is y = 1: floor at x = -2 (column 0), the drop-off at x = 1.
        assert_eq!(image.at(0, 0), FREE);
        assert_eq!(image.at(3, 0), OCCUPIED);
        assert_eq!(image.at(1, 0), UNKNOWN);
        // Bottom row is y = -1: the obstacle at x = 1.
        assert_eq!(image.at(3, 2), OCCUPIED);
        assert_eq!(image.at(0, 2), UNKNOWN);
        // The lower-left corner: cell (-2, -1)'s corner.
        assert_eq!(image.origin_m, [-1.0, -0.5]);
    }

    #[test]
    fn the_pgm_is_a_p5_header_then_the_rows() {
        let image = OccupancyImage {
            width: 2,
            height: 1,
            pixels: vec![OCCUPIED, FREE],
            resolution_m: 0.05,
            origin_m: [0.0, 0.0],
        };
        let pgm = image.pgm();
        let text = String::from_utf8_lossy(&pgm);
        assert!(text.starts_with("P5\n#"), "{text}");
        assert!(pgm.ends_with(b"\n2 1\n255\n\x00\xfe"), "{pgm:?}");
    }

    #[test]
    fn the_yaml_has_map_servers_keys() {
        let image = OccupancyImage {
            width: 1,
            height: 1,
            pixels: vec![FREE],
            resolution_m: 0.05,
            origin_m: [-12.35, 4.0],
        };
        assert_eq!(
            image.yaml("hall.pgm"),
            "image: hall.pgm\nmode: trinary\nresolution: 0.05\norigin: [-12.35, 4.0, 0.0]\n\
             negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
        );
        assert!(
            image
                .yaml("my map.pgm")
                .starts_with("image: \"my map.pgm\"\n")
        );
    }

    #[test]
    fn elevations_are_sampled_linearly_between_the_lowest_and_the_highest() {
        let mut grid = Grid::new(0.5, 8);
        set(&mut grid, 0, 0, Class::Floor, COST_FREE);
        set(&mut grid, 1, 0, Class::Obstacle, COST_LETHAL);
        set(&mut grid, 2, 0, Class::Obstacle, COST_LETHAL);
        let heights = [(0, -0.5), (1, 1.5), (2, 0.5)];
        for (x, z) in heights {
            grid.cell_mut(CellIndex::new(x, 0))
                .unwrap()
                .elevation_mean_m = z;
        }
        let elevation = ElevationImage::of_grid(&grid).unwrap();
        assert_eq!((elevation.min_m, elevation.max_m), (-0.5, 1.5));
        assert_eq!((elevation.image.width, elevation.image.height), (3, 1));
        // −0.5 is the first sample, 1.5 the last, 0.5 halfway: 1 + 32767.
        let samples: Vec<u16> = elevation
            .image
            .pixels
            .iter()
            .map(|&z| elevation.sample(z))
            .collect();
        assert_eq!(samples, [1, 65535, 32768]);
        assert_eq!(elevation.sample(f32::NAN), NO_ELEVATION);
        for (sample, (_, z)) in samples.iter().zip(heights) {
            assert!((elevation.height_of(*sample) - z as f64).abs() < 2.0 / 65534.0);
        }
        let pgm = elevation.pgm();
        assert!(
            pgm.ends_with(b"\n3 1\n65535\n\x00\x01\xff\xff\x80\x00"),
            "{pgm:?}"
        );
        let yaml = elevation.yaml("e.pgm");
        assert!(yaml.contains("min_m: -0.5\nmax_m: 1.5\n"), "{yaml}");
        assert!(yaml.contains("origin: [0.0, 0.0, 0.0]"), "{yaml}");
    }

    #[test]
    fn a_grid_without_heights_has_no_elevation_image() {
        let mut grid = Grid::new(0.5, 8);
        set(&mut grid, 0, 0, Class::Floor, COST_FREE);
        assert_eq!(ElevationImage::of_grid(&grid), None);
    }

    #[test]
    fn map_servers_thresholds_read_the_three_values_as_occupied_free_and_unknown() {
        let occupancy = |p: u8| (255.0 - f64::from(p)) / 255.0;
        assert!(occupancy(OCCUPIED) > OCCUPIED_THRESH);
        assert!(occupancy(FREE) < FREE_THRESH);
        let grey = occupancy(UNKNOWN);
        assert!(grey > FREE_THRESH && grey < OCCUPIED_THRESH);
    }
}
