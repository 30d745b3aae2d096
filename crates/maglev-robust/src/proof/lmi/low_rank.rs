//! The certificate LMIs of [`super`] as low-rank blocks for
//! [`crate::sdp::structured`] ([`Backend::Structured`](crate::lmi::Backend)).
//!
//! Every constraint is the one [`super::pose`] hands the LMI layer,
//! with the same margins, each block divided by its largest data matrix as
//! the layer's dense backend does. What changes is the form of the data:
//! the vertex block `Ψ_σ` (size `n + n_δ`) is written as
//! `sym(L Q Eᵀ) + sym(E_Z Z Eᵀ) + Σ_k μ_k (d̂_k d̂_kᵀ − e_{n+k} e_{n+k}ᵀ)`
//! with `E = [I; 0]` and
//!
//! * `L = [A + B(I − D_σ)K + λI; F_Q]`, `F_Q`'s row `k` being `f_kᵀ` for a
//!   state factor and `p (1 − σ_j) K_j` for an input factor `p Δv_j`;
//! * `E_Z = [B D_σ; F_Z]`, `F_Z`'s row `k` being `p σ_j e_jᵀ` for an input
//!   factor (zero for a state factor);
//!
//! so every `Q_ab` is two outer products of a column of `L` with a unit
//! vector, every `Z_jl` one of a column of `E_Z`, every `μ_k` two rank-one
//! terms. With the free feedback (`Y = K Q`), `L = [A + λI; F_Q]` keeps only
//! the state factors and `Y` enters like `Z` through
//! `E_Y = [B(I − D_σ); F_Y]`, `F_Y`'s row `k` being `p (1 − σ_j) e_jᵀ`.
//!
//! The multipliers of a vertex appear in its block alone, and the
//! structured method eliminates them block by block: its one dense
//! factorization is over `Q`, `Z` (and `Y`) and `t`.

use super::{Feedback, LmiData, MidFactor, Proposal};
use crate::lmi::{LmiError, SolveOptions, RELATIVE_MARGIN};
use crate::proof::check::Certificate;
use crate::sdp::structured::{LowRankBlock, StructuredSdp, Term};
use crate::sdp::Settings;
use nalgebra::{DMatrix, DVector};

/// Where each decision variable sits in `y`.
struct Layout {
    n: usize,
    nw: usize,
    nd: usize,
    /// `Y`'s first index (free feedback only).
    y: Option<usize>,
    /// The first multiplier.
    mu: usize,
    t: usize,
}

impl Layout {
    fn new(n: usize, nw: usize, nd: usize, free: bool) -> Self {
        let z = n * (n + 1) / 2;
        let y = free.then_some(z + nw * n);
        let mu = z + nw * n * if free { 2 } else { 1 };
        Self {
            n,
            nw,
            nd,
            y,
            mu,
            t: mu + (nd << nw),
        }
    }

    /// `Q_ab`, `a ≤ b`, column by column of the upper triangle.
    fn q(&self, a: usize, b: usize) -> usize {
        let (a, b) = (a.min(b), a.max(b));
        b * (b + 1) / 2 + a
    }

    fn z(&self, j: usize, l: usize) -> usize {
        self.n * (self.n + 1) / 2 + j * self.n + l
    }

    fn mu(&self, sigma: usize, k: usize) -> usize {
        self.mu + sigma * self.nd + k
    }

    fn len(&self) -> usize {
        self.t + 1
    }

    /// `Q`'s terms in a block where `Q` sits at rows and columns
    /// `offset..offset + n`, times `coef` (`−1` where the block's slack
    /// holds `+Q`, as `S = C − Σ y_i A_i`).
    fn q_terms(&self, offset: usize, coef: f64) -> Vec<(usize, Vec<Term>)> {
        let mut out = Vec::with_capacity(self.n * (self.n + 1) / 2);
        for b in 0..self.n {
            for a in 0..=b {
                let c = if a == b { 0.5 * coef } else { coef };
                let t = Term {
                    coef: c,
                    p: offset + a,
                    q: offset + b,
                };
                out.push((self.q(a, b), vec![t]));
            }
        }
        out
    }
}

