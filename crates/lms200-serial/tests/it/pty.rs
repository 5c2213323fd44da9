//! The driver and the virtual device end to end over pseudo-terminals: what
//! needs a real terminal (opening it, switching its rate through termios,
//! the virtual device's pacing, a line that goes away). The host's logic
//! (probing, set-up, retries, timeouts, corruption, numbering, queries) is
//! tested in simulated time in `lms200`'s `tests/host.rs`.
//!
//! Scans are checked against the room the device serves, computed
//! independently here: the scans the driver delivers must equal the room's
//! scans quantised to the configured units.

use std::io::Read;
use std::time::{Duration, Instant};

use lms200::{Baud, DeviceSettings, MeasuringMode, OperatingMode, Request};
use lms200_serial::{
    BaudChoice, DriverError, DriverOptions, HostTiming, Lms200, RoomSource, StreamKind,
    VirtualOptions, spawn,
};
use scan::{Reading, Scan, ScanSource, Units, Variant};

const SEED: u64 = 42;

fn device_at(baud: Baud, mode: OperatingMode) -> lms200_serial::RunningDevice {
    let options = VirtualOptions {
        settings: DeviceSettings {
            baud,
            mode,
            ..DeviceSettings::default()
        },
        ..VirtualOptions::default()
    };
    spawn(
        RoomSource::new(SEED, Variant::FOV180_RES05, Units::Mm),
        options,
    )
    .unwrap()
}

fn open(device: &lms200_serial::RunningDevice, options: DriverOptions) -> Lms200 {
    Lms200::open(device.path().to_str().unwrap(), options).unwrap()
}

/// The room's scan `index`, as the device must send it: ranges quantised
/// to `units` (no echo beyond them).
fn expected(index: u64, variant: Variant, units: Units) -> Vec<Reading> {
    let room = RoomSource::new(SEED, variant, units);
    let mut scan = Scan::with_variant(variant, units);
    room.scan(index, variant, units, 0.0, &mut scan);
    let mode = MeasuringMode::DEFAULT;
    scan.beams
        .iter()
        .map(|b| match b.reading {
            Reading::Range(r) => mode.code_of(units, r).map_or(Reading::NoEcho, |c| {
                Reading::Range(f64::from(c) / units.steps_per_m())
            }),
            other => other,
        })
        .collect()
}

/// Finds the room scan a delivered scan is, searching `near` and the
/// 256-scan wraps of a one-byte index; checks angles and beam times.
fn matches_room(scan: &Scan, near: u64) -> Option<u64> {
    let v = scan.variant;
    for (i, beam) in scan.beams.iter().enumerate() {
        assert!((beam.angle_rad - v.angle_rad(i)).abs() < 1e-12);
        assert!((beam.t_s - scan.t_s - v.beam_time_offset_s(i)).abs() < 1e-9);
    }
    let readings: Vec<Reading> = scan.beams.iter().map(|b| b.reading).collect();
    (0..8)
        .map(|wrap| near + 256 * wrap)
        .find(|&k| expected(k, v, scan.units) == readings)
}

fn quick_timing() -> HostTiming {
    HostTiming {
        probe_window_s: 0.3,
        baud_settle_s: 0.1,
        ..HostTiming::default()
    }
}

#[test]
fn the_driver_switches_the_terminal_to_500_kbd_and_delivers_the_rooms_scans() {
    let device = device_at(Baud::B9600, OperatingMode::OnRequest);
    let mut lms = open(
        &device,
        DriverOptions {
            session_baud: Some(Baud::B500000),
            real_time_indices: Some(true),
            timing: quick_timing(),
            ..DriverOptions::default()
        },
    );
    assert_eq!(lms.baud(), Baud::B500000);
    assert_eq!(device.snapshot().unwrap().baud, Baud::B500000);
    // The queries go through the terminal at the new rate.
    assert_eq!(lms.status().unwrap().baud(), Some(Baud::B500000));
    assert_eq!(lms.device_type().unwrap(), "LMS200;30106");
    assert!(lms.errors().unwrap().is_empty());
    assert!(lms.read_config().unwrap().real_time_indices());
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mut previous: Option<Scan> = None;
    for _ in 0..15 {
        lms.next_scan(&mut scan).unwrap();
        assert_eq!(scan.beams.len(), 361);
        let k = matches_room(&scan, scan.index).expect("the room's scan with this index");
        assert_eq!(k % 256, scan.index % 256);
        if let Some(p) = &previous {
            assert!(scan.index > p.index);
            // Start times grow by whole scan periods, give or take the
            // host's read jitter.
            assert!(scan.t_s > p.t_s);
        }
        previous = Some(scan.clone());
    }
    let stats = lms.stats();
    assert_eq!(stats.scans, 15);
    assert_eq!(stats.rejected, 0);
}

