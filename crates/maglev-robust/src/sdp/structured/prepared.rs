//! A low-rank block prepared for the iteration: its data norms and the
//! dictionary algebra (`Vᵀ M V`, `⟨A_i, M⟩`, `Σ w_i A_i` and the Schur
//! entries `⟨A_i, W A_j W⟩`) that [`super`]'s Newton systems are built from.

use super::{LowRankBlock, Term};
use nalgebra::{DMatrix, DVector};

/// A block with the norms the iteration needs.
#[derive(Debug, Clone)]
pub(super) struct Prepared {
    pub(super) n: usize,
    pub(super) vars: Vec<usize>,
    /// The terms of every variable in one run.
    flat: FlatTerms,
    pub(super) c: DMatrix<f64>,
    u: DMatrix<f64>,
    pub(super) c_norm: f64,
    pub(super) a_norms: Vec<f64>,
}

impl Prepared {
    pub(super) fn new(block: &LowRankBlock) -> Self {
        let n = block.c.nrows();
        let mut p = Self {
            n,
            vars: block.a.iter().map(|(i, _)| *i).collect(),
            flat: FlatTerms::new(&block.a),
            c: block.c.clone(),
            u: block.vectors.clone(),
            c_norm: block.c.norm(),
            a_norms: Vec::new(),
        };
        // ‖A_i‖² = ⟨A_i, I A_i I⟩: the Schur entries with W = I.
        let mut norms = vec![0.0; p.vars.len()];
        p.schur(&p.gram(&DMatrix::identity(n, n)), |i, j, v| {
            if i == j {
                norms[i] = v.sqrt();
            }
        });
        p.a_norms = norms;
        p
    }

    /// `Vᵀ M V` for the dictionary `V = [I U]` and a symmetric `M`.
    pub(super) fn gram(&self, m: &DMatrix<f64>) -> DMatrix<f64> {
        let (n, nu) = (self.n, self.u.ncols());
        let mu = m * &self.u;
        let mut g = DMatrix::zeros(n + nu, n + nu);
        g.view_mut((0, 0), (n, n)).copy_from(m);
        g.view_mut((0, n), (n, nu)).copy_from(&mu);
        g.view_mut((n, 0), (nu, n)).tr_copy_from(&mu);
        g.view_mut((n, n), (nu, nu))
            .copy_from(&(self.u.transpose() * &mu));
        g
    }

    /// `⟨A_i, M⟩ = Σ_t 2 c_t v_pᵀ M v_q` for the block's variables (`M`
    /// symmetric), from `M` and `M U`: the terms need few entries of
    /// `Uᵀ M U` (a multiplier's `d̂ᵀ M d̂`), each one dot product.
    pub(super) fn inner(&self, m: &DMatrix<f64>) -> DVector<f64> {
        let n = self.n;
        let mu = m * &self.u;
        let entry = |p: usize, q: usize| match (p < n, q < n) {
            (true, true) => m[(p, q)],
            (true, false) => mu[(p, q - n)],
            (false, true) => mu[(q, p - n)],
            (false, false) => self.u.column(p - n).dot(&mu.column(q - n)),
        };
        let mut out = DVector::zeros(self.vars.len());
        for t in &self.flat.terms {
            out[t.owner] += 2.0 * t.coef * entry(t.p, t.q);
        }
        out
    }

    /// `Σ_i w_i A_i` for the block's variables' weights `w`: with the
    /// coefficients gathered in `C`, `V C Vᵀ = C_II + P Uᵀ + U Pᵀ` where
    /// `P = C_IU + ½ U C_UU`.
    pub(super) fn expand(&self, w: &DVector<f64>) -> DMatrix<f64> {
        let (n, nu) = (self.n, self.u.ncols());
        let mut out = DMatrix::zeros(n, n);
        let mut p = DMatrix::zeros(n, nu);
        for t in &self.flat.terms {
            let v = t.coef * w[t.owner];
            match (t.p < n, t.q < n) {
                (true, true) => {
                    out[(t.p, t.q)] += v;
                    out[(t.q, t.p)] += v;
                }
                (true, false) => p[(t.p, t.q - n)] += v,
                (false, true) => p[(t.q, t.p - n)] += v,
                // ½ U C_UU, column by column: C_UU gains v at (p, q) and
                // at (q, p).
                (false, false) => {
                    let (a, b) = (t.p - n, t.q - n);
                    p.column_mut(b).axpy(0.5 * v, &self.u.column(a), 1.0);
                    p.column_mut(a).axpy(0.5 * v, &self.u.column(b), 1.0);
                }
            }
        }
        if nu > 0 {
            let pu = &p * self.u.transpose();
            out += &pu;
            out += pu.transpose();
        }
        out
    }

    /// `⟨A_i, W A_j W⟩` for every pair `j ≤ i` of the block's variables,
    /// handed to `entry(i, j, value)`, from `Ŵ = Vᵀ W V`: for each term `t`
    /// of `A_i`, the columns `Ŵ_p` and `Ŵ_q` against every term of the
    /// variables up to `i` in one pass.
    pub(super) fn schur(&self, w: &DMatrix<f64>, mut entry: impl FnMut(usize, usize, f64)) {
        let m = self.vars.len();
        let d = w.nrows();
        let w = w.as_slice();
        let f = &self.flat;
        let mut row = vec![0.0; m];
        for a in 0..m {
            row[..=a].fill(0.0);
            let upto = &f.terms[..f.start[a + 1]];
            for t in &upto[f.start[a]..] {
                let wp = &w[t.p * d..][..d];
                let wq = &w[t.q * d..][..d];
                for s in upto {
                    row[s.owner] += t.coef * s.coef * (wp[s.p] * wq[s.q] + wp[s.q] * wq[s.p]);
                }
            }
            for (b, &h) in row[..=a].iter().enumerate() {
                entry(a, b, 2.0 * h);
            }
        }
    }

    pub(super) fn local(&self, y: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(self.vars.len(), self.vars.iter().map(|&i| y[i]))
    }

    /// `C − Σ_i y_i A_i`.
    pub(super) fn slack(&self, y: &DVector<f64>) -> DMatrix<f64> {
        &self.c - self.expand(&self.local(y))
    }

    pub(super) fn scatter(&self, local: &DVector<f64>, out: &mut DVector<f64>) {
        for (k, &i) in self.vars.iter().enumerate() {
            out[i] += local[k];
        }
    }
}

/// A block's terms in one run, variable after variable: those of
/// variable `k` are `terms[start[k]..start[k + 1]]`.
#[derive(Debug, Clone)]
struct FlatTerms {
    start: Vec<usize>,
    terms: Vec<FlatTerm>,
}

/// A [`Term`] with the block's index of its variable.
#[derive(Debug, Clone, Copy)]
struct FlatTerm {
    coef: f64,
    p: usize,
    q: usize,
    owner: usize,
}

impl FlatTerms {
    fn new(a: &[(usize, Vec<Term>)]) -> Self {
        let mut f = Self {
            start: vec![0],
            terms: Vec::new(),
        };
        for (k, (_, terms)) in a.iter().enumerate() {
            f.terms.extend(terms.iter().map(|t| FlatTerm {
                coef: t.coef,
                p: t.p,
                q: t.q,
                owner: k,
            }));
            f.start.push(f.terms.len());
        }
        f
    }
}
