//! A [`Host`] and a [`Device`] on an in-memory serial line, on a simulated
//! clock: the host's bytes reach the device at the host's line rate, the
//! device's leave at its own pace, its mirror turns every 13.32 ms, and
//! the clock jumps from one thing to do to the next. Seconds of protocol
//! run in milliseconds, the same every time.
//!
//! As on a real line, a host and a device at different rates do not
//! understand each other: the host's bytes are lost (framing errors) and
//! the device's arrive as garbage ([`garble`]). Hooks can damage the bytes
//! in either direction ([`SimLine::tamper_to_host`],
//! [`SimLine::tamper_to_device`]).
//!
//! ```
//! use lms200::{Baud, DeviceSettings, DeviceTiming, HostOptions, SimLine};
//! use scan::FixedFormat;
//! use scan::{Scan, Units, Variant};
//!
//! // A device a previous host left at 38400 Bd, serving empty scans.
//! struct Empty;
//! impl scan::ScanSource for Empty {
//!     type Error = std::convert::Infallible;
//!     fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Self::Error> {
//!         let (v, u) = self.format();
//!         scan.reset(scan.index + 1, v, u, 0.0);
//!         scan.beams.extend((0..v.values()).map(|i| scan::Beam {
//!             angle_rad: v.angle_rad(i),
//!             t_s: 0.0,
//!             reading: scan::Reading::NoEcho,
//!         }));
//!         Ok(true)
//!     }
//!     fn format(&self) -> (Variant, Units) { (Variant::FOV180_RES1, Units::Mm) }
//! }
//! let settings = DeviceSettings {
//!     baud: Baud::B38400,
//!     variant: Variant::FOV180_RES1,
//!     ..DeviceSettings::default()
//! };
//! let mut line = SimLine::new(HostOptions::default(), settings, DeviceTiming::default(), FixedFormat(Empty));
//! line.connect().unwrap();
//! assert_eq!(line.host().baud(), Baud::B38400);
//! let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
//! line.next_scan(&mut scan).unwrap();
//! assert_eq!(scan.beams.len(), 181);
//! ```

use draw::Key;
use std::collections::VecDeque;
use std::time::Duration;

use scan::Scan;

use crate::device::{Device, DeviceSettings, DeviceTiming};
use crate::host::{Answer, Command, Host, HostError, HostEvent, HostOptions, Transmit};
use crate::mirror::Mirror;
use crate::request::Baud;
use scan::ConfigurableSource;

/// The longest simulated time a helper waits for the host, seconds.
const PATIENCE_S: u64 = 3600;

/// Rewrites bytes on their way: `(time in seconds, bytes) -> bytes`.
pub type Tamper = Box<dyn FnMut(f64, &[u8]) -> Vec<u8>>;

/// What went over the line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LineCounters {
    /// Bytes the host wrote.
    pub host_bytes_sent: u64,
    /// Host bytes lost because the device was at another rate.
    pub host_bytes_lost: u64,
    /// Bytes the device sent.
    pub device_bytes_sent: u64,
    /// Device bytes garbled because the host was at another rate.
    pub device_bytes_garbled: u64,
}

/// A host byte on its way, with when it arrives and the rate it was sent at.
struct InFlight {
    at_s: f64,
    byte: u8,
    baud: Baud,
}

/// A host and a device on a simulated line.
pub struct SimLine<S> {
    host: Host,
    device: Device,
    source: S,
    mirror: Mirror,
    now: Duration,
    host_baud: Baud,
    host_line_free_s: f64,
    to_device: VecDeque<InFlight>,
    runs: Vec<(Baud, Vec<u8>)>,
    to_host_tamper: Option<Tamper>,
    to_device_tamper: Option<Tamper>,
    counters: LineCounters,
    received: Vec<(Duration, Vec<u8>)>,
}

impl<S: ConfigurableSource> SimLine<S> {
    /// A device in `settings`, serving `source`, and a host with `options`
    /// that starts looking for it, both at time 0.
    pub fn new(
        options: HostOptions,
        settings: DeviceSettings,
        timing: DeviceTiming,
        mut source: S,
    ) -> SimLine<S> {
        let device = Device::new(settings, timing, 0.0);
        source.set_format(device.variant(), device.units());
        SimLine {
            host: Host::new(options, Duration::ZERO),
            mirror: Mirror::new(device.variant()),
            device,
            source,
            now: Duration::ZERO,
            host_baud: Baud::B9600,
            host_line_free_s: 0.0,
            to_device: VecDeque::new(),
            runs: Vec::new(),
            to_host_tamper: None,
            to_device_tamper: None,
            counters: LineCounters::default(),
            received: Vec::new(),
        }
    }

