//! The recorder: the run's thread hands copies of what it saw to a bounded
//! queue; a writer thread turns them into messages of the recording's
//! profile (Foxglove's, or ROS 2's) and MCAP.

use std::borrow::Cow;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;

use foxglove::Encode;
use map::types::TypeLayer;
use map::{Fusion, Grid};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions, Writer};
use scan::{Mount, Pose2, Scan};
use serde::Serialize;
use world::World;

use crate::bag_folder::BagFolder;
use crate::channels::{ChannelSpec, Topic};
use crate::convert::{
    SceneObstacle, frame_transforms, laser_scan, nanos, point_cloud, scene_update,
};
use crate::grid::{ExtraLayers, MapSnapshot};
use crate::info::{
    REPORT_ATTACHMENT, RUN_METADATA, RunInfo, SCENARIO_ATTACHMENT, TOTALS_METADATA,
    WORLD_ATTACHMENT,
};
use crate::records::{HallwayRecord, RawRecord, ScanRecord, TruthRecord, to_hex};
use crate::ros2::{self, Ros2Map, Ros2Topic};
use crate::schedule::{SceneDue, Schedule};

/// What a recording is written as.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum Profile {
    /// One MCAP file with Foxglove's schemas and the project's own
    /// channels (see the crate documentation): what replay and the judge
    /// read back whole.
    #[default]
    Foxglove,
    /// A ROS 2 bag: a folder with `metadata.yaml` and one MCAP file of CDR
    /// messages with `ros2msg` schemas, on the standard topics (see
    /// [`Ros2Topic`]). It holds no ground truth, obstacles or raw
    /// telegrams.
    Ros2,
}

impl Profile {
    /// Its name on the command line: `foxglove` or `ros2`.
    pub fn name(self) -> &'static str {
        match self {
            Profile::Foxglove => "foxglove",
            Profile::Ros2 => "ros2",
        }
    }
}

impl std::str::FromStr for Profile {
    type Err = String;
    fn from_str(s: &str) -> Result<Profile, String> {
        match s {
            "foxglove" => Ok(Profile::Foxglove),
            "ros2" => Ok(Profile::Ros2),
            _ => Err(format!(
                "`{s}`: the profiles are foxglove (one MCAP file, the default) and ros2 (a ROS 2 bag folder)"
            )),
        }
    }
}

/// How a recording is written.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RecordOptions {
    /// Seconds between two `/map` frames (default 0.25: 4 Hz).
    pub map_period_s: f64,
    /// Seconds between two full `/world` scenes (default 1.0); moving
    /// obstacles are also updated every map period.
    pub scene_period_s: f64,
    /// Seconds of recorded time after which the current chunk is closed
    /// and the file flushed (default 1.0): what a killed program loses at most.
    pub flush_period_s: f64,
    /// Events the queue between the run and the writer holds (default 64).
    pub queue_capacity: usize,
    /// Target uncompressed size of a chunk, bytes (default 1 MiB).
    pub chunk_size_bytes: u64,
    /// zstd level (default 3).
    pub zstd_level: u32,
    /// What the recording is written as (default [`Profile::Foxglove`]).
    pub profile: Profile,
}

impl Default for RecordOptions {
    fn default() -> RecordOptions {
        RecordOptions {
            map_period_s: 0.25,
            scene_period_s: 1.0,
            flush_period_s: 1.0,
            queue_capacity: 64,
            chunk_size_bytes: 1 << 20,
            zstd_level: 3,
            profile: Profile::Foxglove,
        }
    }
}

/// Why a recording could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be created.
    #[error("cannot create the recording {path}: {source}")]
    Create {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Writing failed (a full disk, a closed pipe, …).
    #[error("cannot write the recording {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: mcap::McapError,
    },
    /// Closing failed: the last data may not have reached the disk.
    #[error("cannot close the recording {path}: {source}")]
    Close {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A message could not be encoded.
    #[error("cannot encode a {topic} message for {path}: {detail}")]
    Encode {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: &'static str,
        /// Why.
        detail: String,
    },
    /// The writer stopped earlier; [`Recorder::finish`] gives the reason.
    #[error("the recording {path} stopped after an earlier error")]
    Stopped {
        /// The file.
        path: PathBuf,
    },
    /// The writer thread panicked.
    #[error("the writer of the recording {path} failed unexpectedly")]
    WriterPanicked {
        /// The file.
        path: PathBuf,
    },
    /// The run ended without finishing its recording.
    #[error("the recording {path} was not finished")]
    Unfinished {
        /// The file.
        path: PathBuf,
    },
}

