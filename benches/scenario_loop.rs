//! The whole scenario loop (simulated scanner, mapper and judge) as a
//! real-time factor: 10 simulated seconds of the hospital ward scenario (a
//! 12°-tilted LMS 200 at 0.5°, 37.5 scans a second, driving at 0.5 m/s).
//! Criterion reports the time per run; simulated seconds per wall second
//! is 10 s divided by it (printed too as "elements/s" ×1000: the
//! throughput is counted in simulated milliseconds).

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use scenario::{NoObserver, RunOptions, Scenario, run};

const SIMULATED_S: f64 = 10.0;

fn scenario_loop(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/hospital_ward.toml");
    let scenario = Scenario::load(&path).expect("the bundled hospital scenario loads");
    let options = RunOptions {
        until_s: Some(SIMULATED_S),
    };
    let mut group = c.benchmark_group("scenario");
    group.sample_size(10);
    group.throughput(Throughput::Elements((SIMULATED_S * 1000.0) as u64));
    group.bench_function("hospital_ward_10s", |b| {
        b.iter(|| run(&scenario, options, &mut NoObserver).expect("the scenario runs"));
    });
    group.finish();
}

criterion_group!(benches, scenario_loop);
criterion_main!(benches);
