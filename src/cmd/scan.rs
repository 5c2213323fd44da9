//! `cowcatcher scan`: one simulated scan of a world, as JSON or a summary.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use scan::{HitTruth, Mount, Pose2, Reading, Scan, ScanSource, Units, Variant};
use serde_json::json;
use sim::{Drive, EchoModel, LaserConfig, NoiseModel, OdometryModel, SimSource};
use world::World;

/// Arguments of `cowcatcher scan`.
#[derive(clap::Args)]
pub struct Args {
    /// The world file.
    pub world: PathBuf,
    /// The vehicle's pose: x and y in metres, heading in degrees.
    #[arg(
        long,
        value_name = "X,Y,YAW_DEG",
        allow_hyphen_values = true,
        default_value = "0,0,0"
    )]
    pub pose: String,
    /// Downward tilt of the scan plane, degrees (0 horizontal).
    #[arg(long, allow_hyphen_values = true)]
    pub tilt_deg: f64,
    /// Height of the scan centre above the floor, metres.
    #[arg(long)]
    pub height_m: f64,
    /// Forward offset of the scanner on the vehicle, metres.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub forward_m: f64,
    /// Lateral offset of the scanner (positive left), metres.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub lateral_m: f64,
    /// Field of view: 180 or 100 degrees.
    #[arg(long, default_value_t = 180.0)]
    pub fov_deg: f64,
    /// Angular resolution: 1, 0.5 or 0.25 degrees (0.25 with the 100° field only).
    #[arg(long, default_value_t = 0.5)]
    pub res_deg: f64,
    /// Range units: mm (to 8.183 m) or cm (to 81.83 m).
    #[arg(long, default_value = "mm")]
    pub units: Units,
    /// Seed of the device's noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Range noise (σ 5 mm, systematic error within ±15 mm): on or off.
    #[arg(long, default_value = "on", value_parser = ["on", "off"])]
    pub noise: String,
    /// Glass returns, passes and mirrors (by where and at what angle a beam meets a pane): on, or off (panes opaque).
    #[arg(long, default_value = "on", value_parser = ["on", "off"])]
    pub glass: String,
    /// Thin rays that every surface answers as at normal incidence, instead
    /// of the real beam (a 4.4 mrad spot whose echoes merge at edges, and
    /// echoes that weaken with the angle of incidence).
    #[arg(long)]
    pub ideal: bool,
    /// The true mount's extra downward tilt over the one given, degrees:
    /// the device looks that much further down than `--tilt-deg` says,
    /// and `points_m` shows where the stated mount puts its returns.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub tilt_error_deg: f64,
    /// The true mount's extra roll, degrees.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub roll_error_deg: f64,
    /// The true mount's extra height, metres.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub height_error_m: f64,
    /// The beam's full divergence, milliradians (the LMS 200's: 4.4).
    #[arg(long, default_value_t = 4.4)]
    pub divergence_mrad: f64,
    /// The time of the scan, seconds (people walk).
    #[arg(long, default_value_t = 0.0)]
    pub t_s: f64,
    /// Print the scan as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `cowcatcher scan`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let pose = parse_pose(&args.pose)?;
    let variant = Variant::from_degrees(args.fov_deg, args.res_deg)?;
    let mount = Mount {
        forward_m: args.forward_m,
        lateral_m: args.lateral_m,
        ..Mount::from_tilt_height_deg(args.tilt_deg, args.height_m)?
    }
    .validated()?;
    let world = World::load(&args.world)?;
    let true_mount = true_mount(&mount, &args)?;
    let mut laser = LaserConfig::new(variant, args.units, true_mount, args.seed);
    if args.noise == "off" {
        laser.noise = NoiseModel::off();
    }
    laser.glass = args.glass == "on";
    laser.echo = echo_model(args.ideal, args.divergence_mrad)?;
    let scan = measure(world.clone(), laser, pose, args.t_s);
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&scan_json(&scan, &world, &args, pose, &mount))?
        );
    } else {
        print!("{}", summary(&scan, &world, &args, pose));
    }
    Ok(ExitCode::SUCCESS)
}

/// The mount the device truly has: the stated one moved by the `--*-error`
/// offsets.
fn true_mount(stated: &Mount, args: &Args) -> anyhow::Result<Mount> {
    scenario::MountOffsets {
        tilt_deg: args.tilt_error_deg,
        roll_deg: args.roll_error_deg,
        height_m: args.height_error_m,
        ..Default::default()
    }
    .moved(stated)
    .validated()
    .context("the mount with its --*-error offsets")
}

/// The beam `--ideal` and `--divergence-mrad` ask for.
fn echo_model(ideal: bool, divergence_mrad: f64) -> anyhow::Result<EchoModel> {
    if !(divergence_mrad.is_finite() && (0.0..=100.0).contains(&divergence_mrad)) {
        anyhow::bail!("--divergence-mrad must be between 0 and 100, not {divergence_mrad}");
    }
    Ok(EchoModel::chosen(ideal, divergence_mrad * 1e-3))
}

fn parse_pose(text: &str) -> anyhow::Result<Pose2> {
    let parts: Vec<f64> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--pose `{text}` is not X,Y,YAW_DEG (three numbers)"))?;
    match parts[..] {
        [x, y, yaw_deg] if parts.iter().all(|v| v.is_finite()) => {
            Ok(Pose2::new(x, y, yaw_deg.to_radians()))
        }
        _ => anyhow::bail!("--pose `{text}` is not X,Y,YAW_DEG (three finite numbers)"),
    }
}

