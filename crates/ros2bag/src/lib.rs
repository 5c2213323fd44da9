//! ROS 2 bags in MCAP storage read as a stream of [`scan::Scan`]s, each
//! posed by odometry or by /tf; and the pieces a bag is written with: CDR
//! ([`cdr::CdrWriter`], [`encode`]), the `ros2msg` definitions
//! ([`schema`]) and `metadata.yaml` ([`metadata`]).
//!
//! # What it reads
//!
//! [`Ros2Bag::open`] takes a bag folder (its `metadata.yaml` and `.mcap`
//! files, read in the order `relative_file_paths` lists them, else sorted
//! by name) or a bare `.mcap` file, told apart by content: a folder, or a
//! file that starts with the MCAP magic. [`is_ros2_mcap`] tells a ROS 2
//! recording (a `sensor_msgs/msg/LaserScan` channel in CDR) from this
//! project's own Foxglove-protobuf recordings.
//!
//! Messages are CDR (XCDR1, either byte order), decoded by the small
//! decoder in [`cdr`]: `sensor_msgs/msg/LaserScan`, `nav_msgs/msg/Odometry`
//! and `tf2_msgs/msg/TFMessage` on `/tf` and `/tf_static`. Schemas are not
//! read: a channel is known by its schema's name.
//!
//! # Conventions
//!
//! Each LaserScan message becomes one scan, numbered from 0, at its header
//! stamp. ROS angles are counter-clockwise from the laser's x axis
//! (forward); this project's are 0 right, π/2 ahead, π left, so a beam's
//! [`scan::Beam::angle_rad`] is the ROS angle + π/2, beams in ascending
//! angle (reversed when `angle_increment` is negative). Beam `i` is timed
//! at stamp + i·`time_increment`. Readings follow REP 117 ([`reading`]).
//! The variant is the LMS 200 one whose beams match, else the nearest
//! ([`scan::Variant::nearest`]); units are centimetres unless the scan's
//! `range_max` fits in millimetres' 8.183 m. Ranges are delivered as the
//! bag holds them, not quantised to the units.
//!
//! The scan's motion is the pose of the base frame (`base_link`) in the
//! fixed frame at its first and last beam's time: from the Odometry topic
//! when the bag has one (its pose taken as the base frame's, in the
//! odometry's own frame), else from /tf through the chain of frames, each
//! moving transform interpolated between the samples either side
//! (translation linearly, rotation spherically, i.e. by yaw for a planar
//! robot). A scan outside the pose data's span takes the nearest pose and
//! is counted ([`Ros2Bag::poses_extrapolated`]). The laser's mount comes
//! from /tf_static ([`Ros2Bag::mount`]).
//!
//! # What it writes
//!
//! [`encode`] turns `sensor_msgs/msg/LaserScan`, `PointCloud2`,
//! `tf2_msgs/msg/TFMessage`, `nav_msgs/msg/Odometry`, `OccupancyGrid` and
//! `grid_map_msgs/msg/GridMap` into CDR (XCDR1, little-endian);
//! [`schema::definition`] gives each type's complete definition for the
//! MCAP schema record, [`schema::offered_qos_profiles`] its topic's QoS,
//! and [`metadata::BagMetadata`] the folder's `metadata.yaml`. Putting
//! them into an MCAP file is the recorder's job (the `record` crate).
//!
//! # Limitations
//!
//! - Each `.mcap` file is read into memory whole, twice: once at open for
//!   the odometry and transforms (all of them, so that a scan can be posed
//!   by samples after it), once as its scans are read.
//! - Scans are delivered in log-time order within a file, files in their
//!   listed order; stamps that step back are delivered and counted
//!   ([`Ros2Bag::time_steps_back`]).
//! - Only XCDR1 is read (no XCDR2 / DDS-XTypes headers); intensities are
//!   decoded but not delivered; the odometry's child frame and twist are
//!   not used; `/tf` frames with two parents keep the latest.
//! - A damaged file (cut short, a bad chunk) ends the stream with a
//!   [`BagError::Mcap`] after the scans read before the damage; files after
//!   it are not read.
//!
//! ```no_run
//! use ros2bag::{BagOptions, Ros2Bag};
//! use scan::{Scan, ScanSource};
//!
//! let mut bag = Ros2Bag::open("drive_bag", &BagOptions::default())?;
//! let (variant, units) = bag.format();
//! let mut scan = Scan::with_variant(variant, units);
//! while bag.next_scan(&mut scan)? {
//!     println!("{} at {:.3} s: {} beams", scan.index, scan.t_s, scan.beams.len());
//! }
//! # Ok::<(), ros2bag::BagError>(())
//! ```

mod bag;
pub mod cdr;
pub mod encode;
mod error;
mod files;
pub mod geometry;
pub mod metadata;
pub mod msgs;
pub mod schema;
mod survey;
pub mod tf;

pub use bag::{BagOptions, PoseSourceKind, Ros2Bag, is_ros2_mcap, mcap_has_channel, reading};
pub use error::BagError;
pub use files::{MCAP_MAGIC, relative_file_paths};
pub use survey::{TF_STATIC_TOPIC, TF_TOPIC, damage_offset};
