//! Proofs about the nonlinear, voltage-limited module after a fault.
//!
//! [`prove`] answers, for one fault mode, fault kind and DC-link voltage,
//! one of three [`Verdict`]s about the 12-state module (beam, four coils,
//! car body on its air springs) under seed 001's weighted law and the
//! averaged chopper `v = clamp(u, ±U_dc)`:
//!
//! * **proven lost** — every working magnet lies on one side of the centre
//!   of mass, so no force and pitch balance exists and the first moment of
//!   beam and car runs away ([`equilibrium::moment_argument`]);
//! * **proven levitated** — a certificate `(B, Q, Z, μ, λ)` that the checker
//!   ([`check`]) verifies rigorously: the ellipsoid `{eᵀQ⁻¹e ≤ 1}` around
//!   the post-fault equilibrium lies in the box `B` and in the linear region
//!   of the Hu–Lin auxiliary gain `H = Z Q⁻¹`, `V = eᵀQ⁻¹e` decreases at
//!   rate `2λ` for every vector field in the interval enclosure of the real
//!   loop on `B` ([`enclosure`]: saturating force law, incremental
//!   inductance, back-EMF, `v ∈ [−U_dc, U_dc]`), and the fault transient
//!   (the state at the fault instant, the failed coils' decaying lift, the
//!   equilibrium's residual) keeps `√V` below 1 ([`transient`]);
//! * **not proven** — with the reason (e.g. the factor by which the state at
//!   the fault lies outside the best certified set).
//!
//! The LMIs are posed on the crate's LMI layer ([`crate::lmi`], clarabel or
//! the dense backend) in scaled coordinates (mm, mm/s, A); the solver only
//! proposes: the check forms every matrix in outward-rounded interval
//! arithmetic and proves definiteness by a floating-point Cholesky with
//! Rump's shift ([`spd`]).
//!
//! ```
//! use maglev_control::{seed001, FaultMode};
//! use maglev_model::{module::ModuleModel, ModuleParams};
//! use maglev_control::chopper::FaultKind;
//! use maglev_robust::proof::{prove, ProofCase, ProofOptions};
//! let model = ModuleModel::new(&ModuleParams::cms3());
//! let case = ProofCase { mode: FaultMode::new(3).unwrap(), kind: FaultKind::MagnetOpen, dc_voltage: 330.0 };
//! let report = prove(&model, &seed001::k_prime(), seed001::ALPHA, &case, &ProofOptions::default()).unwrap();
//! // Magnets 1 and 2 lost: the front end has no lift.
//! assert!(report.verdict.is_lost());
//! ```

pub mod check;
pub mod enclosure;
pub mod equilibrium;
pub(crate) mod field;
pub mod interval;
pub mod lmi;
pub mod prefault;
pub mod reach;
pub mod spd;
pub mod synthesis;
pub mod transient;
pub mod verdict;

pub use check::{Certificate, CheckReport};
pub use enclosure::{BoxShape, ProofBox};
pub use verdict::Verdict;

use crate::lmi::{LmiError, SolveOptions};
use enclosure::{
    enclose_covering, failed_flux, two_c, BoxOutside, Centre, LawData, Layout, UncertainSystem,
    Voltages,
};
use equilibrium::{closed_loop_equilibrium, moment_argument, NoEquilibrium};
use interval::Interval;
use maglev_control::chopper::FaultKind;
use maglev_control::{FaultMode, ModuleGain};
use maglev_model::module::ModuleModel;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;
use transient::Window;

/// The fault kinds a proof covers: the failed coil's current goes to zero
/// at once (coil break), by de-excitation at `−U_dc` (gate-drive loss) or
/// by freewheeling at 0 V (one switch open). For the other kinds [`prove`]
/// answers [`Verdict::NotProven`] and says why.
pub const PROVABLE_KINDS: [FaultKind; 3] = [
    FaultKind::MagnetOpen,
    FaultKind::GateDriveLoss,
    FaultKind::SwitchOpen,
];

