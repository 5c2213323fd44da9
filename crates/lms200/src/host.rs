//! The host side of the protocol, sans-IO: a state machine that finds an
//! LMS 200, configures it only where it differs, answers queries and turns
//! its stream into scans. It owns no port and no clock: the caller feeds it
//! the bytes it reads and the time, and carries out what it asks, as
//! quinn-proto does for QUIC.
//!
//! # Driving it
//!
//! Times are [`Duration`]s since an epoch the caller chooses (the moment a
//! port was opened, or 0 of a simulated clock); scan times are the same
//! clock in seconds. The caller loops:
//!
//! 1. carry out every [`Host::poll_transmit`]: write the bytes, or set the
//!    port's line rate (and drop what the port holds from the old rate), in
//!    the order given;
//! 2. take [`Host::poll_event`] (the outcome of a command, a failure, a
//!    telegram received) and [`Host::poll_scan`];
//! 3. read from the port for at most until [`Host::poll_timeout`], pass what
//!    came to [`Host::handle_input`], then call [`Host::handle_timeout`].
//!
//! [`Host::new`] starts finding and setting up the device ([`HostEvent::Ready`]
//! when done); [`Host::command`] queues a query or a stream start or stop
//! (each answered by one [`HostEvent::Answer`] or [`HostEvent::Failed`]).
//!
//! # What it does
//!
//! - **Probing**: at each rate of [`BaudChoice`] it stops any stream
//!   (`20 25`) and asks for the status, each sent once with
//!   [`HostTiming::probe_window_s`] to answer. Anything heard there but no
//!   status (a noisy line) earns a status request with the usual retries; a
//!   device that reports another rate than the one it answered at is
//!   believed and checked at that rate.
//! - **Set-up**: the rate switch to [`HostOptions::session_baud`] (the A0
//!   heard at the old rate, [`HostTiming::baud_settle_s`] of quiet, then a
//!   status request at the new rate that must report it), the variant only
//!   when it differs, the configuration (units, real-time indices) only when
//!   it differs (installation mode, the write, request mode: one EEPROM
//!   cycle).
//! - **Requests**: each sent until answered, at most [`HostTiming::tries`]
//!   times: again after [`HostTiming::nak_wait_s`] when NAKed, again when
//!   neither an ACK nor any telegram came within
//!   [`HostTiming::ack_timeout_s`], given up [`HostTiming::reply_timeout_s`]
//!   after a send (mode changes: [`HostTiming::mode_timeout_s`]). A 0x92
//!   reply is [`HostError::NotAllowed`].
//! - **The line**: after [`HostTiming::silence_s`] without a byte an
//!   incomplete telegram is given up ([`Decoder::line_silent`]); the last
//!   stream errors are kept with their offsets ([`Host::recent_errors`]).
//! - **Scans**: see below; no scan for [`HostTiming::scan_timeout_s`] while
//!   streaming is a [`HostError::Timeout`] (and the wait starts again).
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
//! where `t_received` is when the telegram's last byte arrived: the time of
//! the [`Host::handle_input`] that brought it, less the time on the line of
//! the bytes that came after it in the same read (counted in pieces of 64
//! bytes), so that telegrams read together get times of their own;
//! `bytes × 10 / baud` is the telegram's time on the
//! line, the scan duration `turns × 13.32 ms`, and `latency` a configurable
//! constant for the adapter and the operating system
//! ([`HostTiming::latency_s`], 0 by default). A partial scan (mode 0x2A) is
//! sent at the end of its own turn, so a reassembled scan's start comes from
//! its first turn's telegram minus one turn. Each beam's time is the start
//! plus [`scan::Variant::beam_time_offset_s`].
//!
//! A late read (a loaded host) makes `t_received`, and so every time, late
//! by as much (the host cannot see the pauses between telegrams that a late
//! read held back); the estimate never runs early.
//!
//! # Scan numbers
//!
//! With real-time indices (configuration availability bit 1) a scan's
//! number follows the device's scan counter, so dropped scans leave gaps.
//! Without, the number advances by the scan periods between estimated
//! starts (at least 1).
//!
//! ```
//! use std::time::Duration;
//! use lms200::{Host, HostOptions, Request, Transmit};
//!
//! // The host starts probing at 9600 Bd: stop any stream, then the status.
//! let mut host = Host::new(HostOptions::default(), Duration::ZERO);
//! assert_eq!(host.poll_transmit(), Some(Transmit::SetBaud(lms200::Baud::B9600)));
//! let stop = Request::mode(lms200::OperatingMode::OnRequest).to_bytes().unwrap();
//! assert_eq!(host.poll_transmit(), Some(Transmit::Write(stop)));
//! // Nothing answers: after the probe window it asks for the status.
//! let deadline = host.poll_timeout().unwrap();
//! assert!((deadline.as_secs_f64() - 0.4).abs() < 1e-9);
//! host.handle_timeout(deadline);
//! assert_eq!(host.poll_transmit(), Some(Transmit::Write(Request::Status.to_bytes().unwrap())));
//! ```

use std::collections::VecDeque;
use std::time::Duration;

use scan::{Scan, Units, Variant};