#[test]
fn a_subrange_streams_through_the_virtual_device() {
    let device = device_at(Baud::B500000, OperatingMode::OnRequest);
    // Values 181 to 201 of 180°/0.5°: 90° to 100°.
    let mut lms = open(
        &device,
        DriverOptions {
            baud: BaudChoice::Fixed(Baud::B500000),
            real_time_indices: Some(true),
            stream: StreamKind::Subrange {
                first: 181,
                last: 201,
            },
            timing: quick_timing(),
            ..DriverOptions::default()
        },
    );
    let v = Variant::FOV180_RES05;
    let mut scan = Scan::with_variant(v, Units::Mm);
    let mut previous: Option<u64> = None;
    for _ in 0..5 {
        lms.next_scan(&mut scan).unwrap();
        assert_eq!(scan.beams.len(), 21);
        for (j, beam) in scan.beams.iter().enumerate() {
            assert!((beam.angle_rad - v.angle_rad(180 + j)).abs() < 1e-12);
            assert!((beam.t_s - scan.t_s - v.beam_time_offset_s(180 + j)).abs() < 1e-9);
        }
        assert!((scan.beams[0].angle_rad - 90f64.to_radians()).abs() < 1e-12);
        let readings: Vec<Reading> = scan.beams.iter().map(|b| b.reading).collect();
        let k = (0..8)
            .map(|wrap| scan.index + 256 * wrap)
            .find(|&k| expected(k, v, Units::Mm)[180..201] == readings[..]);
        assert!(
            k.is_some(),
            "values 181 to 201 of the room's scan {}",
            scan.index
        );
        if let Some(p) = previous {
            assert!(scan.index > p);
        }
        previous = Some(scan.index);
    }
    assert_eq!(
        device.snapshot().unwrap().mode,
        OperatingMode::StreamSubrange {
            first: 181,
            last: 201
        }
    );
    assert_eq!(lms.stats().rejected, 0);
}

#[test]
fn the_stream_does_not_outrun_the_line() {
    let device = device_at(Baud::B38400, OperatingMode::OnRequest);
    let path = device.path().to_str().unwrap().to_string();
    let mut port = serialport::new(&path, 38_400)
        .timeout(Duration::from_millis(50))
        .open()
        .unwrap();
    port.write_all(&Request::mode(OperatingMode::StreamAll).to_bytes().unwrap())
        .unwrap();
    let mut buf = [0u8; 4096];
    let mut first: Option<Instant> = None;
    let mut bytes = 0usize;
    let until = Instant::now() + Duration::from_millis(1500);
    while Instant::now() < until {
        if let Ok(n) = port.read(&mut buf) {
            if first.is_none() {
                first = Some(Instant::now());
                // The bytes of this first read count as the start.
                continue;
            }
            bytes += n;
        }
    }
    let elapsed = first.unwrap().elapsed().as_secs_f64();
    // 38400 Bd carries 3840 bytes a second; allow a few milliseconds of
    // bunching by the operating system, never more.
    let most = 3840.0 * elapsed + 3840.0 * 0.01;
    assert!(bytes as f64 <= most, "{bytes} bytes in {elapsed:.3} s");
    assert!(bytes > 1000, "the stream flowed: {bytes} bytes");
}

#[test]
fn a_vanished_device_is_a_typed_error() {
    let device = device_at(Baud::B500000, OperatingMode::OnRequest);
    let mut lms = open(
        &device,
        DriverOptions {
            baud: BaudChoice::Fixed(Baud::B500000),
            timing: quick_timing(),
            ..DriverOptions::default()
        },
    );
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    lms.next_scan(&mut scan).unwrap();
    device.stop().unwrap();
    let mut failure = None;
    for _ in 0..100 {
        if let Err(e) = lms.next_scan(&mut scan) {
            failure = Some(e);
            break;
        }
    }
    match failure {
        Some(DriverError::Disconnected { .. } | DriverError::Timeout { .. }) => {}
        other => panic!("expected the line to be gone, got {other:?}"),
    }
}
