//! BLAS kernels through their Fortran symbols, against nalgebra.
//!
//! Tolerance: inputs are O(1) and inner dimensions at most 9, so two
//! summation orders differ by at most about k * eps * sum |a||b| < 1e-14;
//! 1e-12 absolute leaves a wide margin and still catches any wrong term.

// The helpers mirror the Fortran argument lists.
#![allow(clippy::too_many_arguments)]

mod common;

use common::*;
use nalgebra::{DMatrix, DVector};

const TOL: f64 = 1e-12;

/// op(M) for a BLAS trans flag.
fn op(m: &DMatrix<f64>, t: u8) -> DMatrix<f64> {
    if t == b'N' {
        m.clone()
    } else {
        m.transpose()
    }
}

/// Stored shape of `op(M)` = rows x cols under flag `t`.
fn stored(rows: usize, cols: usize, t: u8) -> (usize, usize) {
    if t == b'N' {
        (rows, cols)
    } else {
        (cols, rows)
    }
}

unsafe fn gemm(
    ta: u8,
    tb: u8,
    k: usize,
    alpha: f64,
    a: &mut Padded,
    b: &mut Padded,
    beta: f64,
    c: &mut Padded,
) {
    let (m, n, k) = (c.rows as i32, c.cols as i32, k as i32);
    dgemm_(
        &ch(ta),
        &ch(tb),
        &m,
        &n,
        &k,
        &alpha,
        a.ptr(),
        &a.ld(),
        b.ptr(),
        &b.ld(),
        &beta,
        c.ptr(),
        &c.ld(),
    );
}

#[test]
fn dgemm_every_trans_combination_with_padding() {
    let mut rng = SplitMix64::new(1);
    // (3, 4, 2) runs nalgebra's small-matrix loop, (9, 7, 8) its matrixmultiply path.
    for (m, n, k) in [(3, 4, 2), (9, 7, 8)] {
        for ta in [b'N', b'T', b'C'] {
            for tb in [b'N', b'T'] {
                let (ra, ca) = stored(m, k, ta);
                let (rb, cb) = stored(k, n, tb);
                let (a0, b0, c0) = (rng.matrix(ra, ca), rng.matrix(rb, cb), rng.matrix(m, n));
                let (mut a, mut b, mut c) = (
                    Padded::new(&a0, 3),
                    Padded::new(&b0, 2),
                    Padded::new(&c0, 4),
                );
                let (alpha, beta) = (1.5, -0.5);
                unsafe { gemm(ta, tb, k, alpha, &mut a, &mut b, beta, &mut c) };
                let want = op(&a0, ta) * op(&b0, tb) * alpha + &c0 * beta;
                assert!(
                    max_diff(&c.get(), &want) < TOL,
                    "trans {} {}",
                    ta as char,
                    tb as char
                );
                c.assert_padding();
                a.assert_padding();
                assert_eq!(a.get(), a0);
                assert_eq!(b.get(), b0);
            }
        }
    }
}

#[test]
fn dgemm_beta_zero_ignores_nan_in_c() {
    let mut rng = SplitMix64::new(2);
    let (a0, b0) = (rng.matrix(6, 7), rng.matrix(7, 8));
    let (mut a, mut b) = (Padded::new(&a0, 1), Padded::new(&b0, 1));
    let mut c = Padded::filled(6, 8, f64::NAN, 2);
    unsafe { gemm(b'N', b'N', 7, 2.0, &mut a, &mut b, 0.0, &mut c) };
    assert!(max_diff(&c.get(), &(&a0 * &b0 * 2.0)) < TOL);
    c.assert_padding();
}

/// Reference BLAS semantics ("when alpha is zero A and B need not be
/// set"); OpenBLAS 0.3.21 reads A anyway and returns NaN here.
#[cfg(not(feature = "openblas"))]
#[test]
fn dgemm_alpha_zero_does_not_read_a() {
    let mut rng = SplitMix64::new(2);
    let mut b = Padded::new(&rng.matrix(7, 8), 1);
    let mut a = Padded::filled(6, 7, f64::NAN, 1);
    let c0 = rng.matrix(6, 8);
    let mut c = Padded::new(&c0, 2);
    unsafe { gemm(b'N', b'N', 7, 0.0, &mut a, &mut b, 3.0, &mut c) };
    assert_eq!(c.get(), &c0 * 3.0);
    c.assert_padding();
}

#[test]
fn dgemm_quick_returns() {
    let mut rng = SplitMix64::new(3);
    let c0 = rng.matrix(3, 4);
    // k = 0 with beta = 1 leaves C as it was; k = 0 with beta = 0.5 scales it.
    let (mut a, mut b) = (Padded::filled(3, 0, 0.0, 1), Padded::filled(0, 4, 0.0, 1));
    let mut c = Padded::new(&c0, 1);
    unsafe { gemm(b'N', b'N', 0, 1.0, &mut a, &mut b, 1.0, &mut c) };
    assert_eq!(c.get(), c0);
    unsafe { gemm(b'N', b'N', 0, 1.0, &mut a, &mut b, 0.5, &mut c) };
    assert_eq!(c.get(), &c0 * 0.5);
    // m = 0 touches nothing at all.
    let mut empty = Padded::filled(0, 4, 0.0, 2);
    unsafe { gemm(b'N', b'N', 0, 1.0, &mut a, &mut b, 0.0, &mut empty) };
    empty.assert_padding();
}

