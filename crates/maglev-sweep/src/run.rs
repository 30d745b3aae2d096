//! Running the cases on the rapier simulation, each compared with the
//! analyses; in parallel, with [`Hooks`] for progress, per-case trace
//! recorders and a stop flag.

use crate::agreement::{agreement, outcome_of, SimOutcome};
use crate::analyses::{Analyses, LoneModules};
use crate::cases::{case_setup, Case};
use crate::monte_carlo::perturb;
use crate::names::{label, module_name, slug};
use crate::place::PairPlace;
use crate::report::CaseResult;
use crate::spec::SweepSpec;
use crate::vehicle;
use crate::watch::CaseWatch;
use maglev_model::units::{Current, Voltage};
use maglev_sim::recorder::{Recorder, Tee};
use maglev_sim::summary::Outcome;
use maglev_sim::{RunControl, Setup, SimError, Simulation};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// What a caller of [`run_cases`] sees of the cases while they run.
#[derive(Default)]
pub struct Hooks<'a> {
    /// Called once per finished case (e.g. to advance a progress bar).
    pub done: Option<&'a (dyn Fn(&CaseResult) + Sync)>,
    /// A recorder for the traces of a case, given the case and its
    /// [`slug`] (e.g. a Rerun run logged under that prefix). It only
    /// watches: the results are the same with or without it.
    pub recorder: Option<&'a RecorderFor<'a>>,
    /// Set (e.g. by Ctrl-C) to stop: running cases end where they are, the
    /// others do not start, and [`run_cases`] returns
    /// [`SweepError::Interrupted`].
    pub stop: Option<&'a AtomicBool>,
}

/// Makes the trace recorder of one case, given the case and its [`slug`].
pub type RecorderFor<'a> = dyn Fn(&Case, &str) -> Box<dyn Recorder> + Sync + 'a;

/// Runs one case and compares it with the analyses; `traces`, if given,
/// records the run as well. `None` when `stop` was set during the run.
pub fn run_case(
    setup: Setup,
    case: &Case,
    label: String,
    spec: &SweepSpec,
    analyses: Option<&Analyses>,
    traces: Option<&mut dyn Recorder>,
    stop: Option<&AtomicBool>,
) -> Result<Option<CaseResult>, SimError> {
    let nominal = setup.vehicle.nominal_gap;
    let dc_voltage = setup.vehicle.dc_voltage;
    let place = PairPlace::of(&setup, &case.fault);
    let vehicle = vehicle::analyse(&setup, &case.fault);
    let vehicle_proof = analyses
        .filter(|a| a.vehicle && case.sample == 0)
        .and_then(|_| vehicle::prove(&setup, &case.fault));
    let mut watch = CaseWatch::new(spec.fault_time, nominal);
    let mut sim = Simulation::new(setup)?;
    let mut tee = Tee::new();
    tee.push(&mut watch);
    if let Some(traces) = traces {
        tee.push(traces);
    }
    let control = RunControl {
        stop,
        progress: None,
    };
    let (outcome, summary) = match sim.run(&mut tee, control) {
        Ok(s) if s.outcome == Outcome::Interrupted => return Ok(None),
        Ok(s) => (
            outcome_of(&s.points.iter().map(|p| p.verdict).collect::<Vec<_>>()),
            s,
        ),
        Err(err) => match err.summary() {
            Some(s) => (SimOutcome::Diverged, s.clone()),
            None => return Err(err),
        },
    };
    drop(tee);
    let lone = LoneModules::of(&case.fault, analyses);
    let (linear_stable, certified) = (lone.stable, lone.certified);
    let proven = vehicle_proof.or_else(|| {
        analyses
            .and_then(|a| a.proof_of(case, dc_voltage))
            .map(|p| p.verdict.clone())
    });
    let disagreement = agreement(
        vehicle.map(|v| v.stable).or(linear_stable),
        certified,
        proven.as_ref(),
        outcome,
    );
    Ok(Some(CaseResult {
        case: *case,
        label,
        place,
        dc_voltage,
        linear_stable,
        vehicle,
        max_re: lone.max_re,
        certified,
        certificate_margin: lone.margin,
        decay_rate: lone.decay_rate,
        proof: proven.as_ref().map(|p| p.tag().to_owned()),
        proof_reason: proven.as_ref().map(|p| p.reason().to_owned()),
        outcome,
        max_gap_deviation_mm: watch.max_deviation().mm(),
        max_current: summary
            .points
            .iter()
            .map(|p| p.max_current)
            .fold(Current::ZERO, Current::max),
        max_voltage: summary
            .points
            .iter()
            .map(|p| p.max_voltage)
            .fold(Voltage::ZERO, Voltage::max),
        settle_time: (outcome == SimOutcome::Levitated)
            .then(|| watch.settle_time())
            .flatten(),
        contact_time: watch.first_contact.map(|t| t - spec.fault_time),
        agree: disagreement.is_none(),
        disagreement,
    }))
}

/// Runs `cases` in parallel on the current rayon pool, each on its own
/// (perturbed) copy of `base`, calling the [`Hooks`]. The results come back
/// in the order of `cases`.
pub fn run_cases(
    base: &Setup,
    cases: &[Case],
    spec: &SweepSpec,
    analyses: Option<&Analyses>,
    hooks: &Hooks,
) -> Result<Vec<CaseResult>, SweepError> {
    let modules = base.vehicle.carriers.len();
    let names = |m: usize| module_name(base, m);
    let stopped = || hooks.stop.is_some_and(|s| s.load(Ordering::Relaxed));
    let results: Vec<Option<CaseResult>> = cases
        .par_iter()
        .map(|case| {
            if stopped() {
                return Ok(None);
            }
            let mut setup = case_setup(base, case, spec);
            perturb(&mut setup, &spec.spread, spec.seed, case.sample);
            let label = label(case, modules, &names);
            let mut traces = hooks
                .recorder
                .map(|make| make(case, &slug(case, modules, &names)));
            // (Shortens the boxed recorder's lifetime to this call.)
            let traces = traces.as_mut().map(|t| &mut **t as &mut dyn Recorder);
            let result = run_case(
                setup,
                case,
                label.clone(),
                spec,
                analyses,
                traces,
                hooks.stop,
            )
            .map_err(|source| CaseError {
                index: case.index,
                label,
                source: Box::new(source),
            })?;
            if let (Some(done), Some(result)) = (hooks.done, &result) {
                done(result);
            }
            Ok(result)
        })
        .collect::<Result<_, CaseError>>()?;
    let total = results.len();
    let finished: Vec<CaseResult> = results.into_iter().flatten().collect();
    if finished.len() < total {
        return Err(SweepError::Interrupted {
            finished: finished.len(),
            total,
        });
    }
    Ok(finished)
}

/// Why a sweep ended without a result for every case.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error("interrupted: {finished} of {total} cases finished")]
    Interrupted { finished: usize, total: usize },
}

/// A case whose simulation could not even start.
#[derive(Debug, thiserror::Error)]
#[error("case {index} ({label})")]
pub struct CaseError {
    pub index: usize,
    pub label: String,
    #[source]
    pub source: Box<SimError>,
}
