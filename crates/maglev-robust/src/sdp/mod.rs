//! A dense primal–dual interior-point method for small block-diagonal
//! semidefinite programs: the LMI layer's second backend
//! ([`Backend::Dense`](crate::lmi::Backend)).
//!
//! clarabel solves any conic program through a sparse KKT system; for the
//! synthesis LMIs (a few dozen scalars, a few dozen 8×8 blocks) that system
//! is nearly dense and its sparse machinery dominates the time. Here the
//! Newton system is the `m×m` Schur complement
//! `M_ij = Σ_b ⟨G_bᵀA_biG_b, G_bᵀA_bjG_b⟩`, a Gram matrix built from the
//! Nesterov–Todd scaling `W_b = G_bG_bᵀ` of each block, and the rest is
//! eigenvalue and Cholesky work on the blocks themselves.
//!
//! The problem is the dual standard form
//! `maximize bᵀy  s.t.  S_b = C_b − Σ_i y_i A_bi ≽ 0` for every block `b`,
//! with the primal `minimize Σ ⟨C_b, X_b⟩ s.t. Σ_b ⟨A_bi, X_b⟩ = b_i,
//! X_b ≽ 0`. The iteration is infeasible-start Mehrotra predictor–corrector
//! in the NT direction (Todd, Toh & Tütüncü, SIAM J. Optim. 8, 1998), as in
//! SDPT3. [`Sdp::feasibility`] answers "is there `y` with every
//! `S_b ≻ 0`?" with the same iteration for `b = 0`: it stops at the first
//! `y` at which every block has a Cholesky factor, or at a Farkas
//! certificate `X ≽ 0`, `A(X) ≈ 0`, `⟨C, X⟩ < 0`. (Maximizing a common
//! margin `t` instead converges slowly on the synthesis LMIs, whose
//! solutions span seven decades.)
//!
//! Nothing returned here is trusted: the layer re-checks every constraint
//! in f64 at the returned `y`.
//!
//! The iteration (scaling, predictor–corrector, step lengths) is here, one
//! for every representation of the blocks; what it asks of them
//! (residuals, the starting point, the Newton system) is the private trait
//! `Blocks`, implemented for dense data in `svec` form ([`Sdp`], `dense`)
//! and for data given as low-rank terms ([`structured`]), where the Schur
//! complement costs far less.
//!
//! ```
//! use maglev_robust::sdp::{Block, Sdp, Settings, Status};
//! use nalgebra::{DMatrix, DVector};
//! // λmax(M) = min t s.t. t I − M ≽ 0: maximize −t with S = −M − t(−I).
//! let m = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
//! let block = Block { c: -m, a: vec![(0, -DMatrix::identity(2, 2))] };
//! let out = Sdp::new(&[block], DVector::from_element(1, -1.0)).solve(&Settings::default());
//! assert_eq!(out.status, Status::Solved);
//! assert!((out.y[0] - 3.0).abs() < 1e-7);
//! ```

use nalgebra::{DMatrix, DVector};

mod arrow;
mod dense;
mod step;
pub mod structured;

pub use dense::{Block, Sdp};

/// How the iteration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Gap and both residuals below the tolerance.
    Solved,
    /// [`Sdp::feasibility`]: every block is positive definite at `y`.
    Feasible,
    /// [`Sdp::feasibility`] or [`structured::StructuredSdp::solve`]: an
    /// `X ≽ 0` with `A(X) ≈ 0`, `⟨C, X⟩ < 0`.
    Infeasible,
    MaxIterations,
    /// A scaling or the Schur complement lost definiteness.
    NumericalError,
}

impl Status {
    /// The name the layer reports (clarabel's names where they mean the same).
    pub fn name(self) -> &'static str {
        match self {
            Status::Solved | Status::Feasible => "Solved",
            Status::Infeasible => "PrimalInfeasible",
            Status::MaxIterations => "MaxIterations",
            Status::NumericalError => "NumericalError",
        }
    }
}