/// One case: which magnets fail, how, and the DC-link voltage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProofCase {
    pub mode: FaultMode,
    pub kind: FaultKind,
    /// `U_dc` (V).
    pub dc_voltage: f64,
}

/// Relative half-widths of the parameter spread one proof covers: every
/// force constant `C ∈ C0 (1 ± force_constant)`, beam mass (and inertia)
/// `∈ M_B (1 ± beam_mass)`, car mass (and inertia) `∈ M_C (1 ± car_mass)`.
/// For the sweep's normal draws use e.g. 3σ, or the realised extremes.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Spread {
    pub force_constant: f64,
    pub beam_mass: f64,
    pub car_mass: f64,
}

impl Spread {
    pub fn is_zero(&self) -> bool {
        self.force_constant == 0.0 && self.beam_mass == 0.0 && self.car_mass == 0.0
    }
}

/// How hard [`prove`] tries.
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
    /// The LMI layer's settings (backend, tolerance).
    pub solver: SolveOptions,
    /// Keep the data of every LMI solve in [`ProofReport::lmis`] (to pose
    /// the same LMIs elsewhere, e.g. `bench/cvxpy_proof.py`).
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
                gap: 2.0e-3,
                rate: 0.08,
                current: 15.0,
            },
            box_scales: vec![1.0, 0.5, 0.2, 0.1],
            box_fit: 1.5,
            fallback_scales: vec![0.2, 0.1],
            decay_rates: vec![1.0, 5.0],
            solver: SolveOptions::default(),
            record_lmis: false,
            reach: None,
        }
    }
}

/// The outcome of one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProofReport {
    pub case: ProofCase,
    pub verdict: Verdict,
    /// Post-fault equilibrium end gaps (mm), when one was found.
    pub equilibrium_mm: Option<[f64; 2]>,
    /// The box of the best attempt (SI half-widths per state).
    pub proof_box: Option<ProofBox>,
    /// The check of the best attempt.
    pub check: Option<CheckReport>,
    /// The certificate of the best attempt (scaled coordinates: mm, mm/s, A).
    pub certificate: Option<Certificate>,
    /// The validated integration of the transient, when one was run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reach: Option<reach::ReachReport>,
    /// LMI solves made.
    pub solves: usize,
    /// The data of each solve, in order, with [`ProofOptions::record_lmis`].
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub lmis: Vec<lmi::LmiData>,
    /// Wall time (s).
    pub seconds: f64,
}

/// What stops a proof from being attempted at all.
#[derive(Debug, thiserror::Error)]
pub enum ProofError {
    #[error("the healthy loop has no equilibrium to fail from: {0}")]
    PreFault(String),
    #[error(transparent)]
    Lmi(#[from] LmiError),
}

/// The kind a case is proven under: a healthy mode fails nothing, so its
/// kind does not matter (it is proven as a coil break).
fn proven_kind(case: &ProofCase) -> FaultKind {
    if case.mode.failed_count() == 0 {
        FaultKind::MagnetOpen
    } else {
        case.kind
    }
}

/// A case posed for a certificate: the post-fault equilibrium the box is
/// centred on, the reduced layout, and the state and lift at the fault
/// instant. [`prove`] searches boxes and decay rates on it;
/// [`synthesis`] searches gains.
pub(crate) struct Posed<'a> {
    pub(crate) kind: FaultKind,
    pub(crate) failed: Vec<usize>,
    pub(crate) layout: Layout,
    pub(crate) law: LawData<'a>,
    pub(crate) centre: Centre,
    pub(crate) equilibrium_mm: [f64; 2],
    /// The fault-instant state (interval, reduced layout, SI).
    pub(crate) x_fault: Vec<Interval>,
    /// Its distance from the centre, per state (SI).
    pub(crate) reach: Vec<f64>,
    /// The failed magnets' lift (N) and flux linkage (Wb) at the fault.
    pub(crate) flux: Vec<(Interval, Interval)>,
}

