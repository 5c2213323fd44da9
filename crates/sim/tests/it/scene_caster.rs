//! The scene caster against the world's rapier colliders on every bundled
//! world (beam for beam), against the analytic scene on boxes and
//! cylinders placed by hand, and through the scanner (whole scans).

use std::path::{Path, PathBuf};

use draw::Key;
use nalgebra::{Point3, Vector3};
use scan::{HitTruth, Mount, Pose2, Reading, Scan, Units, Variant};
use sim::{
    AnalyticScene, Body, CastHit, Caster, EchoModel, Fan, LaserConfig, Lms200Sim, Optics, PrimKey,
    SceneCaster, Shape,
};
use world::{PartShape, RayHit, Target, World};

/// The single-precision ε (half an ulp at 1).
const EPS32: f64 = f32::EPSILON as f64 / 2.0;
/// How far parry's GJK ray cast (its cylinders) may misplace a surface:
/// it stops when its bounds agree to `sqrt(10 ε)` relative to the
/// distance still to go, or when its simplex swallows the origin; on the
/// bundled worlds' rods and pillars that is up to a few millimetres near
/// rims and at grazing incidence (the report gives the largest seen). The
/// scene caster's cylinders are checked to 1e-9 m against the analytic
/// scene instead.
const GJK_M: f64 = 1e-2;

/// How far the rapier path may misplace the surface of `shape` for a ray
/// from `origin`: its geometry is f32, so the ray, every collider's pose
/// and the arithmetic of the intersection each carry a relative error of
/// ε of the coordinates involved (8 ε of them in all); parry's ball
/// solves a quadratic whose discriminant cancels, worth `ε D² / r` at a
/// distance D from the centre; and its cylinders go by GJK ([`GJK_M`]).
fn surface_error(shape: Option<PartShape>, part_centre: &Point3<f64>, origin: &Point3<f64>) -> f64 {
    let d = (part_centre - origin).norm();
    let f32_error = 8.0 * EPS32 * (origin.coords.amax() + d + 1.0);
    match shape {
        Some(PartShape::Sphere { radius }) => f32_error + 4.0 * EPS32 * d * d / radius,
        Some(PartShape::Cylinder { .. }) => f32_error + GJK_M,
        _ => f32_error,
    }
}

/// The range bound for a hit on a surface misplaced by `error`: δ / cos φ
/// at incidence φ.
fn range_bound(error: f64, dir: &Vector3<f64>, normal: &Vector3<f64>) -> f64 {
    error / normal.dot(dir).abs().max(0.02)
}

fn worlds_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../worlds")
}

fn bundled_worlds() -> Vec<(String, World)> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(worlds_dir())
        .expect("the worlds directory")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 5, "{paths:?}");
    paths
        .iter()
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            (name, World::load(p).expect("a bundled world loads"))
        })
        .collect()
}

/// How the two casters compared.
#[derive(Debug, Default)]
struct Tally {
    beams: usize,
    hits: usize,
    /// The largest range difference on boxes and capsules (and on round
    /// shapes).
    max_diff_m: f64,
    max_diff_round_m: f64,
    /// The largest on boxes and capsules at incidence within 60°.
    max_diff_facing_m: f64,
    /// The largest difference over its bound.
    max_ratio: f64,
    /// Beams where the two disagree on what is hit, and a ray nudged by
    /// the rapier path's own error makes them agree: a beam grazing an
    /// edge or a face's plane, or a rod within GJK's tolerance.
    knife_edges: usize,
    mismatches: Vec<String>,
}

impl Tally {
    fn add(&mut self, other: &Tally) {
        self.beams += other.beams;
        self.hits += other.hits;
        self.max_diff_m = self.max_diff_m.max(other.max_diff_m);
        self.max_diff_round_m = self.max_diff_round_m.max(other.max_diff_round_m);
        self.max_diff_facing_m = self.max_diff_facing_m.max(other.max_diff_facing_m);
        self.max_ratio = self.max_ratio.max(other.max_ratio);
        self.knife_edges += other.knife_edges;
        self.mismatches.extend(other.mismatches.iter().cloned());
    }

