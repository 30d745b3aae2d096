//! Quadratic stability with a common Lyapunov matrix, its decay rate, and
//! norm-bounded robustness by the bounded-real lemma: the LMI problems the
//! certificates are made of.

use crate::lmi::{Affine, LmiError, Problem, Solution, SolveOptions};
use crate::lyapunov::{decay_rate, lyapunov_margin};
use nalgebra::DMatrix;

/// Spectral abscissa of a real matrix.
pub fn abscissa(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// A common Lyapunov matrix, verified in f64.
#[derive(Debug, Clone, PartialEq)]
pub struct CommonLyapunov {
    /// `P`, normalized to `λmin(P) = 1`.
    pub p: DMatrix<f64>,
    /// `min_v λmin(−(A_vᵀP + PA_v))` at that normalization.
    pub margin: f64,
    /// The decay rate `P` proves ([`decay_rate`]).
    pub decay_rate: f64,
}

/// Searches `P ≽ I` with `A_vᵀP + PA_v + 2λP ≺ 0` (strict, with the
/// layer's relative margin) for every `A_v`. When that neither re-checks
/// nor is declared infeasible by the solver (numerical trouble), the dual
/// form `Q ≽ I`, `A_vQ + QA_vᵀ + 2λQ ≺ 0` is tried, `P = Q⁻¹` (the same
/// inequalities after a congruence, with different numerics). Returns the
/// last solver answer and, when it re-checks in f64 in the primal form, the
/// matrix.
pub fn common_lyapunov(
    systems: &[DMatrix<f64>],
    lambda: f64,
) -> Result<(Solution, Option<CommonLyapunov>), LmiError> {
    let (sol, found) = lyapunov_lmi(systems, lambda, false)?;
    if found.is_some() || sol.solver_claims_infeasible() {
        return Ok((sol, found));
    }
    lyapunov_lmi(systems, lambda, true)
}

fn lyapunov_lmi(
    systems: &[DMatrix<f64>],
    lambda: f64,
    dual: bool,
) -> Result<(Solution, Option<CommonLyapunov>), LmiError> {
    let n = systems[0].nrows();
    let mut prob = Problem::new();
    let p = prob.symmetric(n);
    let pe = p.expr();
    // Homogeneous: normalize by P ≽ I (a trace normalization saves one
    // cone but leaves ill-conditioned P, e.g. for high-gain loops, to the
    // solver's numerical trouble).
    prob.psd(
        "P - I",
        pe.clone() - Affine::constant(DMatrix::identity(n, n)),
        0.0,
    );
    for (v, a) in systems.iter().enumerate() {
        let lyap = if dual {
            pe.lmul(a).sym()
        } else {
            pe.rmul(a).sym()
        } + pe.clone() * (2.0 * lambda);
        prob.strict_nsd(format!("A{v}'P + PA{v} + 2λP"), lyap);
    }
    let sol = prob.solve()?;
    let found = if sol.verified() {
        let value = sol.sym(&p);
        let p = if dual {
            value.try_inverse()
        } else {
            Some(value)
        };
        p.and_then(|p| normalize(&((&p + p.transpose()) * 0.5), systems))
    } else {
        None
    };
    Ok((sol, found))
}

/// `P/λmin(P)` with its margin and decay rate, when `P ≻ 0` and the margin
/// is positive.
pub fn normalize(p: &DMatrix<f64>, systems: &[DMatrix<f64>]) -> Option<CommonLyapunov> {
    let lmin = crate::lmi::min_eigenvalue(p);
    if lmin <= 0.0 || !lmin.is_finite() {
        return None;
    }
    let p = p / lmin;
    let margin = lyapunov_margin(&p, systems, 0.0);
    let rate = decay_rate(&p, systems)?;
    (margin > 0.0).then_some(CommonLyapunov {
        p,
        margin,
        decay_rate: rate,
    })
}

/// The outcome of a search for the largest verified decay rate.
#[derive(Debug, Clone, PartialEq)]
pub struct RateSearch<T> {
    /// The best verified result and the rate it proves.
    pub best: Option<(T, f64)>,
    /// The smallest rate at which no verified result was found (or the
    /// a-priori bound the search was given; infinite when it had none).
    pub upper: f64,
    pub solves: usize,
}

/// Maximizes a decay rate `λ` by solving `solve(λ)` — `Some((result,
/// proven_rate))` when verified, with `proven_rate ≥ λ` the rate the result
/// proves in f64 — first at `start`, then (on failure) at `λ = 0`, which
/// decides whether there is a certificate at all, then by bisection in
/// `[lo, hi]` until `hi − lo ≤ rel_tol · hi` or `max_solves` solves. While
/// `hi` is unknown `lo` grows by 2, then 4, 8, …: a rate of order 100 1/s is
/// bracketed in 5 solves from 0.5 instead of 8.
pub fn search_rate<T, E>(
    mut solve: impl FnMut(f64) -> Result<Option<(T, f64)>, E>,
    start: f64,
    upper: f64,
    rel_tol: f64,
    max_solves: usize,
) -> Result<RateSearch<T>, E> {
    let mut out = RateSearch {
        best: None,
        upper,
        solves: 0,
    };
    let mut lo = 0.0;
    let mut lambda = start;
    let mut growth = 2.0;
    loop {
        out.solves += 1;
        match solve(lambda)? {
            Some((r, proven)) => {
                lo = proven.max(lambda);
                out.best = Some((r, lo));
            }
            None => out.upper = out.upper.min(lambda),
        }
        if out.best.is_none() && lambda == 0.0 {
            return Ok(out);
        }
        let converged = out.upper.is_finite() && out.upper - lo <= rel_tol * out.upper;
        if converged || out.solves >= max_solves {
            return Ok(out);
        }
        lambda = match (&out.best, out.upper.is_finite()) {
            (None, _) => 0.0,
            (Some(_), true) => 0.5 * (lo + out.upper),
            (Some(_), false) => {
                let next = growth * lo.max(0.25);
                growth *= 2.0;
                next
            }
        };
    }
}

/// Maximizes the common decay rate of `systems` (a generalized eigenvalue
/// problem) by [`search_rate`], starting at `start` times the vertices' own
/// bound `min_v(−max Re λ(A_v))` (a common rate cannot exceed it).
pub fn max_decay_rate(
    systems: &[DMatrix<f64>],
    start: f64,
    rel_tol: f64,
    max_solves: usize,
) -> Result<(RateSearch<CommonLyapunov>, String), LmiError> {
    let upper = systems
        .iter()
        .map(|a| -abscissa(a))
        .fold(f64::INFINITY, f64::min);
    if upper <= 0.0 {
        // AᵀP + PA ≺ 0 with P ≻ 0 makes A Hurwitz: no solve can help.
        let none = RateSearch {
            best: None,
            upper,
            solves: 0,
        };
        return Ok((none, "a system is not Hurwitz".to_owned()));
    }
    let mut last_status = String::new();
    let search = search_rate(
        |lambda| {
            let (sol, found) = common_lyapunov(systems, lambda)?;
            last_status = sol.status;
            Ok::<_, LmiError>(found.map(|c| {
                let rate = c.decay_rate;
                (c, rate)
            }))
        },
        start * upper.max(0.0),
        upper,
        rel_tol,
        max_solves,
    )?;
    Ok((search, last_status))
}

/// A verified bounded-real certificate: `‖F (sI − A)⁻¹ D‖∞ < gamma`.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundedReal {
    pub gamma: f64,
    pub p: DMatrix<f64>,
}

