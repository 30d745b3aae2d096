//! The world a run drives: the bodies' states and mass properties, the
//! forces of a step, the colliders moved with the track, and the step that
//! reconciles rapier's integration with the predicted motion.

use super::motion::{BodyState, Mobility, Motion};
use rapier3d::math::Vector;
use rapier3d::prelude::*;
use std::collections::HashMap;
use std::sync::Mutex;

/// Longest motion in one step (m) the broad phase looks ahead for a carrier
/// near a contact (see [`SimWorld::watch`]).
const SOFT_CCD: f64 = 0.02;

/// A collider of a carrier that can touch the guideway.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ContactPoint {
    /// Magnet `magnet` of carrier `carrier` against the rail.
    Rail { carrier: usize, magnet: usize },
    /// Skid `skid` of carrier `carrier` on the landing surface.
    Skid { carrier: usize, skid: usize },
}

/// Rapier handles of one carrier.
#[derive(Debug, Clone)]
pub struct CarrierBody {
    pub body: RigidBodyHandle,
    pub magnets: Vec<ColliderHandle>,
    pub skids: Vec<ColliderHandle>,
    /// Carrier-local centres of the magnet and skid colliders on a flat track.
    pub(super) magnet_base: Vec<Vector>,
    pub(super) skid_base: Vec<Vector>,
    /// The rail heights the colliders are shifted by now (m).
    pub(super) magnet_shift: Vec<f64>,
    pub(super) skid_shift: Vec<f64>,
}

/// Collects rapier's contact force events.
#[derive(Default)]
pub(super) struct Touches(pub(super) Mutex<Vec<(ColliderHandle, ColliderHandle, f64)>>);

impl EventHandler for Touches {
    fn handle_collision_event(
        &self,
        _: &RigidBodySet,
        _: &ColliderSet,
        _: CollisionEvent,
        _: Option<&ContactPair>,
    ) {
    }

    fn handle_contact_force_event(
        &self,
        _: f64,
        _: &RigidBodySet,
        _: &ColliderSet,
        pair: &ContactPair,
        force: f64,
    ) {
        if let Ok(mut v) = self.0.lock() {
            v.push((pair.collider1, pair.collider2, force));
        }
    }

    fn handle_soft_body_tear_event(&self, _: &SoftBodySet, _: &SoftBodyTearEvent) {}
}

/// The rapier world of a run and what the time loop needs to drive it.
pub struct SimWorld {
    pub physics: PhysicsWorld,
    pub guideway: RigidBodyHandle,
    pub carriers: Vec<CarrierBody>,
    pub car: Option<RigidBodyHandle>,
    pub(super) contacts: HashMap<ColliderHandle, ContactPoint>,
    pub(super) touches: Touches,
    /// Rapier's solver substeps `N` where contacts may act.
    pub(super) substeps: usize,
}

impl SimWorld {
    pub fn state(&self, h: RigidBodyHandle) -> BodyState {
        let rb = &self.physics.bodies[h];
        BodyState {
            pose: *rb.position(),
            linvel: rb.linvel(),
            angvel: rb.angvel(),
            com: rb.center_of_mass(),
        }
    }

    pub fn mobility(&self, h: RigidBodyHandle) -> Mobility {
        let rb = &self.physics.bodies[h];
        let mp = rb.mass_properties();
        Mobility {
            inv_mass: mp.effective_inv_mass,
            inv_inertia: mp.effective_world_inv_inertia,
            mass: rb.mass(),
        }
    }

    pub fn gravity(&self) -> Vector {
        self.physics.gravity
    }

