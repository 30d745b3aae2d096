//! (b): seed 001's LMI (15) with `D = F = I`, settled by the stability
//! radius when it can be.

use super::report::SeedLmi;
use crate::lmi::{Affine, LmiError, Problem, SolveOptions};
use crate::radius::{stability_radius, StabilityRadius};
use crate::scaling::StateScaling;
use nalgebra::DMatrix;

/// (b): seed 001's LMI (15), `[[PAᵀ + AP + εDDᵀ, (FP)ᵀ], [FP, −εI]] ≺ 0`,
/// with `D = F = I` in SI, posed in scaled coordinates (`D_s = T`,
/// `F_s = T⁻¹`, `P_s = T P T`), `P ≽ I` (it is homogeneous), `ε ≥ 0`.
pub(super) fn seed_lmi_15(
    a_cl: &DMatrix<f64>,
    s: &StateScaling,
    radius_tol: f64,
) -> Result<SeedLmi, LmiError> {
    let n = a_cl.nrows();
    let eye = DMatrix::identity(n, n);
    let (d, f) = s.uncertainty(&eye, &eye);
    let radius = stability_radius(a_cl, &d, &f, radius_tol).ok();
    // (15) with D = F = I is feasible iff ‖(sI − A)⁻¹‖∞ < 1 (bounded-real
    // lemma), i.e. iff the radius exceeds 1: a radius bound below 1 settles
    // it, and the solver is not asked.
    if let Some(r) = radius.filter(|r| r.upper < 1.0) {
        return Ok(SeedLmi {
            feasible: false,
            solver_status: None,
            radius: Some(r),
            reason: infeasible_reason(&r),
        });
    }
    // Otherwise the solver gets to try; only a re-checked point counts.
    let mut prob = Problem::with_options(SolveOptions {
        max_iter: 25,
        ..SolveOptions::default()
    });
    let p = prob.symmetric(n);
    let eps = prob.scalar();
    let pe = p.expr();
    prob.psd("P - I", pe.clone() - Affine::constant(eye.clone()), 0.0);
    prob.psd("ε", Affine::from(eps), 0.0);
    let m = pe.lmul(a_cl).sym() + Affine::scalar_times(eps, &d * d.transpose());
    let lmi = Affine::sym_block(m, pe.rmul(&f.transpose()), -Affine::identity_times(n, eps));
    prob.strict_nsd("LMI (15)", lmi);
    let sol = prob.solve()?;
    let feasible = sol.verified();
    let reason = match (&radius, feasible) {
        (_, true) => "feasible: a verified (P, ε) was found".to_owned(),
        (Some(r), false) if r.upper < 1.0 => infeasible_reason(r),
        (Some(r), false) => format!(
            "no verified solution, though the stability radius is {:.3e}..{:.3e}",
            r.lower, r.upper
        ),
        (None, false) => "infeasible: the closed loop is not Hurwitz".to_owned(),
    };
    Ok(SeedLmi {
        feasible,
        solver_status: Some(sol.status),
        radius,
        reason,
    })
}

fn infeasible_reason(r: &StabilityRadius) -> String {
    format!(
        "infeasible: (15) with D = F = I asks for every ‖ΔA‖ ≤ 1, i.e. a complex \
         stability radius above 1, but the radius of A − αBLK' is at most {:.3e} \
         (‖(jωI − A_cl)⁻¹‖ = {:.3e} at ω = {:.4} rad/s, SI units)",
        r.upper,
        1.0 / r.upper,
        r.frequency
    )
}
