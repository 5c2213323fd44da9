//! The device model as a host sees it: every byte of every answer, in each
//! state, and when the bytes arrive.

use lms200::{
    Baud, Config, Decoder, Device, DeviceSettings, DeviceTiming, Event, MeasuredValues,
    OperatingMode, Reply, Request, Response, STATUS_LEN, StatusReport, Telegram, ValuesRequest,
};
use scan::{Beam, Reading, Scan, Units, Variant};

const POLL_S: f64 = 1e-4;

/// A scripted host: sends bytes, polls the device every 0.1 ms, keeps what
/// arrives with its time.
struct Host {
    device: Device,
    t: f64,
    got: Vec<(f64, u8)>,
}

impl Host {
    fn new(settings: DeviceSettings) -> Host {
        Host {
            device: Device::new(settings, DeviceTiming::default(), 0.0),
            t: 0.0,
            got: Vec::new(),
        }
    }

    fn send(&mut self, bytes: &[u8]) {
        self.device.receive(self.t, bytes);
    }

    fn request(&mut self, request: &Request) {
        self.send(&request.to_bytes().unwrap());
    }

    fn wait(&mut self, seconds: f64) {
        let end = self.t + seconds;
        while self.t < end {
            self.t += POLL_S;
            let mut out = Vec::new();
            self.device.transmit(self.t, &mut out);
            self.got.extend(out.into_iter().map(|b| (self.t, b)));
        }
    }

    fn take(&mut self) -> Vec<u8> {
        self.got.drain(..).map(|(_, b)| b).collect()
    }

    /// Sends a request, waits, returns the bytes that came.
    fn exchange(&mut self, request: &Request, wait_s: f64) -> Vec<u8> {
        self.request(request);
        self.wait(wait_s);
        self.take()
    }
}

fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).unwrap())
        .collect()
}

/// ACK then exactly one reply telegram.
fn ack_then(bytes: &[u8]) -> Response {
    assert_eq!(bytes.first(), Some(&0x06), "no ACK first: {bytes:02x?}");
    Response::parse_frame(&bytes[1..]).unwrap()
}

fn room_scan(variant: Variant, index: u64) -> Scan {
    let mut scan = Scan::with_variant(variant, Units::Mm);
    scan.index = index;
    scan.beams = (0..variant.values())
        .map(|i| Beam {
            angle_rad: variant.angle_rad(i),
            t_s: variant.beam_time_offset_s(i),
            reading: Reading::Range(1.0 + i as f64 * 1.0e-3 + index as f64 * 1.0e-2 + 0.0004),
        })
        .collect();
    scan
}

/// Runs the mirror for `scans` full scans, polling all the while.
fn run_mirror(host: &mut Host, scans: u64) {
    let variant = host.device.variant();
    let turns = variant.resolution().turns();
    for k in 0..scans {
        let scan = room_scan(variant, k);
        for turn in 0..turns {
            host.wait(scan::MIRROR_TURN_S);
            host.device.mirror_turn(host.t, &scan, turn);
        }
    }
}

fn b0_telegrams(bytes: &[u8]) -> Vec<MeasuredValues> {
    let mut decoder = Decoder::new(0x80);
    decoder.push(bytes);
    decoder
        .drain()
        .filter_map(|e| match e {
            Event::Telegram(t) => match Response::parse(&t.payload).unwrap().reply {
                Reply::MeasuredValues(v) => Some(v),
                _ => None,
            },
            _ => None,
        })
        .collect()
}

#[test]
fn status_is_ack_then_152_bytes_laid_out_as_documented() {
    let mut host = Host::new(DeviceSettings::default());
    let bytes = host.exchange(&Request::Status, 0.3);
    assert_eq!(&bytes[1..5], &[0x02, 0x80, 154, 0x00]);
    let Reply::Status(report) = ack_then(&bytes).reply else {
        panic!("not B1")
    };
    let b = report.bytes();
    assert_eq!(b.len(), STATUS_LEN);
    // Offsets from the reply code at 0: data byte k is offset k + 1.
    let at = |offset: usize| b[offset - 1];
    assert_eq!(&b[0..7], b"V02.10 ");
    assert_eq!(at(8), 0x25, "operating mode");
    assert_eq!(at(9), 0x00, "no fault");
    assert_eq!([at(107), at(108)], [180, 0]);
    assert_eq!([at(109), at(110)], [50, 0]);
    assert_eq!([at(116), at(117)], [0x67, 0x80], "9600 Bd");
    assert_eq!(at(120), 0x00, "address");
    assert_eq!(at(122), 0x01, "mm");
    let documented = [
        1, 2, 3, 4, 5, 6, 7, 8, 9, 18, 107, 108, 109, 110, 116, 117, 120, 122,
    ];
    for offset in 1..=STATUS_LEN {
        if !documented.contains(&offset) {
            assert_eq!(at(offset), 0, "offset {offset}");
        }
    }
}

