//! Singular value decomposition: `dgesdd_`, `dgesvd_`.
//!
//! Both compute `A = U * diag(s) * V^T` of an `m x n` matrix, singular
//! values descending, by one-sided Jacobi (see [`jacobi`] for why not
//! nalgebra's SVD); they differ only in how the factors are requested. `A`
//! is overwritten only where a job `O` asks for it.
#![allow(clippy::too_many_arguments)]

use std::ffi::{c_char, c_int};

use nalgebra::DMatrix;

use crate::strided::{check, checked, dim, flag, ld, set_work, view, view_mut, Trans};

/// Which singular vectors a job asks for (`A`ll, `S`ome = the first
/// `min(m, n)`, `O`verwrite `A` with the first `min(m, n)`, `N`one).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Job {
    All,
    Some,
    Over,
    None,
}

impl Job {
    fn parse(c: u8) -> Option<Self> {
        match c {
            b'A' => Some(Self::All),
            b'S' => Some(Self::Some),
            b'O' => Some(Self::Over),
            b'N' => Some(Self::None),
            _ => None,
        }
    }
}

/// Destination of one factor: column-major storage, leading dimension and
/// whether the full square factor (job `A`) is wanted.
#[derive(Clone, Copy)]
struct Out {
    p: *mut f64,
    ld: usize,
    full: bool,
}

/// SVD (divide and conquer in LAPACK; one-sided Jacobi here). `jobz` selects
/// `A`, `S`, `O` (U into `A` if `m >= n`, else V^T into `A`) or `N`. A
/// workspace query (`lwork = -1`) writes LAPACK's documented minimum
/// `lwork`, though only `work[0]` is used; `iwork` is not used. Non-finite
/// input gives `info = -4`.
///
/// # Safety
/// Pointers as the LAPACK reference documents for the given `jobz`.
#[no_mangle]
pub unsafe extern "C" fn dgesdd_(
    jobz: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    _iwork: *mut c_int,
    info: *mut c_int,
) {
    let Some((job, m, n, lda, ldu, ldvt)) = checked(info, || {
        let job = Job::parse(flag(jobz)).ok_or(1)?;
        let (m, n) = (dim(m, 2)?, dim(n, 3)?);
        let lda = ld(lda, m, 5)?;
        let (mn, wide) = (m.min(n), m < n);
        let u_rows = matches!(job, Job::All | Job::Some) || (job == Job::Over && wide);
        let ldu = ld(ldu, if u_rows { m } else { 1 }, 8)?;
        let vt_rows = match job {
            Job::All => n,
            Job::Some => mn,
            Job::Over if !wide => n,
            _ => 1,
        };
        Ok((job, m, n, lda, ldu, ld(ldvt, vt_rows, 10)?))
    }) else {
        return;
    };
    *info = match lwork_check(work, lwork, gesdd_lwork(job, m, n), 12) {
        Some(code) => code,
        None if m == 0 || n == 0 => 0,
        None if !finite(a, m, n, lda) => -4,
        None => {
            let (uo, vto) = match job {
                Job::None => (None, None),
                Job::Over if m >= n => (Some(out(a, lda, false)), Some(out(vt, ldvt, false))),
                Job::Over => (Some(out(u, ldu, false)), Some(out(a, lda, false))),
                _ => (
                    Some(out(u, ldu, job == Job::All)),
                    Some(out(vt, ldvt, job == Job::All)),
                ),
            };
            svd(m, n, a, lda, s, uo, vto)
        }
    };
}