/// The last iterate and how it was reached.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub status: Status,
    pub y: DVector<f64>,
    pub iterations: u32,
    /// `Σ ⟨C_b, X_b⟩` and `bᵀy` at the last iterate.
    pub primal_objective: f64,
    pub dual_objective: f64,
}

/// Iteration limit and tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    pub max_iter: u32,
    /// Relative gap and residual tolerance of [`Sdp::solve`].
    pub tol: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            max_iter: 100,
            tol: 1e-8,
        }
    }
}

/// Measures of one iterate, for stopping rules.
struct Progress {
    primal_objective: f64,
    dual_objective: f64,
    /// `‖b − A(X)‖`.
    primal_residual: f64,
    /// `b − A(X)`, the Newton system's primal right-hand side.
    rp: DVector<f64>,
    /// `max_b ‖C_b − A*_b(y) − S_b‖ / (1 + ‖C_b‖)`.
    dual_residual: f64,
}

impl Progress {
    /// From `⟨C, X⟩`, the dual residual and `A(X)` at the iterate `y`.
    fn new(
        primal_objective: f64,
        dual_residual: f64,
        b: &DVector<f64>,
        y: &DVector<f64>,
        ax: DVector<f64>,
    ) -> Self {
        let rp = b - ax;
        Self {
            primal_objective,
            dual_objective: b.dot(y),
            primal_residual: rp.norm(),
            rp,
            dual_residual,
        }
    }

    fn relative_gap(&self) -> f64 {
        (self.primal_objective - self.dual_objective).abs()
            / (1.0 + self.primal_objective.abs() + self.dual_objective.abs())
    }

    /// Gap and both residuals below `tol` (the primal one relative to
    /// `scale = 1 + ‖b‖`).
    fn solved(&self, tol: f64, scale: f64) -> bool {
        self.relative_gap() < tol && self.primal_residual < tol * scale && self.dual_residual < tol
    }

    /// Whether `X` is an approximate Farkas certificate, `⟨C, X⟩ < 0` with
    /// `‖A(X)‖ ≤ 10⁻⁶ |⟨C, X⟩|` (bounded by `‖b‖ + ‖b − A(X)‖`), which no `y`
    /// with every block semidefinite allows: `0 ≤ ⟨S(y), X⟩ = ⟨C, X⟩ − yᵀA(X)`.
    fn farkas(&self, b_norm: f64) -> bool {
        self.primal_objective < 0.0
            && b_norm + self.primal_residual <= 1e-6 * self.primal_objective.abs()
    }
}

/// The NT scaling of one block: `W = G Gᵀ` with `Gᵀ S G = G⁻¹ X G⁻ᵀ = diag(d)`.
struct Scaling {
    g: DMatrix<f64>,
    d: DVector<f64>,
}

impl Scaling {
    /// From `X = L Lᵀ`, `S = R Rᵀ` and the SVD `Rᵀ L = U diag(d) Vᵀ`:
    /// `G = L V diag(d)^(-1/2)`.
    fn new(x: &DMatrix<f64>, s: &DMatrix<f64>) -> Option<Self> {
        let l = x.clone().cholesky()?.unpack();
        let r = s.clone().cholesky()?.unpack();
        let svd = (r.transpose() * &l).try_svd(false, true, f64::EPSILON, 0)?;
        let d = svd.singular_values;
        if d.iter().any(|&v| v <= 0.0 || v.is_nan()) {
            return None;
        }
        let mut g = l * svd.v_t?.transpose();
        for (j, mut col) in g.column_iter_mut().enumerate() {
            col /= d[j].sqrt();
        }
        Some(Self { g, d })
    }

