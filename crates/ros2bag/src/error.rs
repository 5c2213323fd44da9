//! Why a bag could not be read.

use std::path::PathBuf;

use crate::cdr::CdrError;

/// Why a ROS 2 bag could not be opened or read.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// A file or folder could not be opened or read.
    #[error("{}: cannot read", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// A file is neither a bag folder nor an MCAP file.
    #[error("{}: not an MCAP file (it does not start with \\x89MCAP0\\r\\n) nor a bag folder", path.display())]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// A bag folder's `metadata.yaml` lists a file outside the folder.
    #[error("{}: metadata.yaml lists {listed}, which is not a file inside the bag folder", path.display())]
    OutsideBag {
        /// The folder.
        path: PathBuf,
        /// The entry of `relative_file_paths`.
        listed: String,
    },
    /// A bag folder holds no `.mcap` file.
    #[error("{}: a bag folder without .mcap files", path.display())]
    NoMcapFiles {
        /// The folder.
        path: PathBuf,
    },
    /// The mcap reader failed (a file cut short, a damaged chunk).
    #[error("{}: MCAP read failed {}", path.display(), at_offset(*offset))]
    Mcap {
        /// The file.
        path: PathBuf,
        /// Where the damage starts: the first record that does not fit in
        /// the file, when there is one.
        offset: Option<u64>,
        /// What the mcap reader said.
        source: mcap::McapError,
    },
    /// The bag has no LaserScan topic in CDR.
    #[error("{}: no sensor_msgs/msg/LaserScan topic (cdr); topics: {}", path.display(), list(topics))]
    NoScanTopic {
        /// The bag.
        path: PathBuf,
        /// The topics it has, with their types.
        topics: Vec<String>,
    },
    /// The bag has several LaserScan topics and none was chosen.
    #[error(
        "several sensor_msgs/msg/LaserScan topics: {}; choose one with --scan-topic",
        list(topics)
    )]
    SeveralScanTopics {
        /// The LaserScan topics.
        topics: Vec<String>,
    },
    /// The bag has several Odometry topics and none was chosen.
    #[error(
        "several nav_msgs/msg/Odometry topics: {}; choose one with --odom-topic",
        list(topics)
    )]
    SeveralOdomTopics {
        /// The Odometry topics.
        topics: Vec<String>,
    },
    /// A topic that was asked for is not in the bag with the right type.
    #[error("no {wanted} topic {topic}; topics of that type: {}", list(candidates))]
    NoSuchTopic {
        /// The topic asked for.
        topic: String,
        /// The type it should have.
        wanted: &'static str,
        /// The topics of that type the bag has.
        candidates: Vec<String>,
    },
    /// The pose of the base frame cannot be found in the fixed frame.
    #[error(
        "no transform from {base} to {fixed} in /tf; frames seen: {}",
        list(frames_seen)
    )]
    NoTransform {
        /// The base frame.
        base: String,
        /// The fixed frame.
        fixed: String,
        /// The frames /tf and /tf_static name.
        frames_seen: Vec<String>,
    },
    /// A fixed frame was asked for that the odometry is not in.
    #[error(
        "the odometry on {topic} is in frame {frame}, not {fixed}: leave the fixed frame unset or choose the frame {frame}"
    )]
    OdometryFrame {
        /// The odometry topic.
        topic: String,
        /// Its frame.
        frame: String,
        /// The fixed frame asked for.
        fixed: String,
    },
    /// A message could not be decoded.
    #[error("{topic} message {index} (log time {log_time_ns} ns)")]
    Cdr {
        /// The topic.
        topic: String,
        /// The message's number on its topic, counting from 0.
        index: u64,
        /// Its log time, nanoseconds.
        log_time_ns: u64,
        /// What was wrong, with the byte offset in the message.
        source: CdrError,
    },
}

fn at_offset(offset: Option<u64>) -> String {
    match offset {
        Some(o) => format!("at byte {o}"),
        None => "at an unknown offset".to_string(),
    }
}

fn list(items: &[String]) -> String {
    if items.is_empty() {
        "none".to_string()
    } else {
        items.join(", ")
    }
}
