//! The host against the device model on a simulated line, in simulated
//! time: probing, the rate switch, set-up, retries, timeouts, garbage,
//! corruption, the stream and its numbering, queries.
//!
//! The device serves a source whose scans are a pure function of their
//! index, so every scan delivered is checked against the scan the device
//! must have sent, computed here independently (quantised to the units).

use std::cell::RefCell;
use std::convert::Infallible;
use std::rc::Rc;
use std::time::Duration;

use lms200::{
    Answer, Baud, BaudChoice, Command, DeviceSettings, DeviceTiming, ErrorEntry, HostError,
    HostOptions, HostTiming, MeasuringMode, OperatingMode, Reply, Response, SimLine, StreamKind,
    Telegram,
};
use scan::{Beam, ConfigurableSource, MIRROR_TURN_S, Reading, Scan, ScanSource, Units, Variant};

/// Scan `k`: a range at each angle from k and the angle alone, 2 mm
/// further each scan (so no two of the first 1009 scans look alike), finer
/// than a millimetre, beyond 8.183 m (no echo in mm, a range in cm) past
/// 130°, every fifth scan's beams 10–12 dazzled.
#[derive(Clone, Debug)]
struct Pattern {
    variant: Variant,
    units: Units,
    index: u64,
}

impl Pattern {
    fn new() -> Pattern {
        Pattern {
            variant: Variant::FOV180_RES05,
            units: Units::Mm,
            index: 0,
        }
    }
}

fn range_m(k: u64, angle_rad: f64) -> f64 {
    if angle_rad > 130.5f64.to_radians() {
        return 9.5;
    }
    1.0 + 2.0 * (k % 1009) as f64 / 1009.0 + 2.0 * (0.5 + 0.5 * (3.0 * angle_rad).sin()) + 1.3e-4
}

fn reading(k: u64, i: usize, angle_rad: f64) -> Reading {
    if k.is_multiple_of(5) && (10..13).contains(&i) {
        Reading::Dazzled
    } else {
        Reading::Range(range_m(k, angle_rad))
    }
}

impl ScanSource for Pattern {
    type Error = Infallible;
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Infallible> {
        let (v, k) = (self.variant, self.index);
        let t_s = k as f64 * v.scan_duration_s();
        scan.reset(k, v, self.units, t_s);
        scan.beams.extend((0..v.values()).map(|i| Beam {
            angle_rad: v.angle_rad(i),
            t_s: t_s + v.beam_time_offset_s(i),
            reading: reading(k, i, v.angle_rad(i)),
        }));
        self.index += 1;
        Ok(true)
    }
    fn format(&self) -> (Variant, Units) {
        (self.variant, self.units)
    }
}

impl ConfigurableSource for Pattern {
    fn set_format(&mut self, variant: Variant, units: Units) -> bool {
        self.variant = variant;
        self.units = units;
        true
    }
}

/// Scan `k` as the device must send it: ranges quantised to `units`, no
/// echo beyond them.
fn expected(k: u64, variant: Variant, units: Units) -> Vec<Reading> {
    let mode = MeasuringMode::DEFAULT;
    (0..variant.values())
        .map(|i| match reading(k, i, variant.angle_rad(i)) {
            Reading::Range(r) => mode.code_of(units, r).map_or(Reading::NoEcho, |c| {
                Reading::Range(f64::from(c) / units.steps_per_m())
            }),
            other => other,
        })
        .collect()
}

fn readings(scan: &Scan) -> Vec<Reading> {
    scan.beams.iter().map(|b| b.reading).collect()
}

/// The source index of a delivered scan, by content, searching `near` and
/// its 256-scan wraps (a one-byte real-time index); checks angles and
/// beam times.
fn source_index(scan: &Scan, near: u64) -> Option<u64> {
    let v = scan.variant;
    for (i, beam) in scan.beams.iter().enumerate() {
        assert!((beam.angle_rad - v.angle_rad(i)).abs() < 1e-12);
        assert!((beam.t_s - scan.t_s - v.beam_time_offset_s(i)).abs() < 1e-9);
    }
    (0..8)
        .map(|wrap| near + 256 * wrap)
        .find(|&k| expected(k, v, scan.units) == readings(scan))
}

/// The source index of a delivered scan by content alone.
fn find_in_source(scan: &Scan, up_to: u64) -> Option<u64> {
    (0..up_to).find(|&k| expected(k, scan.variant, scan.units) == readings(scan))
}

fn device(baud: Baud, mode: OperatingMode) -> DeviceSettings {
    DeviceSettings {
        baud,
        mode,
        ..DeviceSettings::default()
    }
}

fn line(options: HostOptions, settings: DeviceSettings) -> SimLine<Pattern> {
    SimLine::new(options, settings, DeviceTiming::default(), Pattern::new())
}

