//! How a sweep's proofs are configured from what is asked (`--prove`,
//! `--robust`, `--prove-transient`): in the library, so that the options a
//! sweep proves with are the ones its fingerprint names.

use maglev_control::chopper::FaultKind;
use maglev_model::units::Time;
use maglev_robust::proof::ProofOptions;
use maglev_sweep::{realized_spread, Proving, Spread, SweepSpec};

fn spec() -> SweepSpec {
    let mut spec = SweepSpec::modes_of(0, FaultKind::MagnetOpen, Time::from_s(0.1));
    spec.monte_carlo = 4;
    spec.seed = 7;
    spec.spread = Spread {
        magnet: 0.02,
        beam_mass: 0.05,
        car_mass: 0.1,
    };
    spec
}

/// Plain proofs are the default options: the nominal plant, no transient.
#[test]
fn plain_proofs_take_the_default_options() {
    assert_eq!(Proving::default().options(&spec()), ProofOptions::default());
}

/// A robust proof covers the spread that encloses every sample the sweep
/// draws (so it stands for each of them); a transient one encloses the
/// fault transient.
#[test]
fn robust_proofs_cover_the_samples_drawn_and_transient_ones_reach() {
    let s = spec();
    let robust = Proving {
        robust: true,
        transient: false,
    }
    .options(&s);
    assert_eq!(
        robust.spread,
        realized_spread(&s.spread, s.seed, s.monte_carlo)
    );
    assert!(!robust.spread.is_zero() && robust.reach.is_none());
    let transient = Proving {
        robust: false,
        transient: true,
    }
    .options(&s);
    assert!(transient.spread.is_zero() && transient.reach.is_some());
}
