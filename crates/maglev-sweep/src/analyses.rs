//! The linear and conic analyses of the base gain (once per sweep), the
//! proofs of the mode cases, and what of them each case is compared with.

use crate::cases::Case;
use crate::fault::Fault;
use crate::monte_carlo::realized_spread;
use crate::names::case_slug;
use crate::spec::SweepSpec;
use maglev_control::{linear, seed001, FaultMode, ModuleGain};
use maglev_model::module::ModuleModel;
use maglev_model::units::Voltage;
use maglev_robust::certify::{certify_all, Certificate, CertifyOptions, Loop, ModuleCertificate};
use maglev_robust::mode_view::{self, ModeFigure, ModeView};
use maglev_robust::proof::reach::ReachOptions;
use maglev_robust::proof::{self, ProofCase, ProofError, ProofOptions, ProofReport};
use maglev_sim::control::LawSpec;
use maglev_sim::Setup;
use rayon::prelude::*;

/// The linear and conic analyses of the base gain, once per sweep.
#[derive(Debug, Clone)]
pub struct Analyses {
    pub verdicts: Vec<linear::ModeVerdict>,
    pub certificates: ModuleCertificate,
    /// Proofs about the nonlinear, voltage-limited module after each
    /// (mode, kind, U_dc) of the sweep's mode cases, when asked for
    /// ([`Analyses::prove`]).
    pub proofs: Vec<ProofReport>,
    /// Whether the proofs cover the parameter spread (then they hold for
    /// every Monte Carlo sample, not only the nominal plant).
    pub robust: bool,
    /// Whether the vehicle cases are proven too, each about the coupled
    /// vehicle ([`crate::vehicle::prove`], nominal plant only).
    pub vehicle: bool,
}

/// The loop of `setup`'s module under the weighted law, the one the module
/// analyses cover; `None` for other laws and for a vehicle.
pub fn module_loop(setup: &Setup) -> Option<Loop<'_>> {
    let (LawSpec::Weighted { gain, alpha }, Some(model)) = (&setup.law, &setup.module_model) else {
        return None;
    };
    Some(Loop {
        model,
        gain,
        alpha: *alpha,
    })
}

impl Analyses {
    /// Eigenvalues and certificates of all 16 modes for the weighted law of
    /// `setup`; `None` for laws the module analyses do not cover.
    pub fn of(setup: &Setup) -> Result<Option<Self>, Box<dyn std::error::Error + Send + Sync>> {
        let Some(lp) = module_loop(setup) else {
            return Ok(None);
        };
        Ok(Some(Self::for_gain(lp.model, lp.gain, lp.alpha)?))
    }

    pub fn for_gain(
        model: &ModuleModel,
        gain: &ModuleGain,
        alpha: f64,
    ) -> Result<Self, Box<dyn std::error::Error + Send + Sync>> {
        let (a, b) = model.linearize(&model.nominal_point());
        let verdicts = linear::mode_table(&a, &b, &seed001::delta_a(), alpha, gain);
        let lp = Loop { model, gain, alpha };
        let certificates = certify_all(lp, &CertifyOptions::seed(model))?;
        Ok(Self {
            verdicts,
            certificates,
            proofs: Vec::new(),
            robust: false,
            vehicle: false,
        })
    }

    /// Proves every (mode, kind, U_dc) among the mode cases of `cases` (in
    /// parallel on the current rayon pool); cases that do not set their own
    /// voltage take the base scenario's. A proof with a nonzero
    /// `opts.spread` covers every plant in it, so it then stands for every
    /// sample of its case (give the [`realized_spread`] of the sweep, as
    /// [`Proving::options`] does).
    pub fn prove(
        &mut self,
        setup: &Setup,
        cases: &[Case],
        opts: &ProofOptions,
    ) -> Result<(), ProofError> {
        let Some(lp) = module_loop(setup) else {
            return Ok(());
        };
        let mut wanted: Vec<ProofCase> = Vec::new();
        self.robust = !opts.spread.is_zero();
        self.vehicle = setup.vehicle.carriers.len() > 1;
        for c in cases {
            if let Fault::Mode { mode, kind, .. } = c.fault {
                let pc = ProofCase {
                    mode,
                    kind,
                    dc_voltage: c.dc_voltage.unwrap_or(setup.vehicle.dc_voltage),
                };
                if !wanted.contains(&pc) {
                    wanted.push(pc);
                }
            }
        }
        // The transient is enclosed for the chopper the scenario has.
        let mut opts = opts.clone();
        opts.reach = opts
            .reach
            .map(|r| r.protected_by(&setup.vehicle.protection));
        self.proofs = wanted
            .par_iter()
            .map(|pc| proof::prove(lp.model, lp.gain, lp.alpha, pc, &opts))
            .collect::<Result<_, _>>()?;
        Ok(())
    }

