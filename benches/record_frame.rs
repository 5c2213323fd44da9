//! What recording costs the run's thread, and what the writer sustains: an
//! LMS 200 at 180°/0.5° (361 beams every 26.64 ms) driving down the
//! analytic hallway, mapped into the default 320 × 320 window.
//!
//! - `map_snapshot_320x320`: packing the map's layers for one `/map` frame
//!   (done on the run's thread, 4 times a second by default).
//! - `scan_frame_with_map_4hz`: `Recorder::scan` for 300 scans (8 s of
//!   driving) with the map offered at 4 Hz, to a file in the system's
//!   temporary directory, finish included. The queue is bounded, so this is
//!   the writer's sustained rate (encoding, zstd, disk): it must stay well
//!   above 37.5 scans/s for recording not to slow a live run.
//!
//! `cargo bench --bench record_frame`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use map::synth::Scene;
use map::{MapConfig, Mapper};
use record::{Frame, MapSnapshot, RecordOptions, Recorder, RunInfo};
use scan::{Motion, Mount, Pose2, Scan, StampedPose, Units, Variant};

const VARIANT: Variant = Variant::FOV180_RES05;

fn drive(scene: &Scene, mount: &Mount, scans: u64) -> Vec<Scan> {
    let dt = VARIANT.scan_duration_s();
    (0..scans)
        .map(|i| {
            let t0 = i as f64 * dt;
            let at = |t: f64| StampedPose {
                t_s: t,
                pose: Pose2::new(-1.5 + 0.5 * t, 0.0, 0.0),
            };
            let motion = Motion {
                start: at(t0),
                end: at(t0 + dt),
            };
            scene.scan(VARIANT, Units::Mm, mount, motion, i, t0)
        })
        .collect()
}

fn recording(c: &mut Criterion) {
    let mount = Mount::from_tilt_height_deg(12.0, 1.1).expect("the seed's mount");
    let scene = Scene::hallway_with_table();
    let scans = drive(&scene, &mount, 300);
    // The map after the drive stands in for the map after every scan.
    let mut mapper = Mapper::new(MapConfig::default(), mount).expect("default configuration");
    for scan in &scans {
        mapper.integrate(scan);
    }
    let grid = mapper.grid();

    let mut group = c.benchmark_group("record_frame");
    group.bench_function("map_snapshot_320x320", |b| {
        b.iter(|| black_box(MapSnapshot::of(black_box(grid), 1.0)));
    });

    let info = RunInfo::new("bench", VARIANT, Units::Mm, mount);
    let path = std::env::temp_dir().join(format!("record-bench-{}.mcap", std::process::id()));
    group.throughput(Throughput::Elements(scans.len() as u64));
    group.sample_size(10);
    group.bench_function("scan_frame_with_map_4hz", |b| {
        b.iter(|| {
            let mut recorder =
                Recorder::create(&path, &info, RecordOptions::default()).expect("a temporary file");
            for scan in &scans {
                let frame = Frame {
                    grid: Some(grid),
                    ..Frame::scan(scan)
                };
                recorder.scan(&frame).expect("writing");
            }
            black_box(recorder.finish::<()>(None).expect("closing"))
        });
    });
    group.finish();
    let _ = std::fs::remove_file(&path);
}

criterion_group!(benches, recording);
criterion_main!(benches);
