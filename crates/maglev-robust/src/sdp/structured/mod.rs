//! The interior-point method of [`super`] for blocks whose data matrices
//! are short sums of symmetric outer products of a few vectors,
//! `A_i = Σ_t c_t (v_p v_qᵀ + v_q v_pᵀ)`, with the variables that appear in
//! one block only eliminated block by block from the Schur complement.
//!
//! The certificate LMIs of [`crate::proof`] are of this kind. Their vertex
//! block `Ψ_σ` (size `n + n_δ`) is `sym(L Q Eᵀ) + sym(E_Z Z Eᵀ) +
//! Σ_k μ_k (d_k d_kᵀ − e_k e_kᵀ)`: every `Q_ab` is two outer products of a
//! column of `L` and a unit vector, every multiplier two rank-one terms. Each
//! block has a dictionary `V`, its `n` unit vectors and the columns of
//! [`LowRankBlock::vectors`], and with `Ŵ = Vᵀ W V` the Schur complement's
//! entries are
//!
//! `⟨A_i, W A_j W⟩ = Σ_t Σ_s 2 c_t c_s (Ŵ_pp' Ŵ_qq' + Ŵ_pq' Ŵ_qp')`,
//!
//! `O(n²|V|)` work per block where the dense form's Kronecker products cost
//! `O(n⁴ m)`. The multipliers of one vertex appear in its block alone: they
//! are eliminated per block (an arrow-shaped Schur complement), so the one
//! dense factorization is over the shared variables (`Q`, `Z`, `t`).
//!
//! ```
//! use maglev_robust::sdp::structured::{LowRankBlock, StructuredSdp, Term};
//! use maglev_robust::sdp::{Settings, Status};
//! use nalgebra::{DMatrix, DVector};
//! // λmax(M) = min t s.t. t I − M ≽ 0: S = −M − t(−I), and −I is
//! // −½ Σ_k (e_k e_kᵀ + e_k e_kᵀ) in the unit-vector dictionary.
//! let m = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
//! let identity: Vec<Term> = (0..2).map(|k| Term { coef: -0.5, p: k, q: k }).collect();
//! let block = LowRankBlock { c: -m, vectors: DMatrix::zeros(2, 0), a: vec![(0, identity)] };
//! let out = StructuredSdp::new(&[block], DVector::from_element(1, -1.0)).solve(&Settings::default());
//! assert_eq!(out.status, Status::Solved);
//! assert!((out.y[0] - 3.0).abs() < 1e-7);
//! ```

mod prepared;

use super::arrow::Arrow;
use super::{
    iterate, start_scales, Blocks, Direction, HasScalings, Outcome, Progress, Scaling, Settings,
    Status,
};
use nalgebra::{DMatrix, DVector};
use prepared::Prepared;

/// `coef (v_p v_qᵀ + v_q v_pᵀ)` for the dictionary vectors `v_p`, `v_q`
/// of a block (`p = q` gives `2 coef v_p v_pᵀ`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    pub coef: f64,
    pub p: usize,
    pub q: usize,
}

/// One block `S = C − Σ_i y_i A_i ≽ 0` of the dual, `C` dense, each `A_i`
/// a list of [`Term`]s over the dictionary: indices `0..n` are the unit
/// vectors, `n + j` is column `j` of `vectors`.
#[derive(Debug, Clone)]
pub struct LowRankBlock {
    pub c: DMatrix<f64>,
    pub vectors: DMatrix<f64>,
    /// `(i, A_i)` for the variables that appear in the block, each once.
    pub a: Vec<(usize, Vec<Term>)>,
}

