//! `dsyevr_`: all pairs, values only, value and index ranges, argument
//! checks and non-finite input.

use std::ffi::c_int;

use nalgebra::{DMatrix, DVector};

use crate::common::*;
use crate::TOL;

/// Result of one `dsyevr_` call.
struct Eig {
    info: c_int,
    m: usize,
    w: Vec<f64>,
    z: Padded,
    isuppz: Vec<c_int>,
}

/// Calls `dsyevr_` after a workspace query, with `a` stored in its `uplo`
/// triangle only (NaN elsewhere) and padded storage for A and Z.
fn syevr(
    a0: &DMatrix<f64>,
    jobz: u8,
    range: u8,
    upper: bool,
    vl: f64,
    vu: f64,
    il: i32,
    iu: i32,
) -> Eig {
    let n = a0.nrows();
    let mut a = Padded::new(&only_triangle(a0, upper, f64::NAN), 3);
    let mut z = Padded::filled(n, n, PAD, 2);
    let (mut m, mut info) = (-1, -99);
    let mut w = vec![PAD; n + 1];
    let mut isuppz = vec![-7; 2 * n + 1];
    let uplo = ch(if upper { b'U' } else { b'L' });
    let (nn, lda, ldz) = (n as i32, a.ld(), z.ld());
    // A workspace query (lwork = liwork = -1, one-element arrays), then
    // the call with the sizes it returned.
    let (mut lwork, mut liwork) = (-1, -1);
    for query in [true, false] {
        let mut work = vec![0.0; lwork.max(1) as usize];
        let mut iwork = vec![0; liwork.max(1) as usize];
        unsafe {
            dsyevr_(
                &ch(jobz),
                &ch(range),
                &uplo,
                &nn,
                a.ptr(),
                &lda,
                &vl,
                &vu,
                &il,
                &iu,
                &-1.0,
                &mut m,
                w.as_mut_ptr(),
                z.ptr(),
                &ldz,
                isuppz.as_mut_ptr(),
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &liwork,
                &mut info,
            )
        };
        if query {
            assert_eq!(info, 0, "workspace query");
            // LAPACK's documented minimums: lwork >= max(1, 26 n), liwork >= max(1, 10 n).
            assert!(work[0] >= (26 * n).max(1) as f64 && iwork[0] >= (10 * n).max(1) as c_int);
            assert_eq!(w[0], PAD, "a workspace query computes nothing");
            (lwork, liwork) = (work[0] as c_int, iwork[0]);
        }
    }
    a.assert_padding();
    z.assert_padding();
    assert_eq!(w[n], PAD, "w written past n");
    Eig {
        info,
        m: m as usize,
        w,
        z,
        isuppz,
    }
}

const SPECTRUM: [f64; 6] = [-2.5, -1.0, 0.25, 1.0, 2.0, 3.5];

#[test]
fn dsyevr_all_pairs_both_triangles() {
    let a0 = SplitMix64::new(10).with_spectrum(&SPECTRUM);
    let mut nal: Vec<f64> = a0
        .clone()
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .collect();
    nal.sort_by(f64::total_cmp);
    for upper in [true, false] {
        let e = syevr(&a0, b'V', b'A', upper, 0.0, 0.0, 0, 0);
        assert_eq!((e.info, e.m), (0, 6));
        for i in 0..6 {
            assert!(
                (e.w[i] - SPECTRUM[i]).abs() < TOL,
                "ascending known spectrum"
            );
            assert!((e.w[i] - nal[i]).abs() < TOL, "nalgebra");
        }
        let z = e.z.get();
        let lambda = DMatrix::from_diagonal(&DVector::from_column_slice(&e.w[..6]));
        assert!(
            max_diff(&(&a0 * &z), &(&z * lambda)) < TOL,
            "A Z = Z diag(w)"
        );
        assert!(
            max_diff(&(z.transpose() * &z), &DMatrix::identity(6, 6)) < TOL,
            "Z orthonormal"
        );
        // dense eigenvectors: support is rows 1..=n (1-based), as LAPACK reports it
        for k in 0..6 {
            assert!(
                e.isuppz[2 * k] >= 1
                    && e.isuppz[2 * k] <= e.isuppz[2 * k + 1]
                    && e.isuppz[2 * k + 1] <= 6
            );
        }
    }
}

