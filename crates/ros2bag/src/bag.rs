//! The bag as a stream of scans.

use std::collections::VecDeque;
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

use mcap::MessageStream;
use scan::{Beam, Motion, Mount, Pose2, Reading, Scan, ScanSource, StampedPose, Units, Variant};

use crate::error::BagError;
use crate::files::{self, MCAP_MAGIC};
use crate::geometry::Transform;
use crate::msgs::{LASER_SCAN, LaserScanMsg, ODOMETRY};
use crate::survey::{self, RawMessage, Survey, read_file};
use crate::tf::{Samples, TfTree};

/// How to read a bag: which topics and frames.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BagOptions {
    /// The LaserScan topic; by default the bag's only one.
    pub scan_topic: Option<String>,
    /// The Odometry topic; by default the bag's only one, if it has one.
    /// Without one, poses come from /tf.
    pub odom_topic: Option<String>,
    /// The vehicle's frame, whose pose the scans carry.
    pub base_frame: String,
    /// The laser's frame, for the mount; by default the scans' `frame_id`.
    pub laser_frame: Option<String>,
    /// The frame poses are given in; by default `odom` if /tf has it, else
    /// `map`. With odometry, the odometry's own frame (another is an error).
    pub fixed_frame: Option<String>,
}

impl Default for BagOptions {
    fn default() -> BagOptions {
        BagOptions {
            scan_topic: None,
            odom_topic: None,
            base_frame: "base_link".to_string(),
            laser_frame: None,
            fixed_frame: None,
        }
    }
}

/// Where the scans' poses come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PoseSourceKind {
    /// A `nav_msgs/msg/Odometry` topic.
    Odometry {
        /// The topic.
        topic: String,
    },
    /// The transforms on /tf (and /tf_static).
    Tf,
}

#[derive(Debug)]
enum Poses {
    Odometry(Samples),
    Tf {
        tree: TfTree,
        fixed: String,
        base: String,
    },
}

impl Poses {
    /// The base frame's pose at `t_s` and whether it lay outside the data.
    fn at(&self, t_s: f64) -> (Pose2, bool) {
        let found = match self {
            Poses::Odometry(samples) => samples.at(t_s),
            Poses::Tf { tree, fixed, base } => tree
                .lookup(fixed, base, t_s)
                .ok()
                .map(|(t, outside, _)| (t, outside)),
        };
        let (t, outside) = found.unwrap_or((Transform::default(), true));
        (t.to_pose2(), outside)
    }
}

/// A ROS 2 bag read as a stream of scans ([`ScanSource`]).
#[derive(Debug)]
pub struct Ros2Bag {
    files: Vec<PathBuf>,
    scan_topic: String,
    pose_source: PoseSourceKind,
    poses: Poses,
    fixed_frame: String,
    laser_frame: String,
    mount: Option<Mount>,
    format: (Variant, Units),
    next_file: usize,
    pending: VecDeque<RawMessage>,
    pending_error: Option<BagError>,
    done: bool,
    delivered: u64,
    message: LaserScanMsg,
    last_t_s: Option<f64>,
    time_steps_back: u64,
    poses_extrapolated: u64,
}

impl Ros2Bag {
    /// Opens a bag: a folder (its `metadata.yaml` and `.mcap` files) or a
    /// single `.mcap` file, told apart by content. Reads the whole bag once
    /// for its odometry and transforms; scans are read as they are asked for.
    pub fn open(path: impl AsRef<Path>, options: &BagOptions) -> Result<Ros2Bag, BagError> {
        let path = path.as_ref();
        let files = files::bag_files(path)?;
        let survey = survey::survey(&files)?;
        let scan_topic = choose_scan_topic(path, &survey, options)?;
        let first = survey.first_scans[&scan_topic].clone();
        let message = LaserScanMsg::decode(&first.data).map_err(|source| BagError::Cdr {
            topic: scan_topic.clone(),
            index: 0,
            log_time_ns: first.log_time_ns,
            source,
        })?;
        let laser_frame = options
            .laser_frame
            .clone()
            .unwrap_or_else(|| message.header.frame_id.clone());
        let t0 = message.header.stamp_s;
        let mount = survey
            .tf
            .static_mount(&options.base_frame, &laser_frame, t0);
        let odom_topic = choose_odom_topic(&survey, options)?;
        let (pose_source, poses, fixed_frame) = match odom_topic {
            Some(topic) => odometry_poses(&survey, topic, options)?,
            None => tf_poses(survey.tf, options, t0)?,
        };
        Ok(Ros2Bag {
            files,
            scan_topic,
            pose_source,
            poses,
            fixed_frame,
            laser_frame,
            mount,
            format: (variant_of(&message), units_of(&message)),
            next_file: 0,
            pending: VecDeque::new(),
            pending_error: None,
            done: false,
            delivered: 0,
            message,
            last_t_s: None,
            time_steps_back: 0,
            poses_extrapolated: 0,
        })
    }

