//! maglev-model: the physics of electromagnetic suspension, without control.
//!
//! It owns the parameter sets and their validation ([`params`], [`config`]),
//! the magnet force law ([`Magnet`]), the reduced nonlinear models of one
//! suspension point ([`point`]), the 4-magnet module ([`module`]) and the
//! seed-002 ball rig ([`ball_rig`]), their analytic linearizations, the
//! coupled vehicle's closed loop as data for its proofs ([`coupled`]), and the
//! fixed-step integrator they are simulated with ([`integrate`]), and the
//! unit types of values that cross a crate boundary or reach a file
//! ([`units`]), and the one random generator of the project ([`rng`]). SI
//! units throughout; gaps are downward-positive
//! (docs/conventions.md).
//!
//! ```
//! use maglev_model::{module::ModuleModel, ModuleParams};
//! let model = ModuleModel::new(&ModuleParams::cms3());
//! let (a, b) = model.linearize(&model.nominal_point());
//! // Open loop the module is unstable: a gap error grows.
//! let max_re = a.complex_eigenvalues().iter().map(|l| l.re).fold(f64::MIN, f64::max);
//! assert!(max_re > 0.0);
//! assert_eq!(b.ncols(), 4);
//! ```

pub mod ball_rig;
pub mod config;
pub mod contact;
pub mod coupled;
pub mod integrate;
pub mod magnet;
pub mod module;
pub mod params;
pub mod point;
pub mod rng;
pub mod units;

pub use config::ConfigError;
pub use magnet::{Magnet, G, MU0};
pub use params::{BallRigParams, ModuleParams, PointParams};
pub use units::{Current, Force, Gap, Time, Voltage};
