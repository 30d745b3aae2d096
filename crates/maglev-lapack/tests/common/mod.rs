//! Shared test helpers: the Fortran symbols, padded column-major storage
//! and deterministic random matrices.
#![allow(dead_code, clippy::too_many_arguments)]

use std::ffi::{c_char, c_int};

pub use maglev_model::rng::SplitMix64;
use nalgebra::DMatrix;

// Link the crate under test so its symbols resolve the declarations below.
use maglev_lapack as _;

unsafe extern "C" {
    pub fn dgemm_(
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
    );
    pub fn dgemv_(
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
    );
    pub fn dsymv_(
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
    );
    pub fn dsyrk_(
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
    );
    pub fn dsyr2k_(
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
    );
    pub fn dsyevr_(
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
        abstol: *const f64,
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
    );
    pub fn dpotrf_(
        uplo: *const c_char,
        n: *const c_int,
        a: *mut f64,
        lda: *const c_int,
        info: *mut c_int,
    );
    pub fn dpotrs_(
        uplo: *const c_char,
        n: *const c_int,
        nrhs: *const c_int,
        a: *const f64,
        lda: *const c_int,
        b: *mut f64,
        ldb: *const c_int,
        info: *mut c_int,
    );
    pub fn dgesdd_(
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
        iwork: *mut c_int,
        info: *mut c_int,
    );
    pub fn dgesvd_(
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
    );
    pub fn dgesv_(
        n: *const c_int,
        nrhs: *const c_int,
        a: *mut f64,
        lda: *const c_int,
        ipiv: *mut c_int,
        b: *mut f64,
        ldb: *const c_int,
        info: *mut c_int,
    );
}

/// Fills the padding of every strided array; must be unchanged afterwards.
pub const PAD: f64 = 1e300;

/// A Fortran flag argument.
pub fn ch(c: u8) -> c_char {
    c as c_char
}

/// A `rows x cols` column-major matrix stored with leading dimension
/// `rows + extra` and `extra` more elements after the last column, all of
/// the padding set to [`PAD`].
pub struct Padded {
    pub rows: usize,
    pub cols: usize,
    pub ld: usize,
    pub data: Vec<f64>,
}

impl Padded {
    pub fn new(m: &DMatrix<f64>, extra: usize) -> Self {
        let (rows, cols) = m.shape();
        let ld = rows.max(1) + extra;
        let mut data = vec![PAD; ld * cols + extra];
        for j in 0..cols {
            for i in 0..rows {
                data[i + j * ld] = m[(i, j)];
            }
        }
        Self {
            rows,
            cols,
            ld,
            data,
        }
    }

    /// A matrix of `rows x cols` filled with `value`.
    pub fn filled(rows: usize, cols: usize, value: f64, extra: usize) -> Self {
        Self::new(&DMatrix::from_element(rows, cols, value), extra)
    }

    pub fn ld(&self) -> c_int {
        self.ld as c_int
    }

    pub fn ptr(&mut self) -> *mut f64 {
        self.data.as_mut_ptr()
    }

    /// The `rows x cols` submatrix.
    pub fn get(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.rows, self.cols, |i, j| self.data[i + j * self.ld])
    }

    /// Panics unless every padding element still holds [`PAD`].
    pub fn assert_padding(&self) {
        for (k, x) in self.data.iter().enumerate() {
            let (i, j) = (k % self.ld, k / self.ld);
            if i >= self.rows || j >= self.cols {
                assert_eq!(x.to_bits(), PAD.to_bits(), "padding at offset {k} changed");
            }
        }
    }
}

/// Test data from the workspace's seeded generator.
pub trait Random {
    /// Uniform in [-1, 1).
    fn signed(&mut self) -> f64;

    /// A `rows x cols` matrix of [`Random::signed`] entries, column by column.
    fn matrix(&mut self, rows: usize, cols: usize) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| self.signed())
    }

    /// A well-conditioned symmetric positive definite matrix: B B^T + n I.
    fn spd(&mut self, n: usize) -> DMatrix<f64> {
        let b = self.matrix(n, n);
        &b * b.transpose() + DMatrix::identity(n, n) * n as f64
    }

    /// A symmetric matrix Q diag(values) Q^T with a random orthogonal Q.
    fn with_spectrum(&mut self, values: &[f64]) -> DMatrix<f64> {
        let n = values.len();
        let q = self.matrix(n, n).qr().q();
        &q * DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(values)) * q.transpose()
    }
}

impl Random for SplitMix64 {
    fn signed(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }
}

/// `m` with the entries outside the `uplo` triangle replaced by `value`.
pub fn only_triangle(m: &DMatrix<f64>, upper: bool, value: f64) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| {
        if (upper && i <= j) || (!upper && i >= j) {
            m[(i, j)]
        } else {
            value
        }
    })
}

/// Largest absolute entry of `a - b`.
pub fn max_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).amax()
}
