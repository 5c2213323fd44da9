//! A device's scans posed by the robot's odometry, one after another, with
//! mapping paused where the odometry cannot say where the robot was.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use odom::{OdomFeed, OdomTrack, TrackOptions};
use scan::{Scan, ScanSource};

use crate::posing::{Pause, pose_scan};

/// When a session ends by itself.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Limits {
    /// After this many seconds of wall clock from the first scan.
    pub duration_s: Option<f64>,
    /// After this many scans read from the device.
    pub scans: Option<u64>,
}

/// What a session counted.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct SessionStats {
    /// Scans read from the device.
    pub scans_read: u64,
    /// Scans posed and handed on to the mapper.
    pub scans_mapped: u64,
    /// Scans not mapped because the odometry could not pose them.
    pub scans_paused: u64,
    /// Scans the device measured that never arrived (gaps in its numbering).
    pub scans_dropped: u64,
    /// Times mapping paused.
    pub pauses: u64,
}

/// How a session stands: what it counted, what the feed counted, how it
/// ended; shared, so that a progress line or a report can read it while
/// the session runs elsewhere (inside the runner, say).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SessionSnapshot {
    /// The session's counts.
    pub stats: SessionStats,
    /// The odometry feed's counts.
    pub feed: odom::FeedStats,
    /// Odometry samples taken per second, lately.
    pub odometry_rate_hz: f64,
    /// How it ended, once it has.
    pub ending: Option<Ending>,
}

/// How a session ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ending {
    /// A limit was reached.
    Limit,
    /// Interrupted (Ctrl-C).
    Interrupted,
    /// The odometry feed closed or failed.
    OdometryEnded(String),
    /// The device failed: the line closed, it stopped streaming, ...
    Device(String),
}

impl std::fmt::Display for Ending {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Ending::Limit => write!(f, "done"),
            Ending::Interrupted => write!(f, "interrupted"),
            Ending::OdometryEnded(why) => write!(f, "{why}"),
            Ending::Device(why) => write!(f, "{why}"),
        }
    }
}

/// What [`Session::next`] gives.
#[derive(Clone, Debug, PartialEq)]
pub enum Next {
    /// A posed scan, ready to map.
    Scan,
    /// A scan read but not posed: mapping is paused. The message is set
    /// when the pause starts (say it once).
    Paused(Pause, Option<String>),
    /// The session is over.
    Ended(Ending),
}

/// Scans from a device (any [`ScanSource`]: the LMS 200 driver, a test
/// source) posed by an odometry feed.
///
/// A scan whose time the odometry has not reached yet waits for it, up to
/// the track's timeout; a feed silent for longer than that makes no scan
/// wait (mapping pauses until it speaks again), so that a pulled feed does
/// not stall the serial line.
pub struct Session<S> {
    device: S,
    feed: OdomFeed,
    track: OdomTrack,
    epoch_unix_s: f64,
    limits: Limits,
    stop: Arc<AtomicBool>,
    started: Option<Instant>,
    stats: SessionStats,
    paused: bool,
    last_index: Option<u64>,
    shared: Arc<Mutex<SessionSnapshot>>,
    /// When the session (and its feed) started.
    opened: Instant,
}

