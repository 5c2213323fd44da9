//! One scan: its beams, each with an angle, a time and a reading.

use serde::{Deserialize, Serialize};

use crate::pose::{Attitude, Motion};
use crate::variant::{Units, Variant};

/// What one beam measured.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Reading {
    /// A range in metres, already quantised to the scan's units.
    Range(f64),
    /// No echo: nothing within range (code 0x1FF7).
    NoEcho,
    /// Dazzled by a bright light (code 0x1FFE).
    Dazzled,
    /// No valid measurement (0x1FFF and the other error codes).
    Invalid,
}

impl Reading {
    /// The range, when there is one.
    pub fn range_m(self) -> Option<f64> {
        match self {
            Reading::Range(r) => Some(r),
            _ => None,
        }
    }

    /// The status word used in JSON output: `ok`, `no_echo`, `dazzled` or `invalid`.
    pub fn status(self) -> &'static str {
        match self {
            Reading::Range(_) => "ok",
            Reading::NoEcho => "no_echo",
            Reading::Dazzled => "dazzled",
            Reading::Invalid => "invalid",
        }
    }
}

/// One beam of a scan.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Beam {
    /// The beam's angle in the scan plane, radians: 0 right, π/2 ahead, π left.
    pub angle_rad: f64,
    /// When the beam was measured, seconds on the source's clock.
    pub t_s: f64,
    /// What it measured.
    pub reading: Reading,
}

/// What a beam really hit, as only a simulator knows it.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum HitTruth {
    /// Nothing within the device's range.
    #[default]
    Nothing,
    /// The floor.
    Floor,
    /// The obstacle with this index in its world.
    Obstacle(u32),
}

/// The ground truth of one beam.
#[derive(Copy, Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BeamTruth {
    /// What the beam's return came from.
    pub hit: HitTruth,
    /// The noise-free distance the light travelled to it (through glass and
    /// mirrors included), metres; `None` when nothing was hit. Where the
    /// beam's spot met several surfaces whose echoes merged, the range the
    /// merged echo gives (between theirs).
    pub range_m: Option<f64>,
    /// Whether the range mixes two surfaces: the spot straddled a depth
    /// step shallower than the pulse, and the device read between them.
    #[serde(default)]
    pub mixed: bool,
    /// The echo's strength relative to the weakest the device detects (1.0
    /// is just detected; 0 when no echo came back).
    #[serde(default)]
    pub echo: f64,
}

/// One full scan, values in ascending angle as the device sends them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scan {
    /// The scan's number in its stream, counting from 0.
    pub index: u64,
    /// The variant that measured it.
    pub variant: Variant,
    /// The units of its ranges.
    pub units: Units,
    /// When the scan started (the first turn's 0° crossing), seconds.
    pub t_s: f64,
    /// The beams, in ascending angle.
    pub beams: Vec<Beam>,
    /// The vehicle's odometry during the scan; stationary for a bare device.
    pub motion: Motion,
    /// The body's pitch and roll during the scan, when an IMU measured
    /// them; `None` (the vehicle taken as level) otherwise.
    #[serde(default)]
    pub attitude: Option<Attitude>,
    /// Per-beam ground truth, beam for beam; empty when the source has none.
    pub truth: Vec<BeamTruth>,
}

impl Scan {
    /// An empty scan of a variant, with room for all its beams.
    pub fn with_variant(variant: Variant, units: Units) -> Scan {
        Scan {
            index: 0,
            variant,
            units,
            t_s: 0.0,
            beams: Vec::with_capacity(variant.values()),
            motion: Motion::default(),
            attitude: None,
            truth: Vec::with_capacity(variant.values()),
        }
    }

    /// Clears the beams and truth, keeping their storage, and sets the header.
    pub fn reset(&mut self, index: u64, variant: Variant, units: Units, t_s: f64) {
        self.index = index;
        self.variant = variant;
        self.units = units;
        self.t_s = t_s;
        self.attitude = None;
        self.beams.clear();
        self.truth.clear();
    }

    /// True when the source supplied ground truth for every beam.
    pub fn has_truth(&self) -> bool {
        !self.truth.is_empty() && self.truth.len() == self.beams.len()
    }

    /// Moves the scan to another clock: `dt_s` later, its beams and its
    /// motion with it.
    pub fn shift_time(&mut self, dt_s: f64) {
        self.t_s += dt_s;
        self.motion.start.t_s += dt_s;
        self.motion.end.t_s += dt_s;
        for beam in &mut self.beams {
            beam.t_s += dt_s;
        }
    }
}
