//! The host driver: finds an LMS 200 on a serial port, configures it only
//! where it differs, and streams its scans.
//!
//! # Timing of the scans
//!
//! A scan telegram leaves the device as soon as its scan ends (its last
//! mirror turn), so the scan's start is estimated as
//!
//! ```text
//! t_start = t_received − bytes × 10 / baud − scan duration − latency
//! ```
//!
//! where `t_received` is when the read that completed the telegram
//! returned, `bytes × 10 / baud` the telegram's time on the line, the scan
//! duration `turns × 13.32 ms`, and `latency` a configurable constant for
//! the adapter and the operating system ([`HostTiming::latency_s`], 0 by
//! default). A partial scan (mode 0x2A) is sent at the end of its own turn,
//! so a reassembled scan's start comes from its first turn's telegram minus
//! one turn. Each beam's time is the start plus
//! [`scan::Variant::beam_time_offset_s`]. Times are seconds since the driver
//! opened the port ([`Lms200::opened_at`] gives the wall-clock time of 0).
//!
//! A late read (a loaded host) makes `t_received`, and so every time, late
//! by as much; the estimate never runs early.
//!
//! # Scan numbers
//!
//! With real-time indices (configuration availability bit 1) a scan's
//! number follows the device's scan counter, so dropped scans leave gaps.
//! Without, the number advances by the scan periods between estimated
//! starts (at least 1).

use std::collections::VecDeque;
use std::io::{self, Read, Write};
use std::time::{Duration, Instant, SystemTime};

use lms200::{
    Baud, Config, DEFAULT_ADDRESS, Decoder, DecoderStats, ErrorEntry, Event, MeasuringMode,
    OperatingMode, REPLY_ADDRESS_BIT, Reassembler, Reply, ReplyError, Request, Response,
    ScanHeader, StatusReport, StreamError, Telegram, fill_scan,
};
use scan::{Scan, ScanSource, Units, Variant};
use serialport::{ClearBuffer, SerialPort};

/// How the driver finds the line rate.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum BaudChoice {
    /// Probe 9600, 19200, 38400 and 500000 in that order.
    Auto,
    /// Only this rate.
    Fixed(Baud),
}

/// Which measured-value stream to ask for.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum StreamKind {
    /// Mode 0x24: every full scan the line can carry.
    Full,
    /// Mode 0x2A: each interlaced partial scan, reassembled here.
    Partial,
}

/// Timeouts and waits, seconds. SICK's figures are minimums; the defaults
/// are generous for a loaded host.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct HostTiming {
    /// No ACK and no reply this long after a request: send it again (SICK: ACK within 60 ms).
    pub ack_timeout_s: f64,
    /// The longest wait for a reply once sent.
    pub reply_timeout_s: f64,
    /// The longest wait for the reply to a mode change (SICK: 3 s).
    pub mode_timeout_s: f64,
    /// Wait after a NAK before repeating (SICK: at least 30 ms).
    pub nak_wait_s: f64,
    /// Sends of one request before giving up.
    pub tries: u32,
    /// Wait after switching the port's rate (drivers use 250 ms–1 s).
    pub baud_settle_s: f64,
    /// How long each probed rate gets to answer.
    pub probe_window_s: f64,
    /// The longest wait for the next scan while streaming.
    pub scan_timeout_s: f64,
    /// Silence after which an incomplete telegram is given up (SICK: a
    /// device pauses at most 14 ms inside one).
    pub silence_s: f64,
    /// Receive latency subtracted from every time (adapter, operating system).
    pub latency_s: f64,
}

impl Default for HostTiming {
    fn default() -> HostTiming {
        HostTiming {
            ack_timeout_s: 0.5,
            reply_timeout_s: 1.0,
            mode_timeout_s: 3.5,
            nak_wait_s: lms200::NAK_WAIT_S,
            tries: 3,
            baud_settle_s: lms200::BAUD_SWITCH_WAIT_S,
            probe_window_s: 0.4,
            scan_timeout_s: 2.0,
            silence_s: 0.02,
            latency_s: 0.0,
        }
    }
}