#[test]
fn a_bad_crc_gets_one_nak_and_nothing_else() {
    let mut host = Host::new(DeviceSettings::default());
    let mut bytes = Request::Status.to_bytes().unwrap();
    bytes[6] ^= 0x40;
    host.send(&bytes);
    host.wait(0.2);
    assert_eq!(host.take(), [0x15]);
}

#[test]
fn another_address_gets_nothing() {
    let mut host = Host::new(DeviceSettings::default());
    host.send(&Request::Status.telegram(0x05).to_bytes().unwrap());
    host.wait(0.2);
    assert!(host.take().is_empty());
    assert_eq!(host.device.counters().other_address, 1);
}

#[test]
fn a_host_pause_over_6_ms_drops_the_telegram() {
    let mut host = Host::new(DeviceSettings::default());
    let bytes = Request::Status.to_bytes().unwrap();
    host.send(&bytes[..3]);
    host.wait(0.007);
    host.send(&bytes[3..]);
    host.wait(0.2);
    assert!(host.take().is_empty());
    assert_eq!(host.device.counters().gap_drops, 1);
    // A pause of 5 ms is fine.
    host.send(&bytes[..3]);
    host.wait(0.005);
    host.send(&bytes[3..]);
    host.wait(0.3);
    assert!(matches!(ack_then(&host.take()).reply, Reply::Status(_)));
}

#[test]
fn the_password_opens_installation_mode_and_a_wrong_one_does_not() {
    let mut host = Host::new(DeviceSettings::default());
    let wrong = Request::OperatingMode(lms200::ModeCommand::Installation {
        password: *b"SICK_LMX",
    });
    let bytes = host.exchange(&wrong, 0.1);
    assert_eq!(bytes[0], 0x06);
    assert_eq!(
        &bytes[1..],
        Response::ok(Reply::Mode { accepted: false })
            .telegram(0)
            .to_bytes()
            .unwrap()
    );
    assert_eq!(&bytes[1..5], &[0x02, 0x80, 0x03, 0x00]);
    assert_eq!(bytes[5..7], [0xA0, 0x01]);
    assert_eq!(host.device.mode(), OperatingMode::OnRequest);
    let bytes = host.exchange(&Request::installation(), 0.1);
    assert_eq!(
        bytes,
        [&[0x06][..], &hex("02 80 03 00 A0 00 10 16 0A")].concat()
    );
    assert_eq!(host.device.mode(), OperatingMode::Installation);
}

#[test]
fn configuration_is_written_only_in_installation_mode() {
    let mut host = Host::new(DeviceSettings::default());
    let mut cm = Config::default();
    cm.set_units(Units::Cm);
    let refused = ack_then(&host.exchange(&Request::WriteConfig(cm.clone()), 0.2));
    assert_eq!(
        refused.reply,
        Reply::ConfigWritten {
            accepted: false,
            config: Config::default()
        }
    );
    assert_eq!(host.device.counters().eeprom_writes, 0);
    host.exchange(&Request::installation(), 0.1);
    let written = ack_then(&host.exchange(&Request::WriteConfig(cm.clone()), 0.2));
    assert_eq!(
        written.reply,
        Reply::ConfigWritten {
            accepted: true,
            config: cm.clone()
        }
    );
    assert_eq!(host.device.counters().eeprom_writes, 1);
    assert_eq!(host.device.units(), Units::Cm);
    let read = ack_then(&host.exchange(&Request::ReadConfig, 0.2));
    assert_eq!(read.reply, Reply::Config(cm));
    // Units the device lacks are refused even in installation mode.
    let bad = Config::from_bytes({
        let mut b = *Config::default().bytes();
        b[6] = 7;
        b
    });
    let refused = ack_then(&host.exchange(&Request::WriteConfig(bad), 0.2));
    assert!(matches!(
        refused.reply,
        Reply::ConfigWritten {
            accepted: false,
            ..
        }
    ));
}

