//! Cholesky factorization and solve: `dpotrf_`, `dpotrs_`.

use std::ffi::{c_char, c_int};

use nalgebra::{Cholesky, DMatrix};

use crate::strided::{checked, dim, flag, ld, symmetric, view, view_mut, Trans, Uplo};

/// Factors the symmetric positive definite `n x n` matrix `A`, stored in its
/// `uplo` triangle, as `A = U^T U` (`U`) or `A = L L^T` (`L`) in place; the
/// other triangle is not touched. `info = k > 0` when the leading minor of
/// order `k` is not positive definite (then `A` is unchanged).
///
/// # Safety
/// `a` holds an `lda`-strided `n x n` matrix; the scalars are valid pointers.
#[no_mangle]
pub unsafe extern "C" fn dpotrf_(
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    info: *mut c_int,
) {
    let parsed: Result<_, c_int> = (|| {
        let uplo = Uplo::parse(flag(uplo)).ok_or(1)?;
        let n = dim(n, 2)?;
        Ok((uplo, n, ld(lda, n, 4)?))
    })();
    *info = match parsed {
        Err(arg) => -arg,
        Ok((_, 0, _)) => 0,
        Ok((uplo, n, lda)) => potrf(uplo, n, a, lda),
    };
}

/// The factorization behind [`dpotrf_`]; returns `info`.
unsafe fn potrf(uplo: Uplo, n: usize, a: *mut f64, lda: usize) -> c_int {
    let full = symmetric(uplo, &view(a, Trans::No, n, n, lda));
    let Some(chol) = Cholesky::new(full.clone()) else {
        return failing_minor(&full) as c_int;
    };
    let l = chol.l();
    let mut av = view_mut(a, n, n, lda);
    for j in 0..n {
        for i in 0..n {
            if uplo.contains(i, j) {
                av[(i, j)] = if uplo == Uplo::Lower {
                    l[(i, j)]
                } else {
                    l[(j, i)]
                };
            }
        }
    }
    0
}

/// Order of the smallest leading minor of `a` that is not positive definite
/// (`a` itself is not). Column `j` of a Cholesky factor depends only on the
/// leading `j + 1` columns, so failure is monotone in the order: bisect.
fn failing_minor(a: &DMatrix<f64>) -> usize {
    let pd = |k: usize| Cholesky::new(a.view((0, 0), (k, k)).into_owned()).is_some();
    let (mut ok, mut bad) = (0, a.nrows());
    while bad - ok > 1 {
        let mid = (ok + bad) / 2;
        if pd(mid) {
            ok = mid;
        } else {
            bad = mid;
        }
    }
    bad
}

/// Solves `A X = B` for `nrhs` right-hand sides in `B` (overwritten by `X`),
/// with `A` factored by [`dpotrf_`] with the same `uplo`.
///
/// # Safety
/// `a` holds an `lda`-strided `n x n` matrix, `b` an `ldb`-strided
/// `n x nrhs` matrix; the scalars are valid pointers.
#[no_mangle]
pub unsafe extern "C" fn dpotrs_(
    uplo: *const c_char,
    n: *const c_int,
    nrhs: *const c_int,
    a: *const f64,
    lda: *const c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    let Some((uplo, n, nrhs, lda, ldb)) = checked(info, || {
        let uplo = Uplo::parse(flag(uplo)).ok_or(1)?;
        let (n, nrhs) = (dim(n, 2)?, dim(nrhs, 3)?);
        Ok((uplo, n, nrhs, ld(lda, n, 5)?, ld(ldb, n, 7)?))
    }) else {
        return;
    };
    *info = 0;
    if n == 0 || nrhs == 0 {
        return;
    }
    // nalgebra reads only the named triangle of the factor.
    let f = view(a, Trans::No, n, n, lda);
    let mut bv = view_mut(b, n, nrhs, ldb);
    if uplo == Uplo::Lower {
        // A = L L^T: L y = b, then L^T x = y.
        f.solve_lower_triangular_mut(&mut bv);
        f.tr_solve_lower_triangular_mut(&mut bv);
    } else {
        // A = U^T U: U^T y = b, then U x = y.
        f.tr_solve_upper_triangular_mut(&mut bv);
        f.solve_upper_triangular_mut(&mut bv);
    }
}
