//! The closed loop of a vehicle of many carriers as plain data: what a
//! proof about the coupled vehicle needs, with every body's mass
//! properties and every controller's gains already evaluated.
//!
//! The simulation's linearisation builds it (`maglev_sim::linearize`, from
//! rapier's mass properties with its axis locks) and the proofs read it
//! (`maglev_robust::vehicle`), so neither depends on the other. The state
//! is `x = [q, q̇, i]`: the free mechanical degrees of freedom `q` (heave in
//! m, rotations in rad, from the configuration at rest), their rates, and
//! the currents of the coils that are not broken (A). The right-hand side
//! it describes is
//!
//! * `q̈ = M⁻¹ (Σ_m h_m F(i_m, a_m) − Σ_s r_s f_s − loads) + g`, with the
//!   gap `a_m = a_m⁰ − h_m·q`, its rate `−h_m·q̇`, the force law of
//!   [`Magnet`] at the floored gap `max(a, FORCE_FLOOR)`, and the air
//!   spring's push `f_s = f_s⁰ + k_s r_s·q + d_s r_s·q̇` (down on the
//!   carrier, up on the car: both are in the row `r_s`);
//! * `di/dt` of the coil at the chopper's voltage
//!   `clamp(min(u, cap(i)), v_min, U_dc)`, where the law's command `u` is
//!   affine in the state ([`Drive`]), `cap` is the current limit of
//!   [`Protection`], and `v_min` is `−U_dc`, or 0 for a bridge with one
//!   switch shorted (it can no longer reverse).
//!
//! Contacts and the track are not in it: a proof keeps every gap between
//! rail and skid, where no contact acts, and is about level track.

use crate::params::Protection;
use crate::units::{Force, Gap, Voltage};
use crate::Magnet;
use nalgebra::{DMatrix, DVector};

/// The coupled closed loop (see the module docs for its equations).
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledLoop {
    /// Free mechanical degrees of freedom: `q` and `q̇` are the first
    /// `2 n_dof` entries of the state.
    pub n_dof: usize,
    /// Entries of the state: `2 n_dof` plus one per working coil.
    pub n_states: usize,
    /// `∂q̈/∂(generalized force)`, block diagonal per body.
    pub inverse_mass: DMatrix<f64>,
    /// `q̈` of gravity alone.
    pub gravity: DVector<f64>,
    /// The constant downward loads, as generalized forces (`M⁻¹` not
    /// applied; subtracted in `q̈`).
    pub loads: DVector<f64>,
    /// Every coil's force law and circuit.
    pub magnet: Magnet,
    pub magnets: Vec<CoupledMagnet>,
    pub springs: Vec<CoupledSpring>,
    pub dc_voltage: Voltage,
    pub protection: Protection,
    /// The controllers' sample period (s): the current limit's horizon.
    pub period: f64,
    /// Where the skids stop a carrier.
    pub skid_gap: Gap,
}

/// A magnet: where its gap comes from and how its coil is driven.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledMagnet {
    /// The carrier it is on (index among the carriers).
    pub carrier: usize,
    /// `∂(height)/∂q`: the gap is `rest_gap − height·q`.
    pub height: DVector<f64>,
    pub rest_gap: Gap,
    /// `None` for a broken coil: no current, no force.
    pub drive: Option<Drive>,
}

/// A working coil's place in the state and its law's command.
#[derive(Debug, Clone, PartialEq)]
pub struct Drive {
    /// Index of its current in the state.
    pub current: usize,
    /// The command `u = bias + gains·x` (V): the law is affine in the
    /// sensor readings and the currents.
    pub bias: f64,
    pub gains: DVector<f64>,
    /// The lowest voltage the bridge can apply (V): `−U_dc`, or 0 when one
    /// of its switches is shorted.
    pub min_voltage: f64,
}

/// An air spring between a carrier and the car body.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledSpring {
    /// `∂(compression)/∂q`; the compression's rate is `row·q̇`.
    pub row: DVector<f64>,
    pub preload: Force,
    /// N/m and N·s/m.
    pub stiffness: f64,
    pub damping: f64,
}

impl CoupledLoop {
    /// The working coils: `(magnet index, drive)`.
    pub fn drives(&self) -> impl Iterator<Item = (usize, &Drive)> {
        self.magnets
            .iter()
            .enumerate()
            .filter_map(|(m, c)| c.drive.as_ref().map(|d| (m, d)))
    }
}