#[test]
fn commands_not_allowed_now_get_0x92() {
    let not_allowed = [&[0x06][..], &hex("02 80 02 00 92 10 7F 33")].concat();
    let mut host = Host::new(DeviceSettings::default());
    // An unknown command.
    let unknown = Telegram::new(0, vec![0x66]).to_bytes().unwrap();
    host.send(&unknown);
    host.wait(0.1);
    assert_eq!(host.take(), not_allowed);
    // A partial scan at 1°.
    host.exchange(&Request::set_variant(Variant::FOV180_RES1), 0.1);
    let bytes = host.exchange(&Request::MeasuredValues(ValuesRequest::PartialScan), 0.1);
    assert_eq!(bytes, not_allowed);
    // A measured-value request while streaming.
    host.exchange(&Request::mode(OperatingMode::StreamAll), 0.1);
    let bytes = host.exchange(&Request::MeasuredValues(ValuesRequest::FullScan), 0.1);
    assert_eq!(bytes, not_allowed);
    assert_eq!(host.device.counters().not_allowed, 3);
}

#[test]
fn variants_are_set_or_refused_with_the_one_in_force() {
    let mut host = Host::new(DeviceSettings::default());
    let bytes = host.exchange(&Request::set_variant(Variant::FOV100_RES025), 0.1);
    assert_eq!(&bytes[..12], hex("06 02 80 07 00 BB 01 64 00 19 00 10"));
    assert_eq!(
        ack_then(&bytes).reply,
        Reply::Variant {
            accepted: true,
            fov_deg: 100,
            resolution_cdeg: 25
        }
    );
    assert_eq!(host.device.variant(), Variant::FOV100_RES025);
    let refused = ack_then(&host.exchange(
        &Request::Variant {
            fov_deg: 180,
            resolution_cdeg: 25,
        },
        0.1,
    ));
    assert_eq!(
        refused.reply,
        Reply::Variant {
            accepted: false,
            fov_deg: 100,
            resolution_cdeg: 25
        }
    );
}

#[test]
fn a_rate_change_is_acknowledged_at_the_old_rate_then_switched() {
    let mut host = Host::new(DeviceSettings::default());
    host.request(&Request::baud(Baud::B38400));
    host.wait(0.2);
    let times: Vec<f64> = host.got.iter().map(|(t, _)| *t).collect();
    let bytes = host.take();
    assert_eq!(
        bytes,
        [&[0x06][..], &hex("02 80 03 00 A0 00 10 16 0A")].concat()
    );
    // The nine A0 bytes came 1.04 ms apart: 9600 Bd.
    let span = times[9] - times[1];
    let expected = 8.0 * Baud::B9600.byte_time_s();
    assert!((span - expected).abs() < 2.0 * POLL_S, "span {span}");
    assert_eq!(host.device.baud(), Baud::B38400);
    host.request(&Request::Status);
    host.wait(0.2);
    let times: Vec<f64> = host.got.iter().map(|(t, _)| *t).collect();
    let span = times[160] - times[1];
    let expected = 159.0 * Baud::B38400.byte_time_s();
    assert!((span - expected).abs() < 2.0 * POLL_S, "span {span}");
    let status = ack_then(&host.take());
    let Reply::Status(report) = status.reply else {
        panic!()
    };
    assert_eq!(report.baud(), Some(Baud::B38400));
}

#[test]
fn a_reset_answers_91_then_90_at_9600_in_request_mode() {
    let settings = DeviceSettings {
        baud: Baud::B38400,
        mode: OperatingMode::StreamAll,
        ..DeviceSettings::default()
    };
    let mut host = Host::new(settings);
    let bytes = host.exchange(&Request::Reset, 0.05);
    assert_eq!(
        bytes,
        [&[0x06][..], &hex("02 80 02 00 91 10 79 30")].concat()
    );
    assert!(host.device.is_resetting());
    // Deaf while it restarts.
    assert!(host.exchange(&Request::Status, 0.5).is_empty());
    host.wait(0.6);
    let power_on = Response::parse_frame(&host.take()).unwrap();
    assert_eq!(power_on.reply, Reply::PowerOn("LMS200;30106".to_string()));
    assert_eq!(host.device.baud(), Baud::B9600);
    assert_eq!(host.device.mode(), OperatingMode::OnRequest);
}

