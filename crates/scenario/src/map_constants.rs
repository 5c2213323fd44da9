//! The map's fusion constants as a file of their own (`MAPCONFIG.toml`):
//! what `cowcatcher calibrate` writes and `run`, `replay`, `sweep` and
//! `map` load with `--map-config`.
//!
//! ```toml
//! # comments say where the constants came from
//! [sensor]
//! hit_rise = 0.3            # confidence a return adds
//! pass_fall = 0.08          # confidence a contradicting pass takes
//! pass_under_fall = 0.04    # ... a pass beneath an overhang
//! max_confidence = 1.0      # the ceiling
//! occupied_threshold = 0.5  # evidence counts from here
//! ```
//!
//! Every key is optional (the mapper's default where missing); any other
//! key, a value out of range, or constants that disagree (a threshold
//! above the ceiling) are errors naming the file, line and column.

use std::path::Path;

use map::SensorModel;
use tomlread::{Check, Document, Errors};

use crate::ScenarioError;

/// The constants a map-config file may set, in the order written.
pub const KEYS: [&str; 5] = [
    "hit_rise",
    "pass_fall",
    "pass_under_fall",
    "max_confidence",
    "occupied_threshold",
];

/// The fusion constants a map-config file sets.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MapConstants {
    /// [`SensorModel::hit_rise`].
    pub hit_rise: f64,
    /// [`SensorModel::pass_fall`].
    pub pass_fall: f64,
    /// [`SensorModel::pass_under_fall`].
    pub pass_under_fall: f64,
    /// [`SensorModel::max_confidence`].
    pub max_confidence: f64,
    /// [`SensorModel::occupied_threshold`].
    pub occupied_threshold: f64,
}

impl MapConstants {
    /// The constants of `sensor`.
    pub fn of(sensor: &SensorModel) -> MapConstants {
        MapConstants {
            hit_rise: sensor.hit_rise,
            pass_fall: sensor.pass_fall,
            pass_under_fall: sensor.pass_under_fall,
            max_confidence: sensor.max_confidence,
            occupied_threshold: sensor.occupied_threshold,
        }
    }

    /// Sets them in `sensor`, leaving its tolerances and range as they are.
    pub fn apply(&self, sensor: &mut SensorModel) {
        sensor.hit_rise = self.hit_rise;
        sensor.pass_fall = self.pass_fall;
        sensor.pass_under_fall = self.pass_under_fall;
        sensor.max_confidence = self.max_confidence;
        sensor.occupied_threshold = self.occupied_threshold;
    }

    /// `sensor` with them.
    pub fn applied(&self, mut sensor: SensorModel) -> SensorModel {
        self.apply(&mut sensor);
        sensor
    }

    /// Them in the order of [`KEYS`].
    pub fn values(&self) -> [f64; 5] {
        [
            self.hit_rise,
            self.pass_fall,
            self.pass_under_fall,
            self.max_confidence,
            self.occupied_threshold,
        ]
    }

    /// The file for them, after `header` (each of its lines written as a
    /// comment).
    pub fn to_toml(&self, header: &str) -> String {
        let mut text: String = header.lines().map(|l| format!("# {l}\n")).collect();
        text.push_str("[sensor]\n");
        for (key, value) in KEYS.iter().zip(self.values()) {
            text.push_str(&format!("{key} = {value}\n"));
        }
        text
    }
}

impl Default for MapConstants {
    fn default() -> MapConstants {
        MapConstants::of(&SensorModel::default())
    }
}

/// Reads a map-config file: the mapper's default constants where it gives none.
pub fn load(path: &Path) -> Result<MapConstants, ScenarioError> {
    let doc = Document::read(path).map_err(Errors::from)?;
    parse_document(&doc)
}

/// [`load`] from text; `path` names it in errors.
pub fn parse(text: &str, path: &Path) -> Result<MapConstants, ScenarioError> {
    parse_document(&Document::new(path, text))
}

fn parse_document(doc: &Document) -> Result<MapConstants, ScenarioError> {
    let reader = doc.reader()?;
    let top = reader.root();
    let mut sensor = SensorModel::default();
    let at = top.get("sensor").map_or(0..0, |v| v.span());
    if let Some(t) = top.opt_table("sensor", "[sensor]") {
        let d = sensor;
        sensor.hit_rise = t.f64_or("hit_rise", d.hit_rise, Check::positive_at_most(10.0));
        sensor.pass_fall = t.f64_or("pass_fall", d.pass_fall, Check::range(0.0, 10.0));
        sensor.pass_under_fall = t.f64_or(
            "pass_under_fall",
            d.pass_under_fall,
            Check::range(0.0, 10.0),
        );
        sensor.max_confidence = t.f64_or(
            "max_confidence",
            d.max_confidence,
            Check::positive_at_most(100.0),
        );
        sensor.occupied_threshold = t.f64_or(
            "occupied_threshold",
            d.occupied_threshold,
            Check::positive_at_most(100.0),
        );
        t.finish();
    }
    top.finish();
    reader.finish()?;
    sensor
        .validated()
        .map(|s| MapConstants::of(&s))
        .map_err(|e| Errors::from(doc.error_at(at, e.to_string())).into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_file_reads_back_and_missing_keys_keep_the_defaults() {
        let mut sensor = MapConstants::default();
        (sensor.hit_rise, sensor.pass_fall, sensor.occupied_threshold) = (0.45, 0.12, 0.6);
        let text = sensor.to_toml("fitted on a.toml\nand b.toml");
        assert!(
            text.starts_with("# fitted on a.toml\n# and b.toml\n[sensor]\nhit_rise = 0.45\n"),
            "{text}"
        );
        assert_eq!(parse(&text, Path::new("m.toml")).unwrap(), sensor);
        let partial = parse("[sensor]\npass_fall = 0.1\n", Path::new("m.toml")).unwrap();
        assert_eq!(partial.pass_fall, 0.1);
        assert_eq!(partial.hit_rise, SensorModel::default().hit_rise);
        assert_eq!(
            parse("", Path::new("m.toml")).unwrap(),
            MapConstants::default()
        );
        // Applied, they leave the rest of a sensor model alone.
        let mut model = SensorModel {
            range_limit_m: 4.0,
            ..SensorModel::default()
        };
        sensor.apply(&mut model);
        assert_eq!((model.hit_rise, model.range_limit_m), (0.45, 4.0));
    }

    #[test]
    fn bad_files_name_the_line_and_column() {
        let cases = [
            ("[sensor]\nhit_rise = -1\n", "m.toml:2:12:"),
            ("[sensor]\nhit_ryse = 0.3\n", "m.toml:2:1:"),
            ("[sensor]\noccupied_threshold = 2\n", "m.toml:1:1:"),
            ("[sensors]\n", "m.toml:1:2:"),
        ];
        for (text, at) in cases {
            let message = parse(text, Path::new("m.toml")).unwrap_err().to_string();
            assert!(message.starts_with(at), "{text:?}: {message}");
        }
    }
}
