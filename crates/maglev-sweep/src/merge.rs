//! Joining the shard reports of one sweep into the unsharded report.
//!
//! Shards run on a batch scheduler, one array task each; some may fail or
//! never run. [`merge`] refuses anything but one complete set of one sweep
//! (same fingerprint, same shard count, every shard once) and names what is
//! missing by shard, so the user resubmits exactly those tasks.

use crate::agreement::SimOutcome;
use crate::report::{CaseResult, SweepReport};
use crate::shard::Shard;

// A shard report's own record, re-exported where it was first defined.
pub use crate::report::{host_name, ShardRun};

/// What one shard brought to a merge.
#[derive(Debug, Clone, PartialEq)]
pub struct Contribution {
    /// The shard's file, as given.
    pub name: String,
    pub shard: Shard,
    pub cases: usize,
    pub levitated: usize,
    pub disagree: usize,
    pub run: Option<ShardRun>,
}

impl Contribution {
    fn of(name: String, shard: Shard, report: &SweepReport) -> Self {
        let count = |f: &dyn Fn(&CaseResult) -> bool| report.cases.iter().filter(|c| f(c)).count();
        Self {
            name,
            shard,
            cases: report.cases.len(),
            levitated: count(&|c| c.outcome == SimOutcome::Levitated),
            disagree: count(&|c| !c.agree),
            run: report.run.clone(),
        }
    }

    /// Cases per second of one thread, when the shard says how long it ran.
    pub fn cases_per_core_second(&self) -> Option<f64> {
        let run = self.run.as_ref()?;
        let core_s = run.elapsed_s * run.threads.max(1) as f64;
        (core_s > 0.0).then(|| self.cases as f64 / core_s)
    }
}

/// A merged report and what each shard contributed, in shard order.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    pub report: SweepReport,
    pub contributions: Vec<Contribution>,
}

/// Why shards cannot be merged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("no shard files given")]
    Empty,
    #[error("{0} is a whole sweep, not a shard")]
    NotAShard(String),
    #[error("{a} and {b} are shards of different sweeps (fingerprints {fa} and {fb})")]
    Mismatch {
        a: String,
        b: String,
        fa: String,
        fb: String,
    },
    #[error("{a} is a shard of {na} but {b} of {nb}: one sweep is split one way")]
    Counts {
        a: String,
        b: String,
        na: usize,
        nb: usize,
    },
    #[error("shard {shard} is given twice ({a} and {b})")]
    Twice { shard: Shard, a: String, b: String },
    #[error("case {0} appears in more than one shard")]
    Duplicate(usize),
    #[error("{}", missing_message(.shards, *.count, *.cases))]
    Missing {
        /// Shard indices with no report.
        shards: Vec<usize>,
        count: usize,
        /// Cases without a result.
        cases: usize,
    },
    #[error("{name}: case {case} is not one of its shard's ({shard}) cases")]
    Stray {
        name: String,
        shard: Shard,
        case: usize,
    },
}

fn missing_message(shards: &[usize], count: usize, cases: usize) -> String {
    let list: Vec<String> = shards.iter().map(usize::to_string).collect();
    let flags: Vec<String> = shards
        .iter()
        .map(|k| format!("--shard {k}/{count}"))
        .collect();
    format!(
        "incomplete: shard(s) {} of {count} missing ({cases} cases); rerun them ({})",
        list.join(","),
        flags.join(", ")
    )
}

/// Joins the shards of one sweep into the report the unsharded sweep gives.
///
/// ```
/// use maglev_sweep::{merge::{merge, MergeError}, Shard, SweepReport};
/// let shard = |index| SweepReport {
///     scenario: "s.toml".into(),
///     fingerprint: "f".into(),
///     total_cases: 0,
///     shard: Some(Shard { index, count: 3 }),
///     run: None,
///     cases: vec![],
/// };
/// let err = merge(vec![("a.json".into(), shard(0)), ("c.json".into(), shard(2))]).unwrap_err();
/// assert_eq!(err, MergeError::Missing { shards: vec![1], count: 3, cases: 0 });
/// assert!(err.to_string().contains("--shard 1/3"));
/// ```
pub fn merge(shards: Vec<(String, SweepReport)>) -> Result<Merged, MergeError> {
    let (first_name, first) = shards.first().ok_or(MergeError::Empty)?.clone();
    let Some(first_shard) = first.shard else {
        return Err(MergeError::NotAShard(first_name));
    };
    let count = first_shard.count;
    let mut given: Vec<Option<String>> = vec![None; count];
    let mut cases: Vec<Option<CaseResult>> = vec![None; first.total_cases];
    let mut contributions = Vec::new();
    for (name, report) in shards {
        let shard = check_shard(&first_name, &first, count, &name, &report)?;
        if let Some(a) = given[shard.index].replace(name.clone()) {
            return Err(MergeError::Twice { shard, a, b: name });
        }
        contributions.push(Contribution::of(name.clone(), shard, &report));
        for c in report.cases {
            let i = c.case.index;
            if i >= cases.len() || !shard.owns(i) {
                return Err(MergeError::Stray {
                    name,
                    shard,
                    case: i,
                });
            }
            if cases[i].is_some() {
                return Err(MergeError::Duplicate(i));
            }
            cases[i] = Some(c);
        }
    }
    // Every shard must be given, even one that owns no case (more shards
    // than cases): a missing file is a failed task or a wrong glob.
    let absent = cases.iter().filter(|c| c.is_none()).count();
    let shards: Vec<usize> = (0..count).filter(|&k| given[k].is_none()).collect();
    if absent > 0 || !shards.is_empty() {
        return Err(MergeError::Missing {
            shards,
            count,
            cases: absent,
        });
    }
    contributions.sort_by_key(|c| c.shard.index);
    Ok(Merged {
        report: SweepReport {
            scenario: first.scenario,
            fingerprint: first.fingerprint,
            total_cases: first.total_cases,
            shard: None,
            run: None,
            cases: cases.into_iter().flatten().collect(),
        },
        contributions,
    })
}

