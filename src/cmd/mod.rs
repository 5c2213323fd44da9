//! One module per subcommand: its arguments, the calls into the crates that
//! do the work, and what it prints; `recording` holds the recording options
//! that `run` and `lms200` share.

pub mod calibrate;
pub mod lms200;
pub mod map;
pub mod recording;
pub mod render;
pub mod replay;
pub mod replay_log;
pub mod run;
pub mod scan;
pub mod sweep;
pub mod world;

/// `--map-config`: the map's fusion constants from a file.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct MapConfigArg {
    /// The map's fusion constants (confidence rise and fall, threshold)
    /// from a map-config file, as `cowcatcher calibrate --out` writes it,
    /// instead of the defaults.
    #[arg(long, value_name = "MAPCONFIG.toml")]
    pub map_config: Option<std::path::PathBuf>,
}

impl MapConfigArg {
    /// The file's constants, if one was named.
    pub fn load(&self) -> anyhow::Result<Option<scenario::map_constants::MapConstants>> {
        self.map_config
            .as_deref()
            .map(|p| scenario::map_constants::load(p).map_err(anyhow::Error::from))
            .transpose()
    }
}
