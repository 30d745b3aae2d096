//! LAPACK routines through their Fortran symbols, against nalgebra and
//! against their defining identities, one module per routine family:
//! [`eigen`] (`dsyevr_`), [`chol`] (`dpotrf_`, `dpotrs_`), [`svd`]
//! (`dgesdd_`, `dgesvd_`) and [`lu`] (`dgesv_`); [`svd_accuracy`] measures
//! the SVD against the double-double reference of [`dd`].
//!
//! Tolerances ([`svd_accuracy`] states its own): the matrices are at most
//! 9 x 9 with O(1) entries and condition numbers below about 1e2.
//! Backward-stable factorizations then reproduce A to about n * eps * |A|
//! ~ 1e-14, and well-separated eigen/singular values (gaps >= 0.3) agree
//! to the same order, so 1e-12 (scaled by |A| where it is larger than 1)
//! leaves a wide margin. Eigen/singular vectors are compared through
//! identities (residuals, orthogonality), never entrywise: their signs are
//! arbitrary.

// The helpers mirror the Fortran argument lists.
#![allow(clippy::too_many_arguments)]

#[path = "../common/mod.rs"]
mod common;

mod chol;
mod dd;
mod eigen;
mod lu;
mod svd;
mod svd_accuracy;

const TOL: f64 = 1e-12;
