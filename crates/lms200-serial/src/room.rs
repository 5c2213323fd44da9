//! A deterministic synthetic scan source: a rectangular room around the
//! sensor whose walls drift slowly, with a doorway, a little noise finer
//! than a millimetre, and now and then a dazzled or invalid beam.

use std::convert::Infallible;
use std::f64::consts::TAU;

use draw::Key;
use scan::{
    Beam, BeamTruth, ConfigurableSource, HitTruth, Motion, Pose2, Reading, Scan, ScanSource, Units,
    Variant,
};

/// How far the doorway in the front wall lets beams through: to a far wall
/// at this distance (beyond the 8.183 m of mm units, within the 81.83 m of cm).
const FAR_WALL_M: f64 = 12.0;
/// Half the doorway's width.
const DOOR_HALF_WIDTH_M: f64 = 0.45;
/// Peak-to-peak noise added to every range.
const NOISE_M: f64 = 0.004;
/// The purpose of the draw of a beam's noise.
const NOISE: u64 = 1;
/// The purpose of the draw that makes a beam invalid.
const INVALID: u64 = 2;

/// A room: the sensor at the origin looking along +x (90° in the scan
/// plane), walls ahead, to the right and to the left.
///
/// Scan `k` is a pure function of (seed, k): the front wall sits at
/// 4 m + 1.5 m·sin(2πk/600), the left wall at 2.5 m + 0.5 m·cos(2πk/450),
/// the right wall at 3 m. Every 50th scan has beams 10–13 dazzled; about one
/// beam in 500 is invalid. Scans follow each other at the mirror's rate of
/// the current variant, from t = 0.
///
/// ```
/// use lms200_serial::RoomSource;
/// use scan::{Reading, Scan, ScanSource, Variant, Units};
///
/// let mut room = RoomSource::new(1, Variant::FOV180_RES1, Units::Mm);
/// let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
/// room.next_scan(&mut scan).unwrap();
/// // Straight ahead (90°) the doorway opens on a wall 12 m away: no echo in mm.
/// assert_eq!(scan.beams[90].reading, Reading::NoEcho);
/// // Straight right (0°) is the right wall, 3 m away.
/// let right = scan.beams[0].reading.range_m().unwrap();
/// assert!((right - 3.0).abs() < 0.003);
/// ```
#[derive(Clone, Debug)]
pub struct RoomSource {
    seed: u64,
    variant: Variant,
    units: Units,
    index: u64,
    t_s: f64,
}

impl RoomSource {
    /// A room with `seed`, measured in `variant` and `units`.
    pub fn new(seed: u64, variant: Variant, units: Units) -> RoomSource {
        RoomSource {
            seed,
            variant,
            units,
            index: 0,
            t_s: 0.0,
        }
    }

    /// Scan `index` of the room in `variant` and `units`, timed from `t_s`.
    pub fn scan(&self, index: u64, variant: Variant, units: Units, t_s: f64, out: &mut Scan) {
        out.reset(index, variant, units, t_s);
        let front = 4.0 + 1.5 * (TAU * index as f64 / 600.0).sin();
        let left = 2.5 + 0.5 * (TAU * index as f64 / 450.0).cos();
        let right = 3.0;
        for i in 0..variant.values() {
            let angle = variant.angle_rad(i);
            let (hit, range) = cast(angle, front, left, right);
            let draw = |purpose| Key::new(self.seed, (index, i as u64), purpose).uniform(0);
            let noise = (draw(NOISE) - 0.5) * NOISE_M;
            let reading = if index.is_multiple_of(50) && (10..14).contains(&i) {
                Reading::Dazzled
            } else if draw(INVALID) < 0.002 {
                Reading::Invalid
            } else {
                match units.quantise(range + noise) {
                    Some(_) => Reading::Range(range + noise),
                    None => Reading::NoEcho,
                }
            };
            out.beams.push(Beam {
                angle_rad: angle,
                t_s: t_s + variant.beam_time_offset_s(i),
                reading,
            });
            out.truth.push(BeamTruth {
                hit,
                range_m: Some(range),
                ..BeamTruth::default()
            });
        }
        out.motion = Motion::stationary(Pose2::default(), t_s);
    }
}

/// The first wall a beam at `angle` (0 right, π/2 ahead, π left) meets.
fn cast(angle: f64, front: f64, left: f64, right: f64) -> (HitTruth, f64) {
    // The beam's direction in the sensor frame: x ahead, y left.
    let (dx, dy) = (angle.sin(), -angle.cos());
    let mut best = (HitTruth::Nothing, f64::INFINITY);
    let mut consider = |wall: u32, r: f64| {
        if r > 0.0 && r < best.1 {
            best = (HitTruth::Obstacle(wall), r);
        }
    };
    if dx > 1e-12 {
        let r = front / dx;
        if (r * dy).abs() > DOOR_HALF_WIDTH_M {
            consider(0, r);
        } else {
            consider(3, FAR_WALL_M / dx);
        }
    }
    if dy > 1e-12 {
        consider(1, left / dy);
    }
    if dy < -1e-12 {
        consider(2, right / -dy);
    }
    best
}

impl ScanSource for RoomSource {
    type Error = Infallible;

    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Infallible> {
        self.scan(self.index, self.variant, self.units, self.t_s, scan);
        self.index += 1;
        self.t_s += self.variant.scan_duration_s();
        Ok(true)
    }

    fn format(&self) -> (Variant, Units) {
        (self.variant, self.units)
    }
}

impl ConfigurableSource for RoomSource {
    fn set_format(&mut self, variant: Variant, units: Units) -> bool {
        self.variant = variant;
        self.units = units;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walls_where_the_geometry_puts_them() {
        let room = RoomSource::new(3, Variant::FOV180_RES1, Units::Cm);
        let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Cm);
        room.scan(1, Variant::FOV180_RES1, Units::Cm, 0.0, &mut scan);
        // Scan 1: front wall at 4 + 1.5 sin(2π/600), left at 2.5 + 0.5 cos(2π/450).
        let front = 4.0 + 1.5 * (TAU / 600.0).sin();
        let left = 2.5 + 0.5 * (TAU / 450.0).cos();
        // 45°: whichever of the front wall and the right wall comes first.
        let r45 = scan.truth[45].range_m.unwrap();
        let expect45 = (front / 45f64.to_radians().sin()).min(3.0 / 45f64.to_radians().cos());
        assert!((r45 - expect45).abs() < 1e-9);
        // 180°: the left wall, straight left.
        assert!((scan.truth[180].range_m.unwrap() - left).abs() < 1e-9);
        // 90°: through the doorway to the far wall, a range in cm units.
        assert!((scan.truth[90].range_m.unwrap() - FAR_WALL_M).abs() < 1e-9);
        assert!(scan.beams[90].reading.range_m().is_some());
    }

    #[test]
    fn deterministic_and_finer_than_a_millimetre() {
        let room = RoomSource::new(9, Variant::FOV180_RES05, Units::Mm);
        let mut a = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
        let mut b = a.clone();
        room.scan(50, Variant::FOV180_RES05, Units::Mm, 1.0, &mut a);
        room.scan(50, Variant::FOV180_RES05, Units::Mm, 1.0, &mut b);
        assert_eq!(a, b);
        assert_eq!(a.beams[11].reading, Reading::Dazzled);
        let fine = a
            .beams
            .iter()
            .filter_map(|b| b.reading.range_m())
            .filter(|r| (r * 1000.0 - (r * 1000.0).round()).abs() > 1e-6)
            .count();
        assert!(fine > 300);
    }
}
