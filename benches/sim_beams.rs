//! Simulated beams per second: the LMS 200 at 0.5° (361 beams a scan),
//! tilted 12° at 1.1 m, scanning the hospital ward (over 150 obstacles) from
//! poses along its corridor, ray cast against the world's rapier colliders
//! and against the same parts in the f64 [`SceneCaster`]: the real beam (a
//! spot of five sub-rays, the default) and thin rays (`EchoModel::IDEAL`).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use scan::{Mount, Pose2, Scan, Units, Variant};
use sim::{Caster, EchoModel, LaserConfig, Lms200Sim, SceneCaster};
use world::World;

fn hospital() -> World {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds/hospital_ward.toml");
    World::load(&path).expect("the bundled hospital world loads")
}

/// The same 40 scans down the corridor, cast by `caster` with `echo`'s beam.
fn scans<C: Caster>(c: &mut Criterion, name: &str, caster: &mut C, echo: EchoModel) {
    let mount = Mount::from_tilt_height_deg(12.0, 1.1).expect("a valid mount");
    let variant = Variant::FOV180_RES05;
    let mut config = LaserConfig::new(variant, Units::Mm, mount, 1);
    config.echo = echo;
    let laser = Lms200Sim::new(config);
    let poses: Vec<Pose2> = (0..40)
        .map(|i| Pose2::new(0.5 + i as f64, 0.0, 0.0))
        .collect();
    let mut scan = Scan::with_variant(variant, Units::Mm);
    let mut group = c.benchmark_group("sim");
    group.throughput(Throughput::Elements(
        (variant.values() * poses.len()) as u64,
    ));
    group.bench_function(name, |b| {
        b.iter(|| {
            for (i, pose) in poses.iter().enumerate() {
                laser.measure(caster, i as u64, 0.0, &|_| *pose, &mut scan);
                black_box(&scan);
            }
        });
    });
    group.finish();
}

fn rapier_beams(c: &mut Criterion) {
    scans(
        c,
        "hospital_scans_361_beams",
        &mut hospital(),
        EchoModel::LMS200,
    );
}

fn scene_caster_beams(c: &mut Criterion) {
    let mut caster = SceneCaster::new(&hospital());
    scans(
        c,
        "hospital_scans_361_beams_scene_caster",
        &mut caster,
        EchoModel::LMS200,
    );
    scans(
        c,
        "hospital_scans_361_thin_beams_scene_caster",
        &mut caster,
        EchoModel::IDEAL,
    );
}

criterion_group!(benches, rapier_beams, scene_caster_beams);
criterion_main!(benches);