fn connected(options: HostOptions, settings: DeviceSettings) -> SimLine<Pattern> {
    let mut line = line(options, settings);
    line.connect().unwrap();
    line
}

/// A host that found a device left at 9600 Bd and switched it to 500 kBd,
/// with real-time indices.
fn switched_to_500k() -> SimLine<Pattern> {
    connected(
        HostOptions {
            session_baud: Some(Baud::B500000),
            real_time_indices: Some(true),
            ..HostOptions::default()
        },
        device(Baud::B9600, OperatingMode::OnRequest),
    )
}

/// A host connected at `baud` (no probing) to a device at that rate, with
/// real-time indices on or off.
fn at_fixed_rate(baud: Baud, real_time_indices: bool) -> SimLine<Pattern> {
    connected(
        HostOptions {
            baud: BaudChoice::Fixed(baud),
            real_time_indices: Some(real_time_indices),
            ..HostOptions::default()
        },
        device(baud, OperatingMode::OnRequest),
    )
}

fn secs(d: Duration) -> f64 {
    d.as_secs_f64()
}

/// True when `t` is a whole number of `period`s.
fn on_the_beat(t: f64, period: f64) -> bool {
    let beats = t / period;
    (beats - beats.round()).abs() < 1e-6
}

#[test]
fn probing_finds_a_device_left_at_each_rate() {
    for (k, &baud) in Baud::PROBE_ORDER.iter().enumerate() {
        let mut line = line(
            HostOptions::default(),
            device(baud, OperatingMode::OnRequest),
        );
        line.connect().unwrap();
        assert_eq!(line.host().baud(), baud);
        assert_eq!(line.device().baud(), baud, "the rate was not changed");
        let lost = line.counters().host_bytes_lost;
        assert_eq!(lost > 0, k > 0, "{baud}: slower rates tried first");
        // Every rate before costs two probe windows of 0.4 s.
        let before = 0.8 * k as f64;
        assert!(secs(line.now()) > before, "{baud}: {:?}", line.now());
        assert!(secs(line.now()) < before + 0.5, "{baud}: {:?}", line.now());
    }
}

#[test]
fn probing_stops_a_streaming_device_left_at_38400() {
    let mut line = connected(
        HostOptions::default(),
        device(Baud::B38400, OperatingMode::StreamAll),
    );
    assert_eq!(line.host().baud(), Baud::B38400);
    assert_eq!(
        line.device().mode(),
        OperatingMode::OnRequest,
        "the probe stopped the stream"
    );
    let counters = line.counters();
    assert!(
        counters.host_bytes_lost > 0,
        "9600 and 19200 were tried first"
    );
    assert!(counters.device_bytes_garbled > 0, "and heard garbage");
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mut last = None;
    for _ in 0..3 {
        line.next_scan(&mut scan).unwrap();
        assert_eq!(scan.beams.len(), 361);
        let k = find_in_source(&scan, 4000).expect("a scan of the source");
        if let Some(prev) = last {
            assert!(k > prev);
        }
        last = Some(k);
    }
}

#[test]
fn a_fixed_rate_is_the_only_one_tried() {
    let options = HostOptions {
        baud: BaudChoice::Fixed(Baud::B19200),
        ..HostOptions::default()
    };
    let mut line = line(options, device(Baud::B38400, OperatingMode::OnRequest));
    match line.connect() {
        Err(HostError::NoDevice { tried }) => assert_eq!(tried, "19200"),
        other => panic!("expected no device at 19200, got {other:?}"),
    }
}

#[test]
fn configuration_is_written_only_when_it_differs() {
    let wanted = HostOptions {
        baud: BaudChoice::Fixed(Baud::B500000),
        variant: Some(Variant::FOV100_RES1),
        units: Some(Units::Cm),
        ..HostOptions::default()
    };
    let mut line = connected(
        wanted.clone(),
        device(Baud::B500000, OperatingMode::OnRequest),
    );
    assert_eq!(line.host().variant(), Variant::FOV100_RES1);
    assert_eq!(line.host().units(), Units::Cm);
    assert_eq!(line.device().format(), (Variant::FOV100_RES1, Units::Cm));
    assert_eq!(
        line.device().mode(),
        OperatingMode::OnRequest,
        "installation mode was left"
    );
    let mut scan = Scan::with_variant(Variant::FOV100_RES1, Units::Cm);
    line.next_scan(&mut scan).unwrap();
    assert_eq!(scan.beams.len(), 101);
    assert!(find_in_source(&scan, 4000).is_some());
    // In cm the far left's 9.5 m is a range, not "no echo" as in mm.
    assert_eq!(scan.beams[100].reading, Reading::Range(9.5));
    let first = line.device().counters();
    assert_eq!(first.eeprom_writes, 1);
    assert_eq!(first.variant_commands, 1);

    line.new_host(wanted);
    line.connect().unwrap();
    line.next_scan(&mut scan).unwrap();
    assert_eq!(scan.units, Units::Cm);
    let second = line.device().counters();
    assert_eq!(second.eeprom_writes, 1, "nothing differed");
    assert_eq!(second.variant_commands, 1, "nothing differed");
}

