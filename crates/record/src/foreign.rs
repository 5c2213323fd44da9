//! MCAP from other tools: scans on any `foxglove.LaserScan` channel, posed
//! by `foxglove.FrameTransform(s)` — what Foxglove's own SDKs and bridges
//! write, and what this project writes on `/scan` and `/tf` beside its own
//! channels.
//!
//! The vehicle's pose is the base frame's (`base_link` unless asked
//! otherwise) in the root of the transform tree (the frame that is no
//! other's child), each moving link interpolated to the beam's time
//! ([`ros2bag::tf::TfTree`]); the laser's mount is the scan frame in the
//! base frame at the first scan (with the scan's own `pose` inside its
//! frame). A LaserScan's bearings run from `start_angle` to `end_angle`,
//! counter-clockwise from the frame's x axis, so a beam's angle here is
//! its bearing + 90°. Ranges: finite ones are ranges, +∞ no echo, NaN (or
//! a negative range) invalid, as this project writes them.
//!
//! Limitations: the file is read into memory whole; transforms are taken
//! as Foxglove sends them (no static flag: a link sent once is fixed);
//! scans come in log-time order; the intensities are not read.

use std::collections::VecDeque;
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

use foxglove::Decode as _;
use foxglove::messages::{FrameTransform, FrameTransforms, LaserScan, Pose, Timestamp};
use ros2bag::geometry::{Quaternion, Transform, Vec3};
use ros2bag::tf::TfTree;
use scan::{Beam, Motion, Mount, Scan, ScanSource, Units, Variant};

/// The schema name of a scan.
const LASER_SCAN: &str = "foxglove.LaserScan";

/// Why a foreign MCAP could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ForeignError {
    /// The file could not be read.
    #[error("reading {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP is damaged (the scans before the damage were delivered).
    #[error("{path}: the MCAP is damaged after {messages} messages: {reason}")]
    Mcap {
        /// The file.
        path: PathBuf,
        /// Messages read before the damage.
        messages: u64,
        /// What the MCAP reader said.
        reason: String,
    },
    /// A message did not decode.
    #[error("{path}: message {index} on {topic} is not a {schema}: {reason}")]
    Decode {
        /// The file.
        path: PathBuf,
        /// Its topic.
        topic: String,
        /// The message's number in the file, from 0.
        index: u64,
        /// What it should have been.
        schema: String,
        /// What the decoder said.
        reason: String,
    },
    /// No `foxglove.LaserScan` channel, or none chosen.
    #[error("{path} holds no foxglove.LaserScan channel{hint}")]
    NoScans {
        /// The file.
        path: PathBuf,
        /// The topics it has, or the one asked for.
        hint: String,
    },
    /// The scans' frame is not linked to the base frame.
    #[error("{path}: no transform from {base} to {frame}; frames seen: {seen}")]
    NoTransform {
        /// The file.
        path: PathBuf,
        /// The base frame.
        base: String,
        /// The scans' frame.
        frame: String,
        /// The frames the transforms name.
        seen: String,
    },
}

/// A foreign MCAP's scans as a [`ScanSource`].
pub struct ForeignScans {
    scans: VecDeque<Scan>,
    format: (Variant, Units),
    mount: Option<Mount>,
    topic: String,
    fixed_frame: String,
    damage: Option<ForeignError>,
}

/// True when the MCAP at `path` has a `foxglove.LaserScan` channel.
pub fn has_foxglove_scans(path: &Path) -> bool {
    ros2bag::mcap_has_channel(path, |c| {
        c.schema.as_ref().is_some_and(|s| s.name == LASER_SCAN)
    })
}

fn schema_name<'a>(message: &'a mcap::Message<'_>) -> Option<&'a str> {
    message.channel.schema.as_ref().map(|s| s.name.as_str())
}

/// The messages of one file, sorted out.
#[derive(Default)]
struct Read {
    scans: Vec<(String, LaserScan)>,
    tree: TfTree,
    damage: Option<ForeignError>,
}