use crate::decoder::{Decoder, DecoderStats, Event, StreamError};
use crate::frame::{DEFAULT_ADDRESS, REPLY_ADDRESS_BIT, Telegram};
use crate::reply::{Config, ErrorEntry, Reply, ReplyError, Response, StatusReport};
use crate::request::{Baud, OperatingMode, Request};
use crate::values::{MeasuringMode, Reassembler, ScanHeader, fill_scan};

/// How the host finds the line rate.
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
            nak_wait_s: crate::NAK_WAIT_S,
            tries: 3,
            baud_settle_s: crate::BAUD_SWITCH_WAIT_S,
            probe_window_s: 0.4,
            scan_timeout_s: 2.0,
            silence_s: 0.02,
            latency_s: 0.0,
        }
    }
}

/// What the host sets up when it finds a device.
#[derive(Clone, Debug, PartialEq)]
pub struct HostOptions {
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

impl Default for HostOptions {
    fn default() -> HostOptions {
        HostOptions {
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

/// Why the host could not do what was asked.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum HostError {
    /// Nothing answered at any rate tried.
    #[error("no LMS 200 answered at {tried} Bd")]
    NoDevice {
        /// The rates tried, e.g. `9600, 19200`.
        tried: String,
    },
    /// A reply or a scan did not come in time.
    #[error("no {waiting_for} within {after_s:.2} s at {baud} Bd")]
    Timeout {
        /// What was awaited.
        waiting_for: String,
        /// How long.
        after_s: f64,
        /// The rate.
        baud: Baud,
    },
    /// Every try of a request was NAKed.
    #[error("command {command:#04x} NAKed {tries} times")]
    Nak {
        /// The command.
        command: u8,
        /// How often.
        tries: u32,
    },
    /// The device answered 0x92.
    #[error("command {command:#04x} is not allowed in the device's state (0x92)")]
    NotAllowed {
        /// The command.
        command: u8,
    },
    /// The device refused a setting.
    #[error("the device refused {what}")]
    Refused {
        /// What.
        what: String,
    },
    /// A reply that does not decode.
    #[error("bad reply to {command:#04x}: {source}")]
    BadReply {
        /// The command.
        command: u8,
        /// Why.
        #[source]
        source: ReplyError,
    },
    /// The device is set up in a way the host cannot decode.
    #[error("the device reports {what}")]
    Unsupported {
        /// What.
        what: String,
    },
}

/// What the host has counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HostStats {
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
    /// Scans dropped because [`MAX_QUEUED_SCANS`] were waiting to be taken.
    pub scans_unread: u64,
}

/// The most scans the host keeps for [`Host::poll_scan`]; older ones are
/// dropped (and counted in [`HostStats::scans_unread`]).
pub const MAX_QUEUED_SCANS: usize = 64;

/// How many located stream errors the host keeps.
const RECENT_ERRORS: usize = 32;

/// Received bytes are fed to the decoder this many at a time, each piece
/// stamped with its own arrival: at 500 kBd, 64 bytes take 1.3 ms, a tenth
/// of a scan period, and the shortest scan telegram is longer.
const ARRIVAL_PIECE: usize = 64;

/// What the host asks of the line, in order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Transmit {
    /// Write these bytes.
    Write(Vec<u8>),
    /// Set the port to this rate, and drop what it received at the old one.
    SetBaud(Baud),
}

/// What the host can be asked once [`HostEvent::Ready`].
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Command {
    /// The status report (0x31).
    Status,
    /// The type string (0x3A).
    Type,
    /// The error list (0x32).
    Errors,
    /// The configuration block (0x74).
    ReadConfig,
    /// Start the stream [`HostOptions::stream`] asks for.
    StartStream,
    /// Stop streaming (mode 0x25).
    StopStream,
}

/// The outcome of a [`Command`].
#[derive(Clone, Debug, PartialEq)]
pub enum Answer {
    /// The status report.
    Status(Box<StatusReport>),
    /// The type string.
    Type(String),
    /// The error list.
    Errors(Vec<ErrorEntry>),
    /// The configuration block.
    Config(Config),
    /// The stream runs: scans follow through [`Host::poll_scan`].
    StreamStarted,
    /// The stream has stopped.
    StreamStopped,
}

/// What happened.
#[derive(Clone, Debug, PartialEq)]
pub enum HostEvent {
    /// The device was found and set up as the options say.
    Ready,
    /// A command's outcome.
    Answer(Answer),
    /// Finding the device, a command or the stream failed.
    Failed(HostError),
    /// A telegram taken off the line, as it came (STX to CRC, the CRC
    /// good), with the time of the input that completed it. Only with
    /// [`Host::report_telegrams`].
    Telegram {
        /// When it was received.
        at: Duration,
        /// Its bytes.
        bytes: Vec<u8>,
    },
}

/// The host state machine.
#[derive(Debug)]
pub struct Host {
    options: HostOptions,
    decoder: Decoder,
    baud: Baud,
    variant: Variant,
    units: Units,
    measuring_mode: MeasuringMode,
    config: Config,
    streaming: Option<StreamKind>,
    reassembler: Reassembler<(f64, Option<u8>)>,
    numbering: Numbering,
    stats: HostStats,
    recent_errors: VecDeque<StreamError>,
    heard: Heard,
    now: Duration,
    /// When the last byte fed to the decoder arrived (at most `now`).
    arrived: Duration,
    /// Telegrams of the last input not yet dispatched.
    inbox: VecDeque<Telegram>,
    /// When bytes last came, while the decoder holds some undecided.
    last_input: Option<Duration>,
    step: Option<Step>,
    wait: Wait,
    queued: VecDeque<Command>,
    scan_deadline: Option<Duration>,
    transmits: VecDeque<Transmit>,
    events: VecDeque<HostEvent>,
    scans: VecDeque<Scan>,
    spare: Vec<Scan>,
    report_telegrams: bool,
}

/// What has been heard from the line, counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Heard {
    acks: u64,
    naks: u64,
    telegrams: u64,
}