#[test]
fn at_500_kbd_every_scan_arrives_numbered_and_timed() {
    let mut line = switched_to_500k();
    assert_eq!(line.host().baud(), Baud::B500000);
    assert_eq!(line.device().baud(), Baud::B500000);
    assert!(line.device().config().real_time_indices());
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mut previous: Option<Scan> = None;
    let period = Variant::FOV180_RES05.scan_duration_s();
    for _ in 0..15 {
        line.next_scan(&mut scan).unwrap();
        assert_eq!(scan.beams.len(), 361);
        let k = source_index(&scan, scan.index).expect("the source's scan with this index");
        assert_eq!(k % 256, scan.index % 256);
        // On an ideal line the start estimate is exact: scans start on
        // the mirror's beat of two turns.
        assert!(on_the_beat(scan.t_s, period), "t = {}", scan.t_s);
        if let Some(p) = &previous {
            assert_eq!(scan.index, p.index + 1, "500 kBd carries every scan");
            assert!((scan.t_s - p.t_s - period).abs() < 1e-6);
        }
        previous = Some(scan.clone());
    }
    let stats = line.host().stats();
    assert_eq!(stats.scans, 15);
    assert_eq!(stats.rejected, 0);
    assert_eq!(line.device().counters().scans_dropped, 0);
}

#[test]
fn scans_read_together_by_a_late_host_keep_their_own_start_times() {
    let mut line = switched_to_500k();
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    line.next_scan(&mut scan).unwrap();
    // A loaded host: the bytes of three scan telegrams (732 bytes each at
    // 180/0.5 in mm) pile up unread, then come in one read.
    let mut held = Vec::new();
    line.tamper_to_host(Box::new(move |_, bytes| {
        held.extend_from_slice(bytes);
        if held.len() >= 3 * 732 {
            std::mem::take(&mut held)
        } else {
            Vec::new()
        }
    }));
    // One telegram's time on the line at 500 kBd.
    let on_line = 732.0 * Baud::B500000.byte_time_s();
    let mut previous = scan.clone();
    for _ in 0..6 {
        line.next_scan(&mut scan).unwrap();
        // Stamped by the arrival of its own last byte (to within the 64
        // bytes the host feeds its decoder at a time), not by the read that
        // brought it: of scans read together, each starts at least one
        // telegram's transmission after the one before, and none in the
        // future. (The host cannot see the pauses between telegrams held
        // back by a late read: the times of those are late by the pauses.)
        assert!(
            scan.t_s - previous.t_s >= on_line - 64.0 * Baud::B500000.byte_time_s(),
            "{} then {}",
            previous.t_s,
            scan.t_s
        );
        assert!(scan.t_s < secs(line.now()));
        previous = scan.clone();
    }
}

/// How long finding a device at 9600 and switching it to 38400 takes
/// with `settle_s` of quiet after the switch.
fn switch_time(settle_s: f64) -> f64 {
    let timing = HostTiming {
        baud_settle_s: settle_s,
        ..HostTiming::default()
    };
    let mut line = line(
        HostOptions {
            session_baud: Some(Baud::B38400),
            timing,
            ..HostOptions::default()
        },
        device(Baud::B9600, OperatingMode::OnRequest),
    );
    line.connect().unwrap();
    assert_eq!(line.host().baud(), Baud::B38400);
    assert_eq!(line.device().baud(), Baud::B38400);
    assert_eq!(
        line.counters().host_bytes_lost,
        0,
        "never spoke at the wrong rate"
    );
    secs(line.now())
}

#[test]
fn the_rate_switch_waits_before_speaking_at_the_new_rate() {
    let quick = switch_time(0.1);
    let slow = switch_time(0.6);
    assert!((slow - quick - 0.5).abs() < 1e-6, "{quick} {slow}");
}