fn rows(m: &[Vec<f64>], cols: usize) -> DMatrix<f64> {
    DMatrix::from_fn(m.len(), cols, |i, j| m[i][j])
}

/// `[[corner + κ(y), gᵀ + r(y)], [g + r(y)ᵀ, Q]] − margin·I ≽ 0`: the
/// constant border `g` (`border`), the corner's terms `κ` (`first`) and the
/// first row's `r` given as `(i, coef, l)`, `coef · y_i` at column `1 + l`.
/// The linear-region, command-bound and target blocks are all of this form.
fn bordered(
    lay: &Layout,
    corner: f64,
    border: &[f64],
    first: Vec<(usize, Vec<Term>)>,
    row: impl Iterator<Item = (usize, f64, usize)>,
    margin: f64,
) -> LowRankBlock {
    let n = lay.n;
    let mut c = DMatrix::identity(n + 1, n + 1) * -margin;
    c[(0, 0)] += corner;
    for (l, &g) in border.iter().enumerate() {
        c[(0, 1 + l)] = g;
        c[(1 + l, 0)] = g;
    }
    let mut a = first;
    a.extend(row.map(|(i, coef, l)| {
        (
            i,
            vec![Term {
                coef: -coef,
                p: 0,
                q: 1 + l,
            }],
        )
    }));
    a.extend(lay.q_terms(1, -1.0));
    LowRankBlock {
        c,
        vectors: DMatrix::zeros(n + 1, 0),
        a,
    }
}

/// The vertex block `−Ψ_σ − 10⁻⁶ I ≽ 0`.
fn vertex(data: &LmiData, lay: &Layout, sigma: usize, free: bool) -> LowRankBlock {
    let (n, nw, nd) = (lay.n, lay.nw, lay.nd);
    let k = n + nd;
    let a = rows(&data.a, n);
    let b = rows(&data.b, nw);
    let gain = rows(&data.k, n);
    let hit = |j: usize| sigma & (1 << j) != 0;
    let dh = DMatrix::from_fn(nw, nw, |i, j| if i == j && hit(i) { 1.0 } else { 0.0 });
    let dk = DMatrix::identity(nw, nw) - &dh;
    // Dictionary columns after the k unit vectors: L, E_Z, [E_Y], d̂.
    let n_e = if free { 2 * nw } else { nw };
    let mut v = DMatrix::zeros(k, n + n_e + nd);
    let mut top = a + DMatrix::identity(n, n) * data.lambda;
    if !free {
        top += &b * &dk * &gain;
    }
    v.view_mut((0, 0), (n, n)).copy_from(&top);
    v.view_mut((0, n), (n, nw)).copy_from(&(&b * &dh));
    if free {
        v.view_mut((0, n + nw), (n, nw)).copy_from(&(&b * &dk));
    }
    for (r, d) in data.deltas.iter().enumerate() {
        match &d.f {
            MidFactor::State(f) => {
                for (l, &fl) in f.iter().enumerate() {
                    v[(n + r, l)] = fl;
                }
            }
            MidFactor::Input(j, p) => {
                let kept = if hit(*j) { 0.0 } else { *p };
                if free {
                    v[(n + r, n + nw + j)] = kept;
                } else {
                    for l in 0..n {
                        v[(n + r, l)] = kept * gain[(*j, l)];
                    }
                }
                v[(n + r, n + j)] = if hit(*j) { *p } else { 0.0 };
            }
        }
        for (i, &di) in d.d.iter().enumerate() {
            v[(i, n + n_e + r)] = di;
        }
    }
    // Dictionary indices: unit vector s is s, column c of v is k + c.
    let (l_col, z_col, d_col) = (|a: usize| k + a, |j: usize| k + n + j, |r| k + n + n_e + r);
    let mut terms = Vec::with_capacity(n * (n + 1) / 2 + n_e * n + nd);
    for bb in 0..n {
        for aa in 0..=bb {
            let mut t = vec![Term {
                coef: 1.0,
                p: l_col(aa),
                q: bb,
            }];
            if aa != bb {
                t.push(Term {
                    coef: 1.0,
                    p: l_col(bb),
                    q: aa,
                });
            }
            terms.push((lay.q(aa, bb), t));
        }
    }
    for j in 0..nw {
        for l in 0..n {
            let one = |col| {
                vec![Term {
                    coef: 1.0,
                    p: col,
                    q: l,
                }]
            };
            terms.push((lay.z(j, l), one(z_col(j))));
            if let Some(y0) = lay.y {
                terms.push((y0 + j * n + l, one(z_col(nw + j))));
            }
        }
    }
    for r in 0..nd {
        terms.push((
            lay.mu(sigma, r),
            vec![
                Term {
                    coef: 0.5,
                    p: d_col(r),
                    q: d_col(r),
                },
                Term {
                    coef: -0.5,
                    p: n + r,
                    q: n + r,
                },
            ],
        ));
    }
    LowRankBlock {
        c: DMatrix::identity(k, k) * -1e-6,
        vectors: v,
        a: terms,
    }
}