/// One step of finding, setting up or commanding the device.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    /// Probe rate `rate`: stop any stream.
    ProbeStop { rate: usize, before: Heard },
    /// Probe rate `rate`: the status.
    ProbeStatus {
        rate: usize,
        stopped: bool,
        before: Heard,
    },
    /// Something answered at `rate`: the status, with retries.
    ProbeConfirm { rate: usize },
    /// The device reported another rate than `rate`: the status there.
    ProbeReported { rate: usize },
    /// Ask for the session rate.
    AskBaud(Baud),
    /// Quiet before speaking at the new rate.
    Settle(Baud),
    /// The status at the new rate must report it.
    CheckBaud(Baud),
    /// The status, for the variant.
    SetupStatus,
    /// Set the variant.
    SetupVariant(Variant),
    /// Read the configuration.
    SetupConfig,
    /// Installation mode, to write `Config`.
    EnterInstallation(Config),
    /// Write the configuration.
    WriteConfig(Config),
    /// Back to request mode with the configuration written.
    LeaveInstallation(Config),
    /// A command.
    Command(Command),
}

/// What the current step waits for.
#[derive(Clone, Debug, Default)]
enum Wait {
    #[default]
    Nothing,
    Exchange(Exchange),
    Until(Duration),
}

/// A request in flight.
#[derive(Clone, Debug)]
struct Exchange {
    request: Request,
    bytes: Vec<u8>,
    /// Probes are sent once, with this window; other requests are retried.
    probe_window: Option<Duration>,
    sends: u32,
    naks: u32,
    sent_at: Duration,
    at_send: Heard,
    nak_wait_until: Option<Duration>,
}

/// What became of a request: its reply, or nothing (a probe that was NAKed
/// or heard nothing).
type Outcome = Result<Option<Reply>, HostError>;

/// What follows a step.
enum Flow {
    Next(Step),
    Done(HostEvent),
}

fn secs(s: f64) -> Duration {
    Duration::try_from_secs_f64(s.max(0.0)).unwrap_or(Duration::MAX)
}

impl Host {
    /// A host that starts finding the device at `now`.
    pub fn new(options: HostOptions, now: Duration) -> Host {
        let mut host = Host {
            decoder: Decoder::new(options.address | REPLY_ADDRESS_BIT),
            baud: Baud::B9600,
            variant: Variant::FOV180_RES05,
            units: Units::Mm,
            measuring_mode: MeasuringMode::DEFAULT,
            config: Config::default(),
            streaming: None,
            reassembler: Reassembler::new(Variant::FOV180_RES05, Units::Mm),
            numbering: Numbering::default(),
            stats: HostStats::default(),
            recent_errors: VecDeque::new(),
            heard: Heard::default(),
            now,
            arrived: now,
            inbox: VecDeque::new(),
            last_input: None,
            step: None,
            wait: Wait::Nothing,
            queued: VecDeque::new(),
            scan_deadline: None,
            transmits: VecDeque::new(),
            events: VecDeque::new(),
            scans: VecDeque::new(),
            spare: Vec::new(),
            report_telegrams: false,
            options,
        };
        host.set_line_rate(host.probe_rates()[0]);
        let first = Step::ProbeStop {
            rate: 0,
            before: host.heard,
        };
        host.begin(first);
        host
    }

    /// Also report every telegram received as a [`HostEvent::Telegram`].
    pub fn report_telegrams(&mut self, on: bool) {
        self.report_telegrams = on;
    }

