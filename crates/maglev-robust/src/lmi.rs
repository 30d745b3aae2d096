//! The LMI layer: decision variables, affine matrix expressions, `≽`/`≼`
//! constraints with a margin, a linear objective, and their one mapping onto
//! clarabel's conic standard form (or, for small problems of LMIs only,
//! onto the dense interior-point method of [`crate::sdp`]:
//! [`Backend::Dense`]).
//!
//! An LMI `F(x) = F0 + Σ_k x_k F_k ≽ m I` becomes the slack
//! `s = b − A x = svec(F(x) − m I)` in `PSDTriangleConeT(n)`, where `svec`
//! takes the upper triangle column by column — (0,0), (0,1), (1,1), (0,2), … —
//! and multiplies off-diagonal entries by √2 (clarabel's convention, which
//! makes `⟨svec X, svec Y⟩ = tr(XY)`). [`svec_into`] is the only place that
//! knows this order; every constraint goes through it.
//!
//! A returned point is never trusted because of the solver's status: every
//! constraint is re-evaluated in f64 at the returned `x` and its smallest
//! eigenvalue reported ([`Check`]). A [`Solution`] is `verified` only when all
//! checks hold.
//!
//! ```
//! use maglev_robust::lmi::{Affine, Problem};
//! use nalgebra::DMatrix;
//! // λmax of M as min t s.t. t I − M ≽ 0.
//! let m = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
//! let mut p = Problem::new();
//! let t = p.scalar();
//! p.psd("t I - M", Affine::identity_times(2, t) - Affine::constant(m), 0.0);
//! p.minimize(&Affine::from(t));
//! let sol = p.solve().unwrap();
//! assert!(sol.verified());
//! assert!((sol.scalar(t) - 3.0).abs() < 1e-6);
//! ```

use crate::sdp;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultInfo, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverError, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};
use std::ops::{Add, Mul, Neg, Sub};

/// A scalar decision variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Scalar(usize);

impl Scalar {
    /// Position of the variable in the solver's `x`.
    pub fn index(self) -> usize {
        self.0
    }
}

/// A symmetric `n×n` matrix variable: `n(n+1)/2` scalars, stored in `svec`
/// order (upper triangle column by column).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SymVar {
    n: usize,
    first: usize,
}

impl SymVar {
    pub fn size(&self) -> usize {
        self.n
    }

    /// The scalar holding entries `(i, j)` and `(j, i)`.
    pub fn entry(&self, i: usize, j: usize) -> Scalar {
        let (r, c) = if i <= j { (i, j) } else { (j, i) };
        Scalar(self.first + c * (c + 1) / 2 + r)
    }

    /// The matrix as an affine expression (`Σ p_ij (E_ij + E_ji)`).
    pub fn expr(&self) -> Affine {
        let n = self.n;
        let mut terms = Vec::with_capacity(n * (n + 1) / 2);
        for c in 0..n {
            for r in 0..=c {
                let mut e = DMatrix::zeros(n, n);
                e[(r, c)] = 1.0;
                e[(c, r)] = 1.0;
                terms.push((self.entry(r, c).0, e));
            }
        }
        Affine {
            constant: DMatrix::zeros(n, n),
            terms,
        }
    }
}

/// A general `rows×cols` matrix variable, stored column by column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MatVar {
    rows: usize,
    cols: usize,
    first: usize,
}

impl MatVar {
    pub fn shape(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    pub fn entry(&self, i: usize, j: usize) -> Scalar {
        Scalar(self.first + j * self.rows + i)
    }

    pub fn expr(&self) -> Affine {
        let mut terms = Vec::with_capacity(self.rows * self.cols);
        for j in 0..self.cols {
            for i in 0..self.rows {
                let mut e = DMatrix::zeros(self.rows, self.cols);
                e[(i, j)] = 1.0;
                terms.push((self.entry(i, j).0, e));
            }
        }
        Affine {
            constant: DMatrix::zeros(self.rows, self.cols),
            terms,
        }
    }
}

/// An affine matrix expression `F0 + Σ_k x_k F_k` in the decision variables.
///
/// Terms are kept sorted by variable with one coefficient matrix each.
#[derive(Debug, Clone, PartialEq)]
pub struct Affine {
    constant: DMatrix<f64>,
    terms: Vec<(usize, DMatrix<f64>)>,
}

impl Affine {
    /// A constant matrix.
    pub fn constant(m: DMatrix<f64>) -> Self {
        Self {
            constant: m,
            terms: Vec::new(),
        }
    }

