//! Dense blocks in `svec` form ([`Sdp`]): the Schur complement from the
//! symmetric Kronecker product of each block's scaling, for the LMI
//! layer's dense backend (the synthesis LMIs: a few dozen scalars, 8×8
//! blocks).

use super::{
    iterate, solve_to_tolerance, start_scales, Blocks, Direction, HasScalings, Outcome, Progress,
    Scaling, Settings, Status,
};
use crate::svec::{smat, svec_into};
use nalgebra::{DMatrix, DVector};

/// One block `S = C − Σ_i y_i A_i ≽ 0` of the dual.
#[derive(Debug, Clone)]
pub struct Block {
    pub c: DMatrix<f64>,
    /// `(i, A_i)` for the variables that appear in the block, each once.
    pub a: Vec<(usize, DMatrix<f64>)>,
}

/// A block in `svec` form: `svec(S) = c − A y_local`.
#[derive(Debug, Clone)]
struct Packed {
    n: usize,
    vars: Vec<usize>,
    c: DVector<f64>,
    /// Column `k` is `svec(A_{vars[k]})`.
    a: DMatrix<f64>,
}

fn svec(m: &DMatrix<f64>) -> DVector<f64> {
    let mut v = Vec::with_capacity(m.nrows() * (m.nrows() + 1) / 2);
    svec_into(m, &mut v);
    DVector::from_vec(v)
}

impl Packed {
    fn new(block: &Block) -> Self {
        let n = block.c.nrows();
        let mut a = DMatrix::zeros(n * (n + 1) / 2, block.a.len());
        for (k, (_, ak)) in block.a.iter().enumerate() {
            a.set_column(k, &svec(ak));
        }
        Self {
            n,
            vars: block.a.iter().map(|(i, _)| *i).collect(),
            c: svec(&block.c),
            a,
        }
    }

    fn local(&self, y: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(self.vars.len(), self.vars.iter().map(|&i| y[i]))
    }

    /// `svec(C − Σ_i y_i A_i)`.
    fn slack(&self, y: &DVector<f64>) -> DVector<f64> {
        &self.c - &self.a * self.local(y)
    }

    /// Adds `Aᵀ v` (one entry per block variable) into `out`.
    fn scatter_adjoint(&self, a: &DMatrix<f64>, v: &DVector<f64>, out: &mut DVector<f64>) {
        let local = a.tr_mul(v);
        for (k, &i) in self.vars.iter().enumerate() {
            out[i] += local[k];
        }
    }
}

/// `maximize bᵀy  s.t.  C_b − Σ_i y_i A_bi ≽ 0`.
#[derive(Debug, Clone)]
pub struct Sdp {
    blocks: Vec<Packed>,
    b: DVector<f64>,
}

/// The matrix of `U ↦ Gᵀ U G` on `svec`: column `(k, l)` is
/// `svec(Gᵀ E_kl G)` for the orthonormal basis `E_kk = e_k e_kᵀ`,
/// `E_kl = (e_k e_lᵀ + e_l e_kᵀ)/√2`, so with `r_k = Gᵀ e_k` it is
/// `svec(r_k r_kᵀ)` or `svec(r_k r_lᵀ + r_l r_kᵀ)/√2`.
fn symmetric_kronecker(g: &DMatrix<f64>) -> DMatrix<f64> {
    let n = g.nrows();
    let dim = n * (n + 1) / 2;
    let r2 = std::f64::consts::SQRT_2;
    // Column k of Gᵀ is r_k.
    let gt = g.transpose();
    let r = |k: usize| &gt.as_slice()[k * n..(k + 1) * n];
    let mut out = DMatrix::zeros(dim, dim);
    let mut columns = out.as_mut_slice().chunks_exact_mut(dim);
    for l in 0..n {
        for k in 0..=l {
            let (rk, rl) = (r(k), r(l));
            let dst = columns.next().expect("dim columns");
            let mut at = 0;
            for j in 0..n {
                for i in 0..j {
                    dst[at] = if k == l {
                        r2 * rk[i] * rk[j]
                    } else {
                        rk[i] * rl[j] + rl[i] * rk[j]
                    };
                    at += 1;
                }
                dst[at] = if k == l {
                    rk[j] * rk[j]
                } else {
                    r2 * rk[j] * rl[j]
                };
                at += 1;
            }
        }
    }
    out
}

/// The per-block data of one Newton system of the dense blocks, shared by
/// predictor and corrector.
pub(super) struct Newton {
    scalings: Vec<Scaling>,
    /// `svec(Gᵀ A_i G)` for each block's variables.
    scaled: Vec<DMatrix<f64>>,
    /// `svec(R_d)` and `svec(Gᵀ R_d G)`.
    rd: Vec<DVector<f64>>,
    scaled_rd: Vec<DVector<f64>>,
    schur: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    /// Diagonal equilibration of the Schur complement.
    equil: DVector<f64>,
}