#[test]
fn interlaced_quarter_degree_scans_are_reassembled() {
    let mut line = connected(
        HostOptions {
            baud: BaudChoice::Fixed(Baud::B500000),
            variant: Some(Variant::FOV100_RES025),
            real_time_indices: Some(true),
            stream: StreamKind::Partial,
            ..HostOptions::default()
        },
        device(Baud::B500000, OperatingMode::OnRequest),
    );
    assert_eq!(line.device().mode(), OperatingMode::OnRequest);
    let mut scan = Scan::with_variant(Variant::FOV100_RES025, Units::Mm);
    let mut previous = None;
    for _ in 0..5 {
        line.next_scan(&mut scan).unwrap();
        assert_eq!(scan.variant, Variant::FOV100_RES025);
        assert_eq!(scan.beams.len(), 401);
        assert!(
            source_index(&scan, scan.index).is_some(),
            "scan {}",
            scan.index
        );
        // A reassembled scan starts where its first turn started.
        assert!(on_the_beat(scan.t_s, MIRROR_TURN_S), "t = {}", scan.t_s);
        if let Some(p) = previous {
            assert_eq!(scan.index, p + 1);
        }
        previous = Some(scan.index);
    }
    assert_eq!(line.device().mode(), OperatingMode::StreamPartial);
    assert!(line.device().counters().scan_telegrams >= 20);
    assert_eq!(line.host().stats().partial_sets_discarded, 0);
}

#[test]
fn without_real_time_indices_numbers_count_the_scans_the_line_dropped() {
    // 38400 Bd carries a 732-byte scan telegram in 0.19 s: about one scan
    // in eight gets through, and the numbers say which.
    let mut line = at_fixed_rate(Baud::B38400, false);
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mut first: Option<(u64, u64)> = None;
    for _ in 0..6 {
        line.next_scan(&mut scan).unwrap();
        let k = find_in_source(&scan, 4000).expect("a scan of the source");
        match first {
            None => first = Some((scan.index, k)),
            Some((index0, k0)) => assert_eq!(scan.index - index0, k - k0),
        }
    }
    let (index0, k0) = first.unwrap();
    assert!(
        scan.index - index0 >= 5 * 6,
        "gaps: {} {}",
        scan.index - index0,
        k0
    );
    assert!(line.device().counters().scans_dropped > 20);
}

#[test]
fn a_nak_is_answered_by_a_repeat_after_the_wait() {
    let mut line = connected(
        HostOptions::default(),
        device(Baud::B9600, OperatingMode::OnRequest),
    );
    let flips = Rc::new(RefCell::new(0));
    {
        let flips = Rc::clone(&flips);
        line.tamper_to_device(Box::new(move |_, bytes| {
            let mut bytes = bytes.to_vec();
            if *flips.borrow() == 0 {
                *flips.borrow_mut() += 1;
                bytes[4] ^= 0x01; // the command byte: the CRC no longer fits
            }
            bytes
        }));
    }
    let asked = line.now();
    match line.ask(Command::Status).unwrap() {
        Answer::Status(report) => assert_eq!(report.baud(), Some(Baud::B9600)),
        other => panic!("{other:?}"),
    }
    assert_eq!(line.device().counters().naks_sent, 1);
    assert_eq!(line.host().stats().retries, 1);
    // The NAK, 30 ms of waiting, the request again and its 160-byte reply.
    let took = secs(line.now() - asked);
    assert!(took > 0.03 + 0.16, "{took}");
    assert!(took < 0.03 + 0.25, "{took}");
}

#[test]
fn a_request_nakked_every_time_is_a_typed_error() {
    let mut line = connected(
        HostOptions::default(),
        device(Baud::B19200, OperatingMode::OnRequest),
    );
    line.tamper_to_device(Box::new(|_, bytes| {
        let mut bytes = bytes.to_vec();
        let last = bytes.len() - 1;
        bytes[last] ^= 0x40;
        bytes
    }));
    match line.ask(Command::Type) {
        Err(HostError::Nak { command, tries }) => {
            assert_eq!((command, tries), (0x3A, 3));
        }
        other => panic!("expected three NAKs, got {other:?}"),
    }
    assert_eq!(line.device().counters().naks_sent, 3);
    assert_eq!(line.host().stats().retries, 2);
}

#[test]
fn a_device_gone_silent_times_out_after_every_try() {
    let mut line = connected(
        HostOptions::default(),
        device(Baud::B38400, OperatingMode::OnRequest),
    );
    line.tamper_to_device(Box::new(|_, _| Vec::new()));
    let asked = line.now();
    match line.ask(Command::Errors) {
        Err(HostError::Timeout { baud, .. }) => assert_eq!(baud, Baud::B38400),
        other => panic!("expected a timeout, got {other:?}"),
    }
    assert_eq!(line.host().stats().retries, 2);
    // Three sends, each given up after the 0.5 s ACK timeout.
    let took = secs(line.now() - asked);
    assert!((took - 1.5).abs() < 1e-6, "{took}");
}

#[test]
fn a_silent_line_is_no_device_at_any_rate() {
    // The device listens at another address: nothing answers.
    let options = HostOptions {
        address: 0x07,
        ..HostOptions::default()
    };
    let mut line = line(options, device(Baud::B9600, OperatingMode::OnRequest));
    match line.connect() {
        Err(HostError::NoDevice { tried }) => assert_eq!(tried, "9600, 19200, 38400, 500000"),
        other => panic!("expected no device, got {other:?}"),
    }
    assert!(line.device().counters().other_address > 0);
    // Two probe windows of 0.4 s at each of four rates.
    let took = secs(line.now());
    assert!((3.199..3.25).contains(&took), "{took}");
}

