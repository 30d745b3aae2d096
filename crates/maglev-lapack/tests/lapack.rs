//! LAPACK routines through their Fortran symbols, against nalgebra and
//! against their defining identities.
//!
//! Tolerances: the matrices are at most 9 x 9 with O(1) entries and
//! condition numbers below about 1e2. Backward-stable factorizations then
//! reproduce A to about n * eps * |A| ~ 1e-14, and well-separated
//! eigen/singular values (gaps >= 0.3) agree to the same order, so 1e-12
//! (scaled by |A| where it is larger than 1) leaves a wide margin.
//! Eigen/singular vectors are compared through identities (residuals,
//! orthogonality), never entrywise: their signs are arbitrary.

// The helpers mirror the Fortran argument lists.
#![allow(clippy::too_many_arguments)]

mod common;

use std::ffi::c_int;

use common::*;
use nalgebra::{DMatrix, DVector};

const TOL: f64 = 1e-12;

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
    let (mut work, mut iwork) = (vec![0.0; 1], vec![0; 1]);
    let call = |a: &mut Padded,
                z: &mut Padded,
                w: &mut [f64],
                isuppz: &mut [c_int],
                m: &mut c_int,
                work: &mut [f64],
                lwork: c_int,
                iwork: &mut [c_int],
                liwork: c_int,
                info: &mut c_int| unsafe {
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
            m,
            w.as_mut_ptr(),
            z.ptr(),
            &ldz,
            isuppz.as_mut_ptr(),
            work.as_mut_ptr(),
            &lwork,
            iwork.as_mut_ptr(),
            &liwork,
            info,
        )
    };
    call(
        &mut a,
        &mut z,
        &mut w,
        &mut isuppz,
        &mut m,
        &mut work,
        -1,
        &mut iwork,
        -1,
        &mut info,
    );
    assert_eq!(info, 0, "workspace query");
    // LAPACK's documented minimums: lwork >= max(1, 26 n), liwork >= max(1, 10 n).
    assert!(work[0] >= (26 * n).max(1) as f64 && iwork[0] >= (10 * n).max(1) as c_int);
    assert_eq!(w[0], PAD, "a workspace query computes nothing");
    let (lwork, liwork) = (work[0] as c_int, iwork[0]);
    let (mut work, mut iwork) = (vec![0.0; lwork as usize], vec![0; liwork as usize]);
    call(
        &mut a,
        &mut z,
        &mut w,
        &mut isuppz,
        &mut m,
        &mut work,
        lwork,
        &mut iwork,
        liwork,
        &mut info,
    );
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

/// Output of one SVD call.
struct Svd {
    info: c_int,
    s: Vec<f64>,
    a: Padded,
    u: Padded,
    vt: Padded,
}

/// Calls `dgesdd_` (`jobu == 0`) or `dgesvd_` after a workspace query.
fn svd(a0: &DMatrix<f64>, jobu: u8, jobvt: u8, dd: bool, u_cols: usize, vt_rows: usize) -> Svd {
    let (m, n) = a0.shape();
    let mn = m.min(n);
    let mut a = Padded::new(a0, 2);
    let mut u = Padded::filled(m, u_cols, PAD, 1);
    let mut vt = Padded::filled(vt_rows.max(1), n, PAD, 3);
    let mut s = vec![PAD; mn + 1];
    let mut iwork = vec![0; 8 * mn.max(1)];
    let mut work = vec![0.0; 1];
    let mut info = -99;
    let (mm, nn) = (m as i32, n as i32);
    let mut call = |a: &mut Padded, lwork: c_int, work: &mut [f64], info: &mut c_int| unsafe {
        let (ldu, ldvt) = (u.ld(), vt.ld());
        if dd {
            dgesdd_(
                &ch(jobu),
                &mm,
                &nn,
                a.ptr(),
                &a.ld(),
                s.as_mut_ptr(),
                u.ptr(),
                &ldu,
                vt.ptr(),
                &ldvt,
                work.as_mut_ptr(),
                &lwork,
                iwork.as_mut_ptr(),
                info,
            );
        } else {
            dgesvd_(
                &ch(jobu),
                &ch(jobvt),
                &mm,
                &nn,
                a.ptr(),
                &a.ld(),
                s.as_mut_ptr(),
                u.ptr(),
                &ldu,
                vt.ptr(),
                &ldvt,
                work.as_mut_ptr(),
                &lwork,
                info,
            );
        }
    };
    call(&mut a, -1, &mut work, &mut info);
    assert_eq!(info, 0, "workspace query");
    let lwork = work[0] as c_int;
    // documented minimums (dgesdd 'S': 4 mn^2 + 7 mn; dgesvd: max(3 mn + mx, 5 mn))
    let min = if dd && jobu == b'S' {
        4 * mn * mn + 7 * mn
    } else if dd {
        1
    } else {
        (3 * mn + m.max(n)).max(5 * mn)
    };
    assert!(lwork as usize >= min.max(1));
    let mut work = vec![0.0; lwork as usize];
    call(&mut a, lwork, &mut work, &mut info);
    a.assert_padding();
    u.assert_padding();
    vt.assert_padding();
    assert_eq!(s[mn], PAD);
    s.truncate(mn);
    Svd { info, s, a, u, vt }
}