/// SVD (QR iteration in LAPACK; one-sided Jacobi here). `jobu` and `jobvt`
/// each select `A`, `S`, `O` (overwrite `A`) or `N`, not both `O`. A
/// workspace query (`lwork = -1`) writes LAPACK's documented minimum
/// `lwork`, though only `work[0]` is used. Non-finite input gives
/// `info = 1` (no convergence).
///
/// # Safety
/// Pointers as the LAPACK reference documents for the given jobs.
#[no_mangle]
pub unsafe extern "C" fn dgesvd_(
    jobu: *const c_char,
    jobvt: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    info: *mut c_int,
) {
    let Some((ju, jv, m, n, lda, ldu, ldvt)) = checked(info, || {
        let ju = Job::parse(flag(jobu)).ok_or(1)?;
        let jv = Job::parse(flag(jobvt)).ok_or(2)?;
        check(!(ju == Job::Over && jv == Job::Over), 2)?;
        let (m, n) = (dim(m, 3)?, dim(n, 4)?);
        let lda = ld(lda, m, 6)?;
        let u_rows = if matches!(ju, Job::All | Job::Some) {
            m
        } else {
            1
        };
        let vt_rows = match jv {
            Job::All => n,
            Job::Some => m.min(n),
            _ => 1,
        };
        Ok((
            ju,
            jv,
            m,
            n,
            lda,
            ld(ldu, u_rows, 9)?,
            ld(ldvt, vt_rows, 11)?,
        ))
    }) else {
        return;
    };
    let mn = m.min(n);
    let min_lwork = if mn == 0 {
        1
    } else {
        (3 * mn + m.max(n)).max(5 * mn)
    };
    *info = match lwork_check(work, lwork, min_lwork, 13) {
        Some(code) => code,
        None if m == 0 || n == 0 => 0,
        None if !finite(a, m, n, lda) => 1,
        None => {
            let dest = |job, p, ld| match job {
                Job::None => None,
                Job::Over => Some(out(a, lda, false)),
                _ => Some(out(p, ld, job == Job::All)),
            };
            svd(m, n, a, lda, s, dest(ju, u, ldu), dest(jv, vt, ldvt))
        }
    };
}

fn out(p: *mut f64, ld: usize, full: bool) -> Out {
    Out { p, ld, full }
}

/// LAPACK's documented minimum `lwork` of `dgesdd` (LAPACK >= 3.7).
fn gesdd_lwork(job: Job, m: usize, n: usize) -> usize {
    let (mn, mx) = (m.min(n), m.max(n));
    match job {
        _ if mn == 0 => 1,
        Job::None => 3 * mn + mx.max(7 * mn),
        Job::Over => 3 * mn + mx.max(5 * mn * mn + 4 * mn),
        Job::Some => 4 * mn * mn + 7 * mn,
        Job::All => 4 * mn * mn + 6 * mn + mx,
    }
}

/// Writes the workspace size to report into `work[0]`; returns `Some(info)`
/// to stop (0 for a query, `-arg` for `lwork < 1`), `None` to go on. No
/// workspace is used, so any `lwork >= 1` that LAPACK accepts is accepted.
unsafe fn lwork_check(
    work: *mut f64,
    lwork: *const c_int,
    size: usize,
    arg: c_int,
) -> Option<c_int> {
    set_work(work, size);
    match i64::from(*lwork) {
        -1 => Some(0),
        l if l < 1 => Some(-arg),
        _ => None,
    }
}

/// Whether the `lda`-strided `m x n` matrix `a` has only finite entries.
unsafe fn finite(a: *const f64, m: usize, n: usize, lda: usize) -> bool {
    view(a, Trans::No, m, n, lda).iter().all(|x| x.is_finite())
}

/// Computes the SVD of the nonempty matrix `a` into `s` and the requested
/// factors (`m x min(m, n)` or `m x m` U, `min(m, n) x n` or `n x n` V^T);
/// returns `info`.
unsafe fn svd(
    m: usize,
    n: usize,
    a: *const f64,
    lda: usize,
    s: *mut f64,
    u: Option<Out>,
    vt: Option<Out>,
) -> c_int {
    let Some((values, uf, vtf)) = thin_svd(view(a, Trans::No, m, n, lda).clone_owned()) else {
        return 1;
    };
    for (i, sv) in values.iter().enumerate() {
        *s.add(i) = *sv;
    }
    if let Some(out) = u {
        write(out, if out.full { complete(uf) } else { uf });
    }
    if let Some(out) = vt {
        let vtf = if out.full {
            complete(vtf.transpose()).transpose()
        } else {
            vtf
        };
        write(out, vtf);
    }
    0
}

/// Thin SVD `a = U diag(s) V^T` of a nonempty finite matrix: `s`
/// descending, `U` `m x k`, `V^T` `k x n` with `k = min(m, n)`; `None`
/// when Jacobi does not converge.
fn thin_svd(a: DMatrix<f64>) -> Option<(Vec<f64>, DMatrix<f64>, DMatrix<f64>)> {
    if a.nrows() < a.ncols() {
        let (s, u, vt) = thin_svd(a.transpose())?;
        return Some((s, vt.transpose(), u.transpose()));
    }
    // Work on a / max|a| so squared column norms cannot overflow.
    let scale = a.amax();
    let (w, v) = jacobi(if scale > 0.0 { a / scale } else { a })?;
    let norms: Vec<f64> = w.column_iter().map(|c| c.norm()).collect();
    let mut order: Vec<usize> = (0..norms.len()).collect();
    order.sort_by(|&i, &j| norms[j].total_cmp(&norms[i]));
    let sorted: Vec<f64> = order.iter().map(|&j| norms[j]).collect();
    let u = left_vectors(w.select_columns(&order), &sorted);
    let s = sorted.iter().map(|x| x * scale).collect();
    Some((s, u, v.select_columns(&order).transpose()))
}