/// One box of a posed case: the loop enclosed on it, and the fault state
/// and the failed lift's window in its coordinates.
pub(crate) struct Enclosed {
    pub(crate) bx: ProofBox,
    pub(crate) sys: UncertainSystem,
    pub(crate) fault_state: Vec<Interval>,
    pub(crate) window: Window,
}

impl Posed<'_> {
    /// The box `opts.box_shape` × `scale` (fitted to the fault state when
    /// `fit`) with the loop enclosed on it over `voltages`.
    pub(crate) fn enclosed(
        &self,
        model: &ModuleModel,
        opts: &ProofOptions,
        dc_voltage: f64,
        (scale, fit): (f64, bool),
        voltages: Voltages,
    ) -> Result<Enclosed, BoxOutside> {
        let bx = self.layout.boxed(
            opts.box_shape.scaled(scale),
            fit.then_some((&self.reach[..], opts.box_fit)),
        );
        let sys = enclose_covering(
            model,
            &self.law,
            &self.layout,
            &self.centre,
            &bx,
            dc_voltage,
            &opts.spread,
            voltages,
        )?;
        Ok(Enclosed {
            fault_state: self.scaled_fault_state(&sys),
            window: self.window(model, &sys, dc_voltage, &opts.spread),
            bx,
            sys,
        })
    }

    pub(crate) fn lift(&self) -> Vec<Interval> {
        self.flux.iter().map(|f| f.0).collect()
    }

    /// The fault-instant state relative to the centre, in `sys`'s scaled
    /// coordinates.
    pub(crate) fn scaled_fault_state(&self, sys: &enclosure::UncertainSystem) -> Vec<Interval> {
        let t = sys.scaling.diagonal();
        (0..self.layout.n())
            .map(|s| (self.x_fault[s] - Interval::point(self.centre.x[s])) * t[s])
            .collect()
    }

    /// The shape of the failed lift's bound after the fault, on `sys`'s box.
    pub(crate) fn window(
        &self,
        model: &ModuleModel,
        sys: &enclosure::UncertainSystem,
        dc_voltage: f64,
        spread: &Spread,
    ) -> Window {
        match self.kind {
            FaultKind::MagnetOpen => Window::None,
            FaultKind::GateDriveLoss => {
                let psi = self.flux.iter().map(|f| f.1.hi).fold(0.0, f64::max);
                Window::Quadratic {
                    duration: (Interval::point(psi) / dc_voltage).hi,
                }
            }
            FaultKind::SwitchOpen => {
                let a_min = self
                    .failed
                    .iter()
                    .map(|&j| sys.gap_min[j])
                    .fold(f64::INFINITY, f64::min);
                // μ = 2 λ_ψ = 2 R a_min / (2C), rounded down.
                let mu = (Interval::point(2.0 * model.magnet.resistance) * a_min
                    / two_c(model, spread))
                .lo;
                Window::Exponential { rate: mu }
            }
            _ => unreachable!("only provable kinds are posed"),
        }
    }
}

/// A case either posed for a certificate or already decided (proven lost,
/// or not provable with its reason).
pub(crate) enum Posing<'a> {
    Posed(Box<Posed<'a>>),
    Decided(Verdict),
}