#[test]
fn dsyevr_values_only_as_clarabel_calls_it() {
    // clarabel: jobz 'N', range 'A', uplo 'U', a 1-element z with ldz = n.
    let n = 6;
    let a0 = SplitMix64::new(11).with_spectrum(&SPECTRUM);
    let mut a = Padded::new(&a0, 0);
    let (mut z, mut w, mut isuppz) = ([PAD], vec![0.0; n], vec![0; 2 * n]);
    let (mut work, mut iwork, mut m, mut info) = (vec![1.0], vec![1], 0, 0);
    for pass in 0..2 {
        let (lwork, liwork) = if pass == 0 {
            (-1, -1)
        } else {
            (work[0] as c_int, iwork[0])
        };
        work.resize(lwork.max(1) as usize, 0.0);
        iwork.resize(liwork.max(1) as usize, 0);
        unsafe {
            dsyevr_(
                &ch(b'N'),
                &ch(b'A'),
                &ch(b'U'),
                &(n as i32),
                a.ptr(),
                &(n as i32),
                &0.0,
                &0.0,
                &0,
                &0,
                &-1.0,
                &mut m,
                w.as_mut_ptr(),
                z.as_mut_ptr(),
                &(n as i32),
                isuppz.as_mut_ptr(),
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                &liwork,
                &mut info,
            );
        }
        assert_eq!(info, 0);
    }
    assert_eq!(m, 6);
    for i in 0..n {
        assert!((w[i] - SPECTRUM[i]).abs() < TOL);
    }
    assert_eq!(z[0], PAD, "z is not referenced for jobz = 'N'");
}

#[test]
fn dsyevr_value_and_index_ranges() {
    let a0 = SplitMix64::new(12).with_spectrum(&SPECTRUM);
    // (vl, vu] = (-1.0 + 0.1, 2.0 + 0.1] holds 0.25, 1.0 and 2.0.
    let e = syevr(&a0, b'V', b'V', true, -0.9, 2.1, 0, 0);
    assert_eq!((e.info, e.m), (0, 3));
    let z = e.z.get().columns(0, 3).into_owned();
    for (k, want) in [0.25, 1.0, 2.0].iter().enumerate() {
        assert!((e.w[k] - want).abs() < TOL);
        assert!((&a0 * z.column(k) - z.column(k) * *want).amax() < TOL);
    }
    // columns past m are not written
    assert!(e.z.get().columns(3, 3).iter().all(|&x| x == PAD));

    // il..=iu = 2..=4 (1-based) holds -1.0, 0.25, 1.0; values only.
    let e = syevr(&a0, b'N', b'I', false, 0.0, 0.0, 2, 4);
    assert_eq!((e.info, e.m), (0, 3));
    for (k, want) in [-1.0, 0.25, 1.0].iter().enumerate() {
        assert!((e.w[k] - want).abs() < TOL);
    }
    assert_eq!(e.w[3], PAD);
}

#[test]
fn dsyevr_quick_return_and_illegal_arguments() {
    let e = syevr(&DMatrix::zeros(0, 0), b'V', b'A', true, 0.0, 0.0, 0, 0);
    assert_eq!((e.info, e.m), (0, 0));

    let mut a = [2.0, 0.0, 0.0, 3.0];
    let (mut w, mut z, mut isuppz) = ([0.0; 2], [0.0; 4], [0; 4]);
    let (mut work, mut iwork, mut m, mut info) = ([0.0; 52], [0; 20], 0, 0);
    let mut run = |uplo: u8, range: u8, vl: f64, vu: f64, lwork: c_int| unsafe {
        dsyevr_(
            &ch(b'V'),
            &ch(range),
            &ch(uplo),
            &2,
            a.as_mut_ptr(),
            &2,
            &vl,
            &vu,
            &1,
            &2,
            &0.0,
            &mut m,
            w.as_mut_ptr(),
            z.as_mut_ptr(),
            &2,
            isuppz.as_mut_ptr(),
            work.as_mut_ptr(),
            &lwork,
            iwork.as_mut_ptr(),
            &20,
            &mut info,
        );
        info
    };
    assert_eq!(run(b'X', b'A', 0.0, 0.0, 52), -3, "uplo");
    assert_eq!(run(b'U', b'Q', 0.0, 0.0, 52), -2, "range");
    assert_eq!(run(b'U', b'V', 1.0, 1.0, 52), -8, "empty (vl, vu]");
    assert_eq!(run(b'U', b'A', 0.0, 0.0, 51), -18, "lwork below 26 n");
    assert_eq!(run(b'U', b'A', 0.0, 0.0, 52), 0);
    assert_eq!(w, [2.0, 3.0]);
}

/// This crate's guard; reference LAPACK does not check, and OpenBLAS
/// 0.3.21's dsyevr never returns on this input.
#[cfg(not(feature = "openblas"))]
#[test]
fn dsyevr_non_finite_input_reports_failure() {
    let mut a0 = SplitMix64::new(13).with_spectrum(&SPECTRUM);
    a0[(0, 0)] = f64::NAN;
    let e = syevr(&a0, b'V', b'A', true, 0.0, 0.0, 0, 0);
    assert_ne!(e.info, 0);
}
