//! (d): the largest scaling of seed 001's `ΔA` structure that is
//! quadratically stable, by the bounded-real LMI and in the frequency
//! domain.

use super::report::StructuredBound;
use crate::lmi::LmiError;
use crate::lyapunov::balance_factors;
use crate::polytope::dynamic;
use crate::quadratic::bounded_real;
use crate::radius::stability_radius;
use crate::scaling::StateScaling;
use maglev_model::module::ModuleA;
use nalgebra::DMatrix;

/// `ΔA = D F` from the singular value decomposition, `D = U√Σ`, `F = √Σ Vᵀ`
/// (rank-revealing: singular values below `1e-12 σ1` are dropped).
pub fn factor(delta_a: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let svd = delta_a.clone().svd(true, true);
    let (u, vt) = (svd.u.expect("asked for U"), svd.v_t.expect("asked for Vᵀ"));
    let s1 = svd.singular_values.max();
    let r = svd
        .singular_values
        .iter()
        .filter(|&&v| v > 1e-12 * s1)
        .count();
    let root: Vec<f64> = svd
        .singular_values
        .iter()
        .take(r)
        .map(|v| v.sqrt())
        .collect();
    let d = DMatrix::from_fn(u.nrows(), r, |i, j| u[(i, j)] * root[j]);
    let f = DMatrix::from_fn(r, vt.ncols(), |i, j| root[i] * vt[(i, j)]);
    (d, f)
}

/// (d): the largest `δ` with `A_cl + δ D E F` quadratically stable for all
/// `‖E‖ ≤ 1`, where `D F` factors seed 001's `ΔA` in the scaled coordinates
/// (`T ΔA T⁻¹`, gaps in mm, currents in A), so `E = I` is the seed's matrix.
pub(super) fn structured_bound(
    a_cl: &DMatrix<f64>,
    s: &StateScaling,
    delta_a: &ModuleA,
    radius_tol: f64,
) -> Result<Option<StructuredBound>, LmiError> {
    let (d, f) = factor(&s.system(&dynamic(delta_a)));
    let Ok(radius) = stability_radius(a_cl, &d, &f, radius_tol) else {
        return Ok(None);
    };
    // Feasibility 1 % above the frequency-domain norm, in balanced state
    // coordinates (a similarity: the norm and δ are the same, the Riccati
    // solution better conditioned); minimize γ only if that does not
    // re-check.
    let n = a_cl.nrows();
    let mut t = vec![1.0; n];
    balance_factors(n, |i, j| a_cl[(i, j)], &mut t);
    // A_b = T⁻¹ A T, D_b = T⁻¹ D, F_b = F T.
    let a_b = DMatrix::from_fn(n, n, |i, j| a_cl[(i, j)] * t[j] / t[i]);
    let d_b = DMatrix::from_fn(n, d.ncols(), |i, j| d[(i, j)] / t[i]);
    let f_b = DMatrix::from_fn(f.nrows(), n, |i, j| f[(i, j)] * t[j]);
    let (_, br) = bounded_real(&a_b, &d_b, &f_b, Some(1.01 / radius.lower))?;
    let br = match br {
        Some(b) => Some(b),
        None => bounded_real(a_cl, &d, &f, None)?.1,
    };
    let delta = br.map(|b| 1.0 / b.gamma);
    Ok(Some(StructuredBound {
        delta,
        covers_seed_delta_a: delta.is_some_and(|d| d >= 1.0),
        radius,
    }))
}
