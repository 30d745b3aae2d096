//! Lyapunov equations and the f64 quantities a Lyapunov matrix proves.

use crate::lmi::{max_eigenvalue, min_eigenvalue};
use nalgebra::{Const, DMatrix, DimMin, SMatrix, SVector};
use std::ops::{Index, IndexMut};

/// `AᵀP + PA + Q = 0` has no unique solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the Lyapunov equation is singular: A has eigenvalues λi + λj = 0")]
pub struct SingularLyapunov;

/// Solves `AᵀP + PA + Q = 0` (symmetric `Q`) for symmetric `P` as the
/// vectorized linear system in the `n(n+1)/2` unknowns of its upper
/// triangle (the Kronecker form `(I ⊗ Aᵀ + Aᵀ ⊗ I) vec P = −vec Q`
/// restricted to symmetric `P`; LU with partial pivoting), after an exact
/// power-of-two balancing of `A` (`A_b = D⁻¹ A D`, then
/// `A_bᵀP_b + P_bA_b + D Q D = 0` and `P = D⁻¹ P_b D⁻¹`).
pub fn lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, SingularLyapunov> {
    let n = a.nrows();
    let m = n * (n + 1) / 2;
    let mut d = vec![1.0; n];
    balance_factors(n, |i, j| a[(i, j)], &mut d);
    let mut k = DMatrix::zeros(m, m);
    let mut rhs = DMatrix::zeros(m, 1);
    assemble(n, a, q, &d, &mut k, &mut rhs);
    let sol = k.lu().solve(&rhs).ok_or(SingularLyapunov)?;
    finite(sol.as_slice())?;
    Ok(DMatrix::from_fn(n, n, |i, j| {
        sol[sym_index(i, j)] / (d[i] * d[j])
    }))
}

/// [`lyapunov`] for statically sized matrices, without allocation; `M` must
/// be `N(N+1)/2`.
pub fn lyapunov_static<const N: usize, const M: usize>(
    a: &SMatrix<f64, N, N>,
    q: &SMatrix<f64, N, N>,
) -> Result<SMatrix<f64, N, N>, SingularLyapunov>
where
    Const<M>: DimMin<Const<M>, Output = Const<M>>,
{
    assert_eq!(M, N * (N + 1) / 2, "M must be N(N+1)/2");
    let mut d = [1.0; N];
    balance_factors(N, |i, j| a[(i, j)], &mut d);
    let mut k = SMatrix::<f64, M, M>::zeros();
    let mut rhs = SVector::<f64, M>::zeros();
    assemble(N, a, q, &d, &mut k, &mut rhs);
    let sol = k.lu().solve(&rhs).ok_or(SingularLyapunov)?;
    finite(sol.as_slice())?;
    Ok(SMatrix::from_fn(|i, j| {
        sol[sym_index(i, j)] / (d[i] * d[j])
    }))
}

/// The solution of `AᵀP + PA + Q = 0` for a Hurwitz `A` too large for the
/// Kronecker form of [`lyapunov`] (its `n(n+1)/2` unknowns make the LU
/// `O(n⁶)`; the coupled vehicle has ~90 states). The Cayley transform
/// `Ã = (sI − Aᵀ)⁻¹(sI + Aᵀ)` maps it to the discrete equation
/// `ÃPÃᵀ − P + Q̃ = 0`, `Q̃ = 2s (sI − Aᵀ)⁻¹ Q (sI − Aᵀ)⁻ᵀ`, whose solution
/// `Σ_k Ã^k Q̃ Ã^kᵀ` Smith's doubling sums in `log₂` of the terms
/// (`P ← P + T P Tᵀ`, `T ← T²`); `s = √(|λ|min |λ|max)` balances the
/// transform's contraction over the spectrum. Same balancing as
/// [`lyapunov`]. Nothing here is trusted by a proof, which checks the `P`
/// it is given.
pub fn lyapunov_doubling(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, NotHurwitz> {
    let n = a.nrows();
    let mut d = vec![1.0; n];
    balance_factors(n, |i, j| a[(i, j)], &mut d);
    let ab = DMatrix::from_fn(n, n, |i, j| a[(i, j)] * d[j] / d[i]);
    let qb = DMatrix::from_fn(n, n, |i, j| q[(i, j)] * d[i] * d[j]);
    let eig = spectrum(&ab).ok_or(NotHurwitz)?;
    if eig.iter().any(|l| l.re.is_nan() || l.re >= 0.0) {
        return Err(NotHurwitz);
    }
    let (lo, hi) = eig.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), l| {
        (lo.min(l.norm()), hi.max(l.norm()))
    });
    let s = (lo * hi).sqrt();
    let at = ab.transpose();
    let shifted = (DMatrix::identity(n, n) * s - &at).lu();
    let mut t = shifted
        .solve(&(DMatrix::identity(n, n) * s + &at))
        .ok_or(NotHurwitz)?;
    let inv = shifted.try_inverse().ok_or(NotHurwitz)?;
    let mut p = &inv * qb * inv.transpose() * (2.0 * s);
    for _ in 0..64 {
        let term = &t * &p * t.transpose();
        let done = term.amax() <= f64::EPSILON * p.amax();
        p += term;
        if done {
            let p = DMatrix::from_fn(n, n, |i, j| 0.5 * (p[(i, j)] + p[(j, i)]) / (d[i] * d[j]));
            return if p.iter().all(|x| x.is_finite()) {
                Ok(p)
            } else {
                Err(NotHurwitz)
            };
        }
        t = &t * &t;
    }
    Err(NotHurwitz)
}

