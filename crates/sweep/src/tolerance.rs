//! `--tolerance`: the bounds of a mount's calibration errors, as shorthand
//! for `[errors]` offsets drawn uniformly per trial.

use std::fmt;
use std::str::FromStr;

use scenario::{MountErrors, Offset};

/// The mount offsets `--tolerance` may bound, with their units and the
/// largest bound accepted (as `[errors]` accepts).
const KEYS: [(&str, bool, f64); 5] = [
    ("tilt_deg", true, 30.0),
    ("roll_deg", true, 30.0),
    ("yaw_deg", true, 30.0),
    ("height_m", false, 1.0),
    ("forward_m", false, 1.0),
];

/// Bounds of the true mount's offsets: each named offset drawn uniformly
/// within ±its bound per trial, replacing the scenario's own.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tolerance {
    /// (index into the keys, bound in the key's own unit), in key order.
    bounds: Vec<(usize, f64)>,
}

/// A `--tolerance` that cannot be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("--tolerance `{text}`: {reason} (write KEY=BOUND,..., keys {keys})", keys = key_names())]
pub struct ToleranceError {
    text: String,
    reason: String,
}

fn key_names() -> String {
    KEYS.iter().map(|k| k.0).collect::<Vec<_>>().join(", ")
}

impl Tolerance {
    /// No bounds: the scenarios' own `[errors]`.
    pub fn is_empty(&self) -> bool {
        self.bounds.is_empty()
    }

    /// The scenario's mount errors with these bounds in place.
    pub fn apply(&self, errors: &mut MountErrors) {
        for &(key, bound) in &self.bounds {
            let (_, angle, _) = KEYS[key];
            let offset = Offset::Within(if angle { bound.to_radians() } else { bound });
            match key {
                0 => errors.tilt = offset,
                1 => errors.roll = offset,
                2 => errors.yaw = offset,
                3 => errors.height = offset,
                _ => errors.forward = offset,
            }
        }
    }
}

impl FromStr for Tolerance {
    type Err = ToleranceError;

    fn from_str(text: &str) -> Result<Tolerance, ToleranceError> {
        let fail = |reason: String| ToleranceError {
            text: text.to_string(),
            reason,
        };
        let mut bounds: Vec<(usize, f64)> = Vec::new();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (name, value) = part
                .split_once('=')
                .ok_or_else(|| fail(format!("`{part}` is not KEY=BOUND")))?;
            let key = KEYS
                .iter()
                .position(|k| k.0 == name.trim())
                .ok_or_else(|| fail(format!("unknown key `{}`", name.trim())))?;
            let max = KEYS[key].2;
            let bound: f64 = value
                .trim()
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite() && (0.0..=max).contains(v))
                .ok_or_else(|| {
                    fail(format!(
                        "`{}` must be a number from 0 to {max}",
                        value.trim()
                    ))
                })?;
            if bounds.iter().any(|b| b.0 == key) {
                return Err(fail(format!("`{}` is given twice", KEYS[key].0)));
            }
            bounds.push((key, bound));
        }
        if bounds.is_empty() {
            return Err(fail("no bound given".to_string()));
        }
        bounds.sort_by_key(|b| b.0);
        Ok(Tolerance { bounds })
    }
}

impl fmt::Display for Tolerance {
    /// The canonical text: keys in a fixed order, bounds as parsed.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self
            .bounds
            .iter()
            .map(|&(key, bound)| format!("{}={bound}", KEYS[key].0))
            .collect();
        f.write_str(&parts.join(","))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_read_in_any_order_and_written_in_one() {
        let t: Tolerance = "height_m=0.01, tilt_deg=0.5".parse().unwrap();
        assert_eq!(t.to_string(), "tilt_deg=0.5,height_m=0.01");
        let mut errors = MountErrors::NONE;
        t.apply(&mut errors);
        assert_eq!(errors.tilt, Offset::Within(0.5f64.to_radians()));
        assert_eq!(errors.height, Offset::Within(0.01));
        assert_eq!(errors.roll, Offset::NONE);
    }

    #[test]
    fn bad_tolerances_say_what_is_wrong() {
        for (text, why) in [
            ("tilt=0.5", "unknown key `tilt`"),
            ("tilt_deg", "is not KEY=BOUND"),
            ("tilt_deg=-1", "from 0 to 30"),
            ("height_m=nan", "from 0 to 1"),
            ("tilt_deg=1,tilt_deg=2", "given twice"),
            ("", "no bound"),
        ] {
            let err = text.parse::<Tolerance>().unwrap_err().to_string();
            assert!(err.contains(why), "{text}: {err}");
        }
    }
}
