//! A run as ROS 2 messages: the channels of the ROS 2 profile
//! ([`Ros2Topic`]) and the conversions of scans, poses and the map into
//! `ros2bag`'s messages.
//!
//! Frames follow REP 105: `odom` (the odometry's floor frame, where the map
//! is too) → `base_link` (the vehicle) → `laser` (the scanner, x along the
//! 90° beam).

use std::borrow::Cow;
use std::collections::BTreeMap;

use map::Grid;
use nalgebra::Isometry3;
use ros2bag::encode::{
    Float32MultiArrayMsg, GridMapInfoMsg, GridMapMsg, MapMetaDataMsg, MultiArrayDimensionMsg,
    OccupancyGridMsg, POINT_FIELD_FLOAT32, PointCloud2Msg, PointFieldMsg,
};
use ros2bag::geometry::{Quaternion, Transform, Vec3};
use ros2bag::msgs::{Header, LaserScanMsg, OdometryMsg, TransformStampedMsg, Twist};
use ros2bag::schema::{self, Durability};
use scan::{Mount, Pose2, Scan};

use crate::channels::ChannelSpec;
use crate::convert::{LASER_FRAME, POINT_STRIDE, VEHICLE_FRAME, bearing_rad, laser_range};

/// The fixed frame of the ROS 2 profile: the odometry's (REP 105).
pub const ODOM_FRAME: &str = "odom";

/// The layers of `/elevation`, in order: metres (NaN unknown) but for
/// `class` ([`crate::CLASS_CODES`]) and `cost` (0..=254).
pub const ELEVATION_LAYERS: [&str; 7] = [
    "elevation",
    "min",
    "max",
    "confidence",
    "clearance",
    "class",
    "cost",
];

/// One channel of the ROS 2 profile.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Ros2Topic {
    /// `/scan`: `sensor_msgs/msg/LaserScan` in frame `laser`.
    Scan,
    /// `/points`: `sensor_msgs/msg/PointCloud2` of the returns in `odom`.
    Points,
    /// `/tf`: `odom` → `base_link`, with every scan.
    Tf,
    /// `/tf_static`: `base_link` → `laser` (the mount), once.
    TfStatic,
    /// `/odom`: `nav_msgs/msg/Odometry`, with every scan.
    Odom,
    /// `/map`: `nav_msgs/msg/OccupancyGrid` of traversability.
    Map,
    /// `/elevation`: `grid_map_msgs/msg/GridMap` of the map's layers.
    Elevation,
}

impl Ros2Topic {
    /// The topic's name.
    pub fn name(self) -> &'static str {
        match self {
            Ros2Topic::Scan => "/scan",
            Ros2Topic::Points => "/points",
            Ros2Topic::Tf => "/tf",
            Ros2Topic::TfStatic => "/tf_static",
            Ros2Topic::Odom => "/odom",
            Ros2Topic::Map => "/map",
            Ros2Topic::Elevation => "/elevation",
        }
    }

    /// The message type.
    pub fn type_name(self) -> &'static str {
        match self {
            Ros2Topic::Scan => ros2bag::msgs::LASER_SCAN,
            Ros2Topic::Points => schema::POINT_CLOUD2,
            Ros2Topic::Tf | Ros2Topic::TfStatic => ros2bag::msgs::TF_MESSAGE,
            Ros2Topic::Odom => ros2bag::msgs::ODOMETRY,
            Ros2Topic::Map => schema::OCCUPANCY_GRID,
            Ros2Topic::Elevation => schema::GRID_MAP,
        }
    }

    /// Transient local for what a late subscriber needs (the mount, the
    /// map), volatile for the rest, as ROS publishers offer them.
    pub fn durability(self) -> Durability {
        match self {
            Ros2Topic::TfStatic | Ros2Topic::Map => Durability::TransientLocal,
            _ => Durability::Volatile,
        }
    }

    /// The channel as the file describes it: the complete `ros2msg`
    /// definition, CDR, and the QoS rosbag2 looks for in the metadata.
    pub fn spec(self) -> ChannelSpec {
        let definition = schema::definition(self.type_name()).unwrap_or_default();
        ChannelSpec {
            topic: self.name(),
            schema_name: self.type_name().to_string(),
            schema_encoding: "ros2msg".into(),
            schema_data: Cow::Owned(definition.into_bytes()),
            message_encoding: "cdr".into(),
            metadata: BTreeMap::from([(
                "offered_qos_profiles".to_string(),
                schema::offered_qos_profiles(self.durability()),
            )]),
        }
    }
}

