//! One suspension point (seed 000): a magnet carrying a lumped mass.
//!
//! `m z̈ = m g − C i²/z²`, `v = R i + L(z) di/dt − (2 C i/z²) ż`, with the
//! gap `z` downward-positive, landing skids at the skid gap and the rail at 0.

use crate::contact::{Contact, ContactLaw};
use crate::magnet::{Magnet, G};
use crate::params::PointParams;
use crate::units::{Current, Gap};
use nalgebra::{Matrix3, SVector, Vector3};

/// `[z, ż, i]`: gap (m), gap rate (m/s), current (A).
pub type PointState = SVector<f64, 3>;

/// The nonlinear single-point model.
#[derive(Debug, Clone, PartialEq)]
pub struct PointModel {
    pub magnet: Magnet,
    pub mass: f64,
    pub nominal_gap: Gap,
    pub nominal_current: Current,
    pub contact: ContactLaw,
    /// Whether the coil current may reverse (a four-quadrant H-bridge).
    /// The seeds' two-quadrant chopper has freewheel diodes: `false`.
    pub current_reverses: bool,
}

impl PointModel {
    pub fn new(p: &PointParams) -> Self {
        let mut contact = ContactLaw::for_mass(p.mass, p.skid_gap);
        // One contact point carries the whole mass, not half of it.
        contact.skid_stiffness *= 2.0;
        contact.rail_stiffness *= 2.0;
        Self {
            magnet: p.magnet(),
            mass: p.mass,
            nominal_gap: p.nominal_gap,
            nominal_current: Current::from_a(p.equilibrium_current()),
            contact,
            current_reverses: false,
        }
    }

    /// Resting on the skids with no current.
    pub fn on_skids(&self) -> PointState {
        // The skids sink by m g / k under the weight.
        let sink = self.mass * G / self.contact.skid_stiffness;
        PointState::new(self.contact.skid_gap.m() + sink, 0.0, 0.0)
    }

    pub fn force(&self, x: &PointState) -> f64 {
        self.magnet.force(x[2], self.contact.floor(x[0]))
    }

    pub fn derivative(&self, x: &PointState, v: f64) -> PointState {
        let (z, z_dot, i) = (x[0], x[1], x[2]);
        let contact = self.contact.skid_force(z, z_dot) + self.contact.rail_force(z, z_dot);
        let accel = G + (contact - self.force(x)) / self.mass;
        let rate = self.magnet.current_rate(v, i, self.contact.floor(z), z_dot);
        let blocked = !self.current_reverses && i <= 0.0 && rate < 0.0;
        let di = if blocked { 0.0 } else { rate };
        PointState::new(z_dot, accel, di)
    }

    pub fn contact_at(&self, x: &PointState) -> Contact {
        self.contact.classify(&[x[0]], &[x[0]])
    }

    /// Analytic linearization at `(z_e, i_e)`; for ideal iron
    /// `A = [[0,1,0],[2Ci²/(m z³),0,−2Ci/(m z²)],[0,i/z,−R z/(2C)]]`,
    /// `B = [0,0,z/(2C)]ᵀ`, and in general the derivatives of the
    /// saturating law ([`Magnet::k_z`], [`Magnet::k_i`], the incremental
    /// inductance and back-EMF).
    pub fn linearize(&self) -> (Matrix3<f64>, Vector3<f64>) {
        let (mg, m) = (&self.magnet, self.mass);
        let (z, i) = (self.nominal_gap, self.nominal_current.a());
        let l = mg.incremental_inductance(i, z);
        let a = Matrix3::new(
            0.0,
            1.0,
            0.0,
            mg.k_z(i, z) / m,
            0.0,
            -mg.k_i(i, z) / m,
            0.0,
            mg.back_emf(i, z) / l,
            -mg.resistance / l,
        );
        (a, Vector3::new(0.0, 0.0, 1.0 / l))
    }
}
