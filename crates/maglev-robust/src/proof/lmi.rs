//! Posing the certificate's LMIs with the crate's LMI layer
//! ([`crate::lmi::Problem`]) on the midpoints of the enclosure.
//!
//! The solver only proposes `(Q, Z, μ)`; nothing it returns is trusted:
//! [`super::check`] re-derives every condition from the intervals. The LMIs
//! are those of [`super::check`] at the midpoint data, each strict one with
//! the layer's relative margin, plus
//!
//! * `[[t a², e0ᵀ], [e0, Q]] ≽ 0` and `[[t b², g_Sᵀ], [g_S, Q]] ≽ 0`
//!   (fault state, residual and lift), minimizing `t`: at the optimum
//!   `√(e0ᵀQ⁻¹e0) ≤ a √t`, `‖Q^{-1/2} g‖ ≤ b √t`, so the split `a + b Φ = 1`
//!   makes `t < 1` the goal.

use super::check::Certificate;
use super::enclosure::{Factor, UncertainSystem};
use crate::lmi::{Affine, LmiError, Problem, SolveOptions};
use nalgebra::DMatrix;

/// The targets of the objective.
#[derive(Debug, Clone, PartialEq)]
pub struct Targets {
    /// Midpoints of the vectors to fit in the ellipsoid, with their weight
    /// (`a` or `b` above; `None`: the vector is ignored).
    pub vectors: Vec<(Vec<f64>, f64)>,
}

/// The proposed certificate and the optimum `t`.
#[derive(Debug, Clone, PartialEq)]
pub struct Proposal {
    pub cert: Certificate,
    pub t: f64,
    pub status: String,
}

fn mid(m: &[Vec<super::interval::Interval>]) -> DMatrix<f64> {
    let r = m.len();
    let c = if r == 0 { 0 } else { m[0].len() };
    DMatrix::from_fn(r, c, |i, j| m[i][j].mid_rad().0)
}

fn col(v: &[super::interval::Interval]) -> DMatrix<f64> {
    DMatrix::from_fn(v.len(), 1, |i, _| v[i].mid_rad().0)
}

/// Solves for a certificate with decay rate `lambda`.
pub fn propose(
    sys: &UncertainSystem,
    lambda: f64,
    targets: &Targets,
    options: SolveOptions,
) -> Result<Proposal, LmiError> {
    let n = sys.layout.n();
    let nw = sys.layout.nw();
    let nd = sys.deltas.len();
    let a = mid(&sys.a);
    let b = mid(&sys.b);
    let k = mid(&sys.k);
    let mut prob = Problem::with_options(options);
    let q = prob.symmetric(n);
    let z = prob.matrix(nw, n);
    let qe = q.expr();
    let ze = z.expr();
    prob.strict_psd("Q", qe.clone());
    let kq = qe.lmul(&k);
    let mut mus = Vec::new();
    for sigma in 0..1usize << nw {
        let dh = DMatrix::from_fn(nw, nw, |i, j| {
            if i == j && sigma & (1 << i) != 0 {
                1.0
            } else {
                0.0
            }
        });
        let dk = DMatrix::identity(nw, nw) - &dh;
        let s = kq.lmul(&dk) + ze.lmul(&dh);
        let aq = qe.lmul(&a) + s.lmul(&b);
        let mut top = aq.sym() + qe.clone() * (2.0 * lambda);
        let mu: Vec<_> = (0..nd).map(|_| prob.scalar()).collect();
        let mut fq_rows = Vec::with_capacity(nd);
        for (kk, d) in sys.deltas.iter().enumerate() {
            let dv = col(&d.d);
            top = top + Affine::scalar_times(mu[kk], &dv * dv.transpose());
            let row = match &d.f {
                Factor::State(f) => qe.lmul(&col(f).transpose()),
                Factor::Input(j, p) => {
                    let mut e = DMatrix::zeros(1, nw);
                    e[(0, *j)] = *p;
                    s.lmul(&e)
                }
            };
            fq_rows.push(vec![row]);
        }
        let psi = if nd == 0 {
            top
        } else {
            let fq = Affine::block(&fq_rows);
            Affine::sym_block(top, fq.transpose(), -Affine::diagonal(&mu))
        };
        // An absolute margin: in box units Q ≼ 1, and the check needs only
        // round-off-sized strictness.
        prob.nsd(format!("Ψ vertex {sigma}"), psi, 1e-6);
        mus.push(mu);
    }
    for (s, h) in sys.half.iter().enumerate() {
        if let Some(h) = h {
            // A hair inside the box so that the exact check Q_ss ≤ b² holds.
            let b2 = h * h * (1.0 - 1e-6);
            prob.psd(
                format!("Q{s}{s} <= b²"),
                Affine::constant(DMatrix::from_element(1, 1, b2)) - Affine::from(q.entry(s, s)),
                0.0,
            );
        }
    }
    for j in 0..nw {
        // [[1, Z_j/ū_j], [., Q]] ≻ 0 (the check's block divided by ū_j on
        // its first row and column): a margin relative to 1, not to ū².
        let room = sys.u_room[j] * (1.0 - 1e-6);
        let zj = ze.lmul(&{
            let mut e = DMatrix::zeros(1, nw);
            e[(0, j)] = 1.0 / room;
            e
        });
        prob.strict_psd(
            format!("linear region of H{j}"),
            Affine::sym_block(
                Affine::constant(DMatrix::from_element(1, 1, 1.0)),
                zj,
                qe.clone(),
            ),
        );
    }
    let t = prob.scalar();
    prob.psd("t >= 0", Affine::from(t), 0.0);
    for (i, (v, w)) in targets.vectors.iter().enumerate() {
        let g = DMatrix::from_column_slice(n, 1, v);
        prob.psd(
            format!("target {i}"),
            Affine::sym_block(
                Affine::scalar_times(t, DMatrix::from_element(1, 1, w * w)),
                Affine::constant(g.transpose()),
                qe.clone(),
            ),
            0.0,
        );
    }
    prob.minimize(&Affine::from(t));
    let sol = prob.solve()?;
    let qv = sol.sym(&q);
    let zv = sol.mat(&z);
    let cert = Certificate {
        q: (0..n)
            .map(|i| (0..n).map(|j| qv[(i.min(j), i.max(j))]).collect())
            .collect(),
        z: (0..nw)
            .map(|i| (0..n).map(|j| zv[(i, j)]).collect())
            .collect(),
        multipliers: mus
            .iter()
            .map(|mu| mu.iter().map(|&m| sol.scalar(m)).collect())
            .collect(),
        decay_rate: lambda,
    };
    Ok(Proposal {
        cert,
        t: sol.scalar(t),
        status: sol.status.clone(),
    })
}
