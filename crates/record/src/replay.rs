//! Replay: a recording read back as a [`ScanSource`].

use std::collections::{BTreeMap, BTreeSet, HashMap, VecDeque};
use std::path::{Path, PathBuf};

use map::MapConfig;
use mcap::records::Record;
use scan::{Mount, Pose2, Scan, ScanSource, Units, Variant};

use crate::channels::Topic;
use crate::file::{Extras, FileError, Truncation, Walker};
use crate::info::{
    REPORT_ATTACHMENT, RUN_METADATA, SCENARIO_ATTACHMENT, TOTALS_METADATA, TextFile,
    WORLD_ATTACHMENT,
};
use crate::records::{RawRecord, ScanRecord, TruthRecord, from_hex};

/// Why a recording cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The file cannot be read, or is not MCAP.
    #[error(transparent)]
    File(#[from] FileError),
    /// The file holds no scans this project can replay.
    #[error("{path} holds no LMS 200 scans: no messages on a channel with schema `cowcatcher.Lms200Scan` (its channels: {topics}){note}", topics = list(.topics), note = truncation_note(.truncation))]
    NoScans {
        /// The file.
        path: PathBuf,
        /// The topics it does hold.
        topics: Vec<String>,
        /// Where it was cut, if it was.
        truncation: Option<Truncation>,
    },
    /// A recorded message does not decode.
    #[error(
        "{path}: message {sequence} on {topic} (log time {log_time_ns} ns) does not decode: {detail}"
    )]
    Message {
        /// The file.
        path: PathBuf,
        /// Its topic.
        topic: String,
        /// Its sequence number.
        sequence: u32,
        /// Its log time, nanoseconds.
        log_time_ns: u64,
        /// Why.
        detail: String,
    },
    /// The run's metadata holds a value that does not parse.
    #[error("{path}: the recording's `{key}` is `{value}`, which does not parse: {detail}")]
    Metadata {
        /// The file.
        path: PathBuf,
        /// The metadata key.
        key: String,
        /// Its value.
        value: String,
        /// Why.
        detail: String,
    },
}

fn list(topics: &[String]) -> String {
    if topics.is_empty() {
        "none".into()
    } else {
        topics.join(", ")
    }
}

fn truncation_note(t: &Option<Truncation>) -> String {
    t.as_ref()
        .map_or_else(String::new, |t| format!("; the file is {t}"))
}

/// What a recording says about its run (see [`crate::RunInfo`]), as far as
/// it says it: a foreign file or a device recording leaves fields empty.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RecordingInfo {
    /// Where the scans came from (`simulation`, `lms200`, …).
    pub source: Option<String>,
    /// The scanner's variant.
    pub variant: Option<Variant>,
    /// The scanner's units.
    pub units: Option<Units>,
    /// The mount the run used.
    pub mount: Option<Mount>,
    /// The mapper's configuration.
    pub map: Option<MapConfig>,
    /// The scenario file's path and text.
    pub scenario: Option<TextFile>,
    /// The world file's path and text.
    pub world: Option<TextFile>,
    /// The run's seed.
    pub seed: Option<u64>,
    /// The program that wrote the file.
    pub program: Option<String>,
    /// The final report (JSON), when the run finished and wrote one.
    pub report_json: Option<String>,
    /// Every metadata record of the file, by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
}

impl RecordingInfo {
    fn from_extras(path: &Path, mut extras: Extras) -> Result<RecordingInfo, ReplayError> {
        let run = extras
            .metadata
            .get(RUN_METADATA)
            .cloned()
            .unwrap_or_default();
        let text = |name: &str, key: &str, extras: &mut Extras| {
            extras.attachments.remove(name).map(|data| TextFile {
                path: run.get(key).cloned().unwrap_or_else(|| name.to_string()),
                text: String::from_utf8_lossy(&data).into_owned(),
            })
        };
        let scenario = text(SCENARIO_ATTACHMENT, "scenario_path", &mut extras);
        let world = text(WORLD_ATTACHMENT, "world_path", &mut extras);
        let report_json = extras
            .attachments
            .remove(REPORT_ATTACHMENT)
            .map(|d| String::from_utf8_lossy(&d).into_owned());
        Ok(RecordingInfo {
            source: run.get("source").cloned(),
            variant: parsed(path, &run, "variant", |s| {
                s.parse::<Variant>().map_err(|e| e.to_string())
            })?,
            units: parsed(path, &run, "units", |s| {
                s.parse::<Units>().map_err(|e| e.to_string())
            })?,
            mount: parsed(path, &run, "mount", |s| {
                let mount: Mount = serde_json::from_str(s).map_err(|e| e.to_string())?;
                mount.validated().map_err(|e| e.to_string())
            })?,
            map: parsed(path, &run, "map", |s| {
                serde_json::from_str(s).map_err(|e| e.to_string())
            })?,
            scenario,
            world,
            seed: parsed(path, &run, "seed", |s| {
                s.parse::<u64>().map_err(|e| e.to_string())
            })?,
            program: run.get("program").cloned(),
            report_json,
            metadata: extras.metadata,
        })
    }

