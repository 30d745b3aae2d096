//! Pole placement for single-input systems (Ackermann's formula) and the PI
//! state feedback of seed 002.

use nalgebra::{Complex, DMatrix, DVector, Matrix3, RowVector3, Vector3};

/// Pole placement failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlaceError {
    #[error("expected {expected} poles, got {got}")]
    PoleCount { expected: usize, got: usize },
    #[error("complex poles must come in conjugate pairs")]
    NotConjugate,
    #[error("the system is not controllable (controllability matrix is singular)")]
    Uncontrollable,
}

/// Real coefficients `[c0, c1, .., c_{n-1}]` of `∏(s − p)` = `sⁿ + c_{n-1}sⁿ⁻¹ + … + c0`.
pub fn characteristic_polynomial(poles: &[Complex<f64>]) -> Result<Vec<f64>, PlaceError> {
    let mut coeffs = vec![Complex::new(1.0, 0.0)]; // highest degree first
    for &p in poles {
        let mut next = vec![Complex::new(0.0, 0.0); coeffs.len() + 1];
        for (k, &c) in coeffs.iter().enumerate() {
            next[k] += c;
            next[k + 1] -= c * p;
        }
        coeffs = next;
    }
    let scale = coeffs.iter().map(|c| c.norm()).fold(1.0, f64::max);
    if coeffs.iter().any(|c| c.im.abs() > 1e-9 * scale) {
        return Err(PlaceError::NotConjugate);
    }
    Ok(coeffs.iter().skip(1).rev().map(|c| c.re).collect())
}

/// Ackermann's formula: the `K` for which `A − B K` has the given poles.
pub fn ackermann(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    poles: &[Complex<f64>],
) -> Result<DVector<f64>, PlaceError> {
    let n = a.nrows();
    if poles.len() != n {
        return Err(PlaceError::PoleCount {
            expected: n,
            got: poles.len(),
        });
    }
    let coeffs = characteristic_polynomial(poles)?;
    let mut ctrb = DMatrix::<f64>::zeros(n, n);
    let mut col = b.clone();
    for k in 0..n {
        ctrb.set_column(k, &col);
        col = a * col;
    }
    // φ(A) = Aⁿ + c_{n-1}Aⁿ⁻¹ + … + c0 I, by Horner.
    let mut phi = DMatrix::<f64>::identity(n, n);
    for &c in coeffs.iter().rev() {
        phi = a * phi + DMatrix::<f64>::identity(n, n) * c;
    }
    // Rank test on the column-normalized controllability matrix: its
    // columns scale like ‖A‖^k ‖b‖, which says nothing about rank.
    let mut unit = ctrb.clone();
    for mut c in unit.column_iter_mut() {
        let norm = c.norm();
        if norm > 0.0 {
            c /= norm;
        }
    }
    if unit.singular_values().min() <= 1e-10 {
        return Err(PlaceError::Uncontrollable);
    }
    let mut last = DVector::<f64>::zeros(n);
    last[n - 1] = 1.0;
    // K = e_nᵀ 𝒞⁻¹ φ(A): solve 𝒞ᵀ w = e_n, then K = φ(A)ᵀ w.
    let w = ctrb
        .transpose()
        .lu()
        .solve(&last)
        .ok_or(PlaceError::Uncontrollable)?;
    Ok(phi.transpose() * w)
}

/// Gains of the PI state feedback `u = K x + K_s ∫(y − y_r) dt`, `y = x₁`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PiGains {
    pub k: RowVector3<f64>,
    pub k_s: f64,
}

impl PiGains {
    /// The augmented closed loop `[[A + B K, B K_s], [C, 0]]` (state `[x, q]`).
    pub fn closed_loop(&self, a: &Matrix3<f64>, b: &Vector3<f64>) -> DMatrix<f64> {
        let mut cl = DMatrix::<f64>::zeros(4, 4);
        cl.view_mut((0, 0), (3, 3)).copy_from(&(a + b * self.k));
        cl.view_mut((0, 3), (3, 1)).copy_from(&(b * self.k_s));
        cl[(3, 0)] = 1.0;
        cl
    }
}

/// PI state feedback for a third-order single-input plant with output `x₁`,
/// placing the four closed-loop poles of the plant plus integrator.
pub fn place_pi(
    a: &Matrix3<f64>,
    b: &Vector3<f64>,
    poles: &[Complex<f64>; 4],
) -> Result<PiGains, PlaceError> {
    let mut a_aug = DMatrix::<f64>::zeros(4, 4);
    a_aug.view_mut((0, 0), (3, 3)).copy_from(a);
    a_aug[(3, 0)] = 1.0;
    let mut b_aug = DVector::<f64>::zeros(4);
    b_aug.rows_mut(0, 3).copy_from(b);
    // Ackermann gives u = −K_ack z; the seed writes u = +K z.
    let k = -ackermann(&a_aug, &b_aug, poles)?;
    Ok(PiGains {
        k: RowVector3::new(k[0], k[1], k[2]),
        k_s: k[3],
    })
}

/// The poles of seed 002: −15, −110 ± 110j, −200 (its polynomial; its text
/// says −11 ± 110j, a misprint).
pub fn seed002_poles() -> [Complex<f64>; 4] {
    [
        Complex::new(-15.0, 0.0),
        Complex::new(-110.0, 110.0),
        Complex::new(-110.0, -110.0),
        Complex::new(-200.0, 0.0),
    ]
}
