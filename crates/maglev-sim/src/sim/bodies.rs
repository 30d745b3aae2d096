//! Each body over a mechanical step: its state at the start, its held
//! forces and its predicted motion, and the poses the recorders get.

use super::Simulation;
use crate::recorder::BodyPose;
use crate::vehicle::MAGNET_HALF_HEIGHT;
use crate::world::{BodyState, Mobility, Motion, SimWorld};
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::RigidBodyHandle;

/// Per-carrier (and car) kinematics over one mechanical step.
#[derive(Debug, Clone, Copy)]
pub(super) struct BodyStep {
    pub(super) handle: RigidBodyHandle,
    pub(super) state: BodyState,
    pub(super) mobility: Mobility,
    /// Forces held over the step (the end loads), and their torque.
    pub(super) force: Vector,
    pub(super) torque: Vector,
    pub(super) motion: Motion,
    /// Last electrical step's accelerations, to predict the next gap.
    pub(super) accel: Vector,
    pub(super) alpha: Vector,
}

pub(super) fn push_force(b: &mut BodyStep, f: Vector, at: Vector) {
    b.force += f;
    b.torque += (at - b.state.com).cross(f);
}

pub(super) fn body_step(world: &SimWorld, h: RigidBodyHandle) -> BodyStep {
    BodyStep {
        handle: h,
        state: world.state(h),
        mobility: world.mobility(h),
        force: Vector::ZERO,
        torque: Vector::ZERO,
        motion: Motion::default(),
        accel: Vector::ZERO,
        alpha: Vector::ZERO,
    }
}

impl Simulation {
    /// Poses of the layout's bodies, `tau` into the step.
    pub(super) fn poses(&self, tau: f64) -> Vec<BodyPose> {
        let v = &self.setup.vehicle;
        let moved = |b: &BodyStep| {
            let st = b.state;
            let turn = Rotation::from_scaled_axis(st.angvel * tau + b.motion.dtheta);
            let com = st.com + st.linvel * tau + b.motion.dx;
            Pose::from_parts(
                com + turn * (st.pose.translation - st.com),
                (turn * st.pose.rotation).normalize(),
            )
        };
        let pose = |p: Pose| BodyPose {
            translation: p.translation.to_array(),
            rotation: [p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w],
        };
        let mut out = Vec::with_capacity(self.layout.bodies.len());
        out.push(pose(Pose::from_translation(Vector::new(0.0, 0.0, 0.05))));
        if let Some(car) = self.car {
            out.push(pose(moved(&self.bodies[car])));
        }
        for (c, carrier) in v.carriers.iter().enumerate() {
            let p = moved(&self.bodies[c]);
            let depth = 2.0 * MAGNET_HALF_HEIGHT + carrier.half_extents[2];
            out.push(pose(
                p * Pose::from_translation(Vector::new(0.0, 0.0, -depth)),
            ));
            for &x in &carrier.magnet_x {
                out.push(pose(
                    p * Pose::from_translation(Vector::new(x, 0.0, -MAGNET_HALF_HEIGHT)),
                ));
            }
        }
        out
    }
}
