//! `K/N`: the K-th of N disjoint slices of a sweep's grid, given or read
//! from a batch system's environment (`--shard auto`).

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

/// Where `--shard auto` found its shard: the batch systems it knows, in
/// the order it looks for them.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ShardSource {
    /// A Slurm job array: `SLURM_ARRAY_TASK_ID` among
    /// `SLURM_ARRAY_TASK_MIN`..`SLURM_ARRAY_TASK_MAX` (step 1), so an array
    /// `0-3` and an array `1-4` both run shards 1/4 … 4/4.
    Slurm,
    /// A Kubernetes indexed Job: `JOB_COMPLETION_INDEX` (0-based), with the
    /// Job's `completions` passed as `SHARD_COUNT` (Kubernetes does not put
    /// it in the environment).
    Kubernetes,
    /// `SHARD_INDEX` (0-based, as Kubernetes' and Bazel's indices) of
    /// `SHARD_COUNT`.
    Environment,
}

impl ShardSource {
    /// The variables the source was read from, for messages.
    pub fn describe(self) -> &'static str {
        match self {
            ShardSource::Slurm => "the Slurm array (SLURM_ARRAY_TASK_ID, _MIN, _MAX)",
            ShardSource::Kubernetes => {
                "the Kubernetes indexed Job (JOB_COMPLETION_INDEX of SHARD_COUNT)"
            }
            ShardSource::Environment => "SHARD_INDEX of SHARD_COUNT",
        }
    }
}

/// What `--shard auto` could not make a shard of.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AutoShardError {
    /// None of the variables is set.
    #[error(
        "--shard auto found no shard in the environment: set SLURM_ARRAY_TASK_ID (a Slurm \
         array), JOB_COMPLETION_INDEX and SHARD_COUNT (a Kubernetes indexed Job), or \
         SHARD_INDEX (from 0) and SHARD_COUNT"
    )]
    Missing,
    /// A variable is missing, not a number, or out of range.
    #[error("--shard auto: {0}")]
    Bad(String),
}

impl Shard {
    /// The shard a batch system gives this process, read through `var`
    /// (the environment: `|name| std::env::var(name).ok()`): a Slurm array
    /// task first, then a Kubernetes indexed Job, then `SHARD_INDEX` of
    /// `SHARD_COUNT`. See [`ShardSource`] for each one's variables.
    pub fn from_environment(
        var: impl Fn(&str) -> Option<String>,
    ) -> Result<(Shard, ShardSource), AutoShardError> {
        let number = |name: &str| -> Result<Option<u32>, AutoShardError> {
            var(name)
                .map(|text| {
                    text.trim().parse::<u32>().map_err(|_| {
                        AutoShardError::Bad(format!("{name}=`{text}` is not a whole number"))
                    })
                })
                .transpose()
        };
        let required = |name: &str, why: &str| -> Result<u32, AutoShardError> {
            number(name)?.ok_or_else(|| AutoShardError::Bad(format!("{name} is not set ({why})")))
        };
        let zero_based = |index: u32, count: u32, names: &str| {
            if index >= count {
                return Err(AutoShardError::Bad(format!(
                    "{names}: index {index} is not below the count {count} (the index counts from 0)"
                )));
            }
            Shard::new(index + 1, count).map_err(|e| AutoShardError::Bad(e.to_string()))
        };
        if let Some(task) = number("SLURM_ARRAY_TASK_ID")? {
            let why = "a Slurm array task sets it";
            let (min, max) = (
                required("SLURM_ARRAY_TASK_MIN", why)?,
                required("SLURM_ARRAY_TASK_MAX", why)?,
            );
            if number("SLURM_ARRAY_TASK_STEP")?.is_some_and(|step| step != 1) {
                return Err(AutoShardError::Bad(
                    "the Slurm array steps by more than 1: give it as MIN-MAX".to_string(),
                ));
            }
            if !(min..=max).contains(&task) {
                return Err(AutoShardError::Bad(format!(
                    "SLURM_ARRAY_TASK_ID {task} lies outside the array {min}-{max}"
                )));
            }
            let shard = zero_based(task - min, max - min + 1, "SLURM_ARRAY_TASK_ID")?;
            return Ok((shard, ShardSource::Slurm));
        }
        if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            let count = required("SHARD_COUNT", "set it to the indexed Job's completions")?;
            let shard = zero_based(index, count, "JOB_COMPLETION_INDEX of SHARD_COUNT")?;
            return Ok((shard, ShardSource::Kubernetes));
        }
        match (number("SHARD_INDEX")?, number("SHARD_COUNT")?) {
            (Some(index), Some(count)) => Ok((
                zero_based(index, count, "SHARD_INDEX of SHARD_COUNT")?,
                ShardSource::Environment,
            )),
            (Some(_), None) => Err(AutoShardError::Bad(
                "SHARD_INDEX is set but SHARD_COUNT is not".to_string(),
            )),
            (None, Some(_)) => Err(AutoShardError::Bad(
                "SHARD_COUNT is set but SHARD_INDEX is not".to_string(),
            )),
            (None, None) => Err(AutoShardError::Missing),
        }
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

