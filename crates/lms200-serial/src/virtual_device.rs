//! The virtual LMS 200: the device model of `lms200` on a pseudo-terminal,
//! serving any scan source.
//!
//! A pseudo-terminal stores a line rate but does not pace bytes, so the
//! device paces its own: every byte leaves when the model's UART has sent
//! it (10 bits at the device's rate), scans end at the mirror's rate (13.32
//! ms a turn) and a scan that ends while the line is busy is dropped.
//!
//! The host's rate is read from the terminal's settings (the master side of
//! a pseudo-terminal sees the settings the host made on its side). When it
//! differs from the device's rate the two do not understand each other, as
//! on a real line: host bytes are lost (framing errors) and device bytes
//! arrive as garbage, about one per device byte at a faster host, fewer at
//! a slower one. [`VirtualOptions::check_host_rate`] turns this off for
//! hosts that cannot set a rate.

use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use lms200::{
    Baud, Device, DeviceCounters, DeviceSettings, DeviceTiming, Mirror, OperatingMode, garble,
};
use scan::{ConfigurableSource, Units, Variant};
use serialport::{SerialPort, TTYPort};

/// How the virtual device runs.
#[derive(Clone, Debug, PartialEq)]
pub struct VirtualOptions {
    /// The state it starts in.
    pub settings: DeviceSettings,
    /// How long it takes for things.
    pub timing: DeviceTiming,
    /// Garble the line when the host's port is at another rate.
    pub check_host_rate: bool,
    /// The longest it sleeps between looks at the line, seconds.
    pub quantum_s: f64,
}

impl Default for VirtualOptions {
    fn default() -> VirtualOptions {
        VirtualOptions {
            settings: DeviceSettings::default(),
            timing: DeviceTiming::default(),
            check_host_rate: true,
            quantum_s: 5e-4,
        }
    }
}

/// What the virtual device is doing, for reports and tests.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// The device model's counts.
    pub counters: DeviceCounters,
    /// Its line rate.
    pub baud: Baud,
    /// Its operating mode.
    pub mode: OperatingMode,
    /// The variant and units it measures.
    pub format: (Variant, Units),
    /// Host bytes lost because the host's port was at another rate.
    pub host_bytes_lost: u64,
    /// Device bytes garbled for the same reason.
    pub device_bytes_garbled: u64,
    /// Device bytes no host took (the terminal's buffer was full).
    pub device_bytes_unread: u64,
    /// Bytes the device has put on the line.
    pub device_bytes_sent: u64,
    /// Why the source stopped, if it did.
    pub source_stopped: Option<String>,
    /// The device's clock when the snapshot was taken, seconds since it
    /// started serving: its mirror turns end at whole multiples of 13.32
    /// ms on this clock.
    pub clock_s: f64,
}

