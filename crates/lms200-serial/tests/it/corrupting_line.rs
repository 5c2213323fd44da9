//! The driver against a device whose line corrupts some of its scan
//! telegrams: every scan the driver delivers must be one that was sent
//! intact, and no corrupted telegram may yield a scan.
//!
//! A proxy sits between the driver's pseudo-terminal and the virtual
//! device's. It follows the driver's line rate, passes the host's bytes
//! through, frames the device's replies, and damages every third scan
//! telegram: one flipped bit, one dropped byte, or a cut-off end.

use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use lms200::{Baud, DeviceSettings, OperatingMode, Reply, Response, Telegram};
use lms200_serial::{DriverOptions, HostTiming, Lms200, RoomSource, VirtualOptions, spawn};
use scan::{Scan, ScanSource, Units, Variant};
use serialport::{SerialPort, TTYPort};

#[derive(Default)]
struct Sent {
    intact: Vec<Vec<u16>>,
    damaged: Vec<Vec<u16>>,
}

fn words_of(frame: &[u8]) -> Option<Vec<u16>> {
    match Response::parse_frame(frame).ok()?.reply {
        Reply::MeasuredValues(v) => Some(v.words),
        _ => None,
    }
}

/// Takes the next unit off the front of `buf`: a whole telegram with a good
/// CRC, or one byte of anything else (ACK, NAK, garbage at a wrong rate).
/// `stale` gives up waiting for the rest of a candidate.
fn next_unit(buf: &mut Vec<u8>, stale: bool) -> Option<Vec<u8>> {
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
            } else if stale {
                one(buf)
            } else {
                None
            }
        }
        [0x02] | [0x02, 0x80] | [0x02, 0x80, _] if !stale => None,
        _ => one(buf),
    }
}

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

fn proxy(mut host: TTYPort, mut device: TTYPort, stop: Arc<AtomicBool>, sent: Arc<Mutex<Sent>>) {
    let mut rate = 0;
    let mut from_device = Vec::new();
    let mut buf = [0u8; 4096];
    let mut scans = 0usize;
    let mut last_byte = Instant::now();
    host.set_timeout(Duration::from_millis(1)).unwrap();
    device.set_timeout(Duration::from_millis(1)).unwrap();
    while !stop.load(Ordering::Relaxed) {
        // The host side's master sees the rate the driver set.
        let changed = host.baud_rate().ok().filter(|&r| r != rate);
        if let Some(r) = changed.filter(|&r| device.set_baud_rate(r).is_ok()) {
            rate = r;
        }
        if let Ok(n) = host.read(&mut buf) {
            let _ = device.write_all(&buf[..n]);
        }
        // A device pauses at most 14 ms inside a telegram.
        if let Ok(n) = device.read(&mut buf) {
            from_device.extend_from_slice(&buf[..n]);
            last_byte = Instant::now();
        }
        let stale = last_byte.elapsed() > Duration::from_millis(20);
        while let Some(mut unit) = next_unit(&mut from_device, stale) {
            if unit.len() > 6 && unit[4] == 0xB0 {
                let words = words_of(&unit).expect("the device sends good telegrams");
                scans += 1;
                let mut sent = sent.lock().unwrap();
                if scans.is_multiple_of(3) {
                    damage(&mut unit, scans / 3);
                    assert!(Telegram::parse(&unit).is_err());
                    sent.damaged.push(words);
                } else {
                    sent.intact.push(words);
                }
            }
            let _ = host.write_all(&unit);
        }
    }
}

#[test]
fn no_damaged_telegram_yields_a_scan() {
    let options = VirtualOptions {
        settings: DeviceSettings {
            baud: Baud::B38400,
            mode: OperatingMode::StreamAll,
            ..DeviceSettings::default()
        },
        ..VirtualOptions::default()
    };
    let device = spawn(
        RoomSource::new(5, Variant::FOV180_RES05, Units::Mm),
        options,
    )
    .unwrap();
    let device_side = serialport::new(device.path().to_str().unwrap(), 38_400)
        .open_native()
        .unwrap();
    let (host_master, host_slave) = TTYPort::pair().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let sent = Arc::new(Mutex::new(Sent::default()));
    let thread = {
        let (stop, sent) = (Arc::clone(&stop), Arc::clone(&sent));
        std::thread::spawn(move || proxy(host_master, device_side, stop, sent))
    };
    let path = host_slave.name().unwrap();
    let mut lms = Lms200::from_port(
        Box::new(host_slave),
        &path,
        DriverOptions {
            session_baud: Some(Baud::B500000),
            timing: HostTiming {
                probe_window_s: 0.3,
                baud_settle_s: 0.1,
                ..HostTiming::default()
            },
            ..DriverOptions::default()
        },
    )
    .unwrap();
    assert_eq!(lms.baud(), Baud::B500000);
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mut delivered = Vec::new();
    for _ in 0..20 {
        lms.next_scan(&mut scan).unwrap();
        let words: Vec<u16> = scan
            .beams
            .iter()
            .map(|b| lms200::MeasuringMode::DEFAULT.encode(Units::Mm, b.reading))
            .collect();
        delivered.push(words);
    }
    let stats = lms.stats();
    drop(lms);
    stop.store(true, Ordering::Relaxed);
    thread.join().unwrap();
    let sent = sent.lock().unwrap();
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
    assert!(stats.decoder.bad_crcs + stats.decoder.truncated + stats.decoder.implausible > 0);
}
