//! A bag folder's `metadata.yaml` as rosbag2 writes it (version 5, the
//! format of ROS 2 Humble, which later releases read): the storage
//! (`mcap`), the time span, and each topic with its type, serialisation
//! (`cdr`), QoS and message count.

/// One topic of a bag.
#[derive(Clone, Debug, PartialEq)]
pub struct TopicInfo {
    /// The topic, e.g. `/scan`.
    pub name: String,
    /// Its type, e.g. `sensor_msgs/msg/LaserScan`.
    pub type_name: String,
    /// Its `offered_qos_profiles` (see [`crate::schema::offered_qos_profiles`]).
    pub offered_qos_profiles: String,
    /// Messages written.
    pub message_count: u64,
}

/// What `metadata.yaml` says of a bag of one MCAP file.
#[derive(Clone, Debug, PartialEq)]
pub struct BagMetadata {
    /// The MCAP file, relative to the folder.
    pub file: String,
    /// The first message's log time, ns since the epoch.
    pub start_ns: u64,
    /// The last message's log time, ns since the epoch.
    pub end_ns: u64,
    /// The topics, in the order they appeared.
    pub topics: Vec<TopicInfo>,
}

/// The file name rosbag2 gives a bag's first MCAP file: the folder's name
/// with `_0.mcap`.
pub fn first_file_name(folder_name: &str) -> String {
    format!("{folder_name}_0.mcap")
}

/// A YAML double-quoted scalar of `s`.
fn quoted(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

impl BagMetadata {
    /// Messages written, all topics.
    pub fn message_count(&self) -> u64 {
        self.topics.iter().map(|t| t.message_count).sum()
    }

    /// The text of `metadata.yaml`.
    pub fn to_yaml(&self) -> String {
        let duration = self.end_ns.saturating_sub(self.start_ns);
        let count = self.message_count();
        let mut y = String::from("rosbag2_bagfile_information:\n  version: 5\n");
        y.push_str("  storage_identifier: mcap\n");
        y.push_str(&format!(
            "  duration:\n    nanoseconds: {duration}\n  starting_time:\n    \
             nanoseconds_since_epoch: {}\n  message_count: {count}\n",
            self.start_ns
        ));
        y.push_str("  topics_with_message_count:\n");
        for t in &self.topics {
            y.push_str(&format!(
                "    - topic_metadata:\n        name: {}\n        type: {}\n        \
                 serialization_format: cdr\n        offered_qos_profiles: {}\n      \
                 message_count: {}\n",
                quoted(&t.name),
                quoted(&t.type_name),
                quoted(&t.offered_qos_profiles),
                t.message_count
            ));
        }
        y.push_str("  compression_format: \"\"\n  compression_mode: \"\"\n");
        y.push_str(&format!(
            "  relative_file_paths:\n    - {file}\n  files:\n    - path: {file}\n      \
             starting_time:\n        nanoseconds_since_epoch: {}\n      duration:\n        \
             nanoseconds: {duration}\n      message_count: {count}\n",
            self.start_ns,
            file = quoted(&self.file),
        ));
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reader_finds_the_file_the_metadata_lists() {
        let meta = BagMetadata {
            file: first_file_name("drive"),
            start_ns: 1_000,
            end_ns: 3_500,
            topics: vec![TopicInfo {
                name: "/scan".into(),
                type_name: "sensor_msgs/msg/LaserScan".into(),
                offered_qos_profiles: "- history: 3\n  depth: 0".into(),
                message_count: 7,
            }],
        };
        let yaml = meta.to_yaml();
        assert_eq!(crate::relative_file_paths(&yaml), ["drive_0.mcap"]);
        assert!(
            yaml.contains("  duration:\n    nanoseconds: 2500\n"),
            "{yaml}"
        );
        assert!(yaml.contains("  message_count: 7\n"), "{yaml}");
        assert!(
            yaml.contains("offered_qos_profiles: \"- history: 3\\n  depth: 0\"\n"),
            "{yaml}"
        );
    }

    #[test]
    fn quoting_escapes_what_yaml_would_misread() {
        assert_eq!(quoted("a\"b\\c\nd"), "\"a\\\"b\\\\c\\nd\"");
    }
}
