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

use crate::vehicle::{Vehicle, MAGNET_HALF_HEIGHT, SKID_DEPTH};
use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::*;
use std::collections::HashMap;
use std::sync::Mutex;

/// Longest motion in one step (m) the broad phase looks ahead for a carrier
/// near a contact (see [`SimWorld::watch`]).
const SOFT_CCD: f64 = 0.02;

/// Contact force (N) above which a collider pair counts as touching.
const TOUCH_FORCE: f64 = 1.0;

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
    magnet_base: Vec<Vector>,
    skid_base: Vec<Vector>,
    /// The rail heights the colliders are shifted by now (m).
    magnet_shift: Vec<f64>,
    skid_shift: Vec<f64>,
}

/// The kinematic state of a body at the start of a step.
#[derive(Debug, Clone, Copy)]
pub struct BodyState {
    pub pose: Pose,
    pub linvel: Vector,
    pub angvel: Vector,
    /// World centre of mass.
    pub com: Vector,
}

/// A body's motion inside a step, relative to moving on at its initial
/// velocity: accumulated from the accelerations of the known forces.
#[derive(Debug, Clone, Copy, Default)]
pub struct Motion {
    pub dx: Vector,
    pub dv: Vector,
    pub dtheta: Vector,
    pub domega: Vector,
}

impl Motion {
    /// Advances by `dt` under linear and angular accelerations held over it.
    pub fn advance(&mut self, accel: Vector, alpha: Vector, dt: f64) {
        self.dx += self.dv * dt + accel * (0.5 * dt * dt);
        self.dv += accel * dt;
        self.dtheta += self.domega * dt + alpha * (0.5 * dt * dt);
        self.domega += alpha * dt;
    }

    /// Displacement of a point at lever arm `r` from the centre of mass.
    pub fn displacement(&self, r: Vector) -> Vector {
        self.dx + self.dtheta.cross(r)
    }

    pub fn velocity(&self, r: Vector) -> Vector {
        self.dv + self.domega.cross(r)
    }

    /// What to add to rapier's pose after a step of `h` with `c_n`: the
    /// predicted displacement minus the one rapier makes of the mean
    /// acceleration `dv / h`.
    pub fn correction(&self, h: f64, c_n: f64) -> (Vector, Vector) {
        (
            self.dx - self.dv * (c_n * h),
            self.dtheta - self.domega * (c_n * h),
        )
    }
}

/// Mass properties the prediction needs, with rapier's axis locks applied.
#[derive(Debug, Clone, Copy)]
pub struct Mobility {
    pub inv_mass: Vector,
    pub inv_inertia: AngularInertia,
    pub mass: f64,
}

impl Mobility {
    /// Linear and angular acceleration from a force and torque (about the
    /// centre of mass), gravity included and masked by the locks as rapier
    /// masks it.
    pub fn accel(&self, force: Vector, torque: Vector, gravity: Vector) -> (Vector, Vector) {
        (
            (force + gravity * self.mass) * self.inv_mass,
            self.inv_inertia * torque,
        )
    }
}

/// Collects rapier's contact force events.
#[derive(Default)]
struct Touches(Mutex<Vec<(ColliderHandle, ColliderHandle, f64)>>);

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

/// Builds the rapier world of a [`Vehicle`].
#[derive(Debug, Clone)]
pub struct WorldBuilder<'v> {
    vehicle: &'v Vehicle,
    step: f64,
    solver_substeps: usize,
    /// Gap at which carriers start (the nominal gap, or the skid gap).
    start_gap: f64,
}

impl<'v> WorldBuilder<'v> {
    pub fn new(vehicle: &'v Vehicle) -> Self {
        Self {
            vehicle,
            step: 1e-3,
            solver_substeps: 4,
            start_gap: vehicle.nominal_gap,
        }
    }

    /// Rapier's step `H` (s).
    pub fn step(mut self, h: f64) -> Self {
        self.step = h;
        self
    }