    fn report(&self, what: &str) {
        println!(
            "{what}: {} beams, {} hits; max |Δr| {:.2} µm on boxes and capsules ({:.2} µm within \
             60° of the normal), {:.2} µm on balls and cylinders ({:.2} of the bound); {} knife \
             edges or ties, {} mismatches",
            self.beams,
            self.hits,
            self.max_diff_m * 1e6,
            self.max_diff_facing_m * 1e6,
            self.max_diff_round_m * 1e6,
            self.max_ratio,
            self.knife_edges,
            self.mismatches.len()
        );
        for m in self.mismatches.iter().take(10) {
            println!("  {m}");
        }
    }
}

/// One cast on both casters.
#[derive(Copy, Clone, Debug)]
struct Beam {
    origin: Point3<f64>,
    dir: Vector3<f64>,
    max_range_m: f64,
    exclude: Option<(world::ColliderKey, PrimKey)>,
}

/// What a hit is, in the world's terms: target, part and its shape.
fn describe(
    world: &World,
    target: Option<u32>,
    part: u32,
) -> (Option<u32>, u32, Option<PartShape>, Point3<f64>) {
    let part_of = |o: u32| &world.obstacles()[o as usize].parts[part as usize];
    let shape = target.map(|o| part_of(o).shape);
    let centre = target.map_or_else(Point3::origin, |o| {
        (world.displacement(o) * part_of(o).pose) * Point3::origin()
    });
    (target, part, shape, centre)
}

fn rapier_target(hit: &RayHit) -> Option<u32> {
    match hit.target {
        Target::Floor => None,
        Target::Obstacle(i) => Some(i),
    }
}

/// One beam on both casters: counted as a match (the same part, the
/// range within the bound), a knife edge, or a mismatch. Returns both
/// hits when they match.
fn compare(
    world: &World,
    scene: &SceneCaster,
    beam: &Beam,
    tally: &mut Tally,
) -> Option<(RayHit, CastHit<PrimKey>)> {
    let (o, d) = (beam.origin, beam.dir);
    tally.beams += 1;
    let want = world.cast_ray(&o, &d, beam.max_range_m, beam.exclude.map(|e| e.0));
    let got = scene.cast(&o, &d, beam.max_range_m, beam.exclude.map(|e| e.1));
    let rapier_part = want.map(|w| describe(world, rapier_target(&w), w.part));
    let scene_part = got.map(|g| {
        let (target, part) = scene.part_of(g.key).unwrap();
        describe(world, target, part)
    });
    let same = rapier_part.map(|p| (p.0, p.1)) == scene_part.map(|p| (p.0, p.1));
    // The larger of the two parts' surface errors.
    let error = [rapier_part, scene_part]
        .iter()
        .flatten()
        .map(|p| surface_error(p.2, &p.3, &o))
        .fold(8.0 * EPS32 * (o.coords.amax() + 1.0), f64::max);
    if !same {
        let want_part = rapier_part.map(|p| (p.0, p.1));
        if coincident(scene, beam, want, got, want_part, error)
            || nudged_agrees(scene, beam, error, want_part)
        {
            tally.knife_edges += 1;
        } else {
            tally.mismatches.push(format!(
                "{beam:?}: rapier {:?} at {:?}, scene {:?} at {:?}",
                rapier_part,
                want.map(|w| w.range_m),
                scene_part,
                got.map(|g| g.range_m)
            ));
        }
        return None;
    }
    let (want, got) = (want?, got?);
    tally.hits += 1;
    let diff = (got.range_m - want.range_m).abs();
    let bound = range_bound(error, &d, &got.normal);
    let optics = sim::optics_of(world.material(want.material));
    if got.optics != optics || diff > bound {
        tally.mismatches.push(format!(
            "{beam:?}: rapier {rapier_part:?} at {} n {:?}, scene at {} (Δ {diff:.3e}, bound {bound:.3e})",
            want.range_m, want.normal, got.range_m
        ));
        return None;
    }
    let unit = (got.normal.norm() - 1.0).abs() < 1e-9 && got.normal.dot(&d) <= 0.0;
    assert!(unit, "normal {:?} along {d:?}", got.normal);
    let round = matches!(
        rapier_part.and_then(|p| p.2),
        Some(PartShape::Sphere { .. } | PartShape::Cylinder { .. })
    );
    if round {
        tally.max_diff_round_m = tally.max_diff_round_m.max(diff);
    } else {
        tally.max_diff_m = tally.max_diff_m.max(diff);
        if got.normal.dot(&d).abs() >= 0.5 {
            tally.max_diff_facing_m = tally.max_diff_facing_m.max(diff);
        }
    }
    tally.max_ratio = tally.max_ratio.max(diff / bound);
    Some((want, got))
}

