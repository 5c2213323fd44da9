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
//! Nothing here writes files: [`OccupancyImage::pgm`] and
//! [`OccupancyImage::yaml`] give the bytes, the caller puts them where it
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

/// A map as map_server's image: `width × height` pixels, row 0 on top.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupancyImage {
    /// Pixels per row (cells along x).
    pub width: usize,
    /// Rows (cells along y).
    pub height: usize,
    /// The pixels, row by row from the highest y down, each row from the
    /// lowest x up.
    pub pixels: Vec<u8>,
    /// The side of a pixel (a cell), metres.
    pub resolution_m: f64,
    /// The world (x, y) of the image's lower-left corner, metres.
    pub origin_m: [f64; 2],
}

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

impl OccupancyImage {
    /// The grid's known cells (the whole map, when the grid keeps it:
    /// [`Grid::keep_whole_map`]) as an image cropped to them; `None` when
    /// the grid knows no cell.
    pub fn of_grid(grid: &Grid) -> Option<OccupancyImage> {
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
        let mut pixels = vec![UNKNOWN; width * height];
        for (c, cell) in grid.known_cells() {
            let row = (max_y - c.y) as usize;
            pixels[row * width + (c.x - min_x) as usize] = pixel(cell);
        }
        let res = grid.resolution_m();
        Some(OccupancyImage {
            width,
            height,
            pixels,
            resolution_m: res,
            origin_m: [min_x as f64 * res, min_y as f64 * res],
        })
    }

    /// The pixel at column `x` (from the left) and row `y` (from the top).
    pub fn at(&self, x: usize, y: usize) -> u8 {
        self.pixels[y * self.width + x]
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
    fn map_servers_thresholds_read_the_three_values_as_occupied_free_and_unknown() {
        let occupancy = |p: u8| (255.0 - f64::from(p)) / 255.0;
        assert!(occupancy(OCCUPIED) > OCCUPIED_THRESH);
        assert!(occupancy(FREE) < FREE_THRESH);
        let grey = occupancy(UNKNOWN);
        assert!(grey > FREE_THRESH && grey < OCCUPIED_THRESH);
    }
}