    /// The largest `α ≤ cap` with `diag(d) + α Δ ≽ 0`, from below to
    /// [`step`]'s bracket width.
    fn max_step(&self, delta: &DMatrix<f64>, cap: f64) -> f64 {
        let n = self.d.len();
        let inv_sqrt = self.d.map(|v| 1.0 / v.sqrt());
        let entry = |i: usize, j: usize| delta[(i, j)] * inv_sqrt[i] * inv_sqrt[j];
        // The module's 8×8 blocks without heap allocation.
        if n == 8 {
            step::step_to_boundary(nalgebra::SMatrix::<f64, 8, 8>::from_fn(entry), cap)
        } else {
            step::step_to_boundary(DMatrix::from_fn(n, n, entry), cap)
        }
    }
}

/// One search direction: `Δy`, and `ΔX̃`, `ΔS̃` in scaled coordinates.
struct Direction {
    dy: DVector<f64>,
    dx: Vec<DMatrix<f64>>,
    ds: Vec<DMatrix<f64>>,
}

/// What the iteration asks of a problem's blocks, each representation
/// ([`Sdp`]'s dense `svec` data, [`structured`]'s low-rank terms) in its own
/// arithmetic: residuals, the starting point and the Newton system.
trait Blocks {
    type Newton: HasScalings;
    /// One block's dual residual `R_d = C − A*(y) − S`, in the
    /// representation's form; [`Blocks::progress`] computes it for its
    /// norm, [`Blocks::newton`] takes it over.
    type Residual;
    fn b(&self) -> &DVector<f64>;
    /// `Σ_b n_b`, the barrier parameter's normalization.
    fn dims(&self) -> f64;
    /// SDPT3's starting point: `X_b = ξ_b I`, `S_b = η_b I` (and `y = 0`).
    fn start(&self) -> (Vec<DMatrix<f64>>, Vec<DMatrix<f64>>);
    /// The iterate's measures and each block's dual residual.
    fn progress(
        &self,
        x: &[DMatrix<f64>],
        s: &[DMatrix<f64>],
        y: &DVector<f64>,
    ) -> (Progress, Vec<Self::Residual>);
    /// The NT scalings and the factored Schur complement at an iterate
    /// with dual residuals `rd`.
    fn newton(
        &self,
        x: &[DMatrix<f64>],
        s: &[DMatrix<f64>],
        rd: Vec<Self::Residual>,
    ) -> Option<Self::Newton>;
    /// The direction with `ΔX̃ + ΔS̃ = Z`, `A(ΔX) = R_p`, `ΔS = R_d − A*(Δy)`.
    fn direction(&self, nt: &Self::Newton, rp: &DVector<f64>, z: &[DMatrix<f64>]) -> Direction;
    /// Block `k` of `ΔS = R_d − A*(Δy)` in the original coordinates.
    fn slack_step(&self, nt: &Self::Newton, k: usize, dy: &DVector<f64>) -> DMatrix<f64>;
}

trait HasScalings {
    fn scalings(&self) -> &[Scaling];
}

/// SDPT3's starting scales of one block of size `n`, from the norms of its
/// data: `ξ` for `X = ξ I`, `η` for `S = η I`.
fn start_scales(
    n: usize,
    c_norm: f64,
    a_norms: impl Iterator<Item = (usize, f64)>,
    b: &DVector<f64>,
) -> (f64, f64) {
    let n = n as f64;
    let (mut xi, mut eta) = (10.0f64.max(n.sqrt()), 10.0f64.max(n.sqrt()));
    for (i, na) in a_norms {
        xi = xi.max(n * (1.0 + b[i].abs()) / (1.0 + na));
        eta = eta.max((1.0 + na) / n.sqrt());
    }
    eta = eta.max((1.0 + c_norm) / n.sqrt());
    (xi, eta)
}

/// Solves to the tolerance from SDPT3's default starting point.
fn solve_to_tolerance(p: &impl Blocks, settings: &Settings) -> Outcome {
    let scale = 1.0 + p.b().norm();
    iterate(p, settings, |pr, _| {
        pr.solved(settings.tol, scale).then_some(Status::Solved)
    })
}

