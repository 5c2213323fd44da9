//! The LMS 200 variants (field of view and angular resolution), the range
//! units, and the mirror's timing.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// One turn of the LMS 200's mirror: 75 Hz nominal, 13.32 ms as SICK's
/// telegram listing gives it (so 0.5° takes 26.64 ms and 0.25° 53.28 ms).
pub const MIRROR_TURN_S: f64 = 13.32e-3;

/// The field of view of a scan.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Fov {
    /// 100°, from 40° to 140° of the 180° frame.
    Deg100,
    /// 180°, from 0° (right) to 180° (left).
    Deg180,
}

impl Fov {
    /// The width of the field in degrees (100 or 180), as the device encodes it.
    pub fn degrees(self) -> u16 {
        match self {
            Fov::Deg100 => 100,
            Fov::Deg180 => 180,
        }
    }

    /// The field whose width in degrees is `deg`.
    pub fn from_degrees(deg: u16) -> Option<Fov> {
        match deg {
            100 => Some(Fov::Deg100),
            180 => Some(Fov::Deg180),
            _ => None,
        }
    }

    /// The angle of the first value in the 0°–180° frame.
    pub fn first_angle_deg(self) -> f64 {
        match self {
            Fov::Deg100 => 40.0,
            Fov::Deg180 => 0.0,
        }
    }
}

/// The angular step between two values of a scan.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Resolution {
    /// 1°: one mirror turn.
    Deg1,
    /// 0.5°: two interlaced turns, the second offset by half a degree.
    DegHalf,
    /// 0.25°: four interlaced turns, each offset by a quarter degree (100° field only).
    DegQuarter,
}

impl Resolution {
    /// The step in hundredths of a degree (100, 50, 25), as the device encodes it.
    pub fn centidegrees(self) -> u16 {
        match self {
            Resolution::Deg1 => 100,
            Resolution::DegHalf => 50,
            Resolution::DegQuarter => 25,
        }
    }

    /// The resolution whose step in hundredths of a degree is `cdeg`.
    pub fn from_centidegrees(cdeg: u16) -> Option<Resolution> {
        match cdeg {
            100 => Some(Resolution::Deg1),
            50 => Some(Resolution::DegHalf),
            25 => Some(Resolution::DegQuarter),
            _ => None,
        }
    }

    /// The step in degrees.
    pub fn degrees(self) -> f64 {
        f64::from(self.centidegrees()) / 100.0
    }

    /// How many mirror turns (partial scans) make one full scan: 1, 2 or 4.
    pub fn turns(self) -> usize {
        match self {
            Resolution::Deg1 => 1,
            Resolution::DegHalf => 2,
            Resolution::DegQuarter => 4,
        }
    }
}

/// A variant the LMS 200 supports: 180° at 1° or 0.5°, 100° at 1°, 0.5° or 0.25°.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Variant {
    fov: Fov,
    resolution: Resolution,
}

/// A field and resolution the LMS 200 does not offer.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "`{0}` is not an LMS 200 variant; use one of 180/1, 180/0.5, 100/1, 100/0.5, 100/0.25 (field°/resolution°)"
)]
pub struct UnknownVariant(pub String);

impl Variant {
    /// 180° at 1°: 181 values.
    pub const FOV180_RES1: Variant = Variant {
        fov: Fov::Deg180,
        resolution: Resolution::Deg1,
    };
    /// 180° at 0.5°: 361 values (the device's default).
    pub const FOV180_RES05: Variant = Variant {
        fov: Fov::Deg180,
        resolution: Resolution::DegHalf,
    };
    /// 100° at 1°: 101 values.
    pub const FOV100_RES1: Variant = Variant {
        fov: Fov::Deg100,
        resolution: Resolution::Deg1,
    };
    /// 100° at 0.5°: 201 values.
    pub const FOV100_RES05: Variant = Variant {
        fov: Fov::Deg100,
        resolution: Resolution::DegHalf,
    };
    /// 100° at 0.25°: 401 values.
    pub const FOV100_RES025: Variant = Variant {
        fov: Fov::Deg100,
        resolution: Resolution::DegQuarter,
    };
    /// Every variant, in the order above.
    pub const ALL: [Variant; 5] = [
        Variant::FOV180_RES1,
        Variant::FOV180_RES05,
        Variant::FOV100_RES1,
        Variant::FOV100_RES05,
        Variant::FOV100_RES025,
    ];

