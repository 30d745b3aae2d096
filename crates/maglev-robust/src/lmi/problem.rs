//! A semidefinite program in LMI form: its constraints, objective and
//! solver settings, as posed before any solver sees it.

use super::expr::{Affine, MatVar, Scalar, SymVar};
use clarabel::solver::SolverError;
use nalgebra::DMatrix;

/// Why a problem could not be posed or solved.
#[derive(Debug, thiserror::Error)]
pub enum LmiError {
    #[error("constraint `{name}`: a {rows}×{cols} expression is not square")]
    NotSquare {
        name: String,
        rows: usize,
        cols: usize,
    },
    #[error("constraint `{name}`: the expression is not symmetric (asymmetry {asymmetry:.3e})")]
    NotSymmetric { name: String, asymmetry: f64 },
    #[error("constraint `{name}`: margin {margin} must be finite and >= 0")]
    BadMargin { name: String, margin: f64 },
    #[error("the objective must be a 1×1 expression, got {rows}×{cols}")]
    BadObjective { rows: usize, cols: usize },
    #[error("the dense backend takes LMI constraints only, not {0}")]
    Unsupported(&'static str),
    #[error(
        "the structured backend solves the proof's certificate LMIs only, not a general problem"
    )]
    NotGeneral,
    #[error("clarabel rejected the problem: {0}")]
    Solver(#[from] SolverError),
}

/// The margin a strict LMI is handed to the solver with, relative to the
/// size of its own data ([`Affine::scale`]).
pub const RELATIVE_MARGIN: f64 = 1e-7;

/// A matrix constraint `F(x) ≽ 0` (strict or not). The solver is given
/// `F(x) − S(x) ∈ PSD` with the shift `S = m I` or `m G(x)`; the re-check is
/// on `F(x)` itself.
#[derive(Debug, Clone)]
pub(super) struct Lmi {
    pub(super) name: String,
    pub(super) expr: Affine,
    pub(super) shift: Option<Affine>,
    pub(super) margin: f64,
    pub(super) strict: bool,
}

impl Lmi {
    /// What the solver is given, `F(x) − S(x) ≽ 0`, after checking that it
    /// is square and symmetric and the margin valid.
    pub(super) fn solver_form(&self) -> Result<Affine, LmiError> {
        let (rows, cols) = self.expr.shape();
        if rows != cols {
            return Err(LmiError::NotSquare {
                name: self.name.clone(),
                rows,
                cols,
            });
        }
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return Err(LmiError::BadMargin {
                name: self.name.clone(),
                margin: self.margin,
            });
        }
        check_symmetric(&self.name, &self.expr)?;
        Ok(match &self.shift {
            Some(shift) => self.expr.clone() - shift.clone(),
            None => self.expr.clone(),
        })
    }
}

/// `F(x) = 0` entrywise: a normalization (the re-check tolerates the
/// solver's feasibility tolerance; certificates never rest on it).
#[derive(Debug, Clone)]
pub(super) struct Equality {
    pub(super) name: String,
    pub(super) expr: Affine,
}

/// The hypograph of a geometric mean: `Π u_i^(1/n) ≥ |w|`, `u ≥ 0`.
#[derive(Debug, Clone)]
pub(super) struct GeoMean {
    pub(super) name: String,
    pub(super) u: Vec<Affine>,
    pub(super) w: Affine,
}

/// The solver a [`Problem`] is handed to. (The CLI's
/// `synthesize --solver dense|clarabel`.)
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// clarabel: every constraint kind.
    #[default]
    Clarabel,
    /// [`crate::sdp`], a dense interior-point method for small problems
    /// with LMI constraints only; a feasibility problem is posed as the
    /// largest common margin of its (normalized) LMIs.
    Dense,
    /// [`crate::sdp::structured`]: the same iteration on low-rank block
    /// data, for the proof's certificate LMIs only
    /// ([`crate::proof::lmi::pose`] poses them itself); a general
    /// [`Problem`] is refused.
    Structured,
}

impl Backend {
    pub fn describe(self) -> &'static str {
        match self {
            Backend::Clarabel => "clarabel",
            Backend::Dense => "the dense interior-point method",
            Backend::Structured => "the structured interior-point method",
        }
    }
}

/// Solver settings the layer exposes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOptions {
    /// Which solver [`Problem::solve`] hands the problem to.
    pub backend: Backend,
    pub max_iter: u32,
    /// Gap and feasibility tolerance (clarabel's `tol_gap_*`, `tol_feas`).
    pub tol: f64,
    /// clarabel's KKT solver: `"faer"` (supernodal; the PSD blocks make
    /// the KKT system nearly dense) or `"qdldl"`.
    pub linear_solver: &'static str,
    /// For pure feasibility problems (zero objective) on clarabel: stop as
    /// soon as the primal residual is negligible instead of driving the
    /// (meaningless) duality gap to zero; the f64 re-check decides, and a
    /// point that fails it is solved again to full accuracy. (The dense
    /// backend always stops at its first strictly feasible point.)
    pub early_stop: bool,
    /// clarabel's iteration log on stdout.
    pub verbose: bool,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            backend: Backend::Clarabel,
            max_iter: 100,
            tol: 1e-8,
            linear_solver: "faer",
            early_stop: true,
            verbose: false,
        }
    }
}

