//! The vehicle as one system: its continuous-time right-hand side, its
//! levitated equilibrium and the Jacobian there.
//!
//! The state is every mechanical degree of freedom rapier leaves free (a
//! module's heave and pitch, the car body's heave, pitch and roll; lateral
//! motion and yaw are locked), their rates, and the current of every coil
//! that is not broken. The right-hand side is assembled from the
//! simulation's own pieces: rapier's mass properties with its axis locks
//! ([`Mobility`]), the small-rotation kinematics of the time loop's
//! prediction ([`Motion`]), the coil's force law and circuit ([`Coil`]),
//! the air springs' [`AirSpring::force`], each carrier's [`Controller`] and
//! the averaged chopper with its protection. What it leaves out, and why
//! that is safe at a levitated equilibrium: contacts (nothing touches),
//! the track (flat: its irregularity is a disturbance, not a parameter),
//! the controllers' sample-and-hold (half a 0.1 ms sample of delay against
//! closed-loop poles below ~10³ rad/s) and the turning of lever arms
//! (second order in rotations of ~10⁻³ rad).
//!
//! Heave is rapier's `z` (up, m), roll and pitch its rotations about `x`
//! and `y` (rad), all from the configuration the simulation starts in.
//!
//! `state.rs` names the entries of the state, `model.rs` builds the
//! [`VehicleModel`] from a [`Setup`](crate::setup::Setup), `rhs.rs` is its
//! right-hand side, `jacobian.rs` the Jacobian's analytic slopes,
//! `equilibrium.rs` Newton's method for the levitated equilibrium,
//! `modes.rs` the eigenvalues and who moves in each, `analysis.rs`
//! puts the three together ([`VehicleModel::analyse`]), and `coupled.rs`
//! writes the same right-hand side out as data for the vehicle's proofs
//! ([`VehicleModel::coupled_loop`]).
//!
//! [`Mobility`]: crate::world::Mobility
//! [`Motion`]: crate::world::Motion
//! [`Coil`]: crate::coil::Coil
//! [`AirSpring::force`]: crate::vehicle::AirSpring::force
//! [`Controller`]: crate::control::Controller

mod analysis;
mod coupled;
mod equilibrium;
mod error;
mod jacobian;
mod model;
mod modes;
mod rhs;
mod state;

pub use analysis::Analysis;
pub use equilibrium::Equilibrium;
pub use error::LinearizeError;
pub use model::VehicleModel;
pub use modes::{modes, spectral_abscissa, Mode};
pub use state::{Axis, BodyId, Dof, MagnetId, State};
