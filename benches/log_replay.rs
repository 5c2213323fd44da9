//! Scans per second replayed from logs: the ACES excerpt of the Radish
//! corpus (300 FLASER scans of 180 beams, gzipped CARMEN text,
//! `crates/carmen/tests/data/`), and a ROS 2 bag (`data/ros2_drive_bag`,
//! written by `tests/data/write_ros2_bag.py`: 37 LaserScans of 181 beams
//! in CDR, posed by /tf, zstd chunks), each read alone and read and mapped
//! into a whole map (16 m window of 5 cm cells, every cell kept), as
//! `cowcatcher replay LOG --extent whole` does.
//!
//! `cargo bench -p benches --bench log_replay`

use std::hint::black_box;
use std::path::{Path, PathBuf};

use carmen::{CARMEN_UNITS, CarmenLog};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use map::{MapConfig, Mapper};
use ros2bag::{BagOptions, Ros2Bag};
use scan::{Mount, Scan, ScanSource, Variant};

fn excerpt() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/carmen/tests/data/aces-excerpt.log.gz")
}

fn bag() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/ros2_drive_bag")
}

/// Hands every scan of `source` to `each`; how many.
fn drain(mut source: impl ScanSource, mut each: impl FnMut(&Scan)) -> u64 {
    let mut scan = Scan::with_variant(Variant::FOV180_RES1, CARMEN_UNITS);
    let mut scans = 0;
    while source.next_scan(&mut scan).expect("the log reads") {
        each(&scan);
        scans += 1;
    }
    scans
}

/// Reads every scan of the excerpt, handing each to `each`; how many.
fn read_all(each: impl FnMut(&Scan)) -> u64 {
    drain(CarmenLog::open(excerpt()).expect("the excerpt opens"), each)
}

/// Reads every scan of the bag, handing each to `each`; how many.
/// A fresh mapper for a laser on `mount`, keeping the whole map, fed
/// every scan `read` gives; the map's census.
fn map_whole(mount: Mount, read: impl FnOnce(&mut dyn FnMut(&Scan)) -> u64) -> map::Census {
    let mut mapper = Mapper::new(MapConfig::default(), mount).expect("default map");
    mapper.keep_whole_map();
    read(&mut |scan| {
        black_box(mapper.integrate(scan));
    });
    mapper.grid().census()
}

fn read_bag(each: impl FnMut(&Scan)) -> u64 {
    let bag = Ros2Bag::open(bag(), &BagOptions::default()).expect("the bag opens");
    drain(bag, each)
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
        b.iter(|| black_box(map_whole(mount, |each| read_all(each))));
    });
    let scans = read_bag(|_| {});
    group.throughput(Throughput::Elements(scans));
    group.bench_function("ros2_bag_read", |b| {
        b.iter(|| {
            black_box(read_bag(|scan| {
                black_box(scan);
            }))
        });
    });
    let bag_mount = Ros2Bag::open(bag(), &BagOptions::default())
        .expect("the bag opens")
        .mount()
        .expect("the bag's /tf_static mount");
    group.bench_function("ros2_bag_read_and_map_whole", |b| {
        b.iter(|| black_box(map_whole(bag_mount, |each| read_bag(each))));
    });
    group.finish();
}

criterion_group!(benches, log_replay);
criterion_main!(benches);