    pub fn zeros(rows: usize, cols: usize) -> Self {
        Self::constant(DMatrix::zeros(rows, cols))
    }

    /// `x I_n` for a scalar variable `x`.
    pub fn identity_times(n: usize, x: Scalar) -> Self {
        Self {
            constant: DMatrix::zeros(n, n),
            terms: vec![(x.0, DMatrix::identity(n, n))],
        }
    }

    /// `c · M` for a scalar variable `c` and a constant matrix `M`.
    pub fn scalar_times(x: Scalar, m: DMatrix<f64>) -> Self {
        let (r, c) = m.shape();
        Self {
            constant: DMatrix::zeros(r, c),
            terms: vec![(x.0, m)],
        }
    }

    /// `diag(x_1, …, x_n)`.
    pub fn diagonal(xs: &[Scalar]) -> Self {
        let n = xs.len();
        xs.iter()
            .enumerate()
            .map(|(k, &x)| {
                let mut e = DMatrix::zeros(n, n);
                e[(k, k)] = 1.0;
                Self::scalar_times(x, e)
            })
            .fold(Self::zeros(n, n), |acc, t| acc + t)
    }

    pub fn shape(&self) -> (usize, usize) {
        self.constant.shape()
    }

    /// The variables this expression depends on, ascending.
    pub fn variables(&self) -> impl Iterator<Item = Scalar> + '_ {
        self.terms.iter().map(|(k, _)| Scalar(*k))
    }

    /// `F0`.
    pub fn constant_part(&self) -> &DMatrix<f64> {
        &self.constant
    }

    /// The value at `x`.
    pub fn value(&self, x: &[f64]) -> DMatrix<f64> {
        let mut v = self.constant.clone();
        for (k, f) in &self.terms {
            add_scaled(&mut v, x[*k], f);
        }
        v
    }

    /// A bound on the size of the terms at `x`: `‖F0‖ + Σ |x_k| ‖F_k‖`
    /// (Frobenius), the scale of the round-off in [`Affine::value`].
    pub fn magnitude(&self, x: &[f64]) -> f64 {
        self.constant.norm()
            + self
                .terms
                .iter()
                .map(|(k, f)| x[*k].abs() * f.norm())
                .sum::<f64>()
    }

    /// The size of the expression's data: `‖F0‖` when it has a constant
    /// part, else the largest `‖F_k‖` (Frobenius); 1 for the zero expression.
    pub fn scale(&self) -> f64 {
        let c = self.constant.norm();
        if c > 0.0 {
            return c;
        }
        let t = self.terms.iter().map(|(_, f)| f.norm()).fold(0.0, f64::max);
        if t > 0.0 {
            t
        } else {
            1.0
        }
    }

    fn map(&self, f: impl Fn(&DMatrix<f64>) -> DMatrix<f64>) -> Self {
        Self {
            constant: f(&self.constant),
            terms: self.terms.iter().map(|(k, m)| (*k, f(m))).collect(),
        }
    }

    /// `M · F(x)`.
    pub fn lmul(&self, m: &DMatrix<f64>) -> Self {
        self.map(|f| m * f)
    }

    /// `F(x) · M`.
    pub fn rmul(&self, m: &DMatrix<f64>) -> Self {
        self.map(|f| f * m)
    }

    pub fn transpose(&self) -> Self {
        self.map(|f| f.transpose())
    }

    /// `tr F(x)` as a 1×1 expression.
    pub fn trace(&self) -> Affine {
        Affine {
            constant: DMatrix::from_element(1, 1, self.constant.trace()),
            terms: self
                .terms
                .iter()
                .map(|(k, f)| (*k, DMatrix::from_element(1, 1, f.trace())))
                .collect(),
        }
    }

    /// `F + Fᵀ`.
    pub fn sym(&self) -> Self {
        self.clone() + self.transpose()
    }

    /// `Mᵀ F M`, a congruence.
    pub fn congruence(&self, m: &DMatrix<f64>) -> Self {
        let mt = m.transpose();
        self.map(|f| &mt * f * m)
    }