fn header(t_s: f64, frame: &str) -> Header {
    Header {
        stamp_s: t_s,
        frame_id: frame.to_string(),
    }
}

fn transform_of(iso: &Isometry3<f64>) -> Transform {
    let (t, q) = (iso.translation.vector, iso.rotation);
    Transform {
        translation: Vec3 {
            x: t.x,
            y: t.y,
            z: t.z,
        },
        rotation: Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        },
    }
}

fn pose_transform(pose: &Pose2) -> Transform {
    transform_of(&pose.to_isometry3())
}

/// `base_link` → `laser`: the mount, for `/tf_static`.
pub fn mount_transform(mount: &Mount, t_s: f64) -> TransformStampedMsg {
    TransformStampedMsg {
        header: header(t_s, VEHICLE_FRAME),
        child_frame_id: LASER_FRAME.to_string(),
        transform: transform_of(&mount.sensor_to_vehicle()),
    }
}

/// `odom` → `base_link` at the scan's start, for `/tf`.
pub fn vehicle_transform(scan: &Scan) -> TransformStampedMsg {
    TransformStampedMsg {
        header: header(scan.t_s, ODOM_FRAME),
        child_frame_id: VEHICLE_FRAME.to_string(),
        transform: pose_transform(&scan.motion.pose_at(scan.t_s)),
    }
}

/// The vehicle's odometry at the scan's start, with the velocity of its
/// motion over the scan in the vehicle's own axes (zero when the motion
/// spans no time).
pub fn odometry(scan: &Scan) -> OdometryMsg {
    let (start, end) = (scan.motion.start, scan.motion.end);
    let dt = end.t_s - start.t_s;
    let mut twist = Twist::default();
    if dt > 1e-9 && dt.is_finite() {
        let (dx, dy) = (end.pose.x - start.pose.x, end.pose.y - start.pose.y);
        let (s, c) = start.pose.yaw.sin_cos();
        twist.linear.x = (c * dx + s * dy) / dt;
        twist.linear.y = (-s * dx + c * dy) / dt;
        twist.angular.z = scan::wrap_angle(end.pose.yaw - start.pose.yaw) / dt;
    }
    OdometryMsg {
        header: header(scan.t_s, ODOM_FRAME),
        child_frame_id: VEHICLE_FRAME.to_string(),
        pose: pose_transform(&scan.motion.pose_at(scan.t_s)),
        twist,
    }
}

/// The scan as a LaserScan in `laser`, stamped at its start: bearings as
/// in the Foxglove profile (α − 90°), ranges `+inf` for no echo and NaN
/// for dazzled or invalid values (REP 117), `range_max` the units' longest
/// range, `time_increment` the mean step between the beams' times (exact
/// for a 1° scan; the interlaced turns of a finer one are averaged) and
/// `scan_time` the scan's own duration.
pub fn laser_scan(scan: &Scan) -> LaserScanMsg {
    let n = scan.beams.len();
    let (first, last) = match (scan.beams.first(), scan.beams.last()) {
        (Some(a), Some(b)) => (*a, *b),
        _ => return LaserScanMsg::default(),
    };
    let steps = (n.max(2) - 1) as f64;
    let span = |a: f64, b: f64| if n > 1 { (b - a) / steps } else { 0.0 };
    let (t_min, t_max) = scan.beams.iter().fold((f64::MAX, f64::MIN), |(lo, hi), b| {
        (lo.min(b.t_s), hi.max(b.t_s))
    });
    LaserScanMsg {
        header: header(scan.t_s, LASER_FRAME),
        angle_min: bearing_rad(first.angle_rad) as f32,
        angle_max: bearing_rad(last.angle_rad) as f32,
        angle_increment: span(first.angle_rad, last.angle_rad) as f32,
        time_increment: span(t_min, t_max) as f32,
        scan_time: scan.variant.scan_duration_s() as f32,
        range_min: 0.0,
        range_max: scan.units.max_range_m() as f32,
        ranges: scan
            .beams
            .iter()
            .map(|b| laser_range(b.reading) as f32)
            .collect(),
        intensities: Vec::new(),
    }
}

