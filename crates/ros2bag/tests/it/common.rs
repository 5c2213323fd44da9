//! Writers for the tests: CDR (separate code from the crate's decoder) and
//! MCAP bags through `mcap::Writer`.

use std::collections::BTreeMap;
use std::io::{Cursor, Seek, Write};
use std::path::{Path, PathBuf};

/// A CDR (XCDR1) message being written: the encapsulation header, then
/// each primitive padded to its size, counted from the end of the header.
pub struct Cdr {
    bytes: Vec<u8>,
    little: bool,
}

impl Cdr {
    pub fn little() -> Cdr {
        Cdr {
            bytes: vec![0, 1, 0, 0],
            little: true,
        }
    }

    fn pad_to(&mut self, size: usize) {
        while !(self.bytes.len() - 4).is_multiple_of(size) {
            self.bytes.push(0);
        }
    }

    fn raw<const N: usize>(&mut self, le: [u8; N], be: [u8; N]) -> &mut Cdr {
        self.pad_to(N);
        self.bytes
            .extend_from_slice(if self.little { &le } else { &be });
        self
    }

    pub fn u32(&mut self, v: u32) -> &mut Cdr {
        self.raw(v.to_le_bytes(), v.to_be_bytes())
    }

    pub fn i32(&mut self, v: i32) -> &mut Cdr {
        self.raw(v.to_le_bytes(), v.to_be_bytes())
    }

    pub fn f32(&mut self, v: f32) -> &mut Cdr {
        self.raw(v.to_le_bytes(), v.to_be_bytes())
    }

    pub fn f64(&mut self, v: f64) -> &mut Cdr {
        self.raw(v.to_le_bytes(), v.to_be_bytes())
    }

    pub fn string(&mut self, s: &str) -> &mut Cdr {
        self.u32(s.len() as u32 + 1);
        self.bytes.extend_from_slice(s.as_bytes());
        self.bytes.push(0);
        self
    }

    pub fn stamp(&mut self, t_s: f64) -> &mut Cdr {
        let sec = t_s.floor();
        let nanosec = ((t_s - sec) * 1e9).round() as u32;
        self.i32(sec as i32).u32(nanosec)
    }

    pub fn header(&mut self, t_s: f64, frame: &str) -> &mut Cdr {
        self.stamp(t_s).string(frame)
    }

    pub fn done(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.bytes)
    }
}

/// The stamp as the bag holds it (seconds and nanoseconds), back in seconds.
pub fn stamp_s(t_s: f64) -> f64 {
    let sec = t_s.floor();
    sec + f64::from(((t_s - sec) * 1e9).round() as u32) * 1e-9
}

/// A LaserScan's fields.
#[derive(Clone, Debug)]
pub struct ScanMsg {
    pub t_s: f64,
    pub frame: String,
    pub angle_min: f32,
    pub angle_increment: f32,
    pub time_increment: f32,
    pub range_min: f32,
    pub range_max: f32,
    pub ranges: Vec<f32>,
}

impl ScanMsg {
    /// 181 beams over 180° at 1°, the LMS 200's 180/1, every range 3 m.
    pub fn lms200(t_s: f64) -> ScanMsg {
        ScanMsg {
            t_s,
            frame: "laser".into(),
            angle_min: -std::f32::consts::FRAC_PI_2,
            angle_increment: 1f32.to_radians(),
            time_increment: 1e-4,
            range_min: 0.05,
            range_max: 80.0,
            ranges: vec![3.0; 181],
        }
    }

    pub fn cdr(&self) -> Vec<u8> {
        let mut c = Cdr::little();
        let n = self.ranges.len();
        let angle_max = self.angle_min + self.angle_increment * n.saturating_sub(1) as f32;
        c.header(self.t_s, &self.frame)
            .f32(self.angle_min)
            .f32(angle_max)
            .f32(self.angle_increment)
            .f32(self.time_increment)
            .f32(1.0 / 75.0)
            .f32(self.range_min)
            .f32(self.range_max)
            .u32(n as u32);
        for &r in &self.ranges {
            c.f32(r);
        }
        c.u32(0).done()
    }
}

/// An Odometry message of a planar pose.
pub fn odometry(t_s: f64, frame: &str, child: &str, x: f64, y: f64, yaw: f64) -> Vec<u8> {
    let mut c = Cdr::little();
    c.header(t_s, frame).string(child);
    c.f64(x).f64(y).f64(0.0);
    let (s, w) = (yaw / 2.0).sin_cos();
    c.f64(0.0).f64(0.0).f64(s).f64(w);
    for _ in 0..36 {
        c.f64(0.0);
    }
    c.f64(1.0).f64(0.0).f64(0.0).f64(0.0).f64(0.0).f64(0.0);
    for _ in 0..36 {
        c.f64(0.0);
    }
    c.done()
}

/// One transform: parent, child, translation, quaternion x y z w.
pub struct Tf<'a> {
    pub t_s: f64,
    pub parent: &'a str,
    pub child: &'a str,
    pub xyz: [f64; 3],
    pub q: [f64; 4],
}

