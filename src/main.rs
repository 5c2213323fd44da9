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
    /// Simulate one scan of a world from a pose and a mount.
    Scan(cmd::scan::Args),
    /// Check world files, or export their geometry.
    #[command(subcommand)]
    World(cmd::world::Command),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Scan(args)) => cmd::scan::run(args),
        Some(Command::World(command)) => cmd::world::run(command),
        None => Ok(ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