/// The scan's returns in `odom` as a PointCloud2 (fields `x y z range`,
/// FLOAT32, one row), each beam placed from the pose at its own time as
/// in the Foxglove profile's `/points`.
pub fn point_cloud2(scan: &Scan, mount: &Mount) -> PointCloud2Msg {
    let data = crate::convert::point_data(scan, mount);
    let width = (data.len() / POINT_STRIDE) as u32;
    let field = |name: &str, offset: u32| PointFieldMsg {
        name: name.to_string(),
        offset,
        datatype: POINT_FIELD_FLOAT32,
        count: 1,
    };
    PointCloud2Msg {
        header: header(scan.t_s, ODOM_FRAME),
        height: 1,
        width,
        fields: vec![
            field("x", 0),
            field("y", 4),
            field("z", 8),
            field("range", 12),
        ],
        is_bigendian: false,
        point_step: POINT_STRIDE as u32,
        row_step: width * POINT_STRIDE as u32,
        data,
        is_dense: true,
    }
}

/// The map's window at one time as the ROS 2 profile writes it: what the
/// run's thread copies out of the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Ros2Map {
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
    /// Occupancy row by row from the lowest y: 100 a cell the robot must
    /// not enter, 0 another known cell, −1 unknown (what `map_server`
    /// reads from the exported image in its trinary mode).
    pub occupancy: Vec<i8>,
    /// The layers of [`ELEVATION_LAYERS`], each row by row from the lowest y.
    pub layers: Vec<Vec<f32>>,
}

impl Ros2Map {
    /// Copies the grid's window.
    pub fn of(grid: &Grid, t_s: f64) -> Ros2Map {
        let window = grid.window();
        let cells = window.width * window.height;
        let mut occupancy = Vec::with_capacity(cells);
        let mut layers = vec![Vec::with_capacity(cells); ELEVATION_LAYERS.len()];
        for (_, cell) in grid.cells() {
            occupancy.push(match (cell.is_known(), cell.is_lethal()) {
                (false, _) => -1,
                (true, true) => 100,
                (true, false) => 0,
            });
            let values = [
                cell.elevation_mean_m,
                cell.elevation_min_m,
                cell.elevation_max_m,
                cell.confidence,
                cell.clearance_m,
                f32::from(crate::grid::class_code(cell.class)),
                f32::from(cell.cost),
            ];
            for (layer, v) in layers.iter_mut().zip(values) {
                layer.push(v);
            }
        }
        Ros2Map {
            t_s,
            resolution_m: grid.resolution_m(),
            min_cell: (window.min.x, window.min.y),
            columns: window.width,
            rows: window.height,
            occupancy,
            layers,
        }
    }

    fn corner_m(&self) -> (f64, f64) {
        let res = self.resolution_m;
        (self.min_cell.0 as f64 * res, self.min_cell.1 as f64 * res)
    }

    /// The traversability as an OccupancyGrid in `odom`: its origin the
    /// window's lowest corner, yaw 0.
    pub fn occupancy_grid(&self) -> OccupancyGridMsg {
        let (x, y) = self.corner_m();
        OccupancyGridMsg {
            header: header(self.t_s, ODOM_FRAME),
            info: MapMetaDataMsg {
                map_load_time_s: self.t_s,
                resolution: self.resolution_m as f32,
                width: self.columns as u32,
                height: self.rows as u32,
                origin: Transform {
                    translation: Vec3 { x, y, z: 0.0 },
                    rotation: Quaternion::IDENTITY,
                },
            },
            data: self.occupancy.clone(),
        }
    }