/// Whether two different parts were met at the same range (coincident or
/// crossing faces, where the first is a tie): the scene caster's
/// primitive for rapier's part is met at the same range as well.
fn coincident(
    scene: &SceneCaster,
    beam: &Beam,
    want: Option<RayHit>,
    got: Option<CastHit<PrimKey>>,
    want_part: Option<(Option<u32>, u32)>,
    error: f64,
) -> bool {
    let (Some(want), Some(got), Some((target, part))) = (want, got, want_part) else {
        return false;
    };
    let bound = range_bound(error, &beam.dir, &got.normal);
    let key = scene
        .key_of(target, part)
        .expect("every part has a primitive");
    let alone = scene.range_to(key, &beam.origin, &beam.dir, beam.max_range_m);
    (got.range_m - want.range_m).abs() <= bound
        && alone.is_some_and(|r| (r - want.range_m).abs() <= bound)
}

/// Whether the scene caster, with the beam's origin moved by `error` along
/// some axis, meets what rapier met (`want`: target and part, or nothing).
fn nudged_agrees(
    scene: &SceneCaster,
    beam: &Beam,
    error: f64,
    want: Option<(Option<u32>, u32)>,
) -> bool {
    (0..6).any(|k| {
        let mut nudge = Vector3::zeros();
        nudge[k / 2] = if k % 2 == 0 { error } else { -error };
        let got = scene.cast(
            &(beam.origin + nudge),
            &beam.dir,
            beam.max_range_m,
            beam.exclude.map(|e| e.1),
        );
        got.map(|g| scene.part_of(g.key).unwrap()) == want
    })
}

/// A random scan set-up: a vehicle pose on the floor, a mount, a time.
struct Setup {
    pose: Pose2,
    mount: Mount,
    t_s: f64,
}

fn setup(world: &World, key: Key) -> Setup {
    let (lo, hi) = world.bounds_xy();
    // Stay within 12 m of the floor's edge less its 10 m margin (the
    // bounds of an empty world are ±40 m).
    let x = lo[0] + 8.0 + key.uniform(0) * (hi[0] - lo[0] - 16.0).max(1.0);
    let y = -2.0 + 4.0 * key.uniform(1);
    let yaw = (key.uniform(2) - 0.5) * std::f64::consts::TAU;
    let tilts = [-8.0, 0.0, 3.0, 12.0, 20.0, 35.0, 60.0];
    let heights = [0.15, 0.4, 0.8, 1.1, 1.6];
    let tilt = tilts[key.below(3, tilts.len() as u64) as usize];
    let height = heights[key.below(4, heights.len() as u64) as usize];
    Setup {
        pose: Pose2::new(x, y, yaw),
        mount: Mount::from_tilt_height_deg(tilt, height).expect("a valid mount"),
        t_s: 40.0 * key.uniform(5),
    }
}

/// A beam's origin and unit direction.
type Ray = (Point3<f64>, Vector3<f64>);

/// The 361 beams of a 180° scan at 0.5°, and the fan they make.
fn beams(setup: &Setup) -> (Vec<Ray>, Fan) {
    let sensor = setup.pose.to_isometry3() * setup.mount.sensor_to_vehicle();
    let variant = Variant::FOV180_RES05;
    let rays: Vec<_> = (0..variant.values())
        .map(|i| {
            let dir = scan::beam_direction_sensor(variant.angle_rad(i));
            (sensor * Point3::origin(), sensor * dir)
        })
        .collect();
    let fan = Fan::covering(&rays, sensor * Vector3::z(), 8.183).unwrap();
    (rays, fan)
}

