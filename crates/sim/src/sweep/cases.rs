//! Cases: their seeds, their draws, and which of them a shard runs.
//!
//! Case `i` of a study with master seed `S` has the seed
//! [`case_seed`]`(S, i)`: one SplitMix64 step of `S ^ m(i)`, where `m(i)` is
//! one SplitMix64 step of `i`. Its values are drawn from a fresh
//! [`Rng::new`]`(case_seed)` in the order of the `[[vary]]` list, and its
//! measurement noise (when the case's scenario has a `[noise]` table and
//! the study does not fix `noise.seed` itself) is seeded with
//! [`noise_seed`]`(case_seed)`. A case's scenario thus depends on the study
//! and its index alone: not on the thread count, the shards, nor the order
//! in which cases run.
//!
//! A shard `K/N` runs the cases with `index % N == K`.

use crate::rng::{Rng, splitmix64};

use super::SweepError;
use super::dist::Sample;
use super::spec::Vary;

/// The seed of case `index` of a study with master seed `master`.
pub fn case_seed(master: u64, index: u64) -> u64 {
    let mut i = index;
    let mut s = master ^ splitmix64(&mut i);
    splitmix64(&mut s)
}

/// The measurement-noise seed of a case with seed `case_seed`: one
/// SplitMix64 step of `case_seed ^ 0x6e6f697365` (`"noise"`), its top 63
/// bits (a scenario's seed is a TOML integer, at most `2^63 - 1`).
pub fn noise_seed(case_seed: u64) -> u64 {
    let mut s = case_seed ^ 0x006e_6f69_7365;
    splitmix64(&mut s) >> 1
}

/// One case's seed and drawn values.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseDraw {
    /// The case index.
    pub index: u64,
    /// [`case_seed`] of the study's seed and the index.
    pub seed: u64,
    /// One value per `[[vary]]` entry, in the file's order.
    pub values: Vec<Sample>,
    /// [`noise_seed`] of the case seed.
    pub noise_seed: u64,
}

impl CaseDraw {
    /// Draw case `index` of a study with master seed `master` varying `vary`.
    pub fn new(master: u64, index: u64, vary: &[Vary]) -> Self {
        let seed = case_seed(master, index);
        let mut rng = Rng::new(seed);
        let values = vary.iter().map(|v| v.dist.sample(&mut rng)).collect();
        Self {
            index,
            seed,
            values,
            noise_seed: noise_seed(seed),
        }
    }
}

/// A part of a study: the cases with `index % n == k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    /// This shard's index, `0..n`.
    pub k: u64,
    /// The number of shards (`>= 1`).
    pub n: u64,
}

/// The environment variables a shard may come from.
pub const SLURM_ID: &str = "SLURM_ARRAY_TASK_ID";
/// The number of tasks of a Slurm array job.
pub const SLURM_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
/// The smallest task id of a Slurm array job (ids need not start at 0).
pub const SLURM_MIN: &str = "SLURM_ARRAY_TASK_MIN";
/// The step between the task ids of a Slurm array job (`--array=0-9:2`).
pub const SLURM_STEP: &str = "SLURM_ARRAY_TASK_STEP";
/// A Kubernetes Indexed Job's completion index.
pub const K8S_INDEX: &str = "JOB_COMPLETION_INDEX";

fn parse_u64(what: &str, value: &str, from: &str) -> Result<u64, SweepError> {
    value
        .trim()
        .parse::<u64>()
        .map_err(|_| SweepError::BadShard {
            what: what.into(),
            value: value.into(),
            from: from.into(),
            reason: "not a non-negative integer".into(),
        })
}

impl Shard {
    /// The shard `k` of `n`, checked (`n >= 1`, `k < n`); `from` names
    /// where the values came from, for the error.
    pub fn new(k: u64, n: u64, from: &str) -> Result<Self, SweepError> {
        if n == 0 {
            return Err(SweepError::BadShard {
                what: "count".into(),
                value: n.to_string(),
                from: from.into(),
                reason: "there must be at least one shard".into(),
            });
        }
        if k >= n {
            return Err(SweepError::BadShard {
                what: "index".into(),
                value: k.to_string(),
                from: from.into(),
                reason: format!("must be below the shard count {n} (shards are 0..{n})"),
            });
        }
        Ok(Self { k, n })
    }

    /// Parse `K/N` (the CLI's `--shard`).
    pub fn parse(text: &str, from: &str) -> Result<Self, SweepError> {
        let (k, n) = text.split_once('/').ok_or_else(|| SweepError::BadShard {
            what: "K/N".into(),
            value: text.into(),
            from: from.into(),
            reason: "expected `K/N`, e.g. `0/4`".into(),
        })?;
        let k = parse_u64("index", k, from)?;
        let n = parse_u64("count", n, from)?;
        Self::new(k, n, from)
    }