#[test]
fn at_38400_only_every_eighth_half_degree_scan_is_sent() {
    let settings = DeviceSettings {
        baud: Baud::B38400,
        mode: OperatingMode::StreamAll,
        ..DeviceSettings::default()
    };
    let mut host = Host::new(settings);
    run_mirror(&mut host, 80);
    host.wait(0.2);
    let sent = b0_telegrams(&host.take());
    // A 732-byte telegram takes 190.6 ms; scans end every 26.64 ms: the
    // line is free again at the eighth scan after the one it carried.
    assert_eq!(sent.len(), 10);
    let counters = host.device.counters();
    assert_eq!(counters.scans_measured, 80);
    assert_eq!(counters.scan_telegrams, 10);
    assert_eq!(counters.scans_dropped, 70);
    // Each is the scan that had just ended, quantised to mm.
    for (n, values) in sent.iter().enumerate() {
        let k = 8 * n as u64;
        let scan = room_scan(Variant::FOV180_RES05, k);
        let want = MeasuredValues::from_scan(
            &scan,
            Variant::FOV180_RES05,
            None,
            lms200::MeasuringMode::DEFAULT,
            Units::Mm,
        );
        assert_eq!(values.words, want.words, "telegram {n}");
        assert_eq!(values.words[1], 1001 + k as u16 * 10);
    }
}

#[test]
fn at_500_kbd_every_scan_is_sent() {
    let settings = DeviceSettings {
        baud: Baud::B500000,
        mode: OperatingMode::StreamAll,
        ..DeviceSettings::default()
    };
    let mut host = Host::new(settings);
    run_mirror(&mut host, 40);
    host.wait(0.02);
    assert_eq!(b0_telegrams(&host.take()).len(), 40);
    assert_eq!(host.device.counters().scans_dropped, 0);
}

#[test]
fn partial_streaming_sends_each_interlaced_turn() {
    let settings = DeviceSettings {
        baud: Baud::B500000,
        variant: Variant::FOV100_RES025,
        ..DeviceSettings::default()
    };
    let mut host = Host::new(settings);
    let ack = host.exchange(&Request::mode(OperatingMode::StreamPartial), 0.05);
    assert_eq!(ack_then(&ack).reply, Reply::Mode { accepted: true });
    run_mirror(&mut host, 3);
    host.wait(0.01);
    let sent = b0_telegrams(&host.take());
    let indices: Vec<Option<u8>> = sent.iter().map(|v| v.partial).collect();
    assert_eq!(
        indices,
        [0, 1, 2, 3]
            .repeat(3)
            .into_iter()
            .map(Some)
            .collect::<Vec<_>>()
    );
    let lens: Vec<usize> = sent.iter().take(4).map(|v| v.words.len()).collect();
    assert_eq!(lens, [101, 100, 100, 100]);
}

#[test]
fn a_request_cuts_the_stream_short() {
    let settings = DeviceSettings {
        baud: Baud::B38400,
        mode: OperatingMode::StreamAll,
        ..DeviceSettings::default()
    };
    let mut host = Host::new(settings);
    run_mirror(&mut host, 1);
    host.wait(0.05); // part of the 190 ms telegram is out
    let stump = host.take();
    assert!(stump.len() > 100 && stump.len() < 732, "{}", stump.len());
    let bytes = host.exchange(&Request::mode(OperatingMode::OnRequest), 0.1);
    assert_eq!(
        bytes,
        [&[0x06][..], &hex("02 80 03 00 A0 00 10 16 0A")].concat()
    );
    assert_eq!(host.device.counters().interrupted, 1);
    // Nothing more streams.
    run_mirror(&mut host, 10);
    assert!(host.take().is_empty());
}

