//! Fault-tolerant state-feedback synthesis for the module (seed 001's
//! design problem, over the gap polytope), and seed 001's weighting.
//!
//! **Free synthesis.** With `Y = K P` (`P` the inverse of a Lyapunov
//! matrix), the closed loops `A_v − α B_v L K` of every vertex `v` and every
//! tolerated switch matrix `L` share the decay rate `λ` when
//! `A_v P + P A_vᵀ − α(B_v L Y + Yᵀ L B_vᵀ) + 2λP ≺ 0`, `P ≽ I`, and
//! `[[κ² I, Y], [Yᵀ, P]] ≽ 0` bounds the gain (`KᵀK ≼ κ² P⁻¹ ≼ κ² I`, so
//! `‖K_s‖₂ ≤ κ` in scaled coordinates). `λ` is maximized by
//! [`search_rate`]; `K = Y P⁻¹`. The module, the gap box and the default
//! tolerated modes are mirror-symmetric (magnets 1 ↔ 4, 2 ↔ 3), so `P` and
//! `Y` are taken mirror-symmetric and one LMI per mirror orbit of
//! `(vertex, mode)` is posed (21 instead of 36, 36 variables instead of 68);
//! the rate is re-checked in f64 on all of them. These SDPs go to the dense
//! interior-point method of [`crate::sdp`] (clarabel on request:
//! [`SynthesisOptions::solver`]).
//!
//! **Weighting.** Seed 001's `k1' = k2' = (2k1 + k2)/3`,
//! `k3' = k4' = (k3 + 2k4)/3` on the gap/velocity columns is linear in `K`
//! but not in `Y`, so weighting a synthesized gain afterwards can break its
//! certificate (here it breaks it in every mode). The weighted form is built
//! in by a P–K iteration in the primal variables: with the Lyapunov
//! matrices `X_L` fixed, `(A_v − αB_vLK)ᵀX_L + X_L(A_v − αB_vLK) + 2λX_L ≺ 0`
//! is jointly linear in a weighted `K` (front row, back row, one current
//! gain per magnet) and `λ`, so one SDP maximizes `λ`; with `K` fixed, the
//! per-mode analysis maximizes each mode's rate over its `X_L`. Each step
//! keeps the previous point feasible, so the worst verified rate never
//! decreases. It starts from seed 001's `K'` (weighted and certified per
//! mode) and uses one `X_L` per mode — the criterion of the certificate —
//! because no weighted gain with one `X` for all modes was found: `K'` has
//! none, and the K step from the free synthesis's `X` is infeasible. A
//! block-diagonal `P = diag(P_m, P_i)` in the `Y` form (which makes the
//! mechanical columns `Y_m P_m⁻¹`) is infeasible for every gain bound.

use crate::certify::{certify_all, polytope_certificates, CertifyOptions, Loop, ModuleCertificate};
use crate::lmi::{Affine, Backend, LmiError, Problem, SolveOptions};
use crate::lyapunov::decay_rate;
use crate::polytope::{dynamic, vertices, GapBox};
use crate::quadratic::{max_decay_rate, search_rate};
use crate::scaling::StateScaling;
use maglev_control::{seed001, FaultMode, ModuleGain};
use maglev_model::module::{ModuleModel, STATE_MIRROR};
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
    /// polytopic certificates and follow [`CertifyOptions::solver`].
    pub solver: Backend,
    /// The candidates [`design`] makes ([`Method::FreeThenWeighted`] needs
    /// the free gain, which is then made too).
    pub methods: Vec<Method>,
}

/// The modes with at least one magnet left at each end: the 9 a gain can
/// tolerate.
pub fn tolerable_modes() -> Vec<FaultMode> {
    FaultMode::all().filter(|m| !m.loses_an_end()).collect()
}

