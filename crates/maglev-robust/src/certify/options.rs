//! What a certificate is computed for and how.

use crate::lmi::Backend;
use crate::polytope::GapBox;
use crate::scaling::StateScaling;
use maglev_control::seed001;
use maglev_model::module::{ModuleA, ModuleModel};

/// How the certificates are computed.
#[derive(Debug, Clone, PartialEq)]
pub struct CertifyOptions {
    /// The gap box of the polytope (default: seed 001's ±1 mm).
    pub gaps: GapBox,
    /// State scaling handed to the solver (default: mm, mm/s, A).
    pub scaling: StateScaling,
    /// Where the SDP decay-rate search (the fallback) starts, as a fraction
    /// of the vertices' own bound `min_v(−max Re λ(A_v))` (common rates are
    /// usually close to it, so one solve often settles it).
    pub decay_start: f64,
    /// Relative width at which the decay-rate bisection stops; the method
    /// of centers stops within half of it of its upper bound.
    pub decay_tol: f64,
    /// Most SDP solves per mode for the decay rate (fallback).
    pub max_solves: usize,
    /// Side of the grid of interior gap points the certificate is re-checked on.
    pub interior_grid: usize,
    /// Relative accuracy of the stability radii.
    pub radius_tol: f64,
    /// The uncertainty of (b) and (d): seed 001's `ΔA` (SI).
    pub delta_a: ModuleA,
    /// What finds the common `P` of (c).
    pub solver: PolytopeSolver,
}

/// What finds the common Lyapunov matrix of the polytopic certificate (c).
/// Either way the certificate is re-checked in f64; the two are independent
/// routes to the same verdict, so one cross-checks the other. (The CLI's
/// `certify --solver centers|clarabel`.)
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PolytopeSolver {
    /// The dense method of centers (a mode's mirror image from its twin's
    /// `P`), clarabel only when it finds no `P`: fast, the default.
    #[default]
    Centers,
    /// The SDP decay-rate bisection on clarabel for every mode.
    Clarabel,
}

impl PolytopeSolver {
    /// What a report says found `P`.
    pub fn describe(self) -> &'static str {
        match self {
            PolytopeSolver::Centers => "the method of centers",
            PolytopeSolver::Clarabel => "clarabel",
        }
    }
}

impl From<Backend> for PolytopeSolver {
    /// The search that goes with an SDP engine: the dense method of centers
    /// with the dense engine, clarabel's bisection with clarabel (so that a
    /// run on clarabel cross-checks a dense one throughout).
    fn from(backend: Backend) -> Self {
        match backend {
            Backend::Dense | Backend::Structured => PolytopeSolver::Centers,
            Backend::Clarabel => PolytopeSolver::Clarabel,
        }
    }
}

impl CertifyOptions {
    pub fn seed(model: &ModuleModel) -> Self {
        Self {
            gaps: GapBox::seed(model),
            scaling: StateScaling::module_mm(),
            decay_start: 0.985,
            decay_tol: 0.02,
            max_solves: 8,
            interior_grid: 5,
            radius_tol: 1e-4,
            delta_a: seed001::delta_a(),
            solver: PolytopeSolver::Centers,
        }
    }
}