/// Why the virtual device could not run.
#[derive(Debug, thiserror::Error)]
pub enum VirtualError {
    /// No pseudo-terminal could be made.
    #[error("cannot create a pseudo-terminal: {0}")]
    Pty(#[source] serialport::Error),
    /// The pseudo-terminal has no name.
    #[error("the pseudo-terminal has no path")]
    NoPath,
    /// Reading or writing the terminal failed.
    #[error("pseudo-terminal I/O failed: {0}")]
    Io(#[source] io::Error),
    /// The device thread panicked.
    #[error("the device thread panicked")]
    Panicked,
}

/// A virtual LMS 200 serving `S` on a pseudo-terminal.
pub struct VirtualLms200<S> {
    device: Device,
    source: S,
    master: TTYPort,
    /// The terminal's own end, held open so the line stays up between hosts.
    _slave: TTYPort,
    path: PathBuf,
    options: VirtualOptions,
    snapshot: Snapshot,
}

impl<S: ConfigurableSource> VirtualLms200<S> {
    /// A device on a new pseudo-terminal; hosts open [`VirtualLms200::path`].
    pub fn new(mut source: S, options: VirtualOptions) -> Result<VirtualLms200<S>, VirtualError> {
        let (master, slave) = TTYPort::pair().map_err(VirtualError::Pty)?;
        let path = PathBuf::from(slave.name().ok_or(VirtualError::NoPath)?);
        let device = Device::new(options.settings.clone(), options.timing, 0.0);
        source.set_format(device.variant(), device.units());
        let snapshot = Snapshot {
            counters: device.counters(),
            baud: device.baud(),
            mode: device.mode(),
            format: device.format(),
            host_bytes_lost: 0,
            device_bytes_garbled: 0,
            device_bytes_unread: 0,
            device_bytes_sent: 0,
            source_stopped: None,
            clock_s: 0.0,
        };
        Ok(VirtualLms200 {
            device,
            source,
            master,
            _slave: slave,
            path,
            options,
            snapshot,
        })
    }

    /// The terminal a host opens.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Serves until `stop` is set; `report` sees a snapshot every loop.
    pub fn run(
        &mut self,
        stop: &AtomicBool,
        mut report: impl FnMut(&Snapshot),
    ) -> Result<Snapshot, VirtualError> {
        let start = Instant::now();
        let clock = || start.elapsed().as_secs_f64();
        let mut mirror = Mirror::new(self.device.variant());
        let mut inbox = [0u8; 2048];
        let mut outbox: Vec<(Baud, Vec<u8>)> = Vec::new();
        while !stop.load(Ordering::Relaxed) {
            let now = clock();
            mirror.turn(&mut self.device, &mut self.source, now);
            if let Some(why) = mirror.source_stopped() {
                self.snapshot
                    .source_stopped
                    .get_or_insert_with(|| why.to_string());
            }
            outbox.clear();
            self.device
                .transmit_runs(now, |baud, bytes| outbox.push((baud, bytes.to_vec())));
            for (baud, bytes) in &outbox {
                self.send(*baud, bytes)?;
            }
            self.refresh_snapshot();
            self.snapshot.clock_s = clock();
            report(&self.snapshot);
            let wake = self
                .device
                .next_wakeup_s()
                .unwrap_or(f64::INFINITY)
                .max(now + self.options.quantum_s);
            let until = wake.min(mirror.next_end_s()).min(now + 0.01);
            let wait = Duration::from_secs_f64((until - clock()).max(0.0));
            if let Some(n) = self.listen(&mut inbox, wait)? {
                let at = clock();
                if self.host_rate_matches() {
                    self.device.receive(at, &inbox[..n]);
                } else {
                    self.snapshot.host_bytes_lost += n as u64;
                }
            }
        }
        self.refresh_snapshot();
        Ok(self.snapshot.clone())
    }

    /// Waits up to `wait` for host bytes.
    fn listen(&mut self, buf: &mut [u8], wait: Duration) -> Result<Option<usize>, VirtualError> {
        let _ = self.master.set_timeout(wait);
        match self.master.read(buf) {
            Ok(0) => Ok(None),
            Ok(n) => Ok(Some(n)),
            Err(e) if is_quiet(&e) => Ok(None),
            Err(e) => Err(VirtualError::Io(e)),
        }
    }

    /// Puts device bytes on the line, garbled when the host listens at
    /// another rate, dropped when no host takes them.
    fn send(&mut self, baud: Baud, bytes: &[u8]) -> Result<(), VirtualError> {
        self.snapshot.device_bytes_sent += bytes.len() as u64;
        let sent_at = baud.bits_per_second();
        let garbled;
        let bytes = match self.host_rate() {
            Some(host) if self.options.check_host_rate && host != sent_at => {
                garbled = garble(bytes, sent_at, host, self.snapshot.device_bytes_sent);
                self.snapshot.device_bytes_garbled += bytes.len() as u64;
                &garbled[..]
            }
            _ => bytes,
        };
        let _ = self.master.set_timeout(Duration::ZERO);
        let mut written = 0;
        while written < bytes.len() {
            match self.master.write(&bytes[written..]) {
                Ok(0) => break,
                Ok(n) => written += n,
                Err(e) if is_quiet(&e) => break,
                Err(e) => return Err(VirtualError::Io(e)),
            }
        }
        self.snapshot.device_bytes_unread += (bytes.len() - written) as u64;
        Ok(())
    }

    /// The rate the host set on its end of the terminal.
    fn host_rate(&self) -> Option<u32> {
        self.master.baud_rate().ok()
    }

    fn host_rate_matches(&self) -> bool {
        !self.options.check_host_rate
            || self.host_rate() == Some(self.device.baud().bits_per_second())
    }

    fn refresh_snapshot(&mut self) {
        self.snapshot.counters = self.device.counters();
        self.snapshot.baud = self.device.baud();
        self.snapshot.mode = self.device.mode();
        self.snapshot.format = self.device.format();
    }
}

fn is_quiet(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted
    )
}

/// A virtual device running on its own thread.
pub struct RunningDevice {
    path: PathBuf,
    stop: Arc<AtomicBool>,
    snapshot: Arc<Mutex<Option<Snapshot>>>,
    thread: Option<JoinHandle<Result<Snapshot, VirtualError>>>,
}

/// Starts a virtual LMS 200 serving `source` on a new pseudo-terminal, on a
/// thread of its own.
///
/// ```
/// use lms200_serial::{RoomSource, VirtualOptions, spawn};
/// use scan::{Units, Variant};
///
/// let room = RoomSource::new(1, Variant::FOV180_RES05, Units::Mm);
/// let device = spawn(room, VirtualOptions::default()).unwrap();
/// assert!(device.path().exists());
/// let last = device.stop().unwrap();
/// assert_eq!(last.counters.requests, 0);
/// ```
pub fn spawn<S>(source: S, options: VirtualOptions) -> Result<RunningDevice, VirtualError>
where
    S: ConfigurableSource + Send + 'static,
{
    let mut device = VirtualLms200::new(source, options)?;
    let path = device.path().to_path_buf();
    let stop = Arc::new(AtomicBool::new(false));
    let snapshot = Arc::new(Mutex::new(None));
    let thread = {
        let stop = Arc::clone(&stop);
        let snapshot = Arc::clone(&snapshot);
        std::thread::Builder::new()
            .name("virtual-lms200".to_string())
            .spawn(move || {
                device.run(&stop, |s| {
                    *snapshot.lock().unwrap_or_else(PoisonError::into_inner) = Some(s.clone());
                })
            })
            .map_err(VirtualError::Io)?
    };
    Ok(RunningDevice {
        path,
        stop,
        snapshot,
        thread: Some(thread),
    })
}

impl RunningDevice {
    /// The terminal a host opens.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// What the device is doing now (`None` before its first loop).
    pub fn snapshot(&self) -> Option<Snapshot> {
        self.snapshot
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// Stops the device, closing its terminal (a host sees the line go),
    /// and returns its last snapshot.
    pub fn stop(mut self) -> Result<Snapshot, VirtualError> {
        self.finish()
    }

    fn finish(&mut self) -> Result<Snapshot, VirtualError> {
        self.stop.store(true, Ordering::Relaxed);
        match self.thread.take() {
            Some(thread) => thread.join().map_err(|_| VirtualError::Panicked)?,
            None => Err(VirtualError::Panicked),
        }
    }
}

impl Drop for RunningDevice {
    fn drop(&mut self) {
        if self.thread.is_some() {
            let _ = self.finish();
        }
    }
}