#[test]
fn every_beam_meets_what_rapier_meets_on_every_bundled_world() {
    let mut all = Tally::default();
    for (name, mut world) in bundled_worlds() {
        let mut fanned = SceneCaster::new(&world);
        let mut plain = fanned.clone();
        let mut tally = Tally::default();
        for k in 0..120 {
            let setup = setup(&world, Key::new(11, (k, 0), 0));
            world.set_time(setup.t_s);
            fanned.set_time(setup.t_s);
            plain.set_time(setup.t_s);
            let (rays, fan) = beams(&setup);
            fanned.prepare_fan(&fan);
            for (origin, dir) in rays {
                let beam = Beam {
                    origin,
                    dir,
                    max_range_m: 8.183,
                    exclude: None,
                };
                let hit = compare(&world, &fanned, &beam, &mut tally);
                // The hierarchy alone answers the same, bit for bit.
                assert_eq!(
                    fanned.cast(&origin, &dir, 8.183, None),
                    plain.cast(&origin, &dir, 8.183, None)
                );
                // On through the surface met, skipping it (as through glass).
                if let Some((want, got)) = hit {
                    let on = Beam {
                        origin: got.point,
                        dir,
                        max_range_m: 8.183 - got.range_m,
                        exclude: Some((want.collider, got.key)),
                    };
                    compare(&world, &plain, &on, &mut tally);
                }
            }
        }
        tally.report(&name);
        all.add(&tally);
    }
    all.report("all worlds");
    assert!(
        all.mismatches.is_empty(),
        "{} mismatches",
        all.mismatches.len()
    );
}

/// Hand-placed boxes and upright cylinders, as a world file and as the
/// analytic scene.
fn boxes_and_cylinders() -> (World, AnalyticScene) {
    let paint = Optics::matt(0.8);
    let mut text = String::from("[floor]\nbounds = { min = [-60, -60], max = [60, 60] }\n");
    let mut bodies = Vec::new();
    for i in 0..12u32 {
        let key = Key::new(5, (u64::from(i), 0), 0);
        let (x, y) = (12.0 * key.uniform(0) - 6.0, 12.0 * key.uniform(1) - 6.0);
        let (z0, z1) = (0.6 * key.uniform(2), 0.8 + 1.5 * key.uniform(3));
        let (a, b) = (0.1 + 0.8 * key.uniform(4), 0.1 + 0.8 * key.uniform(5));
        let zc = (z0 + z1) / 2.0;
        let shape = if i % 2 == 0 {
            text += &format!(
                "[[obstacle]]\nid = \"b{i}\"\nkind = \"cuboid\"\ncenter = [{x}, {y}, {zc}]\n\
                 size_m = [{}, {}, {}]\nmaterial = \"paint\"\n",
                2.0 * a,
                2.0 * b,
                z1 - z0
            );
            Shape::Box {
                min: Point3::new(x - a, y - b, z0),
                max: Point3::new(x + a, y + b, z1),
            }
        } else {
            text += &format!(
                "[[obstacle]]\nid = \"c{i}\"\nkind = \"cylinder\"\ncenter = [{x}, {y}, {zc}]\n\
                 radius_m = {a}\nheight_m = {}\nmaterial = \"paint\"\n",
                z1 - z0
            );
            Shape::Cylinder {
                x,
                y,
                radius: a,
                z_min: z0,
                z_max: z1,
            }
        };
        bodies.push(Body {
            shape,
            truth: HitTruth::Obstacle(i),
            optics: paint,
        });
    }
    let world = World::parse(&text, Path::new("hand_placed.toml")).expect("a valid world");
    let floor = Some(sim::optics_of(world.material(world.floor_material())));
    (world, AnalyticScene { floor, bodies })
}

fn inside(scene: &AnalyticScene, p: &Point3<f64>) -> bool {
    scene.bodies.iter().any(|b| match b.shape {
        Shape::Box { min, max } => (0..3).all(|i| min[i] <= p[i] && p[i] <= max[i]),
        Shape::Cylinder {
            x,
            y,
            radius,
            z_min,
            z_max,
        } => (p.x - x).hypot(p.y - y) <= radius && (z_min..=z_max).contains(&p.z),
    })
}

