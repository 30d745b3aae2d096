//! Gains for the proof: the free-gain relaxation bounds what every gain can
//! certify on a box that holds the fault state (no gain reaches a coil
//! break there), and the search keeps seed 001's weighted structure.

use maglev_control::chopper::FaultKind;
use maglev_control::{seed001, FaultMode};
use maglev_model::module::ModuleModel;
use maglev_model::ModuleParams;
use maglev_robust::proof::synthesis::{relax, search, GainScales};
use maglev_robust::proof::{ProofCase, ProofOptions};

fn model() -> ModuleModel {
    ModuleModel::new(&ModuleParams::cms3())
}

fn case(mode: u8, kind: FaultKind) -> ProofCase {
    ProofCase {
        mode: FaultMode::new(mode).unwrap(),
        kind,
        dc_voltage: maglev_model::units::Voltage::from_v(330.0),
    }
}

/// One box fitted to the fault state and one decay rate: one LMI per case.
fn one_box() -> ProofOptions {
    ProofOptions {
        box_scales: vec![1.0],
        fallback_scales: vec![],
        decay_rates: vec![1.0],
        ..ProofOptions::default()
    }
}

/// A coil break of magnet 1 at 330 V on the box ×0.1 fitted to the fault
/// state: the relaxation settles, and the lowest level of the fault
/// transient that any gain (commanding at most 20 ū on its ellipsoid) can
/// certify there is far above 1, so no gain of any structure — K' and the
/// search's candidates included — is proven on that box. Measured 25.9;
/// 10 leaves room for the solver's tolerance (1e-8 relative on t) and for
/// a tighter enclosure that would still leave every gain out of reach.
#[test]
fn no_gain_reaches_a_magnet_1_coil_break_on_a_fitted_box() {
    let opts = ProofOptions {
        box_scales: vec![0.1],
        ..one_box()
    };
    let rx = relax(
        &model(),
        &seed001::k_prime(),
        seed001::ALPHA,
        &case(1, FaultKind::MagnetOpen),
        &opts,
    )
    .unwrap();
    assert_eq!(rx.attempts.len(), 1, "one box, one decay rate");
    let level = rx.lowest_level().expect("clarabel settles this one");
    assert!(level > 10.0, "level {level}");
    assert!(rx.excludes_every_gain());
}

/// Mode 5 (magnets 1 and 3) under a coil break at 330 V, the case the
/// healthy-equilibrium certificate claimed and the simulation loses: the
/// working currents jump by about a third at the fault, so a box holding
/// that state spans dF/di by about 2, and no box of the default options
/// leaves any gain within reach (each attempt is either above 1 or not
/// settled by the solver; none below 1).
#[test]
fn no_box_puts_a_mode_5_coil_break_within_reach() {
    let rx = relax(
        &model(),
        &seed001::k_prime(),
        seed001::ALPHA,
        &case(5, FaultKind::MagnetOpen),
        &ProofOptions::default(),
    )
    .unwrap();
    assert!(rx.decided.is_none());
    assert_eq!(rx.attempts.len(), 8, "four boxes, two decay rates");
    assert!(
        rx.lowest_level().is_none_or(|l| l >= 1.0),
        "{:?}",
        rx.attempts
    );
}

/// Cases decided without a certificate stay decided: magnets 1 and 2 lost
/// leave no lift at the front, whatever the gain.
#[test]
fn a_lost_end_needs_no_relaxation() {
    let rx = relax(
        &model(),
        &seed001::k_prime(),
        seed001::ALPHA,
        &case(3, FaultKind::MagnetOpen),
        &one_box(),
    )
    .unwrap();
    assert!(rx.attempts.is_empty());
    assert!(rx.decided.unwrap().is_lost());
}

/// Scaling keeps the weighted structure: both magnets of an end get the
/// same gap and rate gains, and each magnet its own current gain only.
#[test]
fn scaled_gains_stay_weighted() {
    let s = GainScales {
        gap: 0.5,
        rate: 2.0,
        current: 3.0,
    };
    let k = s.apply(&seed001::k_prime());
    let k0 = seed001::k_prime();
    for l in 0..4 {
        assert_eq!(k[(0, l)], k[(1, l)]);
        assert_eq!(k[(2, l)], k[(3, l)]);
    }
    assert_eq!(k[(0, 0)], 0.5 * k0[(0, 0)]);
    assert_eq!(k[(1, 3)], 2.0 * k0[(1, 3)]);
    for j in 0..4 {
        for i in 0..4 {
            let want = if i == j { 3.0 * k0[(j, 4 + i)] } else { 0.0 };
            assert_eq!(k[(j, 4 + i)], want);
        }
    }
    assert_eq!(GainScales::ONE.apply(&k0), k0);
}

/// With one evaluation the search judges K' alone, and what it returns is
/// the proof's own verdict: the healthy mode proven levitated.
#[test]
fn the_search_starts_from_k_prime() {
    let cases = [case(0, FaultKind::MagnetOpen)];
    let s = search(
        &model(),
        &seed001::k_prime(),
        seed001::ALPHA,
        &cases,
        &ProofOptions {
            box_scales: vec![0.1],
            fallback_scales: vec![],
            decay_rates: vec![1.0],
            ..ProofOptions::default()
        },
        2.0,
        1,
    )
    .unwrap();
    assert_eq!(s.best.scales, GainScales::ONE);
    assert_eq!(s.history.len(), 1);
    assert_eq!(s.best.proven, 1);
    assert!(s.best.reports[0].verdict.is_levitated());
}
