//! Mounts per second: one sweep point (a whole run of the NIST hallway
//! scenario at one mount, judged and reduced to its row), and the same
//! run's scans cast alone and cast and mapped, to see where the time goes:
//! casting = `cast`, mapping = `cast_and_map − cast`, judging and the rest
//! = `mount − cast_and_map`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use map::Mapper;
use scan::{Scan, ScanSource};
use scenario::Scenario;
use sweep::{Axis, NoProgress, Plan};

fn hallway() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/nist_hallway.toml");
    Scenario::load(&path).expect("the bundled hallway scenario loads")
}

/// Every scan of the run, cast (and mapped when `map` is set); returns the
/// number of scans.
fn scans(scenario: &Scenario, map: bool) -> u64 {
    let world = scenario::load_world(scenario).expect("the hallway world loads");
    let mut source = scenario::sim_source(scenario, world).expect("the hallway path drives");
    let mut mapper = Mapper::new(scenario::map_config(scenario), scenario.mount)
        .expect("the map config is valid");
    let mut scan = Scan::with_variant(scenario.variant, scenario.units);
    let mut n = 0;
    while let Ok(true) = source.next_scan(&mut scan) {
        if map {
            mapper.integrate(&scan);
        }
        n += 1;
    }
    n
}

fn mounts(c: &mut Criterion) {
    let scenario = hallway();
    let plan = Plan::new(
        vec![scenario.clone()],
        Axis::single(12.0),
        Axis::single(1.1),
        None,
    )
    .expect("a one-point plan");
    let point = plan.points()[0];
    let mut group = c.benchmark_group("sweep_mounts");
    group.sample_size(10);
    group.throughput(Throughput::Elements(1));
    group.bench_function("nist_hallway_mount", |b| {
        b.iter(|| {
            black_box(sweep::run_point(&plan, &point, &NoProgress).expect("the run succeeds"))
        })
    });
    group.bench_function("nist_hallway_cast", |b| {
        b.iter(|| black_box(scans(&scenario, false)))
    });
    group.bench_function("nist_hallway_cast_and_map", |b| {
        b.iter(|| black_box(scans(&scenario, true)))
    });
    group.finish();
}

criterion_group!(benches, mounts);
criterion_main!(benches);
