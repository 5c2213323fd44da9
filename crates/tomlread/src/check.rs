//! Limits on numbers: finite, positive, within a range.

use std::fmt;

/// The values a number may take. Every check also requires the number to be
/// finite (no `nan`, no `inf`).
///
/// ```
/// use tomlread::Check;
/// assert!(Check::POSITIVE.test(0.5).is_ok());
/// assert_eq!(Check::POSITIVE.test(0.0).unwrap_err(), "must be greater than 0");
/// assert_eq!(
///     Check::range(0.0, 3.0).test(4.0).unwrap_err(),
///     "must be between 0 and 3"
/// );
/// assert!(Check::FINITE.test(f64::NAN).is_err());
/// ```
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Check {
    min: f64,
    min_inclusive: bool,
    max: f64,
}

impl Check {
    /// Any finite number.
    pub const FINITE: Check = Check {
        min: f64::NEG_INFINITY,
        min_inclusive: true,
        max: f64::INFINITY,
    };
    /// A finite number greater than zero.
    pub const POSITIVE: Check = Check::positive_at_most(f64::INFINITY);
    /// A finite number that is zero or more.
    pub const NON_NEGATIVE: Check = Check::range(0.0, f64::INFINITY);

    /// A finite number in `min..=max`.
    pub const fn range(min: f64, max: f64) -> Check {
        Check {
            min,
            min_inclusive: true,
            max,
        }
    }

    /// A finite number in `(0, max]`: positive, and at most `max`.
    pub const fn positive_at_most(max: f64) -> Check {
        Check {
            min: 0.0,
            min_inclusive: false,
            max,
        }
    }

    /// Whether `value` passes; the error completes the sentence
    /// "`key` ..." (for example "must be greater than 0").
    pub fn test(&self, value: f64) -> Result<(), String> {
        if !value.is_finite() {
            return Err("must be a finite number".to_string());
        }
        let above_min = if self.min_inclusive {
            value >= self.min
        } else {
            value > self.min
        };
        if above_min && value <= self.max {
            Ok(())
        } else {
            Err(format!("must be {self}"))
        }
    }
}

impl fmt::Display for Check {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (lo, hi) = (self.min, self.max);
        match (lo.is_finite(), hi.is_finite(), self.min_inclusive) {
            (false, false, _) => write!(f, "a finite number"),
            (true, false, true) => write!(f, "at least {lo}"),
            (true, false, false) => write!(f, "greater than {lo}"),
            (false, true, _) => write!(f, "at most {hi}"),
            (true, true, true) => write!(f, "between {lo} and {hi}"),
            (true, true, false) => write!(f, "greater than {lo} and at most {hi}"),
        }
    }
}
