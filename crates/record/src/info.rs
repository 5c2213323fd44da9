//! What a recording says about the run that made it: written as MCAP
//! metadata and attachments at the start of the file, so that even a
//! recording cut short keeps it.

use std::collections::BTreeMap;
use std::path::Path;

use map::MapConfig;
use scan::{Mount, Units, Variant};

/// The name of the metadata record describing the run.
pub const RUN_METADATA: &str = "cowcatcher.run";
/// The name of the metadata record written when the recording is closed.
pub const TOTALS_METADATA: &str = "cowcatcher.recording";
/// The attachment holding the scenario file's text.
pub const SCENARIO_ATTACHMENT: &str = "scenario.toml";
/// The attachment holding the world file's text.
pub const WORLD_ATTACHMENT: &str = "world.toml";
/// The attachment holding the final report (JSON), written at the end.
pub const REPORT_ATTACHMENT: &str = "report.json";
/// The value of the `format` key: bumped when the layout changes.
pub const FORMAT: &str = "cowcatcher-recording/1";

/// A text file the run was built from: its path as given, and its text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TextFile {
    /// The path the run read it from.
    pub path: String,
    /// Its content.
    pub text: String,
}

impl TextFile {
    /// Reads a file.
    pub fn read(path: &Path) -> std::io::Result<TextFile> {
        Ok(TextFile {
            path: path.display().to_string(),
            text: std::fs::read_to_string(path)?,
        })
    }
}

/// Where the scans came from and how to rebuild what was done with them.
#[derive(Clone, Debug, PartialEq)]
pub struct RunInfo {
    /// Where the scans came from: `simulation`, `lms200`, `replay`, ….
    pub source: String,
    /// The scanner's variant.
    pub variant: Variant,
    /// The scanner's range units.
    pub units: Units,
    /// The scanner's mount on the vehicle.
    pub mount: Mount,
    /// The mapper's configuration, when the run mapped.
    pub map: Option<MapConfig>,
    /// The scenario file, for a scenario run.
    pub scenario: Option<TextFile>,
    /// The world file, for a simulated run.
    pub world: Option<TextFile>,
    /// The run's seed, for a simulated run.
    pub seed: Option<u64>,
    /// The program and its version, e.g. `cowcatcher 0.1.0`.
    pub program: String,
    /// Anything else worth keeping (device serial number, port, baud…).
    pub extra: BTreeMap<String, String>,
    /// The Unix time of the scans' clock's zero, when it is a wall clock
    /// (a device's: when its port was opened). A ROS 2 bag is stamped on
    /// the wall clock, as ROS stamps; a simulated run's clock starts at 0
    /// (ROS's simulated time).
    pub clock_unix_s: Option<f64>,
}

impl RunInfo {
    /// A run from `source` with a scanner of this variant, units and mount,
    /// and nothing else known yet.
    pub fn new(source: &str, variant: Variant, units: Units, mount: Mount) -> RunInfo {
        RunInfo {
            source: source.into(),
            variant,
            units,
            mount,
            map: None,
            scenario: None,
            world: None,
            seed: None,
            program: String::new(),
            extra: BTreeMap::new(),
            clock_unix_s: None,
        }
    }

    /// The key-value pairs of the run's metadata record.
    pub(crate) fn to_metadata(&self) -> BTreeMap<String, String> {
        let mut m = self.extra.clone();
        m.insert("format".into(), FORMAT.into());
        m.insert("source".into(), self.source.clone());
        m.insert("variant".into(), self.variant.to_string());
        m.insert("units".into(), self.units.to_string());
        m.insert("mount".into(), json(&self.mount));
        if let Some(config) = &self.map {
            m.insert("map".into(), json(config));
        }
        if let Some(f) = &self.scenario {
            m.insert("scenario_path".into(), f.path.clone());
        }
        if let Some(f) = &self.world {
            m.insert("world_path".into(), f.path.clone());
        }
        if let Some(seed) = self.seed {
            m.insert("seed".into(), seed.to_string());
        }
        if !self.program.is_empty() {
            m.insert("program".into(), self.program.clone());
        }
        m
    }
}

/// JSON of a metadata value. Mount and MapConfig hold only numbers: they
/// always serialize.
fn json<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_default()
}
