//! The host driver: a thin I/O loop around the sans-IO [`lms200::Host`],
//! which finds an LMS 200, configures it only where it differs, and
//! streams its scans. The loop reads the port with timeouts up to the
//! host's next deadline, feeds it the bytes and the clock, writes what it
//! returns and switches the port's rate when told.
//!
//! Times are seconds since the driver opened the port
//! ([`Lms200::opened_at`] gives the wall-clock time of 0); how scans are
//! timed and numbered is described at [`lms200::Host`].
//!
//! Which stream it reads is [`DriverOptions::stream`]: full scans (0x24,
//! the default), interlaced partial scans put back together (0x2A), the
//! means of NN scans (0x26), a subrange of values (0x27) or the means of a
//! subrange (0x28), e.g.
//!
//! ```no_run
//! use lms200_serial::{DriverOptions, Lms200, StreamKind};
//!
//! // Values 1 to 181 (1-based, inclusive, as on the wire): the right half
//! // of a 180°/0.5° scan; or `StreamKind::Mean { scans: 10 }`, or
//! // `StreamKind::MeanSubrange { scans: 10, first: 1, last: 181 }`.
//! let options = DriverOptions {
//!     stream: StreamKind::Subrange { first: 1, last: 181 },
//!     ..DriverOptions::default()
//! };
//! let lms = Lms200::open("/dev/ttyUSB0", options)?;
//! # Ok::<(), lms200_serial::DriverError>(())
//! ```
//!
//! A subrange's scans carry only the beams sent, each at its own angle; a
//! mean comes every NN scans, timed as the last of them. Parameters the
//! device refuses (NN outside 2..250, a subrange outside the variant) are
//! [`DriverError::Refused`] when the stream starts.

use std::io::{self, Read, Write};
use std::time::{Duration, Instant, SystemTime};

use lms200::{
    Answer, Baud, Command, Config, ErrorEntry, Host, HostError, HostEvent, ReplyError,
    StatusReport, StreamError, Transmit,
};
pub use lms200::{
    BaudChoice, HostOptions as DriverOptions, HostStats as DriverStats, HostTiming, StreamKind,
};
use scan::{Scan, ScanSource, Units, Variant};
use serialport::{ClearBuffer, SerialPort};

/// The longest single read, so that a host without deadlines still looks
/// at the clock.
const MAX_READ_WAIT: Duration = Duration::from_millis(100);
/// The shortest read timeout (a zero timeout would spin).
const MIN_READ_WAIT: Duration = Duration::from_millis(1);

/// Why the driver could not do what was asked.
#[derive(Debug, thiserror::Error)]
pub enum DriverError {
    /// The port would not open.
    #[error("cannot open {path}: {source}")]
    Open {
        /// The port.
        path: String,
        /// Why.
        #[source]
        source: serialport::Error,
    },
    /// A port setting (the rate) failed.
    #[error("{path}: cannot set the port: {source}")]
    Port {
        /// The port.
        path: String,
        /// Why.
        #[source]
        source: serialport::Error,
    },
    /// Reading or writing failed: the cable was pulled, the device vanished.
    #[error("{path}: the line is gone: {source}")]
    Disconnected {
        /// The port.
        path: String,
        /// Why.
        #[source]
        source: io::Error,
    },
    /// Nothing answered at any rate tried.
    #[error("{path}: no LMS 200 answered at {tried} Bd")]
    NoDevice {
        /// The port.
        path: String,
        /// The rates tried, e.g. `9600, 19200`.
        tried: String,
    },
    /// A reply or a scan did not come in time.
    #[error("{path}: no {waiting_for} within {after_s:.2} s at {baud} Bd")]
    Timeout {
        /// The port.
        path: String,
        /// What was awaited.
        waiting_for: String,
        /// How long.
        after_s: f64,
        /// The rate.
        baud: Baud,
    },
    /// Every try of a request was NAKed.
    #[error("{path}: command {command:#04x} NAKed {tries} times")]
    Nak {
        /// The port.
        path: String,
        /// The command.
        command: u8,
        /// How often.
        tries: u32,
    },
    /// The device answered 0x92.
    #[error("{path}: command {command:#04x} is not allowed in the device's state (0x92)")]
    NotAllowed {
        /// The port.
        path: String,
        /// The command.
        command: u8,
    },
    /// The device refused a setting.
    #[error("{path}: the device refused {what}")]
    Refused {
        /// The port.
        path: String,
        /// What.
        what: String,
    },
    /// A reply that does not decode.
    #[error("{path}: bad reply to {command:#04x}: {source}")]
    BadReply {
        /// The port.
        path: String,
        /// The command.
        command: u8,
        /// Why.
        #[source]
        source: ReplyError,
    },
    /// The device is set up in a way the driver cannot decode.
    #[error("{path}: the device reports {what}")]
    Unsupported {
        /// The port.
        path: String,
        /// What.
        what: String,
    },
}

