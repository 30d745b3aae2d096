//! LU solve with partial pivoting: `dgesv_`.

use std::ffi::c_int;

use nalgebra::{DVector, Dyn, LU};

use crate::strided::{dim, ld, view, view_mut, Trans};

/// Solves `A X = B` by `A = P L U` (partial pivoting): `A` is overwritten by
/// `L` (unit diagonal, not stored) and `U`, `ipiv` gets the 1-based row
/// interchanges (row `i` was swapped with row `ipiv[i]`), `B` by `X`.
/// `info = i > 0` when `U(i, i)` is exactly zero; then `B` is unchanged.
///
/// # Safety
/// `a` holds an `lda`-strided `n x n` matrix, `ipiv` `n` entries, `b` an
/// `ldb`-strided `n x nrhs` matrix; the scalars are valid pointers.
#[no_mangle]
pub unsafe extern "C" fn dgesv_(
    n: *const c_int,
    nrhs: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    ipiv: *mut c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    let parsed: Result<_, c_int> = (|| {
        let (n, nrhs) = (dim(n, 1)?, dim(nrhs, 2)?);
        Ok((n, nrhs, ld(lda, n, 4)?, ld(ldb, n, 7)?))
    })();
    *info = match parsed {
        Err(arg) => -arg,
        Ok((0, ..)) => 0,
        Ok((n, nrhs, lda, ldb)) => gesv(n, nrhs, a, lda, ipiv, b, ldb),
    };
}

/// The factorization and solve behind [`dgesv_`]; returns `info`.
unsafe fn gesv(
    n: usize,
    nrhs: usize,
    a: *mut f64,
    lda: usize,
    ipiv: *mut c_int,
    b: *mut f64,
    ldb: usize,
) -> c_int {
    let lu = LU::new(view(a, Trans::No, n, n, lda).clone_owned());
    let (l, u) = (lu.l(), lu.u());
    let mut av = view_mut(a, n, n, lda);
    for j in 0..n {
        for i in 0..n {
            av[(i, j)] = if i > j { l[(i, j)] } else { u[(i, j)] };
        }
    }
    for (i, p) in pivots(&lu, n).into_iter().enumerate() {
        *ipiv.add(i) = p as c_int + 1;
    }
    if let Some(i) = (0..n).find(|&i| u[(i, i)] == 0.0) {
        return i as c_int + 1;
    }
    if nrhs > 0 {
        lu.solve_mut(&mut view_mut(b, n, nrhs, ldb));
    }
    0
}

/// LAPACK's pivot sequence (0-based) for the row permutation of `lu`: step
/// `k` swaps row `k` with row `piv[k] >= k`. Every later swap moves only
/// rows below `k`, so the sequence is unique for the permutation.
fn pivots(lu: &LU<f64, Dyn, Dyn>, n: usize) -> Vec<usize> {
    // perm[i]: the original row that ends up as row i of P^T A.
    let mut perm = DVector::<usize>::from_fn(n, |i, _| i);
    lu.p().permute_rows(&mut perm);
    let mut rows: Vec<usize> = (0..n).collect();
    (0..n)
        .map(|k| {
            let j = k + rows[k..].iter().position(|&r| r == perm[k]).unwrap();
            rows.swap(k, j);
            j
        })
        .collect()
}
