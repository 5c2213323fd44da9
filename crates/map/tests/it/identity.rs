//! The fusion's maps, bit for bit, against the maps the per-beam fusion
//! made before it was rewritten for speed.
//!
//! Why saved digests rather than a copy of the old code: the old fusion
//! works on the cells' private evidence (`Cell::observe`, `Cell::pass`),
//! which this test binary cannot reach, and a copy of those rules here
//! would duplicate live code. So each case below was run once on the old
//! per-beam implementation (commit `b217bc4`, the parent of the rewrite)
//! and what it produced was boiled down to FNV-1a digests: at every
//! checkpoint, of every `IntegrateStats` since the last one and of every
//! cell of the window (each field's bits, the private evidence through
//! `Debug`, and the window's place). The new fusion must give the same
//! digests; a mismatch names the first checkpoint that differs and prints
//! the digests it got.
//!
//! The cases cover what the rewrite could get wrong: the bench's drive and
//! its standing scan, moving and still robots, turning, tilted, level and
//! offset mounts, 181, 361 and 401 beams, mm and cm units, no echo,
//! dazzle, invalid and nonsense readings, angles and times, beams out of
//! order, and scans that scroll the window along both axes, both ways,
//! and by more than its size.
//!
//! The scans are made with `map::synth` and `f64::sin_cos` and friends:
//! on a platform whose libm rounds differently the digests would differ
//! although the fusion did not change. They were made on x86_64 Linux
//! (glibc).

use map::synth::{Hole, RangeNoise, Scene, SceneBox, table};
use map::{Cell, Grid, IntegrateStats, MapConfig, Mapper, SensorModel};
use scan::{Motion, Mount, Pose2, Reading, Scan, StampedPose, Units, Variant};

/// FNV-1a, 64 bits: stable across Rust versions and platforms.
struct Digest(u64);

impl Digest {
    fn new() -> Digest {
        Digest(0xcbf2_9ce4_8422_2325)
    }

    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }

    fn stats(&mut self, s: &IntegrateStats) {
        for v in [
            s.beams,
            s.returns,
            s.no_echo,
            s.rejected,
            s.cells_traversed,
            s.contradictions,
            s.floor_missing,
            s.cells_reset,
        ] {
            self.u64(v as u64);
        }
    }

    /// Every cell of the window, in world order: untouched cells as a
    /// marker, the others by every public field's bits (NaNs included) and
    /// by their `Debug` form, which shows the private evidence too.
    fn grid(&mut self, grid: &Grid) {
        let c = grid.centre();
        self.u64(c.x as u64);
        self.u64(c.y as u64);
        let blank = Cell::default();
        for (index, cell) in grid.cells() {
            if *cell == blank {
                self.bytes(b"-");
                continue;
            }
            self.u64(index.x as u64);
            self.u64(index.y as u64);
            for v in [
                cell.elevation_mean_m,
                cell.elevation_min_m,
                cell.elevation_max_m,
                cell.confidence,
                cell.clearance_m,
                cell.provenance.sensed_height_m,
            ] {
                self.u64(u64::from(v.to_bits()));
            }
            self.u64(cell.last_seen_s.to_bits());
            self.u64(cell.provenance.t_s.to_bits());
            self.bytes(format!("{cell:?}").as_bytes());
        }
    }
}

/// A case: a mapper and the scans it is fed, with checkpoints.
struct Case {
    name: &'static str,
    config: MapConfig,
    mount: Mount,
    scans: Vec<Scan>,
    /// A digest is taken after every this many scans, and after the last.
    every: usize,
}

impl Case {
    /// The digests at the checkpoints.
    fn digests(&self) -> Vec<u64> {
        let mut mapper = Mapper::new(self.config.clone(), self.mount).expect("a valid case");
        let mut out = Vec::new();
        let mut d = Digest::new();
        for (i, scan) in self.scans.iter().enumerate() {
            d.stats(&mapper.integrate(scan));
            if (i + 1) % self.every == 0 || i + 1 == self.scans.len() {
                d.grid(mapper.grid());
                out.push(d.0);
                d = Digest::new();
            }
        }
        out
    }

    fn check(&self, expected: &[u64]) {
        let got = self.digests();
        let first = got.iter().zip(expected).position(|(g, e)| g != e);
        assert!(
            first.is_none() && got.len() == expected.len(),
            "{}: the maps differ from the old fusion's from checkpoint {:?} on \
             (every {} scans); got {got:#018x?}",
            self.name,
            first,
            self.every,
        );
    }
}

/// splitmix64: the corruption's dice.
struct Dice(u64);

impl Dice {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// True one time in `n`.
    fn one_in(&mut self, n: u64) -> bool {
        self.next().is_multiple_of(n)
    }
}

