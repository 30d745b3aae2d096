//! Fortran-argument helpers: flags, sizes and strided nalgebra views.

use std::ffi::{c_char, c_int};
use std::slice;

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, DVector, Dyn};

/// A view with run-time row and column strides.
pub(crate) type View<'a> = DMatrixView<'a, f64, Dyn, Dyn>;
/// A mutable view with unit row stride (a column-major submatrix).
pub(crate) type ViewMut<'a> = DMatrixViewMut<'a, f64, nalgebra::U1, Dyn>;

/// Reads a Fortran character flag, upper-cased.
pub(crate) unsafe fn flag(p: *const c_char) -> u8 {
    (*p as u8).to_ascii_uppercase()
}

/// The argument checks of a LAPACK routine: their result, or on the first
/// illegal argument `k` the routine's `info = -k` and `None` (the routine
/// then returns without touching its outputs).
pub(crate) unsafe fn checked<T>(
    info: *mut c_int,
    parse: impl FnOnce() -> Result<T, c_int>,
) -> Option<T> {
    parse().map_err(|arg| *info = -arg).ok()
}

/// A leading dimension: at least `max(1, rows)`, else illegal argument `arg`.
pub(crate) unsafe fn ld(p: *const c_int, rows: usize, arg: c_int) -> Result<usize, c_int> {
    let v = usize::try_from(*p).map_err(|_| arg)?;
    check(v >= rows.max(1), arg)?;
    Ok(v)
}

/// Whether an operand is used as stored or transposed.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Trans {
    No,
    Yes,
}

impl Trans {
    /// Parses `N` or `T`/`C` (conjugation is a no-op for real data).
    pub(crate) fn parse(c: u8) -> Option<Self> {
        match c {
            b'N' => Some(Self::No),
            b'T' | b'C' => Some(Self::Yes),
            _ => None,
        }
    }
}

/// Which triangle of a symmetric matrix is referenced.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Uplo {
    Upper,
    Lower,
}

impl Uplo {
    /// Parses `U` or `L`.
    pub(crate) fn parse(c: u8) -> Option<Self> {
        match c {
            b'U' => Some(Self::Upper),
            b'L' => Some(Self::Lower),
            _ => None,
        }
    }

    /// Whether entry `(i, j)` lies in this triangle (diagonal included).
    pub(crate) fn contains(self, i: usize, j: usize) -> bool {
        match self {
            Self::Upper => i <= j,
            Self::Lower => i >= j,
        }
    }
}

/// Elements spanned by a `rows x cols` view with the given strides.
fn span(rows: usize, cols: usize, rs: usize, cs: usize) -> usize {
    if rows == 0 || cols == 0 {
        0
    } else {
        (rows - 1) * rs + (cols - 1) * cs + 1
    }
}

/// `op(A)` as a `rows x cols` view of column-major storage with leading
/// dimension `ld`: for `Trans::Yes` the stored matrix is `cols x rows`.
pub(crate) unsafe fn view<'a>(
    p: *const f64,
    t: Trans,
    rows: usize,
    cols: usize,
    ld: usize,
) -> View<'a> {
    let (rs, cs) = match t {
        Trans::No => (1, ld),
        Trans::Yes => (ld, 1),
    };
    let len = span(rows, cols, rs, cs);
    let data = if len == 0 {
        &[]
    } else {
        slice::from_raw_parts(p, len)
    };
    View::from_slice_with_strides_generic(data, Dyn(rows), Dyn(cols), Dyn(rs), Dyn(cs))
}

/// Mutable `rows x cols` column-major submatrix with leading dimension `ld`.
pub(crate) unsafe fn view_mut<'a>(p: *mut f64, rows: usize, cols: usize, ld: usize) -> ViewMut<'a> {
    let len = span(rows, cols, 1, ld);
    let data = if len == 0 {
        &mut []
    } else {
        slice::from_raw_parts_mut(p, len)
    };
    ViewMut::from_slice_with_strides_generic(data, Dyn(rows), Dyn(cols), nalgebra::U1, Dyn(ld))
}

/// The full symmetric matrix whose `uplo` triangle is stored in `a`.
pub(crate) fn symmetric(uplo: Uplo, a: &View) -> DMatrix<f64> {
    let n = a.nrows();
    DMatrix::from_fn(n, n, |i, j| {
        if uplo.contains(i, j) {
            a[(i, j)]
        } else {
            a[(j, i)]
        }
    })
}

/// `C := beta * C` on the `uplo` triangle (or all of `C` for `None`);
/// `beta = 0` sets zeros without reading `C`, as BLAS does.
pub(crate) fn scale(c: &mut ViewMut, beta: f64, uplo: Option<Uplo>) {
    for j in 0..c.ncols() {
        for i in 0..c.nrows() {
            if uplo.is_none_or(|u| u.contains(i, j)) {
                c[(i, j)] = if beta == 0.0 { 0.0 } else { beta * c[(i, j)] };
            }
        }
    }
}

/// Offset of logical element `i` of a BLAS vector of length `len` with
/// increment `inc` (a negative increment walks backwards from the end).
fn offset(i: usize, len: usize, inc: isize) -> isize {
    let i = i as isize;
    if inc > 0 {
        i * inc
    } else {
        (len as isize - 1 - i) * -inc
    }
}

/// Copies a strided BLAS vector into a contiguous one.
pub(crate) unsafe fn gather(p: *const f64, len: usize, inc: isize) -> DVector<f64> {
    DVector::from_fn(len, |i, _| *p.offset(offset(i, len, inc)))
}

/// Writes a contiguous vector back into a strided BLAS vector.
pub(crate) unsafe fn scatter(v: &DVector<f64>, p: *mut f64, inc: isize) {
    for (i, x) in v.iter().enumerate() {
        *p.offset(offset(i, v.len(), inc)) = *x;
    }
}

/// Prints the reference BLAS message for an illegal argument and aborts.
pub(crate) fn xerbla(name: &str, arg: c_int) -> ! {
    eprintln!(" ** On entry to {name} parameter number {arg} had an illegal value");
    std::process::abort()
}

/// Stores a LAPACK workspace size into `work[0]`.
pub(crate) unsafe fn set_work(work: *mut f64, size: usize) {
    *work = size as f64;
}

/// A dimension argument: non-negative, else illegal argument `arg`.
pub(crate) unsafe fn dim(p: *const c_int, arg: c_int) -> Result<usize, c_int> {
    usize::try_from(*p).map_err(|_| arg)
}

/// `Ok` when `ok`, else illegal argument `arg`.
pub(crate) fn check(ok: bool, arg: c_int) -> Result<(), c_int> {
    if ok {
        Ok(())
    } else {
        Err(arg)
    }
}

/// A vector increment: nonzero, else illegal argument `arg`.
pub(crate) unsafe fn inc(p: *const c_int, arg: c_int) -> Result<isize, c_int> {
    check(*p != 0, arg)?;
    Ok(*p as isize)
}
