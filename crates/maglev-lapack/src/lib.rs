//! Pure-Rust BLAS/LAPACK symbols for clarabel's semidefinite cones.
//!
//! clarabel 0.11 with `features = ["sdp", "blas-src", "lapack-src"]` and no
//! backend compiles against the `blas`/`lapack` crates but leaves their
//! Fortran-ABI symbols undefined. This crate owns those symbols: it exports
//! the f64 routines the PSD cone links against, implemented on nalgebra, so the
//! workspace builds with cargo alone and needs no system library.
//!
//! | symbol | computes |
//! | --- | --- |
//! | [`dsyevr_`] | symmetric eigenvalues/vectors (range `A`, `V`, `I`) |
//! | [`dpotrf_`], [`dpotrs_`] | Cholesky factor and solve |
//! | [`dgesdd_`], [`dgesvd_`] | singular value decomposition (one-sided Jacobi) |
//! | [`dgesv_`] | LU solve with partial pivoting |
//! | [`dgemm_`], [`dgemv_`], [`dsymv_`], [`dsyrk_`], [`dsyr2k_`] | BLAS kernels |
//!
//! Every routine follows the reference interface: arguments by pointer,
//! column-major storage with leading dimensions, 1-based pivots, `info`
//! codes (`-k` for an illegal k-th argument, `> 0` for numerical failure)
//! and workspace queries (`lwork = -1` writes the size into `work[0]`). Only
//! the strided submatrix an argument describes is read or written. A BLAS
//! routine given an illegal argument reports it on stderr and aborts, as the
//! reference `xerbla` does.
//!
//! Decompositions come from nalgebra (symmetric eigen, Cholesky, LU) except
//! the SVD: nalgebra 0.35's SVD loses accuracy on clustered singular values
//! (dimforge/nalgebra#1172), which clarabel's PSD scaling produces near
//! convergence, so the SVD is one-sided Jacobi (as LAPACK's `dgesvj`).
//!
//! Differences from LAPACK: `abstol` of `dsyevr_` is ignored (nalgebra's
//! tolerance applies); non-finite input to the eigen/SVD routines is
//! reported (`info = 1`, or `-4` for `dgesdd_` as LAPACK does for NaN)
//! instead of processed; the SVDs use no workspace beyond `work[0]`, so they
//! report LAPACK's documented minimum `lwork` but accept any `lwork >= 1`
//! (`dsyevr_` enforces its documented minimum, as LAPACK does).

//! # Linking
//!
//! Nothing calls these functions by name from Rust; they satisfy the linker.
//! In the crate that depends on clarabel, write
//!
//! ```
//! use maglev_lapack as _;
//! ```
//!
//! so the crate is linked into the final binary.
//!
//! # The `openblas` feature
//!
//! With `--features maglev-lapack/openblas` the crate exports nothing and its
//! build script links the system OpenBLAS (`-lopenblas`, which must then be
//! installed, e.g. Debian's `libopenblas-dev`), which provides the same
//! symbols. The default build needs nothing from the system.

#[cfg(not(feature = "openblas"))]
mod blas;
#[cfg(not(feature = "openblas"))]
mod chol;
#[cfg(not(feature = "openblas"))]
mod eigen;
#[cfg(not(feature = "openblas"))]
mod lu;
#[cfg(not(feature = "openblas"))]
mod strided;
#[cfg(not(feature = "openblas"))]
mod svd;

#[cfg(not(feature = "openblas"))]
pub use self::{
    blas::{dgemm_, dgemv_, dsymv_, dsyr2k_, dsyrk_},
    chol::{dpotrf_, dpotrs_},
    eigen::dsyevr_,
    lu::dgesv_,
    svd::{dgesdd_, dgesvd_},
};