/// Checks descending singular values equal to nalgebra's and A = U S V^T
/// with orthonormal U columns and V^T rows (first `mn` of each).
fn check_svd(a0: &DMatrix<f64>, r: &Svd, u: &DMatrix<f64>, vt: &DMatrix<f64>) {
    let mn = r.s.len();
    assert_eq!(r.info, 0);
    let nal = a0.clone().svd(false, false).singular_values;
    for i in 0..mn {
        assert!((r.s[i] - nal[i]).abs() < TOL);
        assert!(i == 0 || r.s[i] <= r.s[i - 1], "descending");
    }
    let (u1, vt1) = (u.columns(0, mn), vt.rows(0, mn));
    let sigma = DMatrix::from_diagonal(&DVector::from_column_slice(&r.s));
    let rec = max_diff(&(u1 * sigma * vt1), a0);
    assert!(rec < TOL, "A = U S V^T off by {rec}");
    assert!(
        max_diff(
            &(u.transpose() * u),
            &DMatrix::identity(u.ncols(), u.ncols())
        ) < TOL
    );
    assert!(
        max_diff(
            &(vt * vt.transpose()),
            &DMatrix::identity(vt.nrows(), vt.nrows())
        ) < TOL
    );
}

#[test]
fn dgesdd_economy_as_clarabel_calls_it() {
    let mut rng = SplitMix64::new(17);
    for (m, n) in [(6, 6), (7, 4), (4, 7)] {
        let a0 = rng.matrix(m, n);
        let mn = m.min(n);
        let r = svd(&a0, b'S', b'S', true, mn, mn);
        check_svd(&a0, &r, &r.u.get(), &r.vt.get());
    }
}

#[test]
fn dgesdd_full_overwrite_and_values_only() {
    let mut rng = SplitMix64::new(18);
    for (m, n) in [(7, 4), (4, 7)] {
        let a0 = rng.matrix(m, n);
        let mn = m.min(n);
        let r = svd(&a0, b'A', b'A', true, m, n);
        check_svd(&a0, &r, &r.u.get(), &r.vt.get());

        let r = svd(&a0, b'O', b'O', true, m, n);
        if m >= n {
            // U overwrites the first n columns of A, V^T (n x n) goes to vt.
            check_svd(&a0, &r, &r.a.get(), &r.vt.get().rows(0, n).into_owned());
        } else {
            // U (m x m) goes to u, V^T overwrites the first m rows of A.
            check_svd(&a0, &r, &r.u.get().columns(0, m).into_owned(), &r.a.get());
        }

        let r = svd(&a0, b'N', b'N', true, 1, 1);
        let nal = a0.clone().svd(false, false).singular_values;
        assert!((DVector::from_vec(r.s.clone()) - nal).amax() < TOL);
        assert!(
            r.u.get().iter().chain(r.vt.get().iter()).all(|&x| x == PAD),
            "no vectors for 'N'"
        );
        assert_eq!(r.s.len(), mn);
    }
}

#[test]
fn dgesdd_rejects_nan_and_small_workspace() {
    let mut a0 = SplitMix64::new(19).matrix(5, 5);
    a0[(2, 3)] = f64::NAN;
    let mut a = Padded::new(&a0, 0);
    let (mut s, mut u, mut vt, mut iwork) = ([0.0; 5], [0.0; 25], [0.0; 25], [0; 40]);
    let mut info = 0;
    let mut run = |a: &mut Padded, lwork: c_int| unsafe {
        let mut work = vec![0.0; lwork.max(1) as usize];
        dgesdd_(
            &ch(b'S'),
            &5,
            &5,
            a.ptr(),
            &5,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &5,
            vt.as_mut_ptr(),
            &5,
            work.as_mut_ptr(),
            &lwork,
            iwork.as_mut_ptr(),
            &mut info,
        );
        info
    };
    // LAPACK >= 3.7 returns -4 for NaN in A.
    assert_eq!(run(&mut a, 200), -4);
    // Below any workspace LAPACK accepts (this crate needs only work[0]).
    assert_eq!(run(&mut a, 0), -12);
}

