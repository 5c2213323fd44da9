//! Round numbers for scale bars, range rings and colour-bar ticks.

/// The longest "nice" length (1, 2 or 5 × 10ⁿ) not above `at_most`; 1 for
/// a bound that is not a positive finite number.
pub fn nice_length(at_most: f64) -> f64 {
    if !(at_most.is_finite() && at_most > 0.0) {
        return 1.0;
    }
    let decade = 10f64.powf(at_most.log10().floor());
    [5.0, 2.0, 1.0]
        .iter()
        .map(|m| m * decade)
        .find(|&l| l <= at_most * (1.0 + 1e-9))
        .unwrap_or(decade)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_lengths_are_one_two_five_steps() {
        assert_eq!(nice_length(1.0), 1.0);
        assert_eq!(nice_length(1.99), 1.0);
        assert_eq!(nice_length(2.0), 2.0);
        assert_eq!(nice_length(4.9), 2.0);
        assert_eq!(nice_length(7.0), 5.0);
        assert_eq!(nice_length(0.3), 0.2);
        assert_eq!(nice_length(0.07), 0.05);
        assert!((nice_length(37.0) - 20.0).abs() < 1e-9);
        assert_eq!(nice_length(f64::NAN), 1.0);
        assert_eq!(nice_length(-3.0), 1.0);
    }
}