    /// The variant of this field and resolution, if the device offers it
    /// (180° at 0.25° it does not).
    pub fn new(fov: Fov, resolution: Resolution) -> Option<Variant> {
        match (fov, resolution) {
            (Fov::Deg180, Resolution::DegQuarter) => None,
            _ => Some(Variant { fov, resolution }),
        }
    }

    /// The variant of a field and a step in degrees, as on the command line
    /// (`--fov-deg 180 --res-deg 0.5`).
    pub fn from_degrees(fov_deg: f64, res_deg: f64) -> Result<Variant, UnknownVariant> {
        let unknown = || UnknownVariant(format!("{fov_deg}/{res_deg}"));
        let fov = exact_u16(fov_deg).and_then(Fov::from_degrees);
        let res = exact_u16(res_deg * 100.0).and_then(Resolution::from_centidegrees);
        match (fov, res) {
            (Some(fov), Some(res)) => Variant::new(fov, res).ok_or_else(unknown),
            _ => Err(unknown()),
        }
    }

    /// The field of view.
    pub fn fov(self) -> Fov {
        self.fov
    }

    /// The angular resolution.
    pub fn resolution(self) -> Resolution {
        self.resolution
    }

    /// How many values a full scan holds: 181, 361, 101, 201 or 401.
    pub fn values(self) -> usize {
        let steps =
            usize::from(self.fov.degrees()) * 100 / usize::from(self.resolution.centidegrees());
        steps + 1
    }

    /// The angle of value `i`, in degrees of the 0°–180° frame (0 right, 90 ahead, 180 left).
    pub fn angle_deg(self, i: usize) -> f64 {
        self.fov.first_angle_deg() + i as f64 * self.resolution.degrees()
    }

    /// The angle of value `i` in radians.
    pub fn angle_rad(self, i: usize) -> f64 {
        self.angle_deg(i).to_radians()
    }

    /// The mirror turn (0-based) in which value `i` is measured: values are
    /// interlaced, turn k measuring every `turns`-th value starting at k.
    pub fn turn_of(self, i: usize) -> usize {
        i % self.resolution.turns()
    }

    /// The partial-scan index the device writes for turn `turn` (count word
    /// bits 11–12): the quarter degree the turn starts at, 0 for x.00°,
    /// 1 for x.25°, 2 for x.50°, 3 for x.75°.
    pub fn partial_scan_index(self, turn: usize) -> u8 {
        let quarters = 4 / self.resolution.turns();
        u8::try_from((turn % self.resolution.turns()) * quarters).unwrap_or(0)
    }

    /// When value `i` is measured, in seconds after the scan starts: its turn's
    /// start plus the mirror's travel to its angle (a whole turn is 360°, the
    /// 0°–180° frame its first half).
    pub fn beam_time_offset_s(self, i: usize) -> f64 {
        self.turn_start_offset_s(self.turn_of(i)) + self.angle_deg(i) / 360.0 * MIRROR_TURN_S
    }

    /// When mirror turn `turn` of a scan starts, in seconds after the scan
    /// starts. The simulator sets its world (people walking) to each turn's
    /// start; a replay judges against the world at the last turn's.
    pub fn turn_start_offset_s(self, turn: usize) -> f64 {
        turn as f64 * MIRROR_TURN_S
    }

    /// When the scan's last mirror turn starts, in seconds after the scan starts.
    pub fn last_turn_start_offset_s(self) -> f64 {
        self.turn_start_offset_s(self.resolution.turns() - 1)
    }

    /// How long one full scan (all its interlaced turns) takes.
    pub fn scan_duration_s(self) -> f64 {
        self.resolution.turns() as f64 * MIRROR_TURN_S
    }
}

fn exact_u16(x: f64) -> Option<u16> {
    let r = x.round();
    ((x - r).abs() < 1e-9 && (0.0..=f64::from(u16::MAX)).contains(&r)).then_some(r as u16)
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.fov.degrees(), self.resolution.degrees())
    }
}

impl FromStr for Variant {
    type Err = UnknownVariant;