#[test]
fn dgesvd_job_combinations() {
    let mut rng = SplitMix64::new(20);
    for (m, n) in [(5, 5), (8, 3), (3, 8)] {
        let a0 = rng.matrix(m, n);
        let mn = m.min(n);
        let r = svd(&a0, b'S', b'S', false, mn, mn);
        check_svd(&a0, &r, &r.u.get(), &r.vt.get());
        let r = svd(&a0, b'A', b'A', false, m, n);
        check_svd(&a0, &r, &r.u.get(), &r.vt.get());
        // U into A (first mn columns), V^T into vt.
        let r = svd(&a0, b'O', b'S', false, 1, mn);
        check_svd(&a0, &r, &r.a.get().columns(0, mn).into_owned(), &r.vt.get());
        // U into u, V^T into A (first mn rows).
        let r = svd(&a0, b'S', b'O', false, mn, 1);
        check_svd(&a0, &r, &r.u.get(), &r.a.get().rows(0, mn).into_owned());
    }
    let mut a = [1.0; 4];
    let (mut s, mut u, mut vt, mut work) = ([0.0; 2], [0.0; 4], [0.0; 4], [0.0; 10]);
    let mut info = 0;
    unsafe {
        dgesvd_(
            &ch(b'O'),
            &ch(b'O'),
            &2,
            &2,
            a.as_mut_ptr(),
            &2,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &2,
            vt.as_mut_ptr(),
            &2,
            work.as_mut_ptr(),
            &10,
            &mut info,
        )
    };
    assert_eq!(info, -2, "jobu and jobvt cannot both be 'O'");
}

#[test]
fn svd_of_rank_deficient_matrix() {
    // Rank 2 (5 x 4): trailing singular values vanish, U and V stay orthonormal.
    let mut rng = SplitMix64::new(21);
    let a0 = rng.matrix(5, 2) * rng.matrix(2, 4);
    for dd in [true, false] {
        let r = svd(&a0, b'S', b'S', dd, 4, 4);
        check_svd(&a0, &r, &r.u.get(), &r.vt.get());
        assert!(r.s[2].abs() < TOL && r.s[3].abs() < TOL);
    }
}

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

#[test]
fn dgesv_known_pivots_and_singular_matrix() {
    // [[1, 2], [3, 4]]: pivot row 2 first, then no swap: ipiv = [2, 2].
    let mut a = [1.0, 3.0, 2.0, 4.0];
    let mut b = [5.0, 11.0];
    let (mut ipiv, mut info) = ([0; 2], -99);
    unsafe {
        dgesv_(
            &2,
            &1,
            a.as_mut_ptr(),
            &2,
            ipiv.as_mut_ptr(),
            b.as_mut_ptr(),
            &2,
            &mut info,
        )
    };
    assert_eq!((info, ipiv), (0, [2, 2]));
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
    unsafe {
        dgesv_(
            &2,
            &1,
            a.as_mut_ptr(),
            &2,
            ipiv.as_mut_ptr(),
            b.as_mut_ptr(),
            &2,
            &mut info,
        )
    };
    assert_eq!(info, 2);
    assert_eq!(b, [1.0, 1.0]);
    unsafe {
        dgesv_(
            &2,
            &1,
            a.as_mut_ptr(),
            &1,
            ipiv.as_mut_ptr(),
            b.as_mut_ptr(),
            &2,
            &mut info,
        )
    };
    assert_eq!(info, -4, "lda < n");
}

#[test]
fn svd_is_accurate_for_clustered_and_zero_singular_values() {
    // Singular values clustered in 1 +- 5e-3, as clarabel's scaling matrices
    // have near convergence. For this seed nalgebra 0.35's SVD reconstructs
    // A only to 2e-5 (1 seed in 500 is worse than 1e-9); LAPACK and this
    // crate reach ~1e-15.
    let mut rng = SplitMix64::new(13711);
    let n = 8;
    let (q1, q2) = (rng.matrix(n, n).qr().q(), rng.matrix(n, n).qr().q());
    let mut sigma: Vec<f64> = (0..n).map(|_| 1.0 + 5e-3 * rng.signed()).collect();
    let a0 = &q1 * DMatrix::from_diagonal(&DVector::from_column_slice(&sigma)) * q2.transpose();
    sigma.sort_by(|a, b| b.total_cmp(a));
    for dd in [true, false] {
        let r = svd(&a0, b'S', b'S', dd, n, n);
        check_svd(&a0, &r, &r.u.get(), &r.vt.get());
        for (got, want) in r.s.iter().zip(&sigma) {
            assert!((got - want).abs() < TOL);
        }
    }
    // The zero matrix: all singular values 0, U and V^T still orthonormal.
    let zero = DMatrix::zeros(5, 3);
    let r = svd(&zero, b'A', b'A', true, 5, 3);
    check_svd(&zero, &r, &r.u.get(), &r.vt.get());
    assert!(r.s.iter().all(|&s| s == 0.0));
}
