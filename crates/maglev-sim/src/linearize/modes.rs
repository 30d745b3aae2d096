//! Eigenvalues of the linearised vehicle and which bodies move in each mode.
//!
//! A symmetric vehicle has repeated eigenvalues: the car couples only the
//! sums of the modules' motions that heave, pitch or roll it, so the other
//! combinations of identical modules share one eigenvalue, and any vector
//! of that eigenspace is as much "the" mode as another. Coinciding
//! eigenvalues are therefore taken together, and the participation is that
//! of their whole eigenspace: the share of each degree of freedom in its
//! kinetic energy, `m_d Σ_k |V_dk|²` over an orthonormal basis `V` of the
//! eigenspace's velocity rows (the same for every such basis).

use super::error::LinearizeError;
use super::state::Dof;
use maglev_model::rng::SplitMix64;
use nalgebra::{Complex, DMatrix};

/// Eigenvalues closer than this, relative to their size (or to 1/s for
/// small ones), are one repeated eigenvalue: the splitting of exact
/// repeats by round-off is ~ε‖A‖ ≈ 10⁻⁸ of a Jacobian whose current rows
/// reach 10⁸, while physically distinct modes of the vehicle lie 10⁻³ or
/// more apart.
const REPEAT: f64 = 1e-6;
/// Inverse iterations per eigenspace: each divides the unwanted components
/// by (distance to the nearest other eigenvalue)/(shift), ≥ 10³.
const ITERATIONS: usize = 4;

/// One eigenvalue (with `Im ≥ 0`; its conjugate has the same shape).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Mode {
    /// Real and imaginary part (1/s).
    pub eigenvalue: [f64; 2],
    /// How many eigenvalues coincide with it.
    pub multiplicity: usize,
    /// Share of the mode's kinetic energy per degree of freedom, largest
    /// first, summing to 1 (empty for a mode in which nothing moves).
    pub participation: Vec<(Dof, f64)>,
}

impl Mode {
    pub fn re(&self) -> f64 {
        self.eigenvalue[0]
    }
}

/// The modes of the linearisation `a` over degrees of freedom `dofs` of
/// generalized masses `masses`, whose velocities are the state entries
/// `dofs.len()..2·dofs.len()`; sorted by decreasing real part.
pub fn modes(a: &DMatrix<f64>, dofs: &[Dof], masses: &[f64]) -> Result<Vec<Mode>, LinearizeError> {
    let complex = a.map(|x| Complex::new(x, 0.0));
    let mut out = Vec::new();
    for (lambda, multiplicity) in distinct(a)? {
        let basis = eigenspace(&complex, lambda, multiplicity);
        out.push(Mode {
            eigenvalue: [lambda.re, lambda.im.max(0.0)],
            multiplicity,
            participation: participation(&basis, dofs, masses),
        });
    }
    Ok(out)
}

/// The largest real part of `a`'s eigenvalues, as [`modes`] gives it
/// (`modes(a, ..)[0].re()`, the mean over a repeated eigenvalue) without
/// the mode shapes, whose inverse iterations cost most of `modes`: what a
/// stability verdict needs.
pub fn spectral_abscissa(a: &DMatrix<f64>) -> Result<f64, LinearizeError> {
    Ok(distinct(a)?
        .first()
        .map_or(f64::NEG_INFINITY, |(lambda, _)| lambda.re))
}

/// The distinct eigenvalues of `a` with `Im ≥ 0`, each the mean of its
/// repeats, with how many they are; by decreasing real part.
fn distinct(a: &DMatrix<f64>) -> Result<Vec<(Complex<f64>, usize)>, LinearizeError> {
    if !a.iter().all(|x| x.is_finite()) {
        return Err(LinearizeError::Body("the Jacobian is not finite".into()));
    }
    let mut eigenvalues = eigenvalues(a)?;
    eigenvalues.sort_by(|x, y| y.re.total_cmp(&x.re).then(y.im.total_cmp(&x.im)));
    Ok(repeats(&eigenvalues)
        .into_iter()
        .map(|group| {
            let lambda = group.iter().sum::<Complex<f64>>() / group.len() as f64;
            (lambda, group.len())
        })
        // The conjugates below the axis are their partners' modes.
        .filter(|(lambda, _)| {
            let below = -REPEAT * lambda.norm().max(1.0);
            lambda.im.partial_cmp(&below) != Some(std::cmp::Ordering::Less)
        })
        .collect())
}

/// Every eigenvalue of `a`, by faer's real Schur decomposition (nalgebra's
/// QR iteration cycles without converging on the repeated eigenvalues of
/// identical modules).
fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, LinearizeError> {
    let m = faer::Mat::<f64>::from_fn(a.nrows(), a.ncols(), |r, c| a[(r, c)]);
    let ev = m
        .as_ref()
        .eigenvalues_from_real()
        .map_err(|e| LinearizeError::Body(format!("the eigenvalue iteration failed: {e:?}")))?;
    Ok(ev.iter().map(|l| Complex::new(l.re, l.im)).collect())
}

/// The eigenvalues grouped into repeats (each sorted list's neighbours
/// within [`REPEAT`] of the group's first).
fn repeats(sorted: &[Complex<f64>]) -> Vec<Vec<Complex<f64>>> {
    let mut groups: Vec<Vec<Complex<f64>>> = Vec::new();
    let mut left: Vec<Complex<f64>> = sorted.to_vec();
    while let Some(first) = left.first().copied() {
        let tol = REPEAT * first.norm().max(1.0);
        let (near, far): (Vec<_>, Vec<_>) =
            left.into_iter().partition(|l| (l - first).norm() <= tol);
        groups.push(near);
        left = far;
    }
    groups
}

/// An orthonormal basis of the `k`-dimensional eigenspace at `lambda`, by
/// inverse iteration from a fixed pseudo-random start (reproducible).
fn eigenspace(a: &DMatrix<Complex<f64>>, lambda: Complex<f64>, k: usize) -> DMatrix<Complex<f64>> {
    let n = a.nrows();
    // A shift just off the eigenvalue keeps the factorisation finite.
    let shift = lambda + Complex::new(1.0, 1.0) * (1e-9 * lambda.norm().max(1.0));
    let lu = (a - DMatrix::from_diagonal_element(n, n, shift)).lu();
    let mut rng = SplitMix64::new(0x5eed);
    let mut v = DMatrix::from_fn(n, k, |_, _| Complex::new(rng.normal(), 0.0));
    for _ in 0..ITERATIONS {
        if let Some(w) = lu.solve(&v) {
            v = w.qr().q();
        }
    }
    v
}

/// Kinetic-energy share per degree of freedom of the eigenspace `basis`.
fn participation(basis: &DMatrix<Complex<f64>>, dofs: &[Dof], masses: &[f64]) -> Vec<(Dof, f64)> {
    let n = dofs.len();
    let energy: Vec<f64> = (0..n)
        .map(|d| masses[d] * basis.row(n + d).iter().map(|c| c.norm_sqr()).sum::<f64>())
        .collect();
    let total: f64 = energy.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return Vec::new();
    }
    let mut shares: Vec<(Dof, f64)> = dofs
        .iter()
        .zip(energy)
        .map(|(d, e)| (*d, e / total))
        .collect();
    shares.sort_by(|x, y| y.1.total_cmp(&x.1));
    shares
}
