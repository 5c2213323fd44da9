//! The project's own channels, as JSON: the lossless scan, the per-beam
//! ground truth and the raw telegrams. Foxglove reads them with the JSON
//! schemas below; replay reads them back into [`Scan`]s.

use serde::{Deserialize, Serialize};

use scan::{Attitude, Beam, BeamTruth, HitTruth, Motion, Pose2, Reading, Scan, Units, Variant};

/// A scan exactly as the source delivered it, beam for beam, with its
/// motion: what replay rebuilds a [`Scan`] from. Columns, one entry per
/// beam, in ascending angle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct ScanRecord {
    pub index: u64,
    pub variant: Variant,
    pub units: Units,
    pub t_s: f64,
    pub motion: Motion,
    /// Beam angles in the device's 0°–180° frame, radians.
    pub angle_rad: Vec<f64>,
    /// Beam times, seconds.
    pub beam_t_s: Vec<f64>,
    /// Ranges, metres; `null` unless the status is `ok`.
    pub range_m: Vec<Option<f64>>,
    /// `ok`, `no_echo`, `dazzled` or `invalid`.
    pub status: Vec<String>,
    /// The body's pitch and roll an IMU measured during the scan; absent
    /// without an IMU (and in older recordings).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude: Option<Attitude>,
}

/// Why a recorded scan cannot be rebuilt.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub(crate) enum RecordShapeError {
    /// The columns disagree in length.
    #[error(
        "its columns hold {angles} angles, {times} times, {ranges} ranges and {statuses} statuses"
    )]
    Columns {
        angles: usize,
        times: usize,
        ranges: usize,
        statuses: usize,
    },
    /// A status word is unknown, or `ok` without a range.
    #[error("beam {beam} has status `{status}` with range {range:?}")]
    Reading {
        beam: usize,
        status: String,
        range: Option<f64>,
    },
    /// The truth's columns disagree with the scan.
    #[error("its truth holds {truth} beams for a scan of {beams}")]
    TruthLength { truth: usize, beams: usize },
    /// A hit word is unknown.
    #[error("truth beam {beam} has hit `{hit}`")]
    Hit { beam: usize, hit: String },
}

impl ScanRecord {
    /// The record of a scan (its truth is recorded apart).
    pub fn of(scan: &Scan) -> ScanRecord {
        ScanRecord {
            index: scan.index,
            variant: scan.variant,
            units: scan.units,
            t_s: scan.t_s,
            motion: scan.motion,
            angle_rad: scan.beams.iter().map(|b| b.angle_rad).collect(),
            beam_t_s: scan.beams.iter().map(|b| b.t_s).collect(),
            range_m: scan.beams.iter().map(|b| b.reading.range_m()).collect(),
            status: scan
                .beams
                .iter()
                .map(|b| b.reading.status().to_string())
                .collect(),
            attitude: scan.attitude,
        }
    }

    /// Rebuilds the scan into `scan` (truth cleared).
    pub fn fill(&self, scan: &mut Scan) -> Result<(), RecordShapeError> {
        let n = self.angle_rad.len();
        if self.beam_t_s.len() != n || self.range_m.len() != n || self.status.len() != n {
            return Err(RecordShapeError::Columns {
                angles: n,
                times: self.beam_t_s.len(),
                ranges: self.range_m.len(),
                statuses: self.status.len(),
            });
        }
        scan.reset(self.index, self.variant, self.units, self.t_s);
        scan.motion = self.motion;
        scan.attitude = self.attitude;
        for (i, status) in self.status.iter().enumerate() {
            let reading =
                reading_of(status, self.range_m[i]).ok_or_else(|| RecordShapeError::Reading {
                    beam: i,
                    status: status.clone(),
                    range: self.range_m[i],
                })?;
            scan.beams.push(Beam {
                angle_rad: self.angle_rad[i],
                t_s: self.beam_t_s[i],
                reading,
            });
        }
        Ok(())
    }
}

fn reading_of(status: &str, range_m: Option<f64>) -> Option<Reading> {
    match (status, range_m) {
        ("ok", Some(r)) => Some(Reading::Range(r)),
        ("no_echo", _) => Some(Reading::NoEcho),
        ("dazzled", _) => Some(Reading::Dazzled),
        ("invalid", _) => Some(Reading::Invalid),
        _ => None,
    }
}

