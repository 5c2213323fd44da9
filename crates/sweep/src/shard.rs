//! `K/N`: the K-th of N disjoint slices of a sweep's grid.

use std::fmt;
use std::str::FromStr;

/// The K-th (1-based) of N slices of a sweep's grid.
///
/// Point `i` of the grid (in its canonical order: scenario name, tilt,
/// height, speed) belongs to shard `i mod N + 1`. The assignment depends on
/// nothing but the grid, so shards run anywhere, with any `--jobs`, make up
/// the whole exactly once; dealing the points out in turn rather than in
/// blocks spreads slow and fast scenarios evenly.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Shard {
    index: u32,
    count: u32,
}

/// Text that is not a shard.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{text}` is not a shard K/N (1 ≤ K ≤ N): {reason}")]
pub struct ShardError {
    /// The text given.
    pub text: String,
    /// What is wrong with it.
    pub reason: String,
}

impl Shard {
    /// The whole grid: shard 1/1.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Shard `index` of `count` (1-based).
    pub fn new(index: u32, count: u32) -> Result<Shard, ShardError> {
        let err = |reason: String| ShardError {
            text: format!("{index}/{count}"),
            reason,
        };
        if count == 0 {
            return Err(err("N must be at least 1".to_string()));
        }
        if index == 0 || index > count {
            return Err(err(format!("K must lie between 1 and {count}")));
        }
        Ok(Shard { index, count })
    }

    /// K, 1-based.
    pub fn index(self) -> u32 {
        self.index
    }

    /// N.
    pub fn count(self) -> u32 {
        self.count
    }

    /// Whether this is the whole grid (1/1).
    pub fn is_whole(self) -> bool {
        self.count == 1
    }

    /// Whether grid point `point` (its index in the canonical order) is in this shard.
    pub fn holds(self, point: usize) -> bool {
        point % self.count as usize == self.index as usize - 1
    }
}

impl FromStr for Shard {
    type Err = ShardError;

    fn from_str(text: &str) -> Result<Shard, ShardError> {
        let err = |reason: &str| ShardError {
            text: text.to_string(),
            reason: reason.to_string(),
        };
        let (k, n) = text.split_once('/').ok_or_else(|| err("no `/`"))?;
        let k: u32 = k
            .trim()
            .parse()
            .map_err(|_| err("K is not a whole number"))?;
        let n: u32 = n
            .trim()
            .parse()
            .map_err(|_| err("N is not a whole number"))?;
        Shard::new(k, n).map_err(|e| ShardError {
            text: text.to_string(),
            reason: e.reason,
        })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_print_as_k_of_n() {
        let s: Shard = "2/3".parse().unwrap();
        assert_eq!((s.index(), s.count()), (2, 3));
        assert_eq!(s.to_string(), "2/3");
        assert_eq!(" 1 / 1 ".parse::<Shard>().unwrap(), Shard::WHOLE);
    }

    #[test]
    fn bad_shards_say_why() {
        let reason = |t: &str| t.parse::<Shard>().unwrap_err().reason;
        assert_eq!(reason("0/2"), "K must lie between 1 and 2");
        assert_eq!(reason("3/2"), "K must lie between 1 and 2");
        assert_eq!(reason("1/0"), "N must be at least 1");
        assert_eq!(reason("2"), "no `/`");
        assert_eq!(reason("a/2"), "K is not a whole number");
        assert_eq!(reason("1/-2"), "N is not a whole number");
    }

    #[test]
    fn every_point_is_in_exactly_one_shard() {
        for n in 1..6 {
            let shards: Vec<Shard> = (1..=n).map(|k| Shard::new(k, n).unwrap()).collect();
            for point in 0..40 {
                assert_eq!(
                    shards.iter().filter(|s| s.holds(point)).count(),
                    1,
                    "{point} of {n}"
                );
            }
        }
        // Dealt out in turn: 1/3 holds 0, 3, 6, …
        let first = Shard::new(1, 3).unwrap();
        let held: Vec<usize> = (0..10).filter(|&p| first.holds(p)).collect();
        assert_eq!(held, [0, 3, 6, 9]);
    }
}
