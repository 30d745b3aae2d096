//! The LMI layer against problems with known answers: eigenvalue SDPs (the
//! svec mapping and its √2 scaling), and Lyapunov feasibility against the
//! eigenvalue verdict.

use maglev_robust::lmi::{Affine, Problem};
use maglev_robust::quadratic::{abscissa, common_lyapunov};
use nalgebra::DMatrix;

/// A symmetric matrix with known eigenvalues `diag` and large off-diagonal
/// entries: `Q diag Qᵀ` for a Householder reflection `Q`.
fn with_eigenvalues(diag: &[f64]) -> DMatrix<f64> {
    let n = diag.len();
    let v = DMatrix::from_fn(n, 1, |i, _| 1.0 + i as f64);
    let q = DMatrix::identity(n, n) - &v * v.transpose() * (2.0 / v.norm_squared());
    &q * DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(diag)) * q.transpose()
}

#[test]
fn lambda_max_as_min_t_with_t_i_minus_m_psd() {
    let eig = [-3.0, 0.5, 2.0, 7.25];
    let m = with_eigenvalues(&eig);
    // Off-diagonals are as large as the diagonal: a wrong √2 or a wrong
    // triangle order in the svec mapping would change the answer.
    assert!(m[(0, 3)].abs() > 0.5);
    let mut p = Problem::new();
    let t = p.scalar();
    p.psd(
        "tI - M",
        Affine::identity_times(4, t) - Affine::constant(m),
        0.0,
    );
    p.minimize(&Affine::from(t));
    let sol = p.solve().unwrap();
    assert!(sol.verified(), "{sol:?}");
    // clarabel's default gap tolerance is 1e-8 (relative): 1e-6 leaves room.
    assert!(
        (sol.scalar(t) - 7.25).abs() < 1e-6 * 7.25,
        "{}",
        sol.scalar(t)
    );
}

#[test]
fn lambda_max_as_max_trace_cx_over_the_spectraplex() {
    // max tr(C X) s.t. tr X = 1, X ≽ 0 is λmax(C), attained at the top
    // eigenvector: exercises a symmetric matrix variable and an equality.
    let c = with_eigenvalues(&[1.0, -4.0, 3.5]);
    let mut p = Problem::new();
    let x = p.symmetric(3);
    let xe = x.expr();
    p.equal(
        "tr X = 1",
        xe.trace() - Affine::constant(DMatrix::from_element(1, 1, 1.0)),
    );
    p.psd("X", xe.clone(), 0.0);
    p.maximize(&xe.lmul(&c).trace());
    let sol = p.solve().unwrap();
    assert!(sol.verified(), "{sol:?}");
    let value = (&c * sol.sym(&x)).trace();
    assert!((value - 3.5).abs() < 1e-6 * 3.5, "{value}");
}

/// A deterministic pseudo-random matrix (LCG), entries in [−1, 1] · scale.
fn matrix(seed: u64, n: usize, scale: f64) -> DMatrix<f64> {
    let mut s = seed;
    DMatrix::from_fn(n, n, |_, _| {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * scale
    })
}

#[test]
fn lyapunov_lmi_feasibility_matches_the_hurwitz_verdict() {
    let (mut stable, mut unstable) = (0, 0);
    for seed in 0..40u64 {
        // Shift so that roughly half are Hurwitz; scale spreads entries over
        // decades as in the module problem.
        let n = 3 + (seed % 4) as usize;
        let scale = 10f64.powi((seed % 3) as i32);
        let mut a = matrix(seed, n, scale);
        for i in 0..n {
            a[(i, i)] -= 0.6 * scale;
        }
        let s = abscissa(&a);
        // Skip near-marginal matrices, where a Lyapunov matrix exists but
        // cannot be certified with a margin: |max Re λ| > 1 % of ‖A‖.
        if s.abs() < 0.01 * a.norm() {
            continue;
        }
        let (sol, found) = common_lyapunov(std::slice::from_ref(&a), 0.0).unwrap();
        assert_eq!(found.is_some(), s < 0.0, "seed {seed}: max Re {s}, {sol:?}");
        if let Some(c) = found {
            // The proven rate can never beat the spectral abscissa.
            assert!(
                c.decay_rate <= -s * (1.0 + 1e-9),
                "{} vs {}",
                c.decay_rate,
                -s
            );
            stable += 1;
        } else {
            unstable += 1;
        }
    }
    // Both verdicts were exercised.
    assert!(
        stable >= 5 && unstable >= 5,
        "{stable} stable, {unstable} unstable"
    );
}
