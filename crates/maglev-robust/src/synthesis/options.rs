//! What a synthesis is for.

use crate::lmi::Backend;
use crate::polytope::{dynamic, GapBox};
use crate::scaling::StateScaling;
use maglev_control::{seed001, FaultMode};
use maglev_model::module::ModuleModel;
use nalgebra::DMatrix;
use serde::Serialize;

/// What to synthesize for.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthesisOptions {
    pub tolerated: Vec<FaultMode>,
    pub gaps: GapBox,
    pub scaling: StateScaling,
    /// Chopper gain `α` of the law `U = L(R − αKX)`.
    pub alpha: f64,
    /// `κ`: the bound on `‖K_s‖₂` in scaled coordinates (V/mm, V/(mm/s), V/A
    /// per unit of `α`).
    pub max_gain: f64,
    /// Relative width at which a decay-rate search stops.
    pub decay_tol: f64,
    /// Most SDP solves per decay-rate search.
    pub max_solves: usize,
    /// Most rounds of the P–K iteration for the weighted gain.
    pub rounds: usize,
    /// The solver of the synthesis's SDPs (the free synthesis and the K
    /// steps): [`Backend::Dense`] (the default; a few dozen scalars and 8×8
    /// blocks are its home ground) or [`Backend::Clarabel`] as an
    /// independent cross-check. The per-mode X steps are certify's
    /// polytopic certificates and follow
    /// [`CertifyOptions::solver`](crate::certify::CertifyOptions::solver).
    pub solver: Backend,
    /// The candidates [`design`](super::design()) makes
    /// ([`Method::FreeThenWeighted`] needs the free gain, which is then made
    /// too).
    pub methods: Vec<Method>,
}

/// The modes with at least one magnet left at each end: the 9 a gain can
/// tolerate.
pub fn tolerable_modes() -> Vec<FaultMode> {
    FaultMode::all().filter(|m| !m.loses_an_end()).collect()
}

pub(super) fn spectral_norm(m: &DMatrix<f64>) -> f64 {
    m.singular_values().max()
}

impl SynthesisOptions {
    /// All 9 tolerable modes, seed 001's gaps and α, and a gain bound of
    /// 3 × ‖K'_s‖₂ (seed 001's gain in the same coordinates).
    pub fn seed(model: &ModuleModel) -> Self {
        let scaling = StateScaling::module_mm();
        let k_prime = scaling.gain(&dynamic(&seed001::k_prime()));
        Self {
            tolerated: tolerable_modes(),
            gaps: GapBox::seed(model),
            max_gain: 3.0 * spectral_norm(&k_prime),
            scaling,
            alpha: seed001::ALPHA,
            decay_tol: 0.05,
            max_solves: 12,
            rounds: 3,
            solver: Backend::Dense,
            methods: vec![
                Method::Free,
                Method::FreeThenWeighted,
                Method::WeightedIteration,
            ],
        }
    }
}

/// How a candidate gain was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Free LMI synthesis (any 4×8 gain).
    Free,
    /// The free gain weighted afterwards by seed 001's rule.
    FreeThenWeighted,
    /// Weighted by construction: per-mode P–K iteration from seed 001's `K'`.
    WeightedIteration,
}

impl Method {
    pub fn describe(self) -> &'static str {
        match self {
            Method::Free => "free LMI synthesis (Y = KP, common P)",
            Method::FreeThenWeighted => "free gain, then seed 001's weighting",
            Method::WeightedIteration => {
                "weighted by construction (P-K iteration with one P per mode, from seed 001's K')"
            }
        }
    }
}