impl DriverError {
    /// The host's `error` on the port at `path`.
    fn from_host(path: &str, error: HostError) -> DriverError {
        let path = path.to_string();
        match error {
            HostError::NoDevice { tried } => DriverError::NoDevice { path, tried },
            HostError::Timeout {
                waiting_for,
                after_s,
                baud,
            } => DriverError::Timeout {
                path,
                waiting_for,
                after_s,
                baud,
            },
            HostError::Nak { command, tries } => DriverError::Nak {
                path,
                command,
                tries,
            },
            HostError::NotAllowed { command } => DriverError::NotAllowed { path, command },
            HostError::Refused { what } => DriverError::Refused { path, what },
            HostError::BadReply { command, source } => DriverError::BadReply {
                path,
                command,
                source,
            },
            HostError::Unsupported { what } => DriverError::Unsupported { path, what },
        }
    }
}

/// Receives every telegram the driver takes off the line, as it came (STX
/// to CRC, the CRC good), with the time its last read returned: seconds
/// since the port was opened, the clock of the scans. Called on the
/// driver's thread, from the first probe on; keep it short (send the bytes
/// to a channel, say).
pub type TelegramTap = Box<dyn FnMut(f64, &[u8]) + Send>;

/// An LMS 200 on a serial port.
///
/// ```no_run
/// use lms200_serial::{DriverOptions, Lms200};
/// use scan::{Scan, ScanSource, Units, Variant};
///
/// let options = DriverOptions {
///     variant: Some(Variant::FOV180_RES05),
///     units: Some(Units::Mm),
///     ..DriverOptions::default()
/// };
/// let mut lms = Lms200::open("/dev/ttyUSB0", options)?;
/// let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
/// lms.next_scan(&mut scan)?;
/// println!("{} beams at t = {:.3} s", scan.beams.len(), scan.t_s);
/// # Ok::<(), lms200_serial::DriverError>(())
/// ```
pub struct Lms200 {
    port: Box<dyn SerialPort>,
    path: String,
    host: Host,
    epoch: Instant,
    opened_at: SystemTime,
    tap: Option<TelegramTap>,
}

impl Lms200 {
    /// Opens `path`, finds the device, and sets it up as `options` say.
    pub fn open(path: &str, options: DriverOptions) -> Result<Lms200, DriverError> {
        Lms200::open_tapped(path, options, None)
    }

    /// [`Lms200::open`], handing every telegram received (from the first
    /// probe on) to `tap` as well.
    pub fn open_tapped(
        path: &str,
        options: DriverOptions,
        tap: Option<TelegramTap>,
    ) -> Result<Lms200, DriverError> {
        let first = match options.baud {
            BaudChoice::Auto => Baud::B9600,
            BaudChoice::Fixed(b) => b,
        };
        let port = serialport::new(path, first.bits_per_second())
            .timeout(Duration::from_millis(10))
            .open()
            .map_err(|source| DriverError::Open {
                path: path.to_string(),
                source,
            })?;
        Lms200::from_port_tapped(port, path, options, tap)
    }

    /// Uses an open port (a pseudo-terminal in tests, say).
    pub fn from_port(
        port: Box<dyn SerialPort>,
        path: &str,
        options: DriverOptions,
    ) -> Result<Lms200, DriverError> {
        Lms200::from_port_tapped(port, path, options, None)
    }

    /// [`Lms200::from_port`] with a [`TelegramTap`].
    pub fn from_port_tapped(
        port: Box<dyn SerialPort>,
        path: &str,
        options: DriverOptions,
        tap: Option<TelegramTap>,
    ) -> Result<Lms200, DriverError> {
        let mut host = Host::new(options, Duration::ZERO);
        host.report_telegrams(tap.is_some());
        let mut lms = Lms200 {
            port,
            path: path.to_string(),
            host,
            epoch: Instant::now(),
            opened_at: SystemTime::now(),
            tap,
        };
        lms.await_outcome()?;
        Ok(lms)
    }

    /// The port's path.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The line rate in use.
    pub fn baud(&self) -> Baud {
        self.host.baud()
    }

    /// The variant in force.
    pub fn variant(&self) -> Variant {
        self.host.variant()
    }

    /// The units in force.
    pub fn units(&self) -> Units {
        self.host.units()
    }

    /// The configuration block as last read or written.
    pub fn config(&self) -> &Config {
        self.host.config()
    }

    /// The wall-clock time of t = 0 of the scans' times.
    pub fn opened_at(&self) -> SystemTime {
        self.opened_at
    }

    /// What the driver has counted.
    pub fn stats(&self) -> DriverStats {
        self.host.stats()
    }

    /// The last stream errors, with their byte offsets.
    pub fn recent_errors(&self) -> impl Iterator<Item = &StreamError> {
        self.host.recent_errors()
    }

    /// Asks for the status report.
    pub fn status(&mut self) -> Result<StatusReport, DriverError> {
        match self.ask(Command::Status)? {
            Answer::Status(report) => Ok(*report),
            _ => Err(self.unanswered(0x31)),
        }
    }

    /// Asks for the type string.
    pub fn device_type(&mut self) -> Result<String, DriverError> {
        match self.ask(Command::Type)? {
            Answer::Type(text) => Ok(text),
            _ => Err(self.unanswered(0x3A)),
        }
    }

