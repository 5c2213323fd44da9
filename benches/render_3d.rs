//! Time to render one 1600×900 `3d` frame (and, for comparison, one `top`
//! frame) of a large synthetic scene: a 16 m × 16 m room mapped at 5 cm
//! (320 × 320 cells) with 150 obstacles drawn translucent, on whatever
//! adapter wgpu finds (lavapipe on a machine without a GPU).
//!
//! `cargo bench --bench render_3d`

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use render::synthetic::Room;
use render::{Renderer, Style};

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
    group.finish();
}

criterion_group!(benches, frames);
criterion_main!(benches);
