//! The proof check: every condition of a certificate re-derived from the
//! interval enclosure and verified in f64 with derived error bounds.
//!
//! A [`Certificate`] is `(Q, Z, μ, λ)` in scaled coordinates, with the box of
//! its [`UncertainSystem`]. The check proves
//!
//! 1. `Q ≻ 0`;
//! 2. for every saturation vertex `σ ⊂ working` (`Δv_j = K_j e` or `H_j e`,
//!    `H = Z Q⁻¹`) and every `A ∈ [A]`, `B ∈ [B]`, `d_k ∈ [d_k]`,
//!    `f_k ∈ [f_k]`:
//!    `Ψ_σ = [[A Q + Q Aᵀ + B S_σ + S_σᵀ Bᵀ + 2λQ + Σ μ_k d_k d_kᵀ, (F_σ Q)ᵀ],
//!    [F_σ Q, −diag μ]] ≺ 0`, `S_σ = D_σ K Q + D_σ⁻ Z`. By the Schur
//!    complement and `2δ dᵀy fᵀQ… ≤ μ (dᵀy)² + μ⁻¹ (fᵀQ…)²`, this is the
//!    Lyapunov inequality `V̇ ≤ −2λV` (`V = eᵀQ⁻¹e`) for every `|δ_k| ≤ 1`
//!    and every convex combination of the vertices, i.e. for the enclosure
//!    of the real loop on the box, saturation included;
//! 3. the ellipsoid `{eᵀQ⁻¹e ≤ 1}` lies in the box (`Q_ss ≤ b_s²`) and in
//!    the linear region of `H` (`[[ū_j², Z_j], [Z_jᵀ, Q]] ≻ 0`, so
//!    `|H_j e| ≤ ū_j`, which Hu–Lin's `sat(u* + K e) − u* ∈ co{K e, H e}`
//!    needs);
//! 4. the bounds `√(e0ᵀQ⁻¹e0) ≤ β0` of the fault-instant state, `β_r` of the
//!    residual and `β_w` of the failed lift, each by a positive-definite
//!    block `[[β², gᵀ], [g, Q]] ≻ 0` over the interval vector `g`.
//!
//! Every matrix is formed in outward-rounded interval arithmetic from f64
//! certificate entries and interval data, and proven definite by
//! [`super::spd::is_spd`] (a floating-point Cholesky with Rump's shift).

use super::enclosure::{izeros, Factor, IMat, UncertainSystem};
use super::interval::Interval;
use super::spd::{is_spd, is_spd_point};
use super::transient::{phi_bound, Window};
use serde::{Deserialize, Serialize};

/// The certificate of one case (scaled coordinates of its layout).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// `Q` (rows), the ellipsoid `{e_sᵀ Q⁻¹ e_s ≤ 1}`.
    pub q: Vec<Vec<f64>>,
    /// `Z = H Q` (rows: working magnets).
    pub z: Vec<Vec<f64>>,
    /// S-procedure multipliers `μ_k`, one row per saturation vertex.
    pub multipliers: Vec<Vec<f64>>,
    /// The decay rate `λ` of `V̇ ≤ −2λV` (1/s).
    pub decay_rate: f64,
}

/// What the check established.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    pub q_positive: bool,
    /// The first saturation vertex (bit set: `H` row) whose LMI was not
    /// proven, if any.
    pub failed_vertex: Option<usize>,
    pub in_box: bool,
    pub in_linear_region: bool,
    /// Upper bound of `√(e0ᵀQ⁻¹e0)` for the fault-instant state.
    pub fault_level: f64,
    /// Upper bound of `‖Q^{-1/2} r‖` for the residual `f(x*)`.
    pub residual_level: f64,
    /// Upper bound of `max_S ‖Q^{-1/2} G_w F0_S‖`.
    pub lift_level: f64,
    /// `Φ` of the window (s).
    pub window_integral: f64,
    /// `max(β0, β_r/λ) + β_w Φ`: the bound on `√V` along the trajectory.
    pub bound: f64,
}

impl CheckReport {
    /// The LMIs and set conditions hold (the ellipsoid is a certified
    /// contractive set).
    pub fn set_certified(&self) -> bool {
        self.q_positive && self.failed_vertex.is_none() && self.in_box && self.in_linear_region
    }

    /// The fault transient stays in the certified set.
    pub fn proven(&self) -> bool {
        self.set_certified() && self.bound < 1.0
    }
}

