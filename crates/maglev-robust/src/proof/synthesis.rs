//! Gains for the proof: what any state feedback can certify after a fault
//! ([`relax`]), and the gain of seed 001's weighted structure that the
//! proof certifies best ([`search`]).
//!
//! **The relaxation.** A certificate of [`super::prove`] is an LMI in
//! `(Q, Z, μ)` for a fixed gain `K`; with `Y = K Q` free it is an LMI in
//! `(Q, Y, Z, μ)` — Hu–Lin's synthesis condition — posed here on an
//! enclosure whose chopper voltage may be anything in `±U_dc`
//! ([`super::enclosure::Voltages::AnyGain`]), so it holds for every gain
//! whose post-fault equilibrium is the same (for the weighted laws of the
//! seed's bias, the equilibrium moves by micrometres with the gain). Its
//! optimum `t` bounds, from below, the level `√V` at which the fault
//! transient can be certified on that box by any feedback at all: when it is
//! at least 1 on every box tried, no gain of any structure — seed 001's
//! weighted one included — has such a certificate there. With a failed
//! lift (`Φ > 0`) the transient bound is `β0 + Φ β_w`; the split of the
//! objective between the two is covered by intervals `[a_i, a_{i+1}]`,
//! each posed with the weights `(a_{i+1}, 1 − a_i)` that bound every split
//! inside it from below, so the minimum over the intervals is a lower
//! bound for every split (up to the solver's tolerance).
//!
//! **The search.** Seed 001's law drives both magnets of an end alike from
//! lever-arm-weighted gap and rate errors, with one current gain per magnet.
//! That structure is kept and its three column groups (gaps, rates,
//! currents) are scaled; a pattern search over the log-scales maximizes the
//! cases [`super::prove`] proves levitated, then minimizes the product of
//! the factors by which the others' fault states lie outside their
//! certified sets. Every candidate is judged by the proof itself, so
//! whatever the search returns is proven where it says so.

use super::case::ProofCase;
use super::enclosure::Voltages;
use super::lmi::{pose as pose_lmi, Feedback, LmiData};
use super::options::ProofOptions;
use super::pose::{pose, targets, Enclosed, Posing};
use super::prove::prove;
use super::report::{ProofError, ProofReport};
use super::transient;
use super::verdict::Verdict;
use crate::lmi::{Backend, SolveOptions};
use maglev_control::ModuleGain;
use maglev_model::module::ModuleModel;
use rayon::prelude::*;
use serde::Serialize;

/// Splits of the transient bound between the fault state and the failed
/// lift covered by the relaxation: `[i/8, (i+1)/8]`.
const SPLIT_INTERVALS: usize = 8;

/// The relaxation covers every gain whose command on its certified
/// ellipsoid stays within this many times the chopper's room `ū` (K' on a
/// box that holds a coil break's fault state asks for about 6 ×).
pub const COMMAND_BOUND: f64 = 20.0;

/// What the free-gain LMI says on one box at one decay rate.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Bound {
    /// Solved: no gain certifies the fault transient below this level `√V`
    /// on the box (up to the solver's tolerance).
    Level(f64),
    /// The solver reports the LMIs infeasible: no gain within
    /// [`COMMAND_BOUND`] has any contractive quadratic certificate on the box,
    /// whatever the fault state.
    Infeasible,
    /// Neither (the solver's status): the relaxation says nothing here.
    Unsettled(String),
}

impl Bound {
    /// The relaxation rules out every gain here.
    pub fn excludes(&self) -> bool {
        match self {
            Bound::Level(l) => *l >= 1.0,
            Bound::Infeasible => true,
            Bound::Unsettled(_) => false,
        }
    }

    /// The lower of two bounds on what a gain can do; unsettled loses to
    /// any settled one it is compared with only when that one is lower.
    fn min(self, other: Bound) -> Bound {
        match (&self, &other) {
            (Bound::Level(a), Bound::Level(b)) => Bound::Level(a.min(*b)),
            (Bound::Level(_), _) => self,
            (_, Bound::Level(_)) => other,
            (Bound::Unsettled(_), _) => self,
            (_, Bound::Unsettled(_)) => other,
            _ => Bound::Infeasible,
        }
    }
}

/// One box and decay rate of a relaxation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Attempt {
    pub box_scale: f64,
    pub decay_rate: f64,
    pub bound: Bound,
}