    /// The MCAP files, in reading order.
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    /// The LaserScan topic read.
    pub fn scan_topic(&self) -> &str {
        &self.scan_topic
    }

    /// Where the poses come from.
    pub fn pose_source(&self) -> &PoseSourceKind {
        &self.pose_source
    }

    /// The frame the poses are in.
    pub fn fixed_frame(&self) -> &str {
        &self.fixed_frame
    }

    /// The laser's frame.
    pub fn laser_frame(&self) -> &str {
        &self.laser_frame
    }

    /// The laser's mount on the base frame, from /tf_static, when the bag
    /// has a chain of fixed transforms from the base frame to the laser's
    /// and it is a mount (above the floor, tilt within ±90°).
    pub fn mount(&self) -> Option<Mount> {
        self.mount
    }

    /// How many scans had a stamp earlier than the scan before them.
    pub fn time_steps_back(&self) -> u64 {
        self.time_steps_back
    }

    /// How many scans lay (in part) outside the pose data's time span and
    /// took the nearest pose.
    pub fn poses_extrapolated(&self) -> u64 {
        self.poses_extrapolated
    }

    /// How many scans have been delivered.
    pub fn delivered(&self) -> u64 {
        self.delivered
    }

    /// Reads the next file's scan messages into `pending`, in log-time
    /// order; a read failure waits in `pending_error` behind them.
    fn load_next_file(&mut self) -> Result<(), BagError> {
        let path = &self.files[self.next_file];
        self.next_file += 1;
        let bytes = read_file(path)?;
        let stream = MessageStream::new(&bytes).map_err(|e| survey::mcap_error(path, &bytes, e))?;
        let mut scans = Vec::new();
        for message in stream {
            match message {
                Ok(m) if is_scan_of(&m.channel, &self.scan_topic) => scans.push(RawMessage {
                    log_time_ns: m.log_time,
                    data: m.data.into_owned(),
                }),
                Ok(_) => {}
                Err(e) => {
                    self.pending_error = Some(survey::mcap_error(path, &bytes, e));
                    break;
                }
            }
        }
        scans.sort_by_key(|m| m.log_time_ns);
        self.pending.extend(scans);
        Ok(())
    }

    fn fill(&mut self, raw: &RawMessage, scan: &mut Scan) -> Result<(), BagError> {
        let index = self.delivered;
        self.message
            .decode_into(&raw.data)
            .map_err(|source| BagError::Cdr {
                topic: self.scan_topic.clone(),
                index,
                log_time_ns: raw.log_time_ns,
                source,
            })?;
        let msg = &self.message;
        let stamp = msg.header.stamp_s;
        scan.reset(index, variant_of(msg), units_of(msg), stamp);
        scan.beams.extend(beams(msg));
        if msg.angle_increment < 0.0 {
            scan.beams.reverse();
        }
        scan.motion = self.motion(scan);
        if self.last_t_s.is_some_and(|last| stamp < last) {
            self.time_steps_back += 1;
        }
        self.last_t_s = Some(stamp);
        self.delivered += 1;
        Ok(())
    }

