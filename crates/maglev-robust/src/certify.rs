//! Robust stability of a module gain in each of the 16 fault modes.
//!
//! For every mode `L` and the law `U = L(R − αKX)` this reports
//!
//! * (a) the eigenvalue verdict at the nominal point and with seed 001's
//!   `ΔA` ([`maglev_control::linear::mode_table`]);
//! * (b) seed 001's LMI (15) with `D = F = I`, and the reason it fails:
//!   (15) with `D = F = I` demands robustness to every `‖ΔA‖ ≤ 1`, i.e. a
//!   complex stability radius above 1, and the radius of the closed loop is
//!   computed (frequency domain, Hamiltonian-checked); when it is below 1
//!   that settles (15), otherwise the LMI is handed to the solver as posed;
//! * (c) quadratic stability over the gap polytope (vertex linearizations at
//!   `(c1, c2) ∈ {7, 9}²` mm, a common `P`) with the largest decay rate
//!   found — the certificate that decides the verdict. `P` comes from the
//!   method of centers ([`crate::centers`], dense Newton steps, no conic
//!   solver), or, when that finds none, from the SDP bisection; either way
//!   it is re-checked in f64;
//! * (d) the largest `δ` such that `A_cl + δ D E F`, `‖E‖ ≤ 1`, is
//!   quadratically stable, where `ΔA = D F` factors seed 001's `ΔA` (in the
//!   scaled coordinates; so `δ ≥ 1` covers it), by the bounded-real LMI and,
//!   as a cross-check, in the frequency domain. The LMI's point comes from
//!   the stabilizing Riccati solution ([`crate::quadratic::bounded_real`]),
//!   the solver only when that does not re-check.
//!
//! A mode whose mirror image (magnets 1 ↔ 4, 2 ↔ 3) is certified first
//! starts from its twin's `J P J`, re-checked in f64 on its own vertices.
//!
//! Modes that lose both magnets of one end are not handed to the solver:
//! no force can hold that end up, so no equilibrium and no gain exists.

use crate::centers::max_decay_rate_centers;
use crate::lmi::{Affine, LmiError, Problem, SolveOptions};
use crate::lyapunov::balance_factors;
use crate::polytope::{dynamic, linearize_at, GapBox};
use crate::quadratic::{bounded_real, max_decay_rate};
use crate::radius::{stability_radius, StabilityRadius};
use crate::scaling::StateScaling;
use maglev_control::linear::{self, ModeVerdict};
use maglev_control::{seed001, FaultMode, ModuleGain};
use maglev_model::module::{ModuleA, ModuleModel, STATE_MIRROR};
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::Serialize;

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
/// routes to the same verdict, so one cross-checks the other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PolytopeSolver {
    /// The dense method of centers (a mode's mirror image from its twin's
    /// `P`), clarabel only when it finds no `P`: fast, the default.
    #[default]
    Centers,
    /// The SDP decay-rate bisection on clarabel for every mode.
    Clarabel,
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

/// The gain and plant a mode is certified for.
#[derive(Debug, Clone, Copy)]
pub struct Loop<'a> {
    pub model: &'a ModuleModel,
    pub gain: &'a ModuleGain,
    pub alpha: f64,
}

impl Loop<'_> {
    /// `A − αBLK` at force balance with end gaps `ends`.
    fn closed_at(&self, ends: [maglev_model::Gap; 2], mode: FaultMode) -> DMatrix<f64> {
        let v = linearize_at(self.model, ends);
        dynamic(&linear::closed_loop(
            &v.a, &v.b, mode, self.alpha, self.gain,
        ))
    }

    /// The scaled closed loops `T(A_v − αB_vLK)T⁻¹` at the corners of `gaps`.
    pub fn vertex_closed_loops(
        &self,
        mode: FaultMode,
        gaps: &GapBox,
        scaling: &StateScaling,
    ) -> Vec<DMatrix<f64>> {
        gaps.corners()
            .iter()
            .map(|&c| scaling.system(&self.closed_at(c, mode)))
            .collect()
    }

    /// `A − αBLK` at the seed's nominal point (the one of the eigenvalue table).
    fn closed_nominal(&self, mode: FaultMode) -> DMatrix<f64> {
        let (a, b) = self.model.linearize(&self.model.nominal_point());
        dynamic(&linear::closed_loop(&a, &b, mode, self.alpha, self.gain))
    }
}