/// The part of a proof that does not depend on the box: the moment
/// argument, the pre-fault enclosure, the post-fault equilibrium.
pub(crate) fn pose<'a>(
    model: &ModuleModel,
    gain: &'a ModuleGain,
    alpha: f64,
    case: &ProofCase,
    spread: &Spread,
) -> Result<Posing<'a>, ProofError> {
    let working: Vec<usize> = (0..4).filter(|&j| !case.mode.is_failed(j + 1)).collect();
    let failed: Vec<usize> = (0..4).filter(|&j| case.mode.is_failed(j + 1)).collect();
    let not_proven = |reason: String| Ok(Posing::Decided(Verdict::NotProven { reason }));
    let kind = proven_kind(case);
    if !PROVABLE_KINDS.contains(&kind) {
        return not_proven(format!(
            "{}: the proof covers coil break, gate-drive loss and open switch only",
            case.kind.name()
        ));
    }
    // A coil break or a gate-drive loss leaves no lift on the failed
    // magnets (at once, or by T = ψ0/U_dc): the moment argument needs
    // nothing of the state at the fault, for any positive masses.
    if matches!(kind, FaultKind::MagnetOpen | FaultKind::GateDriveLoss) {
        if let Some(reason) = moment_argument(model, &working, None, spread) {
            return Ok(Posing::Decided(Verdict::ProvenLost { reason }));
        }
    }
    let pre = closed_loop_equilibrium(model, gain, alpha, &[0, 1, 2, 3], case.dc_voltage)
        .map_err(|e| ProofError::PreFault(format!("{e:?}")))?;
    let law = LawData::of(model, gain, alpha);
    // The fault strikes the module at rest at its healthy equilibrium, for
    // whatever parameters it has: Krawczyk's box of that equilibrium.
    let z0 = [pre.x[0], pre.x[1], pre.x[4], pre.x[5], pre.x[6], pre.x[7]];
    let Some(zpre) = prefault::enclose_prefault(model, &law, z0, spread) else {
        return not_proven(
            "Krawczyk's test found no enclosure of the healthy equilibrium over \
             the parameter spread: the state at the fault is not bounded"
                .into(),
        );
    };
    let w = &model.weights;
    let pre_gaps: [Interval; 4] =
        std::array::from_fn(|j| zpre[0] * w[(j, 0)] + zpre[1] * w[(j, 1)]);
    // The failed magnets' lift and flux at the fault instant.
    let flux: Vec<(Interval, Interval)> = failed
        .iter()
        .map(|&j| failed_flux(model, spread, zpre[2 + j], pre_gaps[j]))
        .collect();
    let bound: [f64; 4] = std::array::from_fn(|j| {
        failed
            .iter()
            .position(|&f| f == j)
            .map_or(0.0, |k| flux[k].0.hi)
    });
    let lasting = match kind {
        // The lift is gone at once, or by T = ψ0/U_dc: from then on the
        // moment argument applies with no failed lift.
        FaultKind::MagnetOpen | FaultKind::GateDriveLoss => None,
        // ψ never increases: the lift stays below its pre-fault value.
        FaultKind::SwitchOpen => Some(&bound),
        _ => unreachable!("only provable kinds get here"),
    };
    if let Some(reason) = moment_argument(model, &working, lasting, spread) {
        return Ok(Posing::Decided(Verdict::ProvenLost { reason }));
    }
    let post = match closed_loop_equilibrium(model, gain, alpha, &working, case.dc_voltage) {
        Ok(e) => e,
        Err(NoEquilibrium::NoConvergence { residual }) => {
            return not_proven(format!(
                "Newton found no post-fault equilibrium (residual {residual:.1e})"
            ))
        }
        Err(NoEquilibrium::Outside { what }) => {
            return not_proven(format!(
                "the law's post-fault equilibrium is not levitated: {what}"
            ))
        }
    };
    let layout = Layout {
        working: working.clone(),
    };
    let reduced = |x: &maglev_model::module::ModuleState| -> Vec<f64> {
        let mut v = vec![0.0; layout.n()];
        v[..4].copy_from_slice(&[x[0], x[1], x[2], x[3]]);
        for (k, &j) in working.iter().enumerate() {
            v[layout.cur(k)] = x[4 + j];
        }
        v[layout.y(0)] = x[0];
        v[layout.y(1)] = x[1];
        v
    };
    let centre = Centre {
        x: reduced(&post.x),
        u: working.iter().map(|&j| post.voltage[j]).collect(),
    };
    // The fault-instant state (interval): beam at rest at the healthy
    // equilibrium, the car on its static springs (y = c).
    let mut x_fault = vec![Interval::point(0.0); layout.n()];
    for l in 0..2 {
        x_fault[l] = zpre[l];
        x_fault[layout.y(l)] = zpre[l];
    }
    for (k, &j) in working.iter().enumerate() {
        x_fault[layout.cur(k)] = zpre[2 + j];
    }
    let reach: Vec<f64> = (0..layout.n())
        .map(|s| (x_fault[s] - Interval::point(centre.x[s])).mag())
        .collect();
    Ok(Posing::Posed(Box::new(Posed {
        kind,
        failed,
        equilibrium_mm: [post.x[0] * 1e3, post.x[1] * 1e3],
        layout,
        law,
        centre,
        x_fault,
        reach,
        flux,
    })))
}