#[test]
fn garbage_before_a_reply_is_skipped_and_located() {
    let mut line = connected(
        HostOptions::default(),
        device(Baud::B500000, OperatingMode::OnRequest),
    );
    let injected = Rc::new(RefCell::new(false));
    {
        let injected = Rc::clone(&injected);
        line.tamper_to_host(Box::new(move |_, bytes| {
            if *injected.borrow() {
                return bytes.to_vec();
            }
            *injected.borrow_mut() = true;
            // Noise, a false header whose length swallows the ACK, then
            // what the device sent.
            let mut out = vec![0xFF, 0x13, 0x06, 0x02, 0x80, 0x05, 0x00, 0x42];
            out.extend_from_slice(bytes);
            out
        }));
    }
    let errors_before = line.host().recent_errors().count();
    match line.ask(Command::Status).unwrap() {
        Answer::Status(report) => assert_eq!(report.baud(), Some(Baud::B500000)),
        other => panic!("{other:?}"),
    }
    let stats = line.host().stats();
    assert!(stats.decoder.garbage_bytes >= 3, "{:?}", stats.decoder);
    assert!(line.host().recent_errors().count() > errors_before);
    assert_eq!(stats.retries, 0, "the reply was found behind the noise");
}

/// Takes the next unit off the front of `buf`: a whole telegram with a
/// good CRC, or one byte of anything else (ACK, NAK, garbage).
fn next_unit(buf: &mut Vec<u8>) -> Option<Vec<u8>> {
    let one = |buf: &mut Vec<u8>| Some(buf.drain(..1).collect());
    match buf.as_slice() {
        [] => None,
        [0x02, 0x80, l0, l1, ..] => {
            let total = usize::from(u16::from_le_bytes([*l0, *l1])) + 6;
            if total > 818 {
                one(buf)
            } else if buf.len() >= total {
                if Telegram::parse(&buf[..total]).is_ok() {
                    Some(buf.drain(..total).collect())
                } else {
                    one(buf)
                }
            } else {
                None
            }
        }
        [0x02] | [0x02, 0x80] | [0x02, 0x80, _] => None,
        _ => one(buf),
    }
}

fn words_of(frame: &[u8]) -> Option<Vec<u16>> {
    match Response::parse_frame(frame).ok()?.reply {
        Reply::MeasuredValues(v) => Some(v.words),
        _ => None,
    }
}

/// One flipped bit, one dropped byte, or a cut-off end.
fn damage(frame: &mut Vec<u8>, k: usize) {
    let at = 7 + (k * 37) % (frame.len() - 9);
    match k % 3 {
        0 => frame[at] ^= 1 << (k % 8),
        1 => {
            frame.remove(at);
        }
        _ => frame.truncate(at),
    }
}

#[derive(Default)]
struct Sent {
    intact: Vec<Vec<u16>>,
    damaged: Vec<Vec<u16>>,
}

#[test]
fn no_damaged_scan_telegram_yields_a_scan() {
    let mut line = connected(
        HostOptions {
            session_baud: Some(Baud::B500000),
            ..HostOptions::default()
        },
        device(Baud::B38400, OperatingMode::StreamAll),
    );
    assert_eq!(line.host().baud(), Baud::B500000);
    let sent = Rc::new(RefCell::new(Sent::default()));
    {
        let sent = Rc::clone(&sent);
        let mut held = Vec::new();
        let mut scans = 0usize;
        line.tamper_to_host(Box::new(move |_, bytes| {
            held.extend_from_slice(bytes);
            let mut out = Vec::new();
            while let Some(mut unit) = next_unit(&mut held) {
                if let Some(words) = words_of(&unit) {
                    scans += 1;
                    let mut sent = sent.borrow_mut();
                    if scans.is_multiple_of(3) {
                        damage(&mut unit, scans / 3);
                        assert!(Telegram::parse(&unit).is_err());
                        sent.damaged.push(words);
                    } else {
                        sent.intact.push(words);
                    }
                }
                out.extend_from_slice(&unit);
            }
            out
        }));
    }
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mode = MeasuringMode::DEFAULT;
    let mut delivered = Vec::new();
    for _ in 0..20 {
        line.next_scan(&mut scan).unwrap();
        delivered.push(
            scan.beams
                .iter()
                .map(|b| mode.encode(Units::Mm, b.reading))
                .collect::<Vec<u16>>(),
        );
    }
    let sent = sent.borrow();
    assert!(sent.damaged.len() >= 6, "{} damaged", sent.damaged.len());
    for words in &delivered {
        assert!(
            sent.intact.contains(words),
            "a delivered scan was never sent intact"
        );
        assert!(
            !sent.damaged.contains(words),
            "a damaged scan was delivered"
        );
    }
    let d = line.host().stats().decoder;
    assert!(d.bad_crcs + d.truncated + d.implausible > 0);
}