/// Certifies `gain` in every fault mode in `modes` (all 16 for the report).
pub fn certify_modes(
    lp: Loop<'_>,
    modes: &[FaultMode],
    opts: &CertifyOptions,
) -> Result<ModuleCertificate, LmiError> {
    let (a, b) = lp.model.linearize(&lp.model.nominal_point());
    let table = linear::mode_table(&a, &b, &opts.delta_a, lp.alpha, lp.gain);
    let certify = |mode: FaultMode, mirror: Option<&ModeCertificate>| {
        let eigen = table[mode.index() as usize].clone();
        certify_mode(
            lp,
            eigen,
            opts,
            mirror.and_then(|m| m.polytope.certificate()),
        )
    };
    let out = in_mirror_order(modes, certify)?;
    Ok(ModuleCertificate {
        alpha: lp.alpha,
        gain: lp
            .gain
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
        gaps_mm: [opts.gaps.min.mm(), opts.gaps.max.mm()],
        scaling: opts.scaling.diagonal().iter().copied().collect(),
        modes: out,
    })
}

/// All 16 modes.
pub fn certify_all(lp: Loop<'_>, opts: &CertifyOptions) -> Result<ModuleCertificate, LmiError> {
    let all: Vec<FaultMode> = FaultMode::all().collect();
    certify_modes(lp, &all, opts)
}

/// (c) alone for every mode in `modes`: the polytopic quadratic-stability
/// certificates (what a cvxpy reference computes), in parallel, without
/// the eigenvalue table, seed 001's LMI (15) or the norm-bounded bound.
pub fn polytope_certificates(
    lp: Loop<'_>,
    modes: &[FaultMode],
    opts: &CertifyOptions,
) -> Result<Vec<PolytopeOutcome>, LmiError> {
    in_mirror_order(
        modes,
        |mode, twin: Option<&PolytopeOutcome>| match lost_end(mode) {
            Some(end) => Ok(PolytopeOutcome::UncontrollableEnd {
                end,
                reason: "both magnets of one end failed (structural)".to_owned(),
            }),
            None => polytope_certificate(lp, mode, opts, twin.and_then(|t| t.certificate())),
        },
    )
}

/// `f` for every mode of `modes` (results in that order), in parallel: first
/// the modes whose mirror image comes later or is not asked for, then the
/// mirror images, each given its twin's result to start from.
fn in_mirror_order<T: Send + Sync>(
    modes: &[FaultMode],
    f: impl Fn(FaultMode, Option<&T>) -> Result<T, LmiError> + Sync,
) -> Result<Vec<T>, LmiError> {
    let twin = |m: FaultMode| {
        let image = m.mirror();
        (image.index() < m.index() && modes.contains(&image)).then_some(image)
    };
    let first: Vec<(FaultMode, T)> = modes
        .par_iter()
        .filter(|&&m| twin(m).is_none())
        .map(|&m| Ok((m, f(m, None)?)))
        .collect::<Result<_, LmiError>>()?;
    let found = |m: FaultMode| first.iter().find(|(n, _)| *n == m).map(|(_, c)| c);
    let second: Vec<(FaultMode, T)> = modes
        .par_iter()
        .filter_map(|&m| twin(m).map(|t| (m, t)))
        .map(|(m, t)| Ok((m, f(m, found(t))?)))
        .collect::<Result<_, LmiError>>()?;
    let mut all: Vec<(FaultMode, T)> = first.into_iter().chain(second).collect();
    let order = |m: &FaultMode| modes.iter().position(|n| n == m);
    all.sort_by_key(|(m, _)| order(m));
    Ok(all.into_iter().map(|(_, t)| t).collect())
}

/// The end (1 or 2) whose two magnets have both failed.
pub fn lost_end(mode: FaultMode) -> Option<usize> {
    if !mode.loses_an_end() {
        None
    } else if mode.is_failed(1) && mode.is_failed(2) {
        Some(1)
    } else {
        Some(2)
    }
}

