//! The candidates a synthesis makes, each certified on all 16 modes, and
//! the one to ship.

use super::free::synthesize_free;
use super::options::{spectral_norm, Method, SynthesisOptions};
use super::plant::{to_module_gain, Plant};
use super::weighted::synthesize_weighted;
use crate::certify::{certify_all, CertifyOptions, Loop, ModuleCertificate};
use crate::lmi::{Backend, LmiError};
use crate::polytope::dynamic;
use crate::quadratic::max_decay_rate;
use maglev_control::{seed001, FaultMode, ModuleGain};
use maglev_model::module::ModuleModel;
use nalgebra::DMatrix;
use serde::Serialize;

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
