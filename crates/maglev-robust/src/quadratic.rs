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
/// `[lo, hi]` (doubling while `hi` is unknown) until `hi − lo ≤ rel_tol · hi`
/// or `max_solves` solves.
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
            (Some(_), false) => 2.0 * lo.max(0.25),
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
    let sol = prob.solve()?;
    let g = match (gamma, mu) {
        (Some(g), _) => g,
        (None, Some(mu)) => sol.scalar(mu).max(0.0).sqrt(),
        (None, None) => unreachable!("a free μ is created when γ is not given"),
    };
    let p = sol.sym(&p);
    let positive = crate::lmi::min_eigenvalue(&p) > 0.0 && abscissa(a) < 0.0;
    let found = (sol.verified() && positive && g > 0.0).then_some(BoundedReal { gamma: g, p });
    Ok((sol, found))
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
