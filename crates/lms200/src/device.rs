//! A model of the LMS 200 as its host sees it: what it answers in each
//! state, and when each byte leaves its UART. Sans-IO: bytes and times in,
//! bytes out.
//!
//! # What it answers
//!
//! | incoming | answer |
//! |---|---|
//! | a telegram for another address | nothing |
//! | a telegram for it with a bad CRC | NAK (0x15) |
//! | host bytes more than 6 ms apart inside a telegram | nothing: the partial telegram is dropped |
//! | a good telegram | ACK (0x06), then the reply below |
//! | an unknown command, a known one with malformed data, or an unmodelled 0x20 sub-code | 0x92 |
//! | 0x10 reset | 0x91; silent while it restarts; then 0x90 at 9600 Bd, in mode 0x25 |
//! | 0x20 00 + the right password | A0 00, installation mode |
//! | 0x20 00 + a wrong password | A0 01, mode unchanged |
//! | 0x20 24 / 25 | A0 00; streaming full scans / on request |
//! | 0x20 2A | A0 00 and streaming of partial scans; A0 01 at 1° (nothing is interlaced) |
//! | 0x20 26 NN | A0 00 and a B6 of the means of every NN full scans; A0 01 for NN outside 2..250 |
//! | 0x20 27 SS SS EE EE | A0 00 and a B7 of values SS..EE of every full scan; A0 01 unless 1 ≤ SS ≤ EE ≤ the variant's values |
//! | 0x20 28 NN SS SS EE EE | A0 00 and a BF of the means of every NN full scans of values SS..EE; A0 01 as for 26 and 27 |
//! | 0x20 26 / 27 / 28 with too few or too many parameter bytes | 0x92 |
//! | 0x20 40 / 41 / 42 / 48 | A0 00 at the old rate, then the new rate from the A0's last byte on |
//! | 0x30 01 / 08 while streaming | 0x92 |
//! | 0x30 08 at 1° | 0x92 |
//! | 0x30 01 / 08 | B0 with the latest full scan / partial scan (the next one, if none yet) |
//! | 0x31 | B1, 152 data bytes (see [`StatusReport`]) |
//! | 0x32 | B2, the error list |
//! | 0x3A | BA, the type string |
//! | 0x3B a variant the LMS 200 offers | BB 01 and the new variant |
//! | 0x3B anything else | BB 00 and the variant in force |
//! | 0x74 | F4, the configuration |
//! | 0x77 outside installation mode, or with units or measuring mode it lacks | F7 00 and the configuration in force |
//! | 0x77 in installation mode | F7 01 and the configuration as applied (one EEPROM write) |
//!
//! A good or bad telegram for the device interrupts whatever it is sending:
//! the rest of that telegram is never sent.
//!
//! # The mean-value and subrange streams
//!
//! Modes 0x26, 0x27 and 0x28 (LMS200.md; the bytes as sicktoolbox's
//! `SickLMS2xx::_switchSickOperatingMode` sends them and its
//! `_parseSickScanProfileB6`, `_parseSickScanProfileB7` and
//! `_parseSickScanProfileBF` read the replies) send one telegram at the end
//! of a full scan: a subrange every scan, a mean every NN scans, counted
//! from the first full scan after the mode change (consecutive blocks, not
//! a sliding window). How a mean treats values that were no distance is
//! the model's choice, written down in the averaging module: a value that
//! was a distance in all NN scans is their mean code, rounded half up;
//! otherwise it is the special code it last had. The count word is B0's
//! (number of values, units bits 14–15; no partial-scan bits, since these
//! streams send full scans); with real-time indices the scan index is the
//! last scan's. A parameter out of range is refused with A0 01 and the mode
//! left as it was, as a refused password is: the listing does not say what
//! a real device answers, and sicktoolbox checks the same bounds before it
//! sends (`_setSickOpModeMonitorStreamMeanValues`,
//! `_setSickOpModeMonitorStreamValuesSubrange`,
//! `_setSickOpModeMonitorStreamMeanValuesSubrange`) and throws on anything
//! but A0 00. A variant change that leaves a subrange beyond the new scan
//! ends the stream (mode 0x25); any variant, units or measuring-mode change
//! starts the mean afresh.
//!
//! One telegram would be too long to send: a BF of all 401 values of a
//! 100°/0.25° scan with real-time indices has 813 bytes after the length
//! field, one more than [`crate::MAX_LENGTH`]; the model refuses that mode
//! (A0 01) rather than stream what it cannot frame.
//!
//! # Timing
//!
//! Bytes leave at the line rate, 10 bits each. A scan telegram starts when
//! its scan ends (the last turn's end), and only if the line is free: a
//! scan that ends while the previous telegram is still going out is
//! dropped, as a real device drops them at 38400 Bd (a mean or subrange
//! telegram too: a dropped mean is lost, and the next one averages the next
//! NN scans). When the caller polls
//! late the line is taken to have stalled (a real device may pause up to
//! 14 ms between bytes) rather than catching up in a burst: bytes never
//! reach the host faster than the line allows, give or take
//! [`DeviceTiming::max_lag_s`]. Whether a scan fits is decided on the line
//! as it would have been without the stall, so a late caller delays scans
//! but does not cost them.

