//! [`CarmenLog`]: a CARMEN log read line by line as a stream of scans.

use std::collections::{BTreeMap, VecDeque};
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

use scan::{Pose2, Scan, ScanSource, StampedPose, Units, Variant};

use crate::beams::CARMEN_UNITS;
use crate::error::CarmenError;
use crate::fields::Fields;
use crate::input::text_reader;
use crate::message::{LaserKind, LaserMessage, parse_flaser, parse_new_laser, parse_odom};

/// Which of a log's lasers to read.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum LaserChoice {
    /// The front laser: `FLASER`, `ROBOTLASER1` or `RAWLASER1`, whichever
    /// appears first.
    #[default]
    Front,
    /// The rear laser: `RLASER`, `ROBOTLASER2` or `RAWLASER2`, whichever
    /// appears first.
    Rear,
    /// `RAWLASERn` (n from 1 to 4).
    Raw(u8),
}

impl LaserChoice {
    fn accepts(self, kind: LaserKind) -> bool {
        match self {
            LaserChoice::Front => matches!(
                kind,
                LaserKind::Flaser | LaserKind::RobotLaser(1) | LaserKind::RawLaser(1)
            ),
            LaserChoice::Rear => matches!(
                kind,
                LaserKind::Rlaser | LaserKind::RobotLaser(2) | LaserKind::RawLaser(2)
            ),
            LaserChoice::Raw(n) => kind == LaserKind::RawLaser(n),
        }
    }
}

/// How to read a log.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CarmenOptions {
    /// Which laser's scans to deliver.
    pub laser: LaserChoice,
    /// `FLASER`/`RLASER` ranges at or beyond this are no echo (the Radish
    /// logs clip at 50 m; other LMS logs write 81.83 m, which is no echo
    /// whatever this is). Also stands in for a `ROBOTLASER`/`RAWLASER`
    /// maximum range that is not positive.
    pub max_range_m: f64,
}

impl Default for CarmenOptions {
    fn default() -> CarmenOptions {
        CarmenOptions {
            laser: LaserChoice::Front,
            max_range_m: 50.0,
        }
    }
}

/// A `RAWLASER` scan waiting for the odometry after it.
struct Unposed {
    message: LaserMessage,
    index: u64,
}

/// A CARMEN log as a [`ScanSource`]: one [`Scan`] per message of the chosen
/// laser, read as the file is read.
pub struct CarmenLog {
    name: String,
    reader: Box<dyn BufRead + Send>,
    options: CarmenOptions,
    laser: Option<LaserKind>,
    line: u64,
    offset: u64,
    buf: Vec<u8>,
    ended: bool,
    ready: VecDeque<Scan>,
    unposed: VecDeque<Unposed>,
    odom: Option<StampedPose>,
    next_index: u64,
    last_laser_t: Option<f64>,
    time_steps_back: u64,
    counts: BTreeMap<String, u64>,
    unknown: BTreeMap<String, u64>,
    params: BTreeMap<String, String>,
    format: (Variant, Units),
}

impl CarmenLog {
    /// Opens the log at `path` (gzipped or not, told by its first bytes)
    /// for its front laser.
    pub fn open(path: impl AsRef<Path>) -> Result<CarmenLog, CarmenError> {
        CarmenLog::open_with(path, CarmenOptions::default())
    }