/// The bounded-real LMI `[[AᵀP + PA + FᵀF, PD], [DᵀP, −γ²I]] ≺ 0` (then
/// `P ≻ 0` for Hurwitz `A`, re-checked):
/// minimizing `μ = γ²` (`gamma = None`), or feasibility at a given `γ` (much
/// cheaper when `γ` is known, e.g. slightly above the frequency-domain
/// norm). When it re-checks, `‖F (sI − A)⁻¹ D‖∞ < γ` and `A + δ D E F` is
/// quadratically stable (with the same `P`) for every `‖E‖ ≤ 1`, `δ < 1/γ`.
///
/// At a given `γ` the point is first taken from the stabilizing Riccati
/// solution ([`riccati_bounded_real`]) and re-checked in f64 against the
/// very LMI the solver would get; clarabel is asked only when that point
/// does not verify.
pub fn bounded_real(
    a: &DMatrix<f64>,
    d: &DMatrix<f64>,
    f: &DMatrix<f64>,
    gamma: Option<f64>,
) -> Result<(Solution, Option<BoundedReal>), LmiError> {
    let (n, q) = (a.nrows(), d.ncols());
    // γ is reported to a few digits: a looser gap saves iterations.
    let mut prob = Problem::with_options(SolveOptions {
        tol: 1e-7,
        ..SolveOptions::default()
    });
    let p = prob.symmetric(n);
    let pe = p.expr();
    // No separate P ≽ 0: the (1,1) block gives AᵀP + PA ≺ −FᵀF ≼ 0, which
    // makes P ≻ 0 for Hurwitz A (checked below).
    let top = pe.rmul(a).sym() + Affine::constant(f.transpose() * f);
    let (mu_block, mu) = match gamma {
        Some(g) => (Affine::constant(DMatrix::identity(q, q) * -(g * g)), None),
        None => {
            let mu = prob.scalar();
            (-Affine::identity_times(q, mu), Some(mu))
        }
    };
    let lmi = Affine::sym_block(top, pe.rmul(d), mu_block);
    prob.strict_nsd("bounded real", lmi);
    if let Some(mu) = mu {
        prob.minimize(&Affine::from(mu));
    }
    let accept = |sol: Solution, g: f64| {
        let p = sol.sym(&p);
        let positive = crate::lmi::min_eigenvalue(&p) > 0.0 && abscissa(a) < 0.0;
        let found = (sol.verified() && positive && g > 0.0).then_some(BoundedReal { gamma: g, p });
        (sol, found)
    };
    let riccati = gamma.and_then(|g| {
        let slack = RICCATI_SLACK * (f.transpose() * f).norm();
        let x = riccati_bounded_real(a, d, f, g, slack)?;
        let point = prob.evaluate(svec_point(&p, &x, prob.n_vars()), "Riccati");
        match accept(point, g) {
            (sol, Some(found)) => Some((sol, Some(found))),
            _ => None,
        }
    });
    if let Some(out) = riccati {
        return Ok(out);
    }
    let sol = prob.solve()?;
    let g = match (gamma, mu) {
        (Some(g), _) => g,
        (None, Some(mu)) => sol.scalar(mu).max(0.0).sqrt(),
        (None, None) => unreachable!("a free μ is created when γ is not given"),
    };
    Ok(accept(sol, g))
}

