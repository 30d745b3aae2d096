//! The H∞ norm of `F (sI − A)⁻¹ D` and the complex stability radius
//! `1/‖F (sI − A)⁻¹ D‖∞` of `A` for perturbations `A + D E F`.
//!
//! The lower bound is attained: `σmax(G(jω))` at a frequency found by a
//! sweep and refined by the Boyd–Balakrishnan–Bruinsma iteration. The upper
//! bound is a Hamiltonian test: `γ` exceeds the norm when
//! `H(γ) = [[A, DDᵀ/γ], [−FᵀF/γ, −Aᵀ]]` has no eigenvalue on the imaginary
//! axis (for Hurwitz `A`).

use nalgebra::{Complex, DMatrix};

/// Bounds on `‖F (sI − A)⁻¹ D‖∞`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct HinfNorm {
    /// `σmax(G(jω))` at [`HinfNorm::frequency`]: a value the norm reaches.
    pub lower: f64,
    /// A `γ` for which the Hamiltonian has no imaginary eigenvalue.
    pub upper: f64,
    /// The peak frequency (rad/s).
    pub frequency: f64,
}

/// Bounds on the complex stability radius `1/‖F (sI − A)⁻¹ D‖∞`: every
/// `A + D E F` with `‖E‖ < lower` is Hurwitz, and some `‖E‖ = upper` is not.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StabilityRadius {
    pub lower: f64,
    pub upper: f64,
    /// Where the destabilizing perturbation puts the eigenvalue (rad/s).
    pub frequency: f64,
}

impl From<HinfNorm> for StabilityRadius {
    fn from(n: HinfNorm) -> Self {
        Self {
            lower: 1.0 / n.upper,
            upper: 1.0 / n.lower,
            frequency: n.frequency,
        }
    }
}

/// `A` is not Hurwitz: the norm is infinite and the radius zero.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the system matrix is not Hurwitz (spectral abscissa {abscissa:.4e} 1/s)")]
pub struct NotHurwitz {
    pub abscissa: f64,
}

/// `σmax(F (jωI − A)⁻¹ D)`.
pub fn gain_at(a: &DMatrix<f64>, d: &DMatrix<f64>, f: &DMatrix<f64>, omega: f64) -> f64 {
    let n = a.nrows();
    let m = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(-a[(i, j)], if i == j { omega } else { 0.0 })
    });
    let dc = d.map(|v| Complex::new(v, 0.0));
    let fc = f.map(|v| Complex::new(v, 0.0));
    match m.lu().solve(&dc) {
        Some(x) => (fc * x)
            .singular_values()
            .iter()
            .copied()
            .fold(0.0, f64::max),
        None => f64::INFINITY,
    }
}

/// Positive imaginary parts of the eigenvalues of `H(γ)` on the imaginary
/// axis, ascending.
fn crossings(a: &DMatrix<f64>, dd: &DMatrix<f64>, ff: &DMatrix<f64>, gamma: f64) -> Vec<f64> {
    let n = a.nrows();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(dd / gamma));
    h.view_mut((n, 0), (n, n)).copy_from(&(ff / -gamma));
    h.view_mut((n, n), (n, n)).copy_from(&-a.transpose());
    let tol = 1e-9 * h.norm();
    let mut w: Vec<f64> = h
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.re.abs() <= tol && l.im >= 0.0)
        .map(|l| l.im)
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

/// Bounds on `‖F (sI − A)⁻¹ D‖∞` to relative accuracy `rel_tol`.
pub fn hinf_norm(
    a: &DMatrix<f64>,
    d: &DMatrix<f64>,
    f: &DMatrix<f64>,
    rel_tol: f64,
) -> Result<HinfNorm, NotHurwitz> {
    let eig = a.complex_eigenvalues();
    let abscissa = eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    if abscissa >= 0.0 {
        return Err(NotHurwitz { abscissa });
    }
    // Start at zero and at the resonances of the system.
    let mut best = (gain_at(a, d, f, 0.0), 0.0);
    for l in eig.iter().filter(|l| l.im > 0.0) {
        let g = gain_at(a, d, f, l.im);
        if g > best.0 {
            best = (g, l.im);
        }
    }
    let dd = d * d.transpose();
    let ff = f.transpose() * f;
    for _ in 0..40 {
        let gamma = best.0 * (1.0 + rel_tol);
        let w = crossings(a, &dd, &ff, gamma);
        if w.is_empty() {
            return Ok(HinfNorm {
                lower: best.0,
                upper: gamma,
                frequency: best.1,
            });
        }
        let mut candidates: Vec<f64> = w.windows(2).map(|p| 0.5 * (p[0] + p[1])).collect();
        candidates.extend(&w);
        for omega in candidates {
            let g = gain_at(a, d, f, omega);
            if g > best.0 {
                best = (g, omega);
            }
        }
    }
    // No convergence: the best attained value is still a valid lower bound.
    Ok(HinfNorm {
        lower: best.0,
        upper: f64::INFINITY,
        frequency: best.1,
    })
}

/// The complex stability radius of `A` for `A + D E F`.
pub fn stability_radius(
    a: &DMatrix<f64>,
    d: &DMatrix<f64>,
    f: &DMatrix<f64>,
    rel_tol: f64,
) -> Result<StabilityRadius, NotHurwitz> {
    hinf_norm(a, d, f, rel_tol).map(StabilityRadius::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norm_of_a_lightly_damped_oscillator() {
        // G(s) = 1/(s² + 2ζω0 s + ω0²): peak 1/(2ζω0²√(1−ζ²)) at ω0√(1−2ζ²).
        let (w0, z) = (10.0f64, 0.05f64);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w0 * w0, -2.0 * z * w0]);
        let d = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let f = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let n = hinf_norm(&a, &d, &f, 1e-6).unwrap();
        let peak = 1.0 / (2.0 * z * w0 * w0 * (1.0 - z * z).sqrt());
        assert!(
            n.lower <= peak * (1.0 + 1e-9) && n.upper >= peak * (1.0 - 1e-9),
            "{n:?} {peak}"
        );
        assert!((n.upper / n.lower - 1.0) < 2e-6);
        assert!((n.frequency - w0 * (1.0 - 2.0 * z * z).sqrt()).abs() < 1e-2);
    }

    #[test]
    fn radius_of_a_normal_matrix_is_its_distance_to_the_axis() {
        // For normal A, 1/‖(sI − A)⁻¹‖∞ = min |Re λ|.
        let a = DMatrix::from_row_slice(3, 3, &[-2.0, 5.0, 0.0, -5.0, -2.0, 0.0, 0.0, 0.0, -7.0]);
        let i = DMatrix::identity(3, 3);
        let r = stability_radius(&a, &i, &i, 1e-8).unwrap();
        assert!(r.lower <= 2.0 + 1e-9 && r.upper >= 2.0 - 1e-9, "{r:?}");
    }

    #[test]
    fn unstable_matrix_has_no_norm() {
        let a = DMatrix::from_row_slice(1, 1, &[0.5]);
        let i = DMatrix::identity(1, 1);
        assert!(hinf_norm(&a, &i, &i, 1e-6).is_err());
    }
}