    /// The recording's totals (`scans`, `map_frames`, `map_frames_dropped`,
    /// …) as the recorder wrote them when it closed the file.
    pub fn totals(&self) -> Option<&BTreeMap<String, String>> {
        self.metadata.get(TOTALS_METADATA)
    }
}

fn parsed<T>(
    path: &Path,
    run: &BTreeMap<String, String>,
    key: &str,
    parse: impl Fn(&str) -> Result<T, String>,
) -> Result<Option<T>, ReplayError> {
    run.get(key)
        .map(|value| {
            parse(value).map_err(|detail| ReplayError::Metadata {
                path: path.to_path_buf(),
                key: key.into(),
                value: value.clone(),
                detail,
            })
        })
        .transpose()
}

/// How many messages a recording holds, by kind, as read.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RecordingCounts {
    /// Scans (`/lms200/scan`).
    pub scans: u64,
    /// Truth messages (`/truth`).
    pub truth: u64,
    /// Raw telegrams (`/lms200/raw`).
    pub raw_telegrams: u64,
    /// Map frames (`/map`).
    pub map_frames: u64,
    /// Messages on channels this project does not read.
    pub other_messages: u64,
    /// Every topic in the file.
    pub topics: BTreeSet<String>,
}

/// One telegram as the host received it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawTelegram {
    /// Receive time of its last byte, nanoseconds on the scans' clock.
    pub t_ns: u64,
    /// The bytes, STX to CRC.
    pub bytes: Vec<u8>,
}

/// What the records of a file mean to this project: which channel is what,
/// and the scans and telegrams decoded from them.
struct Decoder {
    path: PathBuf,
    schemas: HashMap<u16, String>,
    channels: HashMap<u16, (Option<Topic>, String)>,
    extras: Extras,
    counts: RecordingCounts,
    /// The last scan read, waiting for its truth.
    pending: Option<(Scan, Option<Pose2>)>,
    ready: VecDeque<(Scan, Option<Pose2>)>,
    raw: VecDeque<RawTelegram>,
    /// Decode scans (the survey only counts them).
    decode: bool,
    error: Option<ReplayError>,
    first: Option<(Variant, Units)>,
}

impl Decoder {
    fn new(path: &Path, decode: bool) -> Decoder {
        Decoder {
            path: path.to_path_buf(),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            extras: Extras::default(),
            counts: RecordingCounts::default(),
            pending: None,
            ready: VecDeque::new(),
            raw: VecDeque::new(),
            decode,
            error: None,
            first: None,
        }
    }

    fn record(&mut self, record: Record<'_>) {
        if self.error.is_some() || self.extras.take(&record) {
            return;
        }
        match record {
            Record::Schema { header, .. } => {
                self.schemas.insert(header.id, header.name);
            }
            Record::Channel(c) => {
                let name = self.schemas.get(&c.schema_id).cloned().unwrap_or_default();
                let ours = Topic::from_schema_name(&name)
                    .filter(|t| t.spec().message_encoding == c.message_encoding);
                self.counts.topics.insert(c.topic.clone());
                self.channels.insert(c.id, (ours, c.topic));
            }
            Record::Message { header, data } => self.message(&header, &data),
            _ => {}
        }
    }