/// What the driver sets up when it opens a device.
#[derive(Clone, Debug, PartialEq)]
pub struct DriverOptions {
    /// How to find the line rate.
    pub baud: BaudChoice,
    /// A rate to switch to once found (500 kBd carries every scan).
    pub session_baud: Option<Baud>,
    /// The variant to set, if it differs.
    pub variant: Option<Variant>,
    /// The units to set, if they differ (an EEPROM write).
    pub units: Option<Units>,
    /// Real-time indices on or off, if it differs (an EEPROM write).
    pub real_time_indices: Option<bool>,
    /// Full scans or partial scans.
    pub stream: StreamKind,
    /// The device address (0 for a default device).
    pub address: u8,
    /// Timeouts.
    pub timing: HostTiming,
}

impl Default for DriverOptions {
    fn default() -> DriverOptions {
        DriverOptions {
            baud: BaudChoice::Auto,
            session_baud: None,
            variant: None,
            units: None,
            real_time_indices: None,
            stream: StreamKind::Full,
            address: DEFAULT_ADDRESS,
            timing: HostTiming::default(),
        }
    }
}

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

/// What the driver has counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DriverStats {
    /// The decoder's counts (bytes, telegrams, errors by kind).
    pub decoder: DecoderStats,
    /// Scans delivered.
    pub scans: u64,
    /// Measured-value telegrams with a good CRC that did not fit the
    /// configured variant or units, or did not decode.
    pub rejected: u64,
    /// Partial sets discarded for a missing turn.
    pub partial_sets_discarded: u64,
    /// Requests sent again (no answer, or NAK).
    pub retries: u64,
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
    options: DriverOptions,
    decoder: Decoder,
    baud: Baud,
    epoch: Instant,
    opened_at: SystemTime,
    variant: Variant,
    units: Units,
    measuring_mode: MeasuringMode,
    config: Config,
    streaming: Option<StreamKind>,
    inbox: VecDeque<(f64, Telegram)>,
    acks: u64,
    naks: u64,
    activity: u64,
    reassembler: Reassembler<(f64, Option<u8>)>,
    numbering: Numbering,
    stats: DriverStats,
    recent_errors: VecDeque<StreamError>,
    tap: Option<TelegramTap>,
}

