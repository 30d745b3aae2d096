//! What a sweep's results sum up to for a reader: the simulated outcome of
//! every mode per fault kind and voltage, and the proof coverage per fault
//! kind (the double failures' summary is [`crate::pairs::summarize`]).

use crate::fault::Fault;
use crate::report::CaseResult;
use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_model::units::Voltage;

/// The nominal mode cases of a sweep on a grid: one row per mode, one
/// column per fault kind and DC-link voltage, each in the order the cases
/// first have them.
#[derive(Debug, Clone, PartialEq)]
pub struct OutcomeMatrix {
    /// (kind, U_dc in V) of each column.
    pub columns: Vec<(FaultKind, Voltage)>,
    pub modes: Vec<FaultMode>,
    /// `cells[row][column]`: the index of the case among the results, if
    /// the sweep ran it.
    pub cells: Vec<Vec<Option<usize>>>,
}

/// The [`OutcomeMatrix`] of the nominal mode cases of `results` (Monte
/// Carlo samples left out); `None` when they have a single kind and
/// voltage (the case table says it all).
pub fn outcome_matrix(results: &[CaseResult]) -> Option<OutcomeMatrix> {
    let nominal = || {
        results
            .iter()
            .enumerate()
            .filter(|(_, c)| c.case.sample == 0)
    };
    let mut columns: Vec<(FaultKind, Voltage)> = Vec::new();
    let mut modes: Vec<FaultMode> = Vec::new();
    for (_, c) in nominal() {
        if let Fault::Mode { mode, kind, .. } = c.case.fault {
            if !columns.contains(&(kind, c.dc_voltage)) {
                columns.push((kind, c.dc_voltage));
            }
            if !modes.contains(&mode) {
                modes.push(mode);
            }
        }
    }
    if columns.len() < 2 {
        return None;
    }
    let cells = modes
        .iter()
        .map(|&mode| {
            columns
                .iter()
                .map(|&(kind, u)| {
                    nominal()
                        .find(|(_, c)| {
                            c.dc_voltage == u
                                && matches!(c.case.fault, Fault::Mode { mode: m, kind: k, .. } if m == mode && k == kind)
                        })
                        .map(|(i, _)| i)
                })
                .collect()
        })
        .collect();
    Some(OutcomeMatrix {
        columns,
        modes,
        cells,
    })
}

/// The proofs of one fault kind in a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KindCoverage {
    pub kind: FaultKind,
    /// Cases of the kind with a proof.
    pub proved: usize,
    /// Of those, proven levitated and proven lost (the rest not proven).
    pub levitated: usize,
    pub lost: usize,
}

/// Per fault kind, in the order the results first have them, how many of
/// the proved cases are proven either way; empty when nothing was proved.
pub fn proof_coverage(results: &[CaseResult]) -> Vec<KindCoverage> {
    let proved: Vec<&CaseResult> = results.iter().filter(|c| c.proof.is_some()).collect();
    let mut kinds: Vec<FaultKind> = Vec::new();
    for c in &proved {
        let k = c.case.fault.kind();
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    kinds
        .iter()
        .map(|&kind| {
            let of = |tag: &str| {
                proved
                    .iter()
                    .filter(|c| c.case.fault.kind() == kind && c.proof.as_deref() == Some(tag))
                    .count()
            };
            KindCoverage {
                kind,
                proved: proved
                    .iter()
                    .filter(|c| c.case.fault.kind() == kind)
                    .count(),
                levitated: of("levitated"),
                lost: of("lost"),
            }
        })
        .collect()
}