    /// The block matrix `[[B_00, B_01, …], [B_10, …], …]`; the blocks of a
    /// block row share their row count and those of a block column their
    /// column count.
    ///
    /// # Panics
    /// When the block shapes do not fit together.
    pub fn block(blocks: &[Vec<Affine>]) -> Self {
        let heights: Vec<usize> = blocks.iter().map(|row| row[0].shape().0).collect();
        let widths: Vec<usize> = blocks[0].iter().map(|b| b.shape().1).collect();
        let (rows, cols) = (heights.iter().sum(), widths.iter().sum());
        let mut vars: Vec<usize> = blocks
            .iter()
            .flatten()
            .flat_map(|b| b.terms.iter().map(|(k, _)| *k))
            .collect();
        vars.sort_unstable();
        vars.dedup();
        let mut constant = DMatrix::zeros(rows, cols);
        let mut coeffs: Vec<DMatrix<f64>> = vec![DMatrix::zeros(rows, cols); vars.len()];
        let mut r0 = 0;
        for (bi, row) in blocks.iter().enumerate() {
            assert_eq!(
                row.len(),
                widths.len(),
                "block row {bi} has the wrong length"
            );
            let mut c0 = 0;
            for (bj, b) in row.iter().enumerate() {
                assert_eq!(
                    b.shape(),
                    (heights[bi], widths[bj]),
                    "block ({bi},{bj}) has the wrong shape"
                );
                let (h, w) = b.shape();
                constant.view_mut((r0, c0), (h, w)).copy_from(&b.constant);
                for (k, f) in &b.terms {
                    let slot = vars.binary_search(k).expect("collected above");
                    coeffs[slot].view_mut((r0, c0), (h, w)).copy_from(f);
                }
                c0 += widths[bj];
            }
            r0 += heights[bi];
        }
        Self {
            constant,
            terms: vars.into_iter().zip(coeffs).collect(),
        }
    }

    /// The symmetric block matrix `[[A, B], [Bᵀ, C]]`.
    pub fn sym_block(a: Affine, b: Affine, c: Affine) -> Self {
        let bt = b.transpose();
        Self::block(&[vec![a, b], vec![bt, c]])
    }

    fn merge(mut self, other: &Affine, sign: f64) -> Self {
        assert_eq!(self.shape(), other.shape(), "shapes of a sum differ");
        add_scaled(&mut self.constant, sign, &other.constant);
        let mut out = Vec::with_capacity(self.terms.len() + other.terms.len());
        let mut mine = std::mem::take(&mut self.terms).into_iter().peekable();
        let mut theirs = other.terms.iter().peekable();
        loop {
            match (mine.peek(), theirs.peek()) {
                (Some((a, _)), Some((b, _))) if a == b => {
                    let (k, mut f) = mine.next().expect("peeked");
                    let (_, g) = theirs.next().expect("peeked");
                    add_scaled(&mut f, sign, g);
                    out.push((k, f));
                }
                (Some((a, _)), Some((b, _))) if a < b => out.push(mine.next().expect("peeked")),
                (Some(_), None) => out.push(mine.next().expect("peeked")),
                (_, Some(_)) => {
                    let (k, g) = theirs.next().expect("peeked");
                    out.push((*k, g * sign));
                }
                (None, None) => break,
            }
        }
        self.terms = out;
        self
    }
}

/// `y += c x`, elementwise.
fn add_scaled(y: &mut DMatrix<f64>, c: f64, x: &DMatrix<f64>) {
    y.iter_mut().zip(x.iter()).for_each(|(a, b)| *a += c * b);
}

impl From<Scalar> for Affine {
    /// The 1×1 expression `x`.
    fn from(x: Scalar) -> Self {
        Affine::identity_times(1, x)
    }
}

impl Add for Affine {
    type Output = Affine;
    fn add(self, rhs: Affine) -> Affine {
        self.merge(&rhs, 1.0)
    }
}

impl Sub for Affine {
    type Output = Affine;
    fn sub(self, rhs: Affine) -> Affine {
        self.merge(&rhs, -1.0)
    }
}

impl Neg for Affine {
    type Output = Affine;
    fn neg(self) -> Affine {
        self * -1.0
    }
}

