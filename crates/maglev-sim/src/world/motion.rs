//! A body's state at the start of a step, its predicted motion inside the
//! step, and the mass properties that turn forces into that motion.

use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::AngularInertia;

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
    #[inline(always)]
    pub fn advance(&mut self, accel: Vector, alpha: Vector, dt: f64) {
        self.dx += self.dv * dt + accel * (0.5 * dt * dt);
        self.dv += accel * dt;
        self.dtheta += self.domega * dt + alpha * (0.5 * dt * dt);
        self.domega += alpha * dt;
    }

    /// Displacement of a point at lever arm `r` from the centre of mass.
    #[inline(always)]
    pub fn displacement(&self, r: Vector) -> Vector {
        self.dx + self.dtheta.cross(r)
    }

    #[inline(always)]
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
    #[inline(always)]
    pub fn accel(&self, force: Vector, torque: Vector, gravity: Vector) -> (Vector, Vector) {
        (
            (force + gravity * self.mass) * self.inv_mass,
            self.inv_inertia * torque,
        )
    }
}
