//! What the certificate of a gain reports, mode by mode.

use crate::radius::StabilityRadius;
use maglev_control::linear::ModeVerdict;
use maglev_control::FaultMode;
use nalgebra::DMatrix;
use serde::Serialize;

/// A verified quadratic-stability certificate over the gap polytope.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Certificate {
    /// `min_v λmin(−(A_vᵀP + PA_v))` with `λmin(P) = 1`, in scaled
    /// coordinates (1/s): how strictly the common `P` satisfies the vertex
    /// LMIs, re-checked in f64.
    pub margin: f64,
    /// The decay rate claimed (1/s): `|x(t)| ≤ √cond(P) e^(−λt) |x(0)|`.
    pub decay_rate: f64,
    /// `min_v λmin(−(A_vᵀP + PA_v + 2λP))` at the claimed decay rate (> 0).
    pub decay_margin: f64,
    /// An upper bound on the rate a common `P` can prove: the slowest
    /// vertex's own `−max Re λ` or the dual bound of the method of centers
    /// (the smaller); after the SDP fallback, where its bisection found no
    /// verified `P`.
    pub decay_upper: f64,
    /// `λmax(P)/λmin(P)`.
    pub p_condition: f64,
    /// The smallest margin of the same `P` and rate at the linearizations on
    /// an interior grid of gaps (not only the four corners); negative would
    /// mean the corner polytope misses part of the nonlinear family.
    pub interior_margin: f64,
    /// SDPs solved: 0 when the method of centers ([`crate::centers`]) or
    /// the mirror-image mode's certificate gave it, else the bisection's.
    pub solves: usize,
    /// The common Lyapunov matrix `P` (rows), `λmin(P) = 1`, in the scaled
    /// coordinates of [`ModuleCertificate::scaling`]: `V = x_sᵀ P x_s`.
    pub p_scaled: Vec<Vec<f64>>,
}

impl Certificate {
    /// [`Certificate::p_scaled`] as a matrix.
    pub fn p(&self) -> DMatrix<f64> {
        let n = self.p_scaled.len();
        DMatrix::from_fn(n, n, |r, c| self.p_scaled[r][c])
    }
}

/// The outcome of (c) for one mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum PolytopeOutcome {
    Certified(Certificate),
    /// Both magnets of one end failed: no equilibrium, no stabilizing gain.
    UncontrollableEnd {
        end: usize,
        reason: String,
    },
    /// A vertex closed loop has an eigenvalue in the right half plane, so no
    /// common Lyapunov matrix exists.
    VertexUnstable {
        corner_mm: [f64; 2],
        max_re: f64,
    },
    /// No verified `P` was found; what the solver said.
    NotCertified {
        solver_status: String,
        reason: String,
    },
}

impl PolytopeOutcome {
    pub fn certificate(&self) -> Option<&Certificate> {
        match self {
            PolytopeOutcome::Certified(c) => Some(c),
            _ => None,
        }
    }
}

/// The outcome of (b): seed 001's LMI (15) with `D = F = I`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedLmi {
    /// A verified solution was found.
    pub feasible: bool,
    /// clarabel's status, when the LMI was handed to it.
    pub solver_status: Option<String>,
    /// Complex stability radius of `A − αBLK` for `A + E`, SI units.
    pub radius: Option<StabilityRadius>,
    pub reason: String,
}

/// The outcome of (d).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StructuredBound {
    /// A `δ` certified by the bounded-real LMI (re-checked in f64): tried at
    /// 99 % of the frequency-domain radius, else the LMI's own optimum.
    pub delta: Option<f64>,
    /// The same quantity in the frequency domain, `1/‖F(sI − A)⁻¹D‖∞`.
    pub radius: StabilityRadius,
    /// `δ ≥ 1`: seed 001's `ΔA`, and every `D E F` with `‖E‖ ≤ 1`, is covered.
    pub covers_seed_delta_a: bool,
}

/// Everything certified about one fault mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeCertificate {
    /// (a): the eigenvalue verdict.
    #[serde(flatten)]
    pub eigen: ModeVerdict,
    /// (b)
    pub seed_lmi: SeedLmi,
    /// (c): decides [`ModeCertificate::certified`].
    pub polytope: PolytopeOutcome,
    /// (d)
    pub structured: Option<StructuredBound>,
}

impl ModeCertificate {
    pub fn mode(&self) -> FaultMode {
        self.eigen.mode
    }

    /// Quadratically stable over the gap polytope, verified in f64.
    pub fn certified(&self) -> bool {
        self.polytope.certificate().is_some()
    }
}

/// The 16-mode report for one gain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModuleCertificate {
    pub alpha: f64,
    pub gain: Vec<Vec<f64>>,
    /// The gap box in mm.
    pub gaps_mm: [f64; 2],
    /// The state scaling `T` handed to the solver.
    pub scaling: Vec<f64>,
    pub modes: Vec<ModeCertificate>,
}

impl ModuleCertificate {
    /// The modes whose polytope certificate holds.
    pub fn certified_modes(&self) -> Vec<FaultMode> {
        self.modes
            .iter()
            .filter(|m| m.certified())
            .map(|m| m.mode())
            .collect()
    }
}
