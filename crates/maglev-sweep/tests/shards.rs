//! Shards: which cases each runs, what its report carries, and that the
//! shards merged are the whole sweep byte for byte (what lets a batch
//! scheduler run a sweep in pieces).

mod common;

use common::mode_result;
use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_model::units::Time;
use maglev_sweep::{
    cases, merge, owned_cases, CaseResult, MergeError, Shard, ShardRun, SweepReport, SweepSpec,
};

/// Every case is run by exactly one shard, each shard's cases keep the
/// sweep's order, and the whole sweep (`None`) runs them all.
#[test]
fn shards_split_the_cases_in_order() {
    let mut spec = SweepSpec::modes_of(0, FaultKind::SwitchOpen, Time::from_s(0.1));
    spec.monte_carlo = 2;
    let all = cases(&spec, 1, 4);
    assert_eq!(owned_cases(None, &all), all);
    let mut seen: Vec<usize> = Vec::new();
    for index in 0..5 {
        let mine = owned_cases(Some(Shard { index, count: 5 }), &all);
        assert!(mine.windows(2).all(|w| w[0].index < w[1].index));
        assert!(mine.iter().all(|c| c.index % 5 == index));
        seen.extend(mine.iter().map(|c| c.index));
    }
    seen.sort_unstable();
    assert_eq!(seen, (0..all.len()).collect::<Vec<_>>());
}

fn results(indices: impl Iterator<Item = usize>) -> Vec<CaseResult> {
    indices
        .map(|i| mode_result(i, FaultMode::HEALTHY, FaultKind::SwitchOpen, 330.0))
        .collect()
}

fn shard_report(index: usize, count: usize, total: usize) -> SweepReport {
    let run = ShardRun {
        host: format!("node{index}"),
        threads: 2,
        elapsed_s: 1.5,
    };
    SweepReport::new(
        "s.toml".into(),
        "f".into(),
        total,
        Some((Shard { index, count }, run)),
        results((index..total).step_by(count)),
    )
}

/// Only a shard's report says where and how long it ran; the merge drops
/// it, so the merged report serializes exactly as the whole sweep's.
#[test]
fn merged_shards_equal_the_whole_sweep_byte_for_byte() {
    let whole = SweepReport::new("s.toml".into(), "f".into(), 7, None, results(0..7));
    assert_eq!((whole.shard, &whole.run), (None, &None));
    let shards: Vec<(String, SweepReport)> = (0..3)
        .rev()
        .map(|k| (format!("shard{k}.json"), shard_report(k, 3, 7)))
        .collect();
    assert!(shards.iter().all(|(_, r)| r.run.is_some()));
    let merged = merge(shards).unwrap();
    assert_eq!(
        serde_json::to_string_pretty(&merged.report).unwrap(),
        serde_json::to_string_pretty(&whole).unwrap()
    );
}

/// A whole sweep is not a shard, and a shard given twice is refused by
/// name: both are a wrong glob on the scheduler's output directory.
#[test]
fn a_whole_sweep_or_a_repeated_shard_is_refused() {
    let whole = SweepReport::new("s.toml".into(), "f".into(), 7, None, results(0..7));
    assert_eq!(
        merge(vec![("whole.json".into(), whole)]).unwrap_err(),
        MergeError::NotAShard("whole.json".into())
    );
    let twice = merge(vec![
        ("a.json".into(), shard_report(0, 2, 7)),
        ("b.json".into(), shard_report(0, 2, 7)),
    ]);
    assert!(matches!(twice, Err(MergeError::Twice { .. })), "{twice:?}");
}