    fn auto(vars: &[(&str, &str)]) -> Result<(Shard, ShardSource), AutoShardError> {
        Shard::from_environment(|name| {
            vars.iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| v.to_string())
        })
    }

    #[test]
    fn slurm_arrays_from_0_and_from_1_give_the_same_shards() {
        for (min, max) in [(0, 3), (1, 4), (10, 13)] {
            let shards: Vec<String> = (min..=max)
                .map(|task| {
                    let (task, min, max) = (task.to_string(), min.to_string(), max.to_string());
                    let vars = [
                        ("SLURM_ARRAY_TASK_ID", task.as_str()),
                        ("SLURM_ARRAY_TASK_MIN", &min),
                        ("SLURM_ARRAY_TASK_MAX", &max),
                        ("SLURM_ARRAY_TASK_STEP", "1"),
                        ("SHARD_INDEX", "7"),
                    ];
                    let (shard, source) = auto(&vars).unwrap();
                    assert_eq!(source, ShardSource::Slurm);
                    shard.to_string()
                })
                .collect();
            assert_eq!(shards, ["1/4", "2/4", "3/4", "4/4"]);
        }
    }

    #[test]
    fn kubernetes_and_plain_indices_count_from_0() {
        let k8s = auto(&[("JOB_COMPLETION_INDEX", "2"), ("SHARD_COUNT", "3")]).unwrap();
        assert_eq!(k8s, (Shard::new(3, 3).unwrap(), ShardSource::Kubernetes));
        let plain = auto(&[("SHARD_INDEX", "0"), ("SHARD_COUNT", "5")]).unwrap();
        assert_eq!(plain, (Shard::new(1, 5).unwrap(), ShardSource::Environment));
    }

    #[test]
    fn auto_without_or_with_bad_variables_says_which() {
        assert_eq!(auto(&[]), Err(AutoShardError::Missing));
        let bad = |vars: &[(&str, &str)]| auto(vars).unwrap_err().to_string();
        assert!(bad(&[("SHARD_INDEX", "3"), ("SHARD_COUNT", "3")]).contains("counts from 0"));
        assert!(bad(&[("SHARD_INDEX", "x"), ("SHARD_COUNT", "3")]).contains("SHARD_INDEX=`x`"));
        assert!(bad(&[("SHARD_INDEX", "1")]).contains("SHARD_COUNT is not"));
        assert!(bad(&[("JOB_COMPLETION_INDEX", "1")]).contains("SHARD_COUNT is not set"));
        assert!(bad(&[("SLURM_ARRAY_TASK_ID", "1")]).contains("SLURM_ARRAY_TASK_MIN"));
        let stepped = [
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "8"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ];
        assert!(bad(&stepped).contains("steps by more than 1"));
        assert_eq!(
            auto(&[("SHARD_COUNT", "0"), ("SHARD_INDEX", "0")]).unwrap_err(),
            AutoShardError::Bad(
                "SHARD_INDEX of SHARD_COUNT: index 0 is not below the count 0 (the index counts from 0)"
                    .to_string()
            )
        );
    }
}
