//! Double failures of a vehicle: what the vehicle tolerates per place (where
//! the two failed channels sit, [`PairPlace`]), and the verdict of every
//! pair at a glance.
//!
//! Redundancy lives in the vehicle: an end that a lone module cannot hold
//! might be held by its neighbours through the air springs and the car
//! body. [`summarize`] counts, per fault kind and [`PairPlace`], the pairs
//! the simulated vehicle keeps levitated and those a lone module in the
//! same mode would lose (its eigenvalue verdict) but the vehicle holds.

use crate::agreement::SimOutcome;
use crate::report::CaseResult;
use maglev_control::chopper::FaultKind;
use serde::Serialize;
use std::collections::BTreeMap;

pub use crate::place::PairPlace;

/// One row of the double-failure summary: the pairs of one place under
/// one fault kind (every Monte Carlo sample counts as a case).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairRow {
    pub kind: FaultKind,
    pub place: PairPlace,
    pub cases: usize,
    pub levitated: usize,
    /// Cases whose module(s) alone, in the mode(s) the pair leaves them,
    /// are unstable by their eigenvalues (only kinds that disable the
    /// actuator have that analysis).
    pub module_loses: usize,
    /// Of those, the cases the vehicle keeps levitated.
    pub vehicle_holds: usize,
    /// Cases whose coupled vehicle, linearised at its own post-fault
    /// equilibrium, is unstable or has no levitated equilibrium.
    pub vehicle_unstable: usize,
    /// Cases the coupled vehicle's proof ([`crate::vehicle::prove`]) finds
    /// levitated, and lost, when the sweep proves.
    pub proven_levitated: usize,
    pub proven_lost: usize,
    /// Cases where the analyses and the simulation disagree.
    pub disagree: usize,
}

/// Per fault kind and place, how the pairs of `results` ended. A lone
/// module loses a pair when the eigenvalues of the mode(s) it leaves are
/// unstable (the case's `linear_stable`).
pub fn summarize(results: &[CaseResult]) -> Vec<PairRow> {
    let mut rows: BTreeMap<(&'static str, PairPlace), PairRow> = BTreeMap::new();
    for r in results {
        let Some(place) = r.place else {
            continue;
        };
        let kind = r.case.fault.kind();
        let row = rows.entry((kind.name(), place)).or_insert(PairRow {
            kind,
            place,
            cases: 0,
            levitated: 0,
            module_loses: 0,
            vehicle_holds: 0,
            vehicle_unstable: 0,
            proven_levitated: 0,
            proven_lost: 0,
            disagree: 0,
        });
        let levitated = r.outcome == SimOutcome::Levitated;
        let loses = r.linear_stable == Some(false);
        row.cases += 1;
        row.levitated += usize::from(levitated);
        row.module_loses += usize::from(loses);
        row.vehicle_holds += usize::from(loses && levitated);
        row.vehicle_unstable += usize::from(r.vehicle.is_some_and(|v| !v.stable));
        row.proven_levitated += usize::from(r.proof.as_deref() == Some("levitated"));
        row.proven_lost += usize::from(r.proof.as_deref() == Some("lost"));
        row.disagree += usize::from(!r.agree);
    }
    rows.into_values().collect()
}

/// The pairs of `results` on a symmetric `channels × channels` grid in
/// channel order (module-major, magnet-minor), row-major, for an overview
/// image: each cell the index in `results` of its pair; `None` on the
/// diagonal and for pairs not swept. One fault kind, voltage and sample:
/// those of the first pair in `results` (the nominal plant).
pub fn grid(magnets: usize, modules: usize, results: &[CaseResult]) -> Vec<Option<usize>> {
    let n = magnets * modules;
    let mut grid = vec![None; n * n];
    let Some(first) = results
        .iter()
        .find(|r| r.case.fault.pair_channels().is_some() && r.case.sample == 0)
    else {
        return grid;
    };
    let (kind, voltage) = (first.case.fault.kind(), first.case.dc_voltage);
    for (at, r) in results.iter().enumerate() {
        let Some([(module, magnet), (other_module, other_magnet)]) = r.case.fault.pair_channels()
        else {
            continue;
        };
        if r.case.sample != 0 || r.case.fault.kind() != kind || r.case.dc_voltage != voltage {
            continue;
        }
        let i = module * magnets + magnet - 1;
        let j = other_module * magnets + other_magnet - 1;
        grid[i * n + j] = Some(at);
        grid[j * n + i] = Some(at);
    }
    grid
}
