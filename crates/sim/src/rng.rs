//! Counter-based random draws: every number is a pure function of
//! (seed, scan index, beam index, purpose), so a run gives the same bytes on
//! every machine and thread count, and no draw depends on the order of others.

/// What a draw is for; each purpose is an independent stream.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// The statistical range noise of a shot (two draws: 0 and 1).
    RangeNoise = 1,
    /// The device's systematic range error (drawn once per device).
    Bias = 2,
    /// What a glass pane does with a beam (one draw per bounce).
    Glass = 3,
    /// Whether sunlight dazzles a beam.
    Dazzle = 4,
    /// Odometry drift.
    Odometry = 5,
}

/// One 64-bit draw for `(seed, scan, beam, purpose, sub)`.
pub fn draw(seed: u64, scan: u64, beam: u64, purpose: Purpose, sub: u64) -> u64 {
    let mut h = mix(seed ^ 0x6a09_e667_f3bc_c908);
    h = mix(h ^ scan.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    h = mix(h ^ beam.wrapping_mul(0xc2b2_ae3d_27d4_eb4f));
    h = mix(h ^ (purpose as u64).wrapping_mul(0x1656_67b1_9e37_79f9));
    mix(h ^ sub.wrapping_mul(0x27d4_eb2f_1656_67c5))
}

/// A uniform draw in [0, 1).
pub fn uniform(seed: u64, scan: u64, beam: u64, purpose: Purpose, sub: u64) -> f64 {
    (draw(seed, scan, beam, purpose, sub) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal draw (Box–Muller over two uniform draws).
pub fn normal(seed: u64, scan: u64, beam: u64, purpose: Purpose) -> f64 {
    let u1 = uniform(seed, scan, beam, purpose, 0);
    let u2 = uniform(seed, scan, beam, purpose, 1);
    let radius = (-2.0 * (1.0 - u1).ln()).sqrt();
    radius * (std::f64::consts::TAU * u2).cos()
}

/// SplitMix64's finaliser: a bijective mix with good avalanche.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_pure_functions_of_their_key() {
        assert_eq!(
            draw(7, 3, 100, Purpose::Glass, 0),
            draw(7, 3, 100, Purpose::Glass, 0)
        );
        assert_ne!(
            draw(7, 3, 100, Purpose::Glass, 0),
            draw(8, 3, 100, Purpose::Glass, 0)
        );
        assert_ne!(
            draw(7, 3, 100, Purpose::Glass, 0),
            draw(7, 4, 100, Purpose::Glass, 0)
        );
        assert_ne!(
            draw(7, 3, 100, Purpose::Glass, 0),
            draw(7, 3, 101, Purpose::Glass, 0)
        );
        assert_ne!(
            draw(7, 3, 100, Purpose::Glass, 0),
            draw(7, 3, 100, Purpose::Bias, 0)
        );
    }

    #[test]
    fn uniform_draws_have_the_moments_of_u01() {
        let n = 200_000u64;
        let xs: Vec<f64> = (0..n)
            .map(|i| uniform(1, i, 0, Purpose::Glass, 0))
            .collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
        assert!((var - 1.0 / 12.0).abs() < 0.002, "{var}");
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
    }

    #[test]
    fn normal_draws_have_unit_spread() {
        let n = 200_000u64;
        let xs: Vec<f64> = (0..n)
            .map(|i| normal(2, i, 5, Purpose::RangeNoise))
            .collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((sd - 1.0).abs() < 0.01, "{sd}");
        // Tails as a normal's: about 4.55 % beyond 2σ.
        let beyond = xs.iter().filter(|x| x.abs() > 2.0).count() as f64 / n as f64;
        assert!((beyond - 0.0455).abs() < 0.003, "{beyond}");
    }
}