/// What one call of [`Recorder::scan`] hands over: the scan, and what the
/// run knows beside it.
#[derive(Copy, Clone)]
pub struct Frame<'a> {
    /// The scan, with its motion (odometry) and, from a simulator, its truth.
    pub scan: &'a Scan,
    /// The map after the scan, when the run maps: recorded every map period.
    pub grid: Option<&'a Grid>,
    /// The world at the scan's time, for a simulated run: its obstacles are
    /// recorded, and name the truth's hits.
    pub world: Option<&'a World>,
    /// The vehicle's true pose at the scan's end, for a simulated run.
    pub true_pose: Option<Pose2>,
    /// The type layer beside the map, when the run keeps one: its fields
    /// go with the map's (`type`, `type_confidence`, `type_cost`).
    pub types: Option<&'a TypeLayer>,
}

impl<'a> Frame<'a> {
    /// A frame holding only a scan.
    pub fn scan(scan: &'a Scan) -> Frame<'a> {
        Frame {
            scan,
            grid: None,
            world: None,
            true_pose: None,
            types: None,
        }
    }
}

/// What a finished recording holds.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RecordTotals {
    /// Scans written.
    pub scans: u64,
    /// Map frames written.
    pub map_frames: u64,
    /// Map frames dropped because the queue was full.
    pub map_frames_dropped: u64,
    /// Scene updates written.
    pub scene_updates: u64,
    /// Raw telegrams written.
    pub raw_telegrams: u64,
    /// Messages written, all channels.
    pub messages: u64,
}

impl RecordTotals {
    /// One line on what the recording at `path` holds: scans, map frames
    /// (and how many were dropped), raw telegrams.
    pub fn describe(&self, path: &Path) -> String {
        let dropped = if self.map_frames_dropped > 0 {
            format!(
                " ({} dropped: the writer fell behind)",
                self.map_frames_dropped
            )
        } else {
            String::new()
        };
        let raw = if self.raw_telegrams > 0 {
            format!(", {} raw telegrams", self.raw_telegrams)
        } else {
            String::new()
        };
        format!(
            "{} scans, {} map frames{dropped}{raw} to {}",
            self.scans,
            self.map_frames,
            path.display()
        )
    }
}

enum Event {
    Scan(Box<ScanEvent>),
    Map(Box<MapFrame>),
    Scene(Box<SceneEvent>),
    Raw(RawRecord),
    Finish {
        report_json: Option<String>,
        map_frames_dropped: u64,
    },
}

/// The map's layers packed on the run's thread for the recording's profile
/// (with the hallway ahead of the vehicle, when its pose is known).
enum MapFrame {
    Foxglove(MapSnapshot, Option<HallwayRecord>),
    Ros2(Ros2Map),
}

impl MapFrame {
    fn of(
        profile: Profile,
        (grid, extra): (&Grid, ExtraLayers<'_>),
        t_s: f64,
        pose: Option<&Pose2>,
    ) -> MapFrame {
        match profile {
            Profile::Foxglove => MapFrame::Foxglove(
                MapSnapshot::of_layers(grid, extra, t_s),
                pose.map(|p| HallwayRecord::of(grid, p, t_s)),
            ),
            Profile::Ros2 => MapFrame::Ros2(Ros2Map::of(grid, t_s)),
        }
    }
}

struct ScanEvent {
    scan: Scan,
    true_pose: Option<Pose2>,
}

struct SceneEvent {
    t_s: f64,
    obstacles: Vec<SceneObstacle>,
    /// Every obstacle's id by index, sent with the first full scene.
    ids: Option<Vec<String>>,
}

/// Records a run to an MCAP file (see the crate documentation for the
/// channels).
///
/// The calls copy what they need and queue it; a writer thread encodes,
/// compresses and writes. When the queue is full a map frame is dropped
/// (and counted); scans, scenes and raw telegrams wait for room, so the run
/// slows down rather than lose one. After a write error every call returns
/// [`RecordError::Stopped`] and [`Recorder::finish`] the error itself.
pub struct Recorder {
    path: PathBuf,
    profile: Profile,
    /// Added to every time before it is written: the wall clock's time of
    /// the scans' zero in a ROS 2 bag of a device, else 0.
    clock_offset_s: f64,
    tx: Option<SyncSender<Event>>,
    thread: Option<JoinHandle<Result<RecordTotals, RecordError>>>,
    schedule: Schedule,
    map_frames_dropped: u64,
    /// The a priori map fused into the run's map, whose layers the map
    /// frames carry beside the map's own.
    fusion: Option<Fusion>,
}

impl Recorder {
    /// Records the prior `fusion` holds, fused, in every map frame from
    /// now on (the `prior` and `fused_cost` fields of the Foxglove grid).
    pub fn set_fusion(&mut self, fusion: Fusion) {
        self.fusion = Some(fusion);
    }