fn spectral_norm(m: &DMatrix<f64>) -> f64 {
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

/// The module's mirror image on the input: input `k` maps to
/// `INPUT_MIRROR[k]` (the state's is [`STATE_MIRROR`]).
const INPUT_MIRROR: [usize; 4] = [3, 2, 1, 0];

/// The scaled vertex systems `(A_v, B_v)` and switch matrices of a problem.
struct Plant {
    vertices: Vec<(DMatrix<f64>, DMatrix<f64>)>,
    switches: Vec<DMatrix<f64>>,
    alpha: f64,
    /// One `(vertex, mode)` index pair per mirror orbit, when the vertex
    /// systems and the tolerated modes are mirror-invariant.
    orbits: Option<Vec<(usize, usize)>>,
}

impl Plant {
    fn new(model: &ModuleModel, opts: &SynthesisOptions) -> Self {
        let s = &opts.scaling;
        let corners = opts.gaps.corners();
        let vertices: Vec<_> = vertices(model, &opts.gaps)
            .iter()
            .map(|v| (s.system(&dynamic(&v.a)), s.input(&dynamic(&v.b))))
            .collect();
        let orbits = mirror_orbits(&corners, &vertices, &opts.tolerated);
        Self {
            vertices,
            switches: opts
                .tolerated
                .iter()
                .map(|m| dynamic(&m.switch_matrix()))
                .collect(),
            alpha: opts.alpha,
            orbits,
        }
    }

    /// `α B_v L` for every vertex and tolerated mode.
    fn inputs(&self) -> impl Iterator<Item = (&DMatrix<f64>, DMatrix<f64>)> + '_ {
        self.vertices
            .iter()
            .flat_map(move |(a, b)| self.switches.iter().map(move |l| (a, b * l * self.alpha)))
    }

    /// `(A_v, α B_v L)` for one representative of each mirror orbit (all
    /// pairs when the problem is not mirror-invariant).
    fn representatives(&self) -> Vec<(&DMatrix<f64>, DMatrix<f64>)> {
        match &self.orbits {
            Some(reps) => reps
                .iter()
                .map(|&(v, l)| {
                    let (a, b) = &self.vertices[v];
                    (a, b * &self.switches[l] * self.alpha)
                })
                .collect(),
            None => self.inputs().collect(),
        }
    }

    /// The scaled closed loops `A_v − α B_v L K_s`.
    fn closed_loops(&self, k_s: &DMatrix<f64>) -> Vec<DMatrix<f64>> {
        self.inputs().map(|(a, bl)| a - bl * k_s).collect()
    }
}

/// Mirror orbits of the `(vertex, mode)` pairs, or `None` unless the vertex
/// set, its systems (to 1e-9 relative) and the modes are mirror-invariant.
/// Then a feasible `(P, Y)` has a feasible mirror image, hence a feasible
/// mirror-symmetric average, whose LMIs for mirror-image pairs are
/// congruent: one per orbit suffices.
fn mirror_orbits(
    corners: &[[maglev_model::Gap; 2]],
    systems: &[(DMatrix<f64>, DMatrix<f64>)],
    modes: &[FaultMode],
) -> Option<Vec<(usize, usize)>> {
    let vertex_image: Vec<usize> = corners
        .iter()
        .map(|c| corners.iter().position(|d| d[0] == c[1] && d[1] == c[0]))
        .collect::<Option<_>>()?;
    let mode_image: Vec<usize> = modes
        .iter()
        .map(|&m| modes.iter().position(|&n| n == m.mirror()))
        .collect::<Option<_>>()?;
    for (v, (a, b)) in systems.iter().enumerate() {
        let (a2, b2) = &systems[vertex_image[v]];
        let ja = DMatrix::from_fn(8, 8, |i, j| a[(STATE_MIRROR[i], STATE_MIRROR[j])]);
        let jb = DMatrix::from_fn(8, 4, |i, j| b[(STATE_MIRROR[i], INPUT_MIRROR[j])]);
        if (ja - a2).amax() > 1e-9 * a.amax() || (jb - b2).amax() > 1e-9 * b.amax() {
            return None;
        }
    }
    let reps = vertex_image
        .iter()
        .enumerate()
        .flat_map(|(v, &v2)| {
            mode_image
                .iter()
                .enumerate()
                .filter(move |&(l, &l2)| (v, l) <= (v2, l2))
                .map(move |(l, _)| (v, l))
        })
        .collect();
    Some(reps)
}