#[test]
fn boxes_and_cylinders_are_met_where_the_analytic_scene_meets_them_to_a_nanometre() {
    let (world, analytic) = boxes_and_cylinders();
    let scene = SceneCaster::new(&world);
    let (mut hits, mut max_diff) = (0, 0.0f64);
    for k in 0..20_000 {
        let key = Key::new(9, (k, 0), 0);
        let o = Point3::new(
            16.0 * key.uniform(0) - 8.0,
            16.0 * key.uniform(1) - 8.0,
            0.05 + 2.5 * key.uniform(2),
        );
        if inside(&analytic, &o) {
            continue;
        }
        let d = Vector3::new(key.gaussian(), Key::new(9, (k, 1), 0).gaussian(), {
            Key::new(9, (k, 2), 0).gaussian()
        })
        .normalize();
        let want = analytic.cast(&o, &d, 20.0, None);
        let got = scene.cast(&o, &d, 20.0, None);
        assert_eq!(
            want.is_some(),
            got.is_some(),
            "{o:?} {d:?}: {want:?} vs {got:?}"
        );
        let (Some(want), Some(got)) = (want, got) else {
            continue;
        };
        hits += 1;
        assert_eq!(want.truth, got.truth, "{o:?} {d:?}");
        let diff = (want.range_m - got.range_m).abs();
        assert!(
            diff <= 1e-9,
            "{o:?} {d:?}: {} vs {}",
            want.range_m,
            got.range_m
        );
        assert!((want.normal - got.normal).norm() < 1e-6, "{o:?} {d:?}");
        max_diff = max_diff.max(diff);
    }
    println!("analytic: {hits} hits, max |Δr| = {max_diff:.2e} m");
    assert!(hits > 10_000, "{hits}");
}

#[test]
fn inside_a_solid_the_ray_stops_at_zero_facing_back_and_exclude_skips_one_part() {
    let text = "[[obstacle]]\nid = \"a\"\nkind = \"cuboid\"\ncenter = [3, 0, 1]\nsize_m = [1, 1, 1]\n\
                [[obstacle]]\nid = \"b\"\nkind = \"cuboid\"\ncenter = [6, 0, 1]\nsize_m = [1, 1, 1]\n";
    let world = World::parse(text, Path::new("two.toml")).unwrap();
    let scene = SceneCaster::new(&world);
    let dir = Vector3::new(1.0, 0.0, 0.0);
    let inside = scene
        .cast(&Point3::new(3.1, 0.0, 1.0), &dir, 10.0, None)
        .unwrap();
    let rapier = world
        .cast_ray(&Point3::new(3.1, 0.0, 1.0), &dir, 10.0, None)
        .unwrap();
    assert_eq!((inside.range_m, inside.normal), (0.0, -dir));
    assert_eq!((rapier.range_m, rapier.normal), (0.0, -dir));
    assert_eq!(inside.truth, HitTruth::Obstacle(0));
    let first = scene
        .cast(&Point3::new(0.0, 0.0, 1.0), &dir, 10.0, None)
        .unwrap();
    assert_eq!(first.truth, HitTruth::Obstacle(0));
    assert!((first.range_m - 2.5).abs() < 1e-12);
    let past = scene
        .cast(&first.point, &dir, 10.0, Some(first.key))
        .unwrap();
    assert_eq!(past.truth, HitTruth::Obstacle(1));
    assert!((past.range_m - 3.0).abs() < 1e-12);
    // Non-finite input and no range give nothing.
    assert!(
        scene
            .cast(&Point3::new(f64::NAN, 0.0, 1.0), &dir, 10.0, None)
            .is_none()
    );
    assert!(
        scene
            .cast(&Point3::new(0.0, 0.0, 1.0), &dir, 0.0, None)
            .is_none()
    );
}

