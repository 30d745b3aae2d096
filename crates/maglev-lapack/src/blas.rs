//! BLAS level 2 and 3: `dgemm_`, `dgemv_`, `dsymv_`, `dsyrk_`, `dsyr2k_`.
#![allow(clippy::too_many_arguments)]

use std::ffi::{c_char, c_int};

use nalgebra::DVector;

use crate::strided::{
    dim, flag, gather, inc, ld, scale, scatter, symmetric, view, view_mut, xerbla, Trans, Uplo,
};

/// `C := alpha * op(A) * op(B) + beta * C` for an `m x n` matrix `C`.
///
/// # Safety
/// Pointers as the reference BLAS documents: matrices hold their
/// leading-dimension-strided submatrix, vectors `1 + (len - 1) |inc|`
/// elements, and the output aliases no input.
#[no_mangle]
pub unsafe extern "C" fn dgemm_(
    transa: *const c_char,
    transb: *const c_char,
    m: *const c_int,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    let parsed: Result<_, c_int> = (|| {
        let ta = Trans::parse(flag(transa)).ok_or(1)?;
        let tb = Trans::parse(flag(transb)).ok_or(2)?;
        let (m, n, k) = (dim(m, 3)?, dim(n, 4)?, dim(k, 5)?);
        let lda = ld(lda, if ta == Trans::No { m } else { k }, 8)?;
        let ldb = ld(ldb, if tb == Trans::No { k } else { n }, 10)?;
        Ok((ta, tb, m, n, k, lda, ldb, ld(ldc, m, 13)?))
    })();
    let (ta, tb, m, n, k, lda, ldb, ldc) = parsed.unwrap_or_else(|arg| xerbla("DGEMM", arg));
    let (alpha, beta) = (*alpha, *beta);
    if m == 0 || n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return;
    }
    let mut cv = view_mut(c, m, n, ldc);
    scale(&mut cv, beta, None);
    if alpha == 0.0 || k == 0 {
        return;
    }
    let bv = view(b, tb, k, n, ldb);
    // nalgebra 0.35's small-matrix gemm/gemv (`axcpy`) reads past a left
    // operand whose row stride is not 1, so a transposed A is not passed as
    // a transposed view but through the `_tr` form.
    if ta == Trans::No {
        cv.gemm(alpha, &view(a, Trans::No, m, k, lda), &bv, 1.0);
    } else {
        cv.gemm_tr(alpha, &view(a, Trans::No, k, m, lda), &bv, 1.0);
    }
}

/// `y := alpha * op(A) * x + beta * y` for an `m x n` matrix `A`.
///
/// # Safety
/// Pointers as the reference BLAS documents: matrices hold their
/// leading-dimension-strided submatrix, vectors `1 + (len - 1) |inc|`
/// elements, and the output aliases no input.
#[no_mangle]
pub unsafe extern "C" fn dgemv_(
    trans: *const c_char,
    m: *const c_int,
    n: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    x: *const f64,
    incx: *const c_int,
    beta: *const f64,
    y: *mut f64,
    incy: *const c_int,
) {
    let parsed: Result<_, c_int> = (|| {
        let t = Trans::parse(flag(trans)).ok_or(1)?;
        let (m, n) = (dim(m, 2)?, dim(n, 3)?);
        let lda = ld(lda, m, 6)?;
        Ok((t, m, n, lda, inc(incx, 8)?, inc(incy, 11)?))
    })();
    let (t, m, n, lda, incx, incy) = parsed.unwrap_or_else(|arg| xerbla("DGEMV", arg));
    let (alpha, beta) = (*alpha, *beta);
    if m == 0 || n == 0 || (alpha == 0.0 && beta == 1.0) {
        return;
    }
    let (lenx, leny) = if t == Trans::No { (n, m) } else { (m, n) };
    let mut yv = scaled(y, leny, incy, beta);
    if alpha != 0.0 {
        let (av, xv) = (view(a, Trans::No, m, n, lda), gather(x, lenx, incx));
        if t == Trans::No {
            yv.gemv(alpha, &av, &xv, 1.0);
        } else {
            yv.gemv_tr(alpha, &av, &xv, 1.0);
        }
    }
    scatter(&yv, y, incy);
}

/// `y := alpha * A * x + beta * y` for symmetric `A` stored in its `uplo` triangle.
///
/// # Safety
/// Pointers as the reference BLAS documents: matrices hold their
/// leading-dimension-strided submatrix, vectors `1 + (len - 1) |inc|`
/// elements, and the output aliases no input.
#[no_mangle]
pub unsafe extern "C" fn dsymv_(
    uplo: *const c_char,
    n: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    x: *const f64,
    incx: *const c_int,
    beta: *const f64,
    y: *mut f64,
    incy: *const c_int,
) {
    let parsed: Result<_, c_int> = (|| {
        let uplo = Uplo::parse(flag(uplo)).ok_or(1)?;
        let n = dim(n, 2)?;
        let lda = ld(lda, n, 5)?;
        Ok((uplo, n, lda, inc(incx, 7)?, inc(incy, 10)?))
    })();
    let (uplo, n, lda, incx, incy) = parsed.unwrap_or_else(|arg| xerbla("DSYMV", arg));
    let (alpha, beta) = (*alpha, *beta);
    if n == 0 || (alpha == 0.0 && beta == 1.0) {
        return;
    }
    let mut yv = scaled(y, n, incy, beta);
    if alpha != 0.0 {
        let full = symmetric(uplo, &view(a, Trans::No, n, n, lda));
        yv.gemv(alpha, &full, &gather(x, n, incx), 1.0);
    }
    scatter(&yv, y, incy);
}