/// A semidefinite program in LMI form: minimize `cᵀx` subject to
/// `F_i(x) ≽ m_i I`.
#[derive(Debug, Clone, Default)]
pub struct Problem {
    pub(super) n_vars: usize,
    pub(super) cost: Vec<f64>,
    pub(super) lmis: Vec<Lmi>,
    pub(super) equalities: Vec<Equality>,
    pub(super) geo_means: Vec<GeoMean>,
    pub(super) options: SolveOptions,
}

impl Problem {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn with_options(options: SolveOptions) -> Self {
        Self {
            options,
            ..Self::default()
        }
    }

    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    fn take(&mut self, count: usize) -> usize {
        let first = self.n_vars;
        self.n_vars += count;
        self.cost.resize(self.n_vars, 0.0);
        first
    }

    pub fn scalar(&mut self) -> Scalar {
        Scalar(self.take(1))
    }

    pub fn symmetric(&mut self, n: usize) -> SymVar {
        SymVar {
            n,
            first: self.take(n * (n + 1) / 2),
        }
    }

    pub fn matrix(&mut self, rows: usize, cols: usize) -> MatVar {
        MatVar {
            rows,
            cols,
            first: self.take(rows * cols),
        }
    }

    /// A structured `rows×cols` matrix variable: entries with the same class
    /// share one scalar, entries with class `None` are zero. Returns the
    /// expression (e.g. a matrix invariant under a permutation, or a gain
    /// with equal rows).
    pub fn patterned(
        &mut self,
        rows: usize,
        cols: usize,
        class: impl Fn(usize, usize) -> Option<usize>,
    ) -> Affine {
        let mut vars: Vec<(usize, Scalar)> = Vec::new();
        let mut coeffs: Vec<DMatrix<f64>> = Vec::new();
        for j in 0..cols {
            for i in 0..rows {
                let Some(c) = class(i, j) else { continue };
                let slot = match vars.iter().position(|(k, _)| *k == c) {
                    Some(slot) => slot,
                    None => {
                        vars.push((c, self.scalar()));
                        coeffs.push(DMatrix::zeros(rows, cols));
                        vars.len() - 1
                    }
                };
                coeffs[slot][(i, j)] = 1.0;
            }
        }
        Affine {
            constant: DMatrix::zeros(rows, cols),
            terms: vars.into_iter().map(|(_, x)| x.0).zip(coeffs).collect(),
        }
    }

    /// `expr ≽ margin · I` (`margin > 0` makes it strict: the re-check then
    /// demands a positive smallest eigenvalue of `expr`).
    pub fn psd(&mut self, name: impl Into<String>, expr: Affine, margin: f64) {
        let n = expr.shape().0;
        self.lmis.push(Lmi {
            name: name.into(),
            shift: (margin != 0.0).then(|| Affine::constant(DMatrix::identity(n, n) * margin)),
            expr,
            margin,
            strict: margin > 0.0,
        });
    }

    /// `expr ≼ −margin · I`.
    pub fn nsd(&mut self, name: impl Into<String>, expr: Affine, margin: f64) {
        self.psd(name, -expr, margin);
    }

    /// Strict `expr ≻ 0`, handed to the solver as `expr ≽ m I` with
    /// `m = RELATIVE_MARGIN · expr.scale()`.
    pub fn strict_psd(&mut self, name: impl Into<String>, expr: Affine) {
        let margin = RELATIVE_MARGIN * expr.scale();
        self.psd(name, expr, margin);
    }

    /// Strict `expr ≺ 0`.
    pub fn strict_nsd(&mut self, name: impl Into<String>, expr: Affine) {
        self.strict_psd(name, -expr);
    }

    /// Strict `expr ≻ 0`, handed to the solver as `expr ≽ m G(x)` for a
    /// positive semidefinite shape `G` (e.g. the Lyapunov matrix, making the
    /// margin a small decay rate that scales with the solution), with
    /// `m = RELATIVE_MARGIN · expr.scale() / shape.scale()`.
    pub fn strict_psd_shaped(&mut self, name: impl Into<String>, expr: Affine, shape: &Affine) {
        let margin = RELATIVE_MARGIN * expr.scale() / shape.scale();
        self.lmis.push(Lmi {
            name: name.into(),
            shift: Some(shape.clone() * margin),
            expr,
            margin,
            strict: true,
        });
    }

