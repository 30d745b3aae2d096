//! Fault-tolerant synthesis: the gains are certified and Hurwitz on the
//! modes they were made for, and what the weighting does is reported.

use maglev_control::{linear, seed001, FaultMode};
use maglev_model::module::ModuleModel;
use maglev_model::ModuleParams;
use maglev_robust::certify::CertifyOptions;
use maglev_robust::lmi::Backend;
use maglev_robust::polytope::{dynamic, linearize_at};
use maglev_robust::quadratic::abscissa;
use maglev_robust::synthesis::{design, free_gain, Design, Method, SynthesisOptions};
use std::sync::OnceLock;

fn model() -> &'static ModuleModel {
    static M: OnceLock<ModuleModel> = OnceLock::new();
    M.get_or_init(|| ModuleModel::new(&ModuleParams::cms3()))
}

/// Healthy, magnet 1 lost and its mirror image (magnet 4): three modes keep
/// the test fast while still requiring fault tolerance.
fn tolerated() -> Vec<FaultMode> {
    [0, 1, 8].map(|m| FaultMode::new(m).unwrap()).to_vec()
}

fn made() -> &'static Design {
    static D: OnceLock<Design> = OnceLock::new();
    D.get_or_init(|| {
        let mut opts = SynthesisOptions::seed(model());
        opts.tolerated = tolerated();
        design(model(), &opts, &CertifyOptions::seed(model())).unwrap()
    })
}

/// Max Re of A_v − αB_vLK at the four corners of 7..9 mm.
fn worst_corner(k: &maglev_control::ModuleGain, mode: FaultMode) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for c1 in [7.0, 9.0] {
        for c2 in [7.0, 9.0] {
            let ends = [
                maglev_model::Gap::from_mm(c1),
                maglev_model::Gap::from_mm(c2),
            ];
            let v = linearize_at(model(), ends);
            let a = linear::closed_loop(&v.a, &v.b, mode, seed001::ALPHA, k);
            worst = worst.max(abscissa(&dynamic(&a)));
        }
    }
    worst
}

#[test]
fn chosen_gain_is_certified_and_hurwitz_on_its_modes() {
    let d = made();
    let c = d.chosen().expect("a gain was synthesized");
    assert!(c.covers(&d.tolerated), "{:?}", c.certified());
    let k = c.module_gain();
    let (a, b) = model().linearize(&model().nominal_point());
    let table = linear::mode_table(&a, &b, &seed001::delta_a(), seed001::ALPHA, &k);
    for m in &d.tolerated {
        assert!(table[m.index() as usize].stable, "{m}");
        assert!(worst_corner(&k, *m) < 0.0, "{m}");
    }
    // Auto picks a gain two end controllers can implement when one covers.
    assert!(c.weighted);
}

#[test]
fn free_gain_has_one_lyapunov_matrix_for_all_tolerated_modes() {
    let d = made();
    let free = d
        .candidates
        .iter()
        .find(|c| c.method == Method::Free)
        .expect("free synthesis is feasible");
    let rate = free.common_decay_rate.expect("verified common rate");
    assert!(rate > 0.0);
    assert!(free.gain_norm <= d.max_gain * (1.0 + 1e-6));
    // A common quadratic decay rate bounds every vertex's spectral abscissa
    // (1e-9 relative slack for the eigenvalue computation).
    let k = free.module_gain();
    for m in &d.tolerated {
        assert!(worst_corner(&k, *m) <= -rate * (1.0 - 1e-9), "{m}");
    }
    assert!(free.covers(&d.tolerated));
}

#[test]
fn weighting_is_reported_honestly() {
    let d = made();
    for c in &d.candidates {
        let k = c.module_gain();
        // "weighted" means seed 001's rule leaves the gain unchanged.
        let unchanged = (seed001::weight(&k) - k).amax() <= 1e-9 * k.amax();
        assert_eq!(c.weighted, unchanged, "{:?}", c.method);
        // The per-mode verdicts agree with the vertex eigenvalues: a mode
        // with an unstable corner is never certified.
        for m in FaultMode::all() {
            if worst_corner(&k, m) >= 0.0 {
                assert!(
                    !c.report.modes[m.index() as usize].certified(),
                    "{:?} {m}",
                    c.method
                );
            }
        }
    }
    let after = d
        .candidates
        .iter()
        .find(|c| c.method == Method::FreeThenWeighted)
        .unwrap();
    assert!(after.weighted);
    let built_in = d
        .candidates
        .iter()
        .find(|c| c.method == Method::WeightedIteration)
        .unwrap();
    assert!(built_in.weighted && built_in.covers(&d.tolerated));
    // Starting from K', the iteration never does worse than K' on the
    // worst tolerated mode (K' certifies 0, 1, 8 at ≈ 1.70 1/s).
    assert!(built_in.worst_mode_decay_rate.unwrap() > 1.6);
    assert!(d.notes().contains("Certified"), "{}", d.notes());
}

/// The free synthesis on the dense interior-point method (the default) and
/// on clarabel. Each rate is proven in f64; with enough solves each search
/// stops once its bracket [proven, least infeasible λ] is within
/// `decay_tol` (5 %) of its upper end, so the two optima they bracket agree
/// within 5 % / (1 − 5 %).
#[test]
fn dense_and_clarabel_free_syntheses_agree() {
    let mut opts = SynthesisOptions::seed(model());
    opts.tolerated = tolerated();
    // Bracketing ≈ 37 1/s from 0.5 takes 5 solves, the bisection about 4
    // more; headroom, so that both searches end converged.
    opts.max_solves = 16;
    let mut rate = |solver| {
        opts.solver = solver;
        let (k, rate, _) = free_gain(model(), &opts).unwrap().expect("feasible");
        for m in tolerated() {
            assert!(
                worst_corner(&k, m) <= -rate * (1.0 - 1e-9),
                "{solver:?} {m}"
            );
        }
        rate
    };
    let (dense, clarabel) = (rate(Backend::Dense), rate(Backend::Clarabel));
    let tol = opts.decay_tol / (1.0 - opts.decay_tol);
    assert!(
        (dense - clarabel).abs() <= tol * dense.max(clarabel),
        "dense {dense} vs clarabel {clarabel}"
    );
}