/// How many located stream errors the driver keeps.
const RECENT_ERRORS: usize = 32;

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
        let mut lms = Lms200 {
            port,
            path: path.to_string(),
            decoder: Decoder::new(options.address | REPLY_ADDRESS_BIT),
            baud: Baud::B9600,
            epoch: Instant::now(),
            opened_at: SystemTime::now(),
            variant: Variant::FOV180_RES05,
            units: Units::Mm,
            measuring_mode: MeasuringMode::DEFAULT,
            config: Config::default(),
            streaming: None,
            inbox: VecDeque::new(),
            acks: 0,
            naks: 0,
            activity: 0,
            reassembler: Reassembler::new(Variant::FOV180_RES05, Units::Mm),
            numbering: Numbering::default(),
            stats: DriverStats::default(),
            recent_errors: VecDeque::new(),
            tap,
            options,
        };
        lms.find_device()?;
        lms.configure()?;
        Ok(lms)
    }

    /// The port's path.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The line rate in use.
    pub fn baud(&self) -> Baud {
        self.baud
    }

    /// The variant in force.
    pub fn variant(&self) -> Variant {
        self.variant
    }

    /// The units in force.
    pub fn units(&self) -> Units {
        self.units
    }

    /// The configuration block as last read or written.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The wall-clock time of t = 0 of the scans' times.
    pub fn opened_at(&self) -> SystemTime {
        self.opened_at
    }

    /// What the driver has counted.
    pub fn stats(&self) -> DriverStats {
        DriverStats {
            decoder: *self.decoder.stats(),
            partial_sets_discarded: self.reassembler.discarded(),
            ..self.stats
        }
    }

    /// The last stream errors, with their byte offsets.
    pub fn recent_errors(&self) -> impl Iterator<Item = &StreamError> {
        self.recent_errors.iter()
    }

    /// Asks for the status report.
    pub fn status(&mut self) -> Result<StatusReport, DriverError> {
        match self.transact(&Request::Status)? {
            Reply::Status(report) => Ok(*report),
            other => Err(self.unexpected(0x31, &other)),
        }
    }

    /// Asks for the type string.
    pub fn device_type(&mut self) -> Result<String, DriverError> {
        match self.transact(&Request::Type)? {
            Reply::Type(text) => Ok(text),
            other => Err(self.unexpected(0x3A, &other)),
        }
    }

    /// Asks for the error list.
    pub fn errors(&mut self) -> Result<Vec<ErrorEntry>, DriverError> {
        match self.transact(&Request::Errors)? {
            Reply::Errors(list) => Ok(list),
            other => Err(self.unexpected(0x32, &other)),
        }
    }

    /// Reads the configuration block.
    pub fn read_config(&mut self) -> Result<Config, DriverError> {
        match self.transact(&Request::ReadConfig)? {
            Reply::Config(config) => Ok(config),
            other => Err(self.unexpected(0x74, &other)),
        }
    }

    /// Starts the stream the options ask for.
    pub fn start_stream(&mut self) -> Result<(), DriverError> {
        let kind = self.options.stream;
        let mode = match kind {
            StreamKind::Full => OperatingMode::StreamAll,
            StreamKind::Partial => OperatingMode::StreamPartial,
        };
        self.set_mode(mode)?;
        self.streaming = Some(kind);
        self.reassembler = Reassembler::new(self.variant, self.units);
        self.numbering = Numbering::default();
        Ok(())
    }

    /// Stops streaming (mode 0x25).
    pub fn stop_stream(&mut self) -> Result<(), DriverError> {
        self.streaming = None;
        self.set_mode(OperatingMode::OnRequest)
    }

    fn now_s(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64()
    }

    fn find_device(&mut self) -> Result<(), DriverError> {
        let rates: Vec<Baud> = match self.options.baud {
            BaudChoice::Auto => Baud::PROBE_ORDER.to_vec(),
            BaudChoice::Fixed(b) => vec![b],
        };
        for &baud in &rates {
            self.set_port_baud(baud)?;
            if self.answers_at(baud)? {
                return Ok(());
            }
        }
        let tried: Vec<String> = rates.iter().map(|b| b.to_string()).collect();
        Err(DriverError::NoDevice {
            path: self.path.clone(),
            tried: tried.join(", "),
        })
    }

    /// Stops any stream and asks for the status at `baud`: true when the
    /// device answered. A device that reports another rate than the one it
    /// answered at is believed, and checked at that rate.
    fn answers_at(&mut self, baud: Baud) -> Result<bool, DriverError> {
        let window = self.options.timing.probe_window_s;
        let before = (self.acks, self.naks, self.activity);
        let stopped = self.try_once(&Request::mode(OperatingMode::OnRequest), window)?;
        let status = match self.try_once(&Request::Status, window)? {
            Some(Reply::Status(report)) => *report,
            // Something answered here (perhaps through a noisy line): ask
            // again with the usual retries, but a stray byte of garbage
            // that looked like an ACK must not end the probe.
            _ if stopped.is_some() || (self.acks, self.naks, self.activity) != before => {
                match self.status() {
                    Ok(report) => report,
                    Err(DriverError::Timeout { .. } | DriverError::Nak { .. }) => return Ok(false),
                    Err(e) => return Err(e),
                }
            }
            _ => return Ok(false),
        };
        if let Some(reported) = status.baud().filter(|&r| r != baud) {
            self.set_port_baud(reported)?;
            if !matches!(
                self.try_once(&Request::Status, window)?,
                Some(Reply::Status(_))
            ) {
                self.set_port_baud(baud)?;
            }
        }
        Ok(true)
    }

    fn configure(&mut self) -> Result<(), DriverError> {
        if let Some(baud) = self.options.session_baud.filter(|&b| b != self.baud) {
            self.switch_baud(baud)?;
        }
        let status = self.status()?;
        let mut variant = status
            .variant()
            .ok_or_else(|| self.unsupported("an unknown variant"))?;
        if let Some(want) = self.options.variant.filter(|&v| v != variant) {
            variant = self.set_variant(want)?;
        }
        let config = self.read_config()?;
        let mut wanted = config.clone();
        if let Some(units) = self.options.units {
            wanted.set_units(units);
        }
        if let Some(on) = self.options.real_time_indices {
            wanted.set_real_time_indices(on);
        }
        self.config = if wanted != config {
            self.write_config(wanted)?
        } else {
            config
        };
        self.units = self
            .config
            .units()
            .ok_or_else(|| self.unsupported("undefined units"))?;
        self.measuring_mode = self
            .config
            .measuring_mode()
            .ok_or_else(|| self.unsupported("an unknown measuring mode"))?;
        self.variant = variant;
        self.reassembler = Reassembler::new(variant, self.units);
        Ok(())
    }

    fn set_variant(&mut self, variant: Variant) -> Result<Variant, DriverError> {
        match self.transact(&Request::set_variant(variant))? {
            Reply::Variant { accepted: true, .. } => Ok(variant),
            Reply::Variant {
                accepted: false, ..
            } => Err(self.refused(format!("variant {variant}"))),
            other => Err(self.unexpected(0x3B, &other)),
        }
    }

    /// Installation mode, the write, back to request mode.
    fn write_config(&mut self, config: Config) -> Result<Config, DriverError> {
        self.set_mode(OperatingMode::Installation)?;
        let written = match self.transact(&Request::WriteConfig(config))? {
            Reply::ConfigWritten {
                accepted: true,
                config,
            } => config,
            Reply::ConfigWritten {
                accepted: false, ..
            } => {
                return Err(self.refused("the configuration".to_string()));
            }
            other => return Err(self.unexpected(0x77, &other)),
        };
        self.set_mode(OperatingMode::OnRequest)?;
        Ok(written)
    }

    fn set_mode(&mut self, mode: OperatingMode) -> Result<(), DriverError> {
        match self.transact(&Request::mode(mode))? {
            Reply::Mode { accepted: true } => Ok(()),
            Reply::Mode { accepted: false } => Err(self.refused(format!("operating mode {mode}"))),
            other => Err(self.unexpected(0x20, &other)),
        }
    }

    /// Asks for the new rate, hears the A0 at the old one, then switches
    /// and checks with a status request.
    fn switch_baud(&mut self, baud: Baud) -> Result<(), DriverError> {
        match self.transact(&Request::baud(baud))? {
            Reply::Mode { accepted: true } => {}
            Reply::Mode { accepted: false } => return Err(self.refused(format!("{baud} Bd"))),
            other => return Err(self.unexpected(0x20, &other)),
        }
        std::thread::sleep(Duration::from_secs_f64(self.options.timing.baud_settle_s));
        self.set_port_baud(baud)?;
        let status = self.status()?;
        if status.baud() != Some(baud) {
            return Err(self.refused(format!("{baud} Bd (it reports {:?})", status.baud())));
        }
        Ok(())
    }

    fn set_port_baud(&mut self, baud: Baud) -> Result<(), DriverError> {
        self.port
            .set_baud_rate(baud.bits_per_second())
            .and_then(|()| self.port.clear(ClearBuffer::Input))
            .map_err(|source| DriverError::Port {
                path: self.path.clone(),
                source,
            })?;
        self.baud = baud;
        self.decoder.reset();
        self.drain_decoder(0.0);
        self.inbox.clear();
        Ok(())
    }

    /// Sends `request` until it is answered; the reply, or why not.
    fn transact(&mut self, request: &Request) -> Result<Reply, DriverError> {
        let timing = self.options.timing;
        let patience = match request {
            Request::OperatingMode(_) => timing.mode_timeout_s,
            _ => timing.reply_timeout_s,
        };
        let mut naks = 0;
        for attempt in 0..timing.tries.max(1) {
            if attempt > 0 {
                self.stats.retries += 1;
            }
            match self.exchange(request, patience)? {
                Outcome::Reply(reply) => return Ok(reply),
                Outcome::Nak => {
                    naks += 1;
                    std::thread::sleep(Duration::from_secs_f64(timing.nak_wait_s));
                }
                Outcome::Silent => {}
            }
        }
        if naks == timing.tries.max(1) {
            return Err(DriverError::Nak {
                path: self.path.clone(),
                command: request.code(),
                tries: naks,
            });
        }
        Err(self.timeout(
            format!("reply to command {:#04x}", request.code()),
            patience,
        ))
    }

    /// One send of `request` during a probe: the reply, or `None` when
    /// nothing answered within `window` (longer if the line shows a device).
    fn try_once(&mut self, request: &Request, window: f64) -> Result<Option<Reply>, DriverError> {
        match self.exchange(request, window) {
            Ok(Outcome::Reply(reply)) => Ok(Some(reply)),
            Ok(Outcome::Nak | Outcome::Silent) => Ok(None),
            Err(DriverError::NotAllowed { .. }) => Ok(Some(Reply::NotAllowed)),
            Err(e) => Err(e),
        }
    }

    /// Sends `request` once and waits: for its reply (up to `patience` once
    /// acknowledged), a NAK, or silence past the ACK timeout.
    fn exchange(&mut self, request: &Request, patience: f64) -> Result<Outcome, DriverError> {
        let expected = request.reply_code();
        let bytes = request
            .telegram(self.options.address)
            .to_bytes()
            .map_err(|e| self.bad_reply(request.code(), e.into()))?;
        let (acks, naks, activity) = (self.acks, self.naks, self.activity);
        self.write(&bytes)?;
        let sent = Instant::now();
        let ack_timeout = Duration::from_secs_f64(self.options.timing.ack_timeout_s.min(patience));
        let deadline = sent + Duration::from_secs_f64(patience);
        loop {
            while let Some((_, telegram)) = self.inbox.pop_front() {
                if telegram.code() == expected {
                    return Response::parse(&telegram.payload)
                        .map(|r| Outcome::Reply(r.reply))
                        .map_err(|e| self.bad_reply(request.code(), e));
                }
                if telegram.code() == 0x92 {
                    return Err(DriverError::NotAllowed {
                        path: self.path.clone(),
                        command: request.code(),
                    });
                }
            }
            if self.naks > naks {
                return Ok(Outcome::Nak);
            }
            let now = Instant::now();
            let heard = self.acks > acks || self.activity > activity;
            if now >= deadline || (!heard && now >= sent + ack_timeout) {
                return Ok(Outcome::Silent);
            }
            self.pump(deadline)?;
        }
    }

    fn write(&mut self, bytes: &[u8]) -> Result<(), DriverError> {
        self.port
            .write_all(bytes)
            .map_err(|source| DriverError::Disconnected {
                path: self.path.clone(),
                source,
            })
    }

    /// Reads what has arrived, waiting at most until `deadline`; tells the
    /// decoder when the line has been silent.
    fn pump(&mut self, deadline: Instant) -> Result<(), DriverError> {
        let silence = Duration::from_secs_f64(self.options.timing.silence_s);
        let wait = deadline
            .saturating_duration_since(Instant::now())
            .min(silence)
            .max(Duration::from_millis(1));
        let _ = self.port.set_timeout(wait);
        let mut buf = [0u8; 4096];
        match self.port.read(&mut buf) {
            Ok(0) => Err(self.gone(io::ErrorKind::UnexpectedEof.into())),
            Ok(n) => {
                let t = self.now_s();
                self.decoder.push(&buf[..n]);
                self.drain_decoder(t);
                Ok(())
            }
            Err(e) if is_timeout(&e) => {
                if wait >= silence {
                    self.decoder.line_silent();
                    let t = self.now_s();
                    self.drain_decoder(t);
                }
                Ok(())
            }
            Err(e) => Err(self.gone(e)),
        }
    }

    fn drain_decoder(&mut self, t: f64) {
        while let Some(event) = self.decoder.next_event() {
            match event {
                Event::Telegram(telegram) => {
                    self.activity += 1;
                    if let Some(tap) = &mut self.tap {
                        // A telegram that decoded frames again byte for byte.
                        if let Ok(bytes) = telegram.to_bytes() {
                            tap(t, &bytes);
                        }
                    }
                    self.inbox.push_back((t, telegram));
                }
                Event::Ack => self.acks += 1,
                Event::Nak => self.naks += 1,
                Event::Error(error) => {
                    if self.recent_errors.len() == RECENT_ERRORS {
                        self.recent_errors.pop_front();
                    }
                    self.recent_errors.push_back(error);
                }
            }
        }
    }

    /// The next scan from the stream into `scan`.
    fn read_scan(&mut self, scan: &mut Scan) -> Result<(), DriverError> {
        if self.streaming.is_none() {
            self.start_stream()?;
        }
        let patience = self.options.timing.scan_timeout_s;
        let deadline = Instant::now() + Duration::from_secs_f64(patience);
        loop {
            while let Some((t, telegram)) = self.inbox.pop_front() {
                if telegram.code() == 0xB0 && self.take_values(t, &telegram, scan) {
                    self.stats.scans += 1;
                    return Ok(());
                }
            }
            if Instant::now() >= deadline {
                return Err(self.timeout("scan".to_string(), patience));
            }
            self.pump(deadline)?;
        }
    }

    /// Turns a B0 telegram received at `t` into a scan; false when it gave
    /// none (a partial turn, or values that do not fit).
    fn take_values(&mut self, t: f64, telegram: &Telegram, scan: &mut Scan) -> bool {
        let values = match Response::parse(&telegram.payload) {
            Ok(Response {
                reply: Reply::MeasuredValues(values),
                ..
            }) => values,
            _ => {
                self.stats.rejected += 1;
                return false;
            }
        };
        if values.units != self.units {
            self.stats.rejected += 1;
            return false;
        }
        let on_line = telegram.wire_len() as f64 * self.baud.byte_time_s();
        let latency = self.options.timing.latency_s;
        let variant = self.variant;
        let (words, t_start, scan_index) = match (self.streaming, values.partial) {
            (Some(StreamKind::Partial), Some(_)) => {
                let Ok(turn) = values.turn(variant) else {
                    self.stats.rejected += 1;
                    return false;
                };
                let turn_end = (turn + 1) as f64 * scan::MIRROR_TURN_S;
                let tag = (t - on_line - turn_end - latency, values.scan_index);
                match self.reassembler.push(&values, tag) {
                    Ok(Some((words, (t0, index)))) => (words, t0, index),
                    Ok(None) => return false,
                    Err(_) => {
                        self.stats.rejected += 1;
                        return false;
                    }
                }
            }
            (_, None) => {
                let t0 = t - on_line - variant.scan_duration_s() - latency;
                (values.words, t0, values.scan_index)
            }
            _ => {
                self.stats.rejected += 1;
                return false;
            }
        };
        let index = self
            .numbering
            .next(t_start, scan_index, variant.scan_duration_s());
        let header = ScanHeader {
            index,
            variant,
            units: self.units,
            t_s: t_start,
        };
        if fill_scan(scan, header, self.measuring_mode, &words).is_err() {
            self.stats.rejected += 1;
            return false;
        }
        true
    }

    fn gone(&self, source: io::Error) -> DriverError {
        DriverError::Disconnected {
            path: self.path.clone(),
            source,
        }
    }

    fn timeout(&self, waiting_for: String, after_s: f64) -> DriverError {
        DriverError::Timeout {
            path: self.path.clone(),
            waiting_for,
            after_s,
            baud: self.baud,
        }
    }

    fn refused(&self, what: String) -> DriverError {
        DriverError::Refused {
            path: self.path.clone(),
            what,
        }
    }

    fn unsupported(&self, what: &str) -> DriverError {
        DriverError::Unsupported {
            path: self.path.clone(),
            what: what.to_string(),
        }
    }

    fn bad_reply(&self, command: u8, source: ReplyError) -> DriverError {
        DriverError::BadReply {
            path: self.path.clone(),
            command,
            source,
        }
    }

    fn unexpected(&self, command: u8, reply: &Reply) -> DriverError {
        self.bad_reply(command, ReplyError::UnknownCode(reply.code()))
    }
}