/// The vectors the LMI's objective fits in the ellipsoid: the fault-instant
/// state and the residual drift with weight `split`, and, when the window
/// has a lift (`Φ > 0`), each subset's lift with weight `(1 − split)/Φ`.
pub(crate) fn targets(
    e0: &[Interval],
    sys: &enclosure::UncertainSystem,
    lift: &[Interval],
    split: f64,
    lambda: f64,
    phi: f64,
) -> lmi::Targets {
    let mut vectors = vec![(mid(e0), split), (mid(&sys.residual), split * lambda)];
    if phi > 0.0 {
        for subset in 1..1usize << lift.len() {
            let g: Vec<f64> = (0..sys.layout.n())
                .map(|i| {
                    (0..lift.len())
                        .filter(|k| subset & (1 << k) != 0)
                        .map(|k| sys.g_w[i][k].mid_rad().0 * lift[k].mid_rad().0)
                        .sum()
                })
                .collect();
            vectors.push((g, (1.0 - split) / phi));
        }
    }
    lmi::Targets { vectors }
}

/// Proves one case; see the module documentation.
pub fn prove(
    model: &ModuleModel,
    gain: &ModuleGain,
    alpha: f64,
    case: &ProofCase,
    opts: &ProofOptions,
) -> Result<ProofReport, ProofError> {
    let start = Instant::now();
    let mut report = ProofReport {
        case: *case,
        verdict: Verdict::NotProven {
            reason: String::new(),
        },
        equilibrium_mm: None,
        proof_box: None,
        check: None,
        certificate: None,
        reach: None,
        solves: 0,
        lmis: Vec::new(),
        seconds: 0.0,
    };
    let done = |mut r: ProofReport, v: Verdict| {
        r.verdict = v;
        r.seconds = start.elapsed().as_secs_f64();
        Ok(r)
    };
    let posed = match pose(model, gain, alpha, case, &opts.spread)? {
        Posing::Decided(v) => return done(report, v),
        Posing::Posed(p) => p,
    };
    report.equilibrium_mm = Some(posed.equilibrium_mm);
    let layout = &posed.layout;
    let lift = posed.lift();
    let mut best: Option<(f64, String)> = None;
    // Every certified set found, for the validated transient below.
    let mut sets: Vec<CertifiedSet> = Vec::new();
    let note = |best: &mut Option<(f64, String)>, score: f64, why: String| {
        if best.as_ref().is_none_or(|(s, _)| score < *s) {
            *best = Some((score, why));
        }
    };
    // Boxes fitted to the fault-instant state first; then, to measure by
    // what factor that state lies outside the best set that can be
    // certified, plain boxes (the fault state need not fit in them).
    let nonzero_reach = posed.reach.iter().any(|r| *r > 0.0);
    let attempts: Vec<(f64, bool)> = opts
        .box_scales
        .iter()
        .map(|&s| (s, true))
        .chain(
            opts.fallback_scales
                .iter()
                .filter(|_| nonzero_reach)
                .map(|&s| (s, false)),
        )
        .collect();
    for (scale, fit) in attempts {
        let Enclosed {
            bx,
            sys,
            fault_state: e0,
            window,
        } = match posed.enclosed(
            model,
            opts,
            case.dc_voltage,
            (scale, fit),
            Voltages::Commanded,
        ) {
            Ok(e) => e,
            Err(e) => {
                note(&mut best, f64::INFINITY, format!("box ×{scale}: {}", e.0));
                continue;
            }
        };
        let tr = check::Transient {
            fault_state: e0.clone(),
            lift: lift.clone(),
            window,
        };
        for &lambda in &opts.decay_rates {
            let phi = transient::phi_bound(window, lambda);
            let mut split = if phi > 0.0 { 0.5 } else { 1.0 };
            for _round in 0..2 {
                let targets = targets(&e0, &sys, &lift, split, lambda, phi);
                report.solves += 1;
                let data = lmi::LmiData::new(&sys, lambda, &targets);
                let prop = lmi::solve(&data, opts.solver);
                if opts.record_lmis {
                    report.lmis.push(data);
                }
                let prop = match prop {
                    Ok(p) => p,
                    Err(e) => {
                        note(&mut best, f64::INFINITY, format!("solver: {e}"));
                        break;
                    }
                };
                let rep = check::check(&sys, &prop.cert, &tr);
                let label = if fit {
                    format!("box ×{scale} fitted to the fault state")
                } else {
                    format!("plain box ×{scale}")
                };
                // Kept only for the validated transient, which alone uses them.
                if opts.reach.is_some() && rep.set_certified() && !rep.proven() {
                    sets.push(CertifiedSet {
                        sys: sys.clone(),
                        cert: prop.cert.clone(),
                        bx: bx.clone(),
                        window,
                        label: label.clone(),
                    });
                }
                let score = if rep.set_certified() {
                    rep.bound
                } else {
                    f64::INFINITY
                };
                let why = describe_failure(&rep, &sys, &prop.status, &label, lambda);
                if report.check.as_ref().is_none_or(|c: &CheckReport| {
                    score
                        < if c.set_certified() {
                            c.bound
                        } else {
                            f64::INFINITY
                        }
                }) || report.check.is_none()
                {
                    report.check = Some(rep.clone());
                    report.certificate = Some(prop.cert.clone());
                    report.proof_box = Some(bx.clone());
                }
                if rep.proven() {
                    let reason = format!(
                        "certified ellipsoid in the box {} (decay {lambda} 1/s); the \
                         transient stays at √V ≤ {:.3} < 1",
                        describe_box(layout, &bx),
                        rep.bound
                    );
                    report.check = Some(rep);
                    report.certificate = Some(prop.cert);
                    report.proof_box = Some(bx.clone());
                    return done(report, Verdict::ProvenLevitated { reason });
                }
                note(&mut best, score, why);
                // Re-split between the state and the lift from the check.
                if phi > 0.0 && rep.set_certified() {
                    let a = rep.fault_level.max(rep.residual_level / lambda);
                    let b = rep.lift_level * phi;
                    if a + b > 0.0 {
                        split = (a / (a + b)).clamp(0.05, 0.95);
                        continue;
                    }
                }
                break;
            }
        }
    }
    let reason = best.map_or("no box tried".to_owned(), |(_, w)| w);
    let Some(reach_opts) = opts.reach.as_ref().filter(|_| nonzero_reach) else {
        return done(report, Verdict::NotProven { reason });
    };
    // No certified set holds the fault-instant state: enclose the
    // transient itself until it enters one (or strikes the rail).
    let (verdict, reached) = transient(
        model,
        &posed,
        &sets,
        (case, opts, reach_opts),
        &mut report,
        reason,
    );
    report.reach = Some(reached);
    done(report, verdict)
}