/// The decision vector of a problem whose only variable is the symmetric `p`.
fn svec_point(p: &crate::lmi::SymVar, value: &DMatrix<f64>, n_vars: usize) -> Vec<f64> {
    let mut x = vec![0.0; n_vars];
    for j in 0..p.size() {
        for i in 0..=j {
            x[p.entry(i, j).index()] = 0.5 * (value[(i, j)] + value[(j, i)]);
        }
    }
    x
}

/// How far the Riccati equation is pushed inside the bounded-real LMI,
/// relative to `‖FᵀF‖`: far below the 1 % the callers leave between `γ`
/// and the norm. (A larger slack does not rescue a very ill-conditioned
/// `P` — the LMI's eigenvalue shrinks as `ε/‖γ⁻²DᵀP‖²` — since the
/// perturbed Riccati equation then has no stabilizing solution: the
/// solver handles those.)
const RICCATI_SLACK: f64 = 1e-6;

/// A candidate `P` for the bounded-real LMI at `γ`: the stabilizing
/// solution of `AᵀP + PA + FᵀF + εI + γ⁻² P DDᵀ P = 0` (`ε = slack`), whose Schur complement makes the LMI hold
/// with room `ε`. It exists when `γ` exceeds the norm of the system with
/// `F` augmented by `√ε I`. Computed from the stable invariant subspace of
/// the Hamiltonian (matrix sign function), then polished by Newton steps
/// on the Riccati residual (Lyapunov solves). `None` when an iteration
/// fails; nothing here is trusted without the caller's f64 re-check.
pub fn riccati_bounded_real(
    a: &DMatrix<f64>,
    d: &DMatrix<f64>,
    f: &DMatrix<f64>,
    gamma: f64,
    slack: f64,
) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let q = f.transpose() * f + DMatrix::identity(n, n) * slack;
    let g = d * d.transpose() / (gamma * gamma);
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&g);
    h.view_mut((n, 0), (n, n)).copy_from(&-&q);
    h.view_mut((n, n), (n, n)).copy_from(&-a.transpose());
    let s = matrix_sign(h)?;
    // (S + I)[I; X] = 0: [S12; S22 + I] X = −[S11 + I; S21].
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&s.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(s.view((n, n), (n, n)) + DMatrix::identity(n, n)));
    let mut rhs = -s.columns(0, n).into_owned();
    for i in 0..n {
        rhs[(i, i)] -= 1.0;
    }
    let qr = lhs.qr();
    let x = qr.r().solve_upper_triangular(&(qr.q().transpose() * rhs))?;
    let mut x = (&x + x.transpose()) * 0.5;
    // Newton: (A + GX)ᵀΔ + Δ(A + GX) + R(X) = 0.
    for _ in 0..2 {
        let xg = &x * &g;
        let r = a.transpose() * &x + &x * a + &q + &xg * &x;
        let delta = crate::lyapunov::lyapunov(&(a + g.transpose() * &x), &r).ok()?;
        x += (&delta + delta.transpose()) * 0.5;
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// `sign(H)` by the scaled Newton iteration `Z ← (cZ + (cZ)⁻¹)/2`,
/// `c = |det Z|^(−1/N)` (Byers); `None` when `H` has eigenvalues on (or
/// numerically near) the imaginary axis.
fn matrix_sign(mut z: DMatrix<f64>) -> Option<DMatrix<f64>> {
    let size = z.nrows() as f64;
    for _ in 0..100 {
        let lu = z.clone().lu();
        let det = lu.determinant().abs();
        let inv = lu.try_inverse()?;
        let c = if det.is_finite() && det > 0.0 {
            det.powf(-1.0 / size)
        } else {
            1.0
        };
        let next = (&z * c + inv / c) * 0.5;
        let change = (&next - &z).norm() / next.norm();
        z = next;
        if !change.is_finite() {
            return None;
        }
        if change < 1e-10 {
            return Some(z);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oscillator(damping: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -damping])
    }

    #[test]
    fn hurwitz_verdict_matches_lyapunov_feasibility() {
        // Stable: a P is found and verified; unstable: none is.
        let (_, stable) = common_lyapunov(&[oscillator(1.0)], 0.0).unwrap();
        assert!(stable.is_some());
        let (sol, unstable) = common_lyapunov(&[oscillator(-0.5)], 0.0).unwrap();
        assert!(unstable.is_none(), "{sol:?}");
        assert!(!sol.verified());
    }

    #[test]
    fn decay_rate_of_one_system_approaches_its_abscissa() {
        // For a single system the best quadratic decay rate is −max Re λ
        // (here 0.5 for ζ ω0 = 0.5); the bisection stops within 1 %.
        let (s, _) = max_decay_rate(&[oscillator(1.0)], 0.5, 0.01, 30).unwrap();
        let rate = s.best.unwrap().1;
        assert!(rate <= 0.5 + 1e-9 && rate > 0.5 * 0.98, "{rate}");
    }

    #[test]
    fn bounded_real_at_a_given_gamma_takes_the_riccati_point() {
        // 1 % above the norm the stabilizing Riccati solution re-checks
        // against the LMI in f64, and no solver is asked.
        let a = oscillator(0.4);
        let d = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let f = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let norm = crate::radius::hinf_norm(&a, &d, &f, 1e-8).unwrap();
        let (sol, br) = bounded_real(&a, &d, &f, Some(1.01 * norm.upper)).unwrap();
        assert_eq!(sol.status, "Riccati");
        assert!(sol.verified() && br.is_some(), "{sol:?}");
        // Below the norm no P exists: the Riccati point cannot verify.
        let (sol, br) = bounded_real(&a, &d, &f, Some(0.9 * norm.lower)).unwrap();
        assert!(br.is_none() && sol.status != "Riccati", "{sol:?}");
    }

    #[test]
    fn bounded_real_matches_the_frequency_domain_norm() {
        let a = oscillator(0.4);
        let d = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let f = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let (_, br) = bounded_real(&a, &d, &f, None).unwrap();
        let norm = crate::radius::hinf_norm(&a, &d, &f, 1e-8).unwrap();
        let gamma = br.unwrap().gamma;
        // The LMI bound is above the true norm and, at the optimum, within
        // the solver's tolerance of it.
        assert!(gamma >= norm.lower * (1.0 - 1e-9), "{gamma} {norm:?}");
        assert!(gamma < norm.upper * 1.001, "{gamma} {norm:?}");
    }
}
