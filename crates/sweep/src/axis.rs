//! One swept parameter: `FROM:TO:STEP` or a single value.

use std::fmt;
use std::str::FromStr;

/// Decimals the sweep writes its parameters with (the CSV, file names).
/// Two values of an axis must differ at this precision.
pub const DECIMALS: usize = 3;

/// The most values one axis may hold.
pub const MAX_VALUES: usize = 10_000;

/// The values of one swept parameter, ascending.
///
/// `FROM:TO:STEP` gives `FROM, FROM + STEP, …` up to and including `TO`
/// when `TO` is (within rounding) a whole number of steps from `FROM`:
/// `0:20:10` is 0, 10, 20 and `0.5:1.1:0.3` is 0.5, 0.8, 1.1, whatever the
/// binary rounding of the step. A single number is an axis of one value.
/// Values are snapped to 1e-9 so that `0.1 + 0.2` is written as `0.3`.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    values: Vec<f64>,
}

/// Text that is not an axis.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{text}` is not FROM:TO:STEP or a number: {reason}")]
pub struct AxisError {
    /// The text given.
    pub text: String,
    /// What is wrong with it.
    pub reason: String,
}

impl Axis {
    /// An axis of one value.
    pub fn single(value: f64) -> Axis {
        Axis {
            values: vec![value],
        }
    }

    /// The values, ascending.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// How many values.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether it holds no value (never true of a parsed axis).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The axis from a list of values (sorted and checked like a parsed one).
    pub fn from_values(mut values: Vec<f64>) -> Result<Axis, AxisError> {
        let text = values
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(",");
        let err = |reason: String| AxisError {
            text: text.clone(),
            reason,
        };
        if values.is_empty() {
            return Err(err("no values".to_string()));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(err(format!("{v} is not a finite number")));
        }
        values.sort_by(f64::total_cmp);
        check_distinct(&values).map_err(err)?;
        Ok(Axis { values })
    }
}

