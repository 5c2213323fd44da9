//! The sans-IO host against the device model over the simulated line, in
//! simulated time (nothing sleeps): the CPU cost of finding a device a
//! previous host left at 500 kBd and setting it up, and of streaming
//! 180°/0.5° scans from it.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use lms200::{Baud, DeviceSettings, DeviceTiming, HostOptions, SimLine};
use lms200_serial::RoomSource;
use scan::{Scan, Units, Variant};

const SCANS: u64 = 100;

fn line() -> SimLine<RoomSource> {
    let settings = DeviceSettings {
        baud: Baud::B500000,
        ..DeviceSettings::default()
    };
    SimLine::new(
        HostOptions::default(),
        settings,
        DeviceTiming::default(),
        RoomSource::new(1, Variant::FOV180_RES05, Units::Mm),
    )
}

fn host(c: &mut Criterion) {
    let mut group = c.benchmark_group("lms200_host");
    group.bench_function("probe_and_set_up_at_500k", |b| {
        b.iter_batched(
            line,
            |mut line| {
                line.connect().unwrap();
                black_box(line.now())
            },
            BatchSize::SmallInput,
        );
    });
    group.throughput(Throughput::Elements(SCANS));
    group.bench_function("stream_100_scans", |b| {
        b.iter_batched(
            || {
                let mut line = line();
                line.connect().unwrap();
                (line, Scan::with_variant(Variant::FOV180_RES05, Units::Mm))
            },
            |(mut line, mut scan)| {
                for _ in 0..SCANS {
                    line.next_scan(&mut scan).unwrap();
                }
                black_box(scan.index)
            },
            BatchSize::SmallInput,
        );
    });
    group.finish();
}

criterion_group!(benches, host);
criterion_main!(benches);
