//! `cowcatcher`: a test bench for a tilted SICK LMS 200 and its 2.5D world model.
//!
//! Without a subcommand it runs every bundled scenario (`cowcatcher run`).

mod cmd;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A test bench for the "cowcatcher": one SICK LMS 200 tilted down toward the
/// direction of motion, and the 2.5D map it builds.
#[derive(Parser)]
#[command(name = "cowcatcher", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run scenarios (all bundled ones by default) and judge the maps.
    Run(cmd::run::Args),
    /// Simulate one scan of a world from a pose and a mount.
    Scan(cmd::scan::Args),
    /// Check world files, or export their geometry.
    #[command(subcommand)]
    World(cmd::world::Command),
    /// The LMS 200 on a serial line: serve a virtual one, dump scans, print status.
    #[command(subcommand)]
    Lms200(cmd::lms200::Command),
    /// Map from a live LMS 200 on a moving robot, posed by its odometry (and judge the map against a scenario).
    Map(cmd::map::Args),
    /// Render a figure of a scenario: the map from above, in 3D, or the last scan.
    Render(cmd::render::Args),
    /// Sweep the mount (tilt × height × speed) over scenarios, or merge shards of a sweep.
    Sweep(cmd::sweep::Args),
    /// Replay a recording (MCAP) through the mapper, and the judge when it holds ground truth.
    Replay(cmd::replay::Args),
    /// Fit the map's fusion constants on simulated runs (cross-validated) and write them as a map-config file.
    Calibrate(cmd::calibrate::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Run(args)) => cmd::run::run(args),
        Some(Command::Scan(args)) => cmd::scan::run(args),
        Some(Command::World(command)) => cmd::world::run(command),
        Some(Command::Lms200(command)) => cmd::lms200::run(command),
        Some(Command::Map(args)) => cmd::map::run(args),
        Some(Command::Render(args)) => cmd::render::run(args),
        Some(Command::Sweep(args)) => cmd::sweep::run(args),
        Some(Command::Replay(args)) => cmd::replay::run(args),
        Some(Command::Calibrate(args)) => cmd::calibrate::run(args),
        None => cmd::run::run(cmd::run::Args::default()),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
