//! maglev-control: control laws, choppers and fault modes.
//!
//! It owns the 16 actuator-failure modes of a module and the seed's switch
//! matrix ([`FaultMode`]), seed 001's weighted fault-tolerant gain and its
//! weighting rule ([`seed001`], [`law`]), the closed-loop eigenvalue verdict
//! per mode ([`linear`]), seed 000's double loop ([`double_loop`]), seed
//! 002's PI state feedback by pole placement ([`place`]), and the averaged
//! chopper with the fault kinds of a magnet channel ([`chopper`]).
//!
//! ```
//! use maglev_control::{linear, seed001, FaultMode};
//! use maglev_model::{module::ModuleModel, ModuleParams};
//! let model = ModuleModel::new(&ModuleParams::cms3());
//! let (a, b) = model.linearize(&model.nominal_point());
//! let cl = linear::closed_loop(&a, &b, FaultMode::HEALTHY, seed001::ALPHA, &seed001::k_prime());
//! assert!(linear::spectral_abscissa(&cl) < 0.0);
//! ```

pub mod chopper;
pub mod double_loop;
pub mod fault;
pub mod file;
pub mod law;
pub mod linear;
pub mod place;
pub mod pwm;
pub mod response;
pub mod seed001;

pub use fault::FaultMode;
pub use seed001::ModuleGain;
