//! `cowcatcher scan`: one simulated scan, as JSON or a summary.

use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `cowcatcher scan`.
#[derive(clap::Args)]
pub struct Args {
    /// The world file.
    pub world: PathBuf,
}

/// Runs `cowcatcher scan`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    anyhow::bail!("scan is not built yet ({})", args.world.display())
}