/// Everything about one mode; `mirror` is the polytope certificate of its
/// mirror image, when known.
fn certify_mode(
    lp: Loop<'_>,
    eigen: ModeVerdict,
    opts: &CertifyOptions,
    mirror: Option<&Certificate>,
) -> Result<ModeCertificate, LmiError> {
    let mode = eigen.mode;
    let s = &opts.scaling;
    let nominal = s.system(&lp.closed_nominal(mode));
    if let Some(end) = lost_end(mode) {
        let lost = match (
            mode.is_failed(1) && mode.is_failed(2),
            mode.is_failed(3) && mode.is_failed(4),
        ) {
            (true, true) => "all four magnets failed: nothing can carry either end".to_owned(),
            _ => {
                let (k, l) = if end == 1 { (1, 2) } else { (3, 4) };
                format!("magnets {k} and {l} both failed: nothing can carry end {end}")
            }
        };
        return Ok(ModeCertificate {
            seed_lmi: SeedLmi {
                feasible: false,
                solver_status: None,
                radius: None,
                reason: format!(
                    "no P > 0 exists: the closed loop is not Hurwitz (max Re {:.4e} 1/s)",
                    eigen.max_re_nominal
                ),
            },
            polytope: PolytopeOutcome::UncontrollableEnd {
                end,
                reason: format!(
                    "{lost}, so the module has no equilibrium and no gain can hold it (structural)"
                ),
            },
            structured: None,
            eigen,
        });
    }
    let seed_lmi = seed_lmi_15(&nominal, s, opts.radius_tol)?;
    let structured = structured_bound(&nominal, s, &opts.delta_a, opts.radius_tol)?;
    let polytope = polytope_certificate(lp, mode, opts, mirror)?;
    Ok(ModeCertificate {
        eigen,
        seed_lmi,
        polytope,
        structured,
    })
}

/// The method of centers stops within this fraction of
/// [`CertifyOptions::decay_tol`] of its upper bound.
const CENTERS_TOL: f64 = 0.5;
/// Most Newton steps of the method of centers per mode.
const CENTERS_STEPS: usize = 300;

/// (c): a common `P` for the scaled vertex closed loops, maximal decay rate.
/// `mirror`, the certificate of the mirror-image mode, is reused as
/// `J P J` when the vertex systems are its exact mirror images.
fn polytope_certificate(
    lp: Loop<'_>,
    mode: FaultMode,
    opts: &CertifyOptions,
    mirror: Option<&Certificate>,
) -> Result<PolytopeOutcome, LmiError> {
    let corners = opts.gaps.corners();
    let systems = lp.vertex_closed_loops(mode, &opts.gaps, &opts.scaling);
    for (c, a) in corners.iter().zip(&systems) {
        let max_re = crate::quadratic::abscissa(a);
        if max_re >= 0.0 {
            return Ok(PolytopeOutcome::VertexUnstable {
                corner_mm: [c[0].mm(), c[1].mm()],
                max_re,
            });
        }
    }
    let centers = opts.solver == PolytopeSolver::Centers;
    if let Some(found) = mirror
        .filter(|_| centers)
        .and_then(|c| from_mirror(lp, mode, opts, &systems, c))
    {
        return Ok(PolytopeOutcome::Certified(found));
    }
    // The method of centers first (dense Newton steps, no conic solver);
    // the SDP bisection only when it finds no P proving a positive rate.
    let from_centers = centers
        .then(|| max_decay_rate_centers(&systems, CENTERS_TOL * opts.decay_tol, CENTERS_STEPS))
        .and_then(|c| {
            let (p, rate) = c.best.as_ref()?;
            let found = (*rate > 0.0)
                .then(|| crate::quadratic::normalize(p, &systems))
                .flatten()?;
            Some((found, c.upper))
        });
    let (best, upper, solves) = match from_centers {
        Some((c, upper)) => (c, upper, 0),
        None => {
            let (search, status) =
                max_decay_rate(&systems, opts.decay_start, opts.decay_tol, opts.max_solves)?;
            let Some((best, _)) = search.best else {
                return Ok(PolytopeOutcome::NotCertified {
                    reason: "no common P re-checked in f64 at λ = 0 over the four vertices"
                        .to_owned(),
                    solver_status: status,
                });
            };
            (best, search.upper, search.solves)
        }
    };
    Ok(PolytopeOutcome::Certified(certificate(
        lp, mode, opts, &systems, best, upper, solves,
    )))
}

