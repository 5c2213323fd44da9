//! The first pass over a bag: its topics, its odometry and transforms, and
//! the first message of every LaserScan topic.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mcap::MessageStream;

use crate::error::BagError;
use crate::msgs::{self, LASER_SCAN, ODOMETRY, OdometryMsg, TF_MESSAGE};
use crate::tf::TfTree;

/// The topic of moving transforms.
pub const TF_TOPIC: &str = "/tf";
/// The topic of fixed transforms.
pub const TF_STATIC_TOPIC: &str = "/tf_static";

/// A message kept whole: its log time and bytes.
#[derive(Clone, Debug)]
pub struct RawMessage {
    /// Log time, nanoseconds.
    pub log_time_ns: u64,
    /// The CDR bytes.
    pub data: Vec<u8>,
}

/// What the first pass found.
#[derive(Debug, Default)]
pub struct Survey {
    /// Every topic seen, with its schema name and message encoding.
    pub topics: BTreeMap<String, (String, String)>,
    /// The first message of each LaserScan topic.
    pub first_scans: BTreeMap<String, RawMessage>,
    /// The messages of each Odometry topic.
    pub odometry: BTreeMap<String, Vec<RawMessage>>,
    /// /tf and /tf_static.
    pub tf: TfTree,
}

impl Survey {
    /// The LaserScan topics in CDR, sorted.
    pub fn scan_topics(&self) -> Vec<String> {
        self.first_scans.keys().cloned().collect()
    }

    /// The Odometry topics in CDR, sorted.
    pub fn odometry_topics(&self) -> Vec<String> {
        self.odometry.keys().cloned().collect()
    }

    /// Every topic as `name (type)`.
    pub fn described_topics(&self) -> Vec<String> {
        self.topics
            .iter()
            .map(|(t, (schema, enc))| format!("{t} ({schema}, {enc})"))
            .collect()
    }

    /// Decodes the messages of an Odometry topic.
    pub fn decode_odometry(&self, topic: &str) -> Result<Vec<OdometryMsg>, BagError> {
        let raws = self.odometry.get(topic).map(Vec::as_slice).unwrap_or(&[]);
        raws.iter()
            .enumerate()
            .map(|(index, raw)| {
                OdometryMsg::decode(&raw.data).map_err(|source| BagError::Cdr {
                    topic: topic.to_string(),
                    index: index as u64,
                    log_time_ns: raw.log_time_ns,
                    source,
                })
            })
            .collect()
    }
}

/// A file's bytes.
pub fn read_file(path: &Path) -> Result<Vec<u8>, BagError> {
    std::fs::read(path).map_err(|source| BagError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Where a damaged MCAP file's damage starts: the first record (opcode,
/// 8-byte length, body) that does not fit in the file. `None` when every
/// record fits (the damage is then inside one).
pub fn damage_offset(bytes: &[u8]) -> Option<u64> {
    let mut at = crate::files::MCAP_MAGIC.len();
    loop {
        if at == bytes.len() {
            return None;
        }
        let Some(len) = bytes.get(at + 1..at + 9) else {
            // Less than a record header left: the end magic, or a cut.
            return (bytes.get(at..) != Some(crate::files::MCAP_MAGIC.as_slice()))
                .then_some(at as u64);
        };
        let len = u64::from_le_bytes(len.try_into().unwrap_or_default());
        let end = (at as u64 + 9).checked_add(len)?;
        if end > bytes.len() as u64 {
            return Some(at as u64);
        }
        at = end as usize;
    }
}

/// The error for a failure of the mcap reader on `bytes`.
pub fn mcap_error(path: &Path, bytes: &[u8], source: mcap::McapError) -> BagError {
    BagError::Mcap {
        path: path.to_path_buf(),
        offset: damage_offset(bytes),
        source,
    }
}

/// Reads every file (up to the first damage, which the streaming pass
/// reports in its turn) and gathers what the scans need.
pub fn survey(files: &[PathBuf]) -> Result<Survey, BagError> {
    let mut out = Survey::default();
    let mut tf_counts: BTreeMap<String, u64> = BTreeMap::new();
    for path in files {
        let bytes = read_file(path)?;
        let stream = MessageStream::new(&bytes).map_err(|e| mcap_error(path, &bytes, e))?;
        for message in stream {
            let Ok(message) = message else {
                return Ok(finished(out));
            };
            let channel = &message.channel;
            let schema = channel.schema.as_ref().map_or("", |s| s.name.as_str());
            out.topics
                .entry(channel.topic.clone())
                .or_insert_with(|| (schema.to_string(), channel.message_encoding.clone()));
            if channel.message_encoding != "cdr" {
                continue;
            }
            let raw = || RawMessage {
                log_time_ns: message.log_time,
                data: message.data.to_vec(),
            };
            match schema {
                LASER_SCAN => {
                    out.first_scans
                        .entry(channel.topic.clone())
                        .or_insert_with(raw);
                }
                ODOMETRY => out
                    .odometry
                    .entry(channel.topic.clone())
                    .or_default()
                    .push(raw()),
                TF_MESSAGE if channel.topic == TF_TOPIC || channel.topic == TF_STATIC_TOPIC => {
                    let index = tf_counts.entry(channel.topic.clone()).or_default();
                    add_transforms(
                        &mut out.tf,
                        &channel.topic,
                        *index,
                        message.log_time,
                        &message.data,
                    )?;
                    *index += 1;
                }
                _ => {}
            }
        }
    }
    Ok(finished(out))
}

fn finished(mut survey: Survey) -> Survey {
    survey.tf.sort();
    survey
}

fn add_transforms(
    tree: &mut TfTree,
    topic: &str,
    index: u64,
    log_time_ns: u64,
    data: &[u8],
) -> Result<(), BagError> {
    let transforms = msgs::decode_tf_message(data).map_err(|source| BagError::Cdr {
        topic: topic.to_string(),
        index,
        log_time_ns,
        source,
    })?;
    for t in transforms {
        if topic == TF_STATIC_TOPIC {
            tree.add_static(&t.header.frame_id, &t.child_frame_id, t.transform);
        } else {
            tree.add_dynamic(
                &t.header.frame_id,
                &t.child_frame_id,
                t.header.stamp_s,
                t.transform,
            );
        }
    }
    Ok(())
}