/// The scans of a drive: scan `i` starts at `i · dt` with the pose
/// `path(t)` at each end.
fn drive(
    scene: &Scene,
    variant: Variant,
    units: Units,
    mount: &Mount,
    scans: u64,
    path: impl Fn(f64) -> Pose2,
) -> Vec<Scan> {
    let dt = variant.scan_duration_s();
    (0..scans)
        .map(|i| {
            let t0 = i as f64 * dt;
            let at = |t: f64| StampedPose {
                t_s: t,
                pose: path(t),
            };
            let motion = Motion {
                start: at(t0),
                end: at(t0 + dt),
            };
            scene.scan(variant, units, mount, motion, i, t0)
        })
        .collect()
}

/// The bench's scene: the hallway with a table, with the device's noise.
fn bench_scene() -> Scene {
    let mut scene = Scene::hallway_with_table();
    scene.noise = RangeNoise {
        bias_m: 0.0,
        sigma_m: 0.005,
    };
    scene.seed = 1;
    scene
}

/// A room with boxes, panes and holes, shallow (returns below the floor) and deep (no echo).
fn cluttered_scene() -> Scene {
    let mut boxes = table(2.0, 0.8, 0.8, 1.2, 0.75).to_vec();
    boxes.extend([
        SceneBox::solid([3.0, -2.0, 0.0], [3.4, -1.6, 1.8]),
        SceneBox::solid([-2.5, 1.0, 0.0], [-2.0, 3.0, 0.03]),
        SceneBox {
            returns_one_in: 3,
            ..SceneBox::solid([1.5, -3.0, 0.0], [1.51, -0.5, 2.0])
        },
        SceneBox::solid([-4.0, -4.0, 1.3], [4.0, -3.5, 1.6]),
        // The room's walls.
        SceneBox::solid([-8.0, -7.0, 0.0], [8.0, -6.8, 2.5]),
        SceneBox::solid([-8.0, 6.8, 0.0], [8.0, 7.0, 2.5]),
        SceneBox::solid([-8.0, -7.0, 0.0], [-7.8, 7.0, 2.5]),
        SceneBox::solid([7.8, -7.0, 0.0], [8.0, 7.0, 2.5]),
    ]);
    Scene {
        boxes,
        holes: vec![
            Hole {
                min: [4.0, 1.0],
                max: [6.0, 3.0],
                depth_m: 0.3,
            },
            Hole {
                min: [-6.0, -3.0],
                max: [-3.5, 0.0],
                depth_m: 30.0,
            },
        ],
        seed: 7,
        noise: RangeNoise {
            bias_m: 0.004,
            sigma_m: 0.01,
        },
    }
}

/// Breaks beams the ways a faulty source does: dazzle, invalid values, no
/// echo, ranges that are not positive finite numbers, angles and times
/// that are not numbers, beams out of order, and now and then a pose or a
/// time span that cannot be used.
fn corrupt(scans: &mut [Scan], seed: u64) {
    let mut dice = Dice(seed);
    for scan in scans.iter_mut() {
        for beam in &mut scan.beams {
            match dice.next() % 40 {
                0 => beam.reading = Reading::Dazzled,
                1 => beam.reading = Reading::Invalid,
                2 | 3 => beam.reading = Reading::NoEcho,
                4 => {
                    let bad = [f64::NAN, f64::INFINITY, -1.0, 0.0, -0.0, 1e300, 1e-300];
                    beam.reading = Reading::Range(bad[(dice.next() % 7) as usize]);
                }
                5 => beam.angle_rad = f64::NAN,
                6 => beam.t_s = f64::NAN,
                7 => beam.t_s += 1.0,
                8 => beam.angle_rad += 4.0,
                _ => {}
            }
        }
        if dice.one_in(5) {
            scan.beams.reverse();
        }
        if dice.one_in(4) {
            let n = scan.beams.len();
            scan.beams.rotate_left(n / 3);
        }
        match dice.next() % 30 {
            0 => scan.motion.end.pose.x = f64::NAN,
            1 => scan.motion.start.pose.yaw = f64::INFINITY,
            2 => scan.motion.end.t_s = scan.motion.start.t_s,
            3 => scan.motion.end.pose.y = 2e9,
            _ => {}
        }
    }
}

fn seed_mount() -> Mount {
    Mount::from_tilt_height_deg(12.0, 1.1).unwrap()
}

#[test]
fn the_bench_drive_is_fused_as_before() {
    let mount = seed_mount();
    let scans = drive(
        &bench_scene(),
        Variant::FOV180_RES05,
        Units::Mm,
        &mount,
        300,
        |t| Pose2::new(-1.5 + 0.5 * t, 0.0, 0.0),
    );
    Case {
        name: "bench drive",
        config: MapConfig::default(),
        mount,
        scans,
        every: 50,
    }
    .check(&[
        0xa1a63155927fe0a0,
        0xac2205827b7165c8,
        0x21c0f3774f7d32d6,
        0x1cf307159a5c5984,
        0xb1184eef414578e8,
        0x04cda32bd1a00d90,
    ]);
}

