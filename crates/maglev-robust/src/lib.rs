//! maglev-robust: LMI modelling on clarabel, Lyapunov analysis, robust
//! certificates of fault modes, fault-tolerant gain synthesis and the
//! saturation ellipsoid.
//!
//! It owns
//! * the LMI layer ([`lmi`]): symmetric and general matrix variables, affine
//!   matrix expressions, `≽`/`≼` constraints with a margin, linear
//!   objectives, mapped once onto clarabel's `PSDTriangleConeT` (or onto a
//!   dense primal–dual interior-point method for small LMI problems,
//!   [`sdp`]; the two share the `svec` packing of [`svec`]), and the f64
//!   re-check of every returned point;
//! * well-scaled coordinates ([`scaling`]), Lyapunov equations and the
//!   decay rate a Lyapunov matrix proves ([`lyapunov`]), H∞ norms and
//!   stability radii ([`radius`]);
//! * quadratic stability and bounded-real problems ([`quadratic`]) over the
//!   gap polytope of a module ([`polytope`]);
//! * the 16-mode certificate of a module gain ([`certify`]), fault-tolerant
//!   synthesis ([`synthesis`]) and seed 000's saturation ellipsoid with its
//!   LMI counterpart ([`ellipsoid`]);
//! * sound verdicts about the faulted module ([`proof`]) and the coupled
//!   vehicle ([`vehicle`]).
//!
//! ```
//! use maglev_control::{seed001, FaultMode};
//! use maglev_model::{module::ModuleModel, ModuleParams};
//! use maglev_robust::certify::{certify_modes, CertifyOptions, Loop};
//! let model = ModuleModel::new(&ModuleParams::cms3());
//! let gain = seed001::k_prime();
//! let lp = Loop { model: &model, gain: &gain, alpha: seed001::ALPHA };
//! let report = certify_modes(lp, &[FaultMode::HEALTHY], &CertifyOptions::seed(&model)).unwrap();
//! let healthy = &report.modes[0];
//! // Quadratically stable over the 7..9 mm gap polytope, re-checked in f64.
//! assert!(healthy.certified());
//! // Seed 001's LMI (15) with D = F = I is not: the stability radius is far below 1.
//! assert!(!healthy.seed_lmi.feasible);
//! ```

// clarabel's PSD cone calls BLAS/LAPACK by their Fortran names; this crate
// provides them.
use maglev_lapack as _;

pub mod centers;
pub mod certify;
pub mod ellipsoid;
pub mod ellipsoid_bounds;
pub mod gap_band;
pub mod lmi;
pub mod lyapunov;
pub mod mode_view;
pub mod polytope;
/// Sound verdicts about the nonlinear, voltage-limited module after a fault.
pub mod proof;
pub mod proof_batch;
pub mod quadratic;
pub mod radius;
pub mod scaling;
pub mod sdp;
pub mod svec;
pub mod synthesis;
pub mod synthesis_pick;
pub mod vehicle;

pub use certify::{Certificate, ModeCertificate, ModuleCertificate};
pub use lmi::{Affine, LmiError, Problem, Solution};
pub use scaling::StateScaling;