use std::collections::VecDeque;

use scan::{Reading, Scan, Units, Variant};

use crate::averaging::Averager;
use crate::frame::{ACK, DEFAULT_ADDRESS, MAX_LENGTH, NAK, OVERHEAD, STX, check_crc};
use crate::reply::{
    Config, ErrorEntry, Reply, Response, StatusFields, StatusReport, units_code, variant_of,
};
use crate::request::{Baud, DEFAULT_PASSWORD, ModeCommand, OperatingMode, Request, ValuesRequest};
use crate::values::{MeasuredValues, MeasuringMode};

/// Who the device says it is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DeviceIdentity {
    /// The type string of BA (and of the power-on message 0x90).
    pub type_name: String,
    /// The 7-byte software version of the status reply.
    pub software_version: [u8; 7],
    /// The installation-mode password.
    pub password: [u8; 8],
    /// The device address (0x00 by default; it also answers 0x00).
    pub address: u8,
}

impl Default for DeviceIdentity {
    fn default() -> DeviceIdentity {
        DeviceIdentity {
            type_name: "LMS200;30106".to_string(),
            software_version: *b"V02.10 ",
            password: DEFAULT_PASSWORD,
            address: DEFAULT_ADDRESS,
        }
    }
}

/// The state a device starts in.
#[derive(Clone, Debug, PartialEq)]
pub struct DeviceSettings {
    /// Type, version, password, address.
    pub identity: DeviceIdentity,
    /// The line rate (9600 after power-on; other values model a device a
    /// previous host left at another rate).
    pub baud: Baud,
    /// The operating mode (0x25 after power-on).
    pub mode: OperatingMode,
    /// The variant.
    pub variant: Variant,
    /// The configuration block.
    pub config: Config,
    /// The error list.
    pub errors: Vec<ErrorEntry>,
    /// Send the power-on message (0x90) at start.
    pub announce_power_on: bool,
}

impl Default for DeviceSettings {
    /// A device as it powers on: 9600 Bd, on request, 180°/0.5°, mm, no errors.
    fn default() -> DeviceSettings {
        DeviceSettings {
            identity: DeviceIdentity::default(),
            baud: Baud::B9600,
            mode: OperatingMode::OnRequest,
            variant: Variant::FOV180_RES05,
            config: Config::default(),
            errors: Vec::new(),
            announce_power_on: false,
        }
    }
}

/// How long the device takes for things, seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeviceTiming {
    /// From a telegram's last byte to the ACK or NAK (SICK: within 60 ms).
    pub ack_delay_s: f64,
    /// From a telegram's last byte to its reply (SICK: a measured-value reply within 60 ms).
    pub reply_delay_s: f64,
    /// From a 0x20 telegram's last byte to the A0 (SICK: up to 3 s).
    pub mode_change_s: f64,
    /// From the 0x91's last byte to the 0x90 (SICK: up to 60 s after power-on).
    pub reset_s: f64,
    /// The longest pause between host bytes inside one telegram (SICK: 6 ms).
    pub host_gap_s: f64,
    /// How far behind its schedule the transmitter may release bytes in one
    /// go when polled late; later than that, the line stalls instead.
    pub max_lag_s: f64,
}

impl Default for DeviceTiming {
    /// Quick but within SICK's limits: ACK after 1 ms, replies after 3 ms,
    /// mode changes after 20 ms, a reset of 1 s, the 6 ms host gap, 2 ms lag.
    fn default() -> DeviceTiming {
        DeviceTiming {
            ack_delay_s: 1e-3,
            reply_delay_s: 3e-3,
            mode_change_s: 20e-3,
            reset_s: 1.0,
            host_gap_s: 6e-3,
            max_lag_s: 2e-3,
        }
    }
}

/// What the device has done, for tests and reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DeviceCounters {
    /// Good telegrams for the device.
    pub requests: u64,
    /// NAKs sent (bad CRC).
    pub naks_sent: u64,
    /// Partial telegrams dropped because the host paused more than 6 ms.
    pub gap_drops: u64,
    /// Telegrams for other addresses, ignored.
    pub other_address: u64,
    /// 0x92 replies.
    pub not_allowed: u64,
    /// Configuration writes accepted (EEPROM cycles).
    pub eeprom_writes: u64,
    /// Variant commands (0x3B) received.
    pub variant_commands: u64,
    /// Full scans the mirror completed.
    pub scans_measured: u64,
    /// Scan telegrams (full or partial) queued for sending.
    pub scan_telegrams: u64,
    /// Scans or partial scans dropped because the line was busy.
    pub scans_dropped: u64,
    /// Telegrams cut short by a host request.
    pub interrupted: u64,
    /// Resets.
    pub resets: u64,
}