    /// The shard of a run: `flag` (`--shard K/N`) if given; else from a
    /// Slurm array job (`SLURM_ARRAY_TASK_ID` less `SLURM_ARRAY_TASK_MIN`,
    /// divided by `SLURM_ARRAY_TASK_STEP`, of `SLURM_ARRAY_TASK_COUNT`);
    /// else from a Kubernetes Indexed Job (`JOB_COMPLETION_INDEX` of
    /// `shards`, the CLI's `--shards N`); else none. `env` looks a variable
    /// up (`std::env::var(..).ok()` in the tool).
    pub fn resolve(
        flag: Option<&str>,
        shards: Option<u64>,
        env: impl Fn(&str) -> Option<String>,
    ) -> Result<Option<Self>, SweepError> {
        if let Some(text) = flag {
            let s = Self::parse(text, "--shard")?;
            if let Some(n) = shards.filter(|&n| n != s.n) {
                return Err(SweepError::BadShard {
                    what: "count".into(),
                    value: n.to_string(),
                    from: "--shards".into(),
                    reason: format!("differs from the count {} of --shard {text}", s.n),
                });
            }
            return Ok(Some(s));
        }
        if let Some(id) = env(SLURM_ID) {
            let id = parse_u64("index", &id, SLURM_ID)?;
            let Some(count) = env(SLURM_COUNT) else {
                return Err(SweepError::MissingShardCount {
                    index: id,
                    from: SLURM_ID.into(),
                    missing: format!("{SLURM_COUNT} is not set"),
                });
            };
            let count = parse_u64("count", &count, SLURM_COUNT)?;
            let min = env(SLURM_MIN)
                .map(|v| parse_u64("index", &v, SLURM_MIN))
                .transpose()?
                .unwrap_or(0);
            let step = env(SLURM_STEP)
                .map(|v| parse_u64("count", &v, SLURM_STEP))
                .transpose()?
                .unwrap_or(1)
                .max(1);
            let offset = id.checked_sub(min).filter(|o| o % step == 0);
            let Some(offset) = offset else {
                return Err(SweepError::BadShard {
                    what: "index".into(),
                    value: id.to_string(),
                    from: SLURM_ID.into(),
                    reason: format!(
                        "not {SLURM_MIN} = {min} plus a multiple of {SLURM_STEP} = {step}"
                    ),
                });
            };
            let from = format!("{SLURM_ID} and {SLURM_COUNT}");
            let s = Self::new(offset / step, count, &from)?;
            if let Some(n) = shards.filter(|&n| n != count) {
                return Err(SweepError::BadShard {
                    what: "count".into(),
                    value: n.to_string(),
                    from: "--shards".into(),
                    reason: format!("differs from {SLURM_COUNT} = {count}"),
                });
            }
            return Ok(Some(s));
        }
        if let Some(index) = env(K8S_INDEX) {
            let index = parse_u64("index", &index, K8S_INDEX)?;
            let Some(n) = shards else {
                return Err(SweepError::MissingShardCount {
                    index,
                    from: K8S_INDEX.into(),
                    missing: "pass --shards N (the Indexed Job's completions)".into(),
                });
            };
            return Self::new(index, n, &format!("{K8S_INDEX} and --shards")).map(Some);
        }
        match shards {
            Some(n) => Err(SweepError::BadShard {
                what: "count".into(),
                value: n.to_string(),
                from: "--shards".into(),
                reason: format!("needs a shard index: --shard K/N, {SLURM_ID} or {K8S_INDEX}"),
            }),
            None => Ok(None),
        }
    }

    /// Whether case `index` belongs to this shard.
    pub fn contains(&self, index: u64) -> bool {
        index % self.n == self.k
    }

    /// This shard's case indices among `0..cases`, in order.
    pub fn indices(&self, cases: u64) -> impl Iterator<Item = u64> + use<> {
        let Self { k, n } = *self;
        (k..cases).step_by(usize::try_from(n).unwrap_or(usize::MAX))
    }

    /// `shard-K-of-N`, the default folder of a shard.
    pub fn folder_name(&self) -> String {
        format!("shard-{}-of-{}", self.k, self.n)
    }
}

#[cfg(test)]
mod tests {
    // Law: case seeds are distinct for distinct indices and fixed forever;
    // the shards of N partition the cases; every refused shard names the
    // value and its source.
    use super::*;

    #[test]
    fn shards_partition_the_cases() {
        let n = 3;
        let mut seen = [0u32; 10];
        for k in 0..n {
            let s = Shard::new(k, n, "test").unwrap();
            for i in s.indices(10) {
                assert!(s.contains(i));
                seen[i as usize] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
    }

    #[test]
    fn seeds_differ() {
        let mut seeds: Vec<u64> = (0..1000).map(|i| case_seed(42, i)).collect();
        seeds.sort_unstable();
        seeds.dedup();
        assert_eq!(seeds.len(), 1000);
        assert!(noise_seed(u64::MAX) <= i64::MAX as u64);
    }
}
