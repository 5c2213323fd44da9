//! Recording and replay of cowcatcher runs as MCAP files that Foxglove
//! opens as they are, and recording as ROS 2 bags.
//!
//! A [`Recorder`] writes what a run saw — scans, the vehicle's frames, the
//! scan points in the world, the map a few times a second, the world's
//! obstacles, ground truth, raw telegrams — with Foxglove's own message
//! schemas (protobuf, from the official `foxglove` crate) where Foxglove has
//! one, in zstd-compressed chunks with a summary and indexes. A [`Replay`]
//! reads a recording back as a [`scan::ScanSource`], so the mapper (and the
//! judge, when the recording holds ground truth) runs over it exactly as
//! it ran live. [`ForeignScans`] reads the scans of an MCAP from another
//! tool (`foxglove.LaserScan`, posed by `foxglove.FrameTransform(s)`).
//!
//! ```
//! use map::{MapConfig, Mapper, synth::Scene};
//! use record::{Frame, RecordOptions, Recorder, Replay, RunInfo};
//! use scan::{Motion, Mount, Pose2, Scan, ScanSource, Units, Variant};
//!
//! let path = std::env::temp_dir().join(format!("record-doc-{}.mcap", std::process::id()));
//! let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
//! let variant = Variant::FOV180_RES05;
//! let mut info = RunInfo::new("simulation", variant, Units::Mm, mount);
//! info.map = Some(MapConfig::default());
//!
//! let scene = Scene::hallway_with_table();
//! let mut mapper = Mapper::new(MapConfig::default(), mount).unwrap();
//! let mut recorder = Recorder::create(&path, &info, RecordOptions::default()).unwrap();
//! let mut recorded = Vec::new();
//! for i in 0..3u64 {
//!     let t = i as f64 * variant.scan_duration_s();
//!     let motion = Motion::stationary(Pose2::default(), t);
//!     let scan = scene.scan(variant, Units::Mm, &mount, motion, i, t);
//!     mapper.integrate(&scan);
//!     let frame = Frame { grid: Some(mapper.grid()), ..Frame::scan(&scan) };
//!     recorder.scan(&frame).unwrap();
//!     recorded.push(scan);
//! }
//! let totals = recorder.finish(Some(&"a report")).unwrap();
//! assert_eq!(totals.scans, 3);
//!
//! let mut replay = Replay::open(&path).unwrap();
//! assert_eq!(replay.info().mount, Some(mount));
//! assert!(replay.truncation().is_none());
//! let mut scan = Scan::with_variant(variant, Units::Mm);
//! let mut replayed = Vec::new();
//! while replay.next_scan(&mut scan).unwrap() {
//!     replayed.push(scan.clone());
//! }
//! assert_eq!(replayed, recorded);
//! # std::fs::remove_file(&path).unwrap();
//! ```
//!
//! # Channels
//!
//! | topic          | schema                       | encoding | frame       | what |
//! |----------------|------------------------------|----------|-------------|------|
//! | `/scan`        | `foxglove.LaserScan`         | protobuf | `laser`     | each scan, stamped at its start |
//! | `/tf`          | `foxglove.FrameTransforms`   | protobuf | —           | `world`→`base_link` (odometry at the scan's start), `base_link`→`laser` (the mount), with every scan |
//! | `/points`      | `foxglove.PointCloud`        | protobuf | `world`     | each scan's returns in the world, fields `x y z range` (FLOAT32) |
//! | `/map`         | `foxglove.Grid`              | protobuf | `world`     | the map's layers every [`RecordOptions::map_period_s`] (4 Hz): see [`grid`] |
//! | `/world`       | `foxglove.SceneUpdate`       | protobuf | `world`     | the world's obstacles, entity id = obstacle id, metadata `kind` and `index` |
//! | `/lms200/scan` | `cowcatcher.Lms200Scan`      | json     | —           | each scan beam for beam (angle, time, range, status) with its motion: what replay reads |
//! | `/truth`       | `cowcatcher.BeamTruth`       | json     | —           | per-beam ground truth (hit `nothing`/`floor`/`obstacle`, obstacle index and id or null, noise-free range or null) and the true pose |
//! | `/lms200/raw`  | `cowcatcher.Lms200Telegram`  | json     | —           | telegrams as the host received them (hex, STX to CRC) with their receive time |
//! | `/hallway`     | `cowcatcher.Hallway`         | json     | —           | with every `/map` frame (not the final one): the map's hallway layer, the free corridor ahead of the scan's odometry pose (stations every 0.25 m up to 8 m: how far ahead, the centre in the world, free left and right, the width; [`map::hallway`]) |
//!
//! Channels appear at their first message: a device recording has no
//! `/truth` or `/world`. Message log times are the scans' own clock in
//! nanoseconds (a simulated run starts at 0, i.e. 1970-01-01 in
//! Foxglove's timeline); they never decrease within a file (a message
//! stamped earlier than the previous one is logged at the previous one's
//! time; its header keeps its own stamp).
//!
//! **Angles.** The LMS 200's beam angle α (0° right, 90° ahead, 180° left)
//! is the LaserScan bearing α − 90° about the laser's z axis, counted
//! counter-clockwise from its x axis (the 90° beam): `start_angle` is
//! −90° for the 180° field and −50° for the 100° field.
//!
//! **No return.** A beam without echo is `+inf` in `/scan` (REP 117's
//! "nothing within range": it has no finite position, so no point is
//! drawn, and it stays apart from the errors); a dazzled or invalid value
//! is NaN (REP 117's erroneous measurement). `/lms200/scan` keeps the device's status word.
//! The LMS 200 sends no intensities: `intensities` is empty.
//!
//! **Metadata.** At the start of the file, before any message, the
//! metadata record `cowcatcher.run` ([`RunInfo`]: `format`, `source`,
//! `variant`, `units`, `mount` and `map` as JSON, `seed`, the scenario and
//! world paths, `program`, and any extra keys) and the attachments
//! `scenario.toml` and `world.toml` (their texts); at the end the
//! attachment `report.json` (the final report) and the metadata record
//! `cowcatcher.recording` (the totals, including map frames dropped).
//!
//! # The ROS 2 profile
//!
//! With [`RecordOptions::profile`] [`Profile::Ros2`] the recording is a
//! ROS 2 bag: the folder given, with `metadata.yaml` (rosbag2 version 5)
//! and `<folder>_0.mcap` (MCAP profile `ros2`), CDR messages whose schemas
//! are the types' complete `ros2msg` definitions, each channel's
//! `offered_qos_profiles` in its metadata. Frames follow REP 105 (`odom`
//! → `base_link` → `laser`). See [`Ros2Topic`] for the topics:
//! `/scan` (`sensor_msgs/msg/LaserScan`), `/points`
//! (`sensor_msgs/msg/PointCloud2`), `/tf` and `/tf_static`
//! (`tf2_msgs/msg/TFMessage`), `/odom` (`nav_msgs/msg/Odometry`), `/map`
//! (`nav_msgs/msg/OccupancyGrid`: 100 lethal, 0 free, −1 unknown) and
//! `/elevation` (`grid_map_msgs/msg/GridMap`, the layers of
//! [`ros2::ELEVATION_LAYERS`]). The run's metadata record and attachments
//! are in the MCAP file as in the Foxglove profile. A device's bag is
//! stamped on the wall clock ([`RunInfo::clock_unix_s`]); a simulated
//! run's from 0. No ground truth, obstacles or raw telegrams are written,
//! so [`Replay`] does not read a bag: `ros2bag` does.
//!
//! # Recording a scenario run
//!
//! The runner's observer hook is where a recorder plugs in: a
//! [`RunRecorder`] records each scan with the map, the world and the
//! truth, and the final report; the observer cannot fail, so it keeps the
//! first error for after the run. [`RunInfo::of_scenario`] is what it
//! writes first, the scenario's and world's texts included, and
//! [`RunTargets`] where the recordings of several scenarios go (never over
//! an input, never over a file that is not a recording: [`check_target`]).
//! A [`LiveObserver`] publishes the run to a [`LiveView`] instead.
//!
//! ```no_run
//! use record::RunRecorder;
//! use scenario::{RunOptions, Scenario};
//!
//! let scenario = Scenario::load("scenarios/nist_hallway.toml".as_ref())?;
//! let mut recorder = RunRecorder::start("run.mcap".as_ref(), &scenario, "example 0.1")?;
//! scenario::run(&scenario, RunOptions::default(), &mut recorder)?;
//! let totals = recorder.finished()?;
//! println!("{} scans, {} map frames", totals.scans, totals.map_frames);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Recording a device
//!
//! A [`DeviceTap`] is what the LMS 200 driver is opened with: it collects
//! the raw telegrams until the device is set up; its [`DeviceRecording`]
//! then records each scan, its map and the telegrams, and the driver's
//! counts as the report.
//!
//! # Replaying
//!
//! A simulated run's recording is judged again by [`JudgedReplay`]: its
//! scans over the world rebuilt from the recording ([`ReplaySource`], a
//! [`scenario::JudgedSource`]) give the live run's verdicts, and
//! [`JudgedReplay::diff_from_recorded`] says where they differ from the
//! report the run recorded. A recording without truth (a device's) is
//! mapped by [`MappedReplay`], with a census of the final map.
//!
//! # Writing off the run's thread
//!
//! [`Recorder::scan`] copies the scan (and, when a map frame is due, packs
//! the map's layers, about 2 MB for the default 320 × 320 window) and
//! queues them; encoding, compression and writing happen on a writer
//! thread. The queue is bounded ([`RecordOptions::queue_capacity`]): when
//! it is full, a due map frame is dropped and counted (the next one is
//! offered a map period later); scans, scenes and raw telegrams are never
//! dropped: the call waits until the writer has room. Every
//! [`RecordOptions::flush_period_s`] of recorded time the current chunk is
//! closed and flushed, so a program killed mid-run loses at most about
//! that much. Output is deterministic: the same run gives the same bytes,
//! unless map frames were dropped (which depends on how fast the disk and
//! the writer thread were).
//!
//! # Watching a run live
//!
//! A [`LiveView`] serves the Foxglove channels of a recording (`/scan`,
//! `/tf`, `/points`, `/map`, `/world`, same schemas, same builders, same
//! schedule) over Foxglove's WebSocket protocol on 127.0.0.1 while the run
//! goes, paced at real time × a speed (see [`live`]). The run's thread
//! builds and encodes the messages, only for channels a client subscribed
//! to; the `foxglove` crate's server (no TLS) sends them.
//!
//! # Faults
//!
//! A recording cut short (killed, disk full) is read up to its last
//! complete chunk; [`Replay::truncation`] says at which byte it was cut and
//! why. A file that is not MCAP, or holds no scans, is refused with an
//! error naming the file; channels of other schemas in a foreign MCAP are
//! ignored. No input makes the reader panic; a chunk claiming more than
//! [`MAX_CHUNK_BYTES`] uncompressed is taken for damage.
//!
//! # Limitations
//!
//! - A recording's scans are replayed in file order; a file whose scan
//!   messages are not in time order is replayed in that order.
//! - Replay reads only the project's `/lms200/scan` channel: a foreign
//!   MCAP with `foxglove.LaserScan` or ROS scans alone holds no scans for it.
//! - Opening reads the whole file once (decompressing every chunk) to find
//!   its readable end and its metadata; then the scans are decoded a chunk
//!   at a time. The report at the end of the file is available as soon as
//!   it is opened.
//! - When a cut falls between a scan and its truth, that last scan is left
//!   out of a recording that holds truth.
//! - `/points` are FLOAT32: about 0.1 mm resolution at 1 km from the origin.
//! - Numbers are written as JSON in the project's channels: a NaN or
//!   infinite value in a scan's times, poses or ranges (which no source
//!   produces) is written as `null`, and that scan then does not replay
//!   (replay stops there with an error naming the message).
//! - Map frames are the mapper's window only (cells outside it are gone);
//!   elevations of unknown cells are NaN.
//! - The live view sends nothing from before a client subscribed (the
//!   world's full scene comes again every scene period); a slow client
//!   loses the oldest messages of its queue (the `foxglove` crate's
//!   backlog), never slows the run. It serves the Foxglove channels only,
//!   not `/lms200/scan`, `/truth` or `/lms200/raw`.