/// The mirror image `J P J` of `twin`'s Lyapunov matrix as this mode's
/// certificate, re-checked in f64 on this mode's own vertex systems; `None`
/// unless those are the mirror images of the twin's (to 1e-9 relative, so
/// that the twin's upper bound carries over too) and the re-check holds.
fn from_mirror(
    lp: Loop<'_>,
    mode: FaultMode,
    opts: &CertifyOptions,
    systems: &[DMatrix<f64>],
    twin: &Certificate,
) -> Option<Certificate> {
    let j = |m: &DMatrix<f64>| {
        DMatrix::from_fn(m.nrows(), m.ncols(), |r, c| {
            m[(STATE_MIRROR[r], STATE_MIRROR[c])]
        })
    };
    let images: Vec<DMatrix<f64>> = lp
        .vertex_closed_loops(mode.mirror(), &opts.gaps, &opts.scaling)
        .iter()
        .map(j)
        .collect();
    let matched = systems
        .iter()
        .all(|a| images.iter().any(|b| (a - b).amax() <= 1e-9 * a.amax()));
    let best = crate::quadratic::normalize(&j(&twin.p()), systems).filter(|_| matched)?;
    Some(certificate(
        lp,
        mode,
        opts,
        systems,
        best,
        twin.decay_upper,
        0,
    ))
}

/// The certificate of a verified `P`: the claimed rate, its margins on the
/// vertices and on the interior grid.
fn certificate(
    lp: Loop<'_>,
    mode: FaultMode,
    opts: &CertifyOptions,
    systems: &[DMatrix<f64>],
    best: crate::quadratic::CommonLyapunov,
    upper: f64,
    solves: usize,
) -> Certificate {
    // Claim 0.1 % less than the rate P proves, so the claim has a margin
    // well above round-off.
    let decay_rate = best.decay_rate * (1.0 - 1e-3);
    let decay_margin = crate::lyapunov::lyapunov_margin(&best.p, systems, decay_rate);
    let interior: Vec<DMatrix<f64>> = opts
        .gaps
        .grid(opts.interior_grid)
        .into_iter()
        .map(|c| opts.scaling.system(&lp.closed_at(c, mode)))
        .collect();
    Certificate {
        margin: best.margin,
        decay_rate,
        decay_margin,
        decay_upper: upper,
        p_condition: crate::lyapunov::condition(&best.p),
        interior_margin: crate::lyapunov::lyapunov_margin(&best.p, &interior, decay_rate),
        solves,
        p_scaled: best
            .p
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
    }
}

/// (b): seed 001's LMI (15), `[[PAᵀ + AP + εDDᵀ, (FP)ᵀ], [FP, −εI]] ≺ 0`,
/// with `D = F = I` in SI, posed in scaled coordinates (`D_s = T`,
/// `F_s = T⁻¹`, `P_s = T P T`), `P ≽ I` (it is homogeneous), `ε ≥ 0`.
fn seed_lmi_15(
    a_cl: &DMatrix<f64>,
    s: &StateScaling,
    radius_tol: f64,
) -> Result<SeedLmi, LmiError> {
    let n = a_cl.nrows();
    let eye = DMatrix::identity(n, n);
    let (d, f) = s.uncertainty(&eye, &eye);
    let radius = stability_radius(a_cl, &d, &f, radius_tol).ok();
    // (15) with D = F = I is feasible iff ‖(sI − A)⁻¹‖∞ < 1 (bounded-real
    // lemma), i.e. iff the radius exceeds 1: a radius bound below 1 settles
    // it, and the solver is not asked.
    if let Some(r) = radius.filter(|r| r.upper < 1.0) {
        return Ok(SeedLmi {
            feasible: false,
            solver_status: None,
            radius: Some(r),
            reason: infeasible_reason(&r),
        });
    }
    // Otherwise the solver gets to try; only a re-checked point counts.
    let mut prob = Problem::with_options(SolveOptions {
        max_iter: 25,
        ..SolveOptions::default()
    });
    let p = prob.symmetric(n);
    let eps = prob.scalar();
    let pe = p.expr();
    prob.psd("P - I", pe.clone() - Affine::constant(eye.clone()), 0.0);
    prob.psd("ε", Affine::from(eps), 0.0);
    let m = pe.lmul(a_cl).sym() + Affine::scalar_times(eps, &d * d.transpose());
    let lmi = Affine::sym_block(m, pe.rmul(&f.transpose()), -Affine::identity_times(n, eps));
    prob.strict_nsd("LMI (15)", lmi);
    let sol = prob.solve()?;
    let feasible = sol.verified();
    let reason = match (&radius, feasible) {
        (_, true) => "feasible: a verified (P, ε) was found".to_owned(),
        (Some(r), false) if r.upper < 1.0 => infeasible_reason(r),
        (Some(r), false) => format!(
            "no verified solution, though the stability radius is {:.3e}..{:.3e}",
            r.lower, r.upper
        ),
        (None, false) => "infeasible: the closed loop is not Hurwitz".to_owned(),
    };
    Ok(SeedLmi {
        feasible,
        solver_status: Some(sol.status),
        radius,
        reason,
    })
}