/// How two runs of the scanner compared.
#[derive(Debug, Default)]
struct ScanTally {
    values: usize,
    echoes: usize,
    /// Readings one step apart whose true ranges agree within the f32
    /// bound: the range sits within rapier's error of a rounding boundary.
    boundary: usize,
    /// Differences on obstacles with cylinders or balls, whose rapier casts
    /// are the imprecise ones (GJK; a cancelling quadratic): the same
    /// obstacle within GJK's error, or a graze one caster sees and the
    /// other misses (each beam is checked on its own, nudged, by
    /// `every_beam_meets_what_rapier_meets_on_every_bundled_world`).
    gjk: usize,
    /// Differences on beams whose first surface is glass: a pane answers
    /// by where the beam meets it (5 cm cells) and at what angle (1°
    /// bins), so a beam within rapier's error of a cell's edge may be
    /// answered by the next cell.
    glass: usize,
    /// Anything else.
    other: Vec<String>,
}

/// Whether obstacle `hit` has a cylinder or a ball among its parts.
fn is_round(world: &World, hit: HitTruth) -> bool {
    let HitTruth::Obstacle(o) = hit else {
        return false;
    };
    let parts = &world.obstacles()[o as usize].parts;
    parts.iter().any(|p| {
        matches!(
            p.shape,
            PartShape::Cylinder { .. } | PartShape::Sphere { .. }
        )
    })
}

fn compare_scans(world: &World, a: &Scan, b: &Scan, glass_first: &[bool], tally: &mut ScanTally) {
    assert_eq!(a.beams.len(), b.beams.len());
    for (i, (x, y)) in a.beams.iter().zip(&b.beams).enumerate() {
        tally.values += 1;
        assert_eq!((x.angle_rad, x.t_s), (y.angle_rad, y.t_s));
        let (tx, ty) = (a.truth[i], b.truth[i]);
        tally.echoes += usize::from(matches!(x.reading, Reading::Range(_)));
        if x.reading == y.reading && tx.hit == ty.hit {
            continue;
        }
        let diff = match (tx.range_m, ty.range_m) {
            (Some(p), Some(q)) => (p - q).abs(),
            _ => f64::INFINITY,
        };
        let one_step = match (x.reading, y.reading) {
            (Reading::Range(p), Reading::Range(q)) => {
                ((p - q).abs() - a.units.step_m()).abs() < 1e-9
            }
            _ => false,
        };
        if tx.hit == ty.hit && one_step && diff <= 2e-5 {
            tally.boundary += 1;
        } else if glass_first[i] {
            tally.glass += 1;
        } else if (is_round(world, tx.hit) || is_round(world, ty.hit))
            && (tx.hit != ty.hit || diff <= 4.0 * GJK_M)
        {
            tally.gjk += 1;
        } else {
            tally.other.push(format!(
                "scan {} beam {i}: {x:?} {tx:?} vs {y:?} {ty:?}",
                a.index
            ));
        }
    }
}

/// Scans of `world` from set-ups drawn with `seed` in every variant and
/// both units, driving and turning (so the beams' origins spread over a
/// scan and people walk), through rapier and through the scene caster.
fn scans_through_both(mut world: World, seed: u64, tally: &mut ScanTally) {
    let mut scene = SceneCaster::new(&world);
    for (k, variant) in Variant::ALL.into_iter().enumerate() {
        for units in [Units::Mm, Units::Cm] {
            let s = setup(&world, Key::new(seed, (k as u64, units as u64), 0));
            // Thin rays: a spot's sub-rays are casts like any other, and
            // where one grazes an edge the merged range moves with
            // rapier's own error.
            let mut config = LaserConfig::new(variant, units, s.mount, 3);
            config.echo = EchoModel::IDEAL;
            let laser = Lms200Sim::new(config);
            let mut a = Scan::with_variant(variant, units);
            let mut b = a.clone();
            let pose_at = |t: f64| Pose2::new(s.pose.x + 1.2 * t, s.pose.y, s.pose.yaw + 0.6 * t);
            for scan in 0..6u32 {
                let t0 = s.t_s + 0.03 * f64::from(scan);
                laser.measure(&mut world, u64::from(scan), t0, &pose_at, &mut a);
                laser.measure(&mut scene, u64::from(scan), t0, &pose_at, &mut b);
                let glass_first: Vec<bool> = b
                    .beams
                    .iter()
                    .map(|beam| {
                        let sensor = laser.sensor_pose(&pose_at(beam.t_s));
                        let dir = sensor * scan::beam_direction_sensor(beam.angle_rad);
                        let hit = scene.cast(&(sensor * Point3::origin()), &dir, 90.0, None);
                        hit.is_some_and(|h| h.optics.glass.is_some())
                    })
                    .collect();
                compare_scans(&world, &a, &b, &glass_first, tally);
            }
        }
    }
}