    /// The options it was made with.
    pub fn options(&self) -> &HostOptions {
        &self.options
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

    /// The configuration block as last read or written during set-up.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The stream running, if one is.
    pub fn streaming(&self) -> Option<StreamKind> {
        self.streaming
    }

    /// True while a step of finding, setting up or commanding is under way
    /// or a command waits.
    pub fn is_busy(&self) -> bool {
        self.step.is_some() || !self.queued.is_empty()
    }

    /// What the host has counted.
    pub fn stats(&self) -> HostStats {
        HostStats {
            decoder: *self.decoder.stats(),
            partial_sets_discarded: self.reassembler.discarded(),
            ..self.stats
        }
    }

    /// The last stream errors, with their byte offsets.
    pub fn recent_errors(&self) -> impl Iterator<Item = &StreamError> {
        self.recent_errors.iter()
    }

    /// Queues `command`; it starts once what runs before it is done.
    pub fn command(&mut self, now: Duration, command: Command) {
        self.tick(now);
        self.queued.push_back(command);
        if self.step.is_none() {
            self.start_queued();
        }
    }

    /// The next thing to do on the line.
    pub fn poll_transmit(&mut self) -> Option<Transmit> {
        self.transmits.pop_front()
    }

    /// The next event.
    pub fn poll_event(&mut self) -> Option<HostEvent> {
        self.events.pop_front()
    }

    /// Moves the next scan received into `scan` (its old buffers are kept
    /// for a later scan); false when none waits.
    pub fn poll_scan(&mut self, scan: &mut Scan) -> bool {
        let Some(mut next) = self.scans.pop_front() else {
            return false;
        };
        std::mem::swap(scan, &mut next);
        self.spare.push(next);
        self.stats.scans += 1;
        true
    }

    /// For a caller waiting for the device to be ready or a command to be
    /// answered: takes events until one of [`HostEvent::Ready`] and
    /// [`HostEvent::Answer`] (`Ok`) or a failure (`Err`), handing telegrams
    /// to `tap` on the way; `None` while there is none yet.
    pub fn poll_outcome(
        &mut self,
        mut tap: impl FnMut(Duration, &[u8]),
    ) -> Option<Result<HostEvent, HostError>> {
        while let Some(event) = self.events.pop_front() {
            match event {
                HostEvent::Telegram { at, bytes } => tap(at, &bytes),
                HostEvent::Failed(error) => return Some(Err(error)),
                done => return Some(Ok(done)),
            }
        }
        None
    }

    /// For a caller waiting for the next scan: starts the stream if none
    /// runs or is being started, then `Some(Ok)` once the next scan is in
    /// `scan`, `Some(Err)` when the stream or its start failed, `None`
    /// while there is no scan yet. Telegrams go to `tap` on the way; other
    /// answers are dropped.
    pub fn poll_next_scan(
        &mut self,
        now: Duration,
        scan: &mut Scan,
        mut tap: impl FnMut(Duration, &[u8]),
    ) -> Option<Result<(), HostError>> {
        let starting = self.step == Some(Step::Command(Command::StartStream))
            || self.queued.contains(&Command::StartStream);
        if self.streaming.is_none() && !starting {
            self.command(now, Command::StartStream);
        }
        while let Some(outcome) = self.poll_outcome(&mut tap) {
            if let Err(error) = outcome {
                return Some(Err(error));
            }
        }
        self.poll_scan(scan).then_some(Ok(()))
    }

    /// When [`Host::handle_timeout`] should next be called, if ever.
    pub fn poll_timeout(&self) -> Option<Duration> {
        let silence = self
            .last_input
            .map(|t| t + secs(self.options.timing.silence_s));
        [silence, self.step_deadline(), self.scan_deadline]
            .into_iter()
            .flatten()
            .min()
    }

    /// Bytes read from the line at `now`.
    pub fn handle_input(&mut self, now: Duration, bytes: &[u8]) {
        self.tick(now);
        if bytes.is_empty() {
            return;
        }
        // Bytes come off the line one after another: of a read that brings
        // several telegrams at once, the earlier ones were complete earlier.
        // Each piece is stamped with the time its last byte arrived (`now`
        // less the transmission time of the bytes behind it), so that scans
        // read together still get their own times.
        let byte_s = self.baud.byte_time_s();
        let mut behind = bytes.len();
        for piece in bytes.chunks(ARRIVAL_PIECE) {
            behind -= piece.len();
            self.arrived = self.now.saturating_sub(secs(behind as f64 * byte_s));
            self.decoder.push(piece);
            self.last_input = Some(self.now);
            self.drain_decoder();
        }
    }

    /// Time has moved on to `now`: acts on every deadline passed.
    pub fn handle_timeout(&mut self, now: Duration) {
        self.tick(now);
        let silence = secs(self.options.timing.silence_s);
        if self.last_input.is_some_and(|t| self.now >= t + silence) {
            self.decoder.line_silent();
            self.last_input = None;
            self.drain_decoder();
        }
        if self.step_deadline().is_some_and(|t| self.now >= t) {
            match &self.wait {
                Wait::Until(_) => self.settled(),
                Wait::Exchange(e) if e.nak_wait_until.is_some() => self.send_again(),
                Wait::Exchange(_) => self.no_answer(),
                Wait::Nothing => {}
            }
        }
        if self.scan_deadline.is_some_and(|t| self.now >= t) {
            let after_s = self.options.timing.scan_timeout_s;
            self.events.push_back(HostEvent::Failed(HostError::Timeout {
                waiting_for: "scan".to_string(),
                after_s,
                baud: self.baud,
            }));
            self.scan_deadline = Some(self.now + secs(after_s));
        }
    }

    /// What to write before closing the port: a stop of the stream if one
    /// runs, as a courtesy to the next host.
    pub fn farewell(&self) -> Option<Vec<u8>> {
        self.streaming?;
        Request::mode(OperatingMode::OnRequest).to_bytes().ok()
    }

    fn tick(&mut self, now: Duration) {
        self.now = self.now.max(now);
    }

    fn probe_rates(&self) -> &[Baud] {
        match &self.options.baud {
            BaudChoice::Auto => &Baud::PROBE_ORDER,
            BaudChoice::Fixed(baud) => std::slice::from_ref(baud),
        }
    }

    fn set_line_rate(&mut self, baud: Baud) {
        self.transmits.push_back(Transmit::SetBaud(baud));
        self.baud = baud;
        self.decoder.reset();
        self.collect_events();
        // Whatever came at the old rate is no answer at the new one.
        self.inbox.clear();
        self.last_input = None;
    }

    /// Takes what the decoder found, then acts on the telegrams and a NAK.
    fn drain_decoder(&mut self) {
        let naks = self.heard.naks;
        self.collect_events();
        if self.decoder.pending_len() == 0 {
            self.last_input = None;
        }
        while let Some(telegram) = self.inbox.pop_front() {
            self.dispatch(&telegram);
        }
        if self.heard.naks > naks {
            self.nakked();
        }
    }

    /// Counts ACKs and NAKs, keeps errors, and puts telegrams in the inbox.
    fn collect_events(&mut self) {
        while let Some(event) = self.decoder.next_event() {
            match event {
                Event::Telegram(telegram) => {
                    self.heard.telegrams += 1;
                    if self.report_telegrams {
                        // A telegram that decoded frames again byte for byte.
                        if let Ok(bytes) = telegram.to_bytes() {
                            let at = self.now;
                            self.events.push_back(HostEvent::Telegram { at, bytes });
                        }
                    }
                    self.inbox.push_back(telegram);
                }
                Event::Ack => self.heard.acks += 1,
                Event::Nak => self.heard.naks += 1,
                Event::Error(error) => {
                    if self.recent_errors.len() == RECENT_ERRORS {
                        self.recent_errors.pop_front();
                    }
                    self.recent_errors.push_back(error);
                }
            }
        }
    }

    /// A telegram: the reply awaited, or a scan of the stream.
    fn dispatch(&mut self, telegram: &Telegram) {
        if let Wait::Exchange(exchange) = &self.wait {
            let command = exchange.request.code();
            if telegram.code() == exchange.request.reply_code() {
                let outcome = Response::parse(&telegram.payload)
                    .map(|r| Some(r.reply))
                    .map_err(|source| HostError::BadReply { command, source });
                self.finish_exchange(outcome);
            } else if telegram.code() == 0x92 {
                let outcome = match exchange.probe_window {
                    Some(_) => Ok(Some(Reply::NotAllowed)),
                    None => Err(HostError::NotAllowed { command }),
                };
                self.finish_exchange(outcome);
            }
        } else if self.step.is_none() && self.streaming.is_some() && telegram.code() == 0xB0 {
            self.take_values(telegram);
        }
    }

    fn exchange_deadline(&self, exchange: &Exchange) -> Duration {
        if let Some(t) = exchange.nak_wait_until {
            return t;
        }
        let patience = self.patience(exchange);
        let heard = self.heard.acks > exchange.at_send.acks
            || self.heard.telegrams > exchange.at_send.telegrams;
        let wait = if heard {
            patience
        } else {
            patience.min(secs(self.options.timing.ack_timeout_s))
        };
        exchange.sent_at + wait
    }

    /// When the current step's wait ends: the settling, the NAK wait, the
    /// ACK timeout or the patience for the reply.
    fn step_deadline(&self) -> Option<Duration> {
        match &self.wait {
            Wait::Nothing => None,
            Wait::Until(t) => Some(*t),
            Wait::Exchange(exchange) => Some(self.exchange_deadline(exchange)),
        }
    }

    fn patience(&self, exchange: &Exchange) -> Duration {
        let timing = &self.options.timing;
        match (exchange.probe_window, &exchange.request) {
            (Some(window), _) => window,
            (None, Request::OperatingMode(_)) => secs(timing.mode_timeout_s),
            (None, _) => secs(timing.reply_timeout_s),
        }
    }

    fn tries(&self) -> u32 {
        self.options.timing.tries.max(1)
    }

    /// A NAK came for the request in flight.
    fn nakked(&mut self) {
        let tries = self.tries();
        let nak_wait = secs(self.options.timing.nak_wait_s);
        let now = self.now;
        let Wait::Exchange(exchange) = &mut self.wait else {
            return;
        };
        if exchange.nak_wait_until.is_some() || self.heard.naks <= exchange.at_send.naks {
            return;
        }
        if exchange.probe_window.is_some() {
            return self.finish_exchange(Ok(None));
        }
        exchange.naks += 1;
        if exchange.sends < tries {
            exchange.nak_wait_until = Some(now + nak_wait);
        } else {
            self.give_up();
        }
    }

    /// Neither an ACK nor a telegram in time, or no reply in time.
    fn no_answer(&mut self) {
        let Wait::Exchange(exchange) = &self.wait else {
            return;
        };
        if exchange.probe_window.is_some() {
            self.finish_exchange(Ok(None));
        } else if exchange.sends < self.tries() {
            self.send_again();
        } else {
            self.give_up();
        }
    }

    fn give_up(&mut self) {
        let tries = self.tries();
        let Wait::Exchange(exchange) = &self.wait else {
            return;
        };
        let command = exchange.request.code();
        let error = if exchange.naks == tries {
            HostError::Nak {
                command,
                tries: exchange.naks,
            }
        } else {
            HostError::Timeout {
                waiting_for: format!("reply to command {command:#04x}"),
                after_s: self.patience(exchange).as_secs_f64(),
                baud: self.baud,
            }
        };
        self.finish_exchange(Err(error));
    }

    fn send_again(&mut self) {
        let (now, heard) = (self.now, self.heard);
        let Wait::Exchange(exchange) = &mut self.wait else {
            return;
        };
        exchange.sends += 1;
        exchange.sent_at = now;
        exchange.at_send = heard;
        exchange.nak_wait_until = None;
        self.transmits
            .push_back(Transmit::Write(exchange.bytes.clone()));
        self.stats.retries += 1;
    }

    /// The settling wait after a rate change is over.
    fn settled(&mut self) {
        self.wait = Wait::Nothing;
        if let Some(Step::Settle(baud)) = self.step.take() {
            self.set_line_rate(baud);
            self.begin(Step::CheckBaud(baud));
        }
    }

    fn start_queued(&mut self) {
        if let Some(command) = self.queued.pop_front() {
            if command == Command::StopStream {
                self.streaming = None;
                self.scan_deadline = None;
                self.drop_scans();
            }
            self.begin(Step::Command(command));
        }
    }

    fn begin(&mut self, step: Step) {
        self.scan_deadline = None;
        let (request, probe_window) = match self.request_of(&step) {
            Some(request) => request,
            None => {
                self.wait = Wait::Until(self.now + secs(self.options.timing.baud_settle_s));
                self.step = Some(step);
                return;
            }
        };
        let command = request.code();
        let bytes = match request.telegram(self.options.address).to_bytes() {
            Ok(bytes) => bytes,
            Err(e) => {
                let source = ReplyError::from(e);
                return self.fail(HostError::BadReply { command, source });
            }
        };
        self.transmits.push_back(Transmit::Write(bytes.clone()));
        self.step = Some(step);
        self.wait = Wait::Exchange(Exchange {
            request,
            bytes,
            probe_window,
            sends: 1,
            naks: 0,
            sent_at: self.now,
            at_send: self.heard,
            nak_wait_until: None,
        });
    }

    /// The request a step sends, and its probe window if it is a probe;
    /// `None` for the settling wait.
    fn request_of(&self, step: &Step) -> Option<(Request, Option<Duration>)> {
        let window = Some(secs(self.options.timing.probe_window_s));
        let retried = |request| Some((request, None));
        match step {
            Step::ProbeStop { .. } => Some((Request::mode(OperatingMode::OnRequest), window)),
            Step::ProbeStatus { .. } | Step::ProbeReported { .. } => {
                Some((Request::Status, window))
            }
            Step::Settle(_) => None,
            Step::ProbeConfirm { .. } | Step::CheckBaud(_) | Step::SetupStatus => {
                retried(Request::Status)
            }
            Step::AskBaud(baud) => retried(Request::baud(*baud)),
            Step::SetupVariant(variant) => retried(Request::set_variant(*variant)),
            Step::SetupConfig => retried(Request::ReadConfig),
            Step::EnterInstallation(_) => retried(Request::mode(OperatingMode::Installation)),
            Step::WriteConfig(config) => retried(Request::WriteConfig(config.clone())),
            Step::LeaveInstallation(_) => retried(Request::mode(OperatingMode::OnRequest)),
            Step::Command(command) => retried(self.command_request(*command)),
        }
    }

    fn command_request(&self, command: Command) -> Request {
        match command {
            Command::Status => Request::Status,
            Command::Type => Request::Type,
            Command::Errors => Request::Errors,
            Command::ReadConfig => Request::ReadConfig,
            Command::StartStream => Request::mode(stream_mode(self.options.stream)),
            Command::StopStream => Request::mode(OperatingMode::OnRequest),
        }
    }

    fn finish_exchange(&mut self, outcome: Outcome) {
        self.wait = Wait::Nothing;
        let Some(step) = self.step.take() else {
            return;
        };
        match self.after(step, outcome) {
            Ok(Flow::Next(step)) => self.begin(step),
            Ok(Flow::Done(event)) => {
                self.events.push_back(event);
                self.idle();
            }
            Err(error) => self.fail(error),
        }
    }

    fn fail(&mut self, error: HostError) {
        self.step = None;
        self.wait = Wait::Nothing;
        self.events.push_back(HostEvent::Failed(error));
        self.idle();
    }

    /// A step has ended: the next command, or back to the stream.
    fn idle(&mut self) {
        if !self.queued.is_empty() {
            return self.start_queued();
        }
        if self.streaming.is_some() {
            self.scan_deadline = Some(self.now + secs(self.options.timing.scan_timeout_s));
        }
    }

    /// What follows `step` given its request's outcome.
    fn after(&mut self, step: Step, outcome: Outcome) -> Result<Flow, HostError> {
        match step {
            Step::ProbeStop { rate, before } => Ok(Flow::Next(Step::ProbeStatus {
                rate,
                stopped: outcome?.is_some(),
                before,
            })),
            Step::ProbeStatus {
                rate,
                stopped,
                before,
            } => match outcome? {
                Some(Reply::Status(report)) => Ok(self.found(rate, &report)),
                // Something answered here (perhaps through a noisy line):
                // ask again with the usual retries, but a stray byte of
                // garbage that looked like an ACK must not end the probe.
                _ if stopped || self.heard != before => Ok(Flow::Next(Step::ProbeConfirm { rate })),
                _ => self.next_rate(rate),
            },
            Step::ProbeConfirm { rate } => match outcome {
                Ok(Some(Reply::Status(report))) => Ok(self.found(rate, &report)),
                Err(HostError::Timeout { .. } | HostError::Nak { .. }) | Ok(None) => {
                    self.next_rate(rate)
                }
                Ok(Some(other)) => Err(unexpected(0x31, &other)),
                Err(e) => Err(e),
            },
            Step::ProbeReported { rate } => {
                if !matches!(outcome?, Some(Reply::Status(_))) {
                    self.set_line_rate(self.probe_rates()[rate]);
                }
                Ok(Flow::Next(self.setup_start()))
            }
            Step::AskBaud(baud) => match reply(outcome, 0x20)? {
                Reply::Mode { accepted: true } => Ok(Flow::Next(Step::Settle(baud))),
                Reply::Mode { accepted: false } => Err(refused(format!("{baud} Bd"))),
                other => Err(unexpected(0x20, &other)),
            },
            Step::Settle(_) => Ok(Flow::Next(Step::SetupStatus)),
            Step::CheckBaud(baud) => {
                let status = status_of(reply(outcome, 0x31)?)?;
                if status.baud() != Some(baud) {
                    let reported = status.baud();
                    return Err(refused(format!("{baud} Bd (it reports {reported:?})")));
                }
                Ok(Flow::Next(Step::SetupStatus))
            }
            Step::SetupStatus => {
                let status = status_of(reply(outcome, 0x31)?)?;
                self.variant = status
                    .variant()
                    .ok_or_else(|| unsupported("an unknown variant"))?;
                Ok(Flow::Next(
                    match self.options.variant.filter(|&v| v != self.variant) {
                        Some(want) => Step::SetupVariant(want),
                        None => Step::SetupConfig,
                    },
                ))
            }
            Step::SetupVariant(variant) => match reply(outcome, 0x3B)? {
                Reply::Variant { accepted: true, .. } => {
                    self.variant = variant;
                    Ok(Flow::Next(Step::SetupConfig))
                }
                Reply::Variant {
                    accepted: false, ..
                } => Err(refused(format!("variant {variant}"))),
                other => Err(unexpected(0x3B, &other)),
            },
            Step::SetupConfig => match reply(outcome, 0x74)? {
                Reply::Config(config) => {
                    let wanted = self.wanted_config(&config);
                    if wanted != config {
                        Ok(Flow::Next(Step::EnterInstallation(wanted)))
                    } else {
                        self.set_up(config)
                    }
                }
                other => Err(unexpected(0x74, &other)),
            },
            Step::EnterInstallation(config) => {
                mode_accepted(OperatingMode::Installation, reply(outcome, 0x20)?)?;
                Ok(Flow::Next(Step::WriteConfig(config)))
            }
            Step::WriteConfig(_) => match reply(outcome, 0x77)? {
                Reply::ConfigWritten {
                    accepted: true,
                    config,
                } => Ok(Flow::Next(Step::LeaveInstallation(config))),
                Reply::ConfigWritten {
                    accepted: false, ..
                } => Err(refused("the configuration".to_string())),
                other => Err(unexpected(0x77, &other)),
            },
            Step::LeaveInstallation(config) => {
                mode_accepted(OperatingMode::OnRequest, reply(outcome, 0x20)?)?;
                self.set_up(config)
            }
            Step::Command(command) => self.answered(command, outcome),
        }
    }

    fn answered(&mut self, command: Command, outcome: Outcome) -> Result<Flow, HostError> {
        let code = self.command_request(command).code();
        let reply = reply(outcome, code)?;
        let answer = match (command, reply) {
            (Command::Status, Reply::Status(report)) => Answer::Status(report),
            (Command::Type, Reply::Type(text)) => Answer::Type(text),
            (Command::Errors, Reply::Errors(list)) => Answer::Errors(list),
            (Command::ReadConfig, Reply::Config(config)) => Answer::Config(config),
            (Command::StartStream, reply) => {
                let kind = self.options.stream;
                mode_accepted(stream_mode(kind), reply)?;
                self.streaming = Some(kind);
                self.reassembler = Reassembler::new(self.variant, self.units);
                self.numbering = Numbering::default();
                self.drop_scans();
                Answer::StreamStarted
            }
            (Command::StopStream, reply) => {
                mode_accepted(OperatingMode::OnRequest, reply)?;
                Answer::StreamStopped
            }
            (_, other) => return Err(unexpected(code, &other)),
        };
        Ok(Flow::Done(HostEvent::Answer(answer)))
    }

    /// The device answered at probe rate `rate` with `status`.
    fn found(&mut self, rate: usize, status: &StatusReport) -> Flow {
        match status.baud().filter(|&r| r != self.probe_rates()[rate]) {
            Some(reported) => {
                self.set_line_rate(reported);
                Flow::Next(Step::ProbeReported { rate })
            }
            None => Flow::Next(self.setup_start()),
        }
    }

    fn next_rate(&mut self, rate: usize) -> Result<Flow, HostError> {
        let rates = self.probe_rates();
        match rates.get(rate + 1) {
            Some(&next) => {
                self.set_line_rate(next);
                Ok(Flow::Next(Step::ProbeStop {
                    rate: rate + 1,
                    before: self.heard,
                }))
            }
            None => {
                let tried: Vec<String> = rates.iter().map(Baud::to_string).collect();
                Err(HostError::NoDevice {
                    tried: tried.join(", "),
                })
            }
        }
    }

    fn setup_start(&self) -> Step {
        match self.options.session_baud.filter(|&b| b != self.baud) {
            Some(baud) => Step::AskBaud(baud),
            None => Step::SetupStatus,
        }
    }

    fn wanted_config(&self, config: &Config) -> Config {
        let mut wanted = config.clone();
        if let Some(units) = self.options.units {
            wanted.set_units(units);
        }
        if let Some(on) = self.options.real_time_indices {
            wanted.set_real_time_indices(on);
        }
        wanted
    }

    /// The configuration in force is `config`: the set-up is done.
    fn set_up(&mut self, config: Config) -> Result<Flow, HostError> {
        self.units = config
            .units()
            .ok_or_else(|| unsupported("undefined units"))?;
        self.measuring_mode = config
            .measuring_mode()
            .ok_or_else(|| unsupported("an unknown measuring mode"))?;
        self.config = config;
        self.reassembler = Reassembler::new(self.variant, self.units);
        Ok(Flow::Done(HostEvent::Ready))
    }

    fn drop_scans(&mut self) {
        self.spare.extend(self.scans.drain(..));
    }

    /// Turns a B0 telegram received now into a scan, if it gives one (not a
    /// partial turn, and values that fit).
    fn take_values(&mut self, telegram: &Telegram) {
        if let Some(scan) = self.scan_of(telegram) {
            if self.scans.len() == MAX_QUEUED_SCANS {
                self.spare.extend(self.scans.pop_front());
                self.stats.scans_unread += 1;
            }
            self.scans.push_back(scan);
            self.scan_deadline = Some(self.now + secs(self.options.timing.scan_timeout_s));
        }
    }

    /// The scan a B0 telegram completes; `None` for a partial turn, and
    /// (counted as rejected) for values that do not fit.
    fn scan_of(&mut self, telegram: &Telegram) -> Option<Scan> {
        let values = match Response::parse(&telegram.payload) {
            Ok(Response {
                reply: Reply::MeasuredValues(values),
                ..
            }) if values.units == self.units => values,
            _ => return self.reject(),
        };
        let t = self.arrived.as_secs_f64();
        let on_line = telegram.wire_len() as f64 * self.baud.byte_time_s();
        let latency = self.options.timing.latency_s;
        let variant = self.variant;
        let (words, t_start, scan_index) = match (self.streaming, values.partial) {
            (Some(StreamKind::Partial), Some(_)) => {
                let Ok(turn) = values.turn(variant) else {
                    return self.reject();
                };
                let turn_end = (turn + 1) as f64 * scan::MIRROR_TURN_S;
                let tag = (t - on_line - turn_end - latency, values.scan_index);
                match self.reassembler.push(&values, tag) {
                    Ok(Some((words, (t0, index)))) => (words, t0, index),
                    Ok(None) => return None,
                    Err(_) => return self.reject(),
                }
            }
            (_, None) => {
                let t0 = t - on_line - variant.scan_duration_s() - latency;
                (values.words, t0, values.scan_index)
            }
            _ => return self.reject(),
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
        let mut scan = self
            .spare
            .pop()
            .unwrap_or_else(|| Scan::with_variant(variant, self.units));
        if fill_scan(&mut scan, header, self.measuring_mode, &words).is_err() {
            self.spare.push(scan);
            return self.reject();
        }
        Some(scan)
    }

    fn reject(&mut self) -> Option<Scan> {
        self.stats.rejected += 1;
        None
    }
}

fn stream_mode(kind: StreamKind) -> OperatingMode {
    match kind {
        StreamKind::Full => OperatingMode::StreamAll,
        StreamKind::Partial => OperatingMode::StreamPartial,
    }
}

/// The reply of a retried request, which always has one when it succeeds
/// (only probes end with none).
fn reply(outcome: Outcome, command: u8) -> Result<Reply, HostError> {
    outcome?.ok_or(HostError::BadReply {
        command,
        source: ReplyError::BadData { code: 0, len: 0 },
    })
}

fn status_of(reply: Reply) -> Result<Box<StatusReport>, HostError> {
    match reply {
        Reply::Status(report) => Ok(report),
        other => Err(unexpected(0x31, &other)),
    }
}

fn mode_accepted(mode: OperatingMode, reply: Reply) -> Result<(), HostError> {
    match reply {
        Reply::Mode { accepted: true } => Ok(()),
        Reply::Mode { accepted: false } => Err(refused(format!("operating mode {mode}"))),
        other => Err(unexpected(0x20, &other)),
    }
}

fn refused(what: String) -> HostError {
    HostError::Refused { what }
}

fn unsupported(what: &str) -> HostError {
    HostError::Unsupported {
        what: what.to_string(),
    }
}

fn unexpected(command: u8, reply: &Reply) -> HostError {
    HostError::BadReply {
        command,
        source: ReplyError::UnknownCode(reply.code()),
    }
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
