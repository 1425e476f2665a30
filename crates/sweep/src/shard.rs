//! Shards: shard `I` of `N` takes the cases with `k mod N = I`.

use crate::SweepError;

/// One shard of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// Where the shard came from (for the log line).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardSource {
    /// `--shard I/N`.
    Flag,
    /// `SLURM_ARRAY_TASK_ID` (less `SLURM_ARRAY_TASK_MIN`) of `SLURM_ARRAY_TASK_COUNT`.
    Slurm,
    /// `JOB_COMPLETION_INDEX` of `--shard-count` or `TRACKSIM_SHARD_COUNT`.
    Kubernetes,
    /// None given: the whole sweep.
    Whole,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parse `I/N`.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("`{text}` is not a shard I/N with 0 ≤ I < N (e.g. 0/3)");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (i, n) = (
            i.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        Shard::new(i, n).ok_or_else(bad)
    }

    /// `index` of `count`, when `index < count`.
    pub fn new(index: usize, count: usize) -> Option<Shard> {
        (index < count).then_some(Shard { index, count })
    }

    /// True when case `k` is this shard's.
    pub fn takes(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// The shard from the flag, else from the batch engine's variables (`var` reads one; the
    /// command line passes `std::env::var`): Slurm's array task (`SLURM_ARRAY_TASK_ID` less
    /// `SLURM_ARRAY_TASK_MIN`, of `SLURM_ARRAY_TASK_COUNT`), else a Kubernetes Indexed Job's
    /// `JOB_COMPLETION_INDEX` of `count` (`--shard-count`) or `TRACKSIM_SHARD_COUNT`; else the
    /// whole sweep. A variable that is set but wrong is an error naming it.
    pub fn resolve(
        flag: Option<Shard>,
        count: Option<usize>,
        var: impl Fn(&str) -> Option<String>,
    ) -> Result<(Shard, ShardSource), SweepError> {
        if let Some(s) = flag {
            return Ok((s, ShardSource::Flag));
        }
        let number = |name: &str| -> Result<Option<usize>, SweepError> {
            match var(name) {
                None => Ok(None),
                Some(v) => v.trim().parse::<usize>().map(Some).map_err(|_| {
                    SweepError::invalid(
                        "the environment",
                        name,
                        format!("`{v}` is not a whole number"),
                    )
                }),
            }
        };
        let out_of = |name: &str, i: usize, n: usize| {
            SweepError::invalid(
                "the environment",
                name,
                format!("shard {i} is not below the shard count {n}"),
            )
        };
        if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let n = number("SLURM_ARRAY_TASK_COUNT")?.ok_or_else(|| {
                SweepError::invalid(
                    "the environment",
                    "SLURM_ARRAY_TASK_COUNT",
                    "SLURM_ARRAY_TASK_ID is set but the task count is not",
                )
            })?;
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let i = id.checked_sub(min).ok_or_else(|| {
                SweepError::invalid(
                    "the environment",
                    "SLURM_ARRAY_TASK_ID",
                    format!("{id} is below SLURM_ARRAY_TASK_MIN = {min}"),
                )
            })?;
            let s = Shard::new(i, n).ok_or_else(|| out_of("SLURM_ARRAY_TASK_ID", i, n))?;
            return Ok((s, ShardSource::Slurm));
        }
        if let Some(i) = number("JOB_COMPLETION_INDEX")? {
            let n = match count {
                Some(n) => n,
                None => number("TRACKSIM_SHARD_COUNT")?.ok_or_else(|| {
                    SweepError::invalid(
                        "the environment",
                        "JOB_COMPLETION_INDEX",
                        "set, but the shard count is not: give --shard-count N or \
                         TRACKSIM_SHARD_COUNT (the Job's completions)",
                    )
                })?,
            };
            let s = Shard::new(i, n).ok_or_else(|| out_of("JOB_COMPLETION_INDEX", i, n))?;
            return Ok((s, ShardSource::Kubernetes));
        }
        Ok((Shard::WHOLE, ShardSource::Whole))
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn the_flag_then_slurm_then_kubernetes_then_the_whole_sweep() {
        let s = |i, n| Shard::new(i, n).unwrap();
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ];
        assert_eq!(
            Shard::resolve(Some(s(1, 4)), None, env(&slurm)).unwrap(),
            (s(1, 4), ShardSource::Flag)
        );
        assert_eq!(
            Shard::resolve(None, None, env(&slurm)).unwrap(),
            (s(2, 3), ShardSource::Slurm)
        );
        // `--array=1-3`: ids from 1.
        let from_one = [
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ];
        assert_eq!(
            Shard::resolve(None, None, env(&from_one)).unwrap().0,
            s(2, 3)
        );
        let k8s = [("JOB_COMPLETION_INDEX", "4"), ("TRACKSIM_SHARD_COUNT", "5")];
        assert_eq!(
            Shard::resolve(None, None, env(&k8s)).unwrap(),
            (s(4, 5), ShardSource::Kubernetes)
        );
        assert_eq!(Shard::resolve(None, Some(8), env(&k8s)).unwrap().0, s(4, 8));
        assert_eq!(
            Shard::resolve(None, None, env(&[])).unwrap(),
            (Shard::WHOLE, ShardSource::Whole)
        );
    }

    #[test]
    fn wrong_variables_and_shards_are_errors_naming_them() {
        let e = Shard::resolve(None, None, env(&[("JOB_COMPLETION_INDEX", "1")])).unwrap_err();
        assert!(e.to_string().contains("TRACKSIM_SHARD_COUNT"), "{e}");
        let e = Shard::resolve(
            None,
            None,
            env(&[
                ("SLURM_ARRAY_TASK_ID", "3"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ]),
        )
        .unwrap_err();
        assert!(e.to_string().contains("SLURM_ARRAY_TASK_ID"), "{e}");
        assert!(Shard::parse("3/3").is_err());
        assert!(Shard::parse("1-3").is_err());
        assert_eq!(Shard::parse("1/3").unwrap(), Shard::new(1, 3).unwrap());
    }
}