    /// Whether the map frames carry a prior's layers.
    pub fn has_fusion(&self) -> bool {
        self.fusion.is_some()
    }

    /// Creates (or replaces) the recording at `path` and writes the run's
    /// description to it: a file, or for [`Profile::Ros2`] a bag folder
    /// (made if missing; an earlier bag's files are removed first).
    pub fn create(
        path: &Path,
        info: &RunInfo,
        options: RecordOptions,
    ) -> Result<Recorder, RecordError> {
        let create_error = |source| RecordError::Create {
            path: path.to_path_buf(),
            source,
        };
        let bag = match options.profile {
            Profile::Foxglove => None,
            Profile::Ros2 => Some(BagFolder::prepare(path).map_err(create_error)?),
        };
        let file_path = bag
            .as_ref()
            .map_or_else(|| path.to_path_buf(), BagFolder::file_path);
        let file = File::create(&file_path).map_err(create_error)?;
        let write_error = |source| RecordError::Write {
            path: path.to_path_buf(),
            source,
        };
        let mut writer = mcap_options(&options)
            .create(BufWriter::new(file))
            .map_err(write_error)?;
        write_run_info(&mut writer, info).map_err(write_error)?;
        let (tx, rx) = sync_channel(options.queue_capacity.max(1));
        let mut state = WriterState::new(path.to_path_buf(), writer, info.mount, options);
        state.bag = bag;
        let thread = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || state.run(rx))
            .map_err(|source| RecordError::Create {
                path: path.to_path_buf(),
                source,
            })?;
        Ok(Recorder {
            path: path.to_path_buf(),
            profile: options.profile,
            clock_offset_s: match options.profile {
                Profile::Ros2 => info.clock_unix_s.unwrap_or(0.0),
                Profile::Foxglove => 0.0,
            },
            fusion: None,
            tx: Some(tx),
            thread: Some(thread),
            schedule: Schedule::new(options.map_period_s, options.scene_period_s),
            map_frames_dropped: 0,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Records a scan (`/scan`, `/tf`, `/points`, `/lms200/scan`, and
    /// `/truth` when the scan has truth) and, when their periods are due,
    /// the map (`/map`, and its hallway ahead of the scan's odometry pose on
    /// `/hallway`) and the world's obstacles (`/world`).
    pub fn scan(&mut self, frame: &Frame<'_>) -> Result<(), RecordError> {
        let scan = frame.scan;
        let end_s = scan.motion.end.t_s.max(scan.t_s);
        if let Some(world) = frame.world {
            self.world(world, scan.t_s)?;
        }
        let mut copy = scan.clone();
        if self.clock_offset_s != 0.0 {
            copy.shift_time(self.clock_offset_s);
        }
        self.send(Event::Scan(Box::new(ScanEvent {
            scan: copy,
            true_pose: frame.true_pose,
        })))?;
        if let Some(grid) = frame.grid
            && self.schedule.map_due(end_s)
        {
            let t_s = end_s + self.clock_offset_s;
            let pose = scan.motion.end.pose;
            let extra = ExtraLayers {
                fusion: self.fusion.as_ref(),
                types: frame.types,
            };
            let layers = (grid, extra);
            self.offer_map(MapFrame::of(self.profile, layers, t_s, Some(&pose)))?;
        }
        Ok(())
    }

    /// Records the world's obstacles when due: all of them every scene
    /// period (the first call always), the moving ones every map period.
    /// A ROS 2 bag holds no obstacles.
    pub fn world(&mut self, world: &World, t_s: f64) -> Result<(), RecordError> {
        if self.profile == Profile::Ros2 {
            return Ok(());
        }
        let ids = self
            .schedule
            .first_scene()
            .then(|| world.obstacles().iter().map(|o| o.id.clone()).collect());
        let Some(due) = self.schedule.scene_due(t_s) else {
            return Ok(());
        };
        let obstacles = SceneObstacle::all(world, due == SceneDue::Moving);
        if obstacles.is_empty() && ids.is_none() {
            return Ok(());
        }
        self.send(Event::Scene(Box::new(SceneEvent {
            t_s,
            obstacles,
            ids,
        })))
    }

    /// Records the map now, whatever the map period (e.g. the final map).
    /// Waits for room in the queue.
    pub fn map(&mut self, grid: &Grid, t_s: f64) -> Result<(), RecordError> {
        let t_s = t_s + self.clock_offset_s;
        self.send(Event::Map(Box::new(MapFrame::of(
            self.profile,
            (
                grid,
                ExtraLayers {
                    fusion: self.fusion.as_ref(),
                    types: None,
                },
            ),
            t_s,
            None,
        ))))
    }

    /// Records a telegram as the host received it (`/lms200/raw`): `t_s` is
    /// when its last byte arrived, on the scans' clock. A ROS 2 bag holds
    /// no raw telegrams.
    pub fn raw_telegram(&mut self, t_s: f64, bytes: &[u8]) -> Result<(), RecordError> {
        if self.profile == Profile::Ros2 {
            return Ok(());
        }
        self.send(Event::Raw(RawRecord {
            t_s,
            data_hex: to_hex(bytes),
        }))
    }

    /// Writes the report (any serializable value, stored as the attachment
    /// `report.json`), the totals, the summary and the indexes, and closes
    /// the file.
    pub fn finish<R: Serialize + ?Sized>(
        mut self,
        report: Option<&R>,
    ) -> Result<RecordTotals, RecordError> {
        let report_json = report.and_then(|r| serde_json::to_string_pretty(r).ok());
        let finish = Event::Finish {
            report_json,
            map_frames_dropped: self.map_frames_dropped,
        };
        let sent = self.tx.take().map(|tx| tx.send(finish).is_ok());
        let result = self.join();
        match (sent, result) {
            (_, Err(e)) => Err(e),
            (Some(true), Ok(totals)) => Ok(totals),
            _ => Err(RecordError::Stopped {
                path: self.path.clone(),
            }),
        }
    }

    /// Why the recorder stopped. After a write error its calls say only
    /// that it stopped; finishing it (without a report) gives the error
    /// itself (a full disk, say).
    pub fn into_stop_cause(self) -> RecordError {
        let path = self.path.clone();
        self.finish::<()>(None)
            .err()
            .unwrap_or(RecordError::Stopped { path })
    }

    fn offer_map(&mut self, snapshot: MapFrame) -> Result<(), RecordError> {
        let Some(tx) = &self.tx else {
            return Err(self.stopped());
        };
        match tx.try_send(Event::Map(Box::new(snapshot))) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(_)) => {
                self.map_frames_dropped += 1;
                Ok(())
            }
            Err(TrySendError::Disconnected(_)) => Err(self.stopped()),
        }
    }

    fn send(&mut self, event: Event) -> Result<(), RecordError> {
        match &self.tx {
            Some(tx) if tx.send(event).is_ok() => Ok(()),
            _ => Err(self.stopped()),
        }
    }

    fn stopped(&self) -> RecordError {
        RecordError::Stopped {
            path: self.path.clone(),
        }
    }

    fn join(&mut self) -> Result<RecordTotals, RecordError> {
        self.tx = None;
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            Some(Err(_)) => Err(RecordError::WriterPanicked {
                path: self.path.clone(),
            }),
            None => Err(self.stopped()),
        }
    }
}

impl Drop for Recorder {
    /// A recorder dropped without [`Recorder::finish`] still closes its
    /// file properly (without a report).
    fn drop(&mut self) {
        if self.thread.is_some() {
            if let Some(tx) = self.tx.take() {
                let _ = tx.send(Event::Finish {
                    report_json: None,
                    map_frames_dropped: self.map_frames_dropped,
                });
            }
            let _ = self.join();
        }
    }
}

fn mcap_options(options: &RecordOptions) -> WriteOptions {
    let profile = match options.profile {
        Profile::Foxglove => "",
        Profile::Ros2 => "ros2",
    };
    WriteOptions::new()
        .profile(profile)
        .compression(Some(Compression::Zstd))
        .compression_level(options.zstd_level)
        // Compress on the writer thread itself: deterministic, and no
        // threads competing with the run.
        .compression_threads(0)
        .chunk_size(Some(options.chunk_size_bytes.max(4096)))
        .library(format!(
            "cowcatcher-record/{} {}",
            env!("CARGO_PKG_VERSION"),
            mcap::LIBRARY_IDENTIFIER
        ))
}

fn write_run_info<W: Write + std::io::Seek>(
    writer: &mut Writer<W>,
    info: &RunInfo,
) -> mcap::McapResult<()> {
    writer.write_metadata(&Metadata {
        name: RUN_METADATA.into(),
        metadata: info.to_metadata(),
    })?;
    for (name, file) in [
        (SCENARIO_ATTACHMENT, &info.scenario),
        (WORLD_ATTACHMENT, &info.world),
    ] {
        if let Some(file) = file {
            writer.attach(&Attachment {
                log_time: 0,
                create_time: 0,
                name: name.into(),
                media_type: "application/toml".into(),
                data: Cow::Borrowed(file.text.as_bytes()),
            })?;
        }
    }
    Ok(())
}

/// A channel of either profile.
#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Channel {
    Foxglove(Topic),
    Ros2(Ros2Topic),
}

