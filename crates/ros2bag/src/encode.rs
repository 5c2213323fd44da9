//! The ROS 2 messages this crate writes, encoded to CDR ([`CdrWriter`]):
//! `sensor_msgs/msg/LaserScan`, `sensor_msgs/msg/PointCloud2`,
//! `tf2_msgs/msg/TFMessage`, `nav_msgs/msg/Odometry`,
//! `nav_msgs/msg/OccupancyGrid` and `grid_map_msgs/msg/GridMap`. Each
//! message's fields are written in the order of its definition in
//! [`crate::schema`].

use crate::cdr::CdrWriter;
use crate::geometry::{Quaternion, Transform, Vec3};
use crate::msgs::{Header, LaserScanMsg, OdometryMsg, TransformStampedMsg};

/// A time in seconds as `builtin_interfaces/Time`: whole seconds (the
/// floor, so a negative time has a positive `nanosec`) and nanoseconds,
/// rounded to the nearest nanosecond. Seconds outside `int32` are clamped;
/// NaN is 0.
pub fn stamp(t_s: f64) -> (i32, u32) {
    let ns = if t_s.is_finite() {
        (t_s * 1e9).round()
    } else {
        0.0
    };
    let sec = (ns / 1e9).floor();
    let nanosec = (ns - sec * 1e9).clamp(0.0, 999_999_999.0);
    let sec = sec.clamp(f64::from(i32::MIN), f64::from(i32::MAX));
    (sec as i32, nanosec as u32)
}

fn time(w: &mut CdrWriter, t_s: f64) {
    let (sec, nanosec) = stamp(t_s);
    w.i32(sec).u32(nanosec);
}

fn header(w: &mut CdrWriter, h: &Header) {
    time(w, h.stamp_s);
    w.string(&h.frame_id);
}

fn vector3(w: &mut CdrWriter, v: Vec3) {
    w.f64(v.x).f64(v.y).f64(v.z);
}

fn quaternion(w: &mut CdrWriter, q: Quaternion) {
    w.f64(q.x).f64(q.y).f64(q.z).f64(q.w);
}

/// A `geometry_msgs/Pose` (or `Transform`: the same fields).
fn pose(w: &mut CdrWriter, t: &Transform) {
    vector3(w, t.translation);
    quaternion(w, t.rotation);
}

fn unknown_covariance(w: &mut CdrWriter) {
    for _ in 0..36 {
        w.f64(0.0);
    }
}

impl LaserScanMsg {
    /// The message as CDR.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::with_capacity(64 + 4 * (self.ranges.len() + self.intensities.len()));
        header(&mut w, &self.header);
        for v in [
            self.angle_min,
            self.angle_max,
            self.angle_increment,
            self.time_increment,
            self.scan_time,
            self.range_min,
            self.range_max,
        ] {
            w.f32(v);
        }
        w.f32_sequence(&self.ranges).f32_sequence(&self.intensities);
        w.into_bytes()
    }
}

impl OdometryMsg {
    /// The message as CDR, with covariances of zeros (not known).
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::with_capacity(720);
        header(&mut w, &self.header);
        w.string(&self.child_frame_id);
        pose(&mut w, &self.pose);
        unknown_covariance(&mut w);
        vector3(&mut w, self.twist.linear);
        vector3(&mut w, self.twist.angular);
        unknown_covariance(&mut w);
        w.into_bytes()
    }
}

/// A `tf2_msgs/msg/TFMessage` of `transforms` as CDR.
pub fn encode_tf_message(transforms: &[TransformStampedMsg]) -> Vec<u8> {
    let mut w = CdrWriter::with_capacity(16 + 112 * transforms.len());
    w.len(transforms.len());
    for t in transforms {
        header(&mut w, &t.header);
        w.string(&t.child_frame_id);
        pose(&mut w, &t.transform);
    }
    w.into_bytes()
}

/// `sensor_msgs/msg/PointField`'s `datatype` of a 32-bit float.
pub const POINT_FIELD_FLOAT32: u8 = 7;