    fn message(&mut self, header: &mcap::records::MessageHeader, data: &[u8]) {
        let topic = self.channels.get(&header.channel_id).and_then(|(t, _)| *t);
        let result = match topic {
            Some(Topic::Lms200Scan) => {
                self.counts.scans += 1;
                self.scan_message(data)
            }
            Some(Topic::Truth) => {
                self.counts.truth += 1;
                self.truth_message(data)
            }
            Some(Topic::Raw) => {
                self.counts.raw_telegrams += 1;
                self.raw_message(data)
            }
            Some(Topic::Map) => {
                self.counts.map_frames += 1;
                Ok(())
            }
            _ => {
                self.counts.other_messages += 1;
                Ok(())
            }
        };
        if let Err(detail) = result {
            let topic = self
                .channels
                .get(&header.channel_id)
                .map(|(_, t)| t.clone())
                .unwrap_or_default();
            self.error = Some(ReplayError::Message {
                path: self.path.clone(),
                topic,
                sequence: header.sequence,
                log_time_ns: header.log_time,
                detail,
            });
        }
    }

    fn scan_message(&mut self, data: &[u8]) -> Result<(), String> {
        if !self.decode && self.first.is_some() {
            return Ok(());
        }
        let record: ScanRecord = serde_json::from_slice(data).map_err(|e| e.to_string())?;
        self.first.get_or_insert((record.variant, record.units));
        if !self.decode {
            return Ok(());
        }
        let mut scan = Scan::with_variant(record.variant, record.units);
        record.fill(&mut scan).map_err(|e| e.to_string())?;
        if let Some(done) = self.pending.replace((scan, None)) {
            self.ready.push_back(done);
        }
        Ok(())
    }

    fn truth_message(&mut self, data: &[u8]) -> Result<(), String> {
        if !self.decode {
            return Ok(());
        }
        let truth: TruthRecord = serde_json::from_slice(data).map_err(|e| e.to_string())?;
        match &mut self.pending {
            Some((scan, pose)) if scan.index == truth.scan_index => {
                truth.fill(scan).map_err(|e| e.to_string())?;
                *pose = truth.true_pose;
                Ok(())
            }
            // Truth of a scan that is not there: ignore it.
            _ => Ok(()),
        }
    }

    fn raw_message(&mut self, data: &[u8]) -> Result<(), String> {
        if !self.decode {
            return Ok(());
        }
        let raw: RawRecord = serde_json::from_slice(data).map_err(|e| e.to_string())?;
        let bytes = from_hex(&raw.data_hex).ok_or("its data_hex is not hexadecimal")?;
        self.raw.push_back(RawTelegram {
            t_ns: crate::convert::nanos(raw.t_s),
            bytes,
        });
        Ok(())
    }

    /// At the end of the stream: the last scan is ready too, unless the
    /// recording has truth and the cut fell between the scan and its truth.
    fn end(&mut self, expect_truth: bool) {
        if let Some((scan, pose)) = self.pending.take()
            && (!expect_truth || scan.has_truth())
        {
            self.ready.push_back((scan, pose));
        }
    }
}

/// A recording read back as a [`ScanSource`]: the scans of its
/// `/lms200/scan` channel in file order, each with its motion and (from a
/// simulated run) its per-beam truth; plus what the recording says about
/// its run ([`Replay::info`]).
///
/// [`Replay::open`] reads the whole file once to find where its readable
/// part ends (a recording cut short is read up to its last complete
/// chunk; [`Replay::truncation`] says where it was cut) and to collect its
/// metadata; the scans are then decoded chunk by chunk as they are asked
/// for. Channels of other schemas are ignored.
pub struct Replay {
    path: PathBuf,
    walker: Walker,
    decoder: Decoder,
    info: RecordingInfo,
    counts: RecordingCounts,
    truncation: Option<Truncation>,
    format: (Variant, Units),
    expect_truth: bool,
    last_true_pose: Option<Pose2>,
}

