//! Batches of proofs: every (mode, kind, U_dc) of a study proven in
//! parallel (`maglev certify --prove`), and seed 001's weighted gain
//! searched for the most proofs over such a set at one voltage (`maglev
//! synthesize --prove`).

use crate::certify::Loop;
use crate::proof::reach::ReachOptions;
use crate::proof::synthesis::{relax, search, Relaxation, Search};
use crate::proof::{self, ProofCase, ProofError, ProofOptions, ProofReport};
use maglev_control::chopper::FaultKind;
use maglev_control::{seed001, FaultMode, ModuleGain};
use maglev_model::module::ModuleModel;
use maglev_model::params::Protection;
use maglev_model::units::Voltage;
use rayon::prelude::*;
use serde::Serialize;

/// Every (mode, kind, U_dc) of `modes` × `kinds` × `voltages`: by voltage,
/// then kind, then mode.
pub fn cases(modes: &[FaultMode], kinds: &[FaultKind], voltages: &[f64]) -> Vec<ProofCase> {
    voltages
        .iter()
        .flat_map(|&dc_voltage| {
            kinds.iter().flat_map(move |&kind| {
                modes.iter().map(move |&mode| ProofCase {
                    mode,
                    kind,
                    dc_voltage: Voltage::from_v(dc_voltage),
                })
            })
        })
        .collect()
}

/// Proves every case of `cases` for `lp`, in parallel on the current rayon
/// pool. With `transient`, the fault transient is enclosed (for a chopper
/// of that protection) where no certificate holds the state at the fault.
pub fn prove_all(
    lp: &Loop,
    cases: &[ProofCase],
    transient: Option<&Protection>,
) -> Result<Vec<ProofReport>, ProofError> {
    let opts = options(transient);
    cases
        .par_iter()
        .map(|c| proof::prove(lp.model, lp.gain, lp.alpha, c, &opts))
        .collect()
}

/// The factor each gain scale first moves by in the search for the proof.
pub const SEARCH_FACTOR: f64 = 2.0;

/// The synthesis for the proof at one voltage.
#[derive(Debug, Serialize)]
pub struct AtVoltage {
    /// The DC link the synthesis proves at.
    pub dc_voltage: Voltage,
    /// What any gain can prove of each case (the free-gain relaxation).
    pub relaxations: Vec<Relaxation>,
    /// Starts from K' (`search.start`).
    pub search: Search,
}

impl AtVoltage {
    /// The best gain found and its α: K' scaled by the search's best scales.
    pub fn best_gain(&self) -> (ModuleGain, f64) {
        (
            self.search.best.scales.apply(&seed001::k_prime()),
            seed001::ALPHA,
        )
    }
}

/// The options of a proof; with `transient`, the fault transient is
/// enclosed (for a chopper of that protection) where no certificate holds
/// the state at the fault.
fn options(transient: Option<&Protection>) -> ProofOptions {
    let mut opts = ProofOptions::default();
    if let Some(protection) = transient {
        opts.reach = Some(ReachOptions::default().protected_by(protection));
    }
    opts
}

/// The free-gain relaxation of every case of `modes` × `kinds` at
/// `dc_voltage` (in parallel), and the search of seed 001's weighted gain
/// structure, from K' at seed 001's α, for the gain proven levitated in
/// the most of them, judging at most `evaluations` gains; with
/// `transient`, each gain is judged with the validated transient too.
pub fn design_at(
    model: &ModuleModel,
    modes: &[FaultMode],
    kinds: &[FaultKind],
    dc_voltage: f64,
    evaluations: usize,
    transient: Option<&Protection>,
) -> Result<AtVoltage, ProofError> {
    let base = seed001::k_prime();
    let alpha = seed001::ALPHA;
    let opts = options(transient);
    let cases = cases(modes, kinds, &[dc_voltage]);
    let relaxations: Vec<Relaxation> = cases
        .par_iter()
        .map(|c| relax(model, &base, alpha, c, &opts))
        .collect::<Result<_, _>>()?;
    let search = search(
        model,
        &base,
        alpha,
        &cases,
        &opts,
        SEARCH_FACTOR,
        evaluations,
    )?;
    Ok(AtVoltage {
        dc_voltage: Voltage::from_v(dc_voltage),
        relaxations,
        search,
    })
}