/// A certified (contractive, invariant) ellipsoid whose set does not hold
/// the fault-instant state: a target for the validated transient.
struct CertifiedSet {
    sys: UncertainSystem,
    cert: Certificate,
    bx: ProofBox,
    window: Window,
    label: String,
}

impl CertifiedSet {
    /// The check's transient data for a state `hull` (SI) whose failed
    /// magnets have flux linkages at most `psi` (lift `ψ²/(4C)`).
    fn transient_at(
        &self,
        posed: &Posed,
        hull: &[Interval],
        psi: &[f64],
        force_constant_lo: f64,
        dc_voltage: f64,
    ) -> check::Transient {
        let t = self.sys.scaling.diagonal();
        let fault_state = (0..posed.layout.n())
            .map(|s| (hull[s] - Interval::point(posed.centre.x[s])) * t[s])
            .collect();
        let lift: Vec<Interval> = psi
            .iter()
            .map(|&p| Interval::point(transient::lift_bound(p, force_constant_lo)))
            .collect();
        let peak = psi.iter().copied().fold(0.0, f64::max);
        let window = match posed.kind {
            FaultKind::GateDriveLoss if peak > 0.0 => Window::Quadratic {
                duration: (Interval::point(peak) / dc_voltage).hi,
            },
            FaultKind::SwitchOpen if peak > 0.0 => self.window,
            _ => Window::None,
        };
        check::Transient {
            fault_state,
            lift,
            window,
        }
    }
}

