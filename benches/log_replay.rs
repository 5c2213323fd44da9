//! Scans per second replayed from a real log: the ACES excerpt of the
//! Radish corpus (300 FLASER scans of 180 beams, gzipped CARMEN text,
//! `crates/carmen/tests/data/`), read alone and read and mapped into a
//! whole map (level at 0.30 m, 16 m window of 5 cm cells, every cell kept),
//! as `cowcatcher replay LOG --extent whole` does.
//!
//! `cargo bench -p benches --bench log_replay`

use std::hint::black_box;
use std::path::{Path, PathBuf};

use carmen::{CARMEN_UNITS, CarmenLog};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use map::{MapConfig, Mapper};
use scan::{Mount, Scan, ScanSource, Variant};

fn excerpt() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/carmen/tests/data/aces-excerpt.log.gz")
}

/// Reads every scan of the excerpt, handing each to `each`; how many.
fn read_all(mut each: impl FnMut(&Scan)) -> u64 {
    let mut log = CarmenLog::open(excerpt()).expect("the excerpt opens");
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, CARMEN_UNITS);
    let mut scans = 0;
    while log.next_scan(&mut scan).expect("the excerpt reads") {
        each(&scan);
        scans += 1;
    }
    scans
}

fn log_replay(c: &mut Criterion) {
    let scans = read_all(|_| {});
    let mut group = c.benchmark_group("log_replay");
    group.throughput(Throughput::Elements(scans));
    group.sample_size(20);
    group.bench_function("carmen_aces_read", |b| {
        b.iter(|| {
            black_box(read_all(|scan| {
                black_box(scan);
            }))
        });
    });
    let mount = Mount::from_tilt_height_deg(0.0, 0.30).expect("a level mount");
    group.bench_function("carmen_aces_read_and_map_whole", |b| {
        b.iter(|| {
            let mut mapper = Mapper::new(MapConfig::default(), mount).expect("default map");
            mapper.keep_whole_map();
            read_all(|scan| {
                black_box(mapper.integrate(scan));
            });
            black_box(mapper.grid().census())
        });
    });
    group.finish();
}

criterion_group!(benches, log_replay);
criterion_main!(benches);
