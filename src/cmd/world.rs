//! `cowcatcher world check|export|import|plan`: validate world files,
//! export their geometry, import a building's mesh, draw its plan.

use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context as _;
use world::{Kind, World};

/// The `world` subcommands.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Validate world files: a summary of each good one, every error of
    /// each bad one (`path:line:column: message`).
    Check {
        /// World files (TOML).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Write a world's geometry as Wavefront OBJ: one object per obstacle,
    /// named by its id, and one for the floor (z up).
    Export {
        /// The world file (TOML).
        file: PathBuf,
        /// Where to write the OBJ file.
        #[arg(long, value_name = "OUT")]
        obj: PathBuf,
        /// The time to place walking people at, seconds.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        time_s: f64,
    },
    /// Turn a building's mesh (OBJ, STL or glTF) into a world: one `mesh`
    /// obstacle per object (a glTF node), its id from the object's name,
    /// its kind from the name (a wall, a table, glass_wall, ...) or a
    /// mapping file.
    Import {
        /// The mesh file (`.obj`, `.stl`, `.gltf` or `.glb`).
        file: PathBuf,
        /// Where to write the world file (TOML).
        #[arg(long, value_name = "WORLD.toml")]
        out: PathBuf,
        /// The mesh's up axis: z, or y (most modelling tools' default);
        /// by default y for glTF (its specification's), z for OBJ and STL.
        #[arg(long, value_parser = ["z", "y"])]
        up: Option<String>,
        /// Rules for kinds by name, tried first: one `pattern = "kind"` a
        /// line (the pattern a part of the object's name).
        #[arg(long, value_name = "MAP")]
        kinds: Option<PathBuf>,
    },
    /// Draw a world's building plan as a ROS map_server map (a YAML file
    /// and the PGM image it names, beside it): its structure's cells
    /// occupied (walls, doors, glass, pillars, handrails, fountains,
    /// drop-offs, meshes; `--kinds` for others), the rest of its floor
    /// free. The a priori map `run --prior` and a scenario's `[prior]` read.
    Plan {
        /// The world file (TOML).
        file: PathBuf,
        /// Where to write the YAML (the image: the same name, `.pgm`).
        #[arg(long, value_name = "PLAN.yaml")]
        out: PathBuf,
        /// The side of a cell, metres.
        #[arg(long, default_value_t = 0.05)]
        resolution: f64,
        /// The kinds to draw, comma-separated (default: the structure).
        #[arg(long, value_delimiter = ',', value_name = "KIND,...")]
        kinds: Option<Vec<String>>,
        /// Draw what stands between the floor and this height, metres.
        #[arg(long, default_value_t = 2.0)]
        top_m: f64,
    },
}

/// Runs a `world` subcommand.
pub fn run(command: Command) -> anyhow::Result<ExitCode> {
    match command {
        Command::Check { files } => Ok(check(&files)),
        Command::Export { file, obj, time_s } => export(&file, &obj, time_s),
        Command::Import {
            file,
            out,
            up,
            kinds,
        } => import(&file, &out, up.as_deref(), kinds.as_deref()),
        Command::Plan {
            file,
            out,
            resolution,
            kinds,
            top_m,
        } => plan(&file, &out, resolution, kinds.as_deref(), top_m),
    }
}

/// Writes a world's plan as map_server's YAML and PGM.
fn plan(
    file: &Path,
    out: &Path,
    resolution_m: f64,
    kinds: Option<&[String]>,
    top_m: f64,
) -> anyhow::Result<ExitCode> {
    let kinds = match kinds {
        None => world::STRUCTURE.to_vec(),
        Some(names) => names
            .iter()
            .map(|n| {
                Kind::from_name(n.trim())
                    .with_context(|| format!("--kinds: `{n}` is not a kind of obstacle"))
            })
            .collect::<anyhow::Result<_>>()?,
    };
    let world = World::load(file)?;
    let options = world::PlanOptions {
        resolution_m,
        kinds,
        top_m,
    };
    let plan = world.plan(&options).with_context(|| {
        format!(
            "--resolution {resolution_m}: not a positive number, or the plan would be over {} cells a side",
            world::MAX_PLAN_CELLS
        )
    })?;
    let image = scenario::prior::plan_image(&plan);
    let pgm = out.with_extension("pgm");
    let pgm_name = pgm
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .context("--out must name a file")?;
    std::fs::write(&pgm, image.pgm()).with_context(|| format!("cannot write {}", pgm.display()))?;
    std::fs::write(out, image.yaml(&pgm_name))
        .with_context(|| format!("cannot write {}", out.display()))?;
    println!(
        "wrote {} and {}: {} × {} cells of {} m, {} occupied",
        out.display(),
        pgm.display(),
        plan.width,
        plan.height,
        resolution_m,
        plan.occupied_cells()
    );
    Ok(ExitCode::SUCCESS)
}

/// Writes the world of a mesh file and checks it loads.
fn import(
    file: &Path,
    out: &Path,
    up: Option<&str>,
    kinds: Option<&Path>,
) -> anyhow::Result<ExitCode> {
    let rules = match kinds {
        Some(map) => world::import::read_rules(map).map_err(anyhow::Error::msg)?,
        None => Vec::new(),
    };
    let text = world::import::world_text(file, out, up, &rules).map_err(anyhow::Error::msg)?;
    std::fs::write(out, &text).with_context(|| format!("cannot write {}", out.display()))?;
    let world = World::load(out)?;
    println!("wrote {}: {}", out.display(), summary(&world));
    Ok(ExitCode::SUCCESS)
}

/// Checks each file; fails if any is bad.
fn check(files: &[PathBuf]) -> ExitCode {
    let mut bad = 0;
    for path in files {
        match World::load(path) {
            Ok(world) => println!("ok  {}: {}", path.display(), summary(&world)),
            Err(err) => {
                bad += 1;
                eprintln!("{err}");
            }
        }
    }
    if bad == 0 {
        ExitCode::SUCCESS
    } else {
        eprintln!("{bad} of {} world file(s) have errors", files.len());
        ExitCode::FAILURE
    }
}

/// "N obstacles (2 wall, 1 door, ...)", kinds in [`Kind::ALL`] order.
fn summary(world: &World) -> String {
    let obstacles = world.obstacles();
    let counts: Vec<String> = Kind::ALL
        .iter()
        .filter_map(|&kind| {
            let n = obstacles.iter().filter(|o| o.kind == kind).count();
            (n > 0).then(|| format!("{n} {kind}"))
        })
        .collect();
    let noun = if obstacles.len() == 1 {
        "obstacle"
    } else {
        "obstacles"
    };
    if counts.is_empty() {
        format!("{} {noun}", obstacles.len())
    } else {
        format!("{} {noun} ({})", obstacles.len(), counts.join(", "))
    }
}

fn export(file: &Path, out: &Path, time_s: f64) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        time_s.is_finite(),
        "--time-s must be a finite number of seconds"
    );
    let mut world = World::load(file)?;
    world.set_time(time_s);
    let create = || format!("cannot write {}", out.display());
    let mut writer = BufWriter::new(File::create(out).with_context(create)?);
    world.write_obj(&mut writer).with_context(create)?;
    writer.flush().with_context(create)?;
    println!(
        "wrote {}: {} objects (the floor and {} obstacles)",
        out.display(),
        world.obstacles().len() + 1,
        world.obstacles().len()
    );
    Ok(ExitCode::SUCCESS)
}
