//! How hard a proof tries.

use super::case::Spread;
use super::enclosure::BoxShape;
use super::reach;
use crate::lmi::{Backend, SolveOptions};
use maglev_model::units::{Current, Gap};

/// How hard [`prove`](super::prove) tries.
#[derive(Debug, Clone, PartialEq)]
pub struct ProofOptions {
    /// The parameter spread covered (`--robust`); zero by default.
    pub spread: Spread,
    /// The box's shape (SI half-widths) at scale 1.
    pub box_shape: BoxShape,
    /// The box scales tried, in order (the box is part of the certificate).
    pub box_scales: Vec<f64>,
    /// Each state's half-width is at least this multiple of its distance at
    /// the fault instant from the post-fault equilibrium.
    pub box_fit: f64,
    /// Scales of plain boxes (not widened to the fault-instant state) tried
    /// when no fitted box gives a proof: their certified sets measure the
    /// factor by which the fault-instant state lies outside.
    pub fallback_scales: Vec<f64>,
    /// Decay rates `λ` tried (1/s).
    pub decay_rates: Vec<f64>,
    /// The LMI layer's settings (backend, tolerance). The default backend
    /// is [`Backend::Structured`], which poses the certificate LMIs as
    /// low-rank blocks; [`Backend::Clarabel`] and [`Backend::Dense`] pose
    /// the same LMIs through the layer (the certificate is checked the same
    /// way whichever proposed it).
    pub solver: SolveOptions,
    /// Keep the data of every LMI solve in
    /// [`ProofReport::lmis`](super::ProofReport::lmis) (to pose the same
    /// LMIs elsewhere, e.g. `bench/cvxpy_proof.py`).
    pub record_lmis: bool,
    /// The validated integration of the transient into a certified set
    /// ([`reach`]), when no certificate holds the fault-instant state; off
    /// by default (tens of seconds per case).
    pub reach: Option<reach::ReachOptions>,
}

impl Default for ProofOptions {
    fn default() -> Self {
        Self {
            spread: Spread::default(),
            box_shape: BoxShape {
                gap: Gap::from_m(2.0e-3),
                rate: 0.08,
                current: Current::from_a(15.0),
            },
            box_scales: vec![1.0, 0.5, 0.2, 0.1],
            box_fit: 1.5,
            fallback_scales: vec![0.2, 0.1],
            decay_rates: vec![1.0, 5.0],
            solver: SolveOptions {
                backend: Backend::Structured,
                ..SolveOptions::default()
            },
            record_lmis: false,
            reach: None,
        }
    }
}