    /// Rapier's solver substeps `N` (contacts); default 4.
    pub fn solver_substeps(mut self, n: usize) -> Self {
        self.solver_substeps = n.max(1);
        self
    }

    /// Starts every carrier (and the car body with it) at gap `a`.
    pub fn start_gap(mut self, a: f64) -> Self {
        self.start_gap = a;
        self
    }

    pub fn build(self) -> SimWorld {
        let v = self.vehicle;
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -maglev_model::G);
        self.integration_parameters(&mut physics.integration_parameters);
        let lift = v.nominal_gap - self.start_gap;
        let guideway = self.guideway(&mut physics);
        let carriers = v
            .carriers
            .iter()
            .enumerate()
            .map(|(i, c)| add_carrier(&mut physics, c, i, lift))
            .collect::<Vec<_>>();
        let car = v.car.as_ref().map(|car| add_car(&mut physics, car, lift));
        // Rapier derives the effective masses at its first step; the time
        // loop needs them before it.
        for h in carriers.iter().map(|c| c.body).chain(car) {
            let colliders = &physics.colliders;
            if let Some(rb) = physics.bodies.get_mut(h) {
                rb.recompute_mass_properties_from_colliders(colliders);
            }
        }
        SimWorld {
            physics,
            guideway,
            contacts: contact_points(&carriers),
            carriers,
            car,
            touches: Touches::default(),
            substeps: self.solver_substeps,
        }
    }

    fn integration_parameters(&self, p: &mut IntegrationParameters) {
        p.dt = self.step;
        p.num_solver_iterations = self.solver_substeps;
        // Millimetre gaps, not metre-sized games: a 1 cm length unit keeps
        // the broad phase's fattened leaves (4 % of it) well inside the
        // 8 mm gaps, so a levitating vehicle has no contact pairs to update;
        // 10 µm of allowed penetration, contacts predicted 0.2 mm ahead; the
        // velocity caps stay at rapier's 3 and 400 m/s.
        let unit = 0.01;
        p.length_unit = unit;
        p.normalized_allowed_linear_error = 1e-5 / unit;
        p.normalized_prediction_distance = 2e-4 / unit;
        p.normalized_max_corrective_velocity = 3.0 / unit;
        p.normalized_max_linear_velocity = 400.0 / unit;
        // Steel on steel and skid pads, not game contacts: at 300 Hz and
        // damping ratio 5 a 1000 kg beam sees ~3.5e9 N/m at a 1 ms step
        // (rapier's 30/60 Hz give 1.4e8 N/m, which the unsaturated force
        // law of a stuck-on magnet pushes millimetres into the rail).
        let stiff = SpringCoefficients {
            natural_frequency: 300.0,
            damping_ratio: 5.0,
        };
        p.contact_softness = stiff;
        p.static_contact_softness = stiff;
    }

    /// The fixed guideway: a rail underside and a landing surface per side.
    fn guideway(&self, physics: &mut PhysicsWorld) -> RigidBodyHandle {
        let v = self.vehicle;
        let (x_lo, x_hi, y_lo, y_hi) = extent(v);
        let hx = (x_hi - x_lo) / 2.0 + 5.0;
        let cx = (x_hi + x_lo) / 2.0;
        let ground = physics.insert_body(RigidBodyBuilder::fixed());
        let ys: Vec<f64> = if y_hi - y_lo > 0.5 {
            vec![y_lo, y_hi]
        } else {
            vec![(y_lo + y_hi) / 2.0]
        };
        for y in ys {
            let rail = ColliderBuilder::cuboid(hx, 0.3, 0.05)
                .translation(Vector::new(cx, y, 0.05))
                .collision_groups(groups(Group::GROUP_2, Group::GROUP_1))
                .friction(0.0)
                .restitution(0.0);
            physics.insert_collider(rail, Some(ground));
            let top = -v.skid_gap - SKID_DEPTH;
            let landing = ColliderBuilder::cuboid(hx, 0.3, 0.05)
                .translation(Vector::new(cx, y, top - 0.05))
                .collision_groups(groups(Group::GROUP_4, Group::GROUP_3))
                .friction(0.0)
                .restitution(0.0);
            physics.insert_collider(landing, Some(ground));
        }
        ground
    }
}

fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

/// Longitudinal and lateral extent of the carriers (m).
fn extent(v: &Vehicle) -> (f64, f64, f64, f64) {
    v.carriers.iter().fold(
        (f64::MAX, f64::MIN, f64::MAX, f64::MIN),
        |(xl, xh, yl, yh), c| {
            let [x, y, _] = c.centre;
            let h = c.half_extents[0];
            (xl.min(x - h), xh.max(x + h), yl.min(y), yh.max(y))
        },
    )
}

/// The car body: heave and pitch, and roll for the vehicle's.
fn add_car(
    physics: &mut PhysicsWorld,
    car: &crate::vehicle::CarBody,
    lift: f64,
) -> RigidBodyHandle {
    let mut locks = LockedAxes::TRANSLATION_LOCKED_X
        | LockedAxes::TRANSLATION_LOCKED_Y
        | LockedAxes::ROTATION_LOCKED_Z;
    if !car.rolls {
        locks |= LockedAxes::ROTATION_LOCKED_X;
    }
    let [x, y, z] = car.centre;
    physics.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(x, y, z + lift))
            .additional_mass_properties(MassProperties::new(
                Vector::from(car.com),
                car.mass,
                Vector::from(car.inertia),
            ))
            .locked_axes(locks)
            .can_sleep(false),
    )
}

/// Which contact point each beam-side collider is.
fn contact_points(carriers: &[CarrierBody]) -> HashMap<ColliderHandle, ContactPoint> {
    let mut contacts = HashMap::new();
    for (carrier, c) in carriers.iter().enumerate() {
        for (magnet, h) in c.magnets.iter().enumerate() {
            contacts.insert(*h, ContactPoint::Rail { carrier, magnet });
        }
        for (skid, h) in c.skids.iter().enumerate() {
            contacts.insert(*h, ContactPoint::Skid { carrier, skid });
        }
    }
    contacts
}

fn add_carrier(
    physics: &mut PhysicsWorld,
    c: &crate::vehicle::Carrier,
    index: usize,
    lift: f64,
) -> CarrierBody {
    let mut locks = LockedAxes::TRANSLATION_LOCKED_X
        | LockedAxes::TRANSLATION_LOCKED_Y
        | LockedAxes::ROTATION_LOCKED_X
        | LockedAxes::ROTATION_LOCKED_Z;
    if !c.pitches {
        locks |= LockedAxes::ROTATION_LOCKED_Y;
    }
    let [x, y, z] = c.centre;
    let body = physics.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(x, y, z + lift))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                c.mass,
                Vector::from(c.inertia),
            ))
            .locked_axes(locks)
            .can_sleep(false)
            .user_data(index as u128),
    );
    let half_length = c.magnet_half_length();
    let collider = |shape: ColliderBuilder, at: Vector, member: Group, filter: Group| {
        shape
            .translation(at)
            .density(0.0)
            .friction(0.0)
            .restitution(0.0)
            .collision_groups(groups(member, filter))
            .active_events(ActiveEvents::CONTACT_FORCE_EVENTS)
            .contact_force_event_threshold(TOUCH_FORCE)
    };
    let magnet_base: Vec<Vector> = c
        .magnet_x
        .iter()
        .map(|&mx| Vector::new(mx, 0.0, -MAGNET_HALF_HEIGHT))
        .collect();
    let skid_base: Vec<Vector> = c
        .skid_x
        .iter()
        .map(|&sx| Vector::new(sx, 0.0, -SKID_DEPTH + 0.05))
        .collect();
    let magnets = magnet_base
        .iter()
        .map(|&at| {
            let shape = ColliderBuilder::cuboid(half_length, 0.1, MAGNET_HALF_HEIGHT);
            physics.insert_collider(
                collider(shape, at, Group::GROUP_1, Group::GROUP_2),
                Some(body),
            )
        })
        .collect();
    let skids = skid_base
        .iter()
        .map(|&at| {
            // A ball touches the landing surface right under its centre
            // whatever the beam's pitch: the end lands at the skid gap.
            let shape = ColliderBuilder::ball(0.05);
            physics.insert_collider(
                collider(shape, at, Group::GROUP_3, Group::GROUP_4),
                Some(body),
            )
        })
        .collect();
    CarrierBody {
        body,
        magnets,
        skids,
        magnet_shift: vec![0.0; magnet_base.len()],
        skid_shift: vec![0.0; skid_base.len()],
        magnet_base,
        skid_base,
    }
}

