//! The LMI layer: decision variables, affine matrix expressions, `≽`/`≼`
//! constraints with a margin, a linear objective, and their one mapping onto
//! clarabel's conic standard form (or, for small problems of LMIs only,
//! onto the dense interior-point method of [`crate::sdp`]:
//! [`Backend::Dense`]).
//!
//! An LMI `F(x) = F0 + Σ_k x_k F_k ≽ m I` becomes the slack
//! `s = b − A x = svec(F(x) − m I)` in `PSDTriangleConeT(n)`, where `svec`
//! takes the upper triangle column by column — (0,0), (0,1), (1,1), (0,2), … —
//! and multiplies off-diagonal entries by √2 (clarabel's convention, which
//! makes `⟨svec X, svec Y⟩ = tr(XY)`). [`svec_into`] is the only place that
//! knows this order; every constraint goes through it.
//!
//! A returned point is never trusted because of the solver's status: every
//! constraint is re-evaluated in f64 at the returned `x` and its smallest
//! eigenvalue reported ([`Check`]). A [`Solution`] is `verified` only when all
//! checks hold.
//!
//! ```
//! use maglev_robust::lmi::{Affine, Problem};
//! use nalgebra::DMatrix;
//! // λmax of M as min t s.t. t I − M ≽ 0.
//! let m = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
//! let mut p = Problem::new();
//! let t = p.scalar();
//! p.psd("t I - M", Affine::identity_times(2, t) - Affine::constant(m), 0.0);
//! p.minimize(&Affine::from(t));
//! let sol = p.solve().unwrap();
//! assert!(sol.verified());
//! assert!((sol.scalar(t) - 3.0).abs() < 1e-6);
//! ```
//!
//! The stages, each in its own file: the expressions ([`Affine`] and the
//! variables, `expr`), the problem they are posed in ([`Problem`],
//! `problem`), its mapping onto a solver (`clarabel`'s standard form or
//! `dense` blocks for [`crate::sdp`], chosen in `solve`), and the f64
//! re-check of the returned point (`check`). [`Problem::solve`] runs them
//! in that order.

mod check;
mod clarabel;
mod dense;
mod expr;
mod problem;
mod solve;

pub use crate::svec::{smat, svec_into};
pub use check::{max_eigenvalue, min_eigenvalue, Check, Solution};
pub use expr::{Affine, MatVar, Scalar, SymVar};
pub use problem::{Backend, LmiError, Problem, SolveOptions, RELATIVE_MARGIN};
