//! Time to render one 1600×900 `3d` frame of the hospital ward: the map
//! 30 s into the bundled `hospital_ward` scenario, its last scan and the
//! ward's obstacles, from the mapper's state to the pixels (the scene
//! built from the map and the world, then drawn). For comparison, the
//! `top` frame of the same moment, and both views of a synthetic scene
//! that fills the whole window: a 16 m × 16 m room mapped at 5 cm
//! (320 × 320 cells) with 150 obstacles drawn translucent. On whatever
//! adapter wgpu finds (lavapipe on a machine without a GPU).
//!
//! `cargo bench --bench render_3d`

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use figures::{Snapshot, View};
use render::synthetic::Room;
use render::{Renderer, Style};
use scenario::{NoObserver, RunOptions, Scenario};

fn frames(c: &mut Criterion) {
    let mut renderer = match Renderer::new() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("SKIPPED: no wgpu adapter, nothing measured: {e}");
            return;
        }
    };
    eprintln!("adapter: {}", renderer.adapter_name());
    let room = Room::new(16.0, 0.05, 150, 1);
    let scene_3d = room.scene_3d();
    let top = room.top_scene();
    let style = Style::default();
    let size = (1600, 900);
    // The first frame builds pipelines and targets; keep it out of the samples.
    if let Err(e) = renderer.view_3d(&scene_3d, size, &style) {
        eprintln!("SKIPPED: the first frame failed: {e}");
        return;
    }
    let mut group = c.benchmark_group("render");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("3d 1600x900, 320x320 cells, 150 obstacles", |b| {
        b.iter(|| black_box(renderer.view_3d(&scene_3d, size, &style)))
    });
    group.bench_function("top 1600x900, 320x320 cells, 150 outlines", |b| {
        b.iter(|| black_box(renderer.top(&top, size, &style)))
    });
    hospital_ward(&mut group, &mut renderer, size, &style);
    group.finish();
}

/// The hospital ward 30 s into its bundled scenario, drawn from the
/// mapper's state: `3d` and `top` frames.
fn hospital_ward(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    renderer: &mut Renderer,
    size: (u32, u32),
    style: &Style,
) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/hospital_ward.toml");
    let scenario = Scenario::load(&path).expect("the bundled hospital scenario loads");
    let outcome = scenario::run(
        &scenario,
        RunOptions {
            until_s: Some(30.0),
        },
        &mut NoObserver,
    )
    .expect("the hospital scenario runs");
    let snapshot = Snapshot::of_run(&scenario, &outcome);
    for (view, name) in [
        (View::ThreeD, "3d 1600x900, hospital_ward at 30 s"),
        (View::Top, "top 1600x900, hospital_ward at 30 s"),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| black_box(snapshot.render(renderer, view, size, style)))
        });
    }
}

criterion_group!(benches, frames);
criterion_main!(benches);