mod bag_folder;
pub mod channels;
pub mod convert;
mod device;
mod file;
mod foreign;
pub mod grid;
mod info;
mod judged_replay;
pub mod live;
mod mapped_replay;
mod recorder;
mod records;
mod replay;
pub mod ros2;
mod run;
mod schedule;
mod target;

pub use channels::{ChannelSpec, Topic};
pub use device::{DeviceRecording, DeviceTap};
pub use file::{FileError, MAX_CHUNK_BYTES, Truncation, is_mcap_file};
pub use foreign::{ForeignError, ForeignScans, has_foxglove_scans};
pub use grid::{
    CELL_STRIDE, CLASS_CODES, ExtraLayers, FUSED_CELL_STRIDE, MapSnapshot, TYPE_CODES, class_code,
    grid_fields_of,
};
pub use info::{
    FORMAT, REPORT_ATTACHMENT, RUN_METADATA, RunInfo, SCENARIO_ATTACHMENT, TOTALS_METADATA,
    TextFile, WORLD_ATTACHMENT,
};
pub use judged_replay::{JudgeReplayError, JudgedReplay, ReplaySource};
pub use live::{LIVE_HOST, LIVE_TOPICS, LiveError, LiveOptions, LiveView, Pace};
pub use mapped_replay::{MapReplayError, MappedReplay};
pub use recorder::{Frame, Profile, RecordError, RecordOptions, RecordTotals, Recorder};
pub use records::{HALLWAY_MOST_HALF_WIDTH_M, HALLWAY_REACH_M, HallwayRecord, HallwayStation};
pub use replay::{RawReplay, RawTelegram, RecordingCounts, RecordingInfo, Replay, ReplayError};
pub use ros2::Ros2Topic;
pub use run::{LiveObserver, RunRecorder};
pub use target::{
    RunTargets, Target, TargetError, check_bag_target, check_target, check_target_for,
};