/// The rapier world of a run and what the time loop needs to drive it.
pub struct SimWorld {
    pub physics: PhysicsWorld,
    pub guideway: RigidBodyHandle,
    pub carriers: Vec<CarrierBody>,
    pub car: Option<RigidBodyHandle>,
    contacts: HashMap<ColliderHandle, ContactPoint>,
    touches: Touches,
    /// Rapier's solver substeps `N` where contacts may act.
    substeps: usize,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::CarModel;
    use maglev_model::ModuleParams;

    /// The reconciliation reproduces the exact motion under a force and
    /// torque held over a step: `x0 + v0 H + ½ a H²`, for any solver
    /// substep count (it relies on rapier's `c_N = (N+1)/(2N)`).
    #[test]
    fn corrected_step_is_exact_for_a_held_force() {
        let v = Vehicle::module(&ModuleParams::cms3(), CarModel::Body);
        for n in [1, 4, 7] {
            let mut w = WorldBuilder::new(&v).step(1e-3).solver_substeps(n).build();
            let car = w.car.unwrap();
            let beam = w.carriers[0].body;
            // Give the car a velocity, then hold an off-centre force on it.
            w.physics.bodies[car].set_linvel(Vector::new(0.0, 0.0, 0.01), true);
            w.physics.bodies[car].set_angvel(Vector::new(0.0, 0.002, 0.0), true);
            for _ in 0..3 {
                let s0 = w.state(car);
                let m = w.mobility(car);
                let force = Vector::new(0.0, 0.0, 3.0e4);
                let at = s0.com + Vector::new(0.9, 0.0, 0.0);
                w.reset_forces();
                w.add_force(car, force, at);
                // Hold the beam up so that nothing touches anything.
                let lift = w.mobility(beam).mass * maglev_model::G;
                w.add_force(beam, Vector::new(0.0, 0.0, lift), w.state(beam).com);
                let (a, alpha) = m.accel(force, (at - s0.com).cross(force), w.gravity());
                let mut motion = Motion::default();
                motion.advance(a, alpha, 1e-3);
                let touched = w.step(&[(car, motion)], true);
                assert!(touched.is_empty());
                let s1 = w.state(car);
                let h = 1e-3;
                let expect = s0.com + s0.linvel * h + a * (0.5 * h * h);
                // Metres of round-off on a metre-sized position: 1e-12 m.
                assert!(
                    (s1.com - expect).length() < 1e-12,
                    "N = {n}: {} vs {expect}",
                    s1.com
                );
                assert!(
                    (s1.linvel - (s0.linvel + a * h)).length() < 1e-12,
                    "N = {n}"
                );
                // Pitch: ½ α H² beyond ω0 H, small-angle (1e-6 rad) exact.
                let turn = (s1.pose.rotation * s0.pose.rotation.inverse()).to_scaled_axis();
                let want = s0.angvel * h + alpha * (0.5 * h * h);
                assert!((turn - want).length() < 1e-12, "N = {n}: {turn} vs {want}");
            }
        }
    }
}