/// Every block of the certificate LMIs, in [`super::pose`]'s order.
fn blocks(data: &LmiData, lay: &Layout, feedback: Feedback) -> Vec<LowRankBlock> {
    let (n, nw) = (lay.n, lay.nw);
    let mut out = Vec::new();
    // Q ≻ 0 with the layer's margin: its data's scale is ‖e_a e_bᵀ + e_b e_aᵀ‖.
    let q_scale = if n > 1 { std::f64::consts::SQRT_2 } else { 1.0 };
    out.push(LowRankBlock {
        c: DMatrix::identity(n, n) * -(RELATIVE_MARGIN * q_scale),
        vectors: DMatrix::zeros(n, 0),
        a: lay.q_terms(0, -1.0),
    });
    if let Feedback::Free { max_command } = feedback {
        let y0 = lay.y.expect("the free feedback has Y");
        for j in 0..nw {
            let row = (0..n).map(|l| (y0 + j * n + l, 1.0 / max_command, l));
            out.push(bordered(lay, 1.0, &[], Vec::new(), row, 0.0));
        }
    }
    for sigma in 0..1usize << nw {
        out.push(vertex(
            data,
            lay,
            sigma,
            matches!(feedback, Feedback::Free { .. }),
        ));
    }
    for (s, h) in data.half.iter().enumerate() {
        if let Some(h) = h {
            out.push(LowRankBlock {
                c: DMatrix::from_element(1, 1, h * h * (1.0 - 1e-6)),
                vectors: DMatrix::zeros(1, 0),
                a: vec![(
                    lay.q(s, s),
                    vec![Term {
                        coef: 0.5,
                        p: 0,
                        q: 0,
                    }],
                )],
            });
        }
    }
    for j in 0..nw {
        let room = data.u_room[j] * (1.0 - 1e-6);
        let row = (0..n).map(|l| (lay.z(j, l), 1.0 / room, l));
        out.push(bordered(lay, 1.0, &[], Vec::new(), row, RELATIVE_MARGIN));
    }
    let t_term = |w2: f64| {
        vec![(
            lay.t,
            vec![Term {
                coef: -0.5 * w2,
                p: 0,
                q: 0,
            }],
        )]
    };
    out.push(LowRankBlock {
        c: DMatrix::zeros(1, 1),
        vectors: DMatrix::zeros(1, 0),
        a: t_term(1.0),
    });
    for (g, w) in &data.targets {
        out.push(bordered(
            lay,
            0.0,
            g,
            t_term(w * w),
            std::iter::empty(),
            0.0,
        ));
    }
    out.into_iter().map(LowRankBlock::normalized).collect()
}