/// A strided BLAS vector of `v` with increment `inc`, gaps filled with PAD.
fn strided(v: &DVector<f64>, inc: i32) -> Vec<f64> {
    let step = inc.unsigned_abs() as usize;
    let mut out = vec![PAD; 1 + (v.len() - 1) * step];
    for (i, x) in v.iter().enumerate() {
        let pos = if inc > 0 { i } else { v.len() - 1 - i };
        out[pos * step] = *x;
    }
    out
}

#[test]
fn dgemv_both_trans_with_strides() {
    let mut rng = SplitMix64::new(4);
    let (m, n) = (7, 5);
    let a0 = rng.matrix(m, n);
    let mut a = Padded::new(&a0, 3);
    for (t, incx, incy) in [(b'N', 1, 1), (b'N', 2, -3), (b'T', -2, 2), (b'T', 1, -1)] {
        let (lx, ly) = if t == b'N' { (n, m) } else { (m, n) };
        let (x0, y0) = (
            DVector::from_fn(lx, |_, _| rng.signed()),
            DVector::from_fn(ly, |_, _| rng.signed()),
        );
        let (x, mut y) = (strided(&x0, incx), strided(&y0, incy));
        let (alpha, beta) = (-0.75, 2.0);
        unsafe {
            dgemv_(
                &ch(t),
                &(m as i32),
                &(n as i32),
                &alpha,
                a.ptr(),
                &a.ld(),
                x.as_ptr(),
                &incx,
                &beta,
                y.as_mut_ptr(),
                &incy,
            );
        }
        let want = op(&a0, t) * &x0 * alpha + &y0 * beta;
        let got = strided(&want, incy);
        for (g, w) in y.iter().zip(&got) {
            // gaps must still hold PAD exactly, values within TOL
            assert!(
                if *w == PAD {
                    *g == PAD
                } else {
                    (g - w).abs() < TOL
                },
                "trans {}",
                t as char
            );
        }
        a.assert_padding();
    }
    // beta = 0 ignores NaN in y.
    let x0 = DVector::from_fn(n, |_, _| rng.signed());
    let mut y = vec![f64::NAN; m];
    unsafe {
        dgemv_(
            &ch(b'N'),
            &(m as i32),
            &(n as i32),
            &1.0,
            a.ptr(),
            &a.ld(),
            x0.as_ptr(),
            &1,
            &0.0,
            y.as_mut_ptr(),
            &1,
        )
    };
    assert!((DVector::from_vec(y) - &a0 * &x0).amax() < TOL);
}

#[test]
fn dsymv_reads_only_its_triangle() {
    let mut rng = SplitMix64::new(5);
    let n = 6;
    let s0 = rng.with_spectrum(&[1.0, -2.0, 0.5, 3.0, 0.1, -1.0]);
    let x0 = DVector::from_fn(n, |_, _| rng.signed());
    let y0 = DVector::from_fn(n, |_, _| rng.signed());
    for upper in [true, false] {
        // NaN in the other triangle proves it is never read.
        let mut a = Padded::new(&only_triangle(&s0, upper, f64::NAN), 2);
        let mut y = strided(&y0, -2);
        let (alpha, beta) = (0.5, -1.0);
        let uplo = if upper { b'U' } else { b'L' };
        unsafe {
            dsymv_(
                &ch(uplo),
                &(n as i32),
                &alpha,
                a.ptr(),
                &a.ld(),
                x0.as_ptr(),
                &1,
                &beta,
                y.as_mut_ptr(),
                &-2,
            )
        };
        let want = strided(&(&s0 * &x0 * alpha + &y0 * beta), -2);
        for (g, w) in y.iter().zip(&want) {
            assert!(if *w == PAD {
                *g == PAD
            } else {
                (g - w).abs() < TOL
            });
        }
        a.assert_padding();
    }
}

/// Checks that `c` holds `want` on the `uplo` triangle and `old` elsewhere.
fn assert_triangle(c: &Padded, want: &DMatrix<f64>, old: &DMatrix<f64>, upper: bool) {
    let got = c.get();
    for j in 0..got.ncols() {
        for i in 0..got.nrows() {
            if (upper && i <= j) || (!upper && i >= j) {
                assert!((got[(i, j)] - want[(i, j)]).abs() < TOL, "({i}, {j})");
            } else {
                assert_eq!(
                    got[(i, j)].to_bits(),
                    old[(i, j)].to_bits(),
                    "other triangle ({i}, {j})"
                );
            }
        }
    }
    c.assert_padding();
}

