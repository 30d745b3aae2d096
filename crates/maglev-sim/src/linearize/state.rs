//! What the entries of the state vector are: positions and velocities of
//! the free axes of each body, and the currents of the coils.

use crate::world::Motion;
use rapier3d::math::Vector;

/// A body of the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyId {
    Car,
    /// A carrier (module beam) by its index.
    Carrier(usize),
}

/// A rigid-body motion rapier leaves free.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// Translation along `z` (m, up).
    Heave,
    /// Rotation about `x`, the direction of travel (rad).
    Roll,
    /// Rotation about `y`, to the left (rad).
    Pitch,
}

impl Axis {
    pub(super) const ALL: [Axis; 3] = [Axis::Heave, Axis::Roll, Axis::Pitch];

    pub fn name(self) -> &'static str {
        match self {
            Axis::Heave => "heave",
            Axis::Roll => "roll",
            Axis::Pitch => "pitch",
        }
    }

    /// The body motion of a unit displacement along this axis.
    pub(super) fn unit_motion(self) -> Motion {
        let mut m = Motion::default();
        match self {
            Axis::Heave => m.dx = Vector::Z,
            Axis::Roll => m.dtheta = Vector::X,
            Axis::Pitch => m.dtheta = Vector::Y,
        }
        m
    }

    /// The unit generalized force along this axis: a force or a torque.
    pub(super) fn unit_load(self) -> (Vector, Vector) {
        match self {
            Axis::Heave => (Vector::Z, Vector::ZERO),
            Axis::Roll => (Vector::ZERO, Vector::X),
            Axis::Pitch => (Vector::ZERO, Vector::Y),
        }
    }

    /// This axis's component of a (linear, angular) acceleration.
    pub(super) fn of(self, (a, alpha): (Vector, Vector)) -> f64 {
        match self {
            Axis::Heave => a.z,
            Axis::Roll => alpha.x,
            Axis::Pitch => alpha.y,
        }
    }
}

/// One mechanical degree of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Dof {
    pub body: BodyId,
    pub axis: Axis,
}

/// A magnet by its carrier and its 0-based index on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct MagnetId {
    pub carrier: usize,
    pub magnet: usize,
}

/// What one entry of the state vector is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum State {
    /// Displacement (m or rad).
    Position(Dof),
    /// Its rate (m/s or rad/s).
    Velocity(Dof),
    /// A coil current (A).
    Current(MagnetId),
}
