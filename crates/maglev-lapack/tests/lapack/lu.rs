//! `dgesv_`: factors, pivots, solves and the singular case.

use std::ffi::c_int;

use nalgebra::DMatrix;

use crate::common::*;
use crate::TOL;

/// Applies LAPACK's 1-based interchanges `ipiv` to the rows of `m`.
fn swap_rows(m: &DMatrix<f64>, ipiv: &[c_int]) -> DMatrix<f64> {
    let mut p = m.clone();
    for (k, &r) in ipiv.iter().enumerate() {
        p.swap_rows(k, r as usize - 1);
    }
    p
}

#[test]
fn dgesv_factors_pivots_and_solves() {
    let mut rng = SplitMix64::new(22);
    let n = 6;
    let a0 = rng.matrix(n, n) + DMatrix::identity(n, n) * 2.0;
    let b0 = rng.matrix(n, 2);
    let (mut a, mut b) = (Padded::new(&a0, 2), Padded::new(&b0, 1));
    let mut ipiv = vec![0; n + 1];
    let mut info = -99;
    unsafe {
        dgesv_(
            &(n as i32),
            &2,
            a.ptr(),
            &a.ld(),
            ipiv.as_mut_ptr(),
            b.ptr(),
            &b.ld(),
            &mut info,
        )
    };
    assert_eq!(info, 0);
    assert_eq!(ipiv[n], 0, "ipiv written past n");
    ipiv.truncate(n);
    assert!(
        ipiv.iter()
            .enumerate()
            .all(|(k, &p)| p as usize > k && p as usize <= n),
        "1-based, p >= k"
    );
    let x = b.get();
    assert!(max_diff(&x, &a0.clone().lu().solve(&b0).unwrap()) < TOL);
    assert!(max_diff(&(&a0 * &x), &b0) < TOL);
    // P A = L U with the returned factors and pivots; |L| <= 1 (partial pivoting).
    let f = a.get();
    let l = DMatrix::from_fn(n, n, |i, j| {
        if i > j {
            f[(i, j)]
        } else if i == j {
            1.0
        } else {
            0.0
        }
    });
    let u = DMatrix::from_fn(n, n, |i, j| if i <= j { f[(i, j)] } else { 0.0 });
    assert!(max_diff(&swap_rows(&a0, &ipiv), &(&l * &u)) < TOL);
    assert!(l.amax() <= 1.0);
    a.assert_padding();
    b.assert_padding();
}

/// `dgesv_` on a 2 x 2 system with one right-hand side, leading dimension
/// `lda`: `(info, ipiv)`.
fn gesv2(a: &mut [f64; 4], b: &mut [f64; 2], lda: c_int) -> (c_int, [c_int; 2]) {
    let (mut ipiv, mut info) = ([0; 2], -99);
    unsafe {
        dgesv_(
            &2,
            &1,
            a.as_mut_ptr(),
            &lda,
            ipiv.as_mut_ptr(),
            b.as_mut_ptr(),
            &2,
            &mut info,
        )
    };
    (info, ipiv)
}

#[test]
fn dgesv_known_pivots_and_singular_matrix() {
    // [[1, 2], [3, 4]]: pivot row 2 first, then no swap: ipiv = [2, 2].
    let mut a = [1.0, 3.0, 2.0, 4.0];
    let mut b = [5.0, 11.0];
    assert_eq!(gesv2(&mut a, &mut b, 2), (0, [2, 2]));
    assert!((b[0] - 1.0).abs() < TOL && (b[1] - 2.0).abs() < TOL);
    // L21 = 1/3, U = [[3, 4], [0, 2/3]] (exact up to one rounding)
    assert!(
        (a[1] - 1.0 / 3.0).abs() < 1e-15
            && a[0] == 3.0
            && a[2] == 4.0
            && (a[3] - 2.0 / 3.0).abs() < 1e-15
    );

    // Second column is twice the first: U(2, 2) = 0 exactly, B untouched.
    let mut a = [1.0, 2.0, 2.0, 4.0];
    let mut b = [1.0, 1.0];
    assert_eq!(gesv2(&mut a, &mut b, 2).0, 2);
    assert_eq!(b, [1.0, 1.0]);
    assert_eq!(gesv2(&mut a, &mut b, 1).0, -4, "lda < n");
}
