//! Symmetric eigen-decomposition: `dsyevr_`.
#![allow(clippy::too_many_arguments)]

use std::ffi::{c_char, c_int};

use nalgebra::{DMatrix, SymmetricEigen};

use crate::strided::{
    check, checked, dim, flag, ld, set_work, symmetric, view, view_mut, Trans, Uplo,
};

/// Which eigenvalues `dsyevr_` returns.
#[derive(Clone, Copy)]
enum Range {
    All,
    /// Those in the half-open interval `(vl, vu]`.
    Values(f64, f64),
    /// Those with 1-based ascending indices `il..=iu`.
    Indices(usize, usize),
}

/// Validated arguments of `dsyevr_`.
struct Args {
    wantz: bool,
    range: Range,
    uplo: Uplo,
    n: usize,
    lda: usize,
    ldz: usize,
}

/// Eigenvalues (ascending, into `w[..m]`) and, for `jobz = 'V'`,
/// orthonormal eigenvectors (columns of `z`) of the symmetric `n x n`
/// matrix `A` stored in its `uplo` triangle, for `range` `A` (all), `V`
/// (those in `(vl, vu]`) or `I` (indices `il..=iu`). `isuppz` receives each
/// vector's first and last nonzero row (1-based). A workspace query
/// (`lwork = -1` or `liwork = -1`) writes LAPACK's minimums `max(1, 26 n)`
/// and `max(1, 10 n)` to `work[0]`, `iwork[0]`. `abstol` is ignored, `A` is left unchanged, and non-finite
/// input gives `info = 1`.
///
/// # Safety
/// Pointers as the LAPACK reference documents: `a` an `lda`-strided
/// `n x n` matrix, `w` `n` values, `z` an `ldz`-strided `n x m` matrix and
/// `isuppz` `2 m` entries when `jobz = 'V'`, `work`/`iwork` at least one
/// element and `lwork`/`liwork` elements.
#[no_mangle]
pub unsafe extern "C" fn dsyevr_(
    jobz: *const c_char,
    range: *const c_char,
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    vl: *const f64,
    vu: *const f64,
    il: *const c_int,
    iu: *const c_int,
    _abstol: *const f64,
    m: *mut c_int,
    w: *mut f64,
    z: *mut f64,
    ldz: *const c_int,
    isuppz: *mut c_int,
    work: *mut f64,
    lwork: *const c_int,
    iwork: *mut c_int,
    liwork: *const c_int,
    info: *mut c_int,
) {
    let Some(args) = checked(info, || {
        parse(jobz, range, uplo, n, lda, vl, vu, il, iu, ldz)
    }) else {
        return;
    };
    let (lwmin, liwmin) = ((26 * args.n).max(1), (10 * args.n).max(1));
    set_work(work, lwmin);
    *iwork = liwmin as c_int;
    let query = *lwork == -1 || *liwork == -1;
    *info = if !query && i64::from(*lwork) < lwmin as i64 {
        -18
    } else if !query && i64::from(*liwork) < liwmin as i64 {
        -20
    } else {
        0
    };
    if *info != 0 || query {
        return;
    }
    *m = 0;
    if args.n > 0 {
        *info = syevr(&args, a, m, w, z, isuppz);
    }
}

/// Validates the arguments of `dsyevr_` in LAPACK's order.
unsafe fn parse(
    jobz: *const c_char,
    range: *const c_char,
    uplo: *const c_char,
    n: *const c_int,
    lda: *const c_int,
    vl: *const f64,
    vu: *const f64,
    il: *const c_int,
    iu: *const c_int,
    ldz: *const c_int,
) -> Result<Args, c_int> {
    let wantz = match flag(jobz) {
        b'V' => true,
        b'N' => false,
        _ => return Err(1),
    };
    let range = flag(range);
    check(matches!(range, b'A' | b'V' | b'I'), 2)?;
    let uplo = Uplo::parse(flag(uplo)).ok_or(3)?;
    let n = dim(n, 4)?;
    let lda = ld(lda, n, 6)?;
    let range = match range {
        b'V' => {
            check(n == 0 || *vl < *vu, 8)?;
            Range::Values(*vl, *vu)
        }
        b'I' => {
            let (il, iu) = (i64::from(*il), i64::from(*iu));
            check(il >= 1 && il <= n.max(1) as i64, 9)?;
            check(iu >= il.min(n as i64) && iu <= n as i64, 10)?;
            Range::Indices(il as usize, iu as usize)
        }
        _ => Range::All,
    };
    let ldz = ld(ldz, if wantz { n } else { 1 }, 15)?;
    Ok(Args {
        wantz,
        range,
        uplo,
        n,
        lda,
        ldz,
    })
}

/// Computes the selected eigenpairs; returns `info`.
unsafe fn syevr(
    args: &Args,
    a: *const f64,
    m: *mut c_int,
    w: *mut f64,
    z: *mut f64,
    isuppz: *mut c_int,
) -> c_int {
    let n = args.n;
    let full = symmetric(args.uplo, &view(a, Trans::No, n, n, args.lda));
    let Some((values, vectors)) = sorted_eigen(full) else {
        return 1;
    };
    let picked: Vec<usize> = (0..n)
        .filter(|&i| selected(args.range, i, values[i]))
        .collect();
    *m = picked.len() as c_int;
    for (k, &i) in picked.iter().enumerate() {
        *w.add(k) = values[i];
    }
    if args.wantz && !picked.is_empty() {
        let mut zv = view_mut(z, n, picked.len(), args.ldz);
        for (k, &i) in picked.iter().enumerate() {
            zv.set_column(k, &vectors.column(i));
            let (first, last) = support(&vectors, i);
            *isuppz.add(2 * k) = first;
            *isuppz.add(2 * k + 1) = last;
        }
    }
    0
}

/// Eigenvalues in ascending order with their eigenvectors as columns, or
/// `None` for non-finite input or no convergence.
fn sorted_eigen(a: DMatrix<f64>) -> Option<(Vec<f64>, DMatrix<f64>)> {
    if !a.iter().all(|x| x.is_finite()) {
        return None;
    }
    // A generous cap (LAPACK's dsteqr allows 30 sweeps per eigenvalue): it
    // only guarantees termination.
    let cap = 1000 * a.nrows();
    let eig = SymmetricEigen::try_new(a, f64::EPSILON, cap)?;
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let values = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let vectors = eig.eigenvectors.select_columns(&order);
    Some((values, vectors))
}

/// Whether the `i`-th smallest eigenvalue (0-based), `lambda`, is requested.
fn selected(range: Range, i: usize, lambda: f64) -> bool {
    match range {
        Range::All => true,
        Range::Values(vl, vu) => vl < lambda && lambda <= vu,
        Range::Indices(il, iu) => (il - 1..iu).contains(&i),
    }
}

/// First and last 1-based row where column `j` of `v` is nonzero.
fn support(v: &DMatrix<f64>, j: usize) -> (c_int, c_int) {
    let col = v.column(j);
    let first = col.iter().position(|&x| x != 0.0).unwrap_or(0);
    let last = col.iter().rposition(|&x| x != 0.0).unwrap_or(0);
    (first as c_int + 1, last as c_int + 1)
}