/// The LMS 200 device model.
///
/// ```
/// use lms200::{Device, DeviceSettings, DeviceTiming, Request};
///
/// let mut device = Device::new(DeviceSettings::default(), DeviceTiming::default(), 0.0);
/// device.receive(0.0, &Request::Status.to_bytes().unwrap());
/// // Poll every millisecond for half a second: bytes come at 9600 Bd.
/// let mut out = Vec::new();
/// for ms in 1..=500 {
///     device.transmit(f64::from(ms) * 1e-3, &mut out);
/// }
/// assert_eq!(out.len(), 1 + 160); // ACK, then 6 + 154 bytes
/// assert_eq!(out[0], 0x06); // ACK
/// assert_eq!(&out[1..5], &[0x02, 0x80, 154, 0]); // B1: code, 152 bytes, status
/// assert_eq!(out[5], 0xB1);
/// ```
#[derive(Clone, Debug)]
pub struct Device {
    identity: DeviceIdentity,
    timing: DeviceTiming,
    baud: Baud,
    mode: OperatingMode,
    variant: Variant,
    config: Config,
    errors: Vec<ErrorEntry>,
    rx: Receiver,
    tx: Transmitter,
    staged: Vec<u8>,
    /// Where each run of staged bytes at one rate starts, and its rate.
    staged_runs: Vec<(usize, Baud)>,
    /// When the line would be free had the caller never polled late.
    ideal_free_at: f64,
    now: f64,
    resetting_until: Option<f64>,
    latest_full: Option<MeasuredValues>,
    latest_partial: Option<MeasuredValues>,
    waiting: Option<ValuesRequest>,
    averager: Averager,
    telegram_index: u8,
    counters: DeviceCounters,
}

impl Device {
    /// A device in `settings`' state at time `now_s`.
    pub fn new(settings: DeviceSettings, timing: DeviceTiming, now_s: f64) -> Device {
        let mut device = Device {
            identity: settings.identity,
            timing,
            baud: settings.baud,
            mode: settings.mode,
            variant: settings.variant,
            config: settings.config,
            errors: settings.errors,
            rx: Receiver::default(),
            tx: Transmitter::new(now_s),
            staged: Vec::new(),
            staged_runs: Vec::new(),
            ideal_free_at: now_s,
            now: now_s,
            resetting_until: None,
            latest_full: None,
            latest_partial: None,
            waiting: None,
            averager: Averager::default(),
            telegram_index: 0,
            counters: DeviceCounters::default(),
        };
        if settings.announce_power_on {
            device.queue_power_on(now_s);
        }
        device
    }

    /// The current line rate.
    pub fn baud(&self) -> Baud {
        self.baud
    }

    /// The operating mode.
    pub fn mode(&self) -> OperatingMode {
        self.mode
    }

    /// The variant in force.
    pub fn variant(&self) -> Variant {
        self.variant
    }

    /// The units in force.
    pub fn units(&self) -> Units {
        self.config.units().unwrap_or(Units::Mm)
    }

    /// The variant and units the device measures: what to ask a source for.
    pub fn format(&self) -> (Variant, Units) {
        (self.variant, self.units())
    }

    /// The measuring mode in force.
    pub fn measuring_mode(&self) -> MeasuringMode {
        self.config
            .measuring_mode()
            .unwrap_or(MeasuringMode::DEFAULT)
    }

    /// The configuration block.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The error list.
    pub fn errors(&self) -> &[ErrorEntry] {
        &self.errors
    }

    /// Adds an entry to the error list.
    pub fn push_error(&mut self, entry: ErrorEntry) {
        self.errors.push(entry);
    }

    /// What the device has done.
    pub fn counters(&self) -> DeviceCounters {
        self.counters
    }

    /// True while it restarts after a reset (it hears and sends nothing).
    pub fn is_resetting(&self) -> bool {
        self.resetting_until.is_some()
    }

    /// True when nothing is queued for the line.
    pub fn line_idle(&self) -> bool {
        self.tx.idle()
    }

    /// The status report as the device would send it now.
    pub fn status_report(&self) -> StatusReport {
        StatusReport::new(&StatusFields {
            software_version: self.identity.software_version,
            operating_mode: self.mode.code(),
            fault: 0,
            device_variant: 0,
            fov_deg: self.variant.fov().degrees(),
            resolution_cdeg: self.variant.resolution().centidegrees(),
            baud_code: self.baud.status_code(),
            address: self.identity.address,
            units_code: units_code(self.units()),
        })
    }