/// One-sided (Hestenes) Jacobi on an `m x n` matrix, `m >= n`: rotates
/// column pairs until all are orthogonal to `sqrt(m) eps` relative (LAPACK
/// dgesvj's criterion). Returns `W = U diag(s)` and the accumulated `V`.
///
/// nalgebra 0.35's own SVD is not used: its reconstruction error reaches
/// 1e-4 for clustered singular values (dimforge/nalgebra#1172), which is
/// exactly what clarabel's PSD scaling produces near convergence. faer's
/// SVD (in the tree through clarabel) is accurate there too, but not more:
/// on LAPACK's SVD test ratios this Jacobi scores at worst 1.75 and faer's
/// 2.61 (`jacobi_svd_is_no_less_accurate_than_faers` in
/// tests/lapack/svd_accuracy.rs), and a different SVD would move every
/// `--solver clarabel` result in its last digits. So this one stays.
fn jacobi(mut w: DMatrix<f64>) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let n = w.ncols();
    let mut v = DMatrix::identity(n, n);
    let tol = (w.nrows() as f64).sqrt() * f64::EPSILON;
    // Convergence is quadratic; 30 sweeps is LAPACK dgesvj's limit too.
    for _ in 0..30 {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let (a, b) = (w.column(p).norm_squared(), w.column(q).norm_squared());
                let g = w.column(p).dot(&w.column(q));
                if g.abs() <= tol * a.sqrt() * b.sqrt() {
                    continue;
                }
                rotated = true;
                // The rotation that makes columns p and q orthogonal.
                let zeta = (b - a) / (2.0 * g);
                let t = zeta.signum() / (zeta.abs() + zeta.hypot(1.0));
                let c = 1.0 / t.hypot(1.0);
                rotate(&mut w, p, q, c, c * t);
                rotate(&mut v, p, q, c, c * t);
            }
        }
        if !rotated {
            return Some((w, v));
        }
    }
    None
}

/// Columns `p < q` of `m` become `c x_p - s x_q` and `s x_p + c x_q`.
fn rotate(m: &mut DMatrix<f64>, p: usize, q: usize, c: f64, s: f64) {
    let (mut xp, mut xq) = m.columns_range_pair_mut(p, q);
    for i in 0..xp.nrows() {
        let (x, y) = (xp[i], xq[i]);
        xp[i] = c * x - s * y;
        xq[i] = s * x + c * y;
    }
}

/// `U = W diag(s)^-1`; the columns of zero singular values (last, as `s`
/// is descending) are replaced by an orthonormal completion.
fn left_vectors(mut w: DMatrix<f64>, s: &[f64]) -> DMatrix<f64> {
    let n = w.ncols();
    let k = s.iter().take_while(|&&x| x > 0.0).count();
    for (j, sj) in s.iter().enumerate().take(k) {
        w.column_mut(j).unscale_mut(*sj);
    }
    if k < n {
        let full = complete(w.columns(0, k).into_owned());
        w.columns_mut(k, n - k).copy_from(&full.columns(k, n - k));
    }
    w
}

/// Extends the orthonormal columns of `q` (`r x k`) to an `r x r`
/// orthogonal matrix whose first `k` columns are `q`, with the complement
/// from the Householder QR of `q`.
fn complete(q: DMatrix<f64>) -> DMatrix<f64> {
    let (r, k) = q.shape();
    if k == r {
        return q;
    }
    if k == 0 {
        return DMatrix::identity(r, r);
    }
    let mut qt = DMatrix::identity(r, r);
    q.clone().qr().q_tr_mul(&mut qt);
    let mut full = qt.transpose();
    full.columns_mut(0, k).copy_from(&q);
    full
}

/// Copies `f` into the destination's strided storage.
unsafe fn write(out: Out, f: DMatrix<f64>) {
    view_mut(out.p, f.nrows(), f.ncols(), out.ld).copy_from(&f);
}
