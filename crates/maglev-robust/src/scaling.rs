//! Diagonal changes of state coordinates, so that the LMIs the layer hands
//! to the solver are well scaled.
//!
//! The raw SI module problem has entries from 1e-1 to 1e7 (gaps in m next to
//! currents in A). With `x_s = T x` (gaps and velocities in mm, currents in
//! A) the system, input, gain and uncertainty transform as
//! `A_s = T A T⁻¹`, `B_s = T B`, `K_s = K T⁻¹`, `D_s = T D`, `F_s = F T⁻¹`,
//! and a Lyapunov matrix of `V = x_sᵀ P_s x_s` is `P = T P_s T` in SI.
//! A congruence keeps definiteness, so a certificate in scaled coordinates
//! is one in SI; its margin is reported in the scaled coordinates.

use nalgebra::{DMatrix, DVector};

/// `x_s = T x` with a positive diagonal `T`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateScaling {
    t: DVector<f64>,
}

impl StateScaling {
    /// # Panics
    /// When an entry is not positive and finite.
    pub fn new(t: &[f64]) -> Self {
        assert!(
            t.iter().all(|v| v.is_finite() && *v > 0.0),
            "scaling entries must be positive: {t:?}"
        );
        Self {
            t: DVector::from_column_slice(t),
        }
    }

    pub fn identity(n: usize) -> Self {
        Self {
            t: DVector::from_element(n, 1.0),
        }
    }

    /// Module states `[c1, c2, ċ1, ċ2, i1..i4]` in mm, mm/s and A.
    pub fn module_mm() -> Self {
        Self::new(&[1e3, 1e3, 1e3, 1e3, 1.0, 1.0, 1.0, 1.0])
    }

    /// Single-point states `[Δz, Δż, Δi]` in mm, mm/s and A.
    pub fn point_mm() -> Self {
        Self::new(&[1e3, 1e3, 1.0])
    }

    pub fn dim(&self) -> usize {
        self.t.len()
    }

    /// The diagonal of `T`.
    pub fn diagonal(&self) -> &DVector<f64> {
        &self.t
    }

    /// `|det T|`: volumes in scaled coordinates are this times the SI ones.
    pub fn determinant(&self) -> f64 {
        self.t.iter().product()
    }

    /// `T A T⁻¹`.
    pub fn system(&self, a: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| {
            self.t[i] * a[(i, j)] / self.t[j]
        })
    }

    /// `T B`.
    pub fn input(&self, b: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(b.nrows(), b.ncols(), |i, j| self.t[i] * b[(i, j)])
    }

    /// `K T⁻¹`: a gain acting on scaled states.
    pub fn gain(&self, k: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(k.nrows(), k.ncols(), |i, j| k[(i, j)] / self.t[j])
    }

    /// `K_s T`: a scaled-state gain back in SI.
    pub fn gain_to_si(&self, k_s: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(k_s.nrows(), k_s.ncols(), |i, j| k_s[(i, j)] * self.t[j])
    }

    /// `(T D, F T⁻¹)`: the factors of `ΔA = D E F` in scaled coordinates.
    pub fn uncertainty(&self, d: &DMatrix<f64>, f: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        (self.input(d), self.gain(f))
    }

    /// `T P_s T`: the SI matrix of the quadratic form `x_sᵀ P_s x_s`.
    pub fn form_to_si(&self, p_s: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(p_s.nrows(), p_s.ncols(), |i, j| {
            self.t[i] * p_s[(i, j)] * self.t[j]
        })
    }

    /// `T⁻¹ P T⁻¹`: an SI quadratic form in scaled coordinates.
    pub fn form_from_si(&self, p: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(p.nrows(), p.ncols(), |i, j| {
            p[(i, j)] / (self.t[i] * self.t[j])
        })
    }
}

/// A power-of-two diagonal similarity that balances `a` (Parlett–Reinsch):
/// `T a T⁻¹` has rows and columns of comparable norm, exactly in floating
/// point ([`crate::lyapunov::balance_factors`]).
pub fn balancing(a: &DMatrix<f64>) -> StateScaling {
    let n = a.nrows();
    let mut d = vec![1.0; n];
    crate::lyapunov::balance_factors(n, |i, j| a[(i, j)], &mut d);
    // D⁻¹ a D with D = diag(d); as x_s = T x, T = D⁻¹.
    StateScaling::new(&d.iter().map(|v| 1.0 / v).collect::<Vec<_>>())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transforms_are_consistent() {
        let s = StateScaling::new(&[1e3, 2.0]);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 3.0, -4.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 5.0]);
        let k = DMatrix::from_row_slice(1, 2, &[7.0, 8.0]);
        // (A − BK) transforms like A.
        let cl_s = s.system(&a) - s.input(&b) * s.gain(&k);
        assert!((cl_s - s.system(&(&a - &b * &k))).amax() < 1e-12);
        assert!((s.gain_to_si(&s.gain(&k)) - &k).amax() < 1e-12);
        let p = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 3.0]);
        assert!((s.form_to_si(&s.form_from_si(&p)) - &p).amax() < 1e-12);
    }

    #[test]
    fn balancing_is_an_exact_power_of_two_similarity() {
        let a = DMatrix::from_row_slice(
            3,
            3,
            &[0.0, 1.0, 0.0, 2452.0, 0.0, -1.6, 3.6e6, 4.3e4, -737.0],
        );
        let s = balancing(&a);
        let b = s.system(&a);
        for v in s.diagonal().iter() {
            assert_eq!(v.log2().fract(), 0.0, "{v}");
        }
        // Balanced: the largest entry shrinks by orders of magnitude.
        assert!(b.amax() < a.amax() / 10.0, "{b}");
    }
}