#[test]
fn one_scan_on_request_is_the_latest() {
    let mut host = Host::new(DeviceSettings {
        baud: Baud::B500000,
        ..DeviceSettings::default()
    });
    run_mirror(&mut host, 3);
    let reply = ack_then(&host.exchange(&Request::MeasuredValues(ValuesRequest::FullScan), 0.05));
    let Reply::MeasuredValues(values) = reply.reply else {
        panic!()
    };
    assert_eq!(values.words[0], 1000 + 2 * 10);
    assert_eq!(values.count_word(), 0x4169);
}

#[test]
fn status_reports_what_was_set() {
    let mut host = Host::new(DeviceSettings::default());
    host.exchange(&Request::set_variant(Variant::FOV100_RES1), 0.1);
    host.exchange(&Request::mode(OperatingMode::StreamAll), 0.1);
    let Reply::Status(report) = ack_then(&host.exchange(&Request::Status, 0.3)).reply else {
        panic!()
    };
    let report: StatusReport = *report;
    assert_eq!(report.variant(), Some(Variant::FOV100_RES1));
    assert_eq!(report.operating_mode(), Some(OperatingMode::StreamAll));
}

#[test]
fn the_a0_of_a_rate_change_is_handed_over_at_the_old_rate() {
    let mut device = Device::new(DeviceSettings::default(), DeviceTiming::default(), 0.0);
    device.receive(0.0, &Request::baud(Baud::B500000).to_bytes().unwrap());
    device.receive(0.0, &[]);
    let mut runs: Vec<(Baud, Vec<u8>)> = Vec::new();
    let mut t = 0.0;
    while t < 0.1 {
        t += 1e-4;
        device.transmit_runs(t, |baud, bytes| runs.push((baud, bytes.to_vec())));
        if t > 0.05 && device.baud() == Baud::B500000 && runs.len() > 3 {
            break;
        }
    }
    let at_9600: Vec<u8> = runs
        .iter()
        .filter(|(b, _)| *b == Baud::B9600)
        .flat_map(|(_, bytes)| bytes.clone())
        .collect();
    assert_eq!(
        at_9600,
        [&[0x06][..], &hex("02 80 03 00 A0 00 10 16 0A")].concat()
    );
    assert_eq!(device.baud(), Baud::B500000);
}

#[test]
fn a_late_caller_delays_scans_but_does_not_cost_them() {
    let settings = DeviceSettings {
        baud: Baud::B500000,
        mode: OperatingMode::StreamAll,
        variant: Variant::FOV180_RES1,
        ..DeviceSettings::default()
    };
    let mut device = Device::new(settings, DeviceTiming::default(), 0.0);
    let mut out = Vec::new();
    let mut t = 0.0;
    for k in 0..40u64 {
        // A 372-byte telegram takes 7.44 ms of the 13.32 ms turn. The caller
        // looks every 0.5 ms, but every fifth scan it sleeps 10 ms: the
        // emulated line stalls, and the telegram ends after the next scan.
        let end = (k + 1) as f64 * scan::MIRROR_TURN_S;
        while t + 5e-4 < end {
            t += if k % 5 == 1 && (end - t - scan::MIRROR_TURN_S).abs() < 0.25e-3 {
                10e-3
            } else {
                5e-4
            };
            device.transmit(t, &mut out);
        }
        device.mirror_turn(end, &room_scan(Variant::FOV180_RES1, k), 0);
    }
    for _ in 0..200 {
        t += 5e-4;
        device.transmit(t, &mut out);
    }
    assert_eq!(device.counters().scans_dropped, 0);
    assert_eq!(b0_telegrams(&out).len(), 40);
}

/// The measured-value replies (B0, B6, B7, BF) in `bytes`.
fn stream_telegrams(bytes: &[u8]) -> Vec<Reply> {
    let mut decoder = Decoder::new(0x80);
    decoder.push(bytes);
    decoder
        .drain()
        .filter_map(|e| match e {
            Event::Telegram(t) => Some(Response::parse(&t.payload).unwrap().reply),
            _ => None,
        })
        .filter(|reply| reply.measured_values().is_some())
        .collect()
}

/// The A0 frames of LMS200.md: accepted (00) and refused (01).
const A0_OK: &str = "02 80 03 00 A0 00 10 16 0A";