/// `P = J P J` (symmetric) and `Y = J_u Y J` as patterned variables: one
/// scalar per mirror orbit of entries.
fn mirror_symmetric(prob: &mut Problem) -> (Affine, Affine) {
    let pair = |i: usize, j: usize| if i <= j { i * 8 + j } else { j * 8 + i };
    let p = prob.patterned(8, 8, |i, j| {
        Some(pair(i, j).min(pair(STATE_MIRROR[i], STATE_MIRROR[j])))
    });
    let y = prob.patterned(4, 8, |r, c| {
        Some((r * 8 + c).min(INPUT_MIRROR[r] * 8 + STATE_MIRROR[c]))
    });
    (p, y)
}

/// A gain with the common Lyapunov matrix `X` (primal, scaled) that proves
/// its decay rate over every tolerated mode and vertex.
#[derive(Debug, Clone, PartialEq)]
struct Proven {
    k_s: DMatrix<f64>,
    x: DMatrix<f64>,
}

/// Free synthesis at decay rate `λ` (mirror-reduced when the problem is
/// mirror-invariant); the proven rate is recomputed in f64 from `X = P⁻¹`
/// and the closed loops of every vertex and mode.
fn free_at(
    plant: &Plant,
    kappa: f64,
    backend: Backend,
    lambda: f64,
) -> Result<Option<(Proven, f64)>, LmiError> {
    let mut prob = Problem::with_options(SolveOptions {
        backend,
        ..SolveOptions::default()
    });
    let (p, y) = if plant.orbits.is_some() {
        mirror_symmetric(&mut prob)
    } else {
        (prob.symmetric(8).expr(), prob.matrix(4, 8).expr())
    };
    prob.psd(
        "P - I",
        p.clone() - Affine::constant(DMatrix::identity(8, 8)),
        0.0,
    );
    let kappa2 = DMatrix::identity(4, 4) * (kappa * kappa);
    prob.psd(
        "[[κ²I, Y], [Yᵀ, P]]",
        Affine::sym_block(Affine::constant(kappa2), y.clone(), p.clone()),
        0.0,
    );
    for (k, (a, bl)) in plant.representatives().into_iter().enumerate() {
        let lmi = p.lmul(a).sym() - y.lmul(&bl).sym() + p.clone() * (2.0 * lambda);
        prob.strict_nsd(format!("vertex/mode {k}"), lmi);
    }
    let sol = prob.solve()?;
    if !sol.verified() {
        return Ok(None);
    }
    let Some(x) = sol.eval(&p).try_inverse() else {
        return Ok(None);
    };
    let k_s = sol.eval(&y) * &x;
    Ok(prove(plant, k_s, x))
}

/// `(Proven, rate)` when `X` proves a non-negative rate for `K_s`.
fn prove(plant: &Plant, k_s: DMatrix<f64>, x: DMatrix<f64>) -> Option<(Proven, f64)> {
    let x = (&x + x.transpose()) * 0.5;
    let rate = decay_rate(&x, &plant.closed_loops(&k_s))?;
    (rate >= 0.0).then_some((Proven { k_s, x }, rate))
}

/// The weighted gain `[[f, c1 e1ᵀ], [f, c2 e2ᵀ], [b, c3 e3ᵀ], [b, c4 e4ᵀ]]`
/// as an expression: front row `f` and back row `b` on the gap/velocity
/// columns, one current gain per magnet.
fn weighted_gain(prob: &mut Problem) -> Affine {
    prob.patterned(4, 8, |r, c| match c {
        // Gap/velocity columns: rows 1, 2 share the front gains, 3, 4 the back.
        0..4 => Some(if r < 2 { c } else { 4 + c }),
        // Current columns: one gain per magnet, on its own current.
        _ => (c - 4 == r).then_some(8 + r),
    })
}

