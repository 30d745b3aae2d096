//! The f64 re-check of every constraint at a returned point.

use super::expr::{Affine, MatVar, Scalar, SymVar};
use super::problem::{Equality, GeoMean, Lmi, Problem};
use nalgebra::DMatrix;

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

impl Problem {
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