#[test]
fn mean_and_subrange_modes_are_acknowledged_or_refused_byte_for_byte() {
    let mut host = Host::new(DeviceSettings::default());
    let refused = Response::ok(Reply::Mode { accepted: false })
        .telegram(0)
        .to_bytes()
        .unwrap();
    let answers = [hex(A0_OK), refused, hex("02 80 02 00 92 10 7F 33")];
    let (ok, no, not_allowed) = (0, 1, 2);
    let mean_10 = OperatingMode::StreamMean { scans: 10 };
    let whole = OperatingMode::StreamSubrange {
        first: 1,
        last: 361,
    };
    let one = OperatingMode::StreamMeanSubrange {
        scans: 250,
        first: 5,
        last: 5,
    };
    // (parameters after 0x20, the answer after the ACK, the mode afterwards)
    let cases = [
        // 0x26 NN: NN from 2 to 250.
        ("26 0A", ok, mean_10),
        ("26 01", no, mean_10),
        ("26 FB", no, mean_10),
        // 0x27: 1 ≤ SS ≤ EE ≤ 361 at 180°/0.5°.
        ("27 00 00 05 00", no, mean_10),
        ("27 06 00 05 00", no, mean_10),
        ("27 01 00 6A 01", no, mean_10),
        ("27 01 00 69 01", ok, whole),
        // 0x28 NN SS SS EE EE: both checks.
        ("28 01 01 00 05 00", no, whole),
        ("28 FA 05 00 05 00", ok, one),
        // Too few or too many parameter bytes: not a request at all.
        ("26", not_allowed, one),
        ("27 01 00 05", not_allowed, one),
        ("26 0A 00", not_allowed, one),
    ];
    for (params, answer, mode) in cases {
        let payload = [vec![0x20], hex(params)].concat();
        host.send(&Telegram::new(0, payload).to_bytes().unwrap());
        host.wait(0.1);
        let want = [&[0x06][..], &answers[answer]].concat();
        assert_eq!(host.take(), want, "20 {params}");
        assert_eq!(host.device.mode(), mode, "20 {params}");
        // The status reply's operating-mode byte (offset 8) says so.
        let fields = host.device.status_report().fields();
        assert_eq!(fields.operating_mode, mode.code());
    }
}

fn streaming_device(mode: OperatingMode, baud: Baud) -> Host {
    let mut host = Host::new(DeviceSettings {
        baud,
        ..DeviceSettings::default()
    });
    let ack = host.exchange(&Request::mode(mode), 0.05);
    assert_eq!(ack_then(&ack).reply, Reply::Mode { accepted: true });
    host
}

#[test]
fn a_mean_stream_sends_the_mean_of_every_nn_scans() {
    // Scan k's value i reads 1000 + i + 10 k mm: the mean of scans 4 n to
    // 4 n + 3 is 1000 + i + 40 n + 15.
    let mut host = streaming_device(OperatingMode::StreamMean { scans: 4 }, Baud::B500000);
    run_mirror(&mut host, 12);
    host.wait(0.02);
    let sent = stream_telegrams(&host.take());
    assert_eq!(sent.len(), 3, "one telegram per 4 scans");
    for (n, reply) in sent.iter().enumerate() {
        let Reply::MeanValues { scans: 4, values } = reply else {
            panic!("not a B6 of 4 scans: {reply:?}");
        };
        assert_eq!(values.partial, None);
        assert_eq!(values.units, Units::Mm);
        let want: Vec<u16> = (0..361).map(|i| 1000 + i + 40 * n as u16 + 15).collect();
        assert_eq!(values.words, want, "mean {n}");
    }
}

#[test]
fn a_subrange_stream_sends_values_ss_to_ee_of_every_scan() {
    let mode = OperatingMode::StreamSubrange {
        first: 11,
        last: 30,
    };
    let mut host = streaming_device(mode, Baud::B500000);
    run_mirror(&mut host, 5);
    host.wait(0.02);
    let sent = stream_telegrams(&host.take());
    assert_eq!(sent.len(), 5);
    for (k, reply) in sent.iter().enumerate() {
        let Reply::SubrangeValues {
            first: 11,
            last: 30,
            values,
        } = reply
        else {
            panic!("not a B7 of 11..30: {reply:?}");
        };
        // Value n (1-based) is index n − 1: 1000 + (n − 1) + 10 k.
        let want: Vec<u16> = (10..30).map(|i| 1000 + i + 10 * k as u16).collect();
        assert_eq!(values.words, want, "scan {k}");
        assert_eq!(
            values.count_word(),
            0x4000 | 20,
            "20 values in mm, no partial bits"
        );
    }
}