    /// Strict `expr ≺ 0` with a shaped margin.
    pub fn strict_nsd_shaped(&mut self, name: impl Into<String>, expr: Affine, shape: &Affine) {
        self.strict_psd_shaped(name, -expr, shape);
    }

    /// `expr = 0` entrywise (any shape), for normalizations such as
    /// `tr P = n`.
    pub fn equal(&mut self, name: impl Into<String>, expr: Affine) {
        self.equalities.push(Equality {
            name: name.into(),
            expr,
        });
    }

    /// `t ≤ det(Q)^(1/n)` for a symmetric `n×n` expression `Q`, via a lower
    /// triangular `Δ` with `[[Q, Δ], [Δᵀ, diag Δ]] ≽ 0` and
    /// `t ≤ (Π Δ_ii)^(1/n)` (Ben-Tal & Nemirovski). Returns `t`; maximizing
    /// it maximizes the volume of `{x : xᵀ Q⁻¹ x ≤ 1}`.
    pub fn det_root(&mut self, name: &str, q: &Affine) -> Scalar {
        let n = q.shape().0;
        let delta = self.matrix(n, n);
        let lower = Affine::block(
            &(0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| {
                            if j <= i {
                                Affine::from(delta.entry(i, j))
                            } else {
                                Affine::zeros(1, 1)
                            }
                        })
                        .collect()
                })
                .collect::<Vec<_>>(),
        );
        let diag = Affine::diagonal(&(0..n).map(|i| delta.entry(i, i)).collect::<Vec<_>>());
        self.psd(
            format!("{name}: [[Q, Δ], [Δᵀ, diag Δ]]"),
            Affine::sym_block(q.clone(), lower, diag),
            0.0,
        );
        let t = self.scalar();
        self.geo_means.push(GeoMean {
            name: format!("{name}: t <= (Π Δii)^(1/n)"),
            u: (0..n).map(|i| Affine::from(delta.entry(i, i))).collect(),
            w: Affine::from(t),
        });
        t
    }

    /// Minimize a 1×1 expression (its constant part is dropped).
    pub fn minimize(&mut self, objective: &Affine) {
        self.cost.iter_mut().for_each(|c| *c = 0.0);
        for (k, f) in &objective.terms {
            self.cost[*k] = f[(0, 0)];
        }
    }

    pub fn maximize(&mut self, objective: &Affine) {
        self.minimize(&-objective.clone());
    }
}

fn check_symmetric(name: &str, e: &Affine) -> Result<(), LmiError> {
    let asym = |f: &DMatrix<f64>| (f - f.transpose()).amax() / f.amax().max(f64::MIN_POSITIVE);
    let asymmetry = std::iter::once(&e.constant)
        .chain(e.terms.iter().map(|(_, f)| f))
        .map(asym)
        .fold(0.0, f64::max);
    if asymmetry > 1e-9 {
        return Err(LmiError::NotSymmetric {
            name: name.to_owned(),
            asymmetry,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sym_var_entries_are_in_svec_order() {
        let mut p = Problem::new();
        let _ = p.scalar();
        let s = p.symmetric(3);
        let idx: Vec<usize> = [(0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2)]
            .iter()
            .map(|&(i, j)| s.entry(i, j).index())
            .collect();
        assert_eq!(idx, vec![1, 2, 3, 4, 5, 6]);
        assert_eq!(s.entry(2, 0), s.entry(0, 2));
    }

    #[test]
    fn expressions_evaluate_like_matrices() {
        let mut p = Problem::new();
        let s = p.symmetric(2);
        let y = p.matrix(1, 2);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0]);
        let e = s.expr().rmul(&a).sym();
        let x = [1.0, 0.5, 2.0, 7.0, 8.0];
        let pv = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.5, 2.0]);
        let expect = &pv * &a + a.transpose() * &pv;
        assert!((e.value(&x) - expect).amax() < 1e-14);
        let blk = Affine::sym_block(
            s.expr(),
            y.expr().transpose(),
            Affine::identity_times(1, y.entry(0, 0)),
        );
        let v = blk.value(&x);
        assert_eq!(v.shape(), (3, 3));
        assert_eq!(v[(0, 2)], 7.0);
        assert_eq!(v[(2, 1)], 8.0);
        assert_eq!(v[(2, 2)], 7.0);
    }

    #[test]
    fn patterned_variables_share_scalars() {
        let mut p = Problem::new();
        // Rows 0 and 1 equal, (2, 2) free, the rest zero.
        let e = p.patterned(3, 3, |i, j| match (i, j) {
            (0 | 1, j) => Some(j),
            (2, 2) => Some(9),
            _ => None,
        });
        assert_eq!(p.n_vars(), 4);
        let v = e.value(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(v.row(0), v.row(1));
        assert_eq!(v[(0, 2)], 3.0);
        assert_eq!(v[(2, 2)], 4.0);
        assert_eq!(v[(2, 0)], 0.0);
    }
}