#[test]
fn the_stream_starts_and_stops_on_command() {
    let mut line = at_fixed_rate(Baud::B500000, true);
    assert_eq!(line.host().farewell(), None, "nothing to stop yet");
    assert_eq!(
        line.ask(Command::StartStream).unwrap(),
        Answer::StreamStarted
    );
    assert_eq!(line.device().mode(), OperatingMode::StreamAll);
    assert!(
        line.host().farewell().is_some(),
        "a stream to stop on closing"
    );
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    line.next_scan(&mut scan).unwrap();
    assert_eq!(
        line.ask(Command::StopStream).unwrap(),
        Answer::StreamStopped
    );
    assert_eq!(line.device().mode(), OperatingMode::OnRequest);
    assert_eq!(line.host().streaming(), None);
    let until = line.now() + Duration::from_millis(500);
    line.run_until(until);
    assert!(
        !line.host_mut().poll_scan(&mut scan),
        "no scan after the stop"
    );
    // Asking for a scan starts the stream again.
    let stopped_at = line.now();
    line.next_scan(&mut scan).unwrap();
    assert_eq!(line.device().mode(), OperatingMode::StreamAll);
    assert!(scan.t_s > secs(stopped_at) - Variant::FOV180_RES05.scan_duration_s());
}

#[test]
fn a_stream_gone_silent_is_a_scan_timeout() {
    let mut line = connected(
        HostOptions {
            baud: BaudChoice::Fixed(Baud::B500000),
            ..HostOptions::default()
        },
        device(Baud::B500000, OperatingMode::OnRequest),
    );
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    line.next_scan(&mut scan).unwrap();
    line.tamper_to_host(Box::new(|_, _| Vec::new()));
    let silent_from = line.now();
    match line.next_scan(&mut scan) {
        Err(HostError::Timeout { waiting_for, .. }) => assert_eq!(waiting_for, "scan"),
        other => panic!("expected a scan timeout, got {other:?}"),
    }
    let took = secs(line.now() - silent_from);
    assert!((1.999..2.03).contains(&took), "{took}");
    // The line comes back: so do the scans.
    line.stop_tampering();
    line.next_scan(&mut scan).unwrap();
}

#[test]
fn status_type_and_errors_say_what_the_device_is() {
    let mut settings = device(Baud::B19200, OperatingMode::OnRequest);
    settings.errors = vec![ErrorEntry { kind: 2, number: 5 }];
    let mut line = connected(HostOptions::default(), settings);
    assert_eq!(line.host().baud(), Baud::B19200);
    assert_eq!(
        line.ask(Command::Type).unwrap(),
        Answer::Type("LMS200;30106".to_string())
    );
    let Answer::Status(status) = line.ask(Command::Status).unwrap() else {
        panic!("no status");
    };
    assert_eq!(status.baud(), Some(Baud::B19200));
    assert_eq!(status.variant(), Some(Variant::FOV180_RES05));
    assert_eq!(status.units(), Some(Units::Mm));
    assert_eq!(status.operating_mode(), Some(OperatingMode::OnRequest));
    assert_eq!(
        line.ask(Command::Errors).unwrap(),
        Answer::Errors(vec![ErrorEntry { kind: 2, number: 5 }])
    );
    let Answer::Config(config) = line.ask(Command::ReadConfig).unwrap() else {
        panic!("no configuration");
    };
    assert_eq!(&config, line.device().config());
}

#[test]
fn queued_commands_are_answered_in_order() {
    let mut line = connected(
        HostOptions::default(),
        device(Baud::B9600, OperatingMode::OnRequest),
    );
    let now = line.now();
    line.host_mut().command(now, Command::Type);
    line.host_mut().command(now, Command::Errors);
    assert!(line.host().is_busy());
    assert_eq!(
        line.ask(Command::Status)
            .map(|a| matches!(a, Answer::Type(_))),
        Ok(true),
        "the first answer is the first command's"
    );
}