/// The ground truth of one scan: per beam what its return came from and
/// the noise-free range, and the vehicle's true pose at the scan's end.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct TruthRecord {
    /// The scan's index.
    pub scan_index: u64,
    /// The scan's start, seconds.
    pub t_s: f64,
    /// The vehicle's true pose at the scan's end (the odometry in the scan
    /// may be noisy); `null` when the source did not say.
    pub true_pose: Option<Pose2>,
    /// `nothing`, `floor` or `obstacle`, per beam.
    pub hit: Vec<String>,
    /// The obstacle's index in the world, per beam; `null` unless `obstacle`.
    pub obstacle_index: Vec<Option<u32>>,
    /// The obstacle's id in the world file, per beam; `null` unless `obstacle`.
    pub obstacle_id: Vec<Option<String>>,
    /// Noise-free range, metres; `null` when nothing was hit.
    pub range_m: Vec<Option<f64>>,
    /// Whether the beam's range mixes two surfaces, per beam (absent in
    /// recordings made before the beam's spot was simulated).
    #[serde(default)]
    pub mixed: Vec<bool>,
    /// The echo's strength relative to the weakest detected, per beam
    /// (absent in older recordings).
    #[serde(default)]
    pub echo: Vec<f64>,
}

impl TruthRecord {
    /// The truth of a scan; `ids` names the world's obstacles by index.
    pub fn of(scan: &Scan, true_pose: Option<Pose2>, ids: &[String]) -> TruthRecord {
        let hit = |t: &BeamTruth| match t.hit {
            HitTruth::Nothing => "nothing",
            HitTruth::Floor => "floor",
            HitTruth::Obstacle(_) => "obstacle",
        };
        let index = |t: &BeamTruth| match t.hit {
            HitTruth::Obstacle(i) => Some(i),
            _ => None,
        };
        TruthRecord {
            scan_index: scan.index,
            t_s: scan.t_s,
            true_pose,
            hit: scan.truth.iter().map(|t| hit(t).to_string()).collect(),
            obstacle_index: scan.truth.iter().map(index).collect(),
            obstacle_id: scan
                .truth
                .iter()
                .map(|t| index(t).and_then(|i| ids.get(i as usize).cloned()))
                .collect(),
            range_m: scan.truth.iter().map(|t| t.range_m).collect(),
            mixed: scan.truth.iter().map(|t| t.mixed).collect(),
            echo: scan.truth.iter().map(|t| t.echo).collect(),
        }
    }

    /// Puts the truth into `scan`, which must have as many beams.
    pub fn fill(&self, scan: &mut Scan) -> Result<(), RecordShapeError> {
        let n = self.hit.len();
        if n != scan.beams.len() || self.obstacle_index.len() != n || self.range_m.len() != n {
            return Err(RecordShapeError::TruthLength {
                truth: n.min(self.obstacle_index.len()).min(self.range_m.len()),
                beams: scan.beams.len(),
            });
        }
        scan.truth.clear();
        for (i, hit) in self.hit.iter().enumerate() {
            let hit = match (hit.as_str(), self.obstacle_index[i]) {
                ("nothing", _) => HitTruth::Nothing,
                ("floor", _) => HitTruth::Floor,
                ("obstacle", Some(o)) => HitTruth::Obstacle(o),
                _ => {
                    return Err(RecordShapeError::Hit {
                        beam: i,
                        hit: hit.clone(),
                    });
                }
            };
            scan.truth.push(BeamTruth {
                hit,
                range_m: self.range_m[i],
                mixed: self.mixed.get(i).copied().unwrap_or(false),
                echo: self.echo.get(i).copied().unwrap_or(0.0),
            });
        }
        Ok(())
    }
}

/// One telegram as the host received it from the device.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct RawRecord {
    /// When the host received its last byte, seconds on the scans' clock.
    pub t_s: f64,
    /// The bytes, STX to CRC, as lowercase hexadecimal.
    pub data_hex: String,
}

/// Lowercase hexadecimal of `bytes`.
pub(crate) fn to_hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut s = String::with_capacity(bytes.len() * 2);
    for b in bytes {
        s.push(char::from(DIGITS[usize::from(b >> 4)]));
        s.push(char::from(DIGITS[usize::from(b & 15)]));
    }
    s
}

/// The bytes of a hexadecimal string, or `None` when it is not one.
pub(crate) fn from_hex(s: &str) -> Option<Vec<u8>> {
    let digit = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
    let s = s.as_bytes();
    if !s.len().is_multiple_of(2) {
        return None;
    }
    s.chunks(2)
        .map(|pair| Some(digit(pair[0])? << 4 | digit(pair[1])?))
        .collect()
}