impl Channel {
    fn spec(self) -> ChannelSpec {
        match self {
            Channel::Foxglove(t) => t.spec(),
            Channel::Ros2(t) => t.spec(),
        }
    }
}

/// What the writer knows of a channel it added.
struct ChannelState {
    id: u16,
    sequence: u32,
    messages: u64,
}

/// The writer thread's state.
struct WriterState {
    path: PathBuf,
    writer: Writer<BufWriter<File>>,
    mount: Mount,
    options: RecordOptions,
    /// The bag folder, for the ROS 2 profile.
    bag: Option<BagFolder>,
    /// The channels in the order they were added.
    channels: Vec<(Channel, ChannelState)>,
    first_log_ns: Option<u64>,
    last_log_ns: u64,
    next_flush_s: f64,
    obstacle_ids: Vec<String>,
    buf: Vec<u8>,
    totals: RecordTotals,
}

impl WriterState {
    fn new(
        path: PathBuf,
        writer: Writer<BufWriter<File>>,
        mount: Mount,
        options: RecordOptions,
    ) -> WriterState {
        WriterState {
            path,
            writer,
            mount,
            options,
            bag: None,
            channels: Vec::new(),
            first_log_ns: None,
            last_log_ns: 0,
            next_flush_s: f64::NEG_INFINITY,
            obstacle_ids: Vec::new(),
            buf: Vec::with_capacity(64 * 1024),
            totals: RecordTotals::default(),
        }
    }

