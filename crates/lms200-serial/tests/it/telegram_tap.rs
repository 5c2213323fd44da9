//! The driver's telegram tap over a pseudo-terminal: every telegram it
//! hands over is a whole frame with a good CRC, in the order received, and
//! every scan delivered is in one of the tapped measured-value telegrams
//! (decoded here by hand, from SICK's telegram listing).

use std::sync::mpsc;

use lms200::{Baud, DeviceSettings, Telegram};
use lms200_serial::{
    BaudChoice, DriverOptions, HostTiming, Lms200, RoomSource, VirtualOptions, spawn,
};
use scan::{Reading, Scan, ScanSource, Units, Variant};

/// The value words of a B0 reply by hand: STX, address, length (2), 0xB0,
/// count word (2: bits 0–9 the count), the words, status, CRC (2).
fn words(frame: &[u8]) -> Option<Vec<u16>> {
    if frame.get(4) != Some(&0xB0) {
        return None;
    }
    let count = usize::from(u16::from_le_bytes([frame[5], frame[6]]) & 0x03FF);
    let values = frame.get(7..7 + 2 * count)?;
    Some(
        values
            .chunks_exact(2)
            .map(|w| u16::from_le_bytes([w[0], w[1]]))
            .collect(),
    )
}

/// True when the scan's readings are the words' mm distances (the low 13
/// bits; 0x1FF7 and up are no echo, dazzled or invalid).
fn scan_is_words(scan: &Scan, words: &[u16]) -> bool {
    scan.beams.len() == words.len()
        && scan.beams.iter().zip(words).all(|(b, &w)| {
            let code = w & 0x1FFF;
            match b.reading {
                Reading::Range(r) => code < 0x1FF7 && (r * 1000.0).round() == f64::from(code),
                _ => code >= 0x1FF7,
            }
        })
}

#[test]
fn every_telegram_received_is_tapped_whole_and_in_order() {
    let options = VirtualOptions {
        settings: DeviceSettings {
            baud: Baud::B500000,
            ..DeviceSettings::default()
        },
        ..VirtualOptions::default()
    };
    let device = spawn(
        RoomSource::new(5, Variant::FOV180_RES05, Units::Mm),
        options,
    )
    .unwrap();
    let (tx, rx) = mpsc::channel();
    let tap = Box::new(move |t: f64, bytes: &[u8]| {
        let _ = tx.send((t, bytes.to_vec()));
    });
    let driver_options = DriverOptions {
        baud: BaudChoice::Fixed(Baud::B500000),
        timing: HostTiming {
            probe_window_s: 0.3,
            ..HostTiming::default()
        },
        ..DriverOptions::default()
    };
    let path = device.path().to_str().unwrap();
    let mut lms = Lms200::open_tapped(path, driver_options, Some(tap)).unwrap();
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mut scans = Vec::new();
    for _ in 0..3 {
        assert!(lms.next_scan(&mut scan).unwrap());
        scans.push(scan.clone());
    }
    drop(lms);
    let tapped: Vec<(f64, Vec<u8>)> = rx.try_iter().collect();

    // The probe's answer came first: the driver asked for the status (0x31)
    // and the device answered 0xB1, before any scan.
    let first_b0 = tapped.iter().position(|(_, f)| f[4] == 0xB0).unwrap();
    assert!(tapped[..first_b0].iter().any(|(_, f)| f[4] == 0xB1));
    for pair in tapped.windows(2) {
        assert!(pair[0].0 <= pair[1].0, "receive times never go back");
    }
    for (t, frame) in &tapped {
        assert!(*t >= 0.0);
        assert_eq!(frame[0], 0x02, "STX");
        assert_eq!(frame[1], 0x80, "from the default device");
        assert!(Telegram::parse(frame).is_ok(), "a whole frame, CRC good");
    }
    let measured: Vec<Vec<u16>> = tapped.iter().filter_map(|(_, f)| words(f)).collect();
    for scan in &scans {
        assert!(
            measured.iter().any(|w| scan_is_words(scan, w)),
            "scan {} is one of the tapped telegrams",
            scan.index
        );
    }
}