/// A TFMessage.
pub fn tf_message(transforms: &[Tf<'_>]) -> Vec<u8> {
    let mut c = Cdr::little();
    c.u32(transforms.len() as u32);
    for t in transforms {
        c.header(t.t_s, t.parent).string(t.child);
        for v in t.xyz.iter().chain(&t.q) {
            c.f64(*v);
        }
    }
    c.done()
}

/// A yaw as a quaternion x y z w.
pub fn yaw_q(yaw: f64) -> [f64; 4] {
    let (s, w) = (yaw / 2.0).sin_cos();
    [0.0, 0.0, s, w]
}

const LASER_SCAN_MSG: &str = "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\nfloat32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\nfloat32[] ranges\nfloat32[] intensities\n";
const ODOMETRY_MSG: &str = "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n";
const TF_MSG: &str = "geometry_msgs/TransformStamped[] transforms\n";

/// A message to write: topic, schema name, log time, bytes.
pub struct Msg {
    pub topic: String,
    pub schema: &'static str,
    pub encoding: &'static str,
    pub t_s: f64,
    pub data: Vec<u8>,
}

pub fn scan_msg(topic: &str, scan: &ScanMsg) -> Msg {
    ros(topic, "sensor_msgs/msg/LaserScan", scan.t_s, scan.cdr())
}

pub fn ros(topic: &str, schema: &'static str, t_s: f64, data: Vec<u8>) -> Msg {
    Msg {
        topic: topic.into(),
        schema,
        encoding: "cdr",
        t_s,
        data,
    }
}

fn schema_text(name: &str) -> &'static str {
    match name {
        "sensor_msgs/msg/LaserScan" => LASER_SCAN_MSG,
        "nav_msgs/msg/Odometry" => ODOMETRY_MSG,
        "tf2_msgs/msg/TFMessage" => TF_MSG,
        _ => "",
    }
}

/// Writes `messages` (sorted by log time) as an MCAP file's bytes, in
/// chunks of about `chunk_size` bytes.
pub fn mcap_bytes(mut messages: Vec<Msg>, chunk_size: u64) -> Vec<u8> {
    messages.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let mut out = Cursor::new(Vec::new());
    write_mcap(&mut out, &messages, chunk_size);
    out.into_inner()
}

fn write_mcap<W: Write + Seek>(w: W, messages: &[Msg], chunk_size: u64) {
    let options = mcap::WriteOptions::new()
        .profile("ros2")
        .chunk_size(Some(chunk_size));
    let mut writer = options.create(w).unwrap();
    let mut channels = BTreeMap::new();
    for (sequence, m) in messages.iter().enumerate() {
        let key = m.topic.clone();
        let id = *channels.entry(key).or_insert_with(|| {
            let schema_encoding = if m.encoding == "cdr" {
                "ros2msg"
            } else {
                "protobuf"
            };
            let schema = writer
                .add_schema(m.schema, schema_encoding, schema_text(m.schema).as_bytes())
                .unwrap();
            writer
                .add_channel(schema, &m.topic, m.encoding, &BTreeMap::new())
                .unwrap()
        });
        let ns = (m.t_s * 1e9).round() as u64;
        let header = mcap::records::MessageHeader {
            channel_id: id,
            sequence: sequence as u32,
            log_time: ns,
            publish_time: ns,
        };
        writer.write_to_known_channel(&header, &m.data).unwrap();
    }
    writer.finish().unwrap();
}

/// A fresh, empty folder for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir()
        .join(format!("ros2bag-it-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes a bare .mcap file.
pub fn write_bare(dir: &Path, name: &str, messages: Vec<Msg>) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, mcap_bytes(messages, 4096)).unwrap();
    path
}

/// Writes a bag folder: one .mcap file per group of messages, with a
/// metadata.yaml in the rosbag2 format listing them in the order given.
pub fn write_folder(dir: &Path, files: Vec<(&str, Vec<Msg>)>) -> PathBuf {
    let mut names = Vec::new();
    let mut counts: BTreeMap<String, (&'static str, usize)> = BTreeMap::new();
    let mut total = 0;
    for (name, messages) in files {
        for m in &messages {
            counts.entry(m.topic.clone()).or_insert((m.schema, 0)).1 += 1;
            total += 1;
        }
        std::fs::write(dir.join(name), mcap_bytes(messages, 4096)).unwrap();
        names.push(name.to_string());
    }
    let mut yaml = String::from(
        "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n  duration:\n    nanoseconds: 1200000000\n  starting_time:\n    nanoseconds_since_epoch: 0\n",
    );
    yaml += &format!("  message_count: {total}\n  topics_with_message_counts:\n");
    for (topic, (schema, n)) in &counts {
        yaml += &format!(
            "    - topic_metadata:\n        name: {topic}\n        type: {schema}\n        serialization_format: cdr\n        offered_qos_profiles: \"\"\n      message_count: {n}\n"
        );
    }
    yaml += "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n";
    for name in &names {
        yaml += &format!("    - {name}\n");
    }
    std::fs::write(dir.join("metadata.yaml"), yaml).unwrap();
    dir.to_path_buf()
}

/// Options for a bag without poses: the laser is its own fixed frame.
pub fn laser_only_options() -> ros2bag::BagOptions {
    ros2bag::BagOptions {
        base_frame: "laser".into(),
        fixed_frame: Some("laser".into()),
        ..ros2bag::BagOptions::default()
    }
}
