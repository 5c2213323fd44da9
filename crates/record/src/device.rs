//! Recording an LMS 200 on a serial line: its scans, the map they make and
//! every raw telegram, byte for byte with its receive time.
//!
//! The driver is opened with the [`TelegramTap`] of a [`DeviceTap`], which
//! collects the telegrams until the device is found and set up; then
//! [`DeviceTap::start`] writes the recording's metadata (the device's
//! format, port and rate) and the telegrams so far, and each
//! [`DeviceRecording::scan`] the scan, its map when due and the telegrams
//! received up to it. [`DeviceRecording::finish`] writes the driver's
//! counts as the report.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, channel};

use lms200_serial::{Lms200, TelegramTap};
use map::{MapConfig, MapConfigError, Mapper};
use scan::{Mount, Scan};

use crate::info::RunInfo;
use crate::recorder::{Frame, RecordError, RecordOptions, RecordTotals, Recorder};

type Telegrams = Receiver<(f64, Vec<u8>)>;

/// A device recording about to start: the tap the driver is opened with
/// collects the telegrams until the recorder exists.
pub struct DeviceTap {
    path: PathBuf,
    mount: Mount,
    mapper: Mapper,
    telegrams: Telegrams,
    options: RecordOptions,
}

impl DeviceTap {
    /// The recording to `path` (check it with [`crate::check_target`]
    /// first) of a scanner on `mount`, and the tap to open the driver with.
    /// Fails when the map cannot be made for the mount.
    pub fn new(path: &Path, mount: Mount) -> Result<(DeviceTap, TelegramTap), MapConfigError> {
        let mapper = Mapper::new(MapConfig::default(), mount)?;
        let (tx, telegrams) = channel();
        let tap: TelegramTap = Box::new(move |t, bytes| {
            let _ = tx.send((t, bytes.to_vec()));
        });
        let pending = DeviceTap {
            path: path.to_path_buf(),
            mount,
            mapper,
            telegrams,
            options: RecordOptions::default(),
        };
        Ok((pending, tap))
    }

    /// Records with these options instead of the defaults (another
    /// profile, say).
    pub fn with_options(self, options: RecordOptions) -> DeviceTap {
        DeviceTap { options, ..self }
    }

    /// Starts the recording once the driver has found and set up the
    /// device, written by `program`.
    pub fn start(self, lms: &Lms200, program: &str) -> Result<DeviceRecording, RecordError> {
        let info = device_info(lms, self.mount, program);
        let recorder = Recorder::create(&self.path, &info, self.options)?;
        let mut recording = DeviceRecording {
            path: self.path,
            recorder: Some(recorder),
            mapper: self.mapper,
            telegrams: self.telegrams,
        };
        recording.drain_telegrams()?;
        Ok(recording)
    }
}

/// What a device recording says about its run: the device's format, the
/// map's configuration, the port, the rate and when the port was opened.
fn device_info(lms: &Lms200, mount: Mount, program: &str) -> RunInfo {
    let mut info = RunInfo::new("lms200", lms.variant(), lms.units(), mount);
    info.map = Some(MapConfig::default());
    info.program = program.to_string();
    info.extra.insert("port".into(), lms.path().to_string());
    info.extra.insert("baud".into(), lms.baud().to_string());
    if let Ok(t0) = lms.opened_at().duration_since(std::time::UNIX_EPOCH) {
        info.extra.insert(
            "opened_at_unix_s".into(),
            format!("{:.6}", t0.as_secs_f64()),
        );
        info.clock_unix_s = Some(t0.as_secs_f64());
    }
    info
}

/// A device's scans, their map and the raw telegrams, being recorded.
pub struct DeviceRecording {
    path: PathBuf,
    /// `None` once a write failed (its cause was returned then).
    recorder: Option<Recorder>,
    mapper: Mapper,
    telegrams: Telegrams,
}

impl DeviceRecording {
    /// The recording's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Records a scan (and its map when due), then the telegrams received
    /// up to it. After an error the recording is closed, and every later
    /// call says it stopped.
    pub fn scan(&mut self, scan: &Scan) -> Result<(), RecordError> {
        self.mapper.integrate(scan);
        let frame = Frame {
            grid: Some(self.mapper.grid()),
            ..Frame::scan(scan)
        };
        record(&self.path, &mut self.recorder, |r| r.scan(&frame))?;
        self.drain_telegrams()
    }

    /// Records a scan that a mapper of the caller's has mapped into `grid`
    /// (live mapping with odometry keeps its own), then the telegrams
    /// received up to it.
    pub fn mapped_scan(&mut self, scan: &Scan, grid: &map::Grid) -> Result<(), RecordError> {
        let frame = Frame {
            grid: Some(grid),
            ..Frame::scan(scan)
        };
        record(&self.path, &mut self.recorder, |r| r.scan(&frame))?;
        self.drain_telegrams()
    }

    /// Records the telegrams received so far (those of scans not mapped).
    pub fn telegrams(&mut self) -> Result<(), RecordError> {
        self.drain_telegrams()
    }

    fn drain_telegrams(&mut self) -> Result<(), RecordError> {
        for (t, bytes) in self.telegrams.try_iter() {
            record(&self.path, &mut self.recorder, |r| {
                r.raw_telegram(t, &bytes)
            })?;
        }
        Ok(())
    }

    /// Writes the last telegrams, the driver's counts as the report, and
    /// closes the file; returns what it holds.
    pub fn finish(self, lms: &Lms200) -> Result<RecordTotals, RecordError> {
        self.finish_with(lms, None)
    }

    /// [`DeviceRecording::finish`], the report also holding `session`
    /// (what live mapping counted: paused scans, the odometry's counts).
    pub fn finish_with(
        mut self,
        lms: &Lms200,
        session: Option<serde_json::Value>,
    ) -> Result<RecordTotals, RecordError> {
        self.drain_telegrams()?;
        let stats = lms.stats();
        let d = stats.decoder;
        let mut report = serde_json::json!({
            "source": "lms200",
            "port": lms.path(),
            "baud": lms.baud().to_string(),
            "scans": stats.scans,
            "bytes": d.bytes,
            "telegrams": d.telegrams,
            "garbage_bytes": d.garbage_bytes,
            "bad_crcs": d.bad_crcs,
            "truncated": d.truncated,
            "rejected": stats.rejected,
        });
        if let Some(session) = session {
            report["session"] = session;
        }
        let recorder = self
            .recorder
            .take()
            .ok_or(RecordError::Stopped { path: self.path })?;
        recorder.finish(Some(&report))
    }
}

/// One call on the recorder; on failure the recorder is finished and the
/// error that stopped it returned.
fn record(
    path: &Path,
    recorder: &mut Option<Recorder>,
    call: impl FnOnce(&mut Recorder) -> Result<(), RecordError>,
) -> Result<(), RecordError> {
    let Some(r) = recorder else {
        return Err(RecordError::Stopped {
            path: path.to_path_buf(),
        });
    };
    if call(r).is_ok() {
        return Ok(());
    }
    match recorder.take() {
        Some(r) => Err(r.into_stop_cause()),
        None => Ok(()),
    }
}