    /// The poses at the scan's first and last beam times.
    fn motion(&mut self, scan: &Scan) -> Motion {
        let times = scan.beams.iter().map(|b| b.t_s);
        let start = times.clone().fold(scan.t_s, f64::min);
        let end = times.fold(scan.t_s, f64::max);
        let (start_pose, outside_start) = self.poses.at(start);
        let (end_pose, outside_end) = self.poses.at(end);
        if outside_start || outside_end {
            self.poses_extrapolated += 1;
        }
        Motion {
            start: StampedPose {
                t_s: start,
                pose: start_pose,
            },
            end: StampedPose {
                t_s: end,
                pose: end_pose,
            },
        }
    }
}

impl ScanSource for Ros2Bag {
    type Error = BagError;

    /// The next scan. A damaged file ends the stream with its error after
    /// the scans before the damage; a malformed message is an error of its
    /// own, and the next call goes on with the message after it.
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, BagError> {
        loop {
            if let Some(raw) = self.pending.pop_front() {
                self.fill(&raw, scan)?;
                return Ok(true);
            }
            if let Some(e) = self.pending_error.take() {
                self.done = true;
                return Err(e);
            }
            if self.done || self.next_file >= self.files.len() {
                self.done = true;
                scan.beams.clear();
                scan.truth.clear();
                return Ok(false);
            }
            self.load_next_file()?;
        }
    }

    fn format(&self) -> (Variant, Units) {
        self.format
    }
}

fn is_scan_of(channel: &mcap::Channel<'_>, topic: &str) -> bool {
    channel.topic == topic
        && channel.message_encoding == "cdr"
        && channel
            .schema
            .as_ref()
            .is_some_and(|s| s.name == LASER_SCAN)
}

/// The beams of a LaserScan in its own order, angles in this project's
/// convention (ROS's counter-clockwise from forward, plus π/2).
fn beams(msg: &LaserScanMsg) -> impl Iterator<Item = Beam> + '_ {
    let (min, step) = (f64::from(msg.angle_min), f64::from(msg.angle_increment));
    let dt = f64::from(msg.time_increment);
    msg.ranges.iter().enumerate().map(move |(i, &r)| Beam {
        angle_rad: min + i as f64 * step + FRAC_PI_2,
        t_s: msg.header.stamp_s + i as f64 * dt,
        reading: reading(
            f64::from(r),
            f64::from(msg.range_min),
            f64::from(msg.range_max),
        ),
    })
}

/// A range as REP 117 reads it. A finite range within the limits is a
/// range; +∞ or beyond the maximum means nothing was seen within range,
/// which is [`Reading::NoEcho`]. NaN (an erroneous measurement), −∞ (an
/// object too close to measure) and ranges below the minimum say nothing
/// about where the beam went: [`Reading::Invalid`], not `NoEcho` (which a
/// mapper takes for free space along the beam) nor `Dazzled` (the LMS 200's
/// own report of a bright light, which a ROS driver does not pass on).
/// A scan that gives no limits (Foxglove's) reads with 0 and `f64::MAX`.
pub fn reading(range: f64, range_min: f64, range_max: f64) -> Reading {
    if range.is_nan() || range < range_min {
        Reading::Invalid
    } else if range > range_max {
        Reading::NoEcho
    } else {
        Reading::Range(range)
    }
}

/// The LMS 200 variant a scan is: the one whose beam count and step match,
/// else the nearest ([`Variant::nearest`]).
fn variant_of(msg: &LaserScanMsg) -> Variant {
    Variant::nearest(msg.ranges.len(), f64::from(msg.angle_increment))
}

/// Centimetres (whose 81.83 m cover most lidars), or millimetres when the
/// scan's maximum range fits in their 8.183 m.
fn units_of(msg: &LaserScanMsg) -> Units {
    if f64::from(msg.range_max) <= Units::Mm.max_range_m() {
        Units::Mm
    } else {
        Units::Cm
    }
}

fn choose_scan_topic(
    path: &Path,
    survey: &Survey,
    options: &BagOptions,
) -> Result<String, BagError> {
    let topics = survey.scan_topics();
    if let Some(topic) = &options.scan_topic {
        if topics.contains(topic) {
            return Ok(topic.clone());
        }
        return Err(BagError::NoSuchTopic {
            topic: topic.clone(),
            wanted: LASER_SCAN,
            candidates: topics,
        });
    }
    match topics.as_slice() {
        [one] => Ok(one.clone()),
        [] => Err(BagError::NoScanTopic {
            path: path.to_path_buf(),
            topics: survey.described_topics(),
        }),
        _ => Err(BagError::SeveralScanTopics { topics }),
    }
}