    /// Host bytes that arrived at `now_s` (at the device's rate; bytes sent
    /// at another rate never reach it as such).
    pub fn receive(&mut self, now_s: f64, bytes: &[u8]) {
        self.advance(now_s);
        if self.is_resetting() {
            return;
        }
        let mut events = Vec::new();
        self.rx.push(
            self.now,
            bytes,
            self.timing.host_gap_s,
            self.identity.address,
            &mut events,
        );
        for event in events {
            self.on_rx(event);
        }
    }

    /// The mirror finished turn `turn` (0-based, of the device's variant) of
    /// `scan` at `now_s`. Call it at every turn's end, with the scan the
    /// turns belong to.
    ///
    /// The scan may be in another variant than the device's: each of the
    /// device's beams takes the source beam at the same angle, or is invalid
    /// when there is none. Ranges are quantised to the device's units.
    pub fn mirror_turn(&mut self, now_s: f64, scan: &Scan, turn: usize) {
        self.advance(now_s);
        let turns = self.variant.resolution().turns();
        if self.is_resetting() || turn >= turns {
            return;
        }
        let remapped;
        let scan = if scan.variant == self.variant {
            scan
        } else {
            remapped = remap(scan, self.variant);
            &remapped
        };
        let last = turn + 1 == turns;
        let mut partial = self.capture(scan, Some(turn).filter(|_| turns > 1));
        if turns == 1 {
            partial.partial = None;
        }
        self.latest_partial = Some(partial.clone());
        if last {
            self.counters.scans_measured += 1;
            self.latest_full = Some(self.capture(scan, None));
        }
        self.answer_waiting(last);
        let stream = match self.mode {
            OperatingMode::StreamAll if last => self.latest_full.clone(),
            OperatingMode::StreamPartial => Some(partial),
            mode if last && mode.is_streaming() => self.derived_values(),
            _ => None,
        };
        if let Some(values) = stream {
            if self.line_free_for_a_scan() {
                self.counters.scan_telegrams += 1;
                self.queue_values(self.mode, values, self.now);
            } else {
                self.counters.scans_dropped += 1;
            }
        }
    }

    /// The values of the B6, B7 or BF telegram the mean or subrange mode in
    /// force sends at the end of the full scan just measured, if one is due.
    fn derived_values(&mut self) -> Option<MeasuredValues> {
        let full = self.latest_full.as_ref()?;
        let (first, last) = self
            .mode
            .subrange()
            .map_or((0, full.words.len()), |(f, l)| {
                (usize::from(f).saturating_sub(1), usize::from(l))
            });
        let mut words = full.words.get(first..last)?.to_vec();
        if let Some(scans) = self.mode.mean_scans() {
            words = self.averager.push(&words, self.measuring_mode(), scans)?;
        }
        Some(MeasuredValues {
            words,
            partial: None,
            ..full.clone()
        })
    }

    /// True when a scan telegram can start now: the line, as a real UART
    /// would have sent what is queued, is free, and no telegram waits.
    /// (When the caller polls late the emulated line lags the real one; a
    /// scan is then queued behind the late bytes rather than dropped.)
    fn line_free_for_a_scan(&self) -> bool {
        self.ideal_free_at <= self.now + 1e-9 && self.tx.waiting_telegrams() == 0
    }

    /// Appends to `out` every byte whose transmission has completed by `now_s`.
    pub fn transmit(&mut self, now_s: f64, out: &mut Vec<u8>) {
        self.advance(now_s);
        self.staged_runs.clear();
        out.append(&mut self.staged);
    }

    /// Like [`Device::transmit`], but hands over the bytes in runs, each
    /// with the line rate it was sent at (an A0 that changes the rate goes
    /// out at the old one, what follows at the new one).
    pub fn transmit_runs(&mut self, now_s: f64, mut each: impl FnMut(Baud, &[u8])) {
        self.advance(now_s);
        let ends = self
            .staged_runs
            .iter()
            .skip(1)
            .map(|&(start, _)| start)
            .chain(std::iter::once(self.staged.len()));
        for (&(start, baud), end) in self.staged_runs.iter().zip(ends) {
            if end > start {
                each(baud, &self.staged[start..end]);
            }
        }
        self.staged_runs.clear();
        self.staged.clear();
    }