fn pt(x: f64) -> Interval {
    Interval::point(x)
}

/// `[X] · Q` for an interval `X` (r×n) and a point `Q` (n×m).
pub(crate) fn imul_point(x: &IMat, q: &[Vec<f64>]) -> IMat {
    let (r, n) = (x.len(), q.len());
    let m = if n == 0 { 0 } else { q[0].len() };
    let mut out = izeros(r, m);
    for i in 0..r {
        for k in 0..n {
            let xik = x[i][k];
            if xik.lo == 0.0 && xik.hi == 0.0 {
                continue;
            }
            for j in 0..m {
                if q[k][j] != 0.0 {
                    out[i][j] = out[i][j] + xik * q[k][j];
                }
            }
        }
    }
    out
}

/// The saturation-vertex feedback rows `S_σ` (nw × n): `K_j Q` or `Z_j`.
fn s_sigma(sys: &UncertainSystem, kq: &IMat, z: &[Vec<f64>], sigma: usize) -> IMat {
    (0..sys.layout.nw())
        .map(|j| {
            if sigma & (1 << j) != 0 {
                z[j].iter().map(|&v| pt(v)).collect()
            } else {
                kq[j].clone()
            }
        })
        .collect()
}

/// `−Ψ_σ` as an interval matrix.
#[allow(clippy::needless_range_loop)]
pub fn neg_psi(sys: &UncertainSystem, cert: &Certificate, sigma: usize) -> IMat {
    let n = sys.layout.n();
    let q = &cert.q;
    let mu = &cert.multipliers[sigma];
    let kq = imul_point(&sys.k, q);
    let s = s_sigma(sys, &kq, &cert.z, sigma);
    let mut aq = imul_point(&sys.a, q);
    // + B S_σ (B is interval, S_σ interval).
    for i in 0..n {
        for (j, srow) in s.iter().enumerate() {
            let bij = sys.b[i][j];
            if bij.lo == 0.0 && bij.hi == 0.0 {
                continue;
            }
            for c in 0..n {
                aq[i][c] = aq[i][c] + bij * srow[c];
            }
        }
    }
    let nd = sys.deltas.len();
    let mut m = izeros(n + nd, n + nd);
    let two_lambda = pt(2.0) * pt(cert.decay_rate);
    for i in 0..n {
        for j in 0..n {
            let mut v = aq[i][j] + aq[j][i] + two_lambda * q[i][j];
            for (k, d) in sys.deltas.iter().enumerate() {
                if (d.d[i].lo != 0.0 || d.d[i].hi != 0.0) && (d.d[j].lo != 0.0 || d.d[j].hi != 0.0)
                {
                    v = v + pt(mu[k]) * (d.d[i] * d.d[j]);
                }
            }
            m[i][j] = -v;
        }
    }
    for (k, d) in sys.deltas.iter().enumerate() {
        let row: Vec<Interval> = match &d.f {
            Factor::State(f) => (0..n)
                .map(|c| {
                    let mut acc = pt(0.0);
                    for (r, fr) in f.iter().enumerate() {
                        if (fr.lo != 0.0 || fr.hi != 0.0) && q[r][c] != 0.0 {
                            acc = acc + *fr * q[r][c];
                        }
                    }
                    acc
                })
                .collect(),
            Factor::Input(j, p) => s[*j].iter().map(|v| *v * *p).collect(),
        };
        for c in 0..n {
            m[n + k][c] = -row[c];
            m[c][n + k] = -row[c];
        }
        m[n + k][n + k] = pt(mu[k]);
    }
    m
}

