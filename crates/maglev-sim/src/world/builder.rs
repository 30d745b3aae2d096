//! The rapier world of a vehicle: the fixed guideway, a dynamic body per
//! carrier and for the car, the magnet and skid colliders.

use super::sim_world::{CarrierBody, ContactPoint, SimWorld, Touches};
use crate::vehicle::{CarBody, Carrier, Vehicle, MAGNET_HALF_HEIGHT, SKID_DEPTH};
use rapier3d::math::Vector;
use rapier3d::prelude::*;
use std::collections::HashMap;

/// Contact force (N) above which a collider pair counts as touching.
const TOUCH_FORCE: f64 = 1.0;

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
            start_gap: vehicle.nominal_gap.m(),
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
        let lift = v.nominal_gap.m() - self.start_gap;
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
            let top = -v.skid_gap.m() - SKID_DEPTH;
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
fn add_car(physics: &mut PhysicsWorld, car: &CarBody, lift: f64) -> RigidBodyHandle {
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

fn add_carrier(physics: &mut PhysicsWorld, c: &Carrier, index: usize, lift: f64) -> CarrierBody {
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