    /// When the device next has something to do (a byte completes, a reset
    /// ends), if anything.
    pub fn next_wakeup_s(&self) -> Option<f64> {
        let tx = self
            .tx
            .next_completion(self.now, self.baud.byte_time_s(), self.timing.max_lag_s);
        match (tx, self.resetting_until) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// Moves time on to `now_s`: releases the bytes due and carries out
    /// what follows them (a rate change, a reset).
    fn advance(&mut self, now_s: f64) {
        self.now = self.now.max(now_s);
        loop {
            if self.staged_runs.last().is_none_or(|&(_, b)| b != self.baud) {
                self.staged_runs.push((self.staged.len(), self.baud));
            }
            let done = self.tx.release(
                self.now,
                self.baud.byte_time_s(),
                self.timing.max_lag_s,
                &mut self.staged,
            );
            match done {
                Some((action, at)) => self.after_send(action, at),
                None => break,
            }
        }
        if let Some(until) = self.resetting_until.filter(|&until| self.now >= until) {
            self.finish_reset(until);
            self.advance(now_s);
        }
    }

    fn after_send(&mut self, action: AfterSend, at: f64) {
        match action {
            AfterSend::SwitchBaud(baud) => {
                self.baud = baud;
                self.rx.clear();
            }
            AfterSend::StartReset => {
                self.counters.resets += 1;
                self.tx.clear();
                self.rx.clear();
                self.resetting_until = Some(at + self.timing.reset_s);
                self.mode = OperatingMode::OnRequest;
                self.waiting = None;
                self.forget_scans();
            }
        }
    }

    fn finish_reset(&mut self, at: f64) {
        self.resetting_until = None;
        self.baud = Baud::B9600;
        self.mode = OperatingMode::OnRequest;
        self.tx.restart(at);
        self.ideal_free_at = at;
        self.queue_power_on(at);
    }

    fn queue_power_on(&mut self, at: f64) {
        let text = self.identity.type_name.clone();
        self.queue_reply(Reply::PowerOn(text), at, None);
    }

    fn on_rx(&mut self, event: RxEvent) {
        match event {
            RxEvent::GapDrop => self.counters.gap_drops += 1,
            RxEvent::OtherAddress => self.counters.other_address += 1,
            RxEvent::BadCrc => {
                self.interrupt();
                self.counters.naks_sent += 1;
                self.queue_raw(NAK, self.now + self.timing.ack_delay_s);
            }
            RxEvent::Request(payload) => {
                self.interrupt();
                self.counters.requests += 1;
                self.queue_raw(ACK, self.now + self.timing.ack_delay_s);
                self.handle(&payload);
            }
        }
    }

    fn interrupt(&mut self) {
        self.ideal_free_at = self.now;
        let cut = self.tx.interrupt();
        self.counters.interrupted += cut.truncated;
        for action in cut.actions {
            self.after_send(action, self.now);
        }
    }

    fn handle(&mut self, payload: &[u8]) {
        let reply_at = self.now + self.timing.reply_delay_s;
        let request = match Request::parse(payload) {
            Ok(request) => request,
            Err(_) => return self.not_allowed(reply_at),
        };
        match request {
            Request::Reset => {
                self.queue_reply(Reply::ResetAck, reply_at, Some(AfterSend::StartReset))
            }
            Request::OperatingMode(command) => self.change_mode(command),
            Request::MeasuredValues(which) => self.request_values(which, reply_at),
            Request::Status => {
                let report = Box::new(self.status_report());
                self.queue_reply(Reply::Status(report), reply_at, None);
            }
            Request::Errors => self.queue_reply(Reply::Errors(self.errors.clone()), reply_at, None),
            Request::Type => {
                self.queue_reply(Reply::Type(self.identity.type_name.clone()), reply_at, None);
            }
            Request::Variant {
                fov_deg,
                resolution_cdeg,
            } => self.set_variant(fov_deg, resolution_cdeg, reply_at),
            Request::ReadConfig => {
                self.queue_reply(Reply::Config(self.config.clone()), reply_at, None)
            }
            Request::WriteConfig(config) => self.write_config(config, reply_at),
        }
    }

    fn not_allowed(&mut self, at: f64) {
        self.counters.not_allowed += 1;
        self.queue_reply(Reply::NotAllowed, at, None);
    }

    fn change_mode(&mut self, command: ModeCommand) {
        let at = self.now + self.timing.mode_change_s;
        let accepted = |device: &mut Device, accepted: bool, after| {
            device.queue_reply(Reply::Mode { accepted }, at, after);
        };
        match command {
            ModeCommand::Installation { password } => {
                let ok = password == self.identity.password;
                if ok {
                    self.set_mode(OperatingMode::Installation);
                }
                accepted(self, ok, None);
            }
            ModeCommand::Mode(OperatingMode::StreamPartial)
                if self.variant.resolution().turns() == 1 =>
            {
                accepted(self, false, None);
            }
            ModeCommand::Mode(mode)
                if mode.check(self.variant).is_err() || !self.can_frame(mode) =>
            {
                accepted(self, false, None);
            }
            ModeCommand::Mode(mode) => {
                self.set_mode(mode);
                accepted(self, true, None);
            }
            ModeCommand::Baud(baud) => accepted(self, true, Some(AfterSend::SwitchBaud(baud))),
            ModeCommand::Other { .. } => self.not_allowed(at),
        }
    }

    /// True when the longest measured-value telegram `mode` streams (with
    /// real-time indices if they are on) fits the length limit.
    fn can_frame(&self, mode: OperatingMode) -> bool {
        let values = match mode.subrange() {
            Some((first, last)) => usize::from(last.saturating_sub(first)) + 1,
            None => self.variant.values(),
        };
        let indices = self.config.real_time_indices().then_some(0);
        let longest = MeasuredValues {
            units: self.units(),
            partial: None,
            words: vec![0; values],
            scan_index: indices,
            telegram_index: indices,
        };
        Reply::stream_values(mode, longest)
            .is_none_or(|reply| Response::ok(reply).payload().len() <= MAX_LENGTH)
    }

    fn set_mode(&mut self, mode: OperatingMode) {
        self.mode = mode;
        self.waiting = None;
        self.averager.clear();
    }

    /// The scans measured so far no longer stand (a new variant, units or
    /// measuring mode): no latest values, no mean under way.
    fn forget_scans(&mut self) {
        self.latest_full = None;
        self.latest_partial = None;
        self.averager.clear();
    }

    fn request_values(&mut self, which: ValuesRequest, at: f64) {
        let interlaced = self.variant.resolution().turns() > 1;
        if self.mode.is_streaming() || (which == ValuesRequest::PartialScan && !interlaced) {
            return self.not_allowed(at);
        }
        let latest = match which {
            ValuesRequest::FullScan => self.latest_full.clone(),
            ValuesRequest::PartialScan => self.latest_partial.clone(),
        };
        match latest {
            Some(values) => self.queue_values(OperatingMode::StreamAll, values, at),
            None => self.waiting = Some(which),
        }
    }

    fn answer_waiting(&mut self, scan_complete: bool) {
        let values = match self.waiting {
            Some(ValuesRequest::FullScan) if scan_complete => self.latest_full.clone(),
            Some(ValuesRequest::PartialScan) => self.latest_partial.clone(),
            _ => None,
        };
        if let Some(values) = values {
            self.waiting = None;
            self.queue_values(OperatingMode::StreamAll, values, self.now);
        }
    }

    fn set_variant(&mut self, fov_deg: u16, resolution_cdeg: u16, at: f64) {
        self.counters.variant_commands += 1;
        let new = variant_of(fov_deg, resolution_cdeg);
        if let Some(variant) = new.filter(|&v| v != self.variant) {
            self.variant = variant;
            self.forget_scans();
            if variant.resolution().turns() == 1 && self.mode == OperatingMode::StreamPartial {
                self.mode = OperatingMode::StreamAll;
            }
            if self.mode.check(variant).is_err() {
                self.mode = OperatingMode::OnRequest;
            }
        }
        let reply = Reply::Variant {
            accepted: new.is_some(),
            fov_deg: self.variant.fov().degrees(),
            resolution_cdeg: self.variant.resolution().centidegrees(),
        };
        self.queue_reply(reply, at, None);
    }

    fn write_config(&mut self, config: Config, at: f64) {
        let allowed = self.mode == OperatingMode::Installation
            && config.units().is_some()
            && config.measuring_mode().is_some();
        if allowed {
            self.counters.eeprom_writes += 1;
            if config.units() != self.config.units()
                || config.measuring_mode() != self.config.measuring_mode()
            {
                self.forget_scans();
            }
            self.config = config;
        }
        let reply = Reply::ConfigWritten {
            accepted: allowed,
            config: self.config.clone(),
        };
        self.queue_reply(reply, at, None);
    }

    fn capture(&self, scan: &Scan, turn: Option<usize>) -> MeasuredValues {
        let mut values = MeasuredValues::from_scan(
            scan,
            self.variant,
            turn,
            self.measuring_mode(),
            self.units(),
        );
        if self.config.real_time_indices() {
            values.scan_index = Some((scan.index % 256) as u8);
        }
        values
    }

    /// Queues the measured-value telegram of `mode`'s stream (B0 for a
    /// single scan) with `values`, numbered with the telegram index when
    /// they carry real-time indices.
    fn queue_values(&mut self, mode: OperatingMode, mut values: MeasuredValues, at: f64) {
        if values.scan_index.is_some() {
            values.telegram_index = Some(self.telegram_index);
        }
        self.telegram_index = self.telegram_index.wrapping_add(1);
        if let Some(reply) = Reply::stream_values(mode, values) {
            self.queue_reply(reply, at, None);
        }
    }

    fn queue_reply(&mut self, reply: Reply, at: f64, after: Option<AfterSend>) {
        let mut bytes = Vec::with_capacity(64);
        // Every reply the model builds fits the length limit.
        if Response::ok(reply)
            .encode(self.identity.address, &mut bytes)
            .is_ok()
        {
            self.occupy_line(at, bytes.len());
            self.tx.push(Segment {
                bytes,
                sent: 0,
                not_before: at,
                telegram: true,
                after,
            });
        }
    }

    fn queue_raw(&mut self, byte: u8, at: f64) {
        self.occupy_line(at, 1);
        self.tx.push(Segment {
            bytes: vec![byte],
            sent: 0,
            not_before: at,
            telegram: false,
            after: None,
        });
    }
}

impl Device {
    /// Books `bytes` on the line as a real UART would send them, from `at`.
    fn occupy_line(&mut self, at: f64, bytes: usize) {
        let start = self.ideal_free_at.max(at).max(self.now);
        self.ideal_free_at = start + bytes as f64 * self.baud.byte_time_s();
    }
}

/// The beams of `scan` at the angles of `variant`; invalid where it has none.
fn remap(scan: &Scan, variant: Variant) -> Scan {
    let mut out = Scan::with_variant(variant, scan.units);
    out.index = scan.index;
    out.t_s = scan.t_s;
    let src = scan.variant;
    let step = src.resolution().degrees();
    for i in 0..variant.values() {
        let k = (variant.angle_deg(i) - src.fov().first_angle_deg()) / step;
        let j = k.round();
        let reading = if (k - j).abs() < 1e-9 && j >= 0.0 {
            scan.beams
                .get(j as usize)
                .map_or(Reading::Invalid, |b| b.reading)
        } else {
            Reading::Invalid
        };
        out.beams.push(scan::Beam {
            angle_rad: variant.angle_rad(i),
            t_s: scan.t_s + variant.beam_time_offset_s(i),
            reading,
        });
    }
    out
}

/// What a device does once a telegram has left.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum AfterSend {
    SwitchBaud(Baud),
    StartReset,
}

