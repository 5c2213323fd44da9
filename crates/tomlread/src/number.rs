//! Numbers from the raw text the TOML parser keeps: integers in any radix,
//! floats including `inf` and `nan`.

use toml::de::DeValue;

/// A TOML number as `f64`, or why it is not one.
///
/// Integers are converted exactly up to 2^53; floats keep their sign,
/// infinities and NaN (checks reject those later, at the value's position).
/// A float literal too large for `f64` (`1e400`) is an error, not infinity.
pub(crate) fn to_f64(value: &DeValue<'_>) -> Result<f64, String> {
    match value {
        DeValue::Integer(int) => int_to_i64(int.as_str(), int.radix()).map(|v| v as f64),
        DeValue::Float(float) => {
            let raw = float.as_str();
            let parsed: f64 = raw
                .parse()
                .map_err(|_| format!("`{raw}` is not a number"))?;
            if parsed.is_infinite() && !raw.contains("inf") {
                Err(format!("{raw} is too large for a 64-bit float"))
            } else {
                Ok(parsed)
            }
        }
        other => Err(format!("must be a number, found {}", other.type_str())),
    }
}

/// A TOML integer as `i64`, or why it is not one.
pub(crate) fn to_i64(value: &DeValue<'_>) -> Result<i64, String> {
    match value {
        DeValue::Integer(int) => int_to_i64(int.as_str(), int.radix()),
        DeValue::Float(_) => Err("must be an integer, found a float".to_string()),
        other => Err(format!("must be an integer, found {}", other.type_str())),
    }
}

fn int_to_i64(digits: &str, radix: u32) -> Result<i64, String> {
    if !matches!(radix, 2 | 8 | 10 | 16) {
        return Err(format!("integer radix {radix} is not TOML's"));
    }
    i64::from_str_radix(digits, radix)
        .map_err(|_| format!("integer {digits} does not fit in 64 bits"))
}