/// The fixed-decimal form the sweep writes a parameter in.
pub fn format_value(v: f64) -> String {
    let s = format!("{v:.DECIMALS$}");
    // "-0.000" and "0.000" are the same value.
    if s.trim_start_matches('-')
        .bytes()
        .all(|b| b == b'0' || b == b'.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// A written value without trailing zeros, for labels: `10.000` → `10`,
/// `0.500` → `0.5`.
pub fn short_value(written: &str) -> String {
    if written.contains('.') {
        written
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        written.to_string()
    }
}

fn check_distinct(values: &[f64]) -> Result<(), String> {
    if values.len() > MAX_VALUES {
        return Err(format!(
            "{} values, more than the {MAX_VALUES} one axis may hold",
            values.len()
        ));
    }
    for pair in values.windows(2) {
        if format_value(pair[0]) == format_value(pair[1]) {
            return Err(format!(
                "{} and {} are the same at the {DECIMALS} decimals the sweep writes",
                pair[0], pair[1]
            ));
        }
    }
    Ok(())
}

fn snap(v: f64) -> f64 {
    let snapped = (v * 1e9).round() / 1e9;
    if snapped == 0.0 { 0.0 } else { snapped }
}

fn parse_number(text: &str, part: &str, name: &str) -> Result<f64, AxisError> {
    let err = |reason: String| AxisError {
        text: text.to_string(),
        reason,
    };
    let v: f64 = part
        .trim()
        .parse()
        .map_err(|_| err(format!("{name} `{part}` is not a number")))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(err(format!("{name} `{part}` is not finite")))
    }
}

impl FromStr for Axis {
    type Err = AxisError;

    fn from_str(text: &str) -> Result<Axis, AxisError> {
        let err = |reason: String| AxisError {
            text: text.to_string(),
            reason,
        };
        let parts: Vec<&str> = text.split(':').collect();
        let (from, to, step) = match parts[..] {
            [one] => return Ok(Axis::single(snap(parse_number(text, one, "the value")?))),
            [from, to, step] => (
                parse_number(text, from, "FROM")?,
                parse_number(text, to, "TO")?,
                parse_number(text, step, "STEP")?,
            ),
            _ => {
                return Err(err(format!(
                    "{} parts separated by `:`; give one or three",
                    parts.len()
                )));
            }
        };
        if step <= 0.0 {
            return Err(err(format!("STEP {step} must be positive")));
        }
        if to < from {
            return Err(err(format!("TO {to} is below FROM {from}")));
        }
        let span = (to - from) / step;
        if span >= MAX_VALUES as f64 {
            return Err(err(format!(
                "{span:.0} steps, more than the {MAX_VALUES} one axis may hold"
            )));
        }
        // A relative tolerance: 0.6 / 0.3 is 1.9999999999999998 in binary.
        let steps = (span + 1e-9 * span.max(1.0)).floor() as usize;
        let values: Vec<f64> = (0..=steps).map(|i| snap(from + i as f64 * step)).collect();
        check_distinct(&values).map_err(err)?;
        Ok(Axis { values })
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self.values.iter().map(|&v| format_value(v)).collect();
        f.write_str(&parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(text: &str) -> Vec<f64> {
        text.parse::<Axis>().unwrap().values().to_vec()
    }

    #[test]
    fn ranges_include_both_ends() {
        assert_eq!(values("0:20:10"), [0.0, 10.0, 20.0]);
        assert_eq!(values("0.5:1.1:0.6"), [0.5, 1.1]);
        assert_eq!(values("0:20:7"), [0.0, 7.0, 14.0]);
        assert_eq!(values("5:5:1"), [5.0]);
        assert_eq!(values("-10:10:10"), [-10.0, 0.0, 10.0]);
        assert_eq!(values("12"), [12.0]);
    }

    #[test]
    fn float_steps_do_not_lose_or_smear_the_last_value() {
        // 0.1 + 0.2 is 0.30000000000000004 in binary; 0.6 / 0.3 is 1.9999999999999998.
        assert_eq!(values("0.1:0.3:0.1"), [0.1, 0.2, 0.3]);
        assert_eq!(values("0:0.6:0.3"), [0.0, 0.3, 0.6]);
        assert_eq!(values("0.25:1.5:0.25"), [0.25, 0.5, 0.75, 1.0, 1.25, 1.5]);
        assert_eq!(values("0:1:0.1").len(), 11);
        assert_eq!(values("0:1:0.1")[7], 0.7);
    }

    #[test]
    fn bad_axes_say_what_is_wrong() {
        let reason = |text: &str| text.parse::<Axis>().unwrap_err().reason;
        assert!(reason("0:10").contains("2 parts"));
        assert!(reason("0:10:0").contains("must be positive"));
        assert!(reason("0:10:-1").contains("must be positive"));
        assert!(reason("10:0:1").contains("below FROM"));
        assert!(reason("a:10:1").contains("FROM `a`"));
        assert!(reason("0:nan:1").contains("not finite"));
        assert!(reason("0:0.1:0.0001").contains("same at the 3 decimals"));
        assert!(reason("0:1e9:1").contains("more than"));
        assert!(reason("").contains("not a number"));
        let e = "0:10".parse::<Axis>().unwrap_err().to_string();
        assert!(e.starts_with("`0:10` is not FROM:TO:STEP"), "{e}");
    }

    #[test]
    fn values_are_written_with_fixed_decimals_and_no_negative_zero() {
        assert_eq!(format_value(0.5), "0.500");
        assert_eq!(format_value(-0.0), "0.000");
        assert_eq!(format_value(-0.0001), "0.000");
        assert_eq!(format_value(12.0), "12.000");
        assert_eq!(format_value(-5.25), "-5.250");
        assert_eq!(
            "0:20:10".parse::<Axis>().unwrap().to_string(),
            "0.000, 10.000, 20.000"
        );
        assert_eq!(short_value("10.000"), "10");
        assert_eq!(short_value("0.500"), "0.5");
        assert_eq!(short_value("12"), "12");
    }

    #[test]
    fn lists_are_sorted_and_must_be_distinct() {
        let axis = Axis::from_values(vec![1.1, 0.5]).unwrap();
        assert_eq!(axis.values(), [0.5, 1.1]);
        assert!(Axis::from_values(vec![0.5, 0.5]).is_err());
        assert!(Axis::from_values(vec![]).is_err());
        assert!(Axis::from_values(vec![f64::INFINITY]).is_err());
    }
}