#[test]
fn dsyrk_every_uplo_and_trans() {
    let mut rng = SplitMix64::new(6);
    let (n, k) = (7, 4);
    for upper in [true, false] {
        for t in [b'N', b'T'] {
            let (ra, ca) = stored(n, k, t);
            let a0 = rng.matrix(ra, ca);
            let c0 = rng.matrix(n, n);
            let (mut a, mut c) = (Padded::new(&a0, 2), Padded::new(&c0, 3));
            let (alpha, beta) = (1.25, 0.5);
            let uplo = if upper { b'U' } else { b'L' };
            unsafe {
                dsyrk_(
                    &ch(uplo),
                    &ch(t),
                    &(n as i32),
                    &(k as i32),
                    &alpha,
                    a.ptr(),
                    &a.ld(),
                    &beta,
                    c.ptr(),
                    &c.ld(),
                );
            }
            let opa = op(&a0, t);
            let want = &opa * opa.transpose() * alpha + &c0 * beta;
            assert_triangle(&c, &want, &c0, upper);
            a.assert_padding();
        }
    }
}

#[test]
fn dsyrk_beta_zero_ignores_nan() {
    let mut rng = SplitMix64::new(7);
    let a0 = rng.matrix(5, 3);
    let mut a = Padded::new(&a0, 1);
    let nan = DMatrix::from_element(5, 5, f64::NAN);
    let mut c = Padded::new(&nan, 1);
    unsafe {
        dsyrk_(
            &ch(b'U'),
            &ch(b'N'),
            &5,
            &3,
            &1.0,
            a.ptr(),
            &a.ld(),
            &0.0,
            c.ptr(),
            &c.ld(),
        )
    };
    assert_triangle(&c, &(&a0 * a0.transpose()), &nan, true);
}

#[test]
fn dsyr2k_every_uplo_and_trans() {
    let mut rng = SplitMix64::new(8);
    let (n, k) = (6, 5);
    for upper in [true, false] {
        for t in [b'N', b'T'] {
            let (ra, ca) = stored(n, k, t);
            let (a0, b0, c0) = (rng.matrix(ra, ca), rng.matrix(ra, ca), rng.matrix(n, n));
            let (mut a, mut b, mut c) = (
                Padded::new(&a0, 1),
                Padded::new(&b0, 3),
                Padded::new(&c0, 2),
            );
            let (alpha, beta) = (0.5, -2.0);
            let uplo = if upper { b'U' } else { b'L' };
            unsafe {
                dsyr2k_(
                    &ch(uplo),
                    &ch(t),
                    &(n as i32),
                    &(k as i32),
                    &alpha,
                    a.ptr(),
                    &a.ld(),
                    b.ptr(),
                    &b.ld(),
                    &beta,
                    c.ptr(),
                    &c.ld(),
                );
            }
            let (opa, opb) = (op(&a0, t), op(&b0, t));
            let want = (&opa * opb.transpose() + &opb * opa.transpose()) * alpha + &c0 * beta;
            assert_triangle(&c, &want, &c0, upper);
            a.assert_padding();
            b.assert_padding();
        }
    }
}

#[test]
fn dsyr2k_as_clarabel_calls_it() {
    // clarabel's circ_op: X = (Y Z + Z Y) / 2 via syr2k('U', 'N', alpha 0.5,
    // beta 0) on a zeroed X, then reads the upper triangle.
    let mut rng = SplitMix64::new(9);
    let (y0, z0) = (
        rng.with_spectrum(&[1.0, 2.0, 3.0, 4.0]),
        rng.with_spectrum(&[-1.0, 0.5, 2.0, 5.0]),
    );
    let (mut y, mut z) = (Padded::new(&y0, 0), Padded::new(&z0, 0));
    let zero = DMatrix::zeros(4, 4);
    let mut x = Padded::new(&zero, 0);
    unsafe {
        dsyr2k_(
            &ch(b'U'),
            &ch(b'N'),
            &4,
            &4,
            &0.5,
            y.ptr(),
            &4,
            z.ptr(),
            &4,
            &0.0,
            x.ptr(),
            &4,
        )
    };
    assert_triangle(&x, &((&y0 * &z0 + &z0 * &y0) * 0.5), &zero, true);
}

/// Runs `dgemm_` with `lda` too small in a child process, which must abort
/// with the reference BLAS message.
#[cfg(not(feature = "openblas"))]
#[test]
fn illegal_argument_aborts_with_message() {
    if std::env::var_os("MAGLEV_LAPACK_ILLEGAL").is_some() {
        let (a, b, mut c) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        unsafe {
            dgemm_(
                &ch(b'N'),
                &ch(b'N'),
                &2,
                &2,
                &2,
                &1.0,
                a.as_ptr(),
                &1,
                b.as_ptr(),
                &2,
                &0.0,
                c.as_mut_ptr(),
                &2,
            )
        };
        unreachable!("dgemm_ accepted lda = 1 < m = 2");
    }
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "illegal_argument_aborts_with_message",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("MAGLEV_LAPACK_ILLEGAL", "1")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("DGEMM parameter number 8"), "{stderr}");
}