/// Mehrotra predictor–corrector steps in the NT direction until `stop`.
fn iterate<P: Blocks>(
    p: &P,
    settings: &Settings,
    stop: impl Fn(&Progress, &DVector<f64>) -> Option<Status>,
) -> Outcome {
    let (mut x, mut s) = p.start();
    let mut y = DVector::zeros(p.b().len());
    let dims = p.dims();
    let mut iterations = 0;
    let finish = |status, y: DVector<f64>, pr: &Progress, iterations| Outcome {
        status,
        y,
        iterations,
        primal_objective: pr.primal_objective,
        dual_objective: pr.dual_objective,
    };
    loop {
        let (pr, rd) = p.progress(&x, &s, &y);
        if let Some(status) = stop(&pr, &y) {
            return finish(status, y, &pr, iterations);
        }
        if iterations >= settings.max_iter {
            return finish(Status::MaxIterations, y, &pr, iterations);
        }
        iterations += 1;
        let Some(newton) = p.newton(&x, &s, rd) else {
            return finish(Status::NumericalError, y, &pr, iterations);
        };
        let scalings = newton.scalings();
        let rp = &pr.rp;
        let mu = x.iter().zip(&s).map(|(a, b)| a.dot(b)).sum::<f64>() / dims;

        // Predictor: σ = 0, so L_Λ⁻¹(−2Λ²) = −Λ.
        let z: Vec<_> = scalings
            .iter()
            .map(|sc| DMatrix::from_diagonal(&(-&sc.d)))
            .collect();
        let pred = p.direction(&newton, rp, &z);
        let (ap, ad) = steps(scalings, &pred, 1.0);
        let next_mu: f64 = scalings
            .iter()
            .zip(pred.dx.iter().zip(&pred.ds))
            .map(|(sc, (dx, ds))| {
                let d = DMatrix::from_diagonal(&sc.d);
                (&d + dx * ap).dot(&(&d + ds * ad))
            })
            .sum::<f64>()
            / dims;
        let sigma = (next_mu / mu).clamp(0.0, 1.0).powi(3);

        // Corrector: Λ Z + Z Λ = 2σμI − 2Λ² − (ΔX̃ΔS̃ + ΔS̃ΔX̃).
        let z: Vec<_> = scalings
            .iter()
            .zip(pred.dx.iter().zip(&pred.ds))
            .map(|(sc, (dx, ds))| {
                let cross = dx * ds;
                let n = sc.d.len();
                DMatrix::from_fn(n, n, |i, j| {
                    let centre = if i == j {
                        2.0 * (sigma * mu - sc.d[i] * sc.d[i])
                    } else {
                        0.0
                    };
                    (centre - cross[(i, j)] - cross[(j, i)]) / (sc.d[i] + sc.d[j])
                })
            })
            .collect();
        let corr = p.direction(&newton, rp, &z);
        // SDPT3's step fraction: closer to the boundary after long steps.
        let (ap, ad) = steps(scalings, &corr, 0.9 + 0.09 * ap.min(ad));

        for (k, sc) in scalings.iter().enumerate() {
            let xt = DMatrix::from_diagonal(&sc.d) + &corr.dx[k] * ap;
            let xk = &sc.g * xt * sc.g.transpose();
            x[k] = (&xk + xk.transpose()) * 0.5;
            s[k] += p.slack_step(&newton, k, &corr.dy) * ad;
        }
        y += &corr.dy * ad;
    }
}

/// Primal and dual step lengths: `fraction` of the way to the boundary, at
/// most 1.
fn steps(scalings: &[Scaling], dir: &Direction, fraction: f64) -> (f64, f64) {
    // A block that allows `1/fraction` does not bind: the step is then 1.
    let cap = 1.0 / fraction;
    let max = |deltas: &[DMatrix<f64>]| {
        scalings
            .iter()
            .zip(deltas)
            .map(|(sc, d)| sc.max_step(d, cap))
            .fold(cap, f64::min)
    };
    (
        (fraction * max(&dir.dx)).min(1.0),
        (fraction * max(&dir.ds)).min(1.0),
    )
}