    fn run(mut self, rx: Receiver<Event>) -> Result<RecordTotals, RecordError> {
        let mut finish = (None, 0);
        for event in rx.iter() {
            match event {
                Event::Scan(e) => self.write_scan(&e.scan, e.true_pose)?,
                Event::Map(frame) => self.write_map(*frame)?,
                Event::Scene(e) => self.write_scene(*e)?,
                Event::Raw(raw) => self.write_raw(&raw)?,
                Event::Finish {
                    report_json,
                    map_frames_dropped,
                } => {
                    finish = (report_json, map_frames_dropped);
                    break;
                }
            }
        }
        self.close(finish.0, finish.1)
    }

    fn write_scan(&mut self, scan: &Scan, true_pose: Option<Pose2>) -> Result<(), RecordError> {
        let t = scan.t_s;
        match self.options.profile {
            Profile::Foxglove => self.write_foxglove_scan(scan, true_pose)?,
            Profile::Ros2 => self.write_ros2_scan(scan)?,
        }
        self.totals.scans += 1;
        if t >= self.next_flush_s {
            if self.next_flush_s.is_finite() {
                self.writer.flush().map_err(|e| self.write_error(e))?;
            }
            self.next_flush_s = t + self.options.flush_period_s.max(0.0);
        }
        Ok(())
    }

