//! The message definitions a bag carries for the types this crate writes,
//! in rosbag2's `ros2msg` encoding: the type's own `.msg` text first, then
//! every type it uses, each after a line of 80 `=` and `MSG: pkg/msg/Type`
//! (rosbag2's "complete message definition"). A reader that knows none of
//! these types can decode the messages from these texts alone.
//!
//! The texts are the fields of the ROS 2 (Humble to Rolling) definitions,
//! comments left out and field types written in full (`pkg/Type`).
//!
//! Also the QoS profiles rosbag2 stores with each topic
//! ([`offered_qos_profiles`]).

/// The `.msg` text of every type used, by full name.
const DEFINITIONS: &[(&str, &str)] = &[
    ("builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n"),
    (
        "std_msgs/msg/Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n",
    ),
    (
        "sensor_msgs/msg/LaserScan",
        "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\n\
         float32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\n\
         float32[] ranges\nfloat32[] intensities\n",
    ),
    (
        "sensor_msgs/msg/PointField",
        "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\n\
         uint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\n\
         string name\nuint32 offset\nuint8 datatype\nuint32 count\n",
    ),
    (
        "sensor_msgs/msg/PointCloud2",
        "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\n\
         bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
    ),
    (
        "geometry_msgs/msg/Vector3",
        "float64 x\nfloat64 y\nfloat64 z\n",
    ),
    (
        "geometry_msgs/msg/Point",
        "float64 x\nfloat64 y\nfloat64 z\n",
    ),
    (
        "geometry_msgs/msg/Quaternion",
        "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
    ),
    (
        "geometry_msgs/msg/Transform",
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    ),
    (
        "geometry_msgs/msg/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
    ),
    (
        "tf2_msgs/msg/TFMessage",
        "geometry_msgs/TransformStamped[] transforms\n",
    ),
    (
        "geometry_msgs/msg/Pose",
        "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
    ),
    (
        "geometry_msgs/msg/PoseWithCovariance",
        "geometry_msgs/Pose pose\nfloat64[36] covariance\n",
    ),
    (
        "geometry_msgs/msg/Twist",
        "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
    ),
    (
        "geometry_msgs/msg/TwistWithCovariance",
        "geometry_msgs/Twist twist\nfloat64[36] covariance\n",
    ),
    (
        "nav_msgs/msg/Odometry",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n\
         geometry_msgs/TwistWithCovariance twist\n",
    ),
    (
        "nav_msgs/msg/MapMetaData",
        "builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\n\
         geometry_msgs/Pose origin\n",
    ),
    (
        "nav_msgs/msg/OccupancyGrid",
        "std_msgs/Header header\nnav_msgs/MapMetaData info\nint8[] data\n",
    ),
    (
        "std_msgs/msg/MultiArrayDimension",
        "string label\nuint32 size\nuint32 stride\n",
    ),
    (
        "std_msgs/msg/MultiArrayLayout",
        "std_msgs/MultiArrayDimension[] dim\nuint32 data_offset\n",
    ),
    (
        "std_msgs/msg/Float32MultiArray",
        "std_msgs/MultiArrayLayout layout\nfloat32[] data\n",
    ),
    (
        "grid_map_msgs/msg/GridMapInfo",
        "float64 resolution\nfloat64 length_x\nfloat64 length_y\ngeometry_msgs/Pose pose\n",
    ),
    (
        "grid_map_msgs/msg/GridMap",
        "std_msgs/Header header\ngrid_map_msgs/GridMapInfo info\nstring[] layers\n\
         string[] basic_layers\nstd_msgs/Float32MultiArray[] data\nuint16 outer_start_index\n\
         uint16 inner_start_index\n",
    ),
];

/// `sensor_msgs/msg/PointCloud2`.
pub const POINT_CLOUD2: &str = "sensor_msgs/msg/PointCloud2";
/// `nav_msgs/msg/OccupancyGrid`.
pub const OCCUPANCY_GRID: &str = "nav_msgs/msg/OccupancyGrid";
/// `grid_map_msgs/msg/GridMap`.
pub const GRID_MAP: &str = "grid_map_msgs/msg/GridMap";