impl HasScalings for Newton {
    fn scalings(&self) -> &[Scaling] {
        &self.scalings
    }
}

impl Sdp {
    /// # Panics
    /// When a block names a variable `i ≥ b.len()`, or a block or one of its
    /// `A_i` is not square of the block's size.
    pub fn new(blocks: &[Block], b: DVector<f64>) -> Self {
        for (k, blk) in blocks.iter().enumerate() {
            let n = blk.c.nrows();
            assert_eq!(blk.c.ncols(), n, "block {k}: C is not square");
            for (i, a) in &blk.a {
                assert!(*i < b.len(), "block {k}: variable {i} of {}", b.len());
                assert_eq!(a.shape(), (n, n), "block {k}: A_{i} is not {n}×{n}");
            }
        }
        Self {
            blocks: blocks.iter().map(Packed::new).collect(),
            b,
        }
    }

    pub fn n_vars(&self) -> usize {
        self.b.len()
    }

    /// Solves to the tolerance from SDPT3's default starting point.
    pub fn solve(&self, settings: &Settings) -> Outcome {
        solve_to_tolerance(self, settings)
    }

    /// Whether some `y` makes every block positive definite: the
    /// iteration with `b = 0`, stopped at the first `y` whose every block
    /// has a Cholesky factor (a strictly feasible point), or at an `X ≽ 0`
    /// with `A(X) ≈ 0` and `⟨C, X⟩ < 0`, which no feasible `y` can have
    /// (`0 ≤ ⟨S(y), X⟩ = ⟨C, X⟩ − yᵀA(X)`).
    pub fn feasibility(&self, settings: &Settings) -> Outcome {
        let zero = Sdp {
            blocks: self.blocks.clone(),
            b: DVector::zeros(self.n_vars()),
        };
        iterate(&zero, settings, |p, y| {
            if zero.strictly_feasible(y) {
                Some(Status::Feasible)
            } else if p.farkas(0.0) {
                Some(Status::Infeasible)
            } else {
                None
            }
        })
    }

    fn strictly_feasible(&self, y: &DVector<f64>) -> bool {
        self.blocks
            .iter()
            .all(|b| smat(b.slack(y).as_slice(), b.n).cholesky().is_some())
    }
}

impl Blocks for Sdp {
    type Newton = Newton;
    type Residual = DVector<f64>;

    fn b(&self) -> &DVector<f64> {
        &self.b
    }

    fn dims(&self) -> f64 {
        self.blocks.iter().map(|b| b.n as f64).sum()
    }

    fn progress(
        &self,
        x: &[DMatrix<f64>],
        s: &[DMatrix<f64>],
        y: &DVector<f64>,
    ) -> (Progress, Vec<DVector<f64>>) {
        let mut ax = DVector::zeros(self.n_vars());
        let mut primal_objective = 0.0;
        let mut dual_residual = 0.0f64;
        let mut rd = Vec::with_capacity(self.blocks.len());
        for ((blk, xb), sb) in self.blocks.iter().zip(x).zip(s) {
            let xv = svec(xb);
            blk.scatter_adjoint(&blk.a, &xv, &mut ax);
            primal_objective += blk.c.dot(&xv);
            let r = blk.slack(y) - svec(sb);
            dual_residual = dual_residual.max(r.norm() / (1.0 + blk.c.norm()));
            rd.push(r);
        }
        let pr = Progress::new(primal_objective, dual_residual, &self.b, y, ax);
        (pr, rd)
    }

    fn start(&self) -> (Vec<DMatrix<f64>>, Vec<DMatrix<f64>>) {
        let mut xs = Vec::with_capacity(self.blocks.len());
        let mut ss = Vec::with_capacity(self.blocks.len());
        for blk in &self.blocks {
            let norms = blk
                .vars
                .iter()
                .enumerate()
                .map(|(k, &i)| (i, blk.a.column(k).norm()));
            let (xi, eta) = start_scales(blk.n, blk.c.norm(), norms, &self.b);
            xs.push(DMatrix::identity(blk.n, blk.n) * xi);
            ss.push(DMatrix::identity(blk.n, blk.n) * eta);
        }
        (xs, ss)
    }