    fn write_foxglove_scan(
        &mut self,
        scan: &Scan,
        true_pose: Option<Pose2>,
    ) -> Result<(), RecordError> {
        let t = scan.t_s;
        self.write_proto(Topic::Tf, t, &frame_transforms(scan, &self.mount))?;
        self.write_proto(Topic::Scan, t, &laser_scan(scan))?;
        self.write_json(Topic::Lms200Scan, t, &ScanRecord::of(scan))?;
        if scan.has_truth() {
            let truth = TruthRecord::of(scan, true_pose, &self.obstacle_ids);
            self.write_json(Topic::Truth, t, &truth)?;
        }
        self.write_proto(Topic::Points, t, &point_cloud(scan, &self.mount))
    }

    /// The mount on `/tf_static` before the first scan, then the scan's
    /// pose (`/tf`, `/odom`), the scan and its points.
    fn write_ros2_scan(&mut self, scan: &Scan) -> Result<(), RecordError> {
        use ros2bag::encode::encode_tf_message;
        let t = scan.t_s;
        if self.totals.scans == 0 {
            let mount = ros2::mount_transform(&self.mount, t);
            self.write_cdr(Ros2Topic::TfStatic, t, encode_tf_message(&[mount]))?;
        }
        let vehicle = ros2::vehicle_transform(scan);
        self.write_cdr(Ros2Topic::Tf, t, encode_tf_message(&[vehicle]))?;
        self.write_cdr(Ros2Topic::Odom, t, ros2::odometry(scan).encode())?;
        self.write_cdr(Ros2Topic::Scan, t, ros2::laser_scan(scan).encode())?;
        let points = ros2::point_cloud2(scan, &self.mount);
        self.write_cdr(Ros2Topic::Points, t, points.encode())
    }

    fn write_map(&mut self, frame: MapFrame) -> Result<(), RecordError> {
        match frame {
            MapFrame::Foxglove(snapshot, hallway) => {
                let t = snapshot.t_s;
                self.write_proto(Topic::Map, t, &snapshot.into_message())?;
                if let Some(hallway) = hallway {
                    self.write_json(Topic::Hallway, t, &hallway)?;
                }
            }
            MapFrame::Ros2(map) => {
                let t = map.t_s;
                self.write_cdr(Ros2Topic::Map, t, map.occupancy_grid().encode())?;
                self.write_cdr(Ros2Topic::Elevation, t, map.grid_map().encode())?;
            }
        }
        self.totals.map_frames += 1;
        Ok(())
    }

    fn write_scene(&mut self, e: SceneEvent) -> Result<(), RecordError> {
        if let Some(ids) = e.ids {
            self.obstacle_ids = ids;
        }
        if !e.obstacles.is_empty() {
            self.write_proto(Topic::World, e.t_s, &scene_update(&e.obstacles, e.t_s))?;
            self.totals.scene_updates += 1;
        }
        Ok(())
    }

    fn write_raw(&mut self, raw: &RawRecord) -> Result<(), RecordError> {
        self.write_json(Topic::Raw, raw.t_s, raw)?;
        self.totals.raw_telegrams += 1;
        Ok(())
    }

    fn write_proto<M: Encode>(
        &mut self,
        topic: Topic,
        t_s: f64,
        message: &M,
    ) -> Result<(), RecordError> {
        self.buf.clear();
        message
            .encode(&mut self.buf)
            .map_err(|e| self.encode_error(topic, e.to_string()))?;
        self.write_buf(Channel::Foxglove(topic), t_s)
    }

    fn write_cdr(&mut self, topic: Ros2Topic, t_s: f64, bytes: Vec<u8>) -> Result<(), RecordError> {
        self.buf = bytes;
        self.write_buf(Channel::Ros2(topic), t_s)
    }

