//! The channels a recording holds: topic, schema and encoding of each.

use std::borrow::Cow;
use std::collections::BTreeMap;

use foxglove::Encode;
use foxglove::messages::{FrameTransforms, Grid, LaserScan, PointCloud, SceneUpdate};

use crate::records::{HALLWAY_SCHEMA, RAW_SCHEMA, SCAN_SCHEMA, TRUTH_SCHEMA};

/// One channel of a recording.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Topic {
    /// `/scan`: `foxglove.LaserScan` in frame `laser`.
    Scan,
    /// `/tf`: `foxglove.FrameTransforms`, world → base_link → laser.
    Tf,
    /// `/points`: `foxglove.PointCloud` of the scan's endpoints in frame `world`.
    Points,
    /// `/map`: `foxglove.Grid` of the map's layers in frame `world`.
    Map,
    /// `/world`: `foxglove.SceneUpdate` of the world's obstacles.
    World,
    /// `/lms200/scan`: `cowcatcher.Lms200Scan` (JSON), the scan beam for beam.
    Lms200Scan,
    /// `/truth`: `cowcatcher.BeamTruth` (JSON), per-beam ground truth.
    Truth,
    /// `/lms200/raw`: `cowcatcher.Lms200Telegram` (JSON), telegrams as received.
    Raw,
    /// `/hallway`: `cowcatcher.Hallway` (JSON), the map's hallway layer.
    Hallway,
}

impl Topic {
    /// Every topic, in the order above.
    pub const ALL: [Topic; 9] = [
        Topic::Scan,
        Topic::Tf,
        Topic::Points,
        Topic::Map,
        Topic::World,
        Topic::Lms200Scan,
        Topic::Truth,
        Topic::Raw,
        Topic::Hallway,
    ];

    /// The topic's name in the file.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Scan => "/scan",
            Topic::Tf => "/tf",
            Topic::Points => "/points",
            Topic::Map => "/map",
            Topic::World => "/world",
            Topic::Lms200Scan => "/lms200/scan",
            Topic::Truth => "/truth",
            Topic::Raw => "/lms200/raw",
            Topic::Hallway => "/hallway",
        }
    }

    /// The schema's name: Foxglove's own for the views, the project's for the rest.
    pub fn schema_name(self) -> &'static str {
        match self {
            Topic::Scan => "foxglove.LaserScan",
            Topic::Tf => "foxglove.FrameTransforms",
            Topic::Points => "foxglove.PointCloud",
            Topic::Map => "foxglove.Grid",
            Topic::World => "foxglove.SceneUpdate",
            Topic::Lms200Scan => "cowcatcher.Lms200Scan",
            Topic::Truth => "cowcatcher.BeamTruth",
            Topic::Raw => "cowcatcher.Lms200Telegram",
            Topic::Hallway => "cowcatcher.Hallway",
        }
    }

    /// The full description of the channel, as written to the file.
    pub fn spec(self) -> ChannelSpec {
        match self {
            Topic::Scan => foxglove_spec::<LaserScan>(self),
            Topic::Tf => foxglove_spec::<FrameTransforms>(self),
            Topic::Points => foxglove_spec::<PointCloud>(self),
            Topic::Map => {
                let mut spec = foxglove_spec::<Grid>(self);
                spec.metadata
                    .insert("class_codes".into(), crate::grid::CLASS_CODES.into());
                spec.metadata
                    .insert("fields".into(), crate::grid::FIELDS_DOC.into());
                spec
            }
            Topic::World => foxglove_spec::<SceneUpdate>(self),
            Topic::Lms200Scan => json_spec(self, SCAN_SCHEMA),
            Topic::Truth => json_spec(self, TRUTH_SCHEMA),
            Topic::Raw => json_spec(self, RAW_SCHEMA),
            Topic::Hallway => json_spec(self, HALLWAY_SCHEMA),
        }
    }

    /// The topic whose schema is `schema_name`, if it is one of these.
    pub fn from_schema_name(schema_name: &str) -> Option<Topic> {
        Topic::ALL
            .into_iter()
            .find(|t| t.schema_name() == schema_name)
    }
}

/// What a channel is: topic, schema and encodings.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelSpec {
    /// The topic name.
    pub topic: &'static str,
    /// The schema's name.
    pub schema_name: String,
    /// `protobuf` (a serialized `FileDescriptorSet`) or `jsonschema`.
    pub schema_encoding: String,
    /// The schema itself.
    pub schema_data: Cow<'static, [u8]>,
    /// `protobuf` or `json`.
    pub message_encoding: String,
    /// The channel's metadata.
    pub metadata: BTreeMap<String, String>,
}

fn foxglove_spec<T: Encode>(topic: Topic) -> ChannelSpec {
    // Every Foxglove message type carries its schema.
    let schema = T::get_schema().unwrap_or_else(|| {
        foxglove::Schema::new(topic.schema_name(), "protobuf", Vec::<u8>::new())
    });
    ChannelSpec {
        topic: topic.name(),
        schema_name: schema.name,
        schema_encoding: schema.encoding,
        schema_data: schema.data,
        message_encoding: T::get_message_encoding(),
        metadata: BTreeMap::new(),
    }
}

fn json_spec(topic: Topic, schema: &'static str) -> ChannelSpec {
    ChannelSpec {
        topic: topic.name(),
        schema_name: topic.schema_name().to_string(),
        schema_encoding: "jsonschema".into(),
        schema_data: Cow::Borrowed(schema.as_bytes()),
        message_encoding: "json".into(),
        metadata: BTreeMap::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn foxglove_channels_carry_foxglove_schema_names_and_protobuf() {
        for topic in [
            Topic::Scan,
            Topic::Tf,
            Topic::Points,
            Topic::Map,
            Topic::World,
        ] {
            let spec = topic.spec();
            assert_eq!(spec.schema_name, topic.schema_name());
            assert_eq!(spec.schema_encoding, "protobuf");
            assert_eq!(spec.message_encoding, "protobuf");
            assert!(!spec.schema_data.is_empty());
        }
        for topic in [Topic::Lms200Scan, Topic::Truth, Topic::Raw, Topic::Hallway] {
            let spec = topic.spec();
            assert_eq!(spec.schema_encoding, "jsonschema");
            assert_eq!(spec.message_encoding, "json");
        }
    }

    #[test]
    fn schema_names_find_their_topics() {
        for topic in Topic::ALL {
            assert_eq!(Topic::from_schema_name(topic.schema_name()), Some(topic));
        }
        assert_eq!(Topic::from_schema_name("sensor_msgs/LaserScan"), None);
    }
}
