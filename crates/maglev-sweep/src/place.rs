//! Where the two failed channels of a double failure sit on the vehicle,
//! nearest first: the places the double-failure summary (`pairs`) sums
//! the pairs up by.

use crate::fault::Fault;
use maglev_sim::Setup;
use serde::{Deserialize, Serialize};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cases::cases;
    use crate::spec::SweepSpec;
    use maglev_control::chopper::FaultKind;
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
        let mut spec = SweepSpec::modes_of(
            0,
            FaultKind::MagnetOpen,
            maglev_model::units::Time::from_s(0.1),
        );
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