impl LowRankBlock {
    /// The block divided by its largest data matrix (`C` or an `A_i`,
    /// Frobenius), as the LMI layer hands blocks to the dense method: the
    /// same solution, and every block's data of order 1.
    pub fn normalized(self) -> Self {
        let p = Prepared::new(&self);
        let scale = p
            .a_norms
            .iter()
            .copied()
            .fold(p.c_norm, f64::max)
            .max(f64::MIN_POSITIVE);
        Self {
            c: self.c / scale,
            vectors: self.vectors,
            a: self
                .a
                .into_iter()
                .map(|(i, ts)| {
                    let ts = ts
                        .into_iter()
                        .map(|t| Term {
                            coef: t.coef / scale,
                            ..t
                        })
                        .collect();
                    (i, ts)
                })
                .collect(),
        }
    }
}

/// `Gᵀ M G`, symmetrized.
fn congruence(g: &DMatrix<f64>, m: &DMatrix<f64>) -> DMatrix<f64> {
    let out = g.transpose() * (m * g);
    (&out + out.transpose()) * 0.5
}

/// `maximize bᵀy  s.t.  C_b − Σ_i y_i A_bi ≽ 0` with low-rank `A_bi`.
#[derive(Debug, Clone)]
pub struct StructuredSdp {
    blocks: Vec<Prepared>,
    b: DVector<f64>,
    /// The variables of more than one block.
    globals: Vec<usize>,
    /// Per block, the variables of that block alone.
    locals: Vec<Vec<usize>>,
    /// Per block, each of its variables' place in the Schur complement.
    roles: Vec<Vec<Role>>,
}

impl StructuredSdp {
    /// # Panics
    /// When a block names a variable `i ≥ b.len()` or a dictionary index
    /// past its vectors, or `C` or the vectors do not have the block's size.
    pub fn new(blocks: &[LowRankBlock], b: DVector<f64>) -> Self {
        let mut count = vec![0usize; b.len()];
        for (k, blk) in blocks.iter().enumerate() {
            let n = blk.c.nrows();
            assert_eq!(blk.c.ncols(), n, "block {k}: C is not square");
            assert_eq!(
                blk.vectors.nrows(),
                n,
                "block {k}: vectors are not of size {n}"
            );
            let dict = n + blk.vectors.ncols();
            for (i, terms) in &blk.a {
                assert!(*i < b.len(), "block {k}: variable {i} of {}", b.len());
                assert!(
                    terms.iter().all(|t| t.p < dict && t.q < dict),
                    "block {k}: a term of variable {i} is past the dictionary"
                );
                count[*i] += 1;
            }
        }
        let locals = blocks
            .iter()
            .map(|blk| {
                blk.a
                    .iter()
                    .map(|(i, _)| *i)
                    .filter(|&i| count[i] == 1)
                    .collect()
            })
            .collect::<Vec<Vec<usize>>>();
        let globals: Vec<usize> = (0..b.len()).filter(|&i| count[i] != 1).collect();
        let mut place = vec![0usize; b.len()];
        for (k, &i) in globals.iter().enumerate() {
            place[i] = k;
        }
        let roles = blocks
            .iter()
            .zip(&locals)
            .map(|(blk, own)| {
                blk.a
                    .iter()
                    .map(|(i, _)| match own.iter().position(|l| l == i) {
                        Some(k) => Role::Local(k),
                        None => Role::Global(place[*i]),
                    })
                    .collect()
            })
            .collect();
        Self {
            blocks: blocks.iter().map(Prepared::new).collect(),
            globals,
            locals,
            roles,
            b,
        }
    }

    pub fn n_vars(&self) -> usize {
        self.b.len()
    }

    /// `A(X)`: `Σ_b ⟨A_bi, X_b⟩` for every `i`.
    fn primal_map(&self, x: &[DMatrix<f64>]) -> DVector<f64> {
        let mut out = DVector::zeros(self.n_vars());
        for (blk, xb) in self.blocks.iter().zip(x) {
            blk.scatter(&blk.inner(xb), &mut out);
        }
        out
    }

