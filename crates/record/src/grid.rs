//! The map's layers packed as a `foxglove.Grid`.
//!
//! One cell is [`CELL_STRIDE`] bytes, little-endian:
//!
//! | field        | offset | type    | meaning                                              |
//! |--------------|--------|---------|------------------------------------------------------|
//! | `elevation`  | 0      | FLOAT32 | weighted mean height of the cell's returns, m; NaN unknown |
//! | `min`        | 4      | FLOAT32 | lowest return, m; NaN unknown                        |
//! | `max`        | 8      | FLOAT32 | highest return, m; NaN unknown                       |
//! | `confidence` | 12     | FLOAT32 | confidence of what the class rests on, 0..=max       |
//! | `clearance`  | 16     | FLOAT32 | height of the lowest confident thing above the floor, m; +inf none |
//! | `class`      | 20     | UINT8   | [`CLASS_CODES`]                                      |
//! | `cost`       | 21     | UINT8   | 0 free, 1–253 low obstacle, 254 lethal, 255 unknown  |
//!
//! A run with an a priori map ([`map::Fusion`]) packs [`FUSED_CELL_STRIDE`]
//! bytes a cell, two more fields after these:
//!
//! | field        | offset | type    | meaning                                              |
//! |--------------|--------|---------|------------------------------------------------------|
//! | `prior`      | 22     | UINT8   | the prior's occupancy, per cent; 255 where it says nothing |
//! | `fused_cost` | 23     | UINT8   | the cost fused with the prior, as `cost`             |
//!
//! Rows run along world y, columns along world x (row-major, "y-major" as
//! Foxglove documents it): the cell of column `c`, row `r` is world cell
//! `(window.min.x + c, window.min.y + r)`, its bytes start at
//! `r · row_stride + c · cell_stride`, and the grid's pose puts its corner
//! (the corner of cell (0, 0) nearest the origin) at
//! `(window.min.x · res, window.min.y · res, 0)` in the world frame.

use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{Grid as FoxgloveGrid, PackedElementField, Vector2};
use map::{Class, Fusion, Grid};

use crate::convert::{identity_pose_at, timestamp};

/// Bytes per cell.
pub const CELL_STRIDE: usize = 22;

/// Bytes per cell with the prior's two fields.
pub const FUSED_CELL_STRIDE: usize = 24;

/// The codes of the `class` field.
pub const CLASS_CODES: &str = "0=unknown,1=floor,2=obstacle,3=overhang,4=drop_off";

/// The fields of one cell, as channel metadata.
pub(crate) const FIELDS_DOC: &str = "elevation:f32@0,min:f32@4,max:f32@8,confidence:f32@12,clearance:f32@16,class:u8@20,cost:u8@21 (metres; NaN unknown); with a prior also prior:u8@22 (per cent, 255 unknown),fused_cost:u8@23";

/// The code of a class in the `class` field.
pub fn class_code(class: Class) -> u8 {
    match class {
        Class::Unknown => 0,
        Class::Floor => 1,
        Class::Obstacle => 2,
        Class::Overhang => 3,
        Class::DropOff => 4,
    }
}

/// The grid's fields, in the order of the table above.
pub fn grid_fields() -> Vec<PackedElementField> {
    grid_fields_of(false)
}

/// The grid's fields, with the prior's two when `fused`.
pub fn grid_fields_of(fused: bool) -> Vec<PackedElementField> {
    let field = |name: &str, offset: u32, t: NumericType| PackedElementField {
        name: name.to_string(),
        offset,
        r#type: t as i32,
    };
    let mut fields = vec![
        field("elevation", 0, NumericType::Float32),
        field("min", 4, NumericType::Float32),
        field("max", 8, NumericType::Float32),
        field("confidence", 12, NumericType::Float32),
        field("clearance", 16, NumericType::Float32),
        field("class", 20, NumericType::Uint8),
        field("cost", 21, NumericType::Uint8),
    ];
    if fused {
        fields.push(field("prior", 22, NumericType::Uint8));
        fields.push(field("fused_cost", 23, NumericType::Uint8));
    }
    fields
}