/// The validated transient of a posed case into the certified `sets`; the
/// verdict it supports, with `before` (why no certificate alone held) in
/// the reason when it proves nothing.
fn transient(
    model: &ModuleModel,
    posed: &Posed,
    sets: &[CertifiedSet],
    (case, opts, reach_opts): (&ProofCase, &ProofOptions, &reach::ReachOptions),
    report: &mut ProofReport,
    before: String,
) -> (Verdict, reach::ReachReport) {
    let field = field::Field::new(
        model,
        &posed.law,
        &posed.layout,
        case.dc_voltage,
        &opts.spread,
    );
    let psi0: Vec<f64> = posed.flux.iter().map(|f| f.1.hi).collect();
    let c_lo = field.data.c.lo;
    let mut entry: Option<check::Transient> = None;
    let reached = reach::reach(
        &field,
        &posed.x_fault,
        &psi0,
        posed.kind,
        case.dc_voltage,
        model.contact.skid_gap.m(),
        reach_opts,
        |probe| {
            let mut best: Option<(usize, f64, check::Transient)> = None;
            for (k, set) in sets.iter().enumerate() {
                let tr = set.transient_at(posed, probe.hull, probe.psi, c_lo, case.dc_voltage);
                let bound = check::transient_levels(&set.sys, &set.cert, &tr).bound;
                if best.as_ref().is_none_or(|b| bound < b.1) {
                    best = Some((k, bound, tr));
                }
            }
            let (k, bound, tr) = best?;
            if bound < 1.0 {
                entry = Some(tr);
            }
            Some((k, bound))
        },
    );
    let [lo, hi] = reached
        .gap_range_mm
        .iter()
        .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], r| {
            [lo.min(r[0]), hi.max(r[1])]
        });
    let verdict = match (&reached.end, entry) {
        (reach::ReachEnd::Entered { target, .. }, Some(tr)) => {
            let set = &sets[*target];
            // The full check of the certificate with the state at entry.
            let rep = check::check(&set.sys, &set.cert, &tr);
            report.check = Some(rep.clone());
            report.certificate = Some(set.cert.clone());
            report.proof_box = Some(set.bx.clone());
            if rep.proven() {
                Verdict::ProvenLevitated {
                    reason: format!(
                        "the validated enclosure of the transient ({} steps) keeps every \
                         gap within [{lo:.2}, {hi:.2}] mm and enters the set certified on the \
                         {} (decay {} 1/s) at t = {:.0} ms, where √V ≤ {:.3} < 1",
                        reached.steps,
                        set.label,
                        set.cert.decay_rate,
                        reached.time * 1e3,
                        rep.bound
                    ),
                }
            } else {
                Verdict::NotProven {
                    reason: format!(
                        "{before}; the transient's entry into the set certified on the {} \
                         did not pass the full check (√V ≤ {:.3})",
                        set.label, rep.bound
                    ),
                }
            }
        }
        (reach::ReachEnd::StruckRail { magnet }, _) => Verdict::ProvenLost {
            reason: format!(
                "every trajectory from the state at the fault strikes the rail: magnet \
                 {magnet}'s gap reaches 0 by t = {:.1} ms (validated enclosure, {} steps)",
                reached.time * 1e3,
                reached.steps
            ),
        },
        (reach::ReachEnd::Undecided { reason }, _) => Verdict::NotProven {
            reason: format!("{before}; the validated transient: {reason}"),
        },
        (reach::ReachEnd::Entered { .. }, None) => Verdict::NotProven {
            reason: format!("{before}; the validated transient entered no set"),
        },
    };
    (verdict, reached)
}