#[derive(Clone, Debug)]
struct Segment {
    bytes: Vec<u8>,
    sent: usize,
    not_before: f64,
    telegram: bool,
    after: Option<AfterSend>,
}

/// The UART: a queue of byte runs, the time the line is next free, and
/// the start of the byte now in the shift register.
#[derive(Clone, Debug)]
struct Transmitter {
    queue: VecDeque<Segment>,
    line_free_at: f64,
    front_start: Option<f64>,
}

struct Interrupted {
    truncated: u64,
    actions: Vec<AfterSend>,
}

impl Transmitter {
    fn new(now: f64) -> Transmitter {
        Transmitter {
            queue: VecDeque::new(),
            line_free_at: now,
            front_start: None,
        }
    }

    fn idle(&self) -> bool {
        self.queue.is_empty()
    }

    /// Telegrams queued whose first byte has not left yet.
    fn waiting_telegrams(&self) -> usize {
        self.queue
            .iter()
            .filter(|s| s.telegram && s.sent == 0)
            .count()
    }

    fn push(&mut self, segment: Segment) {
        self.queue.push_back(segment);
    }

    fn clear(&mut self) {
        self.queue.clear();
        self.front_start = None;
    }

    fn restart(&mut self, at: f64) {
        self.clear();
        self.line_free_at = self.line_free_at.max(at);
    }