impl Mul<f64> for Affine {
    type Output = Affine;
    fn mul(self, c: f64) -> Affine {
        self.map(|f| f * c)
    }
}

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
struct Lmi {
    name: String,
    expr: Affine,
    shift: Option<Affine>,
    margin: f64,
    strict: bool,
}

impl Lmi {
    /// What the solver is given, `F(x) − S(x) ≽ 0`, after checking that it
    /// is square and symmetric and the margin valid.
    fn solver_form(&self) -> Result<Affine, LmiError> {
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
struct Equality {
    name: String,
    expr: Affine,
}

/// The hypograph of a geometric mean: `Π u_i^(1/n) ≥ |w|`, `u ≥ 0`.
#[derive(Debug, Clone)]
struct GeoMean {
    name: String,
    u: Vec<Affine>,
    w: Affine,
}

/// The solver a [`Problem`] is handed to.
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
}

impl Backend {
    pub fn describe(self) -> &'static str {
        match self {
            Backend::Clarabel => "clarabel",
            Backend::Dense => "the dense interior-point method",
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
    n_vars: usize,
    cost: Vec<f64>,
    lmis: Vec<Lmi>,
    equalities: Vec<Equality>,
    geo_means: Vec<GeoMean>,
    options: SolveOptions,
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

    /// Maps the problem onto clarabel, solves it and re-checks every
    /// constraint at the returned point.
    pub fn solve(&self) -> Result<Solution, LmiError> {
        let feasibility = self.cost.iter().all(|c| *c == 0.0);
        if self.options.backend == Backend::Dense {
            return self.solve_dense();
        }
        let sol = self.solve_once(self.options.early_stop && feasibility)?;
        if sol.status == "CallbackTerminated" && !sol.verified() {
            return self.solve_once(false);
        }
        Ok(sol)
    }

    fn solve_once(&self, early_stop: bool) -> Result<Solution, LmiError> {
        let (a, data) = self.standard_form()?;
        let settings = DefaultSettingsBuilder::default()
            .max_iter(self.options.max_iter)
            .tol_gap_abs(self.options.tol)
            .tol_gap_rel(self.options.tol)
            .tol_feas(self.options.tol)
            .direct_solve_method(self.options.linear_solver.to_owned())
            .max_threads(1)
            .verbose(self.options.verbose)
            .build()
            .expect("the layer's settings are valid");
        let p = CscMatrix::zeros((self.n_vars, self.n_vars));
        let mut solver = DefaultSolver::new(&p, &self.cost, &a, &data.b, &data.cones, settings)?;
        if early_stop {
            // Residual negligible and κ/τ small: the iterate is a point, not
            // an infeasibility certificate in the making.
            solver.set_termination_callback(|info: &DefaultInfo<f64>| {
                info.iterations >= 3 && info.res_primal < 1e-10 && info.ktratio < 1.0
            });
        }
        solver.solve();
        let s = &solver.solution;
        let checks = self.check(&s.x);
        Ok(Solution {
            status: format!("{:?}", s.status),
            objective: self.cost.iter().zip(&s.x).map(|(c, x)| c * x).sum(),
            iterations: s.iterations,
            x: s.x.clone(),
            checks,
        })
    }

    /// The dense backend ([`sdp`]): each LMI (with its shift) one block,
    /// divided by its largest data matrix; a feasibility problem stops at
    /// the first strictly feasible point.
    fn solve_dense(&self) -> Result<Solution, LmiError> {
        if !self.equalities.is_empty() {
            return Err(LmiError::Unsupported("equality constraints"));
        }
        if !self.geo_means.is_empty() {
            return Err(LmiError::Unsupported("geometric-mean cones"));
        }
        let mut blocks = Vec::with_capacity(self.lmis.len());
        for lmi in &self.lmis {
            let e = lmi.solver_form()?;
            // The largest data matrix: the strict margins make `F0` tiny.
            let scale = e
                .terms
                .iter()
                .map(|(_, f)| f.norm())
                .fold(e.constant.norm(), f64::max)
                .max(f64::MIN_POSITIVE);
            // Affine keeps one term per variable, as a block wants.
            blocks.push(sdp::Block {
                c: &e.constant / scale,
                a: e.terms.iter().map(|(k, f)| (*k, -f / scale)).collect(),
            });
        }
        let problem = sdp::Sdp::new(&blocks, -DVector::from_column_slice(&self.cost));
        let settings = sdp::Settings {
            max_iter: self.options.max_iter,
            tol: self.options.tol,
        };
        let out = if self.cost.iter().all(|c| *c == 0.0) {
            problem.feasibility(&settings)
        } else {
            problem.solve(&settings)
        };
        let x: Vec<f64> = out.y.iter().copied().collect();
        Ok(Solution {
            status: out.status.name().to_owned(),
            objective: self.cost.iter().zip(&x).map(|(c, x)| c * x).sum(),
            iterations: out.iterations,
            checks: self.check(&x),
            x,
        })
    }

    /// The constraints in clarabel's form `s = b − A x ∈ K`.
    fn standard_form(&self) -> Result<(CscMatrix<f64>, StandardForm), LmiError> {
        let mut out = StandardForm::default();
        for eq in &self.equalities {
            out.push_equality(&eq.expr);
        }
        for lmi in &self.lmis {
            out.push_lmi(&lmi.solver_form()?);
        }
        for g in &self.geo_means {
            out.push_geo_mean(g);
        }
        let a = CscMatrix::new_from_triplets(
            out.b.len(),
            self.n_vars,
            std::mem::take(&mut out.rows),
            std::mem::take(&mut out.cols),
            std::mem::take(&mut out.vals),
        );
        Ok((a, out))
    }

    /// A point found without the solver (e.g. in closed form), re-checked
    /// in f64 like a solver's; `source` takes the place of the status.
    pub fn evaluate(&self, x: Vec<f64>, source: &str) -> Solution {
        Solution {
            status: source.to_owned(),
            objective: self.cost.iter().zip(&x).map(|(c, x)| c * x).sum(),
            iterations: 0,
            checks: self.check(&x),
            x,
        }
    }

    /// Re-evaluates every constraint in f64 at `x`.
    pub fn check(&self, x: &[f64]) -> Vec<Check> {
        let mut checks: Vec<Check> = self
            .lmis
            .iter()
            .map(|l| check_lmi(l, x, self.options.tol))
            .collect();
        checks.extend(self.equalities.iter().map(|e| check_equality(e, x)));
        checks.extend(self.geo_means.iter().map(|g| check_geo_mean(g, x)));
        checks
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

#[derive(Default)]
struct StandardForm {
    b: Vec<f64>,
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl StandardForm {
    /// `s = svec(F(x)) = svec(F0) + Σ x_k svec(F_k)`, so `b = svec(F0)` and
    /// column `k` of `A` is `−svec(F_k)`. A 1×1 LMI is a nonnegative-cone row.
    fn push_lmi(&mut self, e: &Affine) {
        let n = e.shape().0;
        let row0 = self.b.len();
        svec_into(&e.constant, &mut self.b);
        let mut packed = Vec::with_capacity(n * (n + 1) / 2);
        for (k, f) in &e.terms {
            packed.clear();
            svec_into(f, &mut packed);
            for (r, v) in packed.iter().enumerate() {
                if *v != 0.0 {
                    self.rows.push(row0 + r);
                    self.cols.push(*k);
                    self.vals.push(-v);
                }
            }
        }
        self.cones.push(if n == 1 {
            SupportedConeT::NonnegativeConeT(1)
        } else {
            SupportedConeT::PSDTriangleConeT(n)
        });
    }

    /// `s = vec F(x)` in the zero cone.
    fn push_equality(&mut self, e: &Affine) {
        let (rows, cols) = e.shape();
        let row0 = self.b.len();
        self.b.extend(e.constant.iter());
        for (k, f) in &e.terms {
            for (r, v) in f.iter().enumerate() {
                if *v != 0.0 {
                    self.rows.push(row0 + r);
                    self.cols.push(*k);
                    self.vals.push(-v);
                }
            }
        }
        self.cones.push(SupportedConeT::ZeroConeT(rows * cols));
    }

    /// `s = (u_1(x), …, u_n(x), w(x))` in `GenPowerConeT([1/n; n], 1)`.
    fn push_geo_mean(&mut self, g: &GeoMean) {
        for e in g.u.iter().chain(std::iter::once(&g.w)) {
            let row = self.b.len();
            self.b.push(e.constant[(0, 0)]);
            for (k, f) in &e.terms {
                self.rows.push(row);
                self.cols.push(*k);
                self.vals.push(-f[(0, 0)]);
            }
        }
        let n = g.u.len();
        self.cones
            .push(SupportedConeT::GenPowerConeT(vec![1.0 / n as f64; n], 1));
    }
}

/// Appends `svec(m)`: the upper triangle of the symmetric `m` column by
/// column, off-diagonal entries times √2 — clarabel's `PSDTriangleConeT`
/// layout.
pub fn svec_into(m: &DMatrix<f64>, out: &mut Vec<f64>) {
    let n = m.nrows();
    for c in 0..n {
        for r in 0..=c {
            out.push(if r == c {
                m[(r, c)]
            } else {
                std::f64::consts::SQRT_2 * 0.5 * (m[(r, c)] + m[(c, r)])
            });
        }
    }
}

/// The inverse of [`svec_into`] for an `n×n` matrix.
pub fn smat(v: &[f64], n: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut idx = 0;
    for c in 0..n {
        for r in 0..=c {
            let x = if r == c {
                v[idx]
            } else {
                v[idx] * std::f64::consts::FRAC_1_SQRT_2
            };
            m[(r, c)] = x;
            m[(c, r)] = x;
            idx += 1;
        }
    }
    m
}

/// The f64 re-check of one constraint at the returned point.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Check {
    pub name: String,
    pub size: usize,
    /// Smallest eigenvalue of `F(x)` (for a geometric mean:
    /// `min(Π u^(1/n) − |w|, min u)`).
    pub min_eigenvalue: f64,
    /// The margin that was asked for.
    pub margin: f64,
    /// Strict: the round-off bound of the evaluation,
    /// `8 n ε (‖F0‖ + Σ|x_k|‖F_k‖)`; non-strict: at least
    /// `10 tol (1 + ‖F0‖ + Σ|x_k|‖F_k‖)` with the solver's tolerance.
    pub tolerance: f64,
    /// Strict constraints: `min_eigenvalue > tolerance`; non-strict:
    /// `min_eigenvalue ≥ −tolerance`.
    pub holds: bool,
}

fn check_lmi(l: &Lmi, x: &[f64], solver_tol: f64) -> Check {
    let value = l.expr.value(x);
    let n = value.nrows();
    let sym = (&value + value.transpose()) * 0.5;
    let min_eigenvalue = min_eigenvalue(&sym);
    let magnitude = l.expr.magnitude(x);
    let rounding = 8.0 * n as f64 * f64::EPSILON * magnitude;
    // A strict LMI must hold beyond round-off; a non-strict one (active at
    // an optimum) to the solver's feasibility tolerance.
    let tolerance = if l.strict {
        rounding
    } else {
        rounding.max(10.0 * solver_tol * (1.0 + magnitude))
    };
    let holds = if l.strict {
        min_eigenvalue > tolerance
    } else {
        min_eigenvalue >= -tolerance
    };
    Check {
        name: l.name.clone(),
        size: n,
        min_eigenvalue,
        margin: l.margin,
        tolerance,
        holds: holds && min_eigenvalue.is_finite(),
    }
}

fn check_equality(e: &Equality, x: &[f64]) -> Check {
    let residual = e.expr.value(x).amax();
    let tolerance = 1e-6 * (1.0 + e.expr.magnitude(x));
    Check {
        name: e.name.clone(),
        size: e.expr.shape().0 * e.expr.shape().1,
        // For an equality: minus the largest residual.
        min_eigenvalue: -residual,
        margin: 0.0,
        tolerance,
        holds: residual <= tolerance,
    }
}

fn check_geo_mean(g: &GeoMean, x: &[f64]) -> Check {
    let u: Vec<f64> = g.u.iter().map(|e| e.value(x)[(0, 0)]).collect();
    let w = g.w.value(x)[(0, 0)];
    let n = u.len() as f64;
    let min_u = u.iter().copied().fold(f64::INFINITY, f64::min);
    let mean = u.iter().map(|v| v.max(0.0).powf(1.0 / n)).product::<f64>();
    let min_eigenvalue = (mean - w.abs()).min(min_u);
    let tolerance = 1e-7 * (1.0 + w.abs());
    Check {
        name: g.name.clone(),
        size: u.len() + 1,
        min_eigenvalue,
        margin: 0.0,
        tolerance,
        holds: min_eigenvalue >= -tolerance,
    }
}

/// Smallest eigenvalue of a symmetric matrix.
pub fn min_eigenvalue(m: &DMatrix<f64>) -> f64 {
    m.symmetric_eigenvalues()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
}

/// Largest eigenvalue of a symmetric matrix.
pub fn max_eigenvalue(m: &DMatrix<f64>) -> f64 {
    m.symmetric_eigenvalues()
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max)
}

/// What clarabel returned, re-checked.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Solution {
    /// clarabel's status (`Solved`, `PrimalInfeasible`, …), for the record
    /// only: it proves nothing.
    pub status: String,
    pub objective: f64,
    pub iterations: u32,
    #[serde(skip)]
    pub x: Vec<f64>,
    pub checks: Vec<Check>,
}

impl Solution {
    /// Every constraint holds at `x` in f64.
    pub fn verified(&self) -> bool {
        self.checks.iter().all(|c| c.holds)
    }