/// What the relaxation says about one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Relaxation {
    pub case: ProofCase,
    /// Every box and decay rate tried (empty when the case was decided
    /// without a certificate).
    pub attempts: Vec<Attempt>,
    /// The proof's verdict when the case needs no certificate (proven lost,
    /// or outside what a proof covers).
    pub decided: Option<Verdict>,
}

impl Relaxation {
    /// Every box tried rules out every gain (and at least one was tried).
    pub fn excludes_every_gain(&self) -> bool {
        !self.attempts.is_empty() && self.attempts.iter().all(|a| a.bound.excludes())
    }

    /// The lowest level any attempt allows (`None`: none was solved).
    pub fn lowest_level(&self) -> Option<f64> {
        self.attempts
            .iter()
            .filter_map(|a| match a.bound {
                Bound::Level(l) => Some(l),
                _ => None,
            })
            .reduce(f64::min)
    }
}

/// The relaxation of one case on the fitted boxes of `opts`; `gain` fixes
/// the post-fault equilibrium the boxes are centred on.
pub fn relax(
    model: &ModuleModel,
    gain: &ModuleGain,
    alpha: f64,
    case: &ProofCase,
    opts: &ProofOptions,
) -> Result<Relaxation, ProofError> {
    let mut out = Relaxation {
        case: *case,
        attempts: Vec::new(),
        decided: None,
    };
    let posed = match pose(model, gain, alpha, case, &opts.spread)? {
        Posing::Decided(v) => {
            out.decided = Some(v);
            return Ok(out);
        }
        Posing::Posed(p) => p,
    };
    let lift = posed.lift();
    for &scale in &opts.box_scales {
        let Ok(Enclosed {
            sys,
            fault_state: e0,
            window,
            ..
        }) = posed.enclosed(
            model,
            opts,
            case.dc_voltage.v(),
            (scale, true),
            Voltages::AnyGain,
        )
        else {
            continue;
        };
        for &lambda in &opts.decay_rates {
            let phi = transient::phi_bound(window, lambda);
            let bound = if phi > 0.0 {
                (0..SPLIT_INTERVALS)
                    .map(|i| {
                        let (lo, hi) = (
                            i as f64 / SPLIT_INTERVALS as f64,
                            (i + 1) as f64 / SPLIT_INTERVALS as f64,
                        );
                        let mut tg = targets(&e0, &sys, &lift, hi, lambda, phi);
                        // The lift vectors carry (1 − lo)/Φ, not (1 − hi)/Φ.
                        for v in tg.vectors.iter_mut().skip(2) {
                            v.1 = (1.0 - lo) / phi;
                        }
                        bound_of(&sys, lambda, &tg, opts)
                    })
                    .reduce(Bound::min)
                    .expect("at least one split interval")
            } else {
                let tg = targets(&e0, &sys, &lift, 1.0, lambda, 0.0);
                bound_of(&sys, lambda, &tg, opts)
            };
            out.attempts.push(Attempt {
                box_scale: scale,
                decay_rate: lambda,
                bound,
            });
        }
    }
    Ok(out)
}

/// The free-gain LMI on `sys` with the objective `targets`.
fn bound_of(
    sys: &super::enclosure::UncertainSystem,
    lambda: f64,
    targets: &super::lmi::Targets,
    opts: &ProofOptions,
) -> Bound {
    let max_command = COMMAND_BOUND * sys.u_room.iter().fold(0.0, |a: f64, &u| a.max(u));
    let data = LmiData::new(sys, lambda, targets);
    // The level bounds every gain only at the optimum (a gap closed by the
    // primal iterate too): clarabel's homogeneous embedding closes it where
    // the structured method's primal iterate loses its last digits (it then
    // stops at a NumericalError with the dual optimal), so the relaxation
    // stays on clarabel.
    let solver = SolveOptions {
        backend: match opts.solver.backend {
            Backend::Structured => Backend::Clarabel,
            other => other,
        },
        ..opts.solver
    };
    match pose_lmi(&data, solver, Feedback::Free { max_command }) {
        Ok(p) if p.status == "Solved" && p.t.is_finite() && p.t >= 0.0 => Bound::Level(p.t.sqrt()),
        Ok(p) if p.status.contains("PrimalInfeasible") => Bound::Infeasible,
        Ok(p) => Bound::Unsettled(p.status),
        Err(e) => Bound::Unsettled(e.to_string()),
    }
}

/// Scales of seed 001's weighted gain, per column group.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GainScales {
    /// The gap columns (both ends' weighted gap errors).
    pub gap: f64,
    /// The gap-rate columns.
    pub rate: f64,
    /// The current columns.
    pub current: f64,
}