    /// Drops everything not yet on the line (the byte in the shift register
    /// still completes).
    fn interrupt(&mut self) -> Interrupted {
        let mut cut = Interrupted {
            truncated: 0,
            actions: Vec::new(),
        };
        if let Some(start) = self.front_start.take() {
            self.line_free_at = self.line_free_at.max(start);
        }
        for segment in self.queue.drain(..) {
            if segment.telegram && segment.sent > 0 {
                cut.truncated += 1;
            }
            if segment.sent > 0 {
                cut.actions.extend(segment.after);
            }
        }
        cut
    }

    /// When the next byte of `segment` starts: when the line is free and
    /// the segment due, but no earlier than `max_lag` before `now` (a late
    /// poll stalls the line rather than bursting).
    fn start_of_next(&self, segment: &Segment, now: f64, max_lag: f64) -> f64 {
        match self.front_start {
            Some(start) => start,
            None => self.line_free_at.max(segment.not_before).max(now - max_lag),
        }
    }

    /// Releases the bytes complete by `now`; stops after a run whose
    /// follow-up action is due, returning it with the time its last byte left.
    fn release(
        &mut self,
        now: f64,
        byte_s: f64,
        max_lag: f64,
        out: &mut Vec<u8>,
    ) -> Option<(AfterSend, f64)> {
        loop {
            let front = self.queue.front()?;
            if front.sent == front.bytes.len() {
                let done = self.queue.pop_front()?;
                match done.after {
                    Some(action) => return Some((action, self.line_free_at)),
                    None => continue,
                }
            }
            let start = self.start_of_next(front, now, max_lag);
            if start > now {
                return None;
            }
            let end = start + byte_s;
            if end > now {
                self.front_start = Some(start);
                return None;
            }
            let front = self.queue.front_mut()?;
            out.push(front.bytes[front.sent]);
            front.sent += 1;
            self.line_free_at = end;
            self.front_start = None;
        }
    }