    /// Solves to the tolerance from SDPT3's default starting point, or
    /// stops at [`Status::Infeasible`] when the iterate `X` has become an
    /// approximate Farkas certificate: `⟨C, X⟩ < 0` with
    /// `‖A(X)‖ ≤ 10⁻⁶ |⟨C, X⟩|`, so that `X/|⟨C, X⟩|` shows that no `y` makes
    /// every block positive semidefinite.
    pub fn solve(&self, settings: &Settings) -> Outcome {
        let b_norm = self.b.norm();
        iterate(self, settings, |pr, _| {
            if pr.solved(settings.tol, 1.0 + b_norm) {
                Some(Status::Solved)
            } else if pr.farkas(b_norm) {
                Some(Status::Infeasible)
            } else {
                None
            }
        })
    }
}

/// Where a block's variable sits in the Schur complement: among the
/// shared variables, or among the block's own.
#[derive(Debug, Clone, Copy)]
enum Role {
    Global(usize),
    Local(usize),
}

/// The per-block data of one Newton system.
pub(super) struct Newton {
    scalings: Vec<Scaling>,
    /// `R_d` and `Gᵀ R_d G`.
    rd: Vec<DMatrix<f64>>,
    scaled_rd: Vec<DMatrix<f64>>,
    schur: Arrow,
}

impl HasScalings for Newton {
    fn scalings(&self) -> &[Scaling] {
        &self.scalings
    }
}

impl Blocks for StructuredSdp {
    type Newton = Newton;
    type Residual = DMatrix<f64>;

    fn b(&self) -> &DVector<f64> {
        &self.b
    }

    fn dims(&self) -> f64 {
        self.blocks.iter().map(|b| b.n as f64).sum()
    }

    fn start(&self) -> (Vec<DMatrix<f64>>, Vec<DMatrix<f64>>) {
        self.blocks
            .iter()
            .map(|blk| {
                let norms = blk.vars.iter().copied().zip(blk.a_norms.iter().copied());
                let (xi, eta) = start_scales(blk.n, blk.c_norm, norms, &self.b);
                let id = DMatrix::identity(blk.n, blk.n);
                (&id * xi, id * eta)
            })
            .unzip()
    }

    fn progress(
        &self,
        x: &[DMatrix<f64>],
        s: &[DMatrix<f64>],
        y: &DVector<f64>,
    ) -> (Progress, Vec<DMatrix<f64>>) {
        let mut dual_residual = 0.0f64;
        let mut primal_objective = 0.0;
        let mut rd = Vec::with_capacity(self.blocks.len());
        for ((blk, xb), sb) in self.blocks.iter().zip(x).zip(s) {
            primal_objective += blk.c.dot(xb);
            let r = blk.slack(y) - sb;
            dual_residual = dual_residual.max(r.norm() / (1.0 + blk.c_norm));
            rd.push(r);
        }
        let pr = Progress::new(
            primal_objective,
            dual_residual,
            &self.b,
            y,
            self.primal_map(x),
        );
        (pr, rd)
    }

    fn newton(
        &self,
        x: &[DMatrix<f64>],
        s: &[DMatrix<f64>],
        residuals: Vec<DMatrix<f64>>,
    ) -> Option<Newton> {
        let ng = self.globals.len();
        let mut gg = DMatrix::<f64>::zeros(ng, ng);
        let nb = self.blocks.len();
        let mut parts = Vec::with_capacity(nb);
        let mut scalings = Vec::with_capacity(nb);
        let (mut rd, mut scaled_rd) = (Vec::with_capacity(nb), Vec::with_capacity(nb));
        for ((k, blk), r) in self.blocks.iter().enumerate().zip(residuals) {
            let sc = Scaling::new(&x[k], &s[k])?;
            let w = &sc.g * sc.g.transpose();
            let nl = self.locals[k].len();
            let (mut ll, mut lg) = (DMatrix::zeros(nl, nl), DMatrix::zeros(nl, ng));
            let roles = &self.roles[k];
            blk.schur(&blk.gram(&w), |a, b, v| match (roles[a], roles[b]) {
                (Role::Global(i), Role::Global(j)) => {
                    gg[(i, j)] += v;
                    if i != j {
                        gg[(j, i)] += v;
                    }
                }
                (Role::Local(i), Role::Local(j)) => {
                    ll[(i, j)] = v;
                    ll[(j, i)] = v;
                }
                (Role::Local(i), Role::Global(j)) | (Role::Global(j), Role::Local(i)) => {
                    lg[(i, j)] = v
                }
            });
            parts.push((ll, lg));
            scaled_rd.push(congruence(&sc.g, &r));
            rd.push(r);
            scalings.push(sc);
        }
        Some(Newton {
            scalings,
            rd,
            scaled_rd,
            schur: Arrow::new(&self.globals, &gg, &self.locals, parts)?,
        })
    }