impl GainScales {
    pub const ONE: Self = Self {
        gap: 1.0,
        rate: 1.0,
        current: 1.0,
    };

    /// `base` with its column groups scaled; the weighted structure (equal
    /// rows per end, one current gain per magnet) is kept.
    pub fn apply(&self, base: &ModuleGain) -> ModuleGain {
        let mut k = *base;
        for j in 0..4 {
            for l in 0..8 {
                k[(j, l)] *= match l {
                    0 | 1 => self.gap,
                    2 | 3 => self.rate,
                    _ => self.current,
                };
            }
        }
        k
    }

    fn step(self, axis: usize, factor: f64) -> Self {
        let mut s = self;
        match axis {
            0 => s.gap *= factor,
            1 => s.rate *= factor,
            _ => s.current *= factor,
        }
        s
    }
}

/// One gain the search judged, with the proof of every case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Judged {
    pub scales: GainScales,
    /// Cases proven levitated.
    pub proven: usize,
    /// Product of `min(bound, CAP)` over the cases not proven levitated
    /// (in log: the search's second criterion); the bound is the lower of
    /// the factor by which the fault state lies outside the best certified
    /// set and, with the validated transient, the best level its enclosure
    /// reached.
    pub log_factor: f64,
    pub reports: Vec<ProofReport>,
}

/// Factors above this count as this much (an uncertified set, or a case
/// the gain loses, must not dominate the sum of logs).
const FACTOR_CAP: f64 = 1e3;

impl Judged {
    fn better_than(&self, other: &Judged) -> bool {
        (self.proven, -self.log_factor) > (other.proven, -other.log_factor)
    }
}

/// The search's result: the starting gain, the best gain and every gain
/// judged, in order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Search {
    pub start: Judged,
    pub best: Judged,
    pub history: Vec<GainScales>,
}

/// Proves every case for `base` scaled by `scales`.
pub fn judge(
    model: &ModuleModel,
    base: &ModuleGain,
    alpha: f64,
    scales: GainScales,
    cases: &[ProofCase],
    opts: &ProofOptions,
) -> Result<Judged, ProofError> {
    let gain = scales.apply(base);
    let reports: Vec<ProofReport> = cases
        .par_iter()
        .map(|c| prove(model, &gain, alpha, c, opts))
        .collect::<Result<_, _>>()?;
    let proven = reports.iter().filter(|r| r.verdict.is_levitated()).count();
    let log_factor = reports
        .iter()
        .filter(|r| !r.verdict.is_levitated())
        .map(|r| {
            let b = r
                .check
                .as_ref()
                .filter(|c| c.set_certified())
                .map_or(FACTOR_CAP, |c| c.bound);
            // With the validated transient, how close its enclosure came
            // to a certified set counts too.
            let b = r.reach.as_ref().map_or(b, |t| b.min(t.best_level));
            b.clamp(1.0, FACTOR_CAP).ln()
        })
        .sum();
    Ok(Judged {
        scales,
        proven,
        log_factor,
        reports,
    })
}

/// Pattern search over the log-scales from `GainScales::ONE`: each round
/// tries every axis up and down by `factor`, moves to the best improvement,
/// and halves the log-step when none improves; stops after `evaluations`
/// gains or when the step falls below 5 %. A gain whose healthy loop has no
/// equilibrium is skipped.
pub fn search(
    model: &ModuleModel,
    base: &ModuleGain,
    alpha: f64,
    cases: &[ProofCase],
    opts: &ProofOptions,
    factor: f64,
    evaluations: usize,
) -> Result<Search, ProofError> {
    let start = judge(model, base, alpha, GainScales::ONE, cases, opts)?;
    let mut best = start.clone();
    let mut history = vec![GainScales::ONE];
    let mut f = factor;
    while f > 1.05 && history.len() < evaluations {
        let mut moved = false;
        for axis in 0..3 {
            for dir in [f, 1.0 / f] {
                if history.len() >= evaluations {
                    break;
                }
                let s = best.scales.step(axis, dir);
                history.push(s);
                let Ok(j) = judge(model, base, alpha, s, cases, opts) else {
                    continue;
                };
                if j.better_than(&best) {
                    best = j;
                    moved = true;
                }
            }
        }
        if !moved {
            f = f.sqrt();
        }
    }
    Ok(Search {
        start,
        best,
        history,
    })
}
