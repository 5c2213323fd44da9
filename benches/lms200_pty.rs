//! Scans per second the driver receives from the virtual LMS 200 over a
//! pseudo-terminal at 500 kBd, with the device pacing its bytes at the line
//! rate and its scans at the mirror's rate (75 Hz at 1°, 37.5 Hz at 0.5°).
//! Real-time indices show whether any scan was lost; the count is printed.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use lms200::{Baud, DeviceSettings};
use lms200_serial::{BaudChoice, DriverOptions, Lms200, RoomSource, VirtualOptions, spawn};
use scan::{Scan, ScanSource, Units, Variant};

const SCANS: u64 = 30;

fn over_pty(c: &mut Criterion) {
    let mut group = c.benchmark_group("lms200_pty_500k");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(12));
    group.throughput(Throughput::Elements(SCANS));
    for variant in [Variant::FOV180_RES1, Variant::FOV180_RES05] {
        let options = VirtualOptions {
            settings: DeviceSettings {
                baud: Baud::B500000,
                variant,
                ..DeviceSettings::default()
            },
            ..VirtualOptions::default()
        };
        let device = spawn(RoomSource::new(1, variant, Units::Mm), options).unwrap();
        let mut lms = Lms200::open(
            device.path().to_str().unwrap(),
            DriverOptions {
                baud: BaudChoice::Fixed(Baud::B500000),
                real_time_indices: Some(true),
                ..DriverOptions::default()
            },
        )
        .unwrap();
        let mut scan = Scan::with_variant(variant, Units::Mm);
        lms.next_scan(&mut scan).unwrap();
        let first = scan.index;
        let mut delivered = 1;
        group.bench_function(variant.to_string().replace('/', "_"), |b| {
            b.iter(|| {
                for _ in 0..SCANS {
                    lms.next_scan(&mut scan).unwrap();
                    delivered += 1;
                }
                black_box(scan.index)
            });
        });
        let measured = scan.index - first + 1;
        let line = device
            .snapshot()
            .map(|s| s.counters.scans_dropped)
            .unwrap_or(0);
        let stats = lms.stats();
        eprintln!(
            "{variant}: {delivered} scans delivered of {measured} measured ({} lost: {line} dropped by the device for a busy line, {} telegrams rejected, {} bad CRCs, {} truncated)",
            measured - delivered,
            stats.rejected,
            stats.decoder.bad_crcs,
            stats.decoder.truncated,
        );
        drop(lms);
        device.stop().unwrap();
    }
    group.finish();
}

criterion_group!(benches, over_pty);
criterion_main!(benches);