    fn next_completion(&self, now: f64, byte_s: f64, max_lag: f64) -> Option<f64> {
        let front = self.queue.front()?;
        if front.sent == front.bytes.len() {
            return Some(now);
        }
        Some(self.start_of_next(front, now, max_lag) + byte_s)
    }
}

/// The device's side of the handshake: host bytes in, telegrams out.
#[derive(Clone, Debug, Default)]
struct Receiver {
    buf: Vec<u8>,
    last_at: f64,
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum RxEvent {
    Request(Vec<u8>),
    BadCrc,
    OtherAddress,
    GapDrop,
}

impl Receiver {
    fn clear(&mut self) {
        self.buf.clear();
    }

    fn push(&mut self, now: f64, bytes: &[u8], gap: f64, address: u8, events: &mut Vec<RxEvent>) {
        if bytes.is_empty() {
            return;
        }
        if !self.buf.is_empty() && now - self.last_at > gap {
            self.buf.clear();
            events.push(RxEvent::GapDrop);
        }
        self.last_at = now;
        self.buf.extend_from_slice(bytes);
        while let Some(event) = self.next_telegram(address) {
            events.push(event);
        }
    }

    fn next_telegram(&mut self, address: u8) -> Option<RxEvent> {
        loop {
            let start = self.buf.iter().position(|&b| b == STX);
            self.buf.drain(..start.unwrap_or(self.buf.len()));
            if self.buf.len() < 4 {
                return None;
            }
            let length = usize::from(u16::from_le_bytes([self.buf[2], self.buf[3]]));
            if length == 0 || length > MAX_LENGTH {
                self.buf.remove(0);
                continue;
            }
            let total = length + OVERHEAD;
            if self.buf.len() < total {
                return None;
            }
            let frame: Vec<u8> = self.buf.drain(..total).collect();
            let to = frame[1];
            if to != address && to != DEFAULT_ADDRESS {
                return Some(RxEvent::OtherAddress);
            }
            if check_crc(&frame).is_err() {
                return Some(RxEvent::BadCrc);
            }
            return Some(RxEvent::Request(frame[4..total - 2].to_vec()));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(device: &mut Device, until: f64) -> Vec<u8> {
        let mut out = Vec::new();
        device.transmit(until, &mut out);
        out
    }

    #[test]
    fn bytes_leave_at_the_line_rate() {
        let timing = DeviceTiming {
            ack_delay_s: 0.0,
            reply_delay_s: 0.0,
            ..DeviceTiming::default()
        };
        let mut device = Device::new(DeviceSettings::default(), timing, 0.0);
        device.receive(0.0, &Request::Type.to_bytes().unwrap());
        // ACK plus a 12-character BA telegram (6 + 1 + 12 + 1 = 20 bytes):
        // 21 bytes of 1.0417 ms at 9600 Bd. Polled every 0.1 ms.
        let byte_s = Baud::B9600.byte_time_s();
        let mut arrivals = Vec::new();
        for step in 1..400 {
            let t = f64::from(step) * 1e-4;
            let mut out = Vec::new();
            device.transmit(t, &mut out);
            arrivals.extend(out.iter().map(|_| t));
        }
        assert_eq!(arrivals.len(), 21);
        for (k, t) in arrivals.iter().enumerate() {
            let due = (k + 1) as f64 * byte_s;
            assert!(
                *t >= due - 1e-12 && *t < due + 1e-4 + 1e-12,
                "byte {k} at {t}"
            );
        }
    }

    #[test]
    fn a_late_poll_stalls_the_line_instead_of_bursting() {
        let mut device = Device::new(DeviceSettings::default(), DeviceTiming::default(), 0.0);
        device.receive(0.0, &Request::Status.to_bytes().unwrap());
        // 2 ms of lag allowed: after a 50 ms sleep at most 2 ms of bytes are out.
        let out = run(&mut device, 0.05);
        assert!(out.len() <= 2, "{} bytes", out.len());
        let out = run(&mut device, 0.05 + 10.0 * Baud::B9600.byte_time_s());
        assert!(out.len() <= 11);
    }
}
