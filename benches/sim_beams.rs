//! Simulated beams per second: the LMS 200 at 0.5° (361 beams a scan),
//! tilted 12° at 1.1 m, scanning the hospital ward (over 150 obstacles) from
//! poses along its corridor, ray cast against the world's rapier colliders.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use scan::{Mount, Pose2, Scan, Units, Variant};
use sim::{LaserConfig, Lms200Sim};
use world::World;

fn hospital() -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds/hospital_ward.toml");
    World::load(&path).expect("the bundled hospital world loads")
}

fn beams(c: &mut Criterion) {
    let mut world = hospital();
    let mount = Mount::from_tilt_height_deg(12.0, 1.1).expect("a valid mount");
    let variant = Variant::FOV180_RES05;
    let laser = Lms200Sim::new(LaserConfig::new(variant, Units::Mm, mount, 1));
    let poses: Vec<Pose2> = (0..40)
        .map(|i| Pose2::new(0.5 + i as f64, 0.0, 0.0))
        .collect();
    let mut scan = Scan::with_variant(variant, Units::Mm);
    let mut group = c.benchmark_group("sim");
    group.throughput(Throughput::Elements(
        (variant.values() * poses.len()) as u64,
    ));
    group.bench_function("hospital_scans_361_beams", |b| {
        b.iter(|| {
            for (i, pose) in poses.iter().enumerate() {
                laser.measure(&mut world, i as u64, 0.0, &|_| *pose, &mut scan);
                black_box(&scan);
            }
        });
    });
    group.finish();
}

criterion_group!(benches, beams);
criterion_main!(benches);