/// `c1 ±1.20 mm, …` for the beam states of a box.
fn describe_box(layout: &Layout, bx: &ProofBox) -> String {
    (0..4 + layout.nw())
        .map(|s| {
            let (v, unit) = match s {
                0..=3 => (bx.half[s] * 1e3, if s < 2 { "mm" } else { "mm/s" }),
                _ => (bx.half[s], "A"),
            };
            format!("{} ±{v:.2} {unit}", layout.name(s))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn mid(v: &[Interval]) -> Vec<f64> {
    v.iter().map(|x| x.mid_rad().0).collect()
}

fn describe_failure(
    rep: &CheckReport,
    sys: &enclosure::UncertainSystem,
    status: &str,
    label: &str,
    lambda: f64,
) -> String {
    let at = format!("{label}, λ = {lambda}");
    if !rep.q_positive {
        return format!("{at}: no certificate (solver: {status}; Q not positive definite)");
    }
    if let Some(v) = rep.failed_vertex {
        let sat: Vec<String> = sys
            .layout
            .working
            .iter()
            .enumerate()
            .filter(|(k, _)| v & (1 << k) != 0)
            .map(|(_, j)| (j + 1).to_string())
            .collect();
        let vertex = if sat.is_empty() {
            "the unsaturated vertex (u = u* + K e)".to_owned()
        } else {
            format!("the vertex where magnets {{{}}} saturate", sat.join(","))
        };
        return format!(
            "{at}: no certificate (solver: {status}); the Lyapunov LMI fails at {vertex} \
             on the enclosure of the box"
        );
    }
    if !rep.in_box || !rep.in_linear_region {
        return format!("{at}: the ellipsoid leaves the box or the linear region of H");
    }
    format!(
        "{at}: the state at the fault lies outside the certified set by a factor {:.2} \
         (fault state {:.2}, residual drift {:.2e}, failed lift {:.2})",
        rep.bound,
        rep.fault_level,
        rep.residual_level / lambda,
        rep.lift_level * rep.window_integral
    )
}

/// [`prove`] for the 16 modes × `kinds` at one `U_dc`, in parallel. Cases
/// that are proven alike (the healthy mode under every kind) are proven
/// once and the report is copied.
pub fn prove_all(
    model: &ModuleModel,
    gain: &ModuleGain,
    alpha: f64,
    dc_voltage: f64,
    kinds: &[FaultKind],
    opts: &ProofOptions,
) -> Result<Vec<ProofReport>, ProofError> {
    let cases: Vec<ProofCase> = FaultMode::all()
        .flat_map(|mode| {
            kinds.iter().map(move |&kind| ProofCase {
                mode,
                kind,
                dc_voltage,
            })
        })
        .collect();
    let proven_as = |c: &ProofCase| ProofCase {
        kind: proven_kind(c),
        ..*c
    };
    let mut distinct: Vec<ProofCase> = Vec::new();
    for c in cases.iter().map(proven_as) {
        if !distinct.contains(&c) {
            distinct.push(c);
        }
    }
    let reports: Vec<ProofReport> = distinct
        .par_iter()
        .map(|c| prove(model, gain, alpha, c, opts))
        .collect::<Result<_, _>>()?;
    Ok(cases
        .iter()
        .map(|c| {
            let at = distinct.iter().position(|d| *d == proven_as(c));
            let mut r = reports[at.expect("every case has its distinct one")].clone();
            r.case = *c;
            r
        })
        .collect())
}