    fn direction(&self, nt: &Newton, rp: &DVector<f64>, z: &[DMatrix<f64>]) -> Direction {
        let w: Vec<DMatrix<f64>> = z.iter().zip(&nt.scaled_rd).map(|(z, rd)| z - rd).collect();
        // ⟨Gᵀ A_i G, W̃⟩ = ⟨A_i, G W̃ Gᵀ⟩.
        let mut sub = DVector::zeros(self.n_vars());
        for ((blk, sc), wb) in self.blocks.iter().zip(&nt.scalings).zip(&w) {
            let back = &sc.g * wb * sc.g.transpose();
            blk.scatter(&blk.inner(&back), &mut sub);
        }
        let dy = nt.schur.solve(&(rp - sub));
        let mut dx = Vec::with_capacity(self.blocks.len());
        let mut ds = Vec::with_capacity(self.blocks.len());
        for (((blk, sc), wb), rd) in self
            .blocks
            .iter()
            .zip(&nt.scalings)
            .zip(w)
            .zip(&nt.scaled_rd)
        {
            let ay = congruence(&sc.g, &blk.expand(&blk.local(&dy)));
            ds.push(rd - &ay);
            dx.push(wb + ay);
        }
        Direction { dy, dx, ds }
    }

    fn slack_step(&self, nt: &Newton, k: usize, dy: &DVector<f64>) -> DMatrix<f64> {
        let blk = &self.blocks[k];
        &nt.rd[k] - blk.expand(&blk.local(dy))
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Block, Sdp, Status};
    use super::*;

    /// A random-looking but fixed vector of size `n`.
    fn vector(n: usize, seed: f64) -> DVector<f64> {
        DVector::from_fn(n, |i, _| (seed * (i as f64 + 1.0)).sin())
    }

    /// The dense matrix of a list of terms.
    fn dense(blk: &LowRankBlock, terms: &[Term]) -> DMatrix<f64> {
        let n = blk.c.nrows();
        let v = |p: usize| {
            if p < n {
                DVector::from_fn(n, |i, _| if i == p { 1.0 } else { 0.0 })
            } else {
                blk.vectors.column(p - n).clone_owned()
            }
        };
        terms.iter().fold(DMatrix::zeros(n, n), |acc, t| {
            let (a, b) = (v(t.p), v(t.q));
            acc + (&a * b.transpose() + &b * a.transpose()) * t.coef
        })
    }

    /// A 4×4 block with two extra vectors, three variables (one local) and
    /// a second block sharing two of them: min of a linear objective.
    fn problem() -> Vec<LowRankBlock> {
        let u = DMatrix::from_columns(&[vector(4, 0.7), vector(4, 1.3)]);
        let first = LowRankBlock {
            c: DMatrix::identity(4, 4) * 3.0,
            vectors: u,
            a: vec![
                (
                    0,
                    vec![
                        Term {
                            coef: 1.0,
                            p: 4,
                            q: 0,
                        },
                        Term {
                            coef: -0.5,
                            p: 5,
                            q: 2,
                        },
                    ],
                ),
                (
                    1,
                    vec![
                        Term {
                            coef: 0.3,
                            p: 5,
                            q: 5,
                        },
                        // Two dictionary vectors: U C_UU off its diagonal.
                        Term {
                            coef: 0.1,
                            p: 5,
                            q: 4,
                        },
                    ],
                ),
                (
                    2,
                    vec![
                        Term {
                            coef: 0.5,
                            p: 1,
                            q: 1,
                        },
                        Term {
                            coef: 0.2,
                            p: 4,
                            q: 3,
                        },
                    ],
                ),
            ],
        };
        let second = LowRankBlock {
            c: DMatrix::identity(2, 2),
            vectors: DMatrix::zeros(2, 0),
            a: vec![
                (
                    0,
                    vec![Term {
                        coef: 0.5,
                        p: 0,
                        q: 1,
                    }],
                ),
                (
                    1,
                    vec![
                        Term {
                            coef: -0.5,
                            p: 0,
                            q: 0,
                        },
                        Term {
                            coef: 0.5,
                            p: 1,
                            q: 1,
                        },
                    ],
                ),
            ],
        };
        vec![first, second]
    }