/// `sensor_msgs/msg/PointField`: one field of a point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointFieldMsg {
    /// Its name, e.g. `x`.
    pub name: String,
    /// Its offset in the point, bytes.
    pub offset: u32,
    /// Its type, e.g. [`POINT_FIELD_FLOAT32`].
    pub datatype: u8,
    /// How many values.
    pub count: u32,
}

/// `sensor_msgs/msg/PointCloud2`.
#[derive(Clone, Debug, PartialEq)]
pub struct PointCloud2Msg {
    /// The stamp and the frame the points are in.
    pub header: Header,
    /// Rows (1 for an unordered cloud).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// The fields of a point.
    pub fields: Vec<PointFieldMsg>,
    /// False: little-endian.
    pub is_bigendian: bool,
    /// Bytes per point.
    pub point_step: u32,
    /// Bytes per row.
    pub row_step: u32,
    /// The points.
    pub data: Vec<u8>,
    /// True when no point is invalid (NaN).
    pub is_dense: bool,
}

impl PointCloud2Msg {
    /// The message as CDR.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::with_capacity(128 + self.data.len());
        header(&mut w, &self.header);
        w.u32(self.height).u32(self.width).len(self.fields.len());
        for f in &self.fields {
            w.string(&f.name).u32(f.offset).u8(f.datatype).u32(f.count);
        }
        w.bool(self.is_bigendian)
            .u32(self.point_step)
            .u32(self.row_step)
            .byte_sequence(&self.data)
            .bool(self.is_dense);
        w.into_bytes()
    }
}

/// `nav_msgs/msg/MapMetaData`.
#[derive(Clone, Debug, PartialEq)]
pub struct MapMetaDataMsg {
    /// When the map was made, seconds.
    pub map_load_time_s: f64,
    /// The side of a cell, metres.
    pub resolution: f32,
    /// Cells along x.
    pub width: u32,
    /// Cells along y.
    pub height: u32,
    /// The pose of cell (0, 0)'s outer corner in the header's frame.
    pub origin: Transform,
}

/// `nav_msgs/msg/OccupancyGrid`: row-major from cell (0, 0), each cell
/// 0..=100 (the probability of occupied, percent) or −1 (unknown).
#[derive(Clone, Debug, PartialEq)]
pub struct OccupancyGridMsg {
    /// The stamp and the frame the map is in.
    pub header: Header,
    /// Size, resolution and origin.
    pub info: MapMetaDataMsg,
    /// The cells.
    pub data: Vec<i8>,
}

impl OccupancyGridMsg {
    /// The message as CDR.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::with_capacity(128 + self.data.len());
        header(&mut w, &self.header);
        time(&mut w, self.info.map_load_time_s);
        w.f32(self.info.resolution)
            .u32(self.info.width)
            .u32(self.info.height);
        pose(&mut w, &self.info.origin);
        w.i8_sequence(&self.data);
        w.into_bytes()
    }
}

/// `std_msgs/msg/MultiArrayDimension`.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiArrayDimensionMsg {
    /// Its name, e.g. `column_index`.
    pub label: String,
    /// Elements along it.
    pub size: u32,
    /// Elements spanned by one step of the dimension above (see the message).
    pub stride: u32,
}

/// `std_msgs/msg/Float32MultiArray`.
#[derive(Clone, Debug, PartialEq)]
pub struct Float32MultiArrayMsg {
    /// The dimensions, outermost first.
    pub dim: Vec<MultiArrayDimensionMsg>,
    /// Elements before the first one.
    pub data_offset: u32,
    /// The elements.
    pub data: Vec<f32>,
}

/// `grid_map_msgs/msg/GridMapInfo`.
#[derive(Clone, Debug, PartialEq)]
pub struct GridMapInfoMsg {
    /// The side of a cell, metres.
    pub resolution: f64,
    /// The map's length along x, metres.
    pub length_x: f64,
    /// The map's length along y, metres.
    pub length_y: f64,
    /// The pose of the map's centre in the header's frame.
    pub pose: Transform,
}