impl ForeignScans {
    /// Reads the scans of `path` on `topic` (default: its only
    /// `foxglove.LaserScan` topic), posed as `base_frame` in the root frame.
    pub fn open(
        path: &Path,
        topic: Option<&str>,
        base_frame: &str,
    ) -> Result<ForeignScans, ForeignError> {
        let bytes = std::fs::read(path).map_err(|source| ForeignError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut read = read_messages(path, &bytes)?;
        read.tree.sort();
        let topic = choose_topic(path, &read.scans, topic)?;
        let scans: Vec<&LaserScan> = read
            .scans
            .iter()
            .filter(|(t, _)| *t == topic)
            .map(|(_, s)| s)
            .collect();
        let first = scans[0];
        let fixed_frame = read.tree.root_of(base_frame).to_string();
        let mount = laser_mount(&read.tree, base_frame, first).map_err(|seen| {
            ForeignError::NoTransform {
                path: path.to_path_buf(),
                base: base_frame.to_string(),
                frame: first.frame_id.clone(),
                seen,
            }
        })?;
        let poses = |t: f64| {
            read.tree
                .lookup(&fixed_frame, base_frame, t)
                .map(|(transform, _, _)| transform.to_pose2())
                .unwrap_or_default()
        };
        let scans: VecDeque<Scan> = scans
            .iter()
            .enumerate()
            .map(|(i, s)| to_scan(i as u64, s, &poses))
            .collect();
        let format = (scans[0].variant, scans[0].units);
        Ok(ForeignScans {
            scans,
            format,
            mount,
            topic,
            fixed_frame,
            damage: read.damage,
        })
    }

    /// The laser's mount on the base frame, when it makes one.
    pub fn mount(&self) -> Option<Mount> {
        self.mount
    }

    /// The scans' topic.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// The frame the vehicle is posed in.
    pub fn fixed_frame(&self) -> &str {
        &self.fixed_frame
    }
}

impl ScanSource for ForeignScans {
    type Error = ForeignError;

    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, ForeignError> {
        match self.scans.pop_front() {
            Some(next) => {
                *scan = next;
                Ok(true)
            }
            None => self.damage.take().map_or(Ok(false), Err),
        }
    }