impl Drop for Lms200 {
    /// Leaves the device in request mode, as a courtesy to the next host.
    fn drop(&mut self) {
        let stop = Request::mode(OperatingMode::OnRequest).to_bytes();
        if let (Some(_), Ok(bytes)) = (self.streaming, stop) {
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
        (self.variant, self.units)
    }
}

enum Outcome {
    Reply(Reply),
    Nak,
    Silent,
}

fn is_timeout(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted
    )
}

/// Scan numbers from the device's real-time index or from time.
#[derive(Clone, Copy, Debug, Default)]
struct Numbering {
    last: Option<(u64, f64, Option<u8>)>,
}

impl Numbering {
    fn next(&mut self, t_s: f64, device_index: Option<u8>, period_s: f64) -> u64 {
        let index = match (self.last, device_index) {
            (None, index) => index.map_or(0, u64::from),
            (Some((last, _, Some(prev))), Some(now)) => {
                let step = now.wrapping_sub(prev);
                last + if step == 0 { 256 } else { u64::from(step) }
            }
            (Some((last, t_last, _)), _) => {
                let periods = ((t_s - t_last) / period_s).round();
                last + if periods >= 1.0 { periods as u64 } else { 1 }
            }
        };
        self.last = Some((index, t_s, device_index));
        index
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbering_follows_the_device_counter_across_wraps() {
        let mut n = Numbering::default();
        assert_eq!(n.next(0.0, Some(250), 0.0266), 250);
        assert_eq!(n.next(0.2, Some(2), 0.0266), 258);
        assert_eq!(n.next(0.4, Some(10), 0.0266), 266);
    }

    #[test]
    fn numbering_from_time_counts_dropped_scans() {
        let mut n = Numbering::default();
        let d = 0.02664;
        assert_eq!(n.next(1.0, None, d), 0);
        assert_eq!(n.next(1.0 + 8.0 * d + 0.004, None, d), 8);
        assert_eq!(n.next(1.0 + 8.0 * d + 0.004 + 0.001, None, d), 9);
    }
}