/// `grid_map_msgs/msg/GridMap`: layers of equal size, each a column-major
/// matrix whose index (0, 0) is the cell at the map's highest x and y
/// (grid_map's convention).
#[derive(Clone, Debug, PartialEq)]
pub struct GridMapMsg {
    /// The stamp and the frame the map is in.
    pub header: Header,
    /// Size, resolution and pose.
    pub info: GridMapInfoMsg,
    /// The layers' names.
    pub layers: Vec<String>,
    /// The layers a cell must have a value in to be valid.
    pub basic_layers: Vec<String>,
    /// One matrix per layer, in the order of `layers`.
    pub data: Vec<Float32MultiArrayMsg>,
    /// The circular buffer's start row (0: not shifted).
    pub outer_start_index: u16,
    /// The circular buffer's start column.
    pub inner_start_index: u16,
}

impl GridMapMsg {
    /// The message as CDR.
    pub fn encode(&self) -> Vec<u8> {
        let cells: usize = self.data.iter().map(|d| d.data.len()).sum();
        let mut w = CdrWriter::with_capacity(256 + 4 * cells);
        header(&mut w, &self.header);
        w.f64(self.info.resolution)
            .f64(self.info.length_x)
            .f64(self.info.length_y);
        pose(&mut w, &self.info.pose);
        w.strings(&self.layers).strings(&self.basic_layers);
        w.len(self.data.len());
        for array in &self.data {
            w.len(array.dim.len());
            for d in &array.dim {
                w.string(&d.label).u32(d.size).u32(d.stride);
            }
            w.u32(array.data_offset).f32_sequence(&array.data);
        }
        w.u16(self.outer_start_index).u16(self.inner_start_index);
        w.into_bytes()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_split_into_whole_seconds_and_nanoseconds() {
        assert_eq!(stamp(12.5), (12, 500_000_000));
        assert_eq!(stamp(0.0), (0, 0));
        assert_eq!(stamp(-0.25), (-1, 750_000_000));
        assert_eq!(stamp(1.999_999_999_9), (2, 0));
        assert_eq!(stamp(f64::NAN), (0, 0));
        assert_eq!(stamp(1e12), (i32::MAX, 0));
    }

    #[test]
    fn odometry_round_trips_through_the_decoder() {
        let msg = OdometryMsg {
            header: Header {
                stamp_s: 3.25,
                frame_id: "odom".into(),
            },
            child_frame_id: "base_link".into(),
            pose: Transform {
                translation: Vec3 {
                    x: 1.0,
                    y: -2.0,
                    z: 0.0,
                },
                rotation: Quaternion::from_rpy(0.0, 0.0, 0.5),
            },
            twist: crate::msgs::Twist {
                linear: Vec3 {
                    x: 0.8,
                    y: 0.0,
                    z: 0.0,
                },
                angular: Vec3 {
                    x: 0.0,
                    y: 0.0,
                    z: 0.1,
                },
            },
        };
        let bytes = msg.encode();
        // Header 4 + stamp 8 + "odom" 9 → 21, pad 3, "base_link" 14 → 38,
        // pad to 44 (8-aligned after the header), 7 + 36 + 6 + 36 float64s.
        assert_eq!(bytes.len(), 44 + 8 * 85);
        assert_eq!(OdometryMsg::decode(&bytes).unwrap(), msg);
    }

    #[test]
    fn transforms_round_trip_through_the_decoder() {
        let t = |child: &str, x: f64| TransformStampedMsg {
            header: Header {
                stamp_s: 1.5,
                frame_id: "base_link".into(),
            },
            child_frame_id: child.into(),
            transform: Transform {
                translation: Vec3 { x, y: 0.0, z: 1.1 },
                rotation: Quaternion::from_rpy(0.0, 0.2, 0.0),
            },
        };
        let transforms = vec![t("laser", 0.3), t("rear_laser", -0.3)];
        let decoded = crate::msgs::decode_tf_message(&encode_tf_message(&transforms)).unwrap();
        assert_eq!(decoded, transforms);
    }
}
