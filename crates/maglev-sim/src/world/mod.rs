//! The rapier world: bodies, colliders, contacts, and the step that keeps
//! rapier's long mechanical step consistent with the short electrical one.
//!
//! Carriers (module beams, point masses) and the car body are dynamic bodies
//! whose mass properties come from the [`Vehicle`], not from their colliders
//! (density 0). Lateral motion and yaw are locked (guidance is not modelled);
//! a point only heaves. Each carrier has a collider per magnet whose top face
//! is the pole face, and a skid collider per landing skid; the guideway (a
//! fixed body) has the rail underside at `z = 0` and a landing surface the
//! skids meet when the gap is the skid gap. Only magnets meet the rail and
//! only skids meet the landing surface. On a non-flat track the beam-side
//! colliders are shifted by the local rail height each step, so contact
//! happens where the analytic gap says (contact in the track-flattened frame).
//!
//! # The multirate step
//! Rapier integrates a force held over its step `H`; the magnet forces vary
//! within it (the currents are advanced at the electrical step `h = H/M`). The
//! time loop therefore predicts each body's motion inside the step from all
//! forces it knows (magnets at every `h`, springs, loads and gravity held),
//! uses it for the gaps, and hands rapier the mean force, which gives the
//! right velocity change. Rapier's position change for a held force is
//! `c_N H² ā` with `c_N = (N+1)/(2N)` for `N` solver substeps, where the
//! sub-stepped prediction gives `∫(H−τ) a(τ) dτ`; [`SimWorld::step`] adds the
//! difference afterwards ([`Motion::correction`]). Contacts stay rapier's own:
//! a body that touched something during the step keeps rapier's position.
//!
//! `motion.rs` has the kinematics the prediction and the reconciliation
//! share ([`BodyState`], [`Motion`], [`Mobility`]), `builder.rs` the
//! construction of the bodies and colliders ([`WorldBuilder`]), and
//! `sim_world.rs` the world a run drives and its step ([`SimWorld`]).
//!
//! [`Vehicle`]: crate::vehicle::Vehicle

mod builder;
mod motion;
mod sim_world;

#[cfg(test)]
mod tests;

pub use builder::WorldBuilder;
pub use motion::{BodyState, Mobility, Motion};
pub use sim_world::{CarrierBody, ContactPoint, SimWorld};