    /// Clears last step's forces and torques of every body.
    pub fn reset_forces(&mut self) {
        for (_, rb) in self.physics.bodies.iter_mut() {
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
    }

    /// Adds a force (N, world) at a world point, held over the next step.
    pub fn add_force(&mut self, h: RigidBodyHandle, force: Vector, point: Vector) {
        self.physics.bodies[h].add_force_at_point(force, point, false);
    }

    /// Shifts carrier `c`'s magnet and skid colliders down by the rail height
    /// under each (m), so that contact happens at the true gaps. A collider
    /// moves only when it is more than `tolerance` (m) off: moving one makes
    /// rapier recompute its body, and a carrier far from any contact can
    /// carry colliders a little off the track's shape.
    pub fn shift_colliders(
        &mut self,
        c: usize,
        magnet_dz: &[f64],
        skid_dz: &[f64],
        tolerance: f64,
    ) {
        let carrier = &mut self.carriers[c];
        let magnets = carrier
            .magnets
            .iter()
            .zip(&carrier.magnet_base)
            .zip(carrier.magnet_shift.iter_mut())
            .zip(magnet_dz);
        let skids = carrier
            .skids
            .iter()
            .zip(&carrier.skid_base)
            .zip(carrier.skid_shift.iter_mut())
            .zip(skid_dz);
        for (((h, base), shift), &dz) in magnets.chain(skids) {
            if dz == *shift || (dz - *shift).abs() < tolerance {
                continue;
            }
            if let Some(co) = self.physics.colliders.get_mut(*h) {
                co.set_translation_wrt_parent(*base - Vector::Z * dz);
                *shift = dz;
            }
        }
    }

    /// Steps rapier, then moves every body that touched nothing by the
    /// difference between its predicted motion and rapier's integration of
    /// the held mean force (see the module doc). `motions` pairs bodies with
    /// their predicted motion over the step. With `contacts` false (nothing
    /// within reach of the rail or the skids) rapier takes one solver
    /// substep instead of `N`: free flight is exact after the
    /// reconciliation at any `N`, substeps only help contacts. Returns the
    /// contact points that carried a force during the step.
    pub fn step(
        &mut self,
        motions: &[(RigidBodyHandle, Motion)],
        contacts: bool,
    ) -> Vec<(ContactPoint, f64)> {
        let n = if contacts { self.substeps } else { 1 };
        self.physics.integration_parameters.num_solver_iterations = n;
        let c_n = (n as f64 + 1.0) / (2.0 * n as f64);
        self.physics.step_with_events(&(), &self.touches);
        let touched: Vec<(ContactPoint, f64)> = {
            let mut events = self
                .touches
                .0
                .lock()
                .map(|mut v| std::mem::take(&mut *v))
                .unwrap_or_default();
            events
                .drain(..)
                .filter_map(|(a, b, f)| {
                    self.contacts
                        .get(&a)
                        .or_else(|| self.contacts.get(&b))
                        .map(|p| (*p, f))
                })
                .collect()
        };
        let h = self.physics.integration_parameters.dt;
        for (body, motion) in motions {
            let in_contact = touched.iter().any(|(p, _)| {
                let c = match p {
                    ContactPoint::Rail { carrier, .. } | ContactPoint::Skid { carrier, .. } => {
                        *carrier
                    }
                };
                self.carriers[c].body == *body
            });
            if in_contact {
                continue;
            }
            let (dx, dtheta) = motion.correction(h, c_n);
            let rb = &mut self.physics.bodies[*body];
            let com = rb.center_of_mass();
            let turn = Rotation::from_scaled_axis(dtheta);
            let mut pose = *rb.position();
            // Turn about the centre of mass, then shift it.
            pose.translation = com + turn * (pose.translation - com) + dx;
            pose.rotation = (turn * pose.rotation).normalize();
            rb.set_position(pose, false);
        }
        touched
    }

    /// Moves every body on by its predicted motion over rapier's step
    /// without stepping rapier: what [`SimWorld::step`] ends with when
    /// nothing is within reach of the rail or the skids. Rapier's step of a
    /// free body integrates the held mean force into its velocity (`dv`,
    /// `dω` of the prediction, which summed the same force at the fine
    /// step) and the reconciliation then puts it where the prediction says;
    /// with no contact possible its broad and narrow phases find nothing,
    /// so the step is had here at a fraction of its cost. Rapier picks up
    /// the moved bodies (`set_position` marks them) at its next step.
    #[inline(always)]
    pub fn coast(&mut self, motions: &[(RigidBodyHandle, Motion)]) {
        let h = self.physics.integration_parameters.dt;
        for (body, motion) in motions {
            let rb = &mut self.physics.bodies[*body];
            let (linvel, angvel, com) = (rb.linvel(), rb.angvel(), rb.center_of_mass());
            let turn = Rotation::from_scaled_axis(angvel * h + motion.dtheta);
            let mut pose = *rb.position();
            // Turn about the centre of mass, then move it on.
            pose.translation = com + turn * (pose.translation - com) + linvel * h + motion.dx;
            pose.rotation = (turn * pose.rotation).normalize();
            rb.set_position(pose, false);
            rb.set_linvel(linvel + motion.dv, false);
            rb.set_angvel(angvel + motion.domega, false);
        }
    }

    /// Makes the broad phase look ahead along carrier `c`'s motion, or stop
    /// doing so. A magnet pulled at the rail can close millimetres in a
    /// step, and the broad phase's leaves are fattened by 0.4 mm only (see
    /// `integration_parameters`); looking ahead (rapier's soft CCD) costs a
    /// predicted pose per collider and step, so only carriers near a contact
    /// do it.
    pub fn watch(&mut self, c: usize, near: bool) {
        let rb = &mut self.physics.bodies[self.carriers[c].body];
        let want = if near { SOFT_CCD } else { 0.0 };
        if rb.soft_ccd_prediction() != want {
            rb.set_soft_ccd_prediction(want);
        }
    }

    /// Bodies rapier disabled because their state became non-finite.
    pub fn quarantined(&self) -> bool {
        !self.physics.quarantine().is_empty()
    }
}