    /// Opens the log at `path` with `options`.
    pub fn open_with(
        path: impl AsRef<Path>,
        options: CarmenOptions,
    ) -> Result<CarmenLog, CarmenError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        match File::open(path) {
            Ok(file) => CarmenLog::from_reader_with(name, BufReader::new(file), options),
            Err(source) => Err(CarmenError::Open { name, source }),
        }
    }

    /// Reads a log from `reader` (gzipped or not), naming it `name` in
    /// errors, for its front laser.
    pub fn from_reader(
        name: impl Into<String>,
        reader: impl BufRead + Send + 'static,
    ) -> Result<CarmenLog, CarmenError> {
        CarmenLog::from_reader_with(name, reader, CarmenOptions::default())
    }

    /// Reads a log from `reader` with `options`. Reads as far as the first
    /// scan of the chosen laser, for [`ScanSource::format`]; an error before
    /// it is returned here.
    pub fn from_reader_with(
        name: impl Into<String>,
        reader: impl BufRead + Send + 'static,
        options: CarmenOptions,
    ) -> Result<CarmenLog, CarmenError> {
        let mut log = CarmenLog {
            name: name.into(),
            reader: text_reader(reader),
            options,
            laser: None,
            line: 0,
            offset: 0,
            buf: Vec::new(),
            ended: false,
            ready: VecDeque::new(),
            unposed: VecDeque::new(),
            odom: None,
            next_index: 0,
            last_laser_t: None,
            time_steps_back: 0,
            counts: BTreeMap::new(),
            unknown: BTreeMap::new(),
            params: BTreeMap::new(),
            format: (Variant::FOV180_RES1, CARMEN_UNITS),
        };
        while log.next_index == 0 && !log.ended {
            log.read_line()?;
        }
        Ok(log)
    }

    /// The log's name (its path, or what it was given).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The laser message being read, once one has been seen.
    pub fn laser(&self) -> Option<LaserKind> {
        self.laser
    }

    /// How many lines of each message type have been read so far (comments
    /// as `#`), unknown types included.
    pub fn message_counts(&self) -> &BTreeMap<String, u64> {
        &self.counts
    }

    /// How many lines of one message type have been read so far.
    pub fn count_of(&self, message: &str) -> u64 {
        self.counts.get(message).copied().unwrap_or(0)
    }

    /// The message types this reader does not know, with how many lines of
    /// each it skipped.
    pub fn skipped_unknown(&self) -> &BTreeMap<String, u64> {
        &self.unknown
    }

    /// How many lines of unknown message types were skipped.
    pub fn skipped_unknown_total(&self) -> u64 {
        self.unknown.values().sum()
    }

    /// Every `PARAM` seen so far, name to value (the last value wins).
    pub fn params(&self) -> &BTreeMap<String, String> {
        &self.params
    }

    /// A `PARAM` as a number, if it was seen and is one.
    pub fn param_f64(&self, name: &str) -> Option<f64> {
        self.params.get(name)?.parse().ok()
    }

    /// `robot_frontlaser_offset`: how far ahead of the robot's origin the
    /// front laser sits, metres.
    pub fn front_laser_offset_m(&self) -> Option<f64> {
        self.param_f64("robot_frontlaser_offset")
    }

    /// `robot_rearlaser_offset`, metres.
    pub fn rear_laser_offset_m(&self) -> Option<f64> {
        self.param_f64("robot_rearlaser_offset")
    }

    /// How many times a laser message's time was earlier than the one
    /// before it (such scans are delivered all the same).
    pub fn time_steps_back(&self) -> u64 {
        self.time_steps_back
    }

    /// How many lines have been read.
    pub fn lines_read(&self) -> u64 {
        self.line
    }

    /// Reads and handles one line; at the end of the input, poses what
    /// still waits for odometry and marks the log ended.
    fn read_line(&mut self) -> Result<(), CarmenError> {
        self.buf.clear();
        let read = self.reader.read_until(b'\n', &mut self.buf);
        self.line += 1;
        let n = match read {
            Ok(n) => n,
            Err(source) => {
                self.ended = true;
                return Err(CarmenError::Read {
                    name: self.name.clone(),
                    line: self.line,
                    offset: self.offset + self.buf.len() as u64,
                    source,
                });
            }
        };
        self.offset += n as u64;
        if n == 0 {
            self.line -= 1;
            self.finish();
            return Ok(());
        }
        let buf = std::mem::take(&mut self.buf);
        let handled = self.handle_bytes(&buf);
        self.buf = buf;
        if handled.is_err() {
            self.ended = true;
        }
        handled
    }

    fn handle_bytes(&mut self, bytes: &[u8]) -> Result<(), CarmenError> {
        let text = std::str::from_utf8(bytes).map_err(|e| CarmenError::NotText {
            name: self.name.clone(),
            line: self.line,
            column: e.valid_up_to() + 1,
        })?;
        let name = std::mem::take(&mut self.name);
        let handled = self.handle(&Fields::split(&name, self.line, text), text);
        self.name = name;
        handled
    }

    fn handle(&mut self, f: &Fields, text: &str) -> Result<(), CarmenError> {
        let word = f.message();
        if word.is_empty() {
            return Ok(());
        }
        if text.trim_start().starts_with('#') {
            *self.counts.entry("#".to_string()).or_default() += 1;
            return Ok(());
        }
        *self.counts.entry(word.to_string()).or_default() += 1;
        if let Some(kind) = LaserKind::from_word(word) {
            return self.laser_line(kind, f);
        }
        match word {
            "ODOM" => self.odom_line(f),
            "PARAM" => {
                let name = f.text(1)?;
                let value = f.text(2)?;
                self.params.insert(name.to_string(), value.to_string());
                Ok(())
            }
            "SYNC" | "TRUEPOS" | "NMEAGGA" | "NMEARMC" => Ok(()),
            _ => {
                *self.unknown.entry(word.to_string()).or_default() += 1;
                Ok(())
            }
        }
    }

    fn laser_line(&mut self, kind: LaserKind, f: &Fields) -> Result<(), CarmenError> {
        if self.laser.is_none() && self.options.laser.accepts(kind) {
            self.laser = Some(kind);
        }
        if self.laser != Some(kind) {
            return Ok(());
        }
        let max = self.options.max_range_m;
        let message = match kind {
            LaserKind::Flaser | LaserKind::Rlaser => parse_flaser(f, max)?,
            LaserKind::RobotLaser(_) => parse_new_laser(f, true, max)?,
            LaserKind::RawLaser(_) => parse_new_laser(f, false, max)?,
        };
        self.laser_message(message);
        Ok(())
    }

    fn laser_message(&mut self, message: LaserMessage) {
        if self.next_index == 0 {
            self.format = (message.variant(), CARMEN_UNITS);
        }
        if self.last_laser_t.is_some_and(|t| message.t_s < t) {
            self.time_steps_back += 1;
        }
        self.last_laser_t = Some(message.t_s);
        let index = self.next_index;
        self.next_index += 1;
        match message.laser_pose {
            Some(pose) => self.deliver(&message, index, pose),
            None => self.unposed.push_back(Unposed { message, index }),
        }
        self.pose_waiting(false);
    }

    fn odom_line(&mut self, f: &Fields) -> Result<(), CarmenError> {
        let odom = parse_odom(f)?;
        // FLASER lines are followed by an ODOM with time 0 repeating their
        // pose: it is not a reading at the start of the log.
        if odom.t_s == 0.0 {
            return Ok(());
        }
        let before = self.odom.replace(odom);
        self.pose_waiting_between(before, odom);
        Ok(())
    }

    /// Poses the scans waiting for odometry whose time `now` has reached,
    /// interpolating from `before` when it is earlier than the scan.
    fn pose_waiting_between(&mut self, before: Option<StampedPose>, now: StampedPose) {
        while let Some(waiting) = self.unposed.front() {
            let t = waiting.message.t_s;
            if t > now.t_s {
                break;
            }
            let pose = match before {
                Some(b) if b.t_s <= t && now.t_s > b.t_s => {
                    b.pose.lerp(&now.pose, (t - b.t_s) / (now.t_s - b.t_s))
                }
                _ => now.pose,
            };
            self.deliver_waiting(pose);
        }
    }

    /// Poses waiting scans the latest odometry is already past (time
    /// stepped back), or all of them at the end of the log.
    fn pose_waiting(&mut self, at_end: bool) {
        while let Some(waiting) = self.unposed.front() {
            let latest = self.odom.map_or(Pose2::default(), |o| o.pose);
            let past = self.odom.is_some_and(|o| o.t_s >= waiting.message.t_s);
            if !(past || at_end) {
                break;
            }
            self.deliver_waiting(latest);
        }
    }

    fn deliver_waiting(&mut self, robot_pose: Pose2) {
        if let Some(waiting) = self.unposed.pop_front() {
            let pose = robot_pose.compose(&self.laser_offset());
            self.deliver(&waiting.message, waiting.index, pose);
        }
    }

    /// Where a `RAWLASER` laser sits on the robot: the front laser
    /// `robot_frontlaser_offset` ahead, any other at the origin.
    fn laser_offset(&self) -> Pose2 {
        match self.laser {
            Some(LaserKind::RawLaser(1)) => {
                Pose2::new(self.front_laser_offset_m().unwrap_or(0.0), 0.0, 0.0)
            }
            _ => Pose2::default(),
        }
    }

    fn deliver(&mut self, message: &LaserMessage, index: u64, pose: Pose2) {
        let mut scan = Scan::with_variant(message.variant(), CARMEN_UNITS);
        message.fill(index, pose, &mut scan);
        self.ready.push_back(scan);
    }

    fn finish(&mut self) {
        self.pose_waiting(true);
        self.ended = true;
    }
}

impl ScanSource for CarmenLog {
    type Error = CarmenError;

    /// Fills `scan` with the next scan. After an error the stream is over:
    /// later calls return `Ok(false)`.
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, CarmenError> {
        loop {
            if let Some(next) = self.ready.pop_front() {
                *scan = next;
                return Ok(true);
            }
            if self.ended {
                scan.reset(scan.index, self.format.0, self.format.1, scan.t_s);
                return Ok(false);
            }
            self.read_line()?;
        }
    }

    fn format(&self) -> (Variant, Units) {
        self.format
    }
}
