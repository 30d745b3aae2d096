//! What a report sums up for a reader (the CLI prints these tables): the
//! outcome per mode, kind and voltage, and the proof coverage per kind.

mod common;

use common::mode_result;
use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_sweep::summary::{outcome_matrix, proof_coverage, KindCoverage};
use maglev_sweep::SimOutcome;

fn mode(i: u8) -> FaultMode {
    FaultMode::all().nth(usize::from(i)).unwrap()
}

/// Columns are the (kind, voltage) pairs in the order the cases first have
/// them, rows the modes; each cell is the nominal case there, Monte Carlo
/// samples left out. One kind at one voltage gives no matrix (the case
/// table already says it all).
#[test]
fn the_outcome_matrix_puts_each_nominal_case_in_its_cell() {
    let (open, coil) = (FaultKind::SwitchOpen, FaultKind::MagnetOpen);
    let mut results = vec![
        mode_result(0, mode(0), open, 280.0),
        mode_result(1, mode(9), open, 280.0),
        mode_result(2, mode(0), coil, 280.0),
        mode_result(3, mode(9), coil, 280.0),
    ];
    let mut sample = mode_result(4, mode(9), coil, 280.0);
    sample.case.sample = 1;
    results.push(sample);
    assert!(outcome_matrix(&results[..2]).is_none());
    let m = outcome_matrix(&results).unwrap();
    let u = maglev_model::units::Voltage::from_v(280.0);
    assert_eq!(m.columns, vec![(open, u), (coil, u)]);
    assert_eq!(m.modes, vec![mode(0), mode(9)]);
    assert_eq!(
        m.cells,
        vec![vec![Some(0), Some(2)], vec![Some(1), Some(3)]]
    );
    // A mode not run under a kind leaves its cell empty.
    let m = outcome_matrix(&results[..3]).unwrap();
    assert_eq!(m.cells[1], vec![Some(1), None]);
    assert_eq!(SimOutcome::LandedOnSkids.short_str(), "landed");
}

/// Per kind: how many cases were proved, and of those how many proven
/// either way (the rest not proven); cases without a proof do not count.
#[test]
fn proof_coverage_counts_each_verdict_per_kind() {
    let (open, coil) = (FaultKind::SwitchOpen, FaultKind::MagnetOpen);
    let proved = |i, kind, tag: &str| {
        let mut r = mode_result(i, mode(1), kind, 330.0);
        r.proof = Some(tag.to_owned());
        r
    };
    let results = vec![
        proved(0, coil, "levitated"),
        proved(1, coil, "lost"),
        proved(2, coil, "not proven"),
        proved(3, open, "lost"),
        mode_result(4, mode(2), open, 330.0),
    ];
    assert_eq!(
        proof_coverage(&results),
        vec![
            KindCoverage {
                kind: coil,
                proved: 3,
                levitated: 1,
                lost: 1
            },
            KindCoverage {
                kind: open,
                proved: 1,
                levitated: 0,
                lost: 1
            },
        ]
    );
    assert!(proof_coverage(&results[4..]).is_empty());
}