/// JSON schema of [`ScanRecord`] (schema name `cowcatcher.Lms200Scan`).
pub(crate) const SCAN_SCHEMA: &str = r##"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "cowcatcher.Lms200Scan",
  "description": "One LMS 200 scan as the source delivered it, with the vehicle's odometry during it. Columns hold one entry per beam, in ascending angle (0 rad right, pi/2 ahead, pi left).",
  "type": "object",
  "required": ["index", "variant", "units", "t_s", "motion", "angle_rad", "beam_t_s", "range_m", "status"],
  "properties": {
    "index": {"type": "integer", "minimum": 0},
    "variant": {"type": "string", "description": "field/resolution in degrees, e.g. 180/0.5"},
    "units": {"type": "string", "enum": ["mm", "cm"]},
    "t_s": {"type": "number", "description": "scan start, seconds"},
    "motion": {
      "type": "object",
      "properties": {
        "start": {"$ref": "#/$defs/stamped_pose"},
        "end": {"$ref": "#/$defs/stamped_pose"}
      }
    },
    "angle_rad": {"type": "array", "items": {"type": "number"}},
    "beam_t_s": {"type": "array", "items": {"type": "number"}},
    "range_m": {"type": "array", "items": {"type": ["number", "null"]}},
    "attitude": {
      "type": "object",
      "description": "the body's pitch (positive nose down) and roll (positive left side up), radians, as an IMU measured them; absent without an IMU",
      "properties": {"pitch_rad": {"type": "number"}, "roll_rad": {"type": "number"}}
    },
    "status": {"type": "array", "items": {"type": "string", "enum": ["ok", "no_echo", "dazzled", "invalid"]}}
  },
  "$defs": {
    "stamped_pose": {
      "type": "object",
      "properties": {
        "t_s": {"type": "number"},
        "pose": {
          "type": "object",
          "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "yaw": {"type": "number"}}
        }
      }
    }
  }
}"##;

/// JSON schema of [`TruthRecord`] (schema name `cowcatcher.BeamTruth`).
pub(crate) const TRUTH_SCHEMA: &str = r##"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "cowcatcher.BeamTruth",
  "description": "Ground truth of one simulated scan: per beam what the return came from and the noise-free range; the vehicle's true pose at the scan's end.",
  "type": "object",
  "required": ["scan_index", "t_s", "true_pose", "hit", "obstacle_index", "obstacle_id", "range_m"],
  "properties": {
    "scan_index": {"type": "integer", "minimum": 0},
    "t_s": {"type": "number"},
    "true_pose": {
      "type": ["object", "null"],
      "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "yaw": {"type": "number"}}
    },
    "hit": {"type": "array", "items": {"type": "string", "enum": ["nothing", "floor", "obstacle"]}},
    "obstacle_index": {"type": "array", "items": {"type": ["integer", "null"]}},
    "obstacle_id": {"type": "array", "items": {"type": ["string", "null"]}},
    "range_m": {"type": "array", "items": {"type": ["number", "null"]}},
    "mixed": {"type": "array", "items": {"type": "boolean"}, "description": "the range mixes two surfaces (the spot straddled a depth step)"},
    "echo": {"type": "array", "items": {"type": "number"}, "description": "echo strength relative to the weakest the device detects"}
  }
}"##;

/// JSON schema of [`RawRecord`] (schema name `cowcatcher.Lms200Telegram`).
pub(crate) const RAW_SCHEMA: &str = r##"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "cowcatcher.Lms200Telegram",
  "description": "One telegram as the host received it from the LMS 200, STX to CRC.",
  "type": "object",
  "required": ["t_s", "data_hex"],
  "properties": {
    "t_s": {"type": "number", "description": "host receive time of the last byte, seconds on the scans' clock"},
    "data_hex": {"type": "string", "pattern": "^([0-9a-f]{2})*$"}
  }
}"##;

/// The map's hallway layer at one moment (schema `cowcatcher.Hallway`):
/// the free corridor ahead of the vehicle ([`map::hallway::Hallway`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HallwayRecord {
    /// When, seconds.
    pub t_s: f64,
    /// The vehicle's odometry pose it was read from: x, y (m), yaw (rad).
    pub pose: [f64; 3],
    /// Each station, nearest first: how far ahead, the centre (world x, y),
    /// the free stretch left and right of the heading line, the width.
    pub stations: Vec<HallwayStation>,
}

/// One station of a [`HallwayRecord`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HallwayStation {
    /// Metres ahead of the vehicle.
    pub ahead_m: f64,
    /// The corridor's middle there, world metres.
    pub centre: [f64; 2],
    /// Free to the left, metres.
    pub left_m: f64,
    /// Free to the right, metres.
    pub right_m: f64,
    /// The width, metres.
    pub width_m: f64,
}