/// The smallest `β` (from an f64 estimate, raised until proven) with
/// `[[β², gᵀ], [g, Q]] ≻ 0` for every `g ∈ [g]`, i.e. `gᵀQ⁻¹g < β²`.
/// `None` when no `β` below 1e150 is proven.
pub fn level(q: &[Vec<f64>], g: &[Interval]) -> Option<f64> {
    let n = q.len();
    // Estimate gᵀQ⁻¹g at the midpoint (and the radius' worst case).
    let qm = nalgebra::DMatrix::from_fn(n, n, |i, j| q[i][j]);
    let chol = qm.cholesky()?;
    let mid = nalgebra::DVector::from_fn(n, |i, _| g[i].mid_rad().0);
    let rad = nalgebra::DVector::from_fn(n, |i, _| g[i].mid_rad().1);
    let x = chol.solve(&mid);
    let est = mid.dot(&x).max(0.0).sqrt() + {
        let xr = chol.solve(&rad);
        rad.dot(&xr).max(0.0).sqrt()
    };
    let mut beta = (est * (1.0 + 1e-9)).max(1e-150);
    for _ in 0..60 {
        let b2 = Interval::point(beta).sqr().lo;
        let mut m = izeros(n + 1, n + 1);
        m[0][0] = pt(b2);
        for i in 0..n {
            m[0][1 + i] = g[i];
            m[1 + i][0] = g[i];
            for j in 0..n {
                m[1 + i][1 + j] = pt(q[i][j]);
            }
        }
        if is_spd(&m).proven {
            return Some(beta);
        }
        beta *= 1.5;
        if beta > 1e150 {
            break;
        }
    }
    None
}

/// A parallelotope `c + Σ_k ρ_k m_k`, `|ρ_k| ≤ radius_k`, with interval
/// centre `c` and columns `m_k`: the set of the validated transient as it
/// is carried (Lohner's `x̂ + A r`), not re-boxed.
#[derive(Debug, Clone, PartialEq)]
pub struct Parallelotope {
    pub centre: Vec<Interval>,
    /// `(radius_k, m_k)`.
    pub columns: Vec<(f64, Vec<Interval>)>,
}

/// An upper bound of `√(gᵀQ⁻¹g)` over the parallelotope `p`, by the
/// triangle inequality `‖c + Σ ρ_k m_k‖ ≤ ‖c‖ + Σ |ρ_k| ‖m_k‖` in the norm
/// of `Q⁻¹`, each term a [`level`]. Where the set is thin along a direction
/// in which the ellipsoid is thin too, but its box is not (a box of a
/// rotated set is as wide as the set's projection on every axis), this is
/// far below the box's level.
pub fn parallelotope_level(q: &[Vec<f64>], p: &Parallelotope) -> Option<f64> {
    let mut acc = pt(level(q, &p.centre)?);
    for (radius, m) in &p.columns {
        if *radius > 0.0 {
            acc = acc + pt(level(q, m)?) * *radius;
        }
    }
    Some(acc.hi)
}

/// Data of the fault transient the check needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Transient {
    /// `T(x_fault − x*)` (interval, scaled).
    pub fault_state: Vec<Interval>,
    /// A parallelotope that holds the same state (same coordinates), if
    /// known: the fault state's level is the smaller of the two bounds.
    pub fault_set: Option<Parallelotope>,
    /// The failed magnets' lift at the fault instant `F0` (N), in the order
    /// of `G_w`'s columns.
    pub lift: Vec<Interval>,
    pub window: Window,
}

/// The transient's part of a check: `√V` bounds of the fault-instant state,
/// of the residual and of the failed lift, and the bound
/// `max(β0, β_r/λ) + β_w Φ` on `√V` along the trajectory. Cheap (three
/// small Cholesky tests per level), so that the validated integration of
/// the transient can ask it at every probe; [`check`] adds the LMIs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    pub fault: f64,
    pub residual: f64,
    pub lift: f64,
    pub bound: f64,
}

/// [`Levels`] of `tr` under the certificate (∞ where no bound is proven).
pub fn transient_levels(sys: &UncertainSystem, cert: &Certificate, tr: &Transient) -> Levels {
    let q = &cert.q;
    let n = sys.layout.n();
    let boxed = level(q, &tr.fault_state).unwrap_or(f64::INFINITY);
    let fault = match &tr.fault_set {
        Some(p) => parallelotope_level(q, p).map_or(boxed, |l| l.min(boxed)),
        None => boxed,
    };
    let residual = level(q, &sys.residual).unwrap_or(f64::INFINITY);
    let m = tr.lift.len();
    let lift = if matches!(tr.window, Window::None) || m == 0 {
        0.0
    } else {
        (1..1usize << m)
            .map(|subset| {
                let g: Vec<Interval> = (0..n)
                    .map(|i| {
                        let mut acc = pt(0.0);
                        for k in 0..m {
                            if subset & (1 << k) != 0 {
                                acc = acc + sys.g_w[i][k] * tr.lift[k];
                            }
                        }
                        acc
                    })
                    .collect();
                level(q, &g).unwrap_or(f64::INFINITY)
            })
            .fold(0.0, f64::max)
    };
    let lam = cert.decay_rate;
    let drift = (residual / lam).next_up();
    let lifted = (lift * phi_bound(tr.window, lam)).next_up();
    let mut bound = (fault.max(drift) + lifted).next_up();
    if !bound.is_finite() {
        bound = f64::INFINITY;
    }
    Levels {
        fault,
        residual,
        lift,
        bound,
    }
}

