//! The largest contractively invariant ellipsoid by Hu & Lin's LMI.

use super::seed::{unit_ball_volume, SaturatedPlant};
use crate::lmi::{Affine, LmiError, MatVar, Problem, Solution, SymVar};
use crate::scaling::StateScaling;
use nalgebra::DMatrix;
use serde::Serialize;

/// The largest contractively invariant ellipsoid found by the Hu–Lin LMI.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InvariantEllipsoid {
    /// The gain (SI): fixed for analysis, designed otherwise.
    pub gain: [f64; 3],
    /// The auxiliary gain `H` (SI) with `|Hx| ≤ u_m` on the ellipsoid.
    pub aux_gain: [f64; 3],
    /// Volume of `{xᵀQ⁻¹x ≤ 1}` in SI units (m · m/s · A).
    pub volume_si: f64,
    /// The same in the scaled coordinates (mm · mm/s · A).
    pub volume_scaled: f64,
    /// Semi-axis extents along Δz (mm), Δż (mm/s), Δi (A): `√Q_kk`.
    pub extent: [f64; 3],
    /// `Q` (rows) in the scaled coordinates it was solved in: the ellipsoid
    /// is `{x_s : x_sᵀ Q⁻¹ x_s ≤ 1}`.
    pub q_scaled: Vec<Vec<f64>>,
    /// Every constraint re-checked in f64.
    pub verified: bool,
    pub solver_status: String,
}

/// Hu–Lin analysis (`k = Some(K)`, SI) or design (`None`) of the largest
/// invariant ellipsoid, solved in the coordinates `s`. `bounds` (SI, one per
/// state, `None` for unbounded) keep the ellipsoid inside `|x_k| ≤ b_k`
/// (`Q_kk ≤ b_k²`, linear in `Q`): without them the design problem is
/// unbounded — the ellipsoid stretches along the stable directions.
pub fn invariant_ellipsoid(
    plant: &SaturatedPlant,
    k: Option<&DMatrix<f64>>,
    s: &StateScaling,
    bounds: &[Option<f64>],
) -> Result<InvariantEllipsoid, LmiError> {
    let (a, b) = (s.system(&plant.a), s.input(&plant.b));
    let n = a.nrows();
    let mut prob = Problem::new();
    let q = prob.symmetric(n);
    let z = prob.matrix(1, n);
    let qe = q.expr();
    // Design: K = H, i.e. Y = Z. Any Y that satisfies the K vertex with the
    // optimal (Q, Z) gives the same ellipsoid, and Y = Z always does, so the
    // optimum is that of a free Y with a well-defined gain (the saturation
    // is then never active on the ellipsoid).
    let y = match k {
        Some(k) => qe.lmul(&s.gain(k)),
        None => z.expr(),
    };
    let lyap = |g: &Affine| qe.lmul(&a).sym() + g.lmul(&b).sym();
    prob.strict_nsd_shaped("(A + BK)Q + Q(A + BK)ᵀ", lyap(&y), &qe);
    prob.strict_nsd_shaped("(A + BH)Q + Q(A + BH)ᵀ", lyap(&z.expr()), &qe);
    let um2 = DMatrix::from_element(1, 1, plant.u_max.v() * plant.u_max.v());
    prob.psd(
        "[[u_m², Z], [Zᵀ, Q]]",
        Affine::sym_block(Affine::constant(um2), z.expr(), qe.clone()),
        0.0,
    );
    for (i, b) in bounds.iter().enumerate() {
        if let Some(b) = b {
            let bs = b * s.diagonal()[i];
            let qii = Affine::from(q.entry(i, i));
            prob.psd(
                format!("Q{i}{i} <= b{i}²"),
                Affine::constant(DMatrix::from_element(1, 1, bs * bs)) - qii,
                0.0,
            );
        }
    }
    let t = prob.det_root("volume", &qe);
    prob.maximize(&Affine::from(t));
    let sol = prob.solve()?;
    Ok(describe(&sol, &q, &z, k, s, n))
}

fn describe(
    sol: &Solution,
    q: &SymVar,
    z: &MatVar,
    k: Option<&DMatrix<f64>>,
    s: &StateScaling,
    n: usize,
) -> InvariantEllipsoid {
    let qv = sol.sym(q);
    let q_inv = qv
        .clone()
        .try_inverse()
        .unwrap_or_else(|| DMatrix::zeros(n, n));
    let h_si = s.gain_to_si(&(sol.mat(z) * &q_inv));
    let h = [h_si[0], h_si[1], h_si[2]];
    let gain = k.map_or(h, |k| [k[0], k[1], k[2]]);
    let det = qv.determinant().max(0.0);
    let volume_scaled = unit_ball_volume(n) * det.sqrt();
    InvariantEllipsoid {
        gain,
        aux_gain: h,
        volume_si: volume_scaled / s.determinant(),
        volume_scaled,
        extent: [qv[(0, 0)].sqrt(), qv[(1, 1)].sqrt(), qv[(2, 2)].sqrt()],
        q_scaled: qv.row_iter().map(|r| r.iter().copied().collect()).collect(),
        verified: sol.verified(),
        solver_status: sol.status.clone(),
    }
}
