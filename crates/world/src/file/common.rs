//! What every element reader shares: limits, materials, placement.

use tomlread::{Check, Table};

use crate::MaterialIndex;
use crate::material::Materials;
use crate::part::{Frame, Part};

/// World coordinates: within a square kilometre or so of the origin, where
/// single-precision geometry still resolves a tenth of a millimetre.
pub(crate) const COORD: Check = Check::range(-1000.0, 1000.0);
/// Any angle in degrees, one turn either way.
pub(crate) const ANGLE_DEG: Check = Check::range(-360.0, 360.0);

/// A length in `(0, max]` metres.
pub(crate) const fn length_up_to(max: f64) -> Check {
    Check::positive_at_most(max)
}

/// What element readers need besides their table.
pub(crate) struct Cx<'m> {
    pub(crate) materials: &'m Materials,
}

impl Cx<'_> {
    /// The material named by `key` (default `default`, a palette name).
    pub(crate) fn material(&self, t: &Table<'_>, key: &str, default: &str) -> MaterialIndex {
        let Some(value) = t.get(key) else {
            return self.materials.builtin(default);
        };
        let Some(name) = value.str() else {
            return self.materials.builtin(default);
        };
        match self.materials.find(name) {
            Some(index) => index,
            None => {
                value.error(format!(
                    "unknown material `{name}`; the palette and [materials] hold: {}",
                    self.materials.names().join(", ")
                ));
                self.materials.builtin(default)
            }
        }
    }
}

/// A yaw in degrees under `key` (default 0), as radians.
pub(crate) fn yaw(t: &Table<'_>, key: &str) -> f64 {
    t.f64_or(key, 0.0, ANGLE_DEG).to_radians()
}

/// `at = [x, y]` and `yaw_deg` as a frame; `None` if `at` is missing or wrong.
pub(crate) fn placement(t: &Table<'_>) -> Option<Frame> {
    let at = t.req_point2("at", COORD);
    let yaw = yaw(t, "yaw_deg");
    Some(Frame::new(at?, yaw))
}

/// The built parts of one element, or `None` when its table had errors.
pub(crate) type Parts = Option<Vec<Part>>;

/// Evenly spaced stations from 0 to `length` no more than `spacing` apart,
/// both ends included.
pub(crate) fn stations(length: f64, spacing: f64) -> Vec<f64> {
    let intervals = (length / spacing).ceil().clamp(1.0, 10_000.0) as usize;
    (0..=intervals)
        .map(|k| length * k as f64 / intervals as f64)
        .collect()
}

/// Unit direction and length of a segment.
pub(crate) fn direction(a: [f64; 2], b: [f64; 2]) -> ([f64; 2], f64) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = dx.hypot(dy);
    if len > 0.0 {
        ([dx / len, dy / len], len)
    } else {
        ([1.0, 0.0], 0.0)
    }
}

/// An outline as read, checked not to cross itself (naming the first two
/// edges that do, in `t`'s context) and turned counter-clockwise.
pub(crate) fn simple_outline(t: &Table<'_>, mut points: Vec<[f64; 2]>) -> Option<Vec<[f64; 2]>> {
    if let Some((i, j)) = crate::polygon::first_crossing(&points) {
        t.error(format!(
            "{}: the outline's edges {} and {} cross (an outline must not cross itself)",
            t.context(),
            i + 1,
            j + 1
        ));
        return None;
    }
    if crate::polygon::twice_signed_area(&points) < 0.0 {
        points.reverse();
    }
    Some(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stations_cover_the_length_evenly() {
        assert_eq!(stations(3.0, 1.5), [0.0, 1.5, 3.0]);
        assert_eq!(stations(3.0, 1.4), [0.0, 1.0, 2.0, 3.0]);
        assert_eq!(stations(0.5, 2.0), [0.0, 0.5]);
    }
}