    /// The clarabel status reports a solution (`Solved` or `AlmostSolved`).
    pub fn solver_claims_solved(&self) -> bool {
        self.status == "Solved" || self.status == "AlmostSolved"
    }

    /// The clarabel status reports (near) primal infeasibility.
    pub fn solver_claims_infeasible(&self) -> bool {
        self.status.contains("PrimalInfeasible")
    }

    pub fn scalar(&self, v: Scalar) -> f64 {
        self.x[v.0]
    }

    pub fn sym(&self, v: &SymVar) -> DMatrix<f64> {
        DMatrix::from_fn(v.n, v.n, |i, j| self.x[v.entry(i, j).0])
    }

    pub fn mat(&self, v: &MatVar) -> DMatrix<f64> {
        DMatrix::from_fn(v.rows, v.cols, |i, j| self.x[v.entry(i, j).0])
    }

    pub fn eval(&self, e: &Affine) -> DMatrix<f64> {
        e.value(&self.x)
    }

    /// The first constraint that does not hold, if any.
    pub fn first_failure(&self) -> Option<&Check> {
        self.checks.iter().find(|c| !c.holds)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svec_follows_clarabel_order_and_scaling() {
        // (0,0), (0,1), (1,1), (0,2), (1,2), (2,2); off-diagonals × √2.
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 4.0, 2.0, 3.0, 5.0, 4.0, 5.0, 6.0]);
        let mut v = Vec::new();
        svec_into(&m, &mut v);
        let r2 = std::f64::consts::SQRT_2;
        let expect = [1.0, 2.0 * r2, 3.0, 4.0 * r2, 5.0 * r2, 6.0];
        for (a, b) in v.iter().zip(expect) {
            assert!((a - b).abs() < 1e-15);
        }
        // Round trip to round-off (√2 · 1/√2 is not exactly 1 in f64).
        assert!((smat(&v, 3) - &m).amax() < 1e-14);
        // The inner product is preserved: ⟨svec X, svec X⟩ = tr(X²).
        let ip: f64 = v.iter().map(|x| x * x).sum();
        assert!((ip - (&m * &m).trace()).abs() < 1e-12);
    }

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

