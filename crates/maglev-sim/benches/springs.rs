//! Air springs as rapier spring joints or as explicit force elements: cost
//! per rapier step and accuracy at the same 1 ms step.
//!
//! The secondary suspension of the 20-point vehicle alone: the 20 t car
//! body (heave, pitch, roll) on 20 air springs over 10 beams (heave,
//! pitch), the beams held up by constant forces (no magnets), the car
//! released 5 mm below its equilibrium with a small roll. The reference is
//! the explicit model at 1/64 of the step. Explicit springs read both
//! attachment points, compute `preload + k·compression + c·rate` and add
//! the force at both points. Joints are rapier's force-based position motor
//! on the vertical axis of a `GenericJoint` (an air spring carries its load
//! along the vertical, like the explicit element), solved by the constraint
//! solver every substep. A `SpringJoint` is a distance spring, a pin-jointed
//! strut that under its 9.8 kN preload pushes sideways when it tilts and so
//! makes the car's roll unstable: it is reported too, for the record.

use criterion::{criterion_group, criterion_main, Criterion};
use maglev_model::{ModuleParams, G};
use maglev_sim::vehicle::Vehicle;
use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::*;

/// Spring length between the attachment points (m): joints need a line.
const LENGTH: f64 = 0.3;

/// How the air springs are modelled.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Springs {
    Explicit,
    /// A force-based motor on the joint's vertical axis.
    VerticalJoint,
    /// rapier's `SpringJoint` (a distance spring).
    DistanceJoint,
}

struct Suspension {
    world: PhysicsWorld,
    car: RigidBodyHandle,
    beams: Vec<RigidBodyHandle>,
    /// (beam index, beam-local point, car-local point, preload, k, c)
    springs: Vec<(usize, Vector, Vector, f64, f64, f64)>,
    support: Vec<f64>,
    model: Springs,
}

fn build(v: &Vehicle, model: Springs, h: f64) -> Suspension {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -G);
    world.integration_parameters.dt = h;
    let car_spec = v.car.as_ref().unwrap();
    let c = Vector::from(car_spec.centre);
    let car = world.insert_body(
        RigidBodyBuilder::dynamic()
            .translation(c - Vector::new(0.0, 0.0, 0.005))
            .angvel(Vector::new(2e-3, 0.0, 0.0))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                car_spec.mass,
                Vector::from(car_spec.inertia),
            ))
            .locked_axes(
                LockedAxes::TRANSLATION_LOCKED_X
                    | LockedAxes::TRANSLATION_LOCKED_Y
                    | LockedAxes::ROTATION_LOCKED_Z,
            )
            .can_sleep(false),
    );
    let beams: Vec<RigidBodyHandle> = v
        .carriers
        .iter()
        .map(|b| {
            world.insert_body(
                RigidBodyBuilder::dynamic()
                    .translation(Vector::from(b.centre))
                    .additional_mass_properties(MassProperties::new(
                        Vector::ZERO,
                        b.mass,
                        Vector::from(b.inertia),
                    ))
                    .locked_axes(
                        LockedAxes::TRANSLATION_LOCKED_X
                            | LockedAxes::TRANSLATION_LOCKED_Y
                            | LockedAxes::ROTATION_LOCKED_X
                            | LockedAxes::ROTATION_LOCKED_Z,
                    )
                    .can_sleep(false),
            )
        })
        .collect();
    let mut springs = Vec::new();
    for s in &v.springs {
        let at = Vector::from(s.at);
        let car_at = Vector::from(s.car_at) + Vector::new(0.0, 0.0, LENGTH);
        springs.push((s.carrier, at, car_at, s.preload.n(), s.stiffness, s.damping));
        let rest = LENGTH + s.preload.n() / s.stiffness;
        let joint: Option<GenericJoint> = match model {
            Springs::Explicit => None,
            Springs::VerticalJoint => Some(
                GenericJointBuilder::new(JointAxesMask::empty())
                    .local_anchor1(at)
                    .local_anchor2(car_at)
                    .motor_position(JointAxis::LinZ, rest, s.stiffness, s.damping)
                    .motor_model(JointAxis::LinZ, MotorModel::ForceBased)
                    .build(),
            ),
            Springs::DistanceJoint => Some(
                SpringJointBuilder::new(rest, s.stiffness, s.damping)
                    .local_anchor1(at)
                    .local_anchor2(car_at)
                    .into(),
            ),
        };
        if let Some(j) = joint {
            world.insert_impulse_joint(beams[s.carrier], car, j);
        }
    }
    let support = (0..v.carriers.len()).map(|c| v.carrier_load(c)).collect();
    Suspension {
        world,
        car,
        beams,
        springs,
        support,
        model,
    }
}

impl Suspension {
    fn step(&mut self) {
        for (_, rb) in self.world.bodies.iter_mut() {
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
        for (b, &f) in self.beams.iter().zip(&self.support) {
            self.world.bodies[*b].add_force(Vector::new(0.0, 0.0, f), false);
        }
        if self.model == Springs::Explicit {
            for &(b, at, car_at, preload, k, c) in &self.springs {
                let (beam, car) = (
                    &self.world.bodies[self.beams[b]],
                    &self.world.bodies[self.car],
                );
                let (p, q) = (
                    beam.position().transform_point(at),
                    car.position().transform_point(car_at),
                );
                let rate = beam.velocity_at_point(p).z - car.velocity_at_point(q).z;
                let f = preload + k * (LENGTH - (q.z - p.z)) + c * rate;
                self.world.bodies[self.beams[b]].add_force_at_point(
                    Vector::new(0.0, 0.0, -f),
                    p,
                    false,
                );
                self.world.bodies[self.car].add_force_at_point(Vector::new(0.0, 0.0, f), q, false);
            }
        }
        self.world.step();
    }

    /// Car heave, and the heave of every beam (m).
    fn state(&self) -> Vec<f64> {
        std::iter::once(self.car)
            .chain(self.beams.iter().copied())
            .map(|h| self.world.bodies[h].translation().z)
            .collect()
    }
}

/// Largest deviation (m) of the bodies' heave from the reference over 2 s.
fn error(v: &Vehicle, springs: Springs, h: f64) -> f64 {
    let sub = 64;
    let mut reference = build(v, Springs::Explicit, h / sub as f64);
    let mut model = build(v, springs, h);
    let mut worst: f64 = 0.0;
    for _ in 0..(2.0 / h).round() as usize {
        model.step();
        for _ in 0..sub {
            reference.step();
        }
        let (a, b) = (model.state(), reference.state());
        worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(worst, f64::max);
    }
    worst
}

fn springs(c: &mut Criterion) {
    let v = Vehicle::train(&ModuleParams::cms3());
    let h = 1e-3;
    let models = [
        Springs::Explicit,
        Springs::VerticalJoint,
        Springs::DistanceJoint,
    ];
    for m in models {
        eprintln!(
            "{m:?}: max heave error over 2 s at H = 1 ms: {:.3e} m (car released 5 mm low)",
            error(&v, m, h)
        );
    }
    let mut group = c.benchmark_group("air_springs_per_step");
    for m in models {
        let mut s = build(&v, m, h);
        group.bench_function(format!("{m:?}"), |b| b.iter(|| s.step()));
    }
    group.finish();
}

criterion_group!(benches, springs);
criterion_main!(benches);
