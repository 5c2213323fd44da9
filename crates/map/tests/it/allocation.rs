//! Once warm, fusing a scan allocates nothing: counted by a global
//! allocator that wraps the system's. It counts per thread, so the other
//! tests of this binary, running at the same time, are not counted.
// A global allocator is an `unsafe impl`; this test binary is the only
// place the crate family needs one.
#![allow(unsafe_code)]

use crate::common;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use map::synth::{Hole, RangeNoise, Scene};
use map::{MapConfig, Mapper};
use scan::{Motion, Pose2, StampedPose, Units};

struct Counting;

thread_local! {
    /// Allocations made by this thread (a const-initialised cell: reading
    /// or bumping it never allocates).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // `try_with`: a thread being torn down may still allocate.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        // SAFETY: as for `alloc` and `dealloc`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn fusing_scans_allocates_nothing_once_warm() {
    // A hallway with a table and a hole, driven through with noise and a
    // jump, so that every path runs: returns, passes, spans, drop-offs,
    // no echo, scrolling and the full reset.
    let mut scene = Scene::hallway_with_table();
    scene.holes.push(Hole {
        min: [7.0, -1.2],
        max: [9.0, 1.2],
        depth_m: 0.3,
    });
    scene.noise = RangeNoise {
        bias_m: 0.01,
        sigma_m: 0.005,
    };
    let mount = common::seed_mount();
    let dt = common::VARIANT.scan_duration_s();
    let scans: Vec<_> = (0..200u64)
        .map(|i| {
            let x = if i < 150 {
                i as f64 * 0.02
            } else {
                20.0 + i as f64 * 0.02
            };
            let t0 = i as f64 * dt;
            let motion = Motion {
                start: StampedPose {
                    t_s: t0,
                    pose: Pose2::new(x, 0.0, 0.01 * i as f64),
                },
                end: StampedPose {
                    t_s: t0 + dt,
                    pose: Pose2::new(x + 0.02, 0.0, 0.01 * i as f64),
                },
            };
            scene.scan(common::VARIANT, Units::Mm, &mount, motion, i, t0)
        })
        .collect();
    let mut mapper = Mapper::new(MapConfig::default(), mount).unwrap();
    mapper.integrate(&scans[0]);
    let before = allocations();
    let mut fused = 0;
    for scan in &scans[1..] {
        fused += mapper.integrate(scan).fused();
    }
    let after = allocations();
    assert!(fused > 50_000, "{fused}");
    assert!(mapper.grid().cells().any(|(_, c)| c.is_lethal()));
    assert_eq!(
        after - before,
        0,
        "allocations while fusing {} scans",
        scans.len() - 1
    );
}
