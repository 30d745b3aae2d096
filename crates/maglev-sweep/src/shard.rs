//! Shards: a sweep split over batch tasks, each running the cases whose
//! index `% count == index`.

use crate::cases::Case;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// One shard of a sweep: cases whose index `% count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 0-based, as Slurm's `SLURM_ARRAY_TASK_ID` (with `--array=0-N`) and
    /// Kubernetes' `JOB_COMPLETION_INDEX` give it.
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub fn owns(&self, case: usize) -> bool {
        case % self.count == self.index
    }
}

/// The cases of `all` that `shard` runs, in order; all of them for the
/// whole sweep (`None`).
pub fn owned_cases(shard: Option<Shard>, all: &[Case]) -> Vec<Case> {
    all.iter()
        .filter(|c| shard.is_none_or(|s| s.owns(c.index)))
        .copied()
        .collect()
}

impl FromStr for Shard {
    type Err = String;
    /// `K/N` with `0 ≤ K < N`.
    fn from_str(s: &str) -> Result<Self, String> {
        let err = || format!("--shard: `{s}` is not K/N with 0 <= K < N (e.g. 0/4)");
        let (k, n) = s.split_once('/').ok_or_else(err)?;
        let (index, count): (usize, usize) = (
            k.trim().parse().map_err(|_| err())?,
            n.trim().parse().map_err(|_| err())?,
        );
        if count == 0 || index >= count {
            return Err(err());
        }
        Ok(Self { index, count })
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
    use crate::cases::cases;
    use crate::spec::SweepSpec;
    use maglev_control::chopper::FaultKind;

    #[test]
    fn shards_partition_the_cases() {
        let all = cases(
            &SweepSpec::modes_of(
                0,
                FaultKind::SwitchOpen,
                maglev_model::units::Time::from_s(0.1),
            ),
            1,
            4,
        );
        assert_eq!(all.len(), 16);
        let shards: Vec<Shard> = (0..3).map(|k| Shard { index: k, count: 3 }).collect();
        for c in &all {
            assert_eq!(shards.iter().filter(|s| s.owns(c.index)).count(), 1);
        }
        assert!("3/3".parse::<Shard>().is_err());
        assert!("1/0".parse::<Shard>().is_err());
        assert_eq!(
            "2/5".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 5 }
        );
    }
}