/// The `.msg` text of one type (`pkg/msg/Type`), if it is one of these.
pub fn own_definition(type_name: &str) -> Option<&'static str> {
    DEFINITIONS
        .iter()
        .find(|(name, _)| *name == type_name)
        .map(|(_, text)| *text)
}

/// The full names of the types a `.msg` text's fields use (`pkg/Type` →
/// `pkg/msg/Type`), in the order they appear; primitives left out.
fn field_types(text: &str) -> impl Iterator<Item = String> + '_ {
    text.lines()
        .filter_map(|line| line.split_whitespace().next())
        .filter(|ty| !ty.contains('='))
        .filter_map(|ty| {
            let ty = ty.split('[').next().unwrap_or(ty);
            let (pkg, name) = ty.split_once('/')?;
            Some(format!("{pkg}/msg/{name}"))
        })
}

/// The complete `ros2msg` definition of `type_name` (`pkg/msg/Type`): its
/// own text, then each type it uses, directly or not, once; `None` when it
/// is not one of the types this crate writes.
pub fn definition(type_name: &str) -> Option<String> {
    let mut out = own_definition(type_name)?.to_string();
    let mut done = vec![type_name.to_string()];
    let mut todo: Vec<String> = field_types(own_definition(type_name)?).collect();
    todo.reverse();
    while let Some(ty) = todo.pop() {
        if done.contains(&ty) {
            continue;
        }
        let text = own_definition(&ty)?;
        out.push_str(&"=".repeat(80));
        out.push_str("\nMSG: ");
        out.push_str(&ty);
        out.push('\n');
        out.push_str(text);
        let mut uses: Vec<String> = field_types(text).collect();
        uses.reverse();
        todo.extend(uses);
        done.push(ty);
    }
    Some(out)
}

/// How long a topic's messages are kept for late subscribers.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Durability {
    /// Only live messages (sensor data).
    Volatile,
    /// The last message is kept for late subscribers (`/tf_static`, `/map`).
    TransientLocal,
}

/// The `offered_qos_profiles` rosbag2 stores for a topic: one reliable
/// publisher with the given durability, the other policies at their
/// defaults (infinite deadline, lifespan and lease), as YAML.
pub fn offered_qos_profiles(durability: Durability) -> String {
    let durability = match durability {
        Durability::TransientLocal => 1,
        Durability::Volatile => 2,
    };
    let infinite = "\n    sec: 9223372036\n    nsec: 854775807";
    format!(
        "- history: 3\n  depth: 0\n  reliability: 1\n  durability: {durability}\n  \
         deadline:{infinite}\n  lifespan:{infinite}\n  liveliness: 1\n  \
         liveliness_lease_duration:{infinite}\n  avoid_ros_namespace_conventions: false"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_definition_lists_each_type_it_uses_once_after_itself() {
        let text = definition("nav_msgs/msg/Odometry").unwrap();
        assert!(text.starts_with("std_msgs/Header header\n"));
        for ty in [
            "std_msgs/msg/Header",
            "builtin_interfaces/msg/Time",
            "geometry_msgs/msg/PoseWithCovariance",
            "geometry_msgs/msg/Pose",
            "geometry_msgs/msg/Point",
            "geometry_msgs/msg/Quaternion",
            "geometry_msgs/msg/TwistWithCovariance",
            "geometry_msgs/msg/Twist",
            "geometry_msgs/msg/Vector3",
        ] {
            let section = format!("{}\nMSG: {ty}\n", "=".repeat(80));
            assert_eq!(text.matches(&section).count(), 1, "{ty} in\n{text}");
        }
        assert_eq!(text.matches("MSG: ").count(), 9);
    }

    #[test]
    fn every_type_used_has_a_definition() {
        for (name, text) in DEFINITIONS {
            for ty in field_types(text) {
                assert!(own_definition(&ty).is_some(), "{name} uses {ty}");
            }
            assert!(definition(name).is_some(), "{name}");
        }
        assert!(definition("sensor_msgs/msg/Image").is_none());
    }

    #[test]
    fn constants_are_not_taken_for_fields_of_another_type() {
        let text = definition(POINT_CLOUD2).unwrap();
        assert_eq!(text.matches("MSG: ").count(), 3, "{text}");
    }
}