    /// Parses `field/resolution` in degrees, e.g. `180/0.5` or `100/0.25`.
    fn from_str(s: &str) -> Result<Variant, UnknownVariant> {
        let unknown = || UnknownVariant(s.to_string());
        let (fov, res) = s.trim().split_once('/').ok_or_else(unknown)?;
        let fov: f64 = fov.trim().parse().map_err(|_| unknown())?;
        let res: f64 = res.trim().parse().map_err(|_| unknown())?;
        Variant::from_degrees(fov, res).map_err(|_| unknown())
    }
}

impl TryFrom<String> for Variant {
    type Error = UnknownVariant;
    fn try_from(s: String) -> Result<Variant, UnknownVariant> {
        s.parse()
    }
}

impl From<Variant> for String {
    fn from(v: Variant) -> String {
        v.to_string()
    }
}

/// The range units: 1 mm steps to 8.183 m, or 10 mm steps to 81.83 m.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Millimetres: 1 mm steps, 8.183 m at most.
    Mm,
    /// Centimetres: 10 mm steps, 81.83 m at most.
    Cm,
}

/// The largest distance code of the 8 m / 80 m measuring mode that is a
/// distance; from 0x1FF7 on the codes mean "no echo" and worse.
pub const NO_ECHO_CODE: u16 = 0x1FF7;

impl Units {
    /// The size of one distance step in metres.
    pub fn step_m(self) -> f64 {
        match self {
            Units::Mm => 0.001,
            Units::Cm => 0.01,
        }
    }

    /// How many distance steps make a metre (1000 or 100).
    pub fn steps_per_m(self) -> f64 {
        match self {
            Units::Mm => 1000.0,
            Units::Cm => 100.0,
        }
    }

    /// The longest range the units can carry: 8.183 m or 81.83 m. Beyond it
    /// the device reports no echo.
    pub fn max_range_m(self) -> f64 {
        f64::from(NO_ECHO_CODE) / self.steps_per_m()
    }

    /// The distance code for `range_m`, or `None` when it is out of range
    /// (negative, not finite, or at or beyond the no-echo code).
    pub fn code_of(self, range_m: f64) -> Option<u16> {
        if !range_m.is_finite() || range_m < 0.0 {
            return None;
        }
        let code = (range_m * self.steps_per_m()).round();
        (code < f64::from(NO_ECHO_CODE)).then_some(code as u16)
    }

    /// `range_m` rounded to the units' step, as the device would send it, or
    /// `None` when the device would send no echo.
    pub fn quantise(self, range_m: f64) -> Option<f64> {
        self.code_of(range_m)
            .map(|code| f64::from(code) / self.steps_per_m())
    }
}

impl fmt::Display for Units {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Units::Mm => "mm",
            Units::Cm => "cm",
        })
    }
}

/// Units that are neither `mm` nor `cm`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a unit the LMS 200 measures in; use mm or cm")]
pub struct UnknownUnits(pub String);

impl FromStr for Units {
    type Err = UnknownUnits;
    fn from_str(s: &str) -> Result<Units, UnknownUnits> {
        match s.trim() {
            "mm" => Ok(Units::Mm),
            "cm" => Ok(Units::Cm),
            other => Err(UnknownUnits(other.to_string())),
        }
    }
}