/// Runs every check of the certificate.
pub fn check(sys: &UncertainSystem, cert: &Certificate, tr: &Transient) -> CheckReport {
    let n = sys.layout.n();
    let nw = sys.layout.nw();
    let mut rep = CheckReport {
        q_positive: false,
        failed_vertex: None,
        in_box: false,
        in_linear_region: false,
        fault_level: f64::INFINITY,
        residual_level: f64::INFINITY,
        lift_level: f64::INFINITY,
        window_integral: phi_bound(tr.window, cert.decay_rate),
        bound: f64::INFINITY,
    };
    let q = &cert.q;
    let shapes_ok = q.len() == n
        && q.iter().all(|r| r.len() == n)
        && cert.z.len() == nw
        && cert.z.iter().all(|r| r.len() == n)
        && cert.multipliers.len() == 1 << nw
        && cert.multipliers.iter().all(|m| m.len() == sys.deltas.len())
        && cert.decay_rate > 0.0
        && cert.decay_rate.is_finite();
    // Q must be exactly symmetric: the check reads both triangles.
    if !shapes_ok || (0..n).any(|i| (0..n).any(|j| q[i][j] != q[j][i])) {
        return rep;
    }
    rep.q_positive = is_spd_point(q);
    if !rep.q_positive {
        return rep;
    }
    rep.failed_vertex = (0..1usize << nw).find(|&s| !is_spd(&neg_psi(sys, cert, s)).proven);
    rep.in_box = sys.half.iter().enumerate().all(|(s, h)| match h {
        Some(b) => q[s][s] <= Interval::point(*b).sqr().lo,
        None => true,
    });
    rep.in_linear_region = (0..nw).all(|j| {
        let room2 = Interval::point(sys.u_room[j]).sqr().lo;
        let mut m = izeros(n + 1, n + 1);
        m[0][0] = pt(room2);
        for i in 0..n {
            m[0][1 + i] = pt(cert.z[j][i]);
            m[1 + i][0] = pt(cert.z[j][i]);
            for k in 0..n {
                m[1 + i][1 + k] = pt(q[i][k]);
            }
        }
        sys.u_room[j] > 0.0 && is_spd(&m).proven
    });
    let levels = transient_levels(sys, cert, tr);
    rep.fault_level = levels.fault;
    rep.residual_level = levels.residual;
    rep.lift_level = levels.lift;
    rep.bound = levels.bound;
    rep
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A segment along (1, 1) in an ellipse thin across it: the box of the
    /// segment reaches far outside the ellipse, the segment does not, and
    /// the parallelotope's bound holds at its points.
    #[test]
    fn the_level_of_a_thin_rotated_set_is_below_its_box() {
        // Q = R diag(1, 1e-6) Rᵀ, R the rotation by 45°.
        let (a, b) = (0.5 * (1.0 + 1e-6), 0.5 * (1.0 - 1e-6));
        let q = vec![vec![a, b], vec![b, a]];
        let p = Parallelotope {
            centre: vec![pt(0.1), pt(0.1)],
            columns: vec![
                (0.5, vec![pt(0.5), pt(0.5)]),
                (0.0, vec![pt(0.5), pt(-0.5)]),
            ],
        };
        let box_ = [Interval::new(-0.15, 0.35), Interval::new(-0.15, 0.35)];
        let boxed = level(&q, &box_).unwrap();
        let set = parallelotope_level(&q, &p).unwrap();
        assert!(boxed > 100.0, "{boxed}");
        assert!(set < 0.5, "{set}");
        let qm = nalgebra::Matrix2::new(a, b, b, a).try_inverse().unwrap();
        for k in 0..=20 {
            let r = -0.5 + k as f64 / 20.0;
            let g = nalgebra::Vector2::new(0.1 + 0.5 * r, 0.1 + 0.5 * r);
            assert!((g.transpose() * qm * g)[0].sqrt() <= set);
        }
    }
}
