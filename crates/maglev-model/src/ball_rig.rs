//! The laboratory ball rig of seed 002 as a linear third-order model.
//!
//! State `[Δx, Δẋ, Δẍ]`, input the coil voltage deviation, output `Δx`.
//! With back-EMF included, the `Δẋ` term of the third row cancels exactly
//! (`k_i²/L0 = −k_x` for the ideal magnet), which is why the seed's `A0`
//! has a zero there.

use crate::params::BallRigParams;
use nalgebra::{Matrix3, Vector3};

/// The linear ball-rig model at a chosen mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallRigModel {
    pub a: Matrix3<f64>,
    pub b: Vector3<f64>,
    /// The mass used (kg).
    pub mass: f64,
}

impl BallRigModel {
    /// `A0 = [[0,1,0],[0,0,1],[−k_x R/(m L0),0,−R/L0]]`, `B = [0,0,−k_i/(m L0)]ᵀ`.
    pub fn new(p: &BallRigParams, mass: f64) -> Self {
        let (r, l0) = (p.resistance, p.inductance);
        let a = Matrix3::new(
            0.0,
            1.0,
            0.0,
            0.0,
            0.0,
            1.0,
            -p.k_x * r / (mass * l0),
            0.0,
            -r / l0,
        );
        Self {
            a,
            b: Vector3::new(0.0, 0.0, -p.k_i / (mass * l0)),
            mass,
        }
    }

    /// The model at the equilibrium mass `k_i i0 / (2 g)` (the corrected one).
    pub fn corrected(p: &BallRigParams) -> Self {
        Self::new(p, p.equilibrium_mass())
    }
}
