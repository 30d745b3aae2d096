//! Posing the certificate's LMIs with the crate's LMI layer
//! ([`crate::lmi::Problem`]) on the midpoints of the enclosure.
//!
//! On [`Backend::Structured`] the same LMIs are posed as low-rank blocks
//! by `low_rank` instead of through the layer.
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

mod low_rank;

use super::check::Certificate;
use super::enclosure::{Factor, UncertainSystem};
use super::interval::Interval;
use crate::lmi::{Affine, Backend, LmiError, Problem, SolveOptions};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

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
    /// The solver's interior-point iterations.
    pub iterations: u32,
}

/// What one solve is posed on: the midpoints of an enclosure
/// ([`UncertainSystem`]), the decay rate and the targets, in scaled
/// coordinates. It is all [`propose`] reads, so it can be written out
/// (serde) and the same LMIs posed elsewhere (`bench/cvxpy_proof.py`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LmiData {
    /// Midpoints of `[A]` (n×n), `[B]` (n×nw) and `K` (nw×n), rows.
    pub a: Vec<Vec<f64>>,
    pub b: Vec<Vec<f64>>,
    pub k: Vec<Vec<f64>>,
    /// The norm-bounded terms `δ d (fᵀ e or p Δv_j)` at their midpoints.
    pub deltas: Vec<MidDelta>,
    /// `ū_j`, the room of each working chopper.
    pub u_room: Vec<f64>,
    /// The box's scaled half-widths (`None`: unconstrained).
    pub half: Vec<Option<f64>>,
    /// The decay rate `λ` (1/s).
    pub lambda: f64,
    /// The vectors to fit in the ellipsoid with their weights.
    pub targets: Vec<(Vec<f64>, f64)>,
}

/// A [`super::enclosure::Delta`] at its midpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MidDelta {
    pub d: Vec<f64>,
    pub f: MidFactor,
}

/// A [`Factor`] at its midpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MidFactor {
    State(Vec<f64>),
    /// `p Δv_j`: `(j, p)`.
    Input(usize, f64),
}

fn mid_rows(m: &[Vec<Interval>]) -> Vec<Vec<f64>> {
    m.iter().map(|row| mid_vec(row)).collect()
}

fn mid_vec(v: &[Interval]) -> Vec<f64> {
    v.iter().map(|x| x.mid_rad().0).collect()
}

fn dense(rows: &[Vec<f64>], cols: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j])
}

fn column(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_column_slice(v.len(), 1, v)
}

/// The `1 × nw` row `v e_jᵀ`, which picks (and scales) input `j`.
fn input_row(nw: usize, j: usize, v: f64) -> DMatrix<f64> {
    let mut e = DMatrix::zeros(1, nw);
    e[(0, j)] = v;
    e
}

impl LmiData {
    pub fn new(sys: &UncertainSystem, lambda: f64, targets: &Targets) -> Self {
        Self {
            a: mid_rows(&sys.a),
            b: mid_rows(&sys.b),
            k: mid_rows(&sys.k),
            deltas: sys
                .deltas
                .iter()
                .map(|d| MidDelta {
                    d: mid_vec(&d.d),
                    f: match &d.f {
                        Factor::State(f) => MidFactor::State(mid_vec(f)),
                        Factor::Input(j, p) => MidFactor::Input(*j, *p),
                    },
                })
                .collect(),
            u_room: sys.u_room.clone(),
            half: sys.half.clone(),
            lambda,
            targets: targets.vectors.clone(),
        }
    }
}

/// The feedback a certificate is posed for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Feedback {
    /// The law's `K` of the system (`sys.k`): an analysis.
    Law,
    /// Any state feedback whose command on the ellipsoid stays within
    /// `±max_command` (V) per chopper: `Y = K Q` is a variable, and
    /// `[[κ², Y_j], [Y_jᵀ, Q]] ≽ 0` keeps `|K_j e| ≤ κ` there (without it
    /// the problem is unbounded in `Y` and ill-posed). Posed on an
    /// enclosure whose voltage range is the whole `±U_dc`, its optimum
    /// bounds what every such gain can certify on that box (a relaxation of
    /// the synthesis).
    Free { max_command: f64 },
}

/// Solves for a certificate of the law's feedback with decay rate `lambda`.
pub fn propose(
    sys: &UncertainSystem,
    lambda: f64,
    targets: &Targets,
    options: SolveOptions,
) -> Result<Proposal, LmiError> {
    solve(&LmiData::new(sys, lambda, targets), options)
}

/// Poses the LMIs of `data` (see the module documentation) for the law's
/// feedback and solves them.
pub fn solve(data: &LmiData, options: SolveOptions) -> Result<Proposal, LmiError> {
    pose(data, options, Feedback::Law)
}

/// [`solve`] for either feedback.
pub fn pose(
    data: &LmiData,
    options: SolveOptions,
    feedback: Feedback,
) -> Result<Proposal, LmiError> {
    if options.backend == Backend::Structured {
        return low_rank::pose(data, options, feedback);
    }
    let n = data.a.len();
    let nw = data.u_room.len();
    let nd = data.deltas.len();
    let lambda = data.lambda;
    let a = dense(&data.a, n);
    let b = dense(&data.b, nw);
    let mut prob = Problem::with_options(options);
    let q = prob.symmetric(n);
    let z = prob.matrix(nw, n);
    let qe = q.expr();
    let ze = z.expr();
    prob.strict_psd("Q", qe.clone());
    let y = match feedback {
        Feedback::Law => None,
        Feedback::Free { max_command } => {
            let y = prob.matrix(nw, n);
            for j in 0..nw {
                prob.psd(
                    format!("command bound {j}"),
                    Affine::sym_block(
                        Affine::constant(DMatrix::from_element(1, 1, 1.0)),
                        y.expr().lmul(&input_row(nw, j, 1.0 / max_command)),
                        qe.clone(),
                    ),
                    0.0,
                );
            }
            Some(y)
        }
    };
    let kq = match &y {
        Some(y) => y.expr(),
        None => qe.lmul(&dense(&data.k, n)),
    };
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
        for (kk, d) in data.deltas.iter().enumerate() {
            let dv = column(&d.d);
            top = top + Affine::scalar_times(mu[kk], &dv * dv.transpose());
            let row = match &d.f {
                MidFactor::State(f) => qe.lmul(&column(f).transpose()),
                MidFactor::Input(j, p) => s.lmul(&input_row(nw, *j, *p)),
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
    for (s, h) in data.half.iter().enumerate() {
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
        let room = data.u_room[j] * (1.0 - 1e-6);
        let zj = ze.lmul(&input_row(nw, j, 1.0 / room));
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
    for (i, (v, w)) in data.targets.iter().enumerate() {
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
        iterations: sol.iterations,
    })
}