    #[test]
    fn nonsymmetric_lmi_is_rejected() {
        let mut p = Problem::new();
        let y = p.matrix(2, 2);
        p.psd("Y", y.expr(), 0.0);
        assert!(matches!(p.solve(), Err(LmiError::NotSymmetric { .. })));
    }
}

#[cfg(test)]
mod dense_tests {
    use super::*;

    /// A stable, non-normal 4×4 matrix (upper triangular but for one small
    /// entry).
    fn stable() -> DMatrix<f64> {
        DMatrix::from_row_slice(
            4,
            4,
            &[
                -1.0, 5.0, 0.0, 0.3, 0.0, -2.0, 3.0, 0.0, 0.01, 0.0, -0.5, 1.0, 0.0, 0.0, 0.0, -3.0,
            ],
        )
    }

    /// `AᵀP + PA = −I` through the Kronecker form
    /// `(I ⊗ Aᵀ + Aᵀ ⊗ I) vec P = −vec I`.
    fn lyapunov(a: &DMatrix<f64>) -> DMatrix<f64> {
        let n = a.nrows();
        let i = DMatrix::<f64>::identity(n, n);
        let k = i.kronecker(&a.transpose()) + a.transpose().kronecker(&i);
        let rhs = -DVector::from_column_slice(i.as_slice());
        let v = k.lu().solve(&rhs).expect("A and -A share no eigenvalue");
        DMatrix::from_column_slice(n, n, v.as_slice())
    }