/// Every eigenvalue of `a`, by faer's real Schur decomposition (nalgebra's
/// QR iteration can cycle without converging on the repeated eigenvalues
/// of a vehicle's identical modules); `None` when the iteration fails.
pub fn spectrum(a: &DMatrix<f64>) -> Option<Vec<nalgebra::Complex<f64>>> {
    let m = faer::Mat::<f64>::from_fn(a.nrows(), a.ncols(), |r, c| a[(r, c)]);
    let ev = m.as_ref().eigenvalues_from_real().ok()?;
    Some(
        ev.iter()
            .map(|l| nalgebra::Complex::new(l.re, l.im))
            .collect(),
    )
}

/// [`lyapunov_doubling`] needs every eigenvalue of `A` in the open left
/// half-plane (and a sum that converges in f64).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("A is not Hurwitz: the Lyapunov sum does not converge")]
pub struct NotHurwitz;

/// Position of `p_ij` among the unknowns: the upper triangle column by column.
fn sym_index(i: usize, j: usize) -> usize {
    let (r, c) = if i <= j { (i, j) } else { (j, i) };
    c * (c + 1) / 2 + r
}

fn finite(v: &[f64]) -> Result<(), SingularLyapunov> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(SingularLyapunov)
    }
}

/// The equations `(A_bᵀP + PA_b)_ij = −(D Q D)_ij`, `i ≤ j`, of the
/// balanced system `A_b = D⁻¹ A D`: with `(AᵀP)_ij = Σ_l A_li P_lj` and
/// `(PA)_ij = Σ_l P_il A_lj`, the coefficient `A_li` multiplies `p_lj` and
/// `A_lj` multiplies `p_il`.
/// Dense or static matrices alike: `k` and `rhs` start at zero.
fn assemble<M, K, R>(n: usize, a: &M, q: &M, d: &[f64], k: &mut K, rhs: &mut R)
where
    M: Index<(usize, usize), Output = f64>,
    K: IndexMut<(usize, usize), Output = f64>,
    R: IndexMut<usize, Output = f64>,
{
    let ab = |i: usize, j: usize| a[(i, j)] * d[j] / d[i];
    for j in 0..n {
        for i in 0..=j {
            let row = sym_index(i, j);
            rhs[row] = -q[(i, j)] * d[i] * d[j];
            for l in 0..n {
                k[(row, sym_index(l, j))] += ab(l, i);
                k[(row, sym_index(i, l))] += ab(l, j);
            }
        }
    }
}

/// Power-of-two balancing factors `d` of `A` (Parlett–Reinsch): `D⁻¹ A D`
/// with `D = diag(d)` has rows and columns of comparable norm. Powers of
/// two make the similarity exact in floating point. `d` starts at ones.
pub fn balance_factors(n: usize, a: impl Fn(usize, usize) -> f64, d: &mut [f64]) {
    for _ in 0..64 {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                c += (a(j, i) * d[i] / d[j]).abs();
                r += (a(i, j) * d[j] / d[i]).abs();
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let (s, mut f) = (c + r, 1.0);
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc >= rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if cc + rr < 0.95 * s {
                converged = false;
                d[i] *= f;
            }
        }
        if converged {
            break;
        }
    }
}