    fn format(&self) -> (Variant, Units) {
        self.format
    }
}

/// Every scan and transform of the file, up to any damage.
fn read_messages(path: &Path, bytes: &[u8]) -> Result<Read, ForeignError> {
    let damaged = |messages: u64, reason: String| ForeignError::Mcap {
        path: path.to_path_buf(),
        messages,
        reason,
    };
    let stream = mcap::MessageStream::new(bytes).map_err(|e| damaged(0, e.to_string()))?;
    let mut read = Read::default();
    for (index, message) in stream.enumerate() {
        let message = match message {
            Ok(m) => m,
            Err(e) => {
                read.damage = Some(damaged(index as u64, e.to_string()));
                break;
            }
        };
        let decode_error = |schema: &str, reason: String| ForeignError::Decode {
            path: path.to_path_buf(),
            topic: message.channel.topic.clone(),
            index: index as u64,
            schema: schema.to_string(),
            reason,
        };
        match schema_name(&message) {
            Some(LASER_SCAN) => {
                let scan = LaserScan::decode(&message.data[..])
                    .map_err(|e| decode_error(LASER_SCAN, e.to_string()))?;
                read.scans.push((message.channel.topic.clone(), scan));
            }
            Some("foxglove.FrameTransforms") => {
                let all = FrameTransforms::decode(&message.data[..])
                    .map_err(|e| decode_error("foxglove.FrameTransforms", e.to_string()))?;
                all.transforms
                    .iter()
                    .for_each(|t| add_transform(&mut read.tree, t));
            }
            Some("foxglove.FrameTransform") => {
                let one = FrameTransform::decode(&message.data[..])
                    .map_err(|e| decode_error("foxglove.FrameTransform", e.to_string()))?;
                add_transform(&mut read.tree, &one);
            }
            _ => {}
        }
    }
    Ok(read)
}

/// The topic to read: `asked`, else the only scan topic.
fn choose_topic(
    path: &Path,
    scans: &[(String, LaserScan)],
    asked: Option<&str>,
) -> Result<String, ForeignError> {
    let mut topics: Vec<&str> = scans.iter().map(|(t, _)| t.as_str()).collect();
    topics.sort_unstable();
    topics.dedup();
    let no_scans = |hint: String| ForeignError::NoScans {
        path: path.to_path_buf(),
        hint,
    };
    match (asked, topics.as_slice()) {
        (Some(t), _) if topics.contains(&t) => Ok(t.to_string()),
        (Some(t), _) => Err(no_scans(format!(
            " on {t} (scan topics: {})",
            topics.join(", ")
        ))),
        (None, [only]) => Ok(only.to_string()),
        (None, []) => Err(no_scans(String::new())),
        (None, several) => Err(no_scans(format!(
            " chosen: it has {}; pick one with --scan-topic",
            several.join(", ")
        ))),
    }
}

fn seconds(t: Option<&Timestamp>) -> f64 {
    t.map_or(0.0, |t| f64::from(t.sec()) + f64::from(t.nsec()) * 1e-9)
}

/// A Foxglove vector (absent: zero).
fn vec3(v: Option<&foxglove::messages::Vector3>) -> Vec3 {
    v.map_or(Vec3::default(), |v| Vec3 {
        x: v.x,
        y: v.y,
        z: v.z,
    })
}

/// A Foxglove quaternion, normalised (absent: no rotation).
fn rotation(q: Option<&foxglove::messages::Quaternion>) -> Quaternion {
    q.map_or(Quaternion::IDENTITY, |q| {
        Quaternion {
            x: q.x,
            y: q.y,
            z: q.z,
            w: q.w,
        }
        .normalized()
    })
}

fn add_transform(tree: &mut TfTree, t: &FrameTransform) {
    let transform = Transform {
        translation: vec3(t.translation.as_ref()),
        rotation: rotation(t.rotation.as_ref()),
    };
    tree.add_dynamic(
        &t.parent_frame_id,
        &t.child_frame_id,
        seconds(t.timestamp.as_ref()),
        transform,
    );
}

/// The scan frame (and the scan's pose in it) in the base frame at the
/// first scan, as a mount; `Err(frames seen)` when they are not linked.
fn laser_mount(tree: &TfTree, base: &str, first: &LaserScan) -> Result<Option<Mount>, String> {
    let t = seconds(first.timestamp.as_ref());
    let (frame_in_base, _, _) = tree
        .lookup(base, &first.frame_id, t)
        .map_err(|e| e.frames_seen.join(", "))?;
    let scan_in_frame = pose_transform(first.pose.as_ref().unwrap_or(&Pose::default()));
    Ok(frame_in_base.compose(&scan_in_frame).to_mount())
}

fn pose_transform(p: &Pose) -> Transform {
    Transform {
        translation: vec3(p.position.as_ref()),
        rotation: rotation(p.orientation.as_ref()),
    }
}

/// One LaserScan as scan number `index`, posed by `pose_at`.
fn to_scan(index: u64, s: &LaserScan, pose_at: &impl Fn(f64) -> scan::Pose2) -> Scan {
    let t_s = seconds(s.timestamp.as_ref());
    let n = s.ranges.len();
    let step = if n > 1 {
        (s.end_angle - s.start_angle) / (n - 1) as f64
    } else {
        0.0
    };
    let variant = Variant::nearest(n, step);
    let units = Units::Cm;
    let mut scan = Scan::with_variant(variant, units);
    scan.reset(index, variant, units, t_s);
    scan.beams
        .extend(s.ranges.iter().enumerate().map(|(i, &r)| Beam {
            angle_rad: s.start_angle + i as f64 * step + FRAC_PI_2,
            t_s,
            reading: ros2bag::reading(r, 0.0, f64::MAX),
        }));
    if step < 0.0 {
        scan.beams.reverse();
    }
    scan.motion = Motion::stationary(pose_at(t_s), t_s);
    scan
}