/// The K step: the weighted gain maximizing the common rate `λ` of every
/// tolerated mode `L` and vertex `v` for fixed per-mode Lyapunov matrices.
fn weighted_k_step(
    plant: &Plant,
    kappa: f64,
    backend: Backend,
    xs: &[DMatrix<f64>],
) -> Result<Option<DMatrix<f64>>, LmiError> {
    let mut prob = Problem::with_options(SolveOptions {
        backend,
        ..SolveOptions::default()
    });
    let k = weighted_gain(&mut prob);
    let lambda = prob.scalar();
    prob.psd(
        "[[κ²I, K], [Kᵀ, I]]",
        Affine::sym_block(
            Affine::constant(DMatrix::identity(4, 4) * (kappa * kappa)),
            k.clone(),
            Affine::constant(DMatrix::identity(8, 8)),
        ),
        0.0,
    );
    for (v, (a, b)) in plant.vertices.iter().enumerate() {
        for (l, x) in plant.switches.iter().zip(xs) {
            let bl = b * l * plant.alpha;
            let xa = x * a;
            let lmi = Affine::constant(&xa + xa.transpose()) - k.lmul(&(x * &bl)).sym()
                + Affine::scalar_times(lambda, x * 2.0);
            prob.strict_nsd(format!("vertex {v}, L = {}", l.diagonal()), lmi);
        }
    }
    prob.maximize(&Affine::from(lambda));
    let sol = prob.solve()?;
    Ok(sol.verified().then(|| sol.eval(&k)))
}

/// Per-mode Lyapunov matrices and the worst rate they prove.
type PerMode = (Vec<DMatrix<f64>>, f64);

/// The X step for one gain: each tolerated mode's best Lyapunov matrix over
/// its four vertices (certify's polytopic certificate (c), so the iteration
/// climbs the criterion the candidates are judged by), and the worst rate
/// they prove.
fn per_mode_x_step(
    model: &ModuleModel,
    opts: &SynthesisOptions,
    certify: &CertifyOptions,
    k_si: &ModuleGain,
) -> Result<Option<PerMode>, LmiError> {
    let lp = Loop {
        model,
        gain: k_si,
        alpha: opts.alpha,
    };
    let mut xs = Vec::with_capacity(opts.tolerated.len());
    let mut worst = f64::INFINITY;
    for outcome in polytope_certificates(lp, &opts.tolerated, certify)? {
        let Some(c) = outcome.certificate() else {
            return Ok(None);
        };
        xs.push(c.p());
        worst = worst.min(c.decay_rate);
    }
    Ok(Some((xs, worst)))
}

/// The best decay rate one common `X` proves for a fixed gain over every
/// tolerated mode and vertex, and the SDPs the search took.
fn common_rate(
    plant: &Plant,
    k_s: &DMatrix<f64>,
    opts: &SynthesisOptions,
) -> Result<(Option<f64>, usize), LmiError> {
    let (search, _) = max_decay_rate(
        &plant.closed_loops(k_s),
        0.5,
        opts.decay_tol,
        opts.max_solves,
    )?;
    Ok((search.best.map(|(_, rate)| rate), search.solves))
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

/// One synthesized gain and what was verified about it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Candidate {
    pub method: Method,
    /// `K` (SI: V/m, V/(m/s), V/A per unit of α); row m drives magnet m.
    pub gain: Vec<Vec<f64>>,
    /// Rows 1, 2 and rows 3, 4 agree on the gap/velocity columns (the law
    /// two controllers can implement).
    pub weighted: bool,
    /// `‖K_s‖₂` in scaled coordinates.
    pub gain_norm: f64,
    /// The decay rate (1/s) one common Lyapunov matrix proves for every
    /// tolerated mode and vertex, re-checked in f64; `None` when none was
    /// found.
    pub common_decay_rate: Option<f64>,
    /// The smallest per-mode certified decay rate over the tolerated modes
    /// (1/s); `None` when some tolerated mode is not certified.
    pub worst_mode_decay_rate: Option<f64>,
    /// The per-mode certificate on all 16 modes.
    pub report: ModuleCertificate,
    pub solves: usize,
}