#[test]
fn the_bench_standing_scan_is_fused_as_before() {
    // The same scan over and over, as the bench's second function does.
    let mount = seed_mount();
    let one = drive(
        &bench_scene(),
        Variant::FOV180_RES05,
        Units::Mm,
        &mount,
        1,
        |_| Pose2::new(-1.5, 0.0, 0.0),
    );
    Case {
        name: "standing",
        config: MapConfig::default(),
        mount,
        scans: vec![one[0].clone(); 40],
        every: 10,
    }
    .check(&[
        0x01e8e083afa3f5c1,
        0xa65e2c926c55507e,
        0x5e67d3ff73f6b7a1,
        0x3cd35f534692c4da,
    ]);
}

#[test]
fn a_level_scanner_turning_in_cm_units_is_fused_as_before() {
    // 181 beams, level at 0.5 m, a range limit beyond mm's 8.183 m, a
    // coarse odd-sized window: driving at 1 m/s while turning at 2 rad/s
    // scrolls it every way.
    let mount = Mount::from_tilt_height_deg(0.0, 0.5).unwrap();
    let config = MapConfig {
        resolution_m: 0.1,
        size_m: 10.1,
        sensor: SensorModel {
            range_limit_m: 30.0,
            ..SensorModel::default()
        },
        ..MapConfig::default()
    };
    let scans = drive(
        &cluttered_scene(),
        Variant::FOV180_RES1,
        Units::Cm,
        &mount,
        160,
        |t| Pose2::new(2.0 * (2.0 * t).sin(), 1.5 - 2.0 * (2.0 * t).cos(), 2.0 * t),
    );
    Case {
        name: "level turning cm",
        config,
        mount,
        scans,
        every: 20,
    }
    .check(&[
        0x00e703ad7214ebfb,
        0x85e80f6d7047ee20,
        0x808c041b74c36779,
        0xef3dd5aadabde74a,
        0x86f1200c74c68dae,
        0x4d0b105f1ce2ca16,
        0x9bb8c31d15a93c6f,
        0x935fc22ad5b12523,
    ]);
}

#[test]
fn an_offset_mount_with_broken_beams_and_jumps_is_fused_as_before() {
    // 401 beams, a mount tilted, rolled, turned and set off the centre,
    // a still robot, then driving backwards diagonally, with jumps, one of
    // them beyond the window; a fifth of the beams broken some way.
    let mount = Mount {
        tilt_rad: 0.35,
        height_m: 0.8,
        forward_m: 0.25,
        lateral_m: -0.1,
        roll_rad: 0.05,
        yaw_rad: -0.2,
    };
    let config = MapConfig {
        size_m: 8.0,
        ..MapConfig::default()
    };
    let path = |t: f64| {
        let s = (t - 0.5).max(0.0);
        let jump = if t > 2.0 { 3.0 } else { 0.0 } + if t > 3.0 { 40.0 } else { 0.0 };
        Pose2::new(-0.7 * s - jump, -0.7 * s + jump, 0.6 + 0.1 * t)
    };
    let mut scans = drive(
        &cluttered_scene(),
        Variant::FOV100_RES025,
        Units::Mm,
        &mount,
        160,
        path,
    );
    corrupt(&mut scans, 3);
    Case {
        name: "offset mount, broken beams",
        config,
        mount,
        scans,
        every: 20,
    }
    .check(&[
        0x0ddb233767ef9cb0,
        0x13df87334f06591f,
        0x1baab61498e065ef,
        0x60226dc1a45a8fd5,
        0x8a41e8df671db731,
        0xa1d170c22bea1ade,
        0x5df680ca474d599f,
        0xd09b552979f0dd7a,
    ]);
}

#[test]
fn a_diagonal_drive_with_broken_beams_in_cm_is_fused_as_before() {
    // 361 beams at 14° from 0.9 m, cm units, the robot driving diagonally
    // away and back through clutter, a tenth of the beams broken.
    let mount = Mount::from_tilt_height_deg(14.0, 0.9).unwrap();
    let config = MapConfig {
        resolution_m: 0.04,
        size_m: 9.0,
        sensor: SensorModel {
            pass_under_fall: 0.0,
            range_limit_m: 20.0,
            ..SensorModel::default()
        },
        ..MapConfig::default()
    };
    let path = |t: f64| {
        let d = 1.5 * (0.8 * t).sin();
        Pose2::new(-3.0 + d, -2.0 + d, std::f64::consts::FRAC_PI_4)
    };
    let mut scans = drive(
        &cluttered_scene(),
        Variant::FOV180_RES05,
        Units::Cm,
        &mount,
        200,
        path,
    );
    corrupt(&mut scans, 11);
    Case {
        name: "diagonal cm, broken beams",
        config,
        mount,
        scans,
        every: 25,
    }
    .check(&[
        0x6655f6b4f9b4f2ed,
        0x16c7f9a11a889242,
        0x6d4175f35d11fe38,
        0xa027b1e707582e2a,
        0x191685ef00ca4a37,
        0x80d1dafc69b56e11,
        0x1d5f63599a81762e,
        0xab7f4b42d5681d37,
    ]);
}
