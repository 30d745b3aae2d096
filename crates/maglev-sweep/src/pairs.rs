//! Double failures of a vehicle: where the two failed channels sit, what
//! the vehicle tolerates per place, and the verdict of every pair at a
//! glance.
//!
//! Redundancy lives in the vehicle: an end that a lone module cannot hold
//! might be held by its neighbours through the air springs and the car
//! body. [`summarize`] counts, per fault kind and [`PairPlace`], the pairs
//! the simulated vehicle keeps levitated and those a lone module in the
//! same mode would lose (its eigenvalue verdict) but the vehicle holds.

use crate::{CaseResult, Fault, SimOutcome};
use maglev_control::chopper::FaultKind;
use maglev_sim::Setup;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Where the two failed channels of a pair sit, nearest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PairPlace {
    /// Both magnets of one module end (1 and 2, or 3 and 4): that end has
    /// no lift of its own left.
    SameEnd,
    /// One magnet at each end of one module.
    SameModule,
    /// The two modules (left and right) of one bogie.
    SameBogie,
    /// Modules of adjacent bogies.
    NeighbouringBogies,
    /// Bogies two or more apart.
    FarApart,
}

impl PairPlace {
    pub const ALL: [PairPlace; 5] = [
        PairPlace::SameEnd,
        PairPlace::SameModule,
        PairPlace::SameBogie,
        PairPlace::NeighbouringBogies,
        PairPlace::FarApart,
    ];

    pub fn name(self) -> &'static str {
        match self {
            PairPlace::SameEnd => "same module end",
            PairPlace::SameModule => "same module, both ends",
            PairPlace::SameBogie => "same bogie, both modules",
            PairPlace::NeighbouringBogies => "neighbouring bogies",
            PairPlace::FarApart => "bogies far apart",
        }
    }

    /// The place of a [`Fault::Pair`] on the vehicle of `base`; `None` for
    /// other faults.
    pub fn of(base: &Setup, fault: &Fault) -> Option<Self> {
        let [(module, magnet), (other_module, other_magnet)] = fault.pair_channels()?;
        let carriers = &base.vehicle.carriers;
        let magnets = carriers[module].magnet_x.len();
        let (bogie, other_bogie) = (
            carriers[module].info.bogie,
            carriers[other_module].info.bogie,
        );
        Some(if module == other_module {
            if end_of(magnet, magnets) == end_of(other_magnet, magnets) {
                PairPlace::SameEnd
            } else {
                PairPlace::SameModule
            }
        } else if bogie == other_bogie {
            PairPlace::SameBogie
        } else if bogie.abs_diff(other_bogie) == 1 {
            PairPlace::NeighbouringBogies
        } else {
            PairPlace::FarApart
        })
    }
}

/// The end (0 or 1) of 1-based magnet `k` of `n` along the module: the
/// first half of the magnets is one end, as in
/// [`maglev_control::FaultMode::loses_an_end`].
fn end_of(k: usize, n: usize) -> usize {
    usize::from(2 * (k - 1) >= n)
}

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
            disagree: 0,
        });
        let levitated = r.outcome == SimOutcome::Levitated;
        let loses = r.linear_stable == Some(false);
        row.cases += 1;
        row.levitated += usize::from(levitated);
        row.module_loses += usize::from(loses);
        row.vehicle_holds += usize::from(loses && levitated);
        row.vehicle_unstable += usize::from(r.vehicle.is_some_and(|v| !v.stable));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{cases, SweepSpec};
    use maglev_model::ModuleParams;

    fn vehicle() -> Setup {
        Setup::train(&ModuleParams::cms3())
    }

    /// 40 channels give 780 pairs: 20 share an end, 40 a module, 80 a
    /// bogie, 256 neighbouring bogies (4 bogie pairs × 8 × 8), 384 far
    /// apart (6 bogie pairs × 64).
    #[test]
    fn every_pair_once_in_its_place() {
        let base = vehicle();
        let mut spec = SweepSpec::modes_of(0, FaultKind::MagnetOpen, 0.1);
        spec.modes_of = None;
        spec.pair_kinds = vec![FaultKind::MagnetOpen];
        let all = cases(&spec, base.vehicle.carriers.len(), 4);
        assert_eq!(all.len(), 780);
        let count = |p| {
            all.iter()
                .filter(|c| PairPlace::of(&base, &c.fault) == Some(p))
                .count()
        };
        let counts: Vec<usize> = PairPlace::ALL.iter().map(|&p| count(p)).collect();
        assert_eq!(counts, vec![20, 40, 80, 256, 384]);
    }

    #[test]
    fn ends_split_the_magnets_in_halves() {
        assert_eq!(
            (1..=4).map(|k| end_of(k, 4)).collect::<Vec<_>>(),
            [0, 0, 1, 1]
        );
    }
}