    /// The layers as a GridMap in `odom`, in grid_map's storage: each
    /// layer a column-major matrix of `columns` rows (along x) and `rows`
    /// columns (along y), index (0, 0) the cell at the highest x and y.
    pub fn grid_map(&self) -> GridMapMsg {
        let res = self.resolution_m;
        let (x0, y0) = self.corner_m();
        let (length_x, length_y) = (self.columns as f64 * res, self.rows as f64 * res);
        let (size_x, size_y) = (self.columns, self.rows);
        let data = self
            .layers
            .iter()
            .map(|layer| {
                let mut m = Vec::with_capacity(layer.len());
                for j in 0..size_y {
                    let row = size_y - 1 - j;
                    for i in 0..size_x {
                        m.push(layer[row * size_x + (size_x - 1 - i)]);
                    }
                }
                Float32MultiArrayMsg {
                    dim: vec![
                        MultiArrayDimensionMsg {
                            label: "column_index".into(),
                            size: size_y as u32,
                            stride: (size_x * size_y) as u32,
                        },
                        MultiArrayDimensionMsg {
                            label: "row_index".into(),
                            size: size_x as u32,
                            stride: size_x as u32,
                        },
                    ],
                    data_offset: 0,
                    data: m,
                }
            })
            .collect();
        GridMapMsg {
            header: header(self.t_s, ODOM_FRAME),
            info: GridMapInfoMsg {
                resolution: res,
                length_x,
                length_y,
                pose: Transform {
                    translation: Vec3 {
                        x: x0 + length_x / 2.0,
                        y: y0 + length_y / 2.0,
                        z: 0.0,
                    },
                    rotation: Quaternion::IDENTITY,
                },
            },
            layers: ELEVATION_LAYERS.iter().map(|s| s.to_string()).collect(),
            basic_layers: vec!["elevation".into()],
            data,
            outer_start_index: 0,
            inner_start_index: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small_map() -> Ros2Map {
        // 3 columns (x), 2 rows (y); cell value = 10·row + column.
        let layer: Vec<f32> = (0..2)
            .flat_map(|r| (0..3).map(move |c| (10 * r + c) as f32))
            .collect();
        Ros2Map {
            t_s: 1.0,
            resolution_m: 0.5,
            min_cell: (-2, 4),
            columns: 3,
            rows: 2,
            occupancy: vec![0, 100, -1, 0, 0, 0],
            layers: vec![layer; ELEVATION_LAYERS.len()],
        }
    }

    #[test]
    fn grid_map_index_0_0_is_the_cell_at_the_highest_x_and_y() {
        let m = small_map().grid_map();
        let data = &m.data[0].data;
        // Column-major, 3 rows (x) per column (y): (i, j) at j·3 + i is the
        // cell at column 2 − i, row 1 − j.
        assert_eq!(data, &[12.0, 11.0, 10.0, 2.0, 1.0, 0.0]);
        assert_eq!(m.info.length_x, 1.5);
        assert_eq!(m.info.length_y, 1.0);
        // Corner (−1, 2) m; centre half the lengths further.
        assert_eq!(m.info.pose.translation.x, -0.25);
        assert_eq!(m.info.pose.translation.y, 2.5);
        assert_eq!(m.data[0].dim[0].label, "column_index");
        assert_eq!(m.data[0].dim[0].size, 2);
        assert_eq!(m.data[0].dim[1].size, 3);
    }

    #[test]
    fn the_occupancy_grid_starts_at_the_lowest_corner() {
        let g = small_map().occupancy_grid();
        assert_eq!((g.info.width, g.info.height), (3, 2));
        assert_eq!(g.info.origin.translation.x, -1.0);
        assert_eq!(g.info.origin.translation.y, 2.0);
        assert_eq!(g.data, [0, 100, -1, 0, 0, 0]);
    }

    #[test]
    fn odometry_twist_is_in_the_vehicle_axes() {
        let mut scan = Scan::with_variant(scan::Variant::FOV180_RES1, scan::Units::Mm);
        scan.motion.start.pose = Pose2::new(1.0, 1.0, std::f64::consts::FRAC_PI_2);
        scan.motion.end = scan::StampedPose {
            t_s: 0.5,
            pose: Pose2::new(1.0, 1.5, std::f64::consts::FRAC_PI_2 + 0.1),
        };
        let odom = odometry(&scan);
        // Moving along +y while facing +y: 1 m/s straight ahead.
        assert!((odom.twist.linear.x - 1.0).abs() < 1e-12);
        assert!(odom.twist.linear.y.abs() < 1e-12);
        assert!((odom.twist.angular.z - 0.2).abs() < 1e-12);
    }
}
