//! Fixed-step integration and numerical Jacobians for the reduced models.

use nalgebra::{SMatrix, SVector};

/// One classical Runge–Kutta step of `ẋ = f(x)` (inputs held over the step).
///
/// ```
/// use maglev_model::integrate::rk4_step;
/// use nalgebra::Vector1;
/// // ẋ = −x from 1 over one step of 0.1: e^{−0.1} to fifth order.
/// let x = rk4_step(|x: &Vector1<f64>| -x, &Vector1::new(1.0), 0.1);
/// assert!((x[0] - (-0.1f64).exp()).abs() < 1e-7);
/// ```
pub fn rk4_step<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = f(x);
    let k2 = f(&(x + k1 * (h / 2.0)));
    let k3 = f(&(x + k2 * (h / 2.0)));
    let k4 = f(&(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// Central-difference Jacobian of `f` at `x`, with a step relative to each
/// component's scale `scale[j]` (use the typical magnitude of state `j`).
pub fn jacobian<const N: usize, const M: usize>(
    f: impl Fn(&SVector<f64, N>) -> SVector<f64, M>,
    x: &SVector<f64, N>,
    scale: &SVector<f64, N>,
) -> SMatrix<f64, M, N> {
    let mut jac = SMatrix::<f64, M, N>::zeros();
    for j in 0..N {
        let h = 1e-6 * scale[j];
        let mut xp = *x;
        let mut xm = *x;
        xp[j] += h;
        xm[j] -= h;
        jac.set_column(j, &((f(&xp) - f(&xm)) / (2.0 * h)));
    }
    jac
}
