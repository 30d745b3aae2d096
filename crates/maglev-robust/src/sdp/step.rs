//! Step lengths to the boundary of the cone: the smallest eigenvalue of a
//! symmetric matrix, bracketed from below.
//!
//! The iteration needs, four times per block and iteration, only
//! `λmin(D^(-1/2) Δ D^(-1/2))`, and only to a few digits (the step is a
//! fraction 0.9–0.99 of the way to the boundary, at most 1). A full
//! symmetric eigendecomposition computes every eigenvalue to round-off;
//! here nalgebra's Householder reduction to tridiagonal form is followed by
//! Sturm-sequence bisection on the smallest eigenvalue alone (as LAPACK's
//! `dstebz`), which costs `O(n)` per bisection step.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, DimDiff, DimSub, OMatrix, SymmetricTridiagonal, U1};

/// Relative width of the bracket on `λmin` at which bisection stops: far
/// below the step fractions' resolution.
const RELATIVE_WIDTH: f64 = 1e-7;

/// A lower bound `lo ≤ λmin(m)` within `RELATIVE_WIDTH · max(|λmin|,
/// RELATIVE_WIDTH · √ε · r)` of it, `r` the matrix's Gershgorin radius, or
/// `None` when `m` is positive definite.
/// Reads the lower triangle of `m`, as nalgebra's symmetric decompositions
/// do.
fn negative_lambda_min<D>(m: OMatrix<f64, D, D>) -> Option<f64>
where
    D: Dim + DimSub<U1>,
    DefaultAllocator: Allocator<D, D> + Allocator<DimDiff<D, U1>> + Allocator<D>,
{
    let t = SymmetricTridiagonal::new(m);
    let d = t.diagonal();
    let e2: Vec<f64> = t.off_diagonal().iter().map(|e| e * e).collect();
    let d = d.as_slice();
    let pivmin = f64::MIN_POSITIVE * e2.iter().copied().fold(1.0, f64::max);
    // The number of eigenvalues ≤ x (Sturm count of the LDLᵀ pivots).
    let count = |x: f64| {
        let mut q = 1.0;
        let mut below = 0;
        for (i, &di) in d.iter().enumerate() {
            q = di - x - if i == 0 { 0.0 } else { e2[i - 1] / q };
            if q.abs() < pivmin {
                q = -pivmin;
            }
            below += usize::from(q <= 0.0);
        }
        below
    };
    if count(0.0) == 0 {
        return None;
    }
    // Gershgorin: every eigenvalue is at least min_i (d_i − |e_{i−1}| − |e_i|).
    let e = |i: usize| e2.get(i).map_or(0.0, |v| v.sqrt());
    let (mut lo, radius) = d
        .iter()
        .enumerate()
        .fold((0.0f64, 0.0f64), |(lo, r), (i, &di)| {
            let ri = e(i) + if i == 0 { 0.0 } else { e(i - 1) };
            (lo.min(di - ri), r.max(di.abs() + ri))
        });
    lo -= 2.0 * f64::EPSILON * radius + pivmin;
    let mut hi = 0.0f64;
    let floor = RELATIVE_WIDTH * f64::EPSILON.sqrt() * radius;
    while hi - lo > RELATIVE_WIDTH * lo.abs().max(floor) {
        let mid = 0.5 * (lo + hi);
        if count(mid) >= 1 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(lo)
}

/// The largest `α ≤ cap` with `I + α m ≽ 0`: `cap` itself when
/// `I + cap·m` has a Cholesky factor (a quarter of the reduction's cost;
/// about a quarter of the proof LMIs' block steps end there), else from
/// [`negative_lambda_min`].
pub(super) fn step_to_boundary<D>(m: OMatrix<f64, D, D>, cap: f64) -> f64
where
    D: Dim + DimSub<U1>,
    DefaultAllocator: Allocator<D, D> + Allocator<DimDiff<D, U1>> + Allocator<D>,
{
    let mut trial = m.clone() * cap;
    for i in 0..trial.nrows() {
        trial[(i, i)] += 1.0;
    }
    if trial.cholesky().is_some() {
        return cap;
    }
    negative_lambda_min(m).map_or(cap, |lo| (-1.0 / lo).min(cap))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, SMatrix};

    /// A fixed symmetric matrix of size `n` with eigenvalues of both signs
    /// shifted by `shift`.
    fn matrix(n: usize, shift: f64) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) as f64 * 0.37).sin());
        (&a + a.transpose()) * 0.5 + DMatrix::identity(n, n) * shift
    }

    /// The bracket against nalgebra's full eigendecomposition: below it and
    /// within the bisection's relative width (plus round-off of the
    /// reduction, a few ε times the norm).
    #[test]
    fn the_bound_is_below_lambda_min_and_close_to_it() {
        for (n, shift) in [(2, 0.0), (5, 0.3), (13, -0.2), (32, 1.0), (32, 4.0)] {
            let m = matrix(n, shift);
            let exact = m.symmetric_eigenvalues().min();
            let slack = 1e-13 * m.norm();
            match negative_lambda_min(m.clone()) {
                Some(lo) => {
                    assert!(exact < slack, "n={n}: λmin {exact} but not definite");
                    assert!(lo <= exact + slack, "n={n}: {lo} above λmin {exact}");
                    assert!(
                        exact - lo <= 2.0 * RELATIVE_WIDTH * exact.abs() + slack,
                        "n={n}: {lo} vs {exact}"
                    );
                }
                None => assert!(exact > -slack, "n={n}: λmin {exact} missed"),
            }
        }
    }

    /// The capped step: the cap where `I + cap·m ≻ 0`, else `−1/λmin`.
    #[test]
    fn the_capped_step_is_the_cap_or_the_boundary() {
        let m = matrix(13, -0.2);
        let exact = -1.0 / m.symmetric_eigenvalues().min();
        assert_eq!(step_to_boundary(m.clone(), 0.5 * exact), 0.5 * exact);
        let got = step_to_boundary(m, 2.0 * exact);
        assert!(got <= exact * (1.0 + 1e-12) && got >= exact * (1.0 - 3.0 * RELATIVE_WIDTH));
        assert_eq!(step_to_boundary(DMatrix::identity(3, 3), 1.5), 1.5);
    }

    /// Definite, semidefinite and 1×1 cases, and a static 8×8 matrix.
    #[test]
    fn edge_cases() {
        assert_eq!(negative_lambda_min(DMatrix::identity(4, 4)), None);
        let lo = negative_lambda_min(DMatrix::from_element(1, 1, -2.0)).unwrap();
        assert!((lo + 2.0).abs() <= 2.0 * 2.0 * RELATIVE_WIDTH);
        // diag(1, 0): λmin = 0 counts as not definite, bracketed at ≈ 0.
        let semi = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 0.0]));
        let lo = negative_lambda_min(semi).unwrap();
        assert!(lo <= 0.0 && lo > -1e-9, "{lo}");
        let s = SMatrix::<f64, 8, 8>::from_fn(|i, j| if i == j { i as f64 - 3.5 } else { 0.1 });
        let exact = s.symmetric_eigenvalues().min();
        let lo = negative_lambda_min(s).unwrap();
        assert!(lo <= exact + 1e-13 && exact - lo <= 2.0 * RELATIVE_WIDTH * exact.abs() + 1e-13);
    }
}
