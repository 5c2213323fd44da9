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
//! A run with an a priori map ([`map::Fusion`]) adds two fields after
//! these, and a run with a type layer ([`map::types::TypeLayer`]) three
//! after those (each block at the next offset; the message's `fields`
//! say where):
//!
//! | field             | type  | meaning                                              |
//! |-------------------|-------|------------------------------------------------------|
//! | `prior`           | UINT8 | the prior's occupancy, per cent; 255 where it says nothing |
//! | `fused_cost`      | UINT8 | the cost fused with the prior, as `cost`             |
//! | `type`            | UINT8 | the leading object type, [`TYPE_CODES`]; 255 none    |
//! | `type_confidence` | UINT8 | its confidence, per cent of the layer's maximum      |
//! | `type_cost`       | UINT8 | the cost from height and type confidence ([`map::type_cost`]), as `cost` |
//!
//! Rows run along world y, columns along world x (row-major, "y-major" as
//! Foxglove documents it): the cell of column `c`, row `r` is world cell
//! `(window.min.x + c, window.min.y + r)`, its bytes start at
//! `r · row_stride + c · cell_stride`, and the grid's pose puts its corner
//! (the corner of cell (0, 0) nearest the origin) at
//! `(window.min.x · res, window.min.y · res, 0)` in the world frame.

use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{Grid as FoxgloveGrid, PackedElementField, Vector2};
use map::types::TypeLayer;
use map::{Class, Fusion, Grid};

use crate::convert::{identity_pose_at, timestamp};

/// Bytes per cell.
pub const CELL_STRIDE: usize = 22;

/// Bytes per cell with the prior's two fields.
pub const FUSED_CELL_STRIDE: usize = 24;

/// The codes of the `type` field: each type's place in
/// [`map::types::ObjectType::ALL`].
pub const TYPE_CODES: &str = "0=floor,1=wall,2=table,3=wall_overhang,4=pole,5=low_obstacle,6=moving,7=drop_off,8=glass,9=other,255=none";

/// The map's optional layers packed beside its own: the prior fused with
/// it, the type layer.
#[derive(Copy, Clone, Default)]
pub struct ExtraLayers<'a> {
    /// The a priori map and its weight.
    pub fusion: Option<&'a Fusion>,
    /// The type layer.
    pub types: Option<&'a TypeLayer>,
}

/// Where a cell's optional fields lie: (prior's offset, types' offset, stride).
fn layout(fused: bool, typed: bool) -> (Option<usize>, Option<usize>, usize) {
    let prior_at = fused.then_some(CELL_STRIDE);
    let types_at = typed.then_some(CELL_STRIDE + if fused { 2 } else { 0 });
    let stride = CELL_STRIDE + 2 * usize::from(fused) + 3 * usize::from(typed);
    (prior_at, types_at, stride)
}

/// The codes of the `class` field.
pub const CLASS_CODES: &str = "0=unknown,1=floor,2=obstacle,3=overhang,4=drop_off";

/// The fields of one cell, as channel metadata.
pub(crate) const FIELDS_DOC: &str = "elevation:f32@0,min:f32@4,max:f32@8,confidence:f32@12,clearance:f32@16,class:u8@20,cost:u8@21 (metres; NaN unknown); with a prior also prior:u8 (per cent, 255 unknown),fused_cost:u8, with a type layer type:u8,type_confidence:u8 (per cent),type_cost:u8 after them (see the message's fields)";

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

/// A cell's `type`, `type_confidence` and `type_cost`.
fn type_fields(cell: &map::Cell, types: &TypeLayer, c: map::CellIndex) -> [u8; 3] {
    let typed = types.get(c);
    let max = types.model().max_confidence.max(1e-6);
    let (code, confidence) = typed
        .as_ref()
        .and_then(|t| t.leading.map(|l| (l.index() as u8, t.confidence)))
        .map_or((255, 0), |(code, conf)| {
            (code, (100.0 * conf / max).round().clamp(0.0, 100.0) as u8)
        });
    let cost = map::type_cost::type_cost(cell, typed.as_ref(), types.model());
    [code, confidence, cost]
}

/// The grid's fields, in the order of the table above.
pub fn grid_fields() -> Vec<PackedElementField> {
    grid_fields_of(false, false)
}

/// The grid's fields, with the prior's two when `fused` and the type
/// layer's three when `typed`.
pub fn grid_fields_of(fused: bool, typed: bool) -> Vec<PackedElementField> {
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
    let (prior_at, types_at, _) = layout(fused, typed);
    if let Some(at) = prior_at {
        fields.push(field("prior", at as u32, NumericType::Uint8));
        fields.push(field("fused_cost", at as u32 + 1, NumericType::Uint8));
    }
    if let Some(at) = types_at {
        for (k, name) in ["type", "type_confidence", "type_cost"].iter().enumerate() {
            fields.push(field(name, (at + k) as u32, NumericType::Uint8));
        }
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
    /// Whether each cell carries the prior's fields.
    pub fused: bool,
    /// Whether each cell carries the type layer's fields.
    pub typed: bool,
}

impl MapSnapshot {
    /// Packs the grid's window.
    pub fn of(grid: &Grid, t_s: f64) -> MapSnapshot {
        MapSnapshot::of_layers(grid, ExtraLayers::default(), t_s)
    }

    /// Packs the grid's window, with the fields of the `extra` layers given.
    pub fn of_layers(grid: &Grid, extra: ExtraLayers<'_>, t_s: f64) -> MapSnapshot {
        let window = grid.window();
        let (prior_at, types_at, stride) = layout(extra.fusion.is_some(), extra.types.is_some());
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
            if let (Some(at), Some(fusion)) = (prior_at, extra.fusion) {
                let prior = fusion.prior_at(c, res);
                out[at] = prior.map_or(255, |p| (p * 100.0).round() as u8);
                out[at + 1] = fusion.cost(Some(cell), prior);
            }
            if let (Some(at), Some(types)) = (types_at, extra.types) {
                out[at..at + 3].copy_from_slice(&type_fields(cell, types, c));
            }
        }
        MapSnapshot {
            t_s,
            resolution_m: grid.resolution_m(),
            min_cell: (window.min.x, window.min.y),
            columns: window.width,
            rows: window.height,
            data,
            fused: extra.fusion.is_some(),
            typed: extra.types.is_some(),
        }
    }

    /// The Foxglove message.
    pub fn into_message(self) -> FoxgloveGrid {
        let res = self.resolution_m;
        let (.., stride) = layout(self.fused, self.typed);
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
            fields: grid_fields_of(self.fused, self.typed),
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
        for (fused, typed, stride) in [
            (false, false, CELL_STRIDE),
            (true, false, FUSED_CELL_STRIDE),
            (false, true, CELL_STRIDE + 3),
            (true, true, FUSED_CELL_STRIDE + 3),
        ] {
            let mut end = 0;
            for f in grid_fields_of(fused, typed) {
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
