//! Seed 000's recipe: the ellipsoid of `(A+BK)ᵀP + P(A+BK) + I = 0` on
//! which the saturation factor keeps `V̇` negative.

use crate::lyapunov::lyapunov_static;
use crate::scaling::StateScaling;
use maglev_model::point::PointModel;
use maglev_model::units::Voltage;
use nalgebra::{DMatrix, SMatrix};
use serde::Serialize;

/// Volume of the unit ball in `n` dimensions.
pub fn unit_ball_volume(n: usize) -> f64 {
    match n {
        0 => 1.0,
        1 => 2.0,
        _ => unit_ball_volume(n - 2) * 2.0 * std::f64::consts::PI / n as f64,
    }
}

/// The single-point plant with saturated input, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct SaturatedPlant {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    /// `u_m`, the chopper's limit.
    pub u_max: Voltage,
}

impl SaturatedPlant {
    /// The linearized point model and its chopper limit.
    pub fn point(model: &PointModel, u_max: Voltage) -> Self {
        let (a, b) = model.linearize();
        Self {
            a: crate::polytope::dynamic(&a),
            b: crate::polytope::dynamic(&b),
            u_max,
        }
    }

    /// `K = [kp, kd, −kc]`: seed 000's loop without the integral.
    pub fn pd_gain(kp: f64, kd: f64, kc: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(1, 3, &[kp, kd, -kc])
    }
}

/// Seed 000's ellipsoid for one gain, in the coordinates it was computed in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeedEllipsoid {
    /// `λmin(E)`; `≥ −1` would make the saturated loop globally stable.
    pub lambda_min_e: f64,
    /// `r` of `{xᵀPx < r}` (infinite when globally stable).
    pub r: f64,
    /// Volume of the ellipsoid (product of the state units).
    pub volume: f64,
    /// `λmin(E) ≥ −1`.
    pub globally_stable: bool,
}

/// Seed 000's recipe for gain `k` (SI) in the coordinates `s`; `None` when
/// `A + BK` is not Hurwitz (no positive definite `P`) or the plant has more
/// than 4 states (the recipe is for a single suspension point).
pub fn seed_ellipsoid(
    plant: &SaturatedPlant,
    k: &DMatrix<f64>,
    s: &StateScaling,
) -> Option<SeedEllipsoid> {
    let (a, b, k) = (s.system(&plant.a), s.input(&plant.b), s.gain(k));
    let u = plant.u_max.v();
    match a.nrows() {
        1 => recipe1(&fixed(&a), &fixed(&b), &fixed(&k), u),
        2 => recipe2(&fixed(&a), &fixed(&b), &fixed(&k), u),
        3 => recipe3(&fixed(&a), &fixed(&b), &fixed(&k), u),
        4 => recipe4(&fixed(&a), &fixed(&b), &fixed(&k), u),
        _ => None,
    }
}

pub(super) fn fixed<const R: usize, const C: usize>(m: &DMatrix<f64>) -> SMatrix<f64, R, C> {
    SMatrix::from_fn(|i, j| m[(i, j)])
}

/// The recipe in one set of coordinates (`a`, `b`, `k` already scaled),
/// statically sized: the grid evaluates it 10⁴ times. One body, instantiated
/// for `N` states (`M = N(N+1)/2` Lyapunov unknowns) by the macro below.
macro_rules! recipe {
    ($name:ident, $n:literal, $m:literal) => {
        pub(super) fn $name(
            a: &SMatrix<f64, $n, $n>,
            b: &SMatrix<f64, $n, 1>,
            k: &SMatrix<f64, 1, $n>,
            u_max: f64,
        ) -> Option<SeedEllipsoid> {
            let bk = b * k;
            let cl = a + bk;
            // With Q = I ≻ 0, A + BK is Hurwitz exactly when the (unique)
            // solution is positive definite: the Cholesky factorization is
            // the test.
            let p = lyapunov_static::<$n, $m>(&cl, &SMatrix::identity()).ok()?;
            let chol = p.cholesky()?;
            let e = bk.transpose() * p + p * bk;
            finish(
                e.symmetric_eigenvalues().min(),
                (k * chol.solve(&k.transpose()))[0],
                chol.determinant(),
                $n,
                u_max,
            )
        }
    };
}

recipe!(recipe1, 1, 1);
recipe!(recipe2, 2, 3);
recipe!(recipe3, 3, 6);
recipe!(recipe4, 4, 10);

/// `r = u_m² / ((K P⁻¹ Kᵀ)(1 + 1/λmin(E))²)` and the volume
/// `V_n r^(n/2) / √det P`.
fn finish(lambda_min_e: f64, kpk: f64, det_p: f64, n: usize, u_max: f64) -> Option<SeedEllipsoid> {
    let globally_stable = lambda_min_e >= -1.0;
    let r = if globally_stable {
        f64::INFINITY
    } else {
        let mu0 = 1.0 + 1.0 / lambda_min_e;
        u_max * u_max / (kpk * mu0 * mu0)
    };
    Some(SeedEllipsoid {
        lambda_min_e,
        r,
        volume: unit_ball_volume(n) * r.powf(n as f64 / 2.0) / det_p.sqrt(),
        globally_stable,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_ball_volumes() {
        assert_eq!(unit_ball_volume(1), 2.0);
        assert!((unit_ball_volume(2) - std::f64::consts::PI).abs() < 1e-15);
        assert!((unit_ball_volume(3) - 4.0 * std::f64::consts::PI / 3.0).abs() < 1e-15);
    }
}
