//! The 16-mode certificate of seed 001's K' (docs/physics.md, "The 4-magnet
//! module"; docs/certificates.md), and an independent re-check of every
//! certificate it returns.

use maglev_control::{linear, seed001};
use maglev_model::module::ModuleModel;
use maglev_model::ModuleParams;
use maglev_robust::certify::{
    certify_all, CertifyOptions, Loop, ModuleCertificate, PolytopeOutcome,
};
use maglev_robust::polytope::{dynamic, linearize_at};
use maglev_robust::StateScaling;
use nalgebra::DMatrix;
use std::sync::OnceLock;

fn model() -> &'static ModuleModel {
    static M: OnceLock<ModuleModel> = OnceLock::new();
    M.get_or_init(|| ModuleModel::new(&ModuleParams::cms3()))
}

fn report() -> &'static ModuleCertificate {
    static R: OnceLock<ModuleCertificate> = OnceLock::new();
    R.get_or_init(|| {
        let gain = seed001::k_prime();
        let lp = Loop {
            model: model(),
            gain: &gain,
            alpha: seed001::ALPHA,
        };
        certify_all(lp, &CertifyOptions::seed(model())).unwrap()
    })
}

#[test]
fn nine_modes_are_certified_and_seven_lose_an_end() {
    let r = report();
    let certified: Vec<u8> = r.certified_modes().iter().map(|m| m.index()).collect();
    assert_eq!(certified, vec![0, 1, 2, 4, 5, 6, 8, 9, 10]);
    for m in &r.modes {
        let structural = matches!(m.polytope, PolytopeOutcome::UncontrollableEnd { .. });
        assert_eq!(structural, m.mode().loses_an_end(), "{}", m.mode());
        assert_eq!(m.certified(), !m.mode().loses_an_end(), "{}", m.mode());
        // The certificate never contradicts the eigenvalues.
        if m.certified() {
            assert!(m.eigen.stable, "{}", m.mode());
        }
    }
}

#[test]
fn certificates_hold_when_rechecked_independently() {
    let r = report();
    let s = StateScaling::new(&r.scaling);
    let gain = seed001::k_prime();
    for m in r.modes.iter().filter(|m| m.certified()) {
        let c = m.polytope.certificate().unwrap();
        let p = DMatrix::from_fn(8, 8, |i, j| c.p_scaled[i][j]);
        assert!(c.margin > 0.0 && c.decay_rate > 0.0 && c.decay_margin > 0.0);
        assert!(c.decay_rate <= c.decay_upper * (1.0 + 1e-9));
        // Rebuild the corner closed loops from the model (not from the
        // certificate's code path) and check the Lyapunov inequality at
        // the claimed rate: λmax(A_vᵀP + PA_v + 2λP) < 0. 1e-9 relative to
        // the terms is far above round-off (≈1e-15) and far below the
        // margins found (≥ 1e-5 relative).
        for c1 in [r.gaps_mm[0], r.gaps_mm[1]] {
            for c2 in [r.gaps_mm[0], r.gaps_mm[1]] {
                let ends = [
                    maglev_model::Gap::from_mm(c1),
                    maglev_model::Gap::from_mm(c2),
                ];
                let v = linearize_at(model(), ends);
                let a = s.system(&dynamic(&linear::closed_loop(
                    &v.a,
                    &v.b,
                    m.mode(),
                    seed001::ALPHA,
                    &gain,
                )));
                let q = a.transpose() * &p + &p * &a + &p * (2.0 * c.decay_rate);
                let top = q.symmetric_eigenvalues().max();
                let scale = (a.transpose() * &p).norm();
                assert!(
                    top < -1e-9 * scale,
                    "mode {} at ({c1}, {c2}): {top}",
                    m.mode()
                );
            }
        }
        // A quadratic decay rate over the box cannot beat the spectral
        // abscissa of the nominal loop at its centre (1 % slack: the nominal
        // point carries the seed's rounded 26 A, not the force balance).
        assert!(
            c.decay_rate < -m.eigen.max_re_nominal * 1.01,
            "{}",
            m.mode()
        );
    }
}

#[test]
fn seed_lmi_15_is_infeasible_because_the_radius_is_far_below_one() {
    for m in &report().modes {
        assert!(!m.seed_lmi.feasible, "{}", m.mode());
        if m.mode().loses_an_end() {
            continue;
        }
        let r = m.seed_lmi.radius.expect("Hurwitz modes have a radius");
        // docs/certificates.md: about 1e-3 to 3e-3 in SI for the healthy
        // loop; the faulty loops are weaker still. The bounds bracket it
        // tightly.
        assert!(r.upper < 4e-3 && r.lower > 1e-4, "{}: {r:?}", m.mode());
        assert!(r.upper / r.lower < 1.001, "{r:?}");
    }
}

#[test]
fn structured_bound_agrees_with_the_frequency_domain_radius() {
    for m in report().modes.iter().filter(|m| m.certified()) {
        let s = m.structured.as_ref().unwrap();
        let delta = s.delta.expect("the bounded-real LMI re-checks");
        // The LMI certifies at most the true radius, and is asked at 99 % of it.
        assert!(
            delta <= s.radius.upper * (1.0 + 1e-6),
            "{}: {delta} {:?}",
            m.mode(),
            s.radius
        );
        assert!(
            delta >= 0.98 * s.radius.lower,
            "{}: {delta} {:?}",
            m.mode(),
            s.radius
        );
        assert!(s.covers_seed_delta_a, "{}", m.mode());
    }
}

#[test]
fn healthy_mode_is_the_fastest() {
    let r = report();
    let rate = |k: u8| {
        r.modes[k as usize]
            .polytope
            .certificate()
            .map(|c| c.decay_rate)
            .unwrap()
    };
    for k in [1u8, 2, 4, 5, 6, 8, 9, 10] {
        assert!(rate(0) > rate(k), "mode {k}");
    }
    // Mirror-symmetric modes (1 ↔ 4, 2 ↔ 3 swapped) certify alike.
    let sym = |a: u8, b: u8| (rate(a) / rate(b) - 1.0).abs() < 0.03;
    assert!(
        sym(1, 8) && sym(2, 4) && sym(5, 10),
        "{:?}",
        (rate(1), rate(8))
    );
}