fn infeasible_reason(r: &StabilityRadius) -> String {
    format!(
        "infeasible: (15) with D = F = I asks for every ‖ΔA‖ ≤ 1, i.e. a complex \
         stability radius above 1, but the radius of A − αBLK' is at most {:.3e} \
         (‖(jωI − A_cl)⁻¹‖ = {:.3e} at ω = {:.4} rad/s, SI units)",
        r.upper,
        1.0 / r.upper,
        r.frequency
    )
}

/// `ΔA = D F` from the singular value decomposition, `D = U√Σ`, `F = √Σ Vᵀ`
/// (rank-revealing: singular values below `1e-12 σ1` are dropped).
pub fn factor(delta_a: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let svd = delta_a.clone().svd(true, true);
    let (u, vt) = (svd.u.expect("asked for U"), svd.v_t.expect("asked for Vᵀ"));
    let s1 = svd.singular_values.max();
    let r = svd
        .singular_values
        .iter()
        .filter(|&&v| v > 1e-12 * s1)
        .count();
    let root: Vec<f64> = svd
        .singular_values
        .iter()
        .take(r)
        .map(|v| v.sqrt())
        .collect();
    let d = DMatrix::from_fn(u.nrows(), r, |i, j| u[(i, j)] * root[j]);
    let f = DMatrix::from_fn(r, vt.ncols(), |i, j| root[i] * vt[(i, j)]);
    (d, f)
}

/// (d): the largest `δ` with `A_cl + δ D E F` quadratically stable for all
/// `‖E‖ ≤ 1`, where `D F` factors seed 001's `ΔA` in the scaled coordinates
/// (`T ΔA T⁻¹`, gaps in mm, currents in A), so `E = I` is the seed's matrix.
fn structured_bound(
    a_cl: &DMatrix<f64>,
    s: &StateScaling,
    delta_a: &ModuleA,
    radius_tol: f64,
) -> Result<Option<StructuredBound>, LmiError> {
    let (d, f) = factor(&s.system(&dynamic(delta_a)));
    let Ok(radius) = stability_radius(a_cl, &d, &f, radius_tol) else {
        return Ok(None);
    };
    // Feasibility 1 % above the frequency-domain norm, in balanced state
    // coordinates (a similarity: the norm and δ are the same, the Riccati
    // solution better conditioned); minimize γ only if that does not
    // re-check.
    let n = a_cl.nrows();
    let mut t = vec![1.0; n];
    balance_factors(n, |i, j| a_cl[(i, j)], &mut t);
    // A_b = T⁻¹ A T, D_b = T⁻¹ D, F_b = F T.
    let a_b = DMatrix::from_fn(n, n, |i, j| a_cl[(i, j)] * t[j] / t[i]);
    let d_b = DMatrix::from_fn(n, d.ncols(), |i, j| d[(i, j)] / t[i]);
    let f_b = DMatrix::from_fn(f.nrows(), n, |i, j| f[(i, j)] * t[j]);
    let (_, br) = bounded_real(&a_b, &d_b, &f_b, Some(1.01 / radius.lower))?;
    let br = match br {
        Some(b) => Some(b),
        None => bounded_real(a_cl, &d, &f, None)?.1,
    };
    let delta = br.map(|b| 1.0 / b.gamma);
    Ok(Some(StructuredBound {
        delta,
        covers_seed_delta_a: delta.is_some_and(|d| d >= 1.0),
        radius,
    }))
}