impl Candidate {
    pub fn module_gain(&self) -> ModuleGain {
        ModuleGain::from_fn(|r, c| self.gain[r][c])
    }

    /// The modes certified by the per-mode polytope certificate.
    pub fn certified(&self) -> Vec<FaultMode> {
        self.report.certified_modes()
    }

    /// Certified in every mode of `modes`.
    pub fn covers(&self, modes: &[FaultMode]) -> bool {
        let c = self.certified();
        modes.iter().all(|m| c.contains(m))
    }
}

/// The outcome of [`design`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    pub tolerated: Vec<FaultMode>,
    pub alpha: f64,
    pub max_gain: f64,
    pub gaps_mm: [f64; 2],
    /// What solved the synthesis's SDPs (free synthesis and K steps).
    pub solver: Backend,
    pub candidates: Vec<Candidate>,
    /// Index of the gain to ship: the first weighted candidate certified on
    /// every tolerated mode, else any candidate that is, else the one
    /// certified on most tolerated modes.
    pub chosen: Option<usize>,
}

impl Design {
    pub fn chosen(&self) -> Option<&Candidate> {
        self.chosen.map(|i| &self.candidates[i])
    }

    /// What the chosen gain was made and certified for, for the file's notes.
    pub fn notes(&self) -> String {
        let Some(c) = self.chosen() else {
            return "no gain was synthesized".to_owned();
        };
        let list = |m: &[FaultMode]| {
            m.iter()
                .map(|m| m.index().to_string())
                .collect::<Vec<_>>()
                .join(",")
        };
        let certified = c.certified();
        let missing: Vec<FaultMode> = self
            .tolerated
            .iter()
            .copied()
            .filter(|m| !certified.contains(m))
            .collect();
        let mut notes = format!(
            "maglev synthesize: {}; tolerated modes {}; gaps {:.1}..{:.1} mm; alpha = {}; \
             |K_s| = {:.3} <= {:.3} (mm, mm/s, A). Certified (quadratic stability over the \
             4 vertex linearizations, a common P per mode, re-checked in f64) for modes {}.",
            c.method.describe(),
            list(&self.tolerated),
            self.gaps_mm[0],
            self.gaps_mm[1],
            self.alpha,
            c.gain_norm,
            self.max_gain,
            list(&certified),
        );
        if let Some(rate) = c.worst_mode_decay_rate {
            notes.push_str(&format!(
                " Worst certified per-mode decay rate {rate:.3} 1/s."
            ));
        }
        if let Some(rate) = c.common_decay_rate {
            notes.push_str(&format!(
                " One common P for all tolerated modes and vertices proves decay rate {rate:.3} 1/s."
            ));
        }
        if !missing.is_empty() {
            notes.push_str(&format!(
                " NOT certified for tolerated modes {}.",
                list(&missing)
            ));
        }
        for other in self.candidates.iter().filter(|o| o.method != c.method) {
            let covered = other
                .certified()
                .iter()
                .filter(|m| self.tolerated.contains(m))
                .count();
            notes.push_str(&format!(
                " Also made: {} ({}weighted), certified on {covered} of {} tolerated modes.",
                other.method.describe(),
                if other.weighted { "" } else { "not " },
                self.tolerated.len()
            ));
        }
        notes
    }
}

fn is_weighted(k: &ModuleGain) -> bool {
    (seed001::weight(k) - k).amax() <= 1e-9 * k.amax()
}

fn to_module_gain(k: &DMatrix<f64>) -> ModuleGain {
    ModuleGain::from_fn(|r, c| k[(r, c)])
}

