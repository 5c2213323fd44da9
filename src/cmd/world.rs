//! `cowcatcher world check|export`.

use std::path::PathBuf;
use std::process::ExitCode;

/// The `world` subcommands.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Validate world files.
    Check {
        /// World files (TOML).
        files: Vec<PathBuf>,
    },
}

/// Runs a `world` subcommand.
pub fn run(command: Command) -> anyhow::Result<ExitCode> {
    match command {
        Command::Check { files } => anyhow::bail!("world check is not built yet ({} files)", files.len()),
    }
}