#[test]
fn a_mean_subrange_stream_averages_only_its_values() {
    let mode = OperatingMode::StreamMeanSubrange {
        scans: 3,
        first: 361,
        last: 361,
    };
    let mut host = streaming_device(mode, Baud::B500000);
    run_mirror(&mut host, 6);
    host.wait(0.02);
    let sent = stream_telegrams(&host.take());
    // Scans 0–2 and 3–5 of value 361 (index 360): 1360 + 10 (3 n + 1).
    let means: Vec<Vec<u16>> = sent
        .iter()
        .map(|reply| match reply {
            Reply::MeanSubrangeValues {
                scans: 3,
                first: 361,
                last: 361,
                values,
            } => values.words.clone(),
            other => panic!("not a BF: {other:?}"),
        })
        .collect();
    assert_eq!(means, [vec![1370], vec![1400]]);
}

#[test]
fn a_short_subrange_fits_every_scan_at_38400_where_the_whole_scan_does_not() {
    // 20 values: 54 bytes, 14 ms at 38400 Bd, within the 26.64 ms of a scan.
    let short = OperatingMode::StreamSubrange { first: 1, last: 20 };
    let mut host = streaming_device(short, Baud::B38400);
    run_mirror(&mut host, 16);
    host.wait(0.1);
    assert_eq!(stream_telegrams(&host.take()).len(), 16);
    assert_eq!(host.device.counters().scans_dropped, 0);
    // All 361 values take as long as a B0: every eighth scan goes out.
    let whole = OperatingMode::StreamSubrange {
        first: 1,
        last: 361,
    };
    let mut host = streaming_device(whole, Baud::B38400);
    run_mirror(&mut host, 16);
    host.wait(0.3);
    assert_eq!(stream_telegrams(&host.take()).len(), 2);
    assert_eq!(host.device.counters().scans_dropped, 14);
}

#[test]
fn a_variant_that_leaves_the_subrange_beyond_the_scan_ends_the_stream() {
    let mode = OperatingMode::StreamSubrange {
        first: 150,
        last: 361,
    };
    let mut host = streaming_device(mode, Baud::B500000);
    let reply = ack_then(&host.exchange(&Request::set_variant(Variant::FOV100_RES1), 0.05));
    assert!(matches!(reply.reply, Reply::Variant { accepted: true, .. }));
    assert_eq!(host.device.mode(), OperatingMode::OnRequest);
    run_mirror(&mut host, 3);
    host.wait(0.02);
    assert!(stream_telegrams(&host.take()).is_empty());
}

#[test]
fn a_mean_subrange_too_long_to_frame_is_refused() {
    // With real-time indices a BF of all 401 values at 100°/0.25° would
    // carry 1 + 5 + 2 + 802 + 2 + 1 = 813 bytes, one more than the limit.
    let mut config = Config::default();
    config.set_real_time_indices(true);
    let mut host = Host::new(DeviceSettings {
        variant: Variant::FOV100_RES025,
        config,
        ..DeviceSettings::default()
    });
    let all = OperatingMode::StreamMeanSubrange {
        scans: 2,
        first: 1,
        last: 401,
    };
    let reply = ack_then(&host.exchange(&Request::mode(all), 0.1)).reply;
    assert_eq!(reply, Reply::Mode { accepted: false });
    let but_one = OperatingMode::StreamMeanSubrange {
        scans: 2,
        first: 1,
        last: 400,
    };
    let reply = ack_then(&host.exchange(&Request::mode(but_one), 0.1)).reply;
    assert_eq!(reply, Reply::Mode { accepted: true });
    // Every other stream of all 401 values fits.
    for mode in [
        OperatingMode::StreamMean { scans: 2 },
        OperatingMode::StreamSubrange {
            first: 1,
            last: 401,
        },
    ] {
        let reply = ack_then(&host.exchange(&Request::mode(mode), 0.1)).reply;
        assert_eq!(reply, Reply::Mode { accepted: true }, "{mode}");
    }
}