impl Variant {
    /// The variant nearest to a scan of `n` beams `step_rad` apart (from
    /// another logger or another lidar): the field (100° or 180°) nearest
    /// the scan's width, then the nearest resolution that field offers.
    /// Exact for the LMS 200's own scans; for others (540 or 1081 beams
    /// over 240° or 270°) only a label: their beams keep their own angles.
    pub fn nearest(n: usize, step_rad: f64) -> Variant {
        let step_deg = step_rad.abs().to_degrees();
        let width_deg = step_deg * n.saturating_sub(1) as f64;
        let wide = (width_deg - 180.0).abs() <= (width_deg - 100.0).abs();
        let candidates: &[Variant] = if wide {
            &[Variant::FOV180_RES1, Variant::FOV180_RES05]
        } else {
            &[
                Variant::FOV100_RES1,
                Variant::FOV100_RES05,
                Variant::FOV100_RES025,
            ]
        };
        let distance = |v: &Variant| (v.resolution().degrees() - step_deg).abs();
        candidates
            .iter()
            .copied()
            .min_by(|a, b| distance(a).total_cmp(&distance(b)))
            .unwrap_or(Variant::FOV180_RES1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lms_beam_counts_get_their_variants() {
        let one = 1f64.to_radians();
        assert_eq!(Variant::nearest(180, one), Variant::FOV180_RES1);
        assert_eq!(Variant::nearest(181, one), Variant::FOV180_RES1);
        assert_eq!(
            Variant::nearest(361, 0.5f64.to_radians()),
            Variant::FOV180_RES05
        );
        assert_eq!(Variant::nearest(101, one), Variant::FOV100_RES1);
        assert_eq!(
            Variant::nearest(201, 0.5f64.to_radians()),
            Variant::FOV100_RES05
        );
        assert_eq!(
            Variant::nearest(401, 0.25f64.to_radians()),
            Variant::FOV100_RES025
        );
    }

    #[test]
    fn odd_scans_get_the_nearest_label() {
        // A Hokuyo-like 240° at 0.36°: the wide field, the finer step.
        assert_eq!(
            Variant::nearest(667, 0.36f64.to_radians()),
            Variant::FOV180_RES05
        );
        assert_eq!(Variant::nearest(0, 0.0), Variant::FOV100_RES025);
    }

    #[test]
    fn value_counts_match_the_telegram_listing() {
        let counts: Vec<usize> = Variant::ALL.iter().map(|v| v.values()).collect();
        assert_eq!(counts, [181, 361, 101, 201, 401]);
    }

    #[test]
    fn the_100_degree_field_runs_from_40_to_140() {
        let v = Variant::FOV100_RES025;
        assert_eq!(v.angle_deg(0), 40.0);
        assert_eq!(v.angle_deg(v.values() - 1), 140.0);
        assert_eq!(v.angle_deg(1), 40.25);
    }

    #[test]
    fn half_degree_interlaces_two_turns() {
        let v = Variant::FOV180_RES05;
        // 0.0° in turn 0 at the turn's start; 0.5° in turn 1, one turn later
        // plus the mirror's travel over half a degree.
        assert_eq!(v.beam_time_offset_s(0), 0.0);
        let t1 = v.beam_time_offset_s(1);
        assert!((t1 - (MIRROR_TURN_S + 0.5 / 360.0 * MIRROR_TURN_S)).abs() < 1e-12);
        // 90° in turn 0: a quarter of a turn.
        assert!((v.beam_time_offset_s(180) - MIRROR_TURN_S / 4.0).abs() < 1e-12);
        assert!((v.scan_duration_s() - 26.64e-3).abs() < 1e-12);
        assert_eq!(v.partial_scan_index(0), 0);
        assert_eq!(v.partial_scan_index(1), 2);
    }

    #[test]
    fn quarter_degree_takes_four_turns() {
        let v = Variant::FOV100_RES025;
        assert!((v.scan_duration_s() - 53.28e-3).abs() < 1e-12);
        let turns: Vec<usize> = (0..5).map(|i| v.turn_of(i)).collect();
        assert_eq!(turns, [0, 1, 2, 3, 0]);
        let idx: Vec<u8> = (0..4).map(|k| v.partial_scan_index(k)).collect();
        assert_eq!(idx, [0, 1, 2, 3]);
    }

    #[test]
    fn variants_parse_and_refuse() {
        assert_eq!("180/0.5".parse::<Variant>(), Ok(Variant::FOV180_RES05));
        assert_eq!("100/0.25".parse::<Variant>(), Ok(Variant::FOV100_RES025));
        assert!("180/0.25".parse::<Variant>().is_err());
        assert!("90/1".parse::<Variant>().is_err());
        assert!("banana".parse::<Variant>().is_err());
        assert_eq!(Variant::FOV100_RES05.to_string(), "100/0.5");
    }

    #[test]
    fn units_quantise_and_stop_at_the_no_echo_code() {
        assert_eq!(Units::Mm.max_range_m(), 8.183);
        assert!((Units::Cm.max_range_m() - 81.83).abs() < 1e-9);
        assert_eq!(Units::Mm.code_of(5.2914), Some(5291));
        assert_eq!(Units::Mm.code_of(8.1824), Some(8182));
        assert_eq!(Units::Mm.code_of(8.183), None);
        assert_eq!(Units::Cm.code_of(12.345), Some(1235));
        assert_eq!(Units::Mm.code_of(f64::NAN), None);
        assert_eq!(Units::Mm.code_of(-0.1), None);
    }
}
