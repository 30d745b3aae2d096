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
    terms: Vec<Vec<Term>>,
    /// The terms of every variable in one run, for the Schur complement.
    flat: FlatTerms,
    pub(super) c: DMatrix<f64>,
    pub(super) u: DMatrix<f64>,
    pub(super) c_norm: f64,
    pub(super) a_norms: Vec<f64>,
}

impl Prepared {
    pub(super) fn new(block: &LowRankBlock) -> Self {
        let n = block.c.nrows();
        let mut p = Self {
            n,
            vars: block.a.iter().map(|(i, _)| *i).collect(),
            terms: block.a.iter().map(|(_, t)| t.clone()).collect(),
            flat: FlatTerms::new(&block.a),
            c: block.c.clone(),
            u: block.vectors.clone(),
            c_norm: block.c.norm(),
            a_norms: Vec::new(),
        };
        // ‖A_i‖² = ⟨A_i, I A_i I⟩: the Schur entries with W = I.
        let plain = p.schur(&p.gram(&DMatrix::identity(n, n)));
        p.a_norms = (0..p.vars.len()).map(|k| plain[(k, k)].sqrt()).collect();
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

    /// `⟨A_i, M⟩` for the block's variables, from `Vᵀ M V` (`M` symmetric).
    pub(super) fn inner(&self, g: &DMatrix<f64>) -> DVector<f64> {
        DVector::from_iterator(
            self.vars.len(),
            self.terms
                .iter()
                .map(|ts| ts.iter().map(|t| 2.0 * t.coef * g[(t.p, t.q)]).sum()),
        )
    }

    /// `Σ_i w_i A_i` for the block's variables' weights `w`: with the
    /// coefficients gathered in `C`, `V C Vᵀ = C_II + P Uᵀ + U Pᵀ` where
    /// `P = C_IU + ½ U C_UU`.
    pub(super) fn expand(&self, w: &DVector<f64>) -> DMatrix<f64> {
        let (n, nu) = (self.n, self.u.ncols());
        let mut c = DMatrix::zeros(n + nu, n + nu);
        for (ts, &wk) in self.terms.iter().zip(w.iter()) {
            for t in ts {
                let v = t.coef * wk;
                c[(t.p, t.q)] += v;
                c[(t.q, t.p)] += v;
            }
        }
        let mut out = c.view((0, 0), (n, n)).clone_owned();
        if nu > 0 {
            let mut p = c.view((0, n), (n, nu)).clone_owned();
            p += &self.u * c.view((n, n), (nu, nu)) * 0.5;
            let pu = &p * self.u.transpose();
            out += &pu;
            out += pu.transpose();
        }
        out
    }

    /// `⟨A_i, W A_j W⟩` for every pair of the block's variables, from
    /// `Ŵ = Vᵀ W V`: for each term `t` of `A_i`, the columns `Ŵ_p` and
    /// `Ŵ_q` against every term of the variables up to `i` in one pass.
    pub(super) fn schur(&self, w: &DMatrix<f64>) -> DMatrix<f64> {
        let m = self.vars.len();
        let d = w.nrows();
        let w = w.as_slice();
        let f = &self.flat;
        let mut out = DMatrix::zeros(m, m);
        let mut row = vec![0.0; m];
        for a in 0..m {
            row[..=a].fill(0.0);
            let end = f.start[a + 1];
            for t in f.start[a]..end {
                let wp = &w[f.p[t] * d..][..d];
                let wq = &w[f.q[t] * d..][..d];
                let ct = f.coef[t];
                for s in 0..end {
                    let (ps, qs) = (f.p[s], f.q[s]);
                    row[f.owner[s]] += ct * f.coef[s] * (wp[ps] * wq[qs] + wp[qs] * wq[ps]);
                }
            }
            for (b, &h) in row[..=a].iter().enumerate() {
                out[(a, b)] = 2.0 * h;
                out[(b, a)] = 2.0 * h;
            }
        }
        out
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

/// A block's terms as one structure of arrays, variable after variable:
/// those of variable `k` are `start[k]..start[k + 1]`, each with its
/// variable in `owner`.
#[derive(Debug, Clone)]
struct FlatTerms {
    start: Vec<usize>,
    owner: Vec<usize>,
    coef: Vec<f64>,
    p: Vec<usize>,
    q: Vec<usize>,
}

impl FlatTerms {
    fn new(a: &[(usize, Vec<Term>)]) -> Self {
        let mut f = Self {
            start: vec![0],
            owner: Vec::new(),
            coef: Vec::new(),
            p: Vec::new(),
            q: Vec::new(),
        };
        for (k, (_, terms)) in a.iter().enumerate() {
            for t in terms {
                f.owner.push(k);
                f.coef.push(t.coef);
                f.p.push(t.p);
                f.q.push(t.q);
            }
            f.start.push(f.coef.len());
        }
        f
    }
}