/// The largest `λ` with `AᵀP + PA ≼ −2λP` for every `A` in `systems`:
/// `min_v λmin(−½ L⁻¹(A_vᵀP + PA_v)L⁻ᵀ)` with `P = LLᵀ`. `None` when `P` is
/// not positive definite. This is the decay rate `P` proves:
/// `V = xᵀPx` then falls at least as `e^(−2λt)`, `|x|` as `e^(−λt)`.
pub fn decay_rate(p: &DMatrix<f64>, systems: &[DMatrix<f64>]) -> Option<f64> {
    let chol = p.clone().cholesky()?;
    let l = chol.l();
    let l_inv = l.clone().try_inverse()?;
    let rate = systems
        .iter()
        .map(|a| {
            let q = a.transpose() * p + p * a;
            let m = &l_inv * q * l_inv.transpose() * -0.5;
            min_eigenvalue(&((&m + m.transpose()) * 0.5))
        })
        .fold(f64::INFINITY, f64::min);
    Some(rate)
}

/// `min_v λmin(−(A_vᵀP + PA_v + 2λP))`: how strictly `P` satisfies the
/// decay-rate LMIs at `λ` (positive when it does).
pub fn lyapunov_margin(p: &DMatrix<f64>, systems: &[DMatrix<f64>], lambda: f64) -> f64 {
    systems
        .iter()
        .map(|a| -max_eigenvalue(&(a.transpose() * p + p * a + p * (2.0 * lambda))))
        .fold(f64::INFINITY, f64::min)
}

/// Condition number `λmax/λmin` of a symmetric positive definite matrix.
pub fn condition(p: &DMatrix<f64>) -> f64 {
    max_eigenvalue(p) / min_eigenvalue(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The doubling solves what the Kronecker form solves, on a stiff,
    /// non-normal system (eigenvalues from −0.5 to −2000, as the vehicle's
    /// car modes and coil loops): both residuals are round-off relative to
    /// `‖A‖‖P‖`, and the two solutions agree to 1e-9 of `‖P‖`.
    #[test]
    fn doubling_agrees_with_the_kronecker_form() {
        let n = 12;
        let a = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                -0.5 * 4.0f64.powi(i as i32 / 2)
            } else if j == i + 1 {
                3.0 + i as f64
            } else {
                0.0
            }
        });
        let q = DMatrix::from_fn(n, n, |i, j| if i == j { 1.0 + i as f64 } else { 0.1 });
        let p1 = lyapunov(&a, &q).unwrap();
        let p2 = lyapunov_doubling(&a, &q).unwrap();
        let residual = |p: &DMatrix<f64>| (a.transpose() * p + p * &a + &q).amax();
        let scale = a.amax() * p1.amax();
        assert!(residual(&p1) < 1e-12 * scale);
        assert!(residual(&p2) < 1e-12 * scale, "{}", residual(&p2) / scale);
        assert!((&p1 - &p2).amax() < 1e-9 * p1.amax());
        let unstable = DMatrix::from_row_slice(2, 2, &[0.1, 1.0, 0.0, -1.0]);
        assert_eq!(
            lyapunov_doubling(&unstable, &q.view((0, 0), (2, 2)).into()),
            Err(NotHurwitz)
        );
    }

    #[test]
    fn solves_a_known_lyapunov_equation() {
        // A = diag(−1, −2), Q = I: P = diag(1/2, 1/4).
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
        let p = lyapunov(&a, &DMatrix::identity(2, 2)).unwrap();
        let expect = DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, 0.25]);
        assert!((p - expect).amax() < 1e-14);
    }

    #[test]
    fn residual_is_small_for_a_badly_scaled_system() {
        // The seed-000 closed loop in SI: entries from 1 to 3.6e6.
        let a = DMatrix::from_row_slice(
            3,
            3,
            &[0.0, 1.0, 0.0, 2452.6, 0.0, -1.635, 3.576e6, 43135.0, -736.9],
        );
        let q = DMatrix::identity(3, 3);
        let p = lyapunov(&a, &q).unwrap();
        let r = a.transpose() * &p + &p * &a + &q;
        // Relative to the terms of the equation.
        let scale = (a.transpose() * &p).amax();
        assert!(r.amax() < 1e-10 * scale, "{r}");
    }

    #[test]
    fn decay_rate_of_a_diagonal_system() {
        // ẋ = −3x proves λ = 3 with any P > 0.
        let a = DMatrix::from_row_slice(2, 2, &[-3.0, 0.0, 0.0, -3.0]);
        let p = DMatrix::from_row_slice(2, 2, &[2.0, 0.3, 0.3, 1.0]);
        let rate = decay_rate(&p, std::slice::from_ref(&a)).unwrap();
        assert!((rate - 3.0).abs() < 1e-12);
        assert!(lyapunov_margin(&p, std::slice::from_ref(&a), rate).abs() < 1e-12);
        assert!(lyapunov_margin(&p, &[a], 2.0) > 0.0);
    }
}
