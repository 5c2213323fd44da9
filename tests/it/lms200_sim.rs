//! The virtual LMS 200 serving the simulator driving a bundled scenario,
//! read over a pseudo-terminal by the host driver: every scan the driver
//! delivers is one of the simulator's scans, value for value, in order.

use std::path::Path;

use lms200::{Baud, DeviceSettings, OperatingMode};
use lms200_serial::{DriverOptions, HostTiming, Lms200, VirtualOptions, spawn};
use scan::{Reading, Scan, ScanSource, Units, Variant};
use scenario::{Scenario, ScenarioStream};

fn hallway() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/nist_hallway.toml");
    Scenario::load(&path).unwrap()
}

/// The simulator's first `n` scans, as readings.
fn simulated(n: usize) -> Vec<Vec<Reading>> {
    let mut stream = ScenarioStream::new(&hallway(), Variant::FOV180_RES05, Units::Mm).unwrap();
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    (0..n)
        .map(|_| {
            assert!(stream.next_scan(&mut scan).unwrap());
            scan.beams.iter().map(|b| b.reading).collect()
        })
        .collect()
}

#[test]
fn the_driver_delivers_the_simulators_scans_through_the_virtual_device() {
    let stream = ScenarioStream::new(&hallway(), Variant::FOV180_RES05, Units::Mm).unwrap();
    let options = VirtualOptions {
        settings: DeviceSettings {
            baud: Baud::B38400,
            mode: OperatingMode::StreamAll,
            ..DeviceSettings::default()
        },
        ..VirtualOptions::default()
    };
    let device = spawn(stream, options).unwrap();
    // A host finds the device left streaming at 38400, moves it to 500 kBd.
    let mut lms = Lms200::open(
        device.path().to_str().unwrap(),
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
    let expected = simulated(2000);
    let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
    let mut last: Option<usize> = None;
    for _ in 0..12 {
        lms.next_scan(&mut scan).unwrap();
        let readings: Vec<Reading> = scan.beams.iter().map(|b| b.reading).collect();
        let from = last.map_or(0, |k| k + 1);
        let k = (from..expected.len())
            .find(|&k| expected[k] == readings)
            .unwrap_or_else(|| {
                panic!("a delivered scan after {last:?} is none of the simulator's")
            });
        last = Some(k);
        // The hallway is in view: most beams return.
        assert!(
            readings
                .iter()
                .filter(|r| matches!(r, Reading::Range(_)))
                .count()
                > 300
        );
    }
    assert_eq!(lms.stats().rejected, 0);
}