/// Where the free synthesis's rate search starts: the rate [`search_rate`]
/// would probe right after a feasible `λ = 0` (whose point proves next to
/// nothing), so that solve is skipped; when it fails, the search goes back
/// to `λ = 0` and bisects below it.
const FREE_START: f64 = 0.5;

/// Free synthesis; `None` when not even `λ = 0` is verified.
fn synthesize_free(
    plant: &Plant,
    opts: &SynthesisOptions,
) -> Result<Option<(Proven, f64, usize)>, LmiError> {
    let search = search_rate(
        |lambda| free_at(plant, opts.max_gain, opts.solver, lambda),
        FREE_START,
        f64::INFINITY,
        opts.decay_tol,
        opts.max_solves,
    )?;
    Ok(search.best.map(|(p, rate)| (p, rate, search.solves)))
}

/// The free synthesis alone: the gain (SI), the common decay rate its
/// Lyapunov matrix proves over every tolerated mode and vertex, and the
/// SDPs solved; `None` when not even `λ = 0` is verified.
pub fn free_gain(
    model: &ModuleModel,
    opts: &SynthesisOptions,
) -> Result<Option<(ModuleGain, f64, usize)>, LmiError> {
    let plant = Plant::new(model, opts);
    Ok(synthesize_free(&plant, opts)?.map(|(p, rate, solves)| {
        (
            to_module_gain(&opts.scaling.gain_to_si(&p.k_s)),
            rate,
            solves,
        )
    }))
}

/// The per-mode P–K iteration from seed 001's `K'`: the weighted gain with
/// the best worst-mode rate found, that rate, and the SDPs the K steps took.
fn synthesize_weighted(
    model: &ModuleModel,
    plant: &Plant,
    opts: &SynthesisOptions,
    certify: &CertifyOptions,
) -> Result<Option<(ModuleGain, f64, usize)>, LmiError> {
    let s = &opts.scaling;
    let mut k = seed001::k_prime();
    let Some((mut xs, mut rate)) = per_mode_x_step(model, opts, certify, &k)? else {
        return Ok(None);
    };
    let mut solves = 0;
    for _ in 0..opts.rounds {
        solves += 1;
        let Some(k_s) = weighted_k_step(plant, opts.max_gain, opts.solver, &xs)? else {
            break;
        };
        let next = seed001::weight(&to_module_gain(&s.gain_to_si(&k_s)));
        let Some((next_xs, next_rate)) = per_mode_x_step(model, opts, certify, &next)? else {
            break;
        };
        if next_rate <= rate {
            break;
        }
        let gained = next_rate > rate * (1.0 + opts.decay_tol);
        (k, xs, rate) = (next, next_xs, next_rate);
        if !gained {
            break;
        }
    }
    Ok(Some((k, rate, solves)))
}

/// Free synthesis, seed 001's weighting of it, and the weighted P–K
/// iteration, each certified on all 16 modes with `certify`.
pub fn design(
    model: &ModuleModel,
    opts: &SynthesisOptions,
    certify: &CertifyOptions,
) -> Result<Design, LmiError> {
    let plant = Plant::new(model, opts);
    let s = &opts.scaling;
    let mut candidates = Vec::new();
    let candidate =
        |method, k_si: ModuleGain, rate: Option<f64>, solves| -> Result<Candidate, LmiError> {
            let lp = Loop {
                model,
                gain: &k_si,
                alpha: opts.alpha,
            };
            let report = certify_all(lp, certify)?;
            Ok(Candidate {
                method,
                gain: k_si
                    .row_iter()
                    .map(|r| r.iter().copied().collect())
                    .collect(),
                weighted: is_weighted(&k_si),
                gain_norm: spectral_norm(&s.gain(&dynamic(&k_si))),
                common_decay_rate: rate,
                worst_mode_decay_rate: worst_rate(&report, &opts.tolerated),
                report,
                solves,
            })
        };
    let wants = |m| opts.methods.contains(&m);
    let free = if wants(Method::Free) || wants(Method::FreeThenWeighted) {
        synthesize_free(&plant, opts)?
    } else {
        None
    };
    if let Some((free, rate, solves)) = free {
        let k_free = to_module_gain(&s.gain_to_si(&free.k_s));
        if wants(Method::Free) {
            candidates.push(candidate(Method::Free, k_free, Some(rate), solves)?);
        }
        if wants(Method::FreeThenWeighted) {
            let k_w = seed001::weight(&k_free);
            let (rate, solves) = common_rate(&plant, &s.gain(&dynamic(&k_w)), opts)?;
            candidates.push(candidate(Method::FreeThenWeighted, k_w, rate, solves)?);
        }
    }
    if wants(Method::WeightedIteration) {
        if let Some((k_si, _, solves)) = synthesize_weighted(model, &plant, opts, certify)? {
            candidates.push(candidate(Method::WeightedIteration, k_si, None, solves)?);
        }
    }
    let chosen = choose(&candidates, &opts.tolerated);
    Ok(Design {
        tolerated: opts.tolerated.clone(),
        alpha: opts.alpha,
        max_gain: opts.max_gain,
        gaps_mm: [opts.gaps.min.mm(), opts.gaps.max.mm()],
        solver: opts.solver,
        candidates,
        chosen,
    })
}