impl<S: ScanSource> Session<S>
where
    S::Error: std::fmt::Display,
{
    /// A session over `device`, whose scan times count from
    /// `epoch_unix_s` on the wall clock, posed by `feed`.
    pub fn new(device: S, epoch_unix_s: f64, feed: OdomFeed, options: TrackOptions) -> Session<S> {
        Session {
            device,
            feed,
            track: OdomTrack::new(options),
            epoch_unix_s,
            limits: Limits::default(),
            stop: Arc::new(AtomicBool::new(false)),
            started: None,
            stats: SessionStats::default(),
            paused: false,
            last_index: None,
            shared: Arc::new(Mutex::new(SessionSnapshot::default())),
            opened: Instant::now(),
        }
    }

    /// A handle on the session's counts, updated after every scan.
    pub fn snapshot_handle(&self) -> Arc<Mutex<SessionSnapshot>> {
        Arc::clone(&self.shared)
    }

    /// The session's counts now.
    pub fn snapshot(&self) -> SessionSnapshot {
        self.shared
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// Ends the session at these limits.
    pub fn with_limits(mut self, limits: Limits) -> Session<S> {
        self.limits = limits;
        self
    }

    /// The flag that ends the session when set (from a Ctrl-C handler).
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.stop)
    }

    /// The device.
    pub fn device(&self) -> &S {
        &self.device
    }

    /// The odometry feed.
    pub fn feed(&mut self) -> &mut OdomFeed {
        &mut self.feed
    }

    /// The odometry kept.
    pub fn track(&self) -> &OdomTrack {
        &self.track
    }

    /// What has been counted.
    pub fn stats(&self) -> &SessionStats {
        &self.stats
    }

    /// The wall-clock time of the scans' 0, Unix seconds.
    pub fn epoch_unix_s(&self) -> f64 {
        self.epoch_unix_s
    }

    /// Reads the next scan into `scan` and poses it.
    pub fn next(&mut self, scan: &mut Scan) -> Next {
        let next = self.read_and_pose(scan);
        let rate = self.feed.rate_hz();
        let mut shared = self.shared.lock().unwrap_or_else(PoisonError::into_inner);
        shared.stats = self.stats.clone();
        shared.feed = self.feed.stats().clone();
        shared.odometry_rate_hz = rate;
        if let Next::Ended(ending) = &next {
            shared.ending = Some(ending.clone());
        }
        next
    }

    fn read_and_pose(&mut self, scan: &mut Scan) -> Next {
        if let Some(ending) = self.ending() {
            return Next::Ended(ending);
        }
        if let Err(e) = self.device.next_scan(scan) {
            return Next::Ended(Ending::Device(e.to_string()));
        }
        self.started.get_or_insert_with(Instant::now);
        self.count_read(scan.index);
        self.feed.drain_into(&mut self.track);
        match self.pose(scan) {
            Ok(()) => {
                self.stats.scans_mapped += 1;
                self.paused = false;
                Next::Scan
            }
            Err(pause) => {
                if let Some(why) = self.feed.ended() {
                    return Next::Ended(Ending::OdometryEnded(why.to_string()));
                }
                self.stats.scans_paused += 1;
                let first = !std::mem::replace(&mut self.paused, true);
                if first {
                    self.stats.pauses += 1;
                }
                let message = first.then(|| {
                    format!(
                        "mapping paused at scan {}: {pause} (--odom-timeout-s {})",
                        scan.index,
                        self.track.options().timeout_s
                    )
                });
                Next::Paused(pause, message)
            }
        }
    }

    /// Poses the scan, waiting for odometry that is on its way.
    fn pose(&mut self, scan: &mut Scan) -> Result<(), Pause> {
        let timeout = Duration::from_secs_f64(self.track.options().timeout_s.max(0.0));
        let deadline = Instant::now() + timeout;
        loop {
            match pose_scan(&self.track, scan, self.epoch_unix_s) {
                Ok(()) => return Ok(()),
                Err(pause) if self.worth_waiting(pause, timeout) => {
                    let now = Instant::now();
                    if now >= deadline {
                        return Err(pause);
                    }
                    self.feed.wait_into(&mut self.track, deadline - now);
                }
                Err(pause) => return Err(pause),
            }
        }
    }

    /// True when odometry for the scan may be on its way: the feed has not
    /// ended, and it has spoken within `timeout` (or, before its first
    /// sample, was opened within it), and the scan is no further ahead
    /// of it than `timeout`.
    fn worth_waiting(&self, pause: Pause, timeout: Duration) -> bool {
        let recent = match self.feed.since_last_sample() {
            Some(since) => since <= timeout,
            None => self.opened.elapsed() <= timeout,
        };
        let near = match pause {
            Pause::Behind { by_s } => by_s <= timeout.as_secs_f64(),
            Pause::NoOdometry => true,
            Pause::Gap { .. } | Pause::TooOld => false,
        };
        near && recent && self.feed.ended().is_none()
    }

    fn count_read(&mut self, index: u64) {
        self.stats.scans_read += 1;
        if let Some(last) = self.last_index
            && index > last + 1
        {
            self.stats.scans_dropped += index - last - 1;
        }
        self.last_index = Some(index);
    }

    fn ending(&self) -> Option<Ending> {
        if self.stop.load(Ordering::Relaxed) {
            return Some(Ending::Interrupted);
        }
        if self
            .limits
            .scans
            .is_some_and(|n| self.stats.scans_read >= n)
        {
            return Some(Ending::Limit);
        }
        let elapsed = self.started.map_or(0.0, |s| s.elapsed().as_secs_f64());
        if self.limits.duration_s.is_some_and(|d| elapsed >= d) {
            return Some(Ending::Limit);
        }
        self.feed
            .ended()
            .map(|why| Ending::OdometryEnded(why.to_string()))
    }
}