    /// A new host with `options` on the line, from now (the old one is
    /// gone, as when a program closes the port and another opens it).
    pub fn new_host(&mut self, options: HostOptions) {
        self.host = Host::new(options, self.now);
    }

    /// The host.
    pub fn host(&self) -> &Host {
        &self.host
    }

    /// The host, to command it.
    pub fn host_mut(&mut self) -> &mut Host {
        &mut self.host
    }

    /// The device.
    pub fn device(&self) -> &Device {
        &self.device
    }

    /// The source the device serves.
    pub fn source(&self) -> &S {
        &self.source
    }

    /// The simulated time.
    pub fn now(&self) -> Duration {
        self.now
    }

    /// What went over the line.
    pub fn counters(&self) -> LineCounters {
        self.counters
    }

    /// Passes every run of device bytes through `tamper` before the host
    /// hears it.
    pub fn tamper_to_host(&mut self, tamper: Tamper) {
        self.to_host_tamper = Some(tamper);
    }

    /// Passes every write of the host through `tamper` before it goes on
    /// the line.
    pub fn tamper_to_device(&mut self, tamper: Tamper) {
        self.to_device_tamper = Some(tamper);
    }

    /// Stops tampering in both directions.
    pub fn stop_tampering(&mut self) {
        self.to_host_tamper = None;
        self.to_device_tamper = None;
    }

    /// The telegrams the helpers took from the host's events so far
    /// (with [`Host::report_telegrams`] on), with their receive times.
    pub fn take_received(&mut self) -> Vec<(Duration, Vec<u8>)> {
        std::mem::take(&mut self.received)
    }

    /// Moves the clock to the next moment something happens, and lets it
    /// happen.
    pub fn step(&mut self) {
        let next = self.next_instant();
        self.advance_to(next);
    }

    /// Runs until `until`.
    pub fn run_until(&mut self, until: Duration) {
        while self.now < until {
            let next = self.next_instant().min(until);
            self.advance_to(next);
        }
    }

    /// Runs until the host is ready or has failed to find or set up the device.
    pub fn connect(&mut self) -> Result<(), HostError> {
        self.await_outcome().map(|_| ())
    }

    /// Commands the host and runs until it answers.
    pub fn ask(&mut self, command: Command) -> Result<Answer, HostError> {
        self.host.command(self.now, command);
        loop {
            if let HostEvent::Answer(answer) = self.await_outcome()? {
                return Ok(answer);
            }
        }
    }

    /// Runs until the next scan is in `scan`, starting the stream if none runs.
    pub fn next_scan(&mut self, scan: &mut Scan) -> Result<(), HostError> {
        let limit = self.limit();
        loop {
            let received = &mut self.received;
            let tap = |at, bytes: &[u8]| received.push((at, bytes.to_vec()));
            if let Some(done) = self.host.poll_next_scan(self.now, scan, tap) {
                return done;
            }
            self.step_within(limit)?;
        }
    }

    fn await_outcome(&mut self) -> Result<HostEvent, HostError> {
        let limit = self.limit();
        loop {
            let received = &mut self.received;
            let tap = |at, bytes: &[u8]| received.push((at, bytes.to_vec()));
            if let Some(outcome) = self.host.poll_outcome(tap) {
                return outcome;
            }
            self.step_within(limit)?;
        }
    }

    fn limit(&self) -> Duration {
        self.now + Duration::from_secs(PATIENCE_S)
    }

    fn step_within(&mut self, limit: Duration) -> Result<(), HostError> {
        if self.now >= limit {
            return Err(HostError::Timeout {
                waiting_for: "anything from the host".to_string(),
                after_s: PATIENCE_S as f64,
                baud: self.host.baud(),
            });
        }
        self.step();
        Ok(())
    }