#[test]
fn the_host_reports_every_telegram_whole_and_in_order() {
    let mut line = line(
        HostOptions {
            baud: BaudChoice::Fixed(Baud::B500000),
            ..HostOptions::default()
        },
        device(Baud::B500000, OperatingMode::OnRequest),
    );
    line.host_mut().report_telegrams(true);
    line.connect().unwrap();
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mut scans = Vec::new();
    for _ in 0..3 {
        line.next_scan(&mut scan).unwrap();
        scans.push(scan.clone());
    }
    let received = line.take_received();
    let first_b0 = received.iter().position(|(_, f)| f[4] == 0xB0).unwrap();
    assert!(
        received[..first_b0].iter().any(|(_, f)| f[4] == 0xB1),
        "the probe's status first"
    );
    for pair in received.windows(2) {
        assert!(pair[0].0 <= pair[1].0, "receive times never go back");
    }
    for (_, frame) in &received {
        assert!(Telegram::parse(frame).is_ok(), "a whole frame, CRC good");
    }
    let mode = MeasuringMode::DEFAULT;
    let measured: Vec<Vec<u16>> = received.iter().filter_map(|(_, f)| words_of(f)).collect();
    for scan in &scans {
        let words: Vec<u16> = scan
            .beams
            .iter()
            .map(|b| mode.encode(Units::Mm, b.reading))
            .collect();
        assert!(
            measured.contains(&words),
            "scan {} was reported",
            scan.index
        );
    }
}

/// Scan `k`'s beam `i` reads 1000 + 10 k + i mm exactly, but beam 5 reads
/// no echo on odd scans and beam 6 is dazzled on every fourth: the mean of
/// NN scans from k0 on is 1000 + 10 k0 + 5 (NN − 1) + i mm, worked out by
/// hand, and beams 5 and 6 of any mean of 4 are no echo and dazzled.
#[derive(Clone, Debug)]
struct Ramp {
    variant: Variant,
    index: u64,
}

fn ramp_reading(k: u64, i: usize) -> Reading {
    match i {
        5 if k % 2 == 1 => Reading::NoEcho,
        6 if k.is_multiple_of(4) => Reading::Dazzled,
        _ => Reading::Range((1000 + 10 * k + i as u64) as f64 / 1000.0),
    }
}

impl ScanSource for Ramp {
    type Error = Infallible;
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Infallible> {
        let (v, k) = (self.variant, self.index);
        let t_s = k as f64 * v.scan_duration_s();
        scan.reset(k, v, Units::Mm, t_s);
        scan.beams.extend((0..v.values()).map(|i| Beam {
            angle_rad: v.angle_rad(i),
            t_s: t_s + v.beam_time_offset_s(i),
            reading: ramp_reading(k, i),
        }));
        self.index += 1;
        Ok(true)
    }
    fn format(&self) -> (Variant, Units) {
        (self.variant, Units::Mm)
    }
}

impl ConfigurableSource for Ramp {
    fn set_format(&mut self, variant: Variant, units: Units) -> bool {
        self.variant = variant;
        units == Units::Mm
    }
}

/// A host streaming `stream` from a device serving the ramp at 500 kBd,
/// with real-time indices (so a scan's number is the device's index of its
/// last scan, which is the ramp's k).
fn ramp_line(stream: StreamKind) -> SimLine<Ramp> {
    let options = HostOptions {
        baud: BaudChoice::Fixed(Baud::B500000),
        real_time_indices: Some(true),
        stream,
        ..HostOptions::default()
    };
    let ramp = Ramp {
        variant: Variant::FOV180_RES05,
        index: 0,
    };
    let settings = device(Baud::B500000, OperatingMode::OnRequest);
    let mut line = SimLine::new(options, settings, DeviceTiming::default(), ramp);
    line.connect().unwrap();
    line
}

/// Checks that each beam of `scan` is the variant's beam `first + j` (its
/// angle, and its time from the scan's start) and that the scan starts on
/// the mirror's beat at the start of scan `k` (on an ideal line the
/// estimate is exact).
fn assert_beams_in_place(scan: &Scan, first: usize, k: u64) {
    let v = scan.variant;
    let period = v.scan_duration_s();
    assert!(
        (scan.t_s - k as f64 * period).abs() < 1e-6,
        "t = {} for scan {k}",
        scan.t_s
    );
    for (j, beam) in scan.beams.iter().enumerate() {
        let i = first + j;
        assert!((beam.angle_rad - v.angle_rad(i)).abs() < 1e-12, "beam {j}");
        assert!(
            (beam.t_s - scan.t_s - v.beam_time_offset_s(i)).abs() < 1e-9,
            "beam {j}"
        );
    }
}

#[test]
fn a_mean_stream_gives_the_mean_of_nn_scans_worked_out_by_hand() {
    let mut line = ramp_line(StreamKind::Mean { scans: 4 });
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mut last: Option<u64> = None;
    for _ in 0..3 {
        line.next_scan(&mut scan).unwrap();
        assert_eq!(scan.beams.len(), 361);
        // Its number is the device's index of the last of the 4 scans.
        let k_last = scan.index;
        let k0 = k_last - 3;
        if let Some(prev) = last {
            assert_eq!(k_last, prev + 4, "one mean per 4 scans, numbered 4 apart");
        }
        last = Some(k_last);
        // Timed as the last of the 4.
        assert_beams_in_place(&scan, 0, k_last);
        for (i, beam) in scan.beams.iter().enumerate() {
            let want = match i {
                5 => Reading::NoEcho,
                6 => Reading::Dazzled,
                _ => Reading::Range((1000 + 10 * k0 + 15 + i as u64) as f64 / 1000.0),
            };
            assert_eq!(
                beam.reading, want,
                "beam {i} of the mean of {k0}..={k_last}"
            );
        }
    }
    assert_eq!(line.host().stats().rejected, 0);
}