    /// Asks for the error list.
    pub fn errors(&mut self) -> Result<Vec<ErrorEntry>, DriverError> {
        match self.ask(Command::Errors)? {
            Answer::Errors(list) => Ok(list),
            _ => Err(self.unanswered(0x32)),
        }
    }

    /// Reads the configuration block.
    pub fn read_config(&mut self) -> Result<Config, DriverError> {
        match self.ask(Command::ReadConfig)? {
            Answer::Config(config) => Ok(config),
            _ => Err(self.unanswered(0x74)),
        }
    }

    /// Starts the stream the options ask for.
    pub fn start_stream(&mut self) -> Result<(), DriverError> {
        self.ask(Command::StartStream).map(|_| ())
    }

    /// Stops streaming (mode 0x25).
    pub fn stop_stream(&mut self) -> Result<(), DriverError> {
        self.ask(Command::StopStream).map(|_| ())
    }

    fn now(&self) -> Duration {
        self.epoch.elapsed()
    }

    /// Commands the host and waits for its answer.
    fn ask(&mut self, command: Command) -> Result<Answer, DriverError> {
        self.host.command(self.now(), command);
        loop {
            if let HostEvent::Answer(answer) = self.await_outcome()? {
                return Ok(answer);
            }
        }
    }

    /// Runs the line until the host is ready or answers, or fails.
    fn await_outcome(&mut self) -> Result<HostEvent, DriverError> {
        loop {
            let tap = &mut self.tap;
            let outcome = self.host.poll_outcome(|at, bytes| {
                if let Some(tap) = tap {
                    tap(at.as_secs_f64(), bytes);
                }
            });
            match outcome {
                Some(outcome) => return outcome.map_err(|e| DriverError::from_host(&self.path, e)),
                None => self.pump()?,
            }
        }
    }

    /// The next scan from the stream into `scan`, starting it if needed.
    fn read_scan(&mut self, scan: &mut Scan) -> Result<(), DriverError> {
        loop {
            let now = self.now();
            let tap = &mut self.tap;
            let done = self.host.poll_next_scan(now, scan, |at, bytes| {
                if let Some(tap) = tap {
                    tap(at.as_secs_f64(), bytes);
                }
            });
            match done {
                Some(done) => return done.map_err(|e| DriverError::from_host(&self.path, e)),
                None => self.pump()?,
            }
        }
    }

    /// Carries out what the host asks of the line, reads what has arrived
    /// (waiting at most until the host's next deadline) and lets the host
    /// act on it and on the time.
    fn pump(&mut self) -> Result<(), DriverError> {
        self.carry_out()?;
        let now = self.now();
        let wait = self
            .host
            .poll_timeout()
            .map_or(MAX_READ_WAIT, |t| t.saturating_sub(now))
            .clamp(MIN_READ_WAIT, MAX_READ_WAIT);
        let _ = self.port.set_timeout(wait);
        let mut buf = [0u8; 4096];
        match self.port.read(&mut buf) {
            Ok(0) => return Err(self.gone(io::ErrorKind::UnexpectedEof.into())),
            Ok(n) => self.host.handle_input(self.now(), &buf[..n]),
            Err(e) if is_timeout(&e) => {}
            Err(e) => return Err(self.gone(e)),
        }
        self.host.handle_timeout(self.now());
        self.carry_out()
    }

    /// Writes the host's bytes and sets the port's rate, in order.
    fn carry_out(&mut self) -> Result<(), DriverError> {
        while let Some(transmit) = self.host.poll_transmit() {
            match transmit {
                Transmit::Write(bytes) => self
                    .port
                    .write_all(&bytes)
                    .map_err(|source| self.gone(source))?,
                Transmit::SetBaud(baud) => self
                    .port
                    .set_baud_rate(baud.bits_per_second())
                    .and_then(|()| self.port.clear(ClearBuffer::Input))
                    .map_err(|source| DriverError::Port {
                        path: self.path.clone(),
                        source,
                    })?,
            }
        }
        Ok(())
    }

    fn gone(&self, source: io::Error) -> DriverError {
        DriverError::Disconnected {
            path: self.path.clone(),
            source,
        }
    }

    /// An answer of another kind than asked for (the host answers in order,
    /// so this does not happen).
    fn unanswered(&self, command: u8) -> DriverError {
        DriverError::BadReply {
            path: self.path.clone(),
            command,
            source: ReplyError::UnknownCode(command),
        }
    }
}

impl Drop for Lms200 {
    /// Leaves the device in request mode, as a courtesy to the next host.
    fn drop(&mut self) {
        if let Some(bytes) = self.host.farewell() {
            let _ = self.port.write_all(&bytes);
        }
    }
}

impl ScanSource for Lms200 {
    type Error = DriverError;

    /// Starts the stream if needed and fills `scan` with the next scan. A
    /// device never ends its stream: `Ok(false)` does not occur.
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, DriverError> {
        self.read_scan(scan).map(|()| true)
    }

    fn format(&self) -> (Variant, Units) {
        (self.host.variant(), self.host.units())
    }
}

fn is_timeout(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted
    )
}