    /// The next moment the device, its mirror, a byte on the line or the
    /// host has something to do (and at least a nanosecond on).
    fn next_instant(&self) -> Duration {
        let device_side = [
            self.device.next_wakeup_s(),
            Some(self.mirror.next_end_s()),
            self.to_device.front().map(|f| f.at_s),
        ]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min);
        let mut next = not_before(device_side);
        if let Some(t) = self.host.poll_timeout() {
            next = next.min(t);
        }
        next.max(self.now + Duration::from_nanos(1))
    }

    fn advance_to(&mut self, now: Duration) {
        self.now = now;
        let now_s = now.as_secs_f64();
        self.mirror.turn(&mut self.device, &mut self.source, now_s);
        self.deliver_to_device(now_s);
        self.deliver_to_host(now);
        self.host.handle_timeout(now);
        self.carry_out(now_s);
    }

    /// Host bytes that have arrived reach the device, if it listens at
    /// their rate.
    fn deliver_to_device(&mut self, now_s: f64) {
        let mut heard = Vec::new();
        while let Some(byte) = self.to_device.front().filter(|f| f.at_s <= now_s) {
            if byte.baud == self.device.baud() {
                heard.push(byte.byte);
            } else {
                self.counters.host_bytes_lost += 1;
            }
            self.to_device.pop_front();
        }
        if !heard.is_empty() {
            self.device.receive(now_s, &heard);
        }
    }

    /// What the device has sent reaches the host, garbled when the host
    /// listens at another rate.
    fn deliver_to_host(&mut self, now: Duration) {
        let now_s = now.as_secs_f64();
        let runs = &mut self.runs;
        self.device
            .transmit_runs(now_s, |baud, bytes| runs.push((baud, bytes.to_vec())));
        for (baud, bytes) in std::mem::take(&mut self.runs) {
            self.counters.device_bytes_sent += bytes.len() as u64;
            let mut bytes = if baud == self.host_baud {
                bytes
            } else {
                self.counters.device_bytes_garbled += bytes.len() as u64;
                let salt = self.counters.device_bytes_sent;
                garble(
                    &bytes,
                    baud.bits_per_second(),
                    self.host_baud.bits_per_second(),
                    salt,
                )
            };
            if let Some(tamper) = &mut self.to_host_tamper {
                bytes = tamper(now_s, &bytes);
            }
            self.host.handle_input(now, &bytes);
        }
    }

    /// Writes the host's bytes onto the line and sets its rate, in order.
    fn carry_out(&mut self, now_s: f64) {
        while let Some(transmit) = self.host.poll_transmit() {
            match transmit {
                Transmit::SetBaud(baud) => self.host_baud = baud,
                Transmit::Write(bytes) => {
                    let bytes = match &mut self.to_device_tamper {
                        Some(tamper) => tamper(now_s, &bytes),
                        None => bytes,
                    };
                    self.send_to_device(now_s, &bytes);
                }
            }
        }
    }

    fn send_to_device(&mut self, now_s: f64, bytes: &[u8]) {
        let byte_s = self.host_baud.byte_time_s();
        let mut at_s = self.host_line_free_s.max(now_s);
        for &byte in bytes {
            at_s += byte_s;
            self.to_device.push_back(InFlight {
                at_s,
                byte,
                baud: self.host_baud,
            });
        }
        self.host_line_free_s = at_s;
        self.counters.host_bytes_sent += bytes.len() as u64;
    }
}

/// The first [`Duration`] at or after `s` seconds (`Duration::MAX` for
/// never).
fn not_before(s: f64) -> Duration {
    let Ok(d) = Duration::try_from_secs_f64(s.max(0.0)) else {
        return Duration::MAX;
    };
    if d.as_secs_f64() < s {
        d + Duration::from_nanos(1)
    } else {
        d
    }
}

/// What a receiver at `host_bps` makes of bytes sent at `device_bps`:
/// garbage, about one byte per byte sent when it is faster, proportionally
/// fewer when it is slower. Deterministic in the stream position `salt`.
///
/// ```
/// let sent = [0x02u8; 400];
/// assert_eq!(lms200::garble(&sent, 38_400, 9600, 0).len(), 100);
/// assert_ne!(lms200::garble(&sent, 9600, 38_400, 0), sent);
/// ```
pub fn garble(bytes: &[u8], device_bps: u32, host_bps: u32, salt: u64) -> Vec<u8> {
    if bytes.is_empty() {
        return Vec::new();
    }
    let ratio = (f64::from(host_bps) / f64::from(device_bps)).min(1.0);
    let count = ((bytes.len() as f64 * ratio).round() as usize).max(1);
    (0..count)
        .map(|i| Key::new(salt, (i as u64, 0), 0).bits(0) as u8 ^ bytes[i * bytes.len() / count])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn garbage_at_a_slower_host_is_fewer_bytes() {
        let bytes = [0x02u8; 400];
        assert_eq!(garble(&bytes, 38_400, 9600, 0).len(), 100);
        assert_eq!(garble(&bytes, 9600, 500_000, 0).len(), 400);
        assert_ne!(garble(&bytes, 9600, 38_400, 0), bytes);
    }

    #[test]
    fn not_before_never_rounds_early() {
        for s in [0.0, 1e-9, 0.1, 1.0 / 3.0, 13.32e-3 * 7.0, 1e6 + 0.3] {
            assert!(not_before(s).as_secs_f64() >= s);
            assert!(not_before(s).as_secs_f64() - s < 2e-9 * s.max(1.0));
        }
        assert_eq!(not_before(f64::INFINITY), Duration::MAX);
    }
}