    /// The proof of a mode case, if one was made and covers its plant.
    pub fn proof_of(&self, case: &Case, dc_voltage: Voltage) -> Option<&ProofReport> {
        let Fault::Mode { mode, kind, .. } = case.fault else {
            return None;
        };
        (case.sample == 0 || self.robust)
            .then(|| {
                self.proofs.iter().find(|p| {
                    p.case.mode == mode && p.case.kind == kind && p.case.dc_voltage == dc_voltage
                })
            })
            .flatten()
    }

    /// The analyses of the modes `cases` sweep as a viewer shows them
    /// ([`mode_view`]), each with the slug of its mode's first nominal case
    /// (the subtree of that case's traces), and the figures across them;
    /// `None` when no mode is swept or `base`'s law is not the module's
    /// weighted one.
    pub fn views(&self, base: &Setup, cases: &[Case]) -> Option<SweptViews> {
        let lp = module_loop(base)?;
        let slug_of = |mode: FaultMode| {
            cases
                .iter()
                .find(|c| {
                    c.sample == 0 && matches!(c.fault, Fault::Mode { mode: m, .. } if m == mode)
                })
                .map(|c| case_slug(base, c))
        };
        let swept: Vec<_> = self
            .certificates
            .modes
            .iter()
            .filter(|m| slug_of(m.mode()).is_some())
            .cloned()
            .collect();
        if swept.is_empty() {
            return None;
        }
        let modes = mode_view::views(&lp, &seed001::delta_a(), &swept)
            .into_iter()
            .map(|v| (slug_of(v.mode).unwrap_or_default(), v))
            .collect();
        Some(SweptViews {
            modes,
            figures: mode_view::figures(&swept),
        })
    }
}

/// The swept modes' analyses as a viewer shows them ([`Analyses::views`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SweptViews {
    /// Each mode's view, with the slug of its first nominal case.
    pub modes: Vec<(String, ModeView)>,
    /// The figures across the swept modes.
    pub figures: Vec<ModeFigure>,
}

/// How a sweep proves its mode cases about the nonlinear, voltage-limited
/// module, when it does (`Option<Proving>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Proving {
    /// One proof per case over the parameter spread that encloses every
    /// Monte Carlo sample drawn, so that it stands for every sample.
    pub robust: bool,
    /// Where no certificate holds the state at the fault, enclose the fault
    /// transient by validated integration (for the scenario's chopper
    /// protection, [`Analyses::prove`]).
    pub transient: bool,
}

impl Proving {
    /// The options of the proofs of the sweep of `spec`.
    pub fn options(&self, spec: &SweepSpec) -> ProofOptions {
        let mut opts = ProofOptions::default();
        if self.robust {
            opts.spread = realized_spread(&spec.spread, spec.seed, spec.monte_carlo);
        }
        if self.transient {
            opts.reach = Some(ReachOptions::default());
        }
        opts
    }
}

/// The lone-module analyses of the mode(s) a fault leaves: stable and
/// certified when every module it touches is, with the worst figures.
#[derive(Default)]
pub(crate) struct LoneModules {
    pub(crate) stable: Option<bool>,
    pub(crate) max_re: Option<f64>,
    pub(crate) certified: Option<bool>,
    pub(crate) margin: Option<f64>,
    pub(crate) decay_rate: Option<f64>,
}

impl LoneModules {
    pub(crate) fn of(fault: &Fault, analyses: Option<&Analyses>) -> Self {
        let modes = fault.modes();
        let Some(a) = analyses.filter(|_| !modes.is_empty()) else {
            return Self::default();
        };
        let verdicts: Vec<_> = modes
            .iter()
            .map(|(_, m)| &a.verdicts[m.index() as usize])
            .collect();
        let certs: Vec<_> = modes
            .iter()
            .map(|(_, m)| &a.certificates.modes[m.index() as usize])
            .collect();
        let figures: Option<Vec<_>> = certs.iter().map(|c| c.polytope.certificate()).collect();
        let worst = |f: &dyn Fn(&Certificate) -> f64| {
            figures
                .as_ref()
                .map(|fs| fs.iter().map(|c| f(c)).fold(f64::INFINITY, f64::min))
        };
        Self {
            stable: Some(verdicts.iter().all(|v| v.stable)),
            max_re: Some(
                verdicts
                    .iter()
                    .map(|v| v.max_re_nominal)
                    .fold(f64::NEG_INFINITY, f64::max),
            ),
            certified: Some(certs.iter().all(|c| c.certified())),
            margin: worst(&|c| c.margin),
            decay_rate: worst(&|c| c.decay_rate),
        }
    }
}
