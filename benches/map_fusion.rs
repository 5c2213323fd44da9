//! Fused beams per second for the mapper alone: a robot driving at 0.5 m/s
//! down a hallway (2.4 m wide) toward a table, scanned by an LMS 200 at
//! 180°/0.5° (361 beams every 26.64 ms) tilted 12° down at 1.1 m, with the
//! device's 5 mm range noise, fused into the default 16 m × 16 m window of
//! 5 cm cells. Scans are made beforehand; only `Mapper::integrate` is timed.
//!
//! `cargo bench --bench map_fusion`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use map::synth::{RangeNoise, Scene};
use map::{MapConfig, Mapper};
use scan::{Motion, Mount, Pose2, Scan, StampedPose, Units, Variant};

const VARIANT: Variant = Variant::FOV180_RES05;

fn drive(scene: &Scene, mount: &Mount, scans: u64, speed: f64) -> Vec<Scan> {
    let dt = VARIANT.scan_duration_s();
    (0..scans)
        .map(|i| {
            let t0 = i as f64 * dt;
            let at = |t: f64| StampedPose {
                t_s: t,
                pose: Pose2::new(-1.5 + speed * t, 0.0, 0.0),
            };
            let motion = Motion {
                start: at(t0),
                end: at(t0 + dt),
            };
            scene.scan(VARIANT, Units::Mm, mount, motion, i, t0)
        })
        .collect()
}

fn fusion(c: &mut Criterion) {
    let mount = Mount::from_tilt_height_deg(12.0, 1.1).expect("the seed's mount");
    let mut scene = Scene::hallway_with_table();
    scene.noise = RangeNoise {
        bias_m: 0.0,
        sigma_m: 0.005,
    };
    scene.seed = 1;
    // 300 scans: 8 s of driving, 4 m, the table's top swept by the scan plane.
    let scans = drive(&scene, &mount, 300, 0.5);
    let beams: usize = scans.iter().map(|s| s.beams.len()).sum();

    let mut group = c.benchmark_group("map_fusion");
    group.throughput(Throughput::Elements(beams as u64));
    group.bench_function("hallway_table_361_beams_12deg", |b| {
        let mut mapper = Mapper::new(MapConfig::default(), mount).expect("default configuration");
        b.iter(|| {
            for scan in &scans {
                black_box(mapper.integrate(black_box(scan)));
            }
        });
    });
    // Standing still in front of the table: the same beams every scan.
    let still = drive(&scene, &mount, 1, 0.0);
    group.throughput(Throughput::Elements(still[0].beams.len() as u64));
    group.bench_function("standing_361_beams_12deg", |b| {
        let mut mapper = Mapper::new(MapConfig::default(), mount).expect("default configuration");
        b.iter(|| black_box(mapper.integrate(black_box(&still[0]))));
    });
    group.finish();
}

criterion_group!(benches, fusion);
criterion_main!(benches);