/// One scan from a vehicle standing at `pose`, the scan starting at `t_s`.
fn measure(world: World, laser: LaserConfig, pose: Pose2, t_s: f64) -> Scan {
    let mut source = SimSource::new(
        world,
        laser,
        Drive::stationary(pose),
        OdometryModel::default(),
        Some(t_s),
    );
    source.skip_to(t_s);
    let mut scan = Scan::with_variant(laser.variant, laser.units);
    match source.next_scan(&mut scan) {
        Ok(_) => scan,
        Err(never) => match never {},
    }
}

fn hit_id(hit: HitTruth, world: &World) -> Option<&str> {
    match hit {
        HitTruth::Obstacle(i) => world.obstacles().get(i as usize).map(|o| o.id.as_str()),
        _ => None,
    }
}

fn hit_kind(hit: HitTruth) -> &'static str {
    match hit {
        HitTruth::Nothing => "nothing",
        HitTruth::Floor => "floor",
        HitTruth::Obstacle(_) => "obstacle",
    }
}

fn scan_json(
    scan: &Scan,
    world: &World,
    args: &Args,
    pose: Pose2,
    stated: &Mount,
) -> serde_json::Value {
    let r6 = |x: f64| (x * 1e6).round() / 1e6;
    let point = |b: &scan::Beam| {
        b.reading.range_m().map(|r| {
            let p = map::beam_endpoint_world(&pose, stated, b.angle_rad, r);
            [r6(p.x), r6(p.y), r6(p.z)]
        })
    };
    json!({
        "world": args.world.display().to_string(),
        "variant": scan.variant.to_string(),
        "units": scan.units.to_string(),
        "pose": { "x_m": pose.x, "y_m": pose.y, "yaw_deg": pose.yaw.to_degrees() },
        "mount": { "tilt_deg": args.tilt_deg, "height_m": args.height_m, "forward_m": args.forward_m, "lateral_m": args.lateral_m },
        "seed": args.seed,
        "noise": args.noise == "on",
        "glass": args.glass == "on",
        "ideal": args.ideal,
        "mount_error": { "tilt_deg": args.tilt_error_deg, "roll_deg": args.roll_error_deg, "height_m": args.height_error_m },
        "points_m": scan.beams.iter().map(point).collect::<Vec<_>>(),
        "divergence_mrad": if args.ideal { 0.0 } else { args.divergence_mrad },
        "angles_deg": scan.beams.iter().map(|b| r6(b.angle_rad.to_degrees())).collect::<Vec<_>>(),
        "ranges_m": scan.beams.iter().map(|b| b.reading.range_m()).collect::<Vec<_>>(),
        "status": scan.beams.iter().map(|b| b.reading.status()).collect::<Vec<_>>(),
        "t_s": scan.beams.iter().map(|b| r6(b.t_s)).collect::<Vec<_>>(),
        "hit": scan.truth.iter().map(|t| hit_id(t.hit, world)).collect::<Vec<_>>(),
        "hit_kind": scan.truth.iter().map(|t| hit_kind(t.hit)).collect::<Vec<_>>(),
        "true_range_m": scan.truth.iter().map(|t| t.range_m.map(r6)).collect::<Vec<_>>(),
        "mixed": scan.truth.iter().map(|t| t.mixed).collect::<Vec<_>>(),
        "echo": scan.truth.iter().map(|t| r6(t.echo)).collect::<Vec<_>>(),
    })
}

fn summary(scan: &Scan, world: &World, args: &Args, pose: Pose2) -> String {
    use std::collections::BTreeMap;
    use std::fmt::Write as _;
    let mut out = String::new();
    let echoes: Vec<f64> = scan
        .beams
        .iter()
        .filter_map(|b| b.reading.range_m())
        .collect();
    let count = |r: Reading| scan.beams.iter().filter(|b| b.reading == r).count();
    let _ = writeln!(
        out,
        "{} scan of {} from ({:.3}, {:.3}) heading {:.1}°, tilt {}° at {} m",
        scan.variant,
        args.world.display(),
        pose.x,
        pose.y,
        pose.yaw.to_degrees(),
        args.tilt_deg,
        args.height_m
    );
    let _ = writeln!(
        out,
        "  {} values: {} echoes, {} no echo, {} dazzled, {} invalid",
        scan.beams.len(),
        echoes.len(),
        count(Reading::NoEcho),
        count(Reading::Dazzled),
        count(Reading::Invalid)
    );
    if let (Some(min), Some(max)) = (
        echoes.iter().copied().reduce(f64::min),
        echoes.iter().copied().reduce(f64::max),
    ) {
        let _ = writeln!(out, "  ranges {min:.3} m to {max:.3} m");
    }
    let centre = scan.variant.values() / 2;
    if let Some(b) = scan.beams.get(centre) {
        let reading = b
            .reading
            .range_m()
            .map_or_else(|| b.reading.status().to_string(), |r| format!("{r:.3} m"));
        let _ = writeln!(
            out,
            "  centre beam ({:.1}°): {reading}",
            b.angle_rad.to_degrees()
        );
    }
    let mut hits: BTreeMap<&str, usize> = BTreeMap::new();
    for (beam, truth) in scan.beams.iter().zip(&scan.truth) {
        if beam.reading.range_m().is_some() {
            *hits
                .entry(hit_id(truth.hit, world).unwrap_or(hit_kind(truth.hit)))
                .or_default() += 1;
        }
    }
    for (what, n) in hits {
        let _ = writeln!(out, "  {n:4} echoes from {what}");
    }
    out
}