/// The smallest certified decay rate over `modes`, if all are certified.
pub fn worst_rate(report: &ModuleCertificate, modes: &[FaultMode]) -> Option<f64> {
    modes.iter().try_fold(f64::INFINITY, |acc, m| {
        report
            .modes
            .iter()
            .find(|c| c.mode() == *m)
            .and_then(|c| c.polytope.certificate())
            .map(|c| acc.min(c.decay_rate))
    })
}

fn choose(candidates: &[Candidate], tolerated: &[FaultMode]) -> Option<usize> {
    let covering = |weighted: bool| {
        candidates
            .iter()
            .rposition(|c| c.covers(tolerated) && (c.weighted || !weighted))
    };
    covering(true).or_else(|| covering(false)).or_else(|| {
        (0..candidates.len()).max_by_key(|&i| {
            let c = candidates[i].certified();
            tolerated.iter().filter(|m| c.contains(m)).count()
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use maglev_model::ModuleParams;

    #[test]
    fn the_module_problem_is_mirror_symmetric() {
        let model = ModuleModel::new(&ModuleParams::cms3());
        let opts = SynthesisOptions::seed(&model);
        let plant = Plant::new(&model, &opts);
        // 9 modes × 4 vertices: modes 0, 6, 9 are their own mirror images
        // (3 orbits of vertices each), 1↔8, 2↔4, 5↔10 pair up (4 each).
        assert_eq!(plant.orbits.as_ref().map(Vec::len), Some(3 * 3 + 3 * 4));
        assert_eq!(FaultMode::new(1).unwrap().mirror().index(), 8);
        assert_eq!(FaultMode::new(6).unwrap().mirror().index(), 6);
        // Not mirror-invariant: mode 1 without mode 8.
        let mut one = opts.clone();
        one.tolerated = vec![FaultMode::new(1).unwrap()];
        assert!(Plant::new(&model, &one).orbits.is_none());
    }

    #[test]
    fn mirror_symmetric_variables_are_invariant() {
        let mut prob = Problem::new();
        let (p, y) = mirror_symmetric(&mut prob);
        assert_eq!(prob.n_vars(), 20 + 16);
        let x: Vec<f64> = (0..prob.n_vars()).map(|k| 1.0 + k as f64).collect();
        let (p, y) = (p.value(&x), y.value(&x));
        for i in 0..8 {
            for j in 0..8 {
                assert_eq!(p[(i, j)], p[(j, i)]);
                assert_eq!(p[(i, j)], p[(STATE_MIRROR[i], STATE_MIRROR[j])]);
            }
        }
        for r in 0..4 {
            for c in 0..8 {
                assert_eq!(y[(r, c)], y[(INPUT_MIRROR[r], STATE_MIRROR[c])]);
            }
        }
    }
}