/// The map's layers at one time, packed and ready to be written: what the
/// run's thread copies out of the mapper's grid (a few hundred kilobytes,
/// no allocation of the grid itself).
#[derive(Clone, Debug, PartialEq)]
pub struct MapSnapshot {
    /// When, seconds.
    pub t_s: f64,
    /// The side of a cell, metres.
    pub resolution_m: f64,
    /// The world cell of column 0, row 0.
    pub min_cell: (i64, i64),
    /// Columns (along x).
    pub columns: usize,
    /// Rows (along y).
    pub rows: usize,
    /// The packed cells, row by row.
    pub data: Vec<u8>,
    /// Whether each cell carries the prior's fields ([`FUSED_CELL_STRIDE`]).
    pub fused: bool,
}

impl MapSnapshot {
    /// Packs the grid's window.
    pub fn of(grid: &Grid, t_s: f64) -> MapSnapshot {
        MapSnapshot::of_fused(grid, None, t_s)
    }

    /// Packs the grid's window, with the prior's fields when `fusion` is given.
    pub fn of_fused(grid: &Grid, fusion: Option<&Fusion>, t_s: f64) -> MapSnapshot {
        let window = grid.window();
        let stride = if fusion.is_some() {
            FUSED_CELL_STRIDE
        } else {
            CELL_STRIDE
        };
        let res = grid.resolution_m();
        let mut data = vec![0u8; window.width * window.height * stride];
        for (out, (c, cell)) in data.chunks_exact_mut(stride).zip(grid.cells()) {
            out[0..4].copy_from_slice(&cell.elevation_mean_m.to_le_bytes());
            out[4..8].copy_from_slice(&cell.elevation_min_m.to_le_bytes());
            out[8..12].copy_from_slice(&cell.elevation_max_m.to_le_bytes());
            out[12..16].copy_from_slice(&cell.confidence.to_le_bytes());
            out[16..20].copy_from_slice(&cell.clearance_m.to_le_bytes());
            out[20] = class_code(cell.class);
            out[21] = cell.cost;
            if let Some(fusion) = fusion {
                let prior = fusion.prior_at(c, res);
                out[22] = prior.map_or(255, |p| (p * 100.0).round() as u8);
                out[23] = fusion.cost(Some(cell), prior);
            }
        }
        MapSnapshot {
            t_s,
            resolution_m: grid.resolution_m(),
            min_cell: (window.min.x, window.min.y),
            columns: window.width,
            rows: window.height,
            data,
            fused: fusion.is_some(),
        }
    }

    /// The Foxglove message.
    pub fn into_message(self) -> FoxgloveGrid {
        let res = self.resolution_m;
        let stride = if self.fused {
            FUSED_CELL_STRIDE
        } else {
            CELL_STRIDE
        };
        let corner = [
            self.min_cell.0 as f64 * res,
            self.min_cell.1 as f64 * res,
            0.0,
        ];
        FoxgloveGrid {
            timestamp: Some(timestamp(self.t_s)),
            frame_id: crate::convert::WORLD_FRAME.into(),
            pose: Some(identity_pose_at(corner)),
            column_count: u32::try_from(self.columns).unwrap_or(u32::MAX),
            cell_size: Some(Vector2 { x: res, y: res }),
            row_stride: u32::try_from(self.columns * stride).unwrap_or(u32::MAX),
            cell_stride: stride as u32,
            fields: grid_fields_of(self.fused),
            data: foxglove::bytes::Bytes::from(self.data),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fields_tile_the_cell_without_overlap() {
        let size = |t: i32| {
            if t == NumericType::Float32 as i32 {
                4
            } else {
                1
            }
        };
        for (fused, stride) in [(false, CELL_STRIDE), (true, FUSED_CELL_STRIDE)] {
            let mut end = 0;
            for f in grid_fields_of(fused) {
                assert_eq!(f.offset, end, "{}", f.name);
                end += size(f.r#type);
            }
            assert_eq!(end as usize, stride);
        }
    }

    #[test]
    fn class_codes_match_the_documented_table() {
        let table: Vec<(u8, &str)> = CLASS_CODES
            .split(',')
            .map(|kv| {
                let (k, v) = kv.split_once('=').unwrap();
                (k.parse().unwrap(), v)
            })
            .collect();
        let classes = [
            (Class::Unknown, "unknown"),
            (Class::Floor, "floor"),
            (Class::Obstacle, "obstacle"),
            (Class::Overhang, "overhang"),
            (Class::DropOff, "drop_off"),
        ];
        for (class, name) in classes {
            assert!(table.contains(&(class_code(class), name)), "{name}");
        }
    }
}
