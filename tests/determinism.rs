//! Determinism: the same input gives bit-identical outputs, run after run
//! and whatever the thread count. Every sweep case is simulated on its own
//! (no shared mutable state between cases, no time-seeded randomness: the
//! Monte Carlo draws come from the scenario's seed and the case index), and
//! the report is assembled in case order, so `-j 1` and `-j 2` must agree
//! to the bit. Shard splits are covered in `tests/sweep_cli.rs` (three
//! shards merged give the unsharded report byte for byte).
//!
//! Recordings are compared by their decoded data, not their bytes: an
//! `.rrd` also holds a random recording id and the SDK's own wall-clock
//! metadata, which differ by design.

mod common;

use common::*;
use maglev_rerun::readback::{read_rrd, Readback};
use maglev_rerun::rerun::{Scalars, TextLog};
use std::path::Path;

/// An entity path, its scalar rows (f64 bits) and its text rows.
type Traces = (
    String,
    Vec<(i64, Vec<u64>)>,
    Vec<(Option<i64>, Vec<String>)>,
);

/// Every scalar series and every text log of a recording, by entity path,
/// with their sim_time stamps, bit for bit (f64 compared by their bits, so
/// that a NaN equals itself and -0 differs from +0).
fn traces(back: &Readback) -> Vec<Traces> {
    back.recording
        .keys()
        .map(|path| {
            let scalars = back
                .f64_rows(path, Scalars::descriptor_scalars().component)
                .into_iter()
                .map(|(t, v)| (t, v.iter().map(|x| x.to_bits()).collect()))
                .collect();
            let texts = back.string_rows(path, TextLog::descriptor_text().component);
            (path.clone(), scalars, texts)
        })
        .collect()
}

fn assert_same_traces(a: &Path, b: &Path) {
    let (ta, tb) = (traces(&read_rrd(a).unwrap()), traces(&read_rrd(b).unwrap()));
    assert!(
        ta.iter().any(|(_, s, _)| !s.is_empty()),
        "{}: the recording has scalar traces to compare",
        a.display()
    );
    assert_eq!(ta.len(), tb.len(), "the same entity paths");
    for (x, y) in ta.iter().zip(&tb) {
        assert_eq!(x, y, "{}: the same rows", x.0);
    }
}

/// A run with a fault (the vehicle's, rapier's solver included) twice: the
/// same CSV, the same JSON report and the same traces.
#[test]
fn a_run_repeats_bit_for_bit() {
    let dir = Scratch::new("determinism-run");
    let mut outputs = Vec::new();
    for k in 0..2 {
        let (csv, rrd) = (dir.path(&format!("{k}.csv")), dir.path(&format!("{k}.rrd")));
        let json = maglev_ok(&[
            "run",
            "scenarios/module-magnet1-failure.toml",
            "--duration",
            "0.3",
            "--format",
            "json",
            "--csv",
            arg(&csv),
            "--rrd",
            arg(&rrd),
        ])
        .stdout;
        outputs.push((json, std::fs::read(&csv).unwrap(), rrd));
    }
    let ((j0, c0, r0), (j1, c1, r1)) = (&outputs[0], &outputs[1]);
    assert!(!c0.is_empty() && !j0.is_empty());
    assert_eq!(j0, j1, "the JSON report");
    assert_eq!(c0, c1, "the CSV trace");
    assert_same_traces(r0, r1);
}

/// A Monte Carlo sweep on one thread and on two: the same report, byte for
/// byte, and the same traces.
#[test]
fn a_sweep_does_not_depend_on_the_thread_count() {
    let dir = Scratch::new("determinism-sweep");
    let run = |jobs: &str| {
        let rrd = dir.path(&format!("j{jobs}.rrd"));
        let json = maglev_ok(&[
            "sweep",
            "scenarios/module-fault-sweep.toml",
            "--modes",
            "0,5,9",
            "--monte-carlo",
            "2",
            "--duration",
            "0.2",
            "--format",
            "json",
            "-j",
            jobs,
            "--rrd",
            arg(&rrd),
        ])
        .stdout;
        (json, rrd)
    };
    let (j1, r1) = run("1");
    let (j2, r2) = run("2");
    assert_eq!(
        String::from_utf8(j1).unwrap(),
        String::from_utf8(j2).unwrap(),
        "the JSON report"
    );
    assert_same_traces(&r1, &r2);
}
