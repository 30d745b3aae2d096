//! maglev-control: what a magnet channel's controller and power electronics
//! do, what can break in them, and whether the laws hold the reduced models.
//!
//! One room: the control side of a suspension, on the models of
//! `maglev-model` and below the full simulation of `maglev-sim`. It owns
//!
//! - the laws: seed 001's weighted fault-tolerant gain and its weighting
//!   rule ([`seed001`], [`law`]), seed 000's double loop ([`double_loop`]),
//!   seed 002's PI state feedback by pole placement ([`place`]);
//! - the actuators between a law and a coil: the averaged chopper and its
//!   over-current protection ([`chopper`]), the switching chopper ([`pwm`]);
//! - what fails: the 16 actuator-failure modes of a module and the seed's
//!   switch matrix ([`FaultMode`]), the fault kinds of a magnet channel
//!   ([`chopper::FaultKind`]);
//! - the laws' own verdicts on the reduced models: the closed-loop
//!   eigenvalues per mode ([`linear`]) and the time responses with their
//!   step figures ([`response`]);
//! - the controller file, the TOML form of a law's gains ([`file`](mod@file)).
//!
//! [`response`] is here, not in `maglev-sim`, because it is the laws'
//! check on `maglev-model`'s reduced models (RK4 on the point and the ball
//! rig under [`double_loop`] and [`place`]), as [`linear`] is their check
//! on the linearization; the full simulation (rapier, recorders,
//! scenarios) is a different job that only uses the laws.
//! [`file`](mod@file) is here because it is the serialized form of this
//! crate's gains and checks what the laws need (4 rows of 8, a positive
//! α); its users (`maglev-sim`'s scenarios, the program's `synthesize`)
//! load and write it through these types.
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