    /// The dictionary algebra against dense matrices: `expand`, `inner`
    /// and the Schur entries `⟨A_i, W A_j W⟩`, to round-off of entries of
    /// order 1.
    #[test]
    fn low_rank_algebra_matches_dense_matrices() {
        let blocks = problem();
        let blk = &blocks[0];
        let p = Prepared::new(blk);
        let a: Vec<DMatrix<f64>> = blk.a.iter().map(|(_, t)| dense(blk, t)).collect();
        let w = DVector::from_vec(vec![0.4, -1.1, 2.0]);
        let want = a
            .iter()
            .zip(w.iter())
            .fold(DMatrix::zeros(4, 4), |s, (ai, wi)| s + ai * *wi);
        assert!((p.expand(&w) - want).amax() < 1e-14);
        let r = DMatrix::from_fn(4, 4, |i, j| 1.0 / (1.0 + i as f64 + j as f64))
            + DMatrix::identity(4, 4);
        let inner = p.inner(&r);
        for (k, ai) in a.iter().enumerate() {
            assert!((inner[k] - ai.dot(&r)).abs() < 1e-14);
        }
        let mut h = DMatrix::zeros(3, 3);
        p.schur(&p.gram(&r), |i, j, v| {
            h[(i, j)] = v;
            h[(j, i)] = v;
        });
        for (i, ai) in a.iter().enumerate() {
            for (j, aj) in a.iter().enumerate() {
                let want = ai.dot(&(&r * aj * &r));
                assert!(
                    (h[(i, j)] - want).abs() < 1e-13,
                    "({i},{j}) {} vs {want}",
                    h[(i, j)]
                );
            }
            assert!((p.a_norms[i] - ai.norm()).abs() < 1e-14);
        }
    }

    /// The same problem through the dense method: the same optimum to the
    /// tolerance (1e-8 relative on data of order 1), and the elimination of
    /// the local variable (2 of block 0) changes nothing.
    #[test]
    fn the_structured_method_finds_the_dense_optimum() {
        let blocks = problem();
        let b = DVector::from_vec(vec![1.0, -0.5, 0.25]);
        let dense_blocks: Vec<Block> = blocks
            .iter()
            .map(|blk| Block {
                c: blk.c.clone(),
                a: blk.a.iter().map(|(i, t)| (*i, dense(blk, t))).collect(),
            })
            .collect();
        let want = Sdp::new(&dense_blocks, b.clone()).solve(&Settings::default());
        let sdp = StructuredSdp::new(&blocks, b.clone());
        assert_eq!(sdp.globals, vec![0, 1]);
        assert_eq!(sdp.locals, vec![vec![2], vec![]]);
        let got = sdp.solve(&Settings::default());
        assert_eq!(want.status, Status::Solved);
        assert_eq!(got.status, Status::Solved);
        assert!(
            (&got.y - &want.y).amax() < 1e-6 * (1.0 + want.y.amax()),
            "{} vs {}",
            got.y,
            want.y
        );
        assert!((got.dual_objective - want.dual_objective).abs() < 1e-7);
    }
}
