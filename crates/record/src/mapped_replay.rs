//! A recording without truth (a device's, or a foreign file) mapped again:
//! its scans through a fresh mapper, and what the final map holds.

use std::path::{Path, PathBuf};

use map::{Census, MapConfigError, Mapper};
use scan::{Mount, Scan, ScanSource};

use crate::recorder::{Frame, RecordError, Recorder};
use crate::replay::Replay;

/// Why a recording could not be mapped.
#[derive(Debug, thiserror::Error)]
pub enum MapReplayError {
    /// The recording's map configuration (or the mount) is unusable.
    #[error("the recording's map configuration")]
    Map(#[source] MapConfigError),
    /// A scan could not be read.
    #[error("reading scan {scan} of {path}")]
    Read {
        /// Its number, from 1.
        scan: u64,
        /// The recording.
        path: PathBuf,
        /// Why (boxed: the sources' errors are large, and rare).
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The replay's own recording failed.
    #[error("recording the replay")]
    Record(#[source] RecordError),
}

/// What mapping a recording gave.
pub struct MappedReplay {
    /// The map after the last scan.
    pub mapper: Mapper,
    /// The last scan mapped (none in a recording without scans).
    pub last_scan: Option<Scan>,
    /// What the final map holds.
    pub census: Census,
    /// Scans mapped.
    pub scans: u64,
    first_s: f64,
    last_s: f64,
}

impl MappedReplay {
    /// Maps every scan of `replay` for a scanner on `mount`, with the map
    /// configuration the recording names (or the default).
    pub fn run(replay: Replay, mount: Mount) -> Result<MappedReplay, MapReplayError> {
        let config = replay.info().map.clone().unwrap_or_default();
        let mapper = Mapper::new(config, mount).map_err(MapReplayError::Map)?;
        let path = replay.path().to_path_buf();
        MappedReplay::map_source(replay, &path, mapper)
    }

    /// Maps every scan of `source` (read from `path`, which errors name)
    /// into `mapper`. The scans' own motion poses them.
    pub fn map_source<S: ScanSource>(
        source: S,
        path: &Path,
        mapper: Mapper,
    ) -> Result<MappedReplay, MapReplayError> {
        MappedReplay::map_and_record(source, path, mapper, None)
    }

    /// [`MappedReplay::map_source`], recording each scan with its map
    /// to `recorder` (and the final map at the end); the recorder is left
    /// to be finished by the caller.
    pub fn map_source_recorded<S: ScanSource>(
        source: S,
        path: &Path,
        mapper: Mapper,
        recorder: &mut Recorder,
    ) -> Result<MappedReplay, MapReplayError> {
        MappedReplay::map_and_record(source, path, mapper, Some(recorder))
    }

    fn map_and_record<S: ScanSource>(
        mut source: S,
        path: &Path,
        mut mapper: Mapper,
        mut recorder: Option<&mut Recorder>,
    ) -> Result<MappedReplay, MapReplayError> {
        let (variant, units) = source.format();
        // Read into one buffer and keep the last scan mapped in the other: a
        // read that finds no more scans leaves its buffer undefined.
        let mut scan = Scan::with_variant(variant, units);
        let mut last = Scan::with_variant(variant, units);
        let (mut scans, mut first_s, mut last_s) = (0u64, f64::NAN, f64::NAN);
        loop {
            let more = source
                .next_scan(&mut scan)
                .map_err(|source| MapReplayError::Read {
                    scan: scans + 1,
                    path: path.to_path_buf(),
                    source: Box::new(source),
                })?;
            if !more {
                break;
            }
            mapper.integrate(&scan);
            if let Some(recorder) = recorder.as_deref_mut() {
                let frame = Frame {
                    grid: Some(mapper.grid()),
                    ..Frame::scan(&scan)
                };
                recorder.scan(&frame).map_err(MapReplayError::Record)?;
            }
            if scans == 0 {
                first_s = scan.t_s;
            }
            last_s = scan.motion.end.t_s.max(scan.t_s);
            scans += 1;
            std::mem::swap(&mut scan, &mut last);
        }
        if let Some(recorder) = recorder
            && scans > 0
        {
            recorder
                .map(mapper.grid(), last_s)
                .map_err(MapReplayError::Record)?;
        }
        Ok(MappedReplay {
            census: mapper.grid().census(),
            mapper,
            last_scan: (scans > 0).then_some(last),
            scans,
            first_s,
            last_s,
        })
    }

    /// From the first scan's start to the last scan's end, seconds (0
    /// without scans).
    pub fn duration_s(&self) -> f64 {
        if self.scans == 0 {
            0.0
        } else {
            self.last_s - self.first_s
        }
    }
}