#[test]
fn a_subrange_stream_gives_exactly_values_ss_to_ee_at_their_angles() {
    let mut line = ramp_line(StreamKind::Subrange {
        first: 100,
        last: 140,
    });
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mut last: Option<u64> = None;
    for _ in 0..5 {
        line.next_scan(&mut scan).unwrap();
        assert_eq!(scan.beams.len(), 41, "values 100 to 140");
        let k = scan.index;
        if let Some(prev) = last {
            assert_eq!(k, prev + 1, "500 kBd carries every scan");
        }
        last = Some(k);
        // Value 100 is beam index 99, at 49.5°.
        assert_beams_in_place(&scan, 99, k);
        assert!((scan.beams[0].angle_rad - 49.5f64.to_radians()).abs() < 1e-12);
        let want: Vec<Reading> = (99..140).map(|i| ramp_reading(k, i)).collect();
        assert_eq!(readings(&scan), want, "scan {k}");
    }
}

#[test]
fn a_mean_subrange_stream_gives_the_means_of_values_ss_to_ee() {
    let mut line = ramp_line(StreamKind::MeanSubrange {
        scans: 3,
        first: 4,
        last: 9,
    });
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    for _ in 0..2 {
        line.next_scan(&mut scan).unwrap();
        let k_last = scan.index;
        let k0 = k_last - 2;
        assert_beams_in_place(&scan, 3, k_last);
        // Values 4 to 9 are beams 3 to 8: 1000 + 10 k0 + 10 + i, but beam 5
        // had no echo in an odd scan of any 3 and beam 6 was dazzled in a
        // scan of four only when the 3 hold a multiple of 4.
        let want: Vec<Reading> = (3..9)
            .map(|i| match i {
                5 => Reading::NoEcho,
                6 if (k0..=k_last).any(|k| k % 4 == 0) => Reading::Dazzled,
                _ => Reading::Range((1000 + 10 * k0 + 10 + i as u64) as f64 / 1000.0),
            })
            .collect();
        assert_eq!(readings(&scan), want, "the mean of {k0}..={k_last}");
    }
}

#[test]
fn bad_stream_parameters_are_refused_by_the_device() {
    let bad = [
        StreamKind::Mean { scans: 1 },
        StreamKind::Mean { scans: 251 },
        StreamKind::Subrange { first: 0, last: 5 },
        StreamKind::Subrange { first: 6, last: 5 },
        StreamKind::Subrange {
            first: 1,
            last: 362,
        },
        StreamKind::MeanSubrange {
            scans: 0,
            first: 1,
            last: 2,
        },
    ];
    for stream in bad {
        let mut line = ramp_line(stream);
        let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
        match line.next_scan(&mut scan) {
            Err(HostError::Refused { what }) => {
                assert!(
                    what.contains(&format!("{:#04x}", stream.mode().code())),
                    "{what}"
                )
            }
            other => panic!("{stream:?}: expected a refusal, got {other:?}"),
        }
        assert_eq!(line.device().mode(), OperatingMode::OnRequest, "{stream:?}");
        assert!(line.host().streaming().is_none());
    }
}

#[test]
fn a_mean_of_250_scans_is_waited_for_beyond_the_scan_timeout() {
    // 250 scans of 26.64 ms: 6.66 s per mean, past the 2 s scan timeout.
    let mut line = ramp_line(StreamKind::Mean { scans: 250 });
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let started = secs(line.now());
    line.next_scan(&mut scan).unwrap();
    assert!(secs(line.now()) - started > 250.0 * Variant::FOV180_RES05.scan_duration_s());
    // The mean of k0..=k0 + 249 is 1000 + 10 k0 + 1245 + i, with k0 + 249
    // the device's index of the last scan (one byte: up to its wraps).
    let mean_of = |k_last: u64| (1000 + 10 * (k_last - 249) + 1245 + 100) as f64 / 1000.0;
    let found = (0..4)
        .map(|wrap| scan.index + 256 * wrap)
        .filter(|&k_last| k_last >= 249)
        .any(|k_last| scan.beams[100].reading == Reading::Range(mean_of(k_last)));
    assert!(
        found,
        "{:?} of scan {}",
        scan.beams[100].reading, scan.index
    );
}