fn choose_odom_topic<'a>(
    survey: &'a Survey,
    options: &'a BagOptions,
) -> Result<Option<&'a str>, BagError> {
    let topics = survey.odometry_topics();
    if let Some(topic) = &options.odom_topic {
        if topics.contains(topic) {
            return Ok(Some(topic));
        }
        return Err(BagError::NoSuchTopic {
            topic: topic.clone(),
            wanted: ODOMETRY,
            candidates: topics,
        });
    }
    match topics.as_slice() {
        [] => Ok(None),
        [_] => Ok(survey.odometry.keys().next().map(String::as_str)),
        _ => Err(BagError::SeveralOdomTopics { topics }),
    }
}

fn odometry_poses(
    survey: &Survey,
    topic: &str,
    options: &BagOptions,
) -> Result<(PoseSourceKind, Poses, String), BagError> {
    let messages = survey.decode_odometry(topic)?;
    let frame = messages
        .first()
        .map(|m| m.header.frame_id.clone())
        .unwrap_or_default();
    if let Some(fixed) = options.fixed_frame.as_ref().filter(|f| **f != frame) {
        return Err(BagError::OdometryFrame {
            topic: topic.to_string(),
            frame,
            fixed: fixed.clone(),
        });
    }
    let mut samples = Samples::default();
    for m in messages {
        samples.push(m.header.stamp_s, m.pose);
    }
    samples.sort();
    let kind = PoseSourceKind::Odometry {
        topic: topic.to_string(),
    };
    Ok((kind, Poses::Odometry(samples), frame))
}

fn tf_poses(
    tree: TfTree,
    options: &BagOptions,
    t0: f64,
) -> Result<(PoseSourceKind, Poses, String), BagError> {
    let fixed = options.fixed_frame.clone().unwrap_or_else(|| {
        if tree.has_frame("odom") || !tree.has_frame("map") {
            "odom".to_string()
        } else {
            "map".to_string()
        }
    });
    let base = options.base_frame.clone();
    if let Err(e) = tree.lookup(&fixed, &base, t0) {
        return Err(BagError::NoTransform {
            base,
            fixed,
            frames_seen: e.frames_seen,
        });
    }
    let poses = Poses::Tf {
        tree,
        fixed: fixed.clone(),
        base,
    };
    Ok((PoseSourceKind::Tf, poses, fixed))
}

/// True when the MCAP file (or a bag folder's files) at `path` has a
/// `sensor_msgs/msg/LaserScan` channel in CDR: a ROS 2 recording, not one
/// of this project's own (Foxglove protobuf) recordings.
pub fn is_ros2_mcap(path: impl AsRef<Path>) -> bool {
    let Ok(files) = files::bag_files(path.as_ref()) else {
        return false;
    };
    files.iter().any(|f| file_has_ros2_scans(f))
}

fn file_has_ros2_scans(path: &Path) -> bool {
    mcap_has_channel(path, |c| {
        c.message_encoding == "cdr" && c.schema.as_ref().is_some_and(|s| s.name == LASER_SCAN)
    })
}

/// True when the MCAP file at `path` has a channel `wanted` accepts: from
/// its summary when it has one, else from its messages up to any damage.
pub fn mcap_has_channel(path: &Path, wanted: impl Fn(&mcap::Channel<'_>) -> bool) -> bool {
    let Ok(bytes) = read_file(path) else {
        return false;
    };
    if !bytes.starts_with(MCAP_MAGIC) {
        return false;
    }
    if let Ok(Some(summary)) = mcap::read::Summary::read(&bytes) {
        return summary.channels.values().any(|c| wanted(c));
    }
    let Ok(stream) = MessageStream::new(&bytes) else {
        return false;
    };
    stream.map_while(Result::ok).any(|m| wanted(&m.channel))
}