/// The shard of `report`, if it belongs to the same sweep as `first` and
/// is split in `count` as it is.
fn check_shard(
    first_name: &str,
    first: &SweepReport,
    count: usize,
    name: &str,
    report: &SweepReport,
) -> Result<Shard, MergeError> {
    let shard = report
        .shard
        .ok_or_else(|| MergeError::NotAShard(name.to_owned()))?;
    if report.fingerprint != first.fingerprint || report.total_cases != first.total_cases {
        return Err(MergeError::Mismatch {
            a: first_name.to_owned(),
            b: name.to_owned(),
            fa: first.fingerprint.clone(),
            fb: report.fingerprint.clone(),
        });
    }
    if shard.count != count {
        return Err(MergeError::Counts {
            a: first_name.to_owned(),
            b: name.to_owned(),
            na: count,
            nb: shard.count,
        });
    }
    Ok(shard)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Case, Fault};
    use maglev_control::chopper::FaultKind;
    use maglev_control::FaultMode;

    fn case(index: usize) -> CaseResult {
        CaseResult {
            case: Case {
                index,
                fault: Fault::Mode {
                    module: 0,
                    mode: FaultMode::HEALTHY,
                    kind: FaultKind::SwitchOpen,
                },
                dc_voltage: None,
                sample: 0,
            },
            label: String::new(),
            place: None,
            dc_voltage: maglev_model::units::Voltage::from_v(330.0),
            linear_stable: None,
            vehicle: None,
            max_re: None,
            certified: None,
            certificate_margin: None,
            decay_rate: None,
            proof: None,
            proof_reason: None,
            outcome: SimOutcome::Levitated,
            max_gap_deviation_mm: 0.0,
            max_current: maglev_model::units::Current::ZERO,
            max_voltage: maglev_model::units::Voltage::ZERO,
            settle_time: None,
            contact_time: None,
            agree: true,
            disagreement: None,
        }
    }

    /// Shard `index` of `count` of a 5-case sweep, with `cases`.
    fn shard(index: usize, count: usize, cases: &[usize]) -> SweepReport {
        SweepReport {
            scenario: "s".into(),
            fingerprint: "f".into(),
            total_cases: 5,
            shard: Some(Shard { index, count }),
            run: Some(ShardRun {
                host: "node1".into(),
                threads: 2,
                elapsed_s: 0.5,
            }),
            cases: cases.iter().map(|&i| case(i)).collect(),
        }
    }

    #[test]
    fn a_complete_set_merges_in_case_order_with_each_shard_counted() {
        let merged = merge(vec![
            ("b".into(), shard(1, 2, &[1, 3])),
            ("a".into(), shard(0, 2, &[0, 2, 4])),
        ])
        .unwrap();
        let order: Vec<usize> = merged.report.cases.iter().map(|c| c.case.index).collect();
        assert_eq!(order, vec![0, 1, 2, 3, 4]);
        assert_eq!((merged.report.shard, &merged.report.run), (None, &None));
        let counts: Vec<(&str, usize)> = merged
            .contributions
            .iter()
            .map(|c| (c.name.as_str(), c.cases))
            .collect();
        assert_eq!(counts, vec![("a", 3), ("b", 2)]);
        // 3 cases in 0.5 s on 2 threads.
        assert_eq!(merged.contributions[0].cases_per_core_second(), Some(3.0));
    }

    #[test]
    fn missing_shards_are_named_for_resubmission() {
        let err = merge(vec![("a".into(), shard(0, 3, &[0, 3]))]).unwrap_err();
        assert_eq!(
            err,
            MergeError::Missing {
                shards: vec![1, 2],
                count: 3,
                cases: 3
            }
        );
        assert_eq!(
            err.to_string(),
            "incomplete: shard(s) 1,2 of 3 missing (3 cases); rerun them (--shard 1/3, --shard 2/3)"
        );
    }

    #[test]
    fn overlaps_and_mixed_splits_are_refused() {
        let twice = merge(vec![
            ("a".into(), shard(0, 2, &[0, 2, 4])),
            ("a2".into(), shard(0, 2, &[0, 2, 4])),
        ]);
        assert!(matches!(twice, Err(MergeError::Twice { .. })));
        let split = merge(vec![
            ("a".into(), shard(0, 2, &[0, 2, 4])),
            ("b".into(), shard(1, 3, &[1, 4])),
        ]);
        assert!(matches!(
            split,
            Err(MergeError::Counts { na: 2, nb: 3, .. })
        ));
        let stray = merge(vec![("a".into(), shard(0, 2, &[0, 1]))]);
        assert!(matches!(stray, Err(MergeError::Stray { case: 1, .. })));
        let mut other = shard(1, 2, &[1, 3]);
        other.fingerprint = "g".into();
        let mixed = merge(vec![
            ("a".into(), shard(0, 2, &[0, 2, 4])),
            ("b".into(), other),
        ]);
        assert!(matches!(mixed, Err(MergeError::Mismatch { .. })));
    }
}