/// [`super::pose`] on the structured method.
pub(super) fn pose(
    data: &LmiData,
    options: SolveOptions,
    feedback: Feedback,
) -> Result<Proposal, LmiError> {
    let (n, nw, nd) = (data.a.len(), data.u_room.len(), data.deltas.len());
    let lay = Layout::new(n, nw, nd, matches!(feedback, Feedback::Free { .. }));
    let mut b = DVector::zeros(lay.len());
    b[lay.t] = -1.0;
    let sdp = StructuredSdp::new(&blocks(data, &lay, feedback), b);
    let out = sdp.solve(&Settings {
        max_iter: options.max_iter,
        tol: options.tol,
    });
    let y = &out.y;
    let cert = Certificate {
        q: (0..n)
            .map(|i| (0..n).map(|j| y[lay.q(i, j)]).collect())
            .collect(),
        z: (0..nw)
            .map(|j| (0..n).map(|l| y[lay.z(j, l)]).collect())
            .collect(),
        multipliers: (0..1usize << nw)
            .map(|s| (0..nd).map(|r| y[lay.mu(s, r)]).collect())
            .collect(),
        decay_rate: data.lambda,
    };
    Ok(Proposal {
        cert,
        t: y[lay.t],
        status: out.status.name().to_owned(),
        iterations: out.iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::super::{pose as pose_lmi, MidDelta};
    use super::*;
    use crate::lmi::Backend;

    /// A 3-state loop with two inputs, a state and an input uncertainty,
    /// a box on two states and two targets: every kind of block.
    fn data() -> LmiData {
        LmiData {
            a: vec![
                vec![0.0, 1.0, 0.0],
                vec![2.0, -0.5, 1.0],
                vec![0.0, 0.3, -4.0],
            ],
            b: vec![vec![0.0, 0.0], vec![1.0, 0.5], vec![0.2, 1.0]],
            k: vec![vec![-6.0, -3.0, -0.2], vec![-1.0, -0.5, -0.8]],
            deltas: vec![
                MidDelta {
                    d: vec![0.0, 0.3, 0.0],
                    f: MidFactor::State(vec![0.5, 0.0, 0.1]),
                },
                MidDelta {
                    d: vec![0.0, 0.0, 0.2],
                    f: MidFactor::Input(1, 0.4),
                },
            ],
            u_room: vec![8.0, 5.0],
            half: vec![Some(1.0), None, Some(2.0)],
            lambda: 0.2,
            targets: vec![(vec![0.2, 0.1, -0.1], 1.0), (vec![0.0, 0.05, 0.1], 0.5)],
        }
    }

    fn with(backend: Backend) -> SolveOptions {
        SolveOptions {
            backend,
            ..SolveOptions::default()
        }
    }

    /// Posed both ways, the certificate LMIs have one optimum: clarabel
    /// through the layer and the structured method agree on `t` to 1e-5
    /// relative (both solve to 1e-8 on data normalized to order 1), for
    /// either feedback and a decay rate that makes the vertex blocks bind
    /// differently. (`Q` itself is not unique at the optimum: only `t` is
    /// compared.)
    #[test]
    fn the_structured_posing_has_the_layers_optimum() {
        let mut data = data();
        for lambda in [0.2, 1.0] {
            data.lambda = lambda;
            for feedback in [Feedback::Law, Feedback::Free { max_command: 20.0 }] {
                let at = format!("λ = {lambda}, {feedback:?}");
                let want = pose_lmi(&data, with(Backend::Clarabel), feedback).unwrap();
                let got = pose_lmi(&data, with(Backend::Structured), feedback).unwrap();
                assert_eq!(want.status, "Solved", "{at}");
                assert_eq!(got.status, "Solved", "{at}");
                assert!(want.t > 1e-3, "{at}: t = {}", want.t);
                let rel = (got.t - want.t).abs() / want.t;
                assert!(rel < 1e-5, "{at}: t {} vs {}", got.t, want.t);
            }
        }
    }

    /// An unstabilizable loop (a mode at +3/s no input reaches, decay asked
    /// on top): no `Q` exists, and the structured method says so instead
    /// of running to its iteration limit.
    #[test]
    fn an_infeasible_certificate_is_reported_infeasible() {
        let mut data = data();
        data.a[0] = vec![3.0, 0.0, 0.0];
        data.b[0] = vec![0.0, 0.0];
        for row in &mut data.a[1..] {
            row[0] = 0.0;
        }
        let got = pose_lmi(&data, with(Backend::Structured), Feedback::Law).unwrap();
        assert_eq!(got.status, "PrimalInfeasible");
        let clarabel = pose_lmi(&data, with(Backend::Clarabel), Feedback::Law).unwrap();
        assert!(
            clarabel.status.contains("Infeasible"),
            "{}",
            clarabel.status
        );
    }
}