    fn with(backend: Backend) -> Problem {
        Problem::with_options(SolveOptions {
            backend,
            ..SolveOptions::default()
        })
    }

    /// min tr P s.t. AᵀP + PA + I ≼ 0: every feasible P dominates the
    /// Lyapunov solution, so it is the optimum. Both backends reach it to
    /// 1e-6 relative (the solvers' tolerance is 1e-8 on a problem with
    /// entries of order 1).
    #[test]
    fn both_backends_find_the_lyapunov_solution() {
        let a = stable();
        assert!(a.complex_eigenvalues().iter().all(|l| l.re < 0.0));
        let want = lyapunov(&a);
        for backend in [Backend::Dense, Backend::Clarabel] {
            let mut prob = with(backend);
            let p = prob.symmetric(4).expr();
            let lmi = p.lmul(&a.transpose()).sym() + Affine::constant(DMatrix::identity(4, 4));
            prob.nsd("AᵀP + PA + I", lmi, 0.0);
            prob.minimize(&p.trace());
            let sol = prob.solve().unwrap();
            assert!(sol.verified(), "{backend:?}: {}", sol.status);
            let got = sol.eval(&p);
            assert!(
                (&got - &want).norm() < 1e-6 * want.norm(),
                "{backend:?}: {got} vs {want}"
            );
        }
    }