    fn write_json<M: Serialize>(
        &mut self,
        topic: Topic,
        t_s: f64,
        message: &M,
    ) -> Result<(), RecordError> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, message)
            .map_err(|e| self.encode_error(topic, e.to_string()))?;
        self.write_buf(Channel::Foxglove(topic), t_s)
    }

    /// Writes the encoded message in `buf`; log times never go back (a
    /// message stamped before the last one is logged at the last one's time).
    fn write_buf(&mut self, channel: Channel, t_s: f64) -> Result<(), RecordError> {
        let index = self.channel(channel)?;
        let log_time = nanos(t_s).max(self.last_log_ns);
        self.last_log_ns = log_time;
        self.first_log_ns.get_or_insert(log_time);
        let state = &mut self.channels[index].1;
        state.sequence = state.sequence.wrapping_add(1);
        state.messages += 1;
        let header = MessageHeader {
            channel_id: state.id,
            sequence: state.sequence,
            log_time,
            publish_time: log_time,
        };
        self.writer
            .write_to_known_channel(&header, &self.buf)
            .map_err(|e| self.write_error(e))?;
        self.totals.messages += 1;
        Ok(())
    }

    /// The index in `channels` of `channel`, added to the file at its
    /// first message.
    fn channel(&mut self, channel: Channel) -> Result<usize, RecordError> {
        if let Some(i) = self.channels.iter().position(|(c, _)| *c == channel) {
            return Ok(i);
        }
        let spec = channel.spec();
        let schema_id = self
            .writer
            .add_schema(&spec.schema_name, &spec.schema_encoding, &spec.schema_data)
            .map_err(|e| self.write_error(e))?;
        let id = self
            .writer
            .add_channel(
                schema_id,
                spec.topic,
                &spec.message_encoding,
                &spec.metadata,
            )
            .map_err(|e| self.write_error(e))?;
        let state = ChannelState {
            id,
            sequence: 0,
            messages: 0,
        };
        self.channels.push((channel, state));
        Ok(self.channels.len() - 1)
    }

    /// What the bag's `metadata.yaml` says: each ROS 2 channel and its count.
    fn bag_metadata(&self, bag: &BagFolder) -> ros2bag::metadata::BagMetadata {
        let topics = self
            .channels
            .iter()
            .filter_map(|(channel, state)| match channel {
                Channel::Ros2(t) => Some(ros2bag::metadata::TopicInfo {
                    name: t.name().to_string(),
                    type_name: t.type_name().to_string(),
                    offered_qos_profiles: ros2bag::schema::offered_qos_profiles(t.durability()),
                    message_count: state.messages,
                }),
                Channel::Foxglove(_) => None,
            })
            .collect();
        ros2bag::metadata::BagMetadata {
            file: bag.file_name.clone(),
            start_ns: self.first_log_ns.unwrap_or(0),
            end_ns: self.last_log_ns,
            topics,
        }
    }

    fn close(
        mut self,
        report_json: Option<String>,
        map_frames_dropped: u64,
    ) -> Result<RecordTotals, RecordError> {
        self.totals.map_frames_dropped = map_frames_dropped;
        if let Some(report) = report_json {
            let attachment = Attachment {
                log_time: self.last_log_ns,
                create_time: self.last_log_ns,
                name: REPORT_ATTACHMENT.into(),
                media_type: "application/json".into(),
                data: Cow::Owned(report.into_bytes()),
            };
            self.writer
                .attach(&attachment)
                .map_err(|e| self.write_error(e))?;
        }
        let totals = serde_json::to_value(&self.totals).unwrap_or_default();
        let metadata = totals
            .as_object()
            .map(|o| o.iter().map(|(k, v)| (k.clone(), v.to_string())).collect())
            .unwrap_or_default();
        self.writer
            .write_metadata(&Metadata {
                name: TOTALS_METADATA.into(),
                metadata,
            })
            .map_err(|e| self.write_error(e))?;
        self.writer.finish().map_err(|e| self.write_error(e))?;
        let bag = self.bag.as_ref().map(|bag| (bag, self.bag_metadata(bag)));
        let path = self.path.clone();
        let close_error = |source| RecordError::Close {
            path: path.clone(),
            source,
        };
        let file = self
            .writer
            .into_inner()
            .into_inner()
            .map_err(|e| close_error(e.into_error()))?;
        file.sync_all().map_err(close_error)?;
        if let Some((bag, metadata)) = bag {
            bag.write_metadata(&metadata).map_err(close_error)?;
        }
        Ok(self.totals)
    }

    fn write_error(&self, source: mcap::McapError) -> RecordError {
        RecordError::Write {
            path: self.path.clone(),
            source,
        }
    }

    fn encode_error(&self, topic: Topic, detail: String) -> RecordError {
        RecordError::Encode {
            path: self.path.clone(),
            topic: topic.name(),
            detail,
        }
    }
}
