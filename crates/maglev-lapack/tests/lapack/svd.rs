//! `dgesdd_` and `dgesvd_`: every job, workspace and argument checks,
//! rank-deficient, clustered and zero singular values.

use std::ffi::c_int;

use nalgebra::{DMatrix, DVector};

use crate::common::*;
use crate::TOL;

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
