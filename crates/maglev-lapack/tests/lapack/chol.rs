//! `dpotrf_` and `dpotrs_`: both triangles, the failing minor, solves.

use std::ffi::c_int;

use nalgebra::DMatrix;

use crate::common::*;
use crate::TOL;

fn potrf(a: &mut Padded, uplo: u8) -> c_int {
    let mut info = -99;
    unsafe { dpotrf_(&ch(uplo), &(a.rows as i32), a.ptr(), &a.ld(), &mut info) };
    info
}

#[test]
fn dpotrf_both_triangles_keep_the_other_one() {
    let a0 = SplitMix64::new(14).spd(7);
    let l_nal = a0.clone().cholesky().unwrap().l();
    for upper in [true, false] {
        let marker = -123.0; // in the unreferenced triangle: must survive untouched
        let start = only_triangle(&a0, upper, marker);
        let mut a = Padded::new(&start, 2);
        assert_eq!(potrf(&mut a, if upper { b'U' } else { b'L' }), 0);
        let got = a.get();
        let f = only_triangle(&got, upper, 0.0);
        let (rebuilt, want) = if upper {
            (f.transpose() * &f, l_nal.transpose())
        } else {
            (&f * f.transpose(), l_nal.clone())
        };
        // |A| ~ 14 here (B B^T + 7 I), so the residual is scaled by it.
        assert!(max_diff(&rebuilt, &a0) < TOL * a0.amax());
        assert!(max_diff(&f, &want) < TOL * a0.amax());
        for j in 0..7 {
            for i in 0..7 {
                let other = if upper { i > j } else { i < j };
                assert!(
                    !other || got[(i, j)] == marker,
                    "other triangle ({i}, {j}) touched"
                );
            }
        }
        a.assert_padding();
    }
}

#[test]
fn dpotrf_reports_the_failing_minor() {
    // Leading 3x3 minor positive definite, the 4x4 one not: info = 4.
    let mut a0 = SplitMix64::new(15).spd(6);
    a0[(3, 3)] = -1.0;
    for uplo in [b'U', b'L'] {
        let mut a = Padded::new(&a0, 1);
        assert_eq!(potrf(&mut a, uplo), 4);
        a.assert_padding();
    }
    let mut a = Padded::new(&DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 1.0]), 1);
    assert_eq!(potrf(&mut a, b'L'), 1, "zero pivot");
    let mut a = Padded::new(&DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]), 1);
    assert_eq!(potrf(&mut a, b'U'), 2, "indefinite");
    let mut a = Padded::new(&DMatrix::zeros(0, 0), 1);
    assert_eq!(potrf(&mut a, b'U'), 0, "n = 0");
    let mut a = Padded::new(&DMatrix::identity(2, 2), 0);
    assert_eq!(potrf(&mut a, b'X'), -1);
}

#[test]
fn dpotrs_solves_with_either_factor() {
    let mut rng = SplitMix64::new(16);
    let a0 = rng.spd(6);
    let b0 = rng.matrix(6, 3);
    let want = a0.clone().cholesky().unwrap().solve(&b0);
    for uplo in [b'U', b'L'] {
        let mut a = Padded::new(&a0, 2);
        assert_eq!(potrf(&mut a, uplo), 0);
        let mut b = Padded::new(&b0, 3);
        let mut info = -99;
        unsafe {
            dpotrs_(
                &ch(uplo),
                &6,
                &3,
                a.ptr(),
                &a.ld(),
                b.ptr(),
                &b.ld(),
                &mut info,
            )
        };
        assert_eq!(info, 0);
        let x = b.get();
        assert!(max_diff(&x, &want) < TOL);
        assert!(max_diff(&(&a0 * &x), &b0) < TOL * a0.amax());
        b.assert_padding();
        a.assert_padding();
    }
}
