//! The enclosed loop: interval matrices and norm-bounded terms in scaled
//! coordinates.

use super::layout::Layout;
use crate::proof::interval::Interval;
use crate::scaling::StateScaling;

/// An interval matrix, rows of entries.
pub type IMat = Vec<Vec<Interval>>;

pub fn izeros(r: usize, c: usize) -> IMat {
    vec![vec![Interval::point(0.0); c]; r]
}

/// What a `δ` multiplies: a fixed row `fᵀ e` or the voltage increment of
/// working actuator `j` (`Δv_j`, vertex-dependent).
#[derive(Debug, Clone, PartialEq)]
pub enum Factor {
    State(Vec<Interval>),
    /// `Δv_j` times an exact power of two (the balance of `d` and `f`).
    Input(usize, f64),
}

/// One norm-bounded term `δ d (fᵀ e)`, `|δ| ≤ 1` (scaled coordinates).
#[derive(Debug, Clone, PartialEq)]
pub struct Delta {
    pub what: String,
    pub d: Vec<Interval>,
    pub f: Factor,
}

/// The post-fault closed loop on a box, in scaled coordinates:
/// for every `e ∈ B`, `f(x*+e, sat(u*+Ke)) − f(x*, u*) = A e + B Δv +
/// Σ δ_k d_k (f_kᵀ e or Δv_j)` for some `A ∈ [A]`, `B ∈ [B]`, `|δ_k| ≤ 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct UncertainSystem {
    pub layout: Layout,
    /// The coordinates of every matrix here and of the certificate.
    pub scaling: StateScaling,
    pub a: IMat,
    pub b: IMat,
    /// The law's feedback `K = −α K' T⁻¹` on the reduced state.
    pub k: IMat,
    pub deltas: Vec<Delta>,
    /// `ū_j = U_dc − |u*_j|` (lower bounds), the room of each working chopper.
    pub u_room: Vec<f64>,
    /// Half-widths of `B` in scaled coordinates; `None`: unconstrained (the
    /// car body, whose rows are linear).
    pub half: Vec<Option<f64>>,
    /// `f(x*, u*)` over the parameter spread (scaled).
    pub residual: Vec<Interval>,
    /// `G_w`: the failed magnets' lift (N, upward) into the scaled state.
    pub g_w: IMat,
    /// Lower bound of each magnet's gap over `B` (m).
    pub gap_min: [f64; 4],
}