/// `C := alpha * op(A) * op(A)^T + beta * C` on the `uplo` triangle of the
/// `n x n` matrix `C`; `op(A)` is `n x k`.
///
/// # Safety
/// Pointers as the reference BLAS documents: matrices hold their
/// leading-dimension-strided submatrix, vectors `1 + (len - 1) |inc|`
/// elements, and the output aliases no input.
#[no_mangle]
pub unsafe extern "C" fn dsyrk_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    let parsed: Result<_, c_int> = (|| {
        let (uplo, t) = uplo_trans(uplo, trans)?;
        let (n, k) = (dim(n, 3)?, dim(k, 4)?);
        let lda = ld(lda, if t == Trans::No { n } else { k }, 7)?;
        Ok((uplo, t, n, k, lda, ld(ldc, n, 10)?))
    })();
    let (uplo, t, n, k, lda, ldc) = parsed.unwrap_or_else(|arg| xerbla("DSYRK", arg));
    let (alpha, beta) = (*alpha, *beta);
    if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return;
    }
    let mut cv = view_mut(c, n, n, ldc);
    scale(&mut cv, beta, Some(uplo));
    if alpha == 0.0 || k == 0 {
        return;
    }
    let av = view(a, t, n, k, lda);
    for_triangle(n, uplo, |i, j| {
        cv[(i, j)] += alpha * av.row(i).dot(&av.row(j));
    });
}

/// `C := alpha * (op(A) * op(B)^T + op(B) * op(A)^T) + beta * C` on the
/// `uplo` triangle of the `n x n` matrix `C`; `op(A)`, `op(B)` are `n x k`.
///
/// # Safety
/// Pointers as the reference BLAS documents: matrices hold their
/// leading-dimension-strided submatrix, vectors `1 + (len - 1) |inc|`
/// elements, and the output aliases no input.
#[no_mangle]
pub unsafe extern "C" fn dsyr2k_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    let parsed: Result<_, c_int> = (|| {
        let (uplo, t) = uplo_trans(uplo, trans)?;
        let (n, k) = (dim(n, 3)?, dim(k, 4)?);
        let rows = if t == Trans::No { n } else { k };
        let (lda, ldb) = (ld(lda, rows, 7)?, ld(ldb, rows, 9)?);
        Ok((uplo, t, n, k, lda, ldb, ld(ldc, n, 12)?))
    })();
    let (uplo, t, n, k, lda, ldb, ldc) = parsed.unwrap_or_else(|arg| xerbla("DSYR2K", arg));
    let (alpha, beta) = (*alpha, *beta);
    if n == 0 || ((alpha == 0.0 || k == 0) && beta == 1.0) {
        return;
    }
    let mut cv = view_mut(c, n, n, ldc);
    scale(&mut cv, beta, Some(uplo));
    if alpha == 0.0 || k == 0 {
        return;
    }
    let (av, bv) = (view(a, t, n, k, lda), view(b, t, n, k, ldb));
    for_triangle(n, uplo, |i, j| {
        let s = av.row(i).dot(&bv.row(j)) + bv.row(i).dot(&av.row(j));
        cv[(i, j)] += alpha * s;
    });
}

/// Parses the `uplo` and `trans` flags of `dsyrk_`/`dsyr2k_` (arguments 1, 2).
unsafe fn uplo_trans(uplo: *const c_char, trans: *const c_char) -> Result<(Uplo, Trans), c_int> {
    Ok((
        Uplo::parse(flag(uplo)).ok_or(1)?,
        Trans::parse(flag(trans)).ok_or(2)?,
    ))
}

/// `beta * y` read from a strided vector; `beta = 0` does not read `y`.
unsafe fn scaled(y: *const f64, len: usize, incy: isize, beta: f64) -> DVector<f64> {
    if beta == 0.0 {
        DVector::zeros(len)
    } else {
        gather(y, len, incy) * beta
    }
}

/// Calls `f(i, j)` for every entry of the `uplo` triangle of an `n x n` matrix.
fn for_triangle(n: usize, uplo: Uplo, mut f: impl FnMut(usize, usize)) {
    for j in 0..n {
        for i in 0..n {
            if uplo.contains(i, j) {
                f(i, j);
            }
        }
    }
}
