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
//! Bytes are never read early, only late (the operating system, a loaded
//! host, a device that fell behind), so these estimates are the true start
//! plus a lateness that varies from scan to scan. The device measures one
//! scan per scan period, so when its scans carry its real-time scan index
//! ([`HostOptions::real_time_indices`]; a number guessed from the times
//! would carry the guess into the time) the host fits them to that rhythm:
//! scan `n` is given `a + n × period`, where `a` is the least `estimate − n × period`
//! of the last 192 scans (about 5 s at 0.5°; a window, so that a device
//! clock a few ppm off is followed). A scan read 20 ms late is thus timed
//! as if read on time, as soon as one scan of the window was.
//!
//! A subrange (mode 0x27, [`StreamKind::Subrange`]) is timed as a full scan
//! and carries only the beams sent, each with the angle and time of its own
//! index in the variant. A mean (modes 0x26 and 0x28) leaves when the last
//! of its NN scans ends, so it is timed as that scan: its start is the last
//! scan's start and each beam's time that scan's beam time (the mean of a
//! beam over NN scans has no single time; the last is the one the host can
//! estimate, and the freshest). The wait for a scan
//! ([`HostTiming::scan_timeout_s`]) grows by the NN − 1 scans a mean waits
//! for.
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
//! starts (at least 1). Either way a mean's number is its last scan's, so
//! means of NN scans are numbered NN apart.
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

mod errors;
mod events;
mod exchange;
mod options;
mod setup;
mod stream;

use std::collections::VecDeque;
use std::time::Duration;

use scan::{Scan, Units, Variant};

use crate::decoder::{Decoder, StreamError};
use crate::frame::{REPLY_ADDRESS_BIT, Telegram};
use crate::reply::Config;
use crate::request::{Baud, OperatingMode, Request};
use crate::values::{MeasuringMode, Reassembler};

pub use errors::HostError;
pub use events::{Answer, Command, HostEvent, HostStats, MAX_QUEUED_SCANS, Transmit};
pub use options::{BaudChoice, HostOptions, HostTiming, StreamKind};

use exchange::Wait;
use setup::Step;
use stream::{Numbering, ScanClock};

/// How many located stream errors the host keeps.
const RECENT_ERRORS: usize = 32;

/// Received bytes are fed to the decoder this many at a time, each piece
/// stamped with its own arrival: at 500 kBd, 64 bytes take 1.3 ms, a tenth
/// of a scan period, and the shortest scan telegram is longer.
const ARRIVAL_PIECE: usize = 64;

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
    scan_clock: ScanClock,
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
            scan_clock: ScanClock::default(),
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
            let after_s = self.scan_patience_s();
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
}