    /// A Lyapunov matrix with P ≽ I exists for a stable A and not for an
    /// unstable one; the dense backend's feasibility answer says which, and
    /// its point passes the f64 re-check.
    #[test]
    fn dense_feasibility_tells_stable_from_unstable() {
        for (shift, stable_loop) in [(0.0, true), (1.0, false)] {
            let a = stable() + DMatrix::identity(4, 4) * shift;
            let mut prob = with(Backend::Dense);
            let p = prob.symmetric(4).expr();
            prob.psd(
                "P - I",
                p.clone() - Affine::constant(DMatrix::identity(4, 4)),
                0.0,
            );
            prob.strict_nsd("AᵀP + PA", p.lmul(&a.transpose()).sym());
            let sol = prob.solve().unwrap();
            assert_eq!(sol.verified(), stable_loop, "shift {shift}: {}", sol.status);
            assert_eq!(
                sol.solver_claims_infeasible(),
                !stable_loop,
                "shift {shift}"
            );
        }
    }

    /// An infeasible optimization (no infeasibility detection there): the
    /// iteration ends without a verified point instead of claiming one.
    #[test]
    fn dense_optimization_of_an_infeasible_problem_is_not_verified() {
        let a = stable() + DMatrix::identity(4, 4) * 1.0;
        let mut prob = with(Backend::Dense);
        let p = prob.symmetric(4).expr();
        let lmi = p.lmul(&a.transpose()).sym() + Affine::constant(DMatrix::identity(4, 4));
        prob.nsd("AᵀP + PA + I", lmi, 0.0);
        prob.minimize(&p.trace());
        let sol = prob.solve().unwrap();
        assert!(!sol.verified(), "{}", sol.status);
        assert!(!sol.solver_claims_solved(), "{}", sol.status);
    }

    #[test]
    fn dense_backend_refuses_what_it_cannot_pose() {
        let mut prob = with(Backend::Dense);
        let p = prob.symmetric(2).expr();
        prob.psd("P", p.clone(), 0.0);
        prob.equal(
            "tr P = 2",
            p.trace() - Affine::constant(DMatrix::from_element(1, 1, 2.0)),
        );
        let err = prob.solve().unwrap_err();
        assert!(err.to_string().contains("equality"), "{err}");
    }
}