    /// The NT scalings, the scaled data and the factored Schur complement
    /// `M = Σ_b Âᵀ_b Â_b` with `Â_b = K_b A_b`.
    fn newton(
        &self,
        x: &[DMatrix<f64>],
        s: &[DMatrix<f64>],
        residuals: Vec<DVector<f64>>,
    ) -> Option<Newton> {
        let m = self.n_vars();
        let mut schur = DMatrix::<f64>::zeros(m, m);
        let nb = self.blocks.len();
        let (mut scalings, mut scaled) = (Vec::with_capacity(nb), Vec::with_capacity(nb));
        let (mut rd, mut scaled_rd) = (Vec::with_capacity(nb), Vec::with_capacity(nb));
        for ((k, blk), r) in self.blocks.iter().enumerate().zip(residuals) {
            let sc = Scaling::new(&x[k], &s[k])?;
            let kron = symmetric_kronecker(&sc.g);
            let ga = &kron * &blk.a;
            // A transposed copy lets the product run as one blocked gemm.
            let gram = ga.transpose() * &ga;
            if blk.vars.iter().copied().eq(0..m) {
                schur += gram;
            } else {
                for (q, &j) in blk.vars.iter().enumerate() {
                    for (p, &i) in blk.vars.iter().enumerate() {
                        schur[(i, j)] += gram[(p, q)];
                    }
                }
            }
            scaled_rd.push(&kron * &r);
            rd.push(r);
            scaled.push(ga);
            scalings.push(sc);
        }
        let equil = schur
            .diagonal()
            .map(|v: f64| if v > 0.0 { 1.0 / v.sqrt() } else { 1.0 });
        let scaled_schur = DMatrix::from_fn(m, m, |i, j| schur[(i, j)] * equil[i] * equil[j]);
        let schur = scaled_schur
            .clone()
            .cholesky()
            .or_else(|| (scaled_schur + DMatrix::identity(m, m) * 1e-13).cholesky())?;
        Some(Newton {
            scalings,
            scaled,
            rd,
            scaled_rd,
            schur,
            equil,
        })
    }

    fn direction(&self, nt: &Newton, rp: &DVector<f64>, z: &[DMatrix<f64>]) -> Direction {
        let w: Vec<DVector<f64>> = z
            .iter()
            .zip(&nt.scaled_rd)
            .map(|(z, rd)| svec(z) - rd)
            .collect();
        let mut rhs = rp.clone();
        let mut sub = DVector::zeros(self.n_vars());
        for ((blk, ga), wb) in self.blocks.iter().zip(&nt.scaled).zip(&w) {
            blk.scatter_adjoint(ga, wb, &mut sub);
        }
        rhs -= sub;
        let mut dy = rhs.component_mul(&nt.equil);
        nt.schur.solve_mut(&mut dy);
        dy.component_mul_assign(&nt.equil);
        let mut dx = Vec::with_capacity(self.blocks.len());
        let mut ds = Vec::with_capacity(self.blocks.len());
        for (((blk, ga), wb), rd) in self
            .blocks
            .iter()
            .zip(&nt.scaled)
            .zip(&w)
            .zip(&nt.scaled_rd)
        {
            let ay = ga * blk.local(&dy);
            dx.push(smat((wb + &ay).as_slice(), blk.n));
            ds.push(smat((rd - ay).as_slice(), blk.n));
        }
        Direction { dy, dx, ds }
    }

    fn slack_step(&self, nt: &Newton, k: usize, dy: &DVector<f64>) -> DMatrix<f64> {
        let blk = &self.blocks[k];
        let ds = &nt.rd[k] - &blk.a * blk.local(dy);
        smat(ds.as_slice(), blk.n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// λmax(M) = min t s.t. t I − M ≽ 0: maximize `−t` with
    /// `S = −M − t (−I)`.
    fn lambda_max_problem(m: &DMatrix<f64>) -> Sdp {
        let n = m.nrows();
        Sdp::new(
            &[Block {
                c: -m,
                a: vec![(0, -DMatrix::identity(n, n))],
            }],
            DVector::from_element(1, -1.0),
        )
    }

    /// A 3×3 with distinct eigenvalues; the solver's tolerance is 1e-8
    /// relative on entries of order 1.
    #[test]
    fn largest_eigenvalue_as_an_sdp() {
        let m = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 1.0, 2.0, 0.5, 0.0, 0.5, -1.0]);
        let want = m.symmetric_eigenvalues().max();
        let out = lambda_max_problem(&m).solve(&Settings::default());
        assert_eq!(out.status, Status::Solved);
        assert!((out.y[0] - want).abs() < 1e-7, "{} vs {want}", out.y[0]);
    }

    #[test]
    fn symmetric_kronecker_is_the_congruence_on_svec() {
        let g = DMatrix::from_fn(3, 3, |i, j| {
            1.0 + i as f64 * 0.7 - j as f64 * 0.3 + (i * j) as f64
        });
        let u = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, -1.0, 2.0, 0.5, 3.0, -1.0, 3.0, 4.0]);
        let want = svec(&(g.transpose() * &u * &g));
        let got = symmetric_kronecker(&g) * svec(&u);
        assert!((got - &want).norm() < 1e-12 * want.norm());
    }
}
