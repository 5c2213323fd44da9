//! The ROS 2 messages this crate reads, decoded from CDR, and those it
//! writes (see [`crate::encode`]).

use crate::cdr::{CdrError, CdrReader};
use crate::geometry::{Quaternion, Transform, Vec3};

/// `sensor_msgs/msg/LaserScan`.
pub const LASER_SCAN: &str = "sensor_msgs/msg/LaserScan";
/// `nav_msgs/msg/Odometry`.
pub const ODOMETRY: &str = "nav_msgs/msg/Odometry";
/// `tf2_msgs/msg/TFMessage`.
pub const TF_MESSAGE: &str = "tf2_msgs/msg/TFMessage";

/// `builtin_interfaces/Time` as seconds.
fn time_s(r: &mut CdrReader<'_>) -> Result<f64, CdrError> {
    let sec = r.i32("int32 stamp.sec")?;
    let nanosec = r.u32("uint32 stamp.nanosec")?;
    Ok(f64::from(sec) + f64::from(nanosec) * 1e-9)
}

/// `std_msgs/Header`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    /// The stamp, seconds.
    pub stamp_s: f64,
    /// The frame the data is in.
    pub frame_id: String,
}

fn header(r: &mut CdrReader<'_>) -> Result<Header, CdrError> {
    Ok(Header {
        stamp_s: time_s(r)?,
        frame_id: r.string("string header.frame_id")?,
    })
}

/// `sensor_msgs/msg/LaserScan`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LaserScanMsg {
    /// Its header.
    pub header: Header,
    /// The first beam's angle, radians counter-clockwise from the laser's x axis.
    pub angle_min: f32,
    /// The last beam's angle.
    pub angle_max: f32,
    /// The step between beams (negative: clockwise).
    pub angle_increment: f32,
    /// The time between beams, seconds.
    pub time_increment: f32,
    /// The time between scans, seconds.
    pub scan_time: f32,
    /// The shortest valid range, metres.
    pub range_min: f32,
    /// The longest valid range, metres.
    pub range_max: f32,
    /// The ranges, metres.
    pub ranges: Vec<f32>,
    /// The intensities (often empty).
    pub intensities: Vec<f32>,
}

impl LaserScanMsg {
    /// Decodes a whole CDR message into `self`, reusing its vectors.
    pub fn decode_into(&mut self, bytes: &[u8]) -> Result<(), CdrError> {
        let mut r = CdrReader::new(bytes)?;
        self.header = header(&mut r)?;
        self.angle_min = r.f32("float32 angle_min")?;
        self.angle_max = r.f32("float32 angle_max")?;
        self.angle_increment = r.f32("float32 angle_increment")?;
        self.time_increment = r.f32("float32 time_increment")?;
        self.scan_time = r.f32("float32 scan_time")?;
        self.range_min = r.f32("float32 range_min")?;
        self.range_max = r.f32("float32 range_max")?;
        r.f32_sequence(&mut self.ranges, "float32[] ranges")?;
        r.f32_sequence(&mut self.intensities, "float32[] intensities")?;
        Ok(())
    }

    /// Decodes a whole CDR message.
    pub fn decode(bytes: &[u8]) -> Result<LaserScanMsg, CdrError> {
        let mut msg = LaserScanMsg::default();
        msg.decode_into(bytes)?;
        Ok(msg)
    }
}

fn vector3(r: &mut CdrReader<'_>, what: [&'static str; 3]) -> Result<Vec3, CdrError> {
    Ok(Vec3 {
        x: r.f64(what[0])?,
        y: r.f64(what[1])?,
        z: r.f64(what[2])?,
    })
}

fn quaternion(r: &mut CdrReader<'_>, what: [&'static str; 4]) -> Result<Quaternion, CdrError> {
    Ok(Quaternion {
        x: r.f64(what[0])?,
        y: r.f64(what[1])?,
        z: r.f64(what[2])?,
        w: r.f64(what[3])?,
    })
}

