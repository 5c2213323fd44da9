//! Counter-based random draws: every number is a pure function of its key,
//! (seed, item, purpose) and which draw of that key it is, so a run gives
//! the same bytes on every machine and thread count, and no draw depends on
//! the order of others. There is no generator state to carry or share.
//!
//! The item is what the draw is about, counted on up to two levels (a scan
//! and one of its beams; a telegram and one of its bytes); the purpose keeps
//! the streams of one item apart (range noise, glass, sunlight). The
//! numbers come from SplitMix64's finaliser applied to each word of the key
//! in turn, each word spread by its own odd constant.
//!
//! ```
//! use draw::Key;
//!
//! const NOISE: u64 = 1;
//! let key = Key::new(7, (3, 100), NOISE);
//! assert_eq!(key.bits(0), Key::new(7, (3, 100), NOISE).bits(0));
//! assert_ne!(key.bits(0), key.bits(1));
//! assert!((0.0..1.0).contains(&key.uniform(0)));
//! assert!(key.gaussian().is_finite());
//! assert!(key.below(0, 10) < 10);
//! ```
//!
//! Not cryptographic: the draws are for simulation and test input.

/// The key of a family of draws: a seed, what they are about, and what for.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Key {
    /// The seed of the whole run.
    pub seed: u64,
    /// What the draws are about, on two levels: (scan, beam), (telegram,
    /// byte), or (item, 0) for one level.
    pub item: (u64, u64),
    /// What they are for: each purpose is an independent stream.
    pub purpose: u64,
}

impl Key {
    /// The key of `purpose`'s draws for `item` under `seed`.
    pub const fn new(seed: u64, item: (u64, u64), purpose: u64) -> Key {
        Key {
            seed,
            item,
            purpose,
        }
    }

    /// Draw `n` (0, 1, …) of the key: 64 random bits.
    pub fn bits(self, n: u64) -> u64 {
        let mut h = mix(self.seed ^ 0x6a09_e667_f3bc_c908);
        h = mix(h ^ self.item.0.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        h = mix(h ^ self.item.1.wrapping_mul(0xc2b2_ae3d_27d4_eb4f));
        h = mix(h ^ self.purpose.wrapping_mul(0x1656_67b1_9e37_79f9));
        mix(h ^ n.wrapping_mul(0x27d4_eb2f_1656_67c5))
    }

    /// Draw `n` of the key, uniform in [0, 1).
    pub fn uniform(self, n: u64) -> f64 {
        unit(self.bits(n))
    }

    /// A standard normal draw: Box–Muller over the key's uniform draws 0
    /// and 1.
    pub fn gaussian(self) -> f64 {
        let u1 = self.uniform(0);
        let u2 = self.uniform(1);
        let radius = (-2.0 * (1.0 - u1).ln()).sqrt();
        radius * (std::f64::consts::TAU * u2).cos()
    }

    /// Draw `n` of the key, in `0..bound`: the remainder of its 64 bits, so
    /// as good as uniform for bounds far below 2⁶⁴ (a bound of 0 gives 0).
    pub fn below(self, n: u64, bound: u64) -> u64 {
        self.bits(n) % bound.max(1)
    }
}

/// 64 random bits as a uniform number in [0, 1): their top 53 bits, so
/// every value is a multiple of 2⁻⁵³.
pub fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// SplitMix64's finaliser: a bijective mix with good avalanche.
pub const fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GLASS: u64 = 3;
    const BIAS: u64 = 2;

    #[test]
    fn draws_are_pure_functions_of_their_key() {
        let key = Key::new(7, (3, 100), GLASS);
        assert_eq!(key.bits(0), Key::new(7, (3, 100), GLASS).bits(0));
        for other in [
            Key::new(8, (3, 100), GLASS),
            Key::new(7, (4, 100), GLASS),
            Key::new(7, (3, 101), GLASS),
            Key::new(7, (3, 100), BIAS),
        ] {
            assert_ne!(key.bits(0), other.bits(0), "{other:?}");
        }
        assert_ne!(key.bits(0), key.bits(1));
        // The two levels of an item are not interchangeable.
        assert_ne!(
            Key::new(7, (1, 2), GLASS).bits(0),
            Key::new(7, (2, 1), GLASS).bits(0)
        );
    }

    #[test]
    fn mix_is_splitmix64s_finaliser() {
        // SplitMix64 seeded with 0 first outputs mix(0x9e3779b97f4a7c15):
        // 0xe220a8397b1dcdaf (Vigna's reference implementation).
        assert_eq!(mix(0x9e37_79b9_7f4a_7c15), 0xe220_a839_7b1d_cdaf);
        assert_eq!(mix(0), 0);
    }

    #[test]
    fn unit_takes_the_top_53_bits() {
        assert_eq!(unit(0), 0.0);
        assert_eq!(unit(u64::MAX), 1.0 - f64::EPSILON / 2.0);
        assert_eq!(unit(1 << 63), 0.5);
        assert_eq!(unit((1 << 11) - 1), 0.0);
    }

    #[test]
    fn uniform_draws_have_the_moments_of_u01() {
        let n = 200_000u64;
        let xs: Vec<f64> = (0..n)
            .map(|i| Key::new(1, (i, 0), GLASS).uniform(0))
            .collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
        assert!((var - 1.0 / 12.0).abs() < 0.002, "{var}");
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
    }

    #[test]
    fn gaussian_draws_have_unit_spread_and_a_normals_tails() {
        let n = 200_000u64;
        let xs: Vec<f64> = (0..n).map(|i| Key::new(2, (i, 5), 1).gaussian()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((sd - 1.0).abs() < 0.01, "{sd}");
        // About 4.55 % beyond 2σ.
        let beyond = xs.iter().filter(|x| x.abs() > 2.0).count() as f64 / n as f64;
        assert!((beyond - 0.0455).abs() < 0.003, "{beyond}");
    }

    #[test]
    fn draws_below_a_bound_fill_it_evenly() {
        let mut counts = [0u32; 10];
        for i in 0..100_000 {
            counts[Key::new(3, (i, 0), 9).below(0, 10) as usize] += 1;
        }
        assert!(
            counts.iter().all(|&c| (9_500..10_500).contains(&c)),
            "{counts:?}"
        );
        assert_eq!(Key::new(3, (0, 0), 9).below(0, 0), 0);
    }
}