/// How far ahead the recorded hallway reaches, metres: the LMS 200's
/// range in mm mode.
pub const HALLWAY_REACH_M: f64 = 8.0;
/// How far to each side a station looks, metres.
pub const HALLWAY_MOST_HALF_WIDTH_M: f64 = 5.0;

impl HallwayRecord {
    /// The hallway ahead of `pose` in `grid` at `t_s`: up to
    /// [`HALLWAY_REACH_M`], any width, [`HALLWAY_MOST_HALF_WIDTH_M`] to a side.
    pub fn of(grid: &map::Grid, pose: &Pose2, t_s: f64) -> HallwayRecord {
        let hallway = map::hallway::Hallway::ahead(
            grid,
            pose,
            HALLWAY_REACH_M,
            (0.0, HALLWAY_MOST_HALF_WIDTH_M),
        );
        HallwayRecord {
            t_s,
            pose: [pose.x, pose.y, pose.yaw],
            stations: hallway
                .stations
                .iter()
                .map(|s| HallwayStation {
                    ahead_m: s.ahead_m,
                    centre: s.centre,
                    left_m: s.left_m,
                    right_m: s.right_m,
                    width_m: s.width_m(),
                })
                .collect(),
        }
    }
}

/// JSON schema of [`HallwayRecord`] (schema name `cowcatcher.Hallway`).
pub(crate) const HALLWAY_SCHEMA: &str = r##"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "cowcatcher.Hallway",
  "description": "The map's hallway layer: the free corridor ahead of the vehicle along its heading, station by station every 0.25 m, ending where something lethal or unseen lies across the way.",
  "type": "object",
  "required": ["t_s", "pose", "stations"],
  "properties": {
    "t_s": {"type": "number", "description": "seconds on the scans' clock"},
    "pose": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3, "description": "odometry x, y (m), yaw (rad) it was read from"},
    "stations": {
      "type": "array",
      "items": {
        "type": "object",
        "required": ["ahead_m", "centre", "left_m", "right_m", "width_m"],
        "properties": {
          "ahead_m": {"type": "number"},
          "centre": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2, "description": "world x, y of the corridor's middle"},
          "left_m": {"type": "number"},
          "right_m": {"type": "number"},
          "width_m": {"type": "number"}
        }
      }
    }
  }
}"##;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_round_trips_and_refuses_non_hex() {
        let bytes = [0x02, 0x80, 0xd6, 0x02, 0xb0, 0x69, 0x41, 0xff, 0x00];
        assert_eq!(to_hex(&bytes), "0280d602b06941ff00");
        assert_eq!(from_hex("0280d602b06941ff00").unwrap(), bytes);
        assert_eq!(from_hex("0280D6").unwrap(), [0x02, 0x80, 0xd6]);
        assert_eq!(from_hex("028"), None);
        assert_eq!(from_hex("zz"), None);
        assert_eq!(from_hex("").unwrap(), Vec::<u8>::new());
    }

    #[test]
    fn the_json_schemas_are_json() {
        for schema in [SCAN_SCHEMA, TRUTH_SCHEMA, RAW_SCHEMA, HALLWAY_SCHEMA] {
            let value: serde_json::Value = serde_json::from_str(schema).unwrap();
            assert_eq!(value["type"], "object");
        }
    }

    #[test]
    fn a_scan_s_measured_attitude_is_recorded_and_read_back() {
        let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
        scan.attitude = Some(Attitude {
            pitch_rad: 0.004,
            roll_rad: -0.001,
        });
        let json = serde_json::to_string(&ScanRecord::of(&scan)).unwrap();
        let record: ScanRecord = serde_json::from_str(&json).unwrap();
        let mut back = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
        record.fill(&mut back).unwrap();
        assert_eq!(back.attitude, scan.attitude);
        // Without an IMU the key is absent, as in recordings made before it.
        scan.attitude = None;
        let json = serde_json::to_string(&ScanRecord::of(&scan)).unwrap();
        assert!(!json.contains("attitude"));
    }

    #[test]
    fn a_record_with_a_bad_status_is_refused() {
        let mut record = ScanRecord::of(&Scan::with_variant(Variant::FOV180_RES1, Units::Mm));
        record.angle_rad.push(0.0);
        record.beam_t_s.push(0.0);
        record.range_m.push(None);
        record.status.push("ok".into());
        let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
        assert!(matches!(
            record.fill(&mut scan),
            Err(RecordShapeError::Reading { beam: 0, .. })
        ));
        record.status[0] = "sunny".into();
        assert!(record.fill(&mut scan).is_err());
        record.beam_t_s.clear();
        assert!(matches!(
            record.fill(&mut scan),
            Err(RecordShapeError::Columns { .. })
        ));
    }
}