fn report_scans(what: &str, tally: &ScanTally) {
    println!(
        "{what}: {} values, {} echoes; {} one step apart at a rounding boundary, {} on \
         cylinders or balls (rapier's imprecise casts), {} through glass at a cell's edge, \
         {} other differences",
        tally.values,
        tally.echoes,
        tally.boundary,
        tally.gjk,
        tally.glass,
        tally.other.len()
    );
    for m in tally.other.iter().take(10) {
        println!("  {m}");
    }
}

/// Glass walls (panes between pillars, one without) before boxes, and a
/// walker behind the glass: every beam that returns through or off a pane
/// is continued past it.
const GLASS_ROOM: &str = r#"
[[obstacle]]
id = "front"
kind = "glass_wall"
from = [3, -4]
to = [3, 4]
pillar_spacing_m = 1.7
[[obstacle]]
id = "side"
kind = "glass_wall"
from = [3.5, 2.5]
to = [9, 2.5]
[[obstacle]]
id = "back"
kind = "wall"
points = [[9, -4], [9, 4]]
[[obstacle]]
id = "crate"
kind = "box"
at = [5, -1]
yaw_deg = 30
size_m = [0.8, 0.6, 0.9]
[[obstacle]]
id = "walker"
kind = "person"
walk = { path = [[4, -2], [8, 1.5]], speed_mps = 1.0 }
"#;

#[test]
fn the_scanner_reads_the_same_scans_through_glass_with_either_caster() {
    let world = World::parse(GLASS_ROOM, Path::new("glass_room.toml")).unwrap();
    let mut tally = ScanTally::default();
    scans_through_both(world, 31, &mut tally);
    report_scans("glass room", &tally);
    assert!(tally.other.is_empty() && tally.gjk == 0);
    assert!(tally.echoes > 500, "{}", tally.echoes);
}

#[test]
fn the_scanner_reads_the_same_scans_of_the_bundled_worlds_with_either_caster() {
    let mut tally = ScanTally::default();
    for name in ["glass_bridge", "hospital_ward", "nist_hallway", "stairwell"] {
        let world = World::load(&worlds_dir().join(format!("{name}.toml"))).unwrap();
        scans_through_both(world, 21, &mut tally);
    }
    report_scans("bundled worlds", &tally);
    assert!(tally.other.is_empty());
    // A pane's cell edge is within rapier's error of a beam rarely.
    assert!(tally.glass <= tally.values / 5000, "{}", tally.glass);
}

/// Chairs from the bundled mesh before a wall, turned every which way.
const MESH_ROOM: &str = r#"
[[obstacle]]
id = "back"
kind = "wall"
points = [[7, -4], [7, 4]]
[[obstacle]]
id = "chair_1"
kind = "mesh"
file = "meshes/chair.obj"
at = [3, -1]
yaw_deg = 25
[[obstacle]]
id = "chair_2"
kind = "mesh"
file = "meshes/chair.obj"
at = [4, 1]
yaw_deg = 200
[[obstacle]]
id = "chair_3"
kind = "mesh"
file = "meshes/chair.obj"
at = [5.5, 0]
yaw_deg = 90
"#;

#[test]
fn the_scanner_reads_the_same_scans_of_mesh_chairs_with_either_caster() {
    let world = World::parse(MESH_ROOM, &worlds_dir().join("mesh_room.toml")).unwrap();
    assert_eq!(world.obstacles()[1].parts.len(), 72);
    let mut tally = ScanTally::default();
    scans_through_both(world, 41, &mut tally);
    report_scans("mesh room", &tally);
    assert!(tally.other.is_empty() && tally.gjk == 0);
    assert!(tally.echoes > 500, "{}", tally.echoes);
}