fn covariance(r: &mut CdrReader<'_>, reading: &'static str) -> Result<(), CdrError> {
    for _ in 0..36 {
        r.f64(reading)?;
    }
    Ok(())
}

/// `geometry_msgs/msg/Twist`: a velocity.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Twist {
    /// Linear velocity, m/s.
    pub linear: Vec3,
    /// Angular velocity, rad/s.
    pub angular: Vec3,
}

/// `nav_msgs/msg/Odometry`: the pose and the twist (covariances are read
/// past, and written as zeros: not known).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OdometryMsg {
    /// Its header: the stamp and the frame the pose is in.
    pub header: Header,
    /// The frame whose pose it is.
    pub child_frame_id: String,
    /// The pose of `child_frame_id` in `header.frame_id`.
    pub pose: Transform,
    /// The velocity of `child_frame_id`, in its own axes.
    pub twist: Twist,
}

impl OdometryMsg {
    /// Decodes a whole CDR message.
    pub fn decode(bytes: &[u8]) -> Result<OdometryMsg, CdrError> {
        let mut r = CdrReader::new(bytes)?;
        let header = header(&mut r)?;
        let child_frame_id = r.string("string child_frame_id")?;
        let translation = vector3(
            &mut r,
            [
                "float64 pose.pose.position.x",
                "float64 pose.pose.position.y",
                "float64 pose.pose.position.z",
            ],
        )?;
        let rotation = quaternion(
            &mut r,
            [
                "float64 pose.pose.orientation.x",
                "float64 pose.pose.orientation.y",
                "float64 pose.pose.orientation.z",
                "float64 pose.pose.orientation.w",
            ],
        )?;
        covariance(&mut r, "float64[36] pose.covariance")?;
        let linear = vector3(
            &mut r,
            [
                "float64 twist.twist.linear.x",
                "float64 twist.twist.linear.y",
                "float64 twist.twist.linear.z",
            ],
        )?;
        let angular = vector3(
            &mut r,
            [
                "float64 twist.twist.angular.x",
                "float64 twist.twist.angular.y",
                "float64 twist.twist.angular.z",
            ],
        )?;
        covariance(&mut r, "float64[36] twist.covariance")?;
        Ok(OdometryMsg {
            header,
            child_frame_id,
            pose: Transform {
                translation,
                rotation,
            },
            twist: Twist { linear, angular },
        })
    }
}

/// `geometry_msgs/msg/TransformStamped`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TransformStampedMsg {
    /// The stamp and the parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: String,
    /// The child frame's pose in the parent frame.
    pub transform: Transform,
}

/// The fewest bytes a `TransformStamped` can take: stamp (8), two strings
/// of one NUL (5 each), seven float64s (56).
const MIN_TRANSFORM_STAMPED_LEN: usize = 8 + 5 + 5 + 56;

/// Decodes a `tf2_msgs/msg/TFMessage`.
pub fn decode_tf_message(bytes: &[u8]) -> Result<Vec<TransformStampedMsg>, CdrError> {
    let mut r = CdrReader::new(bytes)?;
    let count = r.sequence_len(MIN_TRANSFORM_STAMPED_LEN, "TransformStamped[] transforms")?;
    let mut out = Vec::with_capacity(count);
    for _ in 0..count {
        let header = header(&mut r)?;
        let child_frame_id = r.string("string child_frame_id")?;
        let translation = vector3(
            &mut r,
            [
                "float64 transform.translation.x",
                "float64 transform.translation.y",
                "float64 transform.translation.z",
            ],
        )?;
        let rotation = quaternion(
            &mut r,
            [
                "float64 transform.rotation.x",
                "float64 transform.rotation.y",
                "float64 transform.rotation.z",
                "float64 transform.rotation.w",
            ],
        )?;
        out.push(TransformStampedMsg {
            header,
            child_frame_id,
            transform: Transform {
                translation,
                rotation,
            },
        });
    }
    Ok(out)
}