impl Replay {
    /// Opens a recording. Refuses a file that is not MCAP or holds no scans.
    pub fn open(path: &Path) -> Result<Replay, ReplayError> {
        let survey = Survey::of(path)?;
        if survey.decoder.counts.scans == 0 {
            return Err(ReplayError::NoScans {
                path: path.to_path_buf(),
                topics: survey.decoder.counts.topics.iter().cloned().collect(),
                truncation: survey.truncation,
            });
        }
        if let Some(e) = survey.decoder.error {
            return Err(e);
        }
        let counts = survey.decoder.counts;
        let info = RecordingInfo::from_extras(path, survey.decoder.extras)?;
        let first = survey
            .decoder
            .first
            .unwrap_or((Variant::FOV180_RES05, Units::Mm));
        let format = (
            info.variant.unwrap_or(first.0),
            info.units.unwrap_or(first.1),
        );
        let walker = Walker::open(path)?.with_limit(survey.readable_end);
        Ok(Replay {
            path: path.to_path_buf(),
            walker,
            decoder: Decoder::new(path, true),
            expect_truth: counts.truth > 0,
            info,
            counts,
            truncation: survey.truncation,
            format,
            last_true_pose: None,
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// What the recording says about its run.
    pub fn info(&self) -> &RecordingInfo {
        &self.info
    }

    /// How many messages of each kind the readable part holds.
    pub fn counts(&self) -> &RecordingCounts {
        &self.counts
    }

    /// Where the recording was cut short or damaged, if it was: replay
    /// delivers the scans before that point.
    pub fn truncation(&self) -> Option<&Truncation> {
        self.truncation.as_ref()
    }

    /// True when the recording holds per-beam ground truth.
    pub fn has_truth(&self) -> bool {
        self.expect_truth
    }

    /// The vehicle's true pose at the end of the scan last delivered, when
    /// the recording holds truth.
    pub fn true_pose(&self) -> Option<Pose2> {
        self.last_true_pose
    }

    fn fill_next(&mut self) -> Result<bool, ReplayError> {
        let decoder = &mut self.decoder;
        let more = self.walker.next_records(&mut |r| decoder.record(r))?;
        if let Some(e) = self.decoder.error.take() {
            return Err(e);
        }
        if !more {
            self.decoder.end(self.expect_truth);
        }
        Ok(more)
    }
}

impl ScanSource for Replay {
    type Error = ReplayError;

    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, ReplayError> {
        loop {
            if let Some((next, pose)) = self.decoder.ready.pop_front() {
                *scan = next;
                self.last_true_pose = pose;
                return Ok(true);
            }
            if !self.fill_next()? && self.decoder.ready.is_empty() {
                scan.reset(scan.index, self.format.0, self.format.1, scan.t_s);
                return Ok(false);
            }
        }
    }

    fn format(&self) -> (Variant, Units) {
        self.format
    }
}

/// The raw telegrams of a recording (`/lms200/raw`), in the order received.
pub struct RawReplay {
    walker: Walker,
    decoder: Decoder,
    truncation: Option<Truncation>,
}

impl RawReplay {
    /// Opens a recording for its raw telegrams (a file without any yields none).
    pub fn open(path: &Path) -> Result<RawReplay, ReplayError> {
        let survey = Survey::of(path)?;
        Ok(RawReplay {
            walker: Walker::open(path)?.with_limit(survey.readable_end),
            decoder: Decoder::new(path, true),
            truncation: survey.truncation,
        })
    }

    /// Where the recording was cut short, if it was.
    pub fn truncation(&self) -> Option<&Truncation> {
        self.truncation.as_ref()
    }

    /// The next telegram, or `None` at the end.
    pub fn next_telegram(&mut self) -> Result<Option<RawTelegram>, ReplayError> {
        loop {
            if let Some(t) = self.decoder.raw.pop_front() {
                return Ok(Some(t));
            }
            self.decoder.ready.clear();
            let decoder = &mut self.decoder;
            let more = self.walker.next_records(&mut |r| decoder.record(r))?;
            if let Some(e) = self.decoder.error.take() {
                return Err(e);
            }
            if !more && self.decoder.raw.is_empty() {
                return Ok(None);
            }
        }
    }
}

/// The first pass over a file: where its readable part ends, its
/// metadata, and what it holds.
struct Survey {
    decoder: Decoder,
    truncation: Option<Truncation>,
    readable_end: u64,
}

impl Survey {
    fn of(path: &Path) -> Result<Survey, ReplayError> {
        let mut walker = Walker::open(path)?;
        let mut decoder = Decoder::new(path, false);
        while walker.next_records(&mut |r| decoder.record(r))? {}
        let truncation = walker.truncation().cloned();
        let readable_end = truncation.as_ref().map_or(u64::MAX, |t| t.at_byte);
        Ok(Survey {
            decoder,
            truncation,
            readable_end,
        })
    }
}
