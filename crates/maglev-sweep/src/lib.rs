//! maglev-sweep: fault sweeps of a base scenario.
//!
//! It owns which cases a sweep expands to ([`cases`]: the 16 modes of a
//! module, every single magnet and chopper fault of a vehicle, Monte Carlo
//! samples of the plant; every pair of magnet channels, summarized by
//! [`pairs`]), how they are split into shards ([`Shard`]) and
//! joined again ([`merge()`], which names the shards a resubmission must
//! rerun), how a shard's progress is logged on a scheduler ([`progress`]),
//! how each case is run on the rapier simulation
//! ([`run_case`], in parallel by [`run_cases`], with [`Hooks`] for progress
//! and per-case trace recorders), and how the three analyses
//! (eigenvalues, conic certificate, simulation) are compared ([`agreement`]);
//! a vehicle case's eigenvalues are the coupled vehicle's own ([`vehicle`]).
//!
//! Results depend only on the case, never on the thread or the shard that
//! ran it, so a sharded sweep merged is the unsharded sweep, byte for byte.
//!
//! ```no_run
//! use maglev_sweep::{cases, run_cases, Analyses, Hooks, Spread, SweepSpec};
//! use maglev_control::{chopper::FaultKind, FaultMode};
//! use maglev_sim::{setup::Setup, vehicle::CarModel};
//! let base = Setup::module(&maglev_model::ModuleParams::cms3(), CarModel::Body);
//! let spec = SweepSpec::modes_of(0, FaultKind::SwitchOpen, 0.1);
//! let all = cases(&spec, 1, 4);
//! let analyses = Analyses::of(&base).unwrap();
//! let results = run_cases(&base, &all, &spec, analyses.as_ref(), &Hooks::default()).unwrap();
//! assert_eq!(results.iter().filter(|r| r.agree).count(), 16);
//! ```

use maglev_control::chopper::FaultKind;
use maglev_control::{linear, seed001, FaultMode, ModuleGain};
use maglev_model::module::ModuleModel;
use maglev_model::rng::SplitMix64;
use maglev_robust::certify::{certify_all, Certificate, CertifyOptions, Loop, ModuleCertificate};
use maglev_robust::proof::{self, ProofCase, ProofError, ProofOptions, ProofReport};
use maglev_sim::control::LawSpec;
use maglev_sim::fault::ScheduledFault;
use maglev_sim::recorder::{Event, EventKind, Layout, Recorder, RecorderError, Sample, Tee};
use maglev_sim::summary::{Outcome, Verdict};
use maglev_sim::{RunControl, Setup, SimError, Simulation};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};

pub mod merge;
pub mod pairs;
pub mod progress;
pub mod vehicle;

pub use merge::{merge, MergeError, ShardRun};

/// One shard of a sweep: cases whose index `% count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 0-based, as Slurm's `SLURM_ARRAY_TASK_ID` (with `--array=0-N`) and
    /// Kubernetes' `JOB_COMPLETION_INDEX` give it.
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub fn owns(&self, case: usize) -> bool {
        case % self.count == self.index
    }
}

impl FromStr for Shard {
    type Err = String;
    /// `K/N` with `0 ≤ K < N`.
    fn from_str(s: &str) -> Result<Self, String> {
        let err = || format!("--shard: `{s}` is not K/N with 0 <= K < N (e.g. 0/4)");
        let (k, n) = s.split_once('/').ok_or_else(err)?;
        let (index, count): (usize, usize) = (
            k.trim().parse().map_err(|_| err())?,
            n.trim().parse().map_err(|_| err())?,
        );
        if count == 0 || index >= count {
            return Err(err());
        }
        Ok(Self { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What fails in a case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "fault", rename_all = "snake_case")]
pub enum Fault {
    /// An actuator-failure mode of one module: `kind` at each of its
    /// failed actuators.
    Mode {
        module: usize,
        mode: FaultMode,
        kind: FaultKind,
    },
    /// One fault of one magnet channel.
    Channel {
        module: usize,
        /// 1-based magnet within the module.
        magnet: usize,
        kind: FaultKind,
    },
    /// The same fault of two magnet channels at once (`module`/`magnet`
    /// before `other_module`/`other_magnet` in channel order).
    Pair {
        module: usize,
        magnet: usize,
        other_module: usize,
        other_magnet: usize,
        kind: FaultKind,
    },
}

impl Fault {
    /// The fault kind: a mode's failed actuators', or the channel's.
    pub fn kind(&self) -> FaultKind {
        match *self {
            Fault::Mode { kind, .. } | Fault::Channel { kind, .. } | Fault::Pair { kind, .. } => {
                kind
            }
        }
    }

    /// How labels and slugs name a mode's kind: not at all for the seed's
    /// [`FaultKind::SwitchOpen`], the default.
    fn mode_kind_name(kind: FaultKind) -> Option<&'static str> {
        (kind != FaultKind::SwitchOpen).then(|| kind.name())
    }

    /// The actuator-failure mode the linear analyses see, if the fault is an
    /// actuator loss ([`FaultKind::disables_actuator`]).
    pub fn mode(&self) -> Option<(usize, FaultMode)> {
        match *self {
            Fault::Mode { module, mode, kind } if kind.disables_actuator() => Some((module, mode)),
            Fault::Channel {
                module,
                magnet,
                kind,
            } if kind.disables_actuator() => FaultMode::from_failed(&[magnet]).map(|m| (module, m)),
            Fault::Pair { kind, .. } if kind.disables_actuator() => match self.pair_channels()? {
                [(m, a), (n, b)] if m == n => FaultMode::from_failed(&[a, b]).map(|mode| (m, mode)),
                _ => None,
            },
            _ => None,
        }
    }

    /// The (module, 1-based magnet) of the two channels of a
    /// [`Fault::Pair`], in channel order; `None` for other faults.
    pub fn pair_channels(&self) -> Option<[(usize, usize); 2]> {
        match *self {
            Fault::Pair {
                module,
                magnet,
                other_module,
                other_magnet,
                ..
            } => Some([(module, magnet), (other_module, other_magnet)]),
            _ => None,
        }
    }

    /// Every failed channel as (module, 1-based magnet), in channel order:
    /// a mode's failed magnets, the channel, or the pair's two.
    pub fn channels(&self) -> Vec<(usize, usize)> {
        match *self {
            Fault::Mode { module, mode, .. } => mode.failed().map(|j| (module, j)).collect(),
            Fault::Channel { module, magnet, .. } => vec![(module, magnet)],
            Fault::Pair { .. } => self.pair_channels().map_or(Vec::new(), |c| c.to_vec()),
        }
    }

    /// The actuator-failure mode of each module the fault leaves failed, as
    /// the lone-module analyses see them: one for a mode, a channel or a
    /// pair within one module, two for a pair across modules; none for
    /// kinds they do not model.
    pub fn modes(&self) -> Vec<(usize, FaultMode)> {
        match self.pair_channels() {
            Some(channels @ [(m, _), (n, _)]) if m != n && self.kind().disables_actuator() => {
                channels
                    .iter()
                    .filter_map(|&(m, k)| FaultMode::from_failed(&[k]).map(|mode| (m, mode)))
                    .collect()
            }
            _ => self.mode().into_iter().collect(),
        }
    }
}

/// Which cases a sweep runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// Module whose 16 modes are swept, when any.
    pub modes_of: Option<usize>,
    /// Only these modes (default all 16).
    pub modes: Vec<FaultMode>,
    /// Every single magnet failure (open coil) of every module.
    pub single_magnet: bool,
    /// Every single chopper fault kind on every channel.
    pub single_chopper: bool,
    /// Every pair of magnet channels failing together, under each kind.
    pub pair_kinds: Vec<FaultKind>,
    /// The fault kinds a mode's failed actuators get, one case each.
    pub mode_kinds: Vec<FaultKind>,
    /// DC-link voltages (V), one case each; empty: the scenario's.
    pub dc_voltages: Vec<f64>,
    /// When the faults strike (s).
    pub fault_time: f64,
    /// Monte Carlo samples per fault case beyond the nominal one.
    pub monte_carlo: usize,
    pub seed: u64,
    /// Relative standard deviation of the Monte Carlo spread.
    pub spread: Spread,
}

impl SweepSpec {
    /// All 16 modes of module `module`, nominal plant only.
    pub fn modes_of(module: usize, mode_kind: FaultKind, fault_time: f64) -> Self {
        Self {
            modes_of: Some(module),
            modes: FaultMode::all().collect(),
            single_magnet: false,
            single_chopper: false,
            pair_kinds: Vec::new(),
            mode_kinds: vec![mode_kind],
            dc_voltages: Vec::new(),
            fault_time,
            monte_carlo: 0,
            seed: 1,
            spread: Spread::NONE,
        }
    }
}

/// Relative standard deviations of the Monte Carlo parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Magnet force constant `C` (all magnets of a sample alike).
    pub magnet: f64,
    /// Beam masses.
    pub beam_mass: f64,
    /// Car-body mass and the loads and spring preloads it puts on the beams.
    pub car_mass: f64,
}

impl Spread {
    pub const NONE: Spread = Spread {
        magnet: 0.0,
        beam_mass: 0.0,
        car_mass: 0.0,
    };
}

/// The chopper fault kinds a single-chopper sweep applies.
pub const CHOPPER_KINDS: [FaultKind; 5] = FaultKind::CHOPPER;

/// One case of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Case {
    pub index: usize,
    #[serde(flatten)]
    pub fault: Fault,
    /// DC-link voltage (V) the case sets (`--udc`); `None`: the scenario's.
    /// Named apart from [`CaseResult::dc_voltage`] (the voltage the case ran
    /// at), which sits beside it in a report: one key for both was a
    /// duplicate that no report reader accepts.
    #[serde(
        default,
        rename = "dc_voltage_override",
        skip_serializing_if = "Option::is_none"
    )]
    pub dc_voltage: Option<f64>,
    /// Monte Carlo sample; 0 is the nominal plant.
    pub sample: usize,
}

/// The cases of `spec` on a vehicle of `modules` modules of `magnets` each.
pub fn cases(spec: &SweepSpec, modules: usize, magnets: usize) -> Vec<Case> {
    let mut faults = Vec::new();
    if let Some(module) = spec.modes_of {
        for &kind in &spec.mode_kinds {
            faults.extend(
                spec.modes
                    .iter()
                    .map(|&mode| Fault::Mode { module, mode, kind }),
            );
        }
    }
    let channels =
        || (0..modules).flat_map(|module| (1..=magnets).map(move |magnet| (module, magnet)));
    if spec.single_magnet {
        faults.extend(channels().map(|(module, magnet)| Fault::Channel {
            module,
            magnet,
            kind: FaultKind::MagnetOpen,
        }));
    }
    if spec.single_chopper {
        for kind in CHOPPER_KINDS {
            faults.extend(channels().map(|(module, magnet)| Fault::Channel {
                module,
                magnet,
                kind,
            }));
        }
    }
    for &kind in &spec.pair_kinds {
        let all: Vec<(usize, usize)> = channels().collect();
        for (i, &(module, magnet)) in all.iter().enumerate() {
            faults.extend(
                all[i + 1..]
                    .iter()
                    .map(|&(other_module, other_magnet)| Fault::Pair {
                        module,
                        magnet,
                        other_module,
                        other_magnet,
                        kind,
                    }),
            );
        }
    }
    let voltages: Vec<Option<f64>> = if spec.dc_voltages.is_empty() {
        vec![None]
    } else {
        spec.dc_voltages.iter().copied().map(Some).collect()
    };
    voltages
        .iter()
        .flat_map(|&dc_voltage| faults.iter().map(move |&fault| (dc_voltage, fault)))
        .flat_map(|(dc, fault)| (0..=spec.monte_carlo).map(move |sample| (dc, fault, sample)))
        .enumerate()
        .map(|(index, (dc_voltage, fault, sample))| Case {
            index,
            fault,
            dc_voltage,
            sample,
        })
        .collect()
}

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
}

impl Analyses {
    /// Eigenvalues and certificates of all 16 modes for the weighted law of
    /// `setup`; `None` for laws the module analyses do not cover.
    pub fn of(setup: &Setup) -> Result<Option<Self>, Box<dyn std::error::Error + Send + Sync>> {
        let (LawSpec::Weighted { gain, alpha }, Some(model)) = (&setup.law, &setup.module_model)
        else {
            return Ok(None);
        };
        Ok(Some(Self::for_gain(model, gain, *alpha)?))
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
        })
    }

    /// Proves every (mode, kind, U_dc) among the mode cases of `cases` (in
    /// parallel on the current rayon pool); cases that do not set their own
    /// voltage take the base scenario's. A proof with a nonzero
    /// `opts.spread` covers every plant in it, so it then stands for every
    /// sample of its case (give the [`realized_spread`] of the sweep).
    pub fn prove(
        &mut self,
        setup: &Setup,
        cases: &[Case],
        opts: &ProofOptions,
    ) -> Result<(), ProofError> {
        let (LawSpec::Weighted { gain, alpha }, Some(model)) = (&setup.law, &setup.module_model)
        else {
            return Ok(());
        };
        let mut wanted: Vec<ProofCase> = Vec::new();
        self.robust = !opts.spread.is_zero();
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
            .map(|pc| proof::prove(model, gain, *alpha, pc, &opts))
            .collect::<Result<_, _>>()?;
        Ok(())
    }

    /// The proof of a mode case, if one was made and covers its plant.
    pub fn proof_of(&self, case: &Case, dc_voltage: f64) -> Option<&ProofReport> {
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
}

/// How the simulated case ended, over all suspension points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimOutcome {
    Levitated,
    LandedOnSkids,
    RailStrike,
    Diverged,
}

impl SimOutcome {
    pub fn as_str(self) -> &'static str {
        match self {
            SimOutcome::Levitated => "levitated",
            SimOutcome::LandedOnSkids => "landed on skids",
            SimOutcome::RailStrike => "rail strike",
            SimOutcome::Diverged => "diverged",
        }
    }
}

/// Everything a sweep reports about one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    #[serde(flatten)]
    pub case: Case,
    pub label: String,
    /// Where the two channels of a double failure sit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub place: Option<pairs::PairPlace>,
    /// The DC-link voltage the case ran at (V).
    pub dc_voltage: f64,
    /// Eigenvalue verdict of the lone module(s) in the mode(s) the fault
    /// leaves (`None`: not an actuator-loss fault).
    pub linear_stable: Option<bool>,
    /// The coupled vehicle's own eigenvalue verdict at its post-fault
    /// equilibrium ([`vehicle`]; vehicle cases of actuator-loss kinds). When
    /// present it is the linear verdict the agreement rule uses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<vehicle::VehicleLinear>,
    /// Spectral abscissa of the nominal closed loop of the mode (1/s).
    pub max_re: Option<f64>,
    /// Quadratic stability over the 7..9 mm polytope, verified.
    pub certified: Option<bool>,
    pub certificate_margin: Option<f64>,
    /// Decay rate the certificate proves (1/s).
    pub decay_rate: Option<f64>,
    /// The proof about the nonlinear, voltage-limited module after the
    /// fault (`levitated`, `lost` or `not proven`), when the sweep proves.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proof: Option<String>,
    /// Why, in words.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proof_reason: Option<String>,
    pub outcome: SimOutcome,
    /// Largest |gap − nominal| over all magnets after the fault (mm).
    pub max_gap_deviation_mm: f64,
    pub max_current: f64,
    pub max_voltage: f64,
    /// Time from the fault until every gap stays within [`SETTLE_BAND`] of
    /// its final value (s), for a levitated case.
    pub settle_time: Option<f64>,
    /// Time from the fault to the first skid or rail contact (s).
    pub contact_time: Option<f64>,
    /// The analyses and the simulation agree (see [`agreement`]).
    pub agree: bool,
    /// Why they do not, when they do not.
    pub disagreement: Option<String>,
}

/// The rules the analyses and the simulation must agree by.
///
/// With a proof, it decides: proven levitated
/// must stay levitated, proven lost must come down, not proven may do
/// either. Without one, the healthy-equilibrium certificate is held to the
/// same rule as a proof of levitation. Either way a mode the eigenvalues
/// reject must come down.
pub fn agreement(
    linear_stable: Option<bool>,
    certified: Option<bool>,
    proof: Option<&proof::Verdict>,
    outcome: SimOutcome,
) -> Option<String> {
    let levitated = outcome == SimOutcome::Levitated;
    match proof {
        Some(proof::Verdict::ProvenLevitated { .. }) if !levitated => {
            return Some(format!(
                "proven levitated, but the simulation ended {}",
                outcome.as_str()
            ))
        }
        Some(proof::Verdict::ProvenLost { .. }) if levitated => {
            return Some("proven lost, but the simulation stayed levitated".into())
        }
        Some(_) => {}
        None if certified == Some(true) && !levitated => {
            return Some(format!(
                "certified, but the simulation ended {}",
                outcome.as_str()
            ));
        }
        None => {}
    }
    if linear_stable == Some(false) && levitated {
        return Some("linearly unstable, but the simulation stayed levitated".into());
    }
    if certified == Some(true) && linear_stable == Some(false) {
        return Some("certified, but an eigenvalue is in the right half plane".into());
    }
    None
}

/// The band (m) around its final value a gap must stay in to count as
/// settled: 0.1 mm, about 1 % of the nominal gap (as `maglev run`'s summary).
pub const SETTLE_BAND: f64 = maglev_sim::summary::SETTLE_BAND;

/// Builds the setup of one case from the base setup of its sample.
pub fn case_setup(base: &Setup, case: &Case, spec: &SweepSpec) -> Setup {
    let mut setup = base.clone();
    let t = spec.fault_time;
    if let Some(u) = case.dc_voltage {
        setup.vehicle.dc_voltage = u;
    }
    match case.fault {
        Fault::Mode { module, mode, kind } => {
            setup
                .faults
                .extend(ScheduledFault::mode(t, module, mode, kind));
        }
        Fault::Channel {
            module,
            magnet,
            kind,
        } => setup.faults.push(ScheduledFault {
            time: t,
            module,
            magnet: magnet - 1,
            kind,
            seed: case.index as u64,
        }),
        fault @ Fault::Pair { kind, .. } => {
            let channels = fault.pair_channels().into_iter().flatten();
            setup.faults.extend(
                channels
                    .zip(0..)
                    .map(|((module, magnet), k)| ScheduledFault {
                        time: t,
                        module,
                        magnet: magnet - 1,
                        kind,
                        seed: 2 * case.index as u64 + k,
                    }),
            );
        }
    }
    setup.faults.sort_by(|a, b| a.time.total_cmp(&b.time));
    setup
}

/// Perturbs the plant (not the controller, which keeps the nominal model)
/// for Monte Carlo sample `sample`; sample 0 is the nominal plant.
pub fn perturb(setup: &mut Setup, spread: &Spread, seed: u64, sample: usize) {
    if sample == 0 {
        return;
    }
    let [fc, fb, fm] = sample_factors(spread, seed, sample);
    let v = &mut setup.vehicle;
    v.coil.magnet.force_constant *= fc;
    for c in &mut v.carriers {
        c.mass *= fb;
        c.inertia = c.inertia.map(|i| i * fb);
    }
    if let Some(car) = &mut v.car {
        car.mass *= fm;
        car.inertia = car.inertia.map(|i| i * fm);
    }
    for s in &mut v.springs {
        s.preload *= fm;
    }
    for l in &mut v.loads {
        l.force *= fm;
    }
}

/// The factors of Monte Carlo sample `sample` (1 for sample 0) on the
/// force constant, the beam masses and the car mass, as [`perturb`]
/// applies them.
pub fn sample_factors(spread: &Spread, seed: u64, sample: usize) -> [f64; 3] {
    if sample == 0 {
        return [1.0; 3];
    }
    let mut rng = SplitMix64::new(seed ^ (sample as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut factor = |sigma: f64| 1.0 + sigma * rng.normal();
    [
        factor(spread.magnet),
        factor(spread.beam_mass),
        factor(spread.car_mass),
    ]
}

/// The relative half-widths that enclose every sample a sweep draws: the
/// largest `|factor − 1|` of each parameter over samples `1..=samples`,
/// for a proof that covers them all ([`Analyses::prove`]).
pub fn realized_spread(spread: &Spread, seed: u64, samples: usize) -> proof::Spread {
    let mut w = [0.0f64; 3];
    for sample in 1..=samples {
        for (w, f) in w.iter_mut().zip(sample_factors(spread, seed, sample)) {
            *w = w.max((f - 1.0).abs());
        }
    }
    proof::Spread {
        force_constant: w[0],
        beam_mass: w[1],
        car_mass: w[2],
    }
}

/// A label a user reads: `mode 9 {1,4}`, `mode 5 {1,3}: magnet open`,
/// `module 3 magnet 2: bridge short`, `bogie0 left magnet 1 + bogie2 right
/// magnet 3: magnet open`, with ` at 280 V` when the case sets
/// the voltage. A mode's kind is named unless it is the seed's
/// [`FaultKind::SwitchOpen`].
pub fn label(case: &Case, modules: usize, names: &dyn Fn(usize) -> String) -> String {
    let kind_of =
        |kind: FaultKind| Fault::mode_kind_name(kind).map_or(String::new(), |k| format!(": {k}"));
    let mut what = match case.fault {
        Fault::Mode { mode, kind, .. } if modules == 1 => format!("{mode}{}", kind_of(kind)),
        Fault::Mode { module, mode, kind } => {
            format!("{} {mode}{}", names(module), kind_of(kind))
        }
        Fault::Channel {
            module,
            magnet,
            kind,
        } => format!("{} magnet {magnet}: {}", names(module), kind.name()),
        Fault::Pair {
            module,
            magnet,
            other_module,
            other_magnet,
            kind,
        } => format!(
            "{} magnet {magnet} + {} magnet {other_magnet}: {}",
            names(module),
            names(other_module),
            kind.name()
        ),
    };
    if let Some(u) = case.dc_voltage {
        what.push_str(&format!(" at {u} V"));
    }
    if case.sample == 0 {
        what
    } else {
        format!("{what} [sample {}]", case.sample)
    }
}

/// A name for a case that is also a valid entity-path part and file name:
/// `mode09`, `mode05_magnet_open`, `bogie2_left_mode09`,
/// `bogie2_left_magnet3_bridge_short`, `mode05_280v`, with `_s03` for Monte
/// Carlo sample 3. Zero-padded so that names sort in case order.
pub fn slug(case: &Case, modules: usize, names: &dyn Fn(usize) -> String) -> String {
    let mode = |m: FaultMode, kind: FaultKind| {
        let mut s = format!("mode{:02}", m.index());
        if let Some(k) = Fault::mode_kind_name(kind) {
            s.push(' ');
            s.push_str(k);
        }
        s
    };
    let mut what = match case.fault {
        Fault::Mode { mode: m, kind, .. } if modules == 1 => mode(m, kind),
        Fault::Mode {
            module,
            mode: m,
            kind,
        } => format!("{} {}", names(module), mode(m, kind)),
        Fault::Channel {
            module,
            magnet,
            kind,
        } => format!("{} magnet{magnet} {}", names(module), kind.name()),
        Fault::Pair {
            module,
            magnet,
            other_module,
            other_magnet,
            kind,
        } => format!(
            "{} magnet{magnet} {} magnet{other_magnet} {}",
            names(module),
            names(other_module),
            kind.name()
        ),
    };
    if let Some(u) = case.dc_voltage {
        what.push_str(&format!(" {u}v"));
    }
    let mut slug = String::new();
    for c in what.chars() {
        if c.is_ascii_alphanumeric() {
            slug.push(c.to_ascii_lowercase());
        } else if !slug.ends_with('_') {
            slug.push('_');
        }
    }
    if case.sample > 0 {
        slug.push_str(&format!("_s{:02}", case.sample));
    }
    slug
}

/// `bogie{b} {side}`: how labels and slugs name module `m` of `base`.
pub fn module_name(base: &Setup, m: usize) -> String {
    let info = &base.vehicle.carriers[m].info;
    format!("bogie{} {}", info.bogie, info.side)
}

/// The [`slug`] of `case` on the vehicle of `base`: the subtree its traces
/// (and its mode's analyses) are logged under.
pub fn case_slug(base: &Setup, case: &Case) -> String {
    slug(case, base.vehicle.carriers.len(), &|m| module_name(base, m))
}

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
    let place = pairs::PairPlace::of(&setup, &case.fault);
    let vehicle = vehicle::analyse(&setup, &case.fault);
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
    let proven = analyses.and_then(|a| a.proof_of(case, dc_voltage));
    let disagreement = agreement(
        vehicle.map(|v| v.stable).or(linear_stable),
        certified,
        proven.map(|p| &p.verdict),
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
        proof: proven.map(|p| p.verdict.tag().to_owned()),
        proof_reason: proven.map(|p| p.verdict.reason().to_owned()),
        outcome,
        max_gap_deviation_mm: watch.max_deviation() * 1e3,
        max_current: summary
            .points
            .iter()
            .map(|p| p.max_current)
            .fold(0.0, f64::max),
        max_voltage: summary
            .points
            .iter()
            .map(|p| p.max_voltage)
            .fold(0.0, f64::max),
        settle_time: (outcome == SimOutcome::Levitated)
            .then(|| watch.settle_time())
            .flatten(),
        contact_time: watch.first_contact.map(|t| t - spec.fault_time),
        agree: disagreement.is_none(),
        disagreement,
    }))
}

/// The lone-module analyses of the mode(s) a fault leaves: stable and
/// certified when every module it touches is, with the worst figures.
#[derive(Default)]
struct LoneModules {
    stable: Option<bool>,
    max_re: Option<f64>,
    certified: Option<bool>,
    margin: Option<f64>,
    decay_rate: Option<f64>,
}

impl LoneModules {
    fn of(fault: &Fault, analyses: Option<&Analyses>) -> Self {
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

/// The worst verdict over the points decides the case.
fn outcome_of(verdicts: &[Verdict]) -> SimOutcome {
    let has = |v| verdicts.contains(&v);
    if has(Verdict::Diverged) {
        SimOutcome::Diverged
    } else if has(Verdict::RailStrike) {
        SimOutcome::RailStrike
    } else if has(Verdict::LandedOnSkids) {
        SimOutcome::LandedOnSkids
    } else {
        SimOutcome::Levitated
    }
}

/// A recorder that keeps only what a sweep row needs: the gaps after the
/// fault at 1 kHz (for the largest deviation and the settling time) and the
/// first contact.
#[derive(Debug, Clone)]
pub struct CaseWatch {
    fault_time: f64,
    nominal: f64,
    /// `(t, gaps)` from the fault on.
    history: Vec<(f64, Vec<f64>)>,
    pub first_contact: Option<f64>,
}

impl CaseWatch {
    pub fn new(fault_time: f64, nominal: f64) -> Self {
        Self {
            fault_time,
            nominal,
            history: Vec::new(),
            first_contact: None,
        }
    }

    /// Largest |gap − nominal| of any magnet after the fault (m).
    pub fn max_deviation(&self) -> f64 {
        self.history
            .iter()
            .flat_map(|(_, g)| g.iter().map(|a| (a - self.nominal).abs()))
            .fold(0.0, f64::max)
    }

    /// Time after the fault from which every gap stays within
    /// [`SETTLE_BAND`] of its final value; `None` if that is only the last
    /// sample (still moving at the end).
    pub fn settle_time(&self) -> Option<f64> {
        let (_, last) = self.history.last()?;
        let outside = |g: &Vec<f64>| g.iter().zip(last).any(|(a, f)| (a - f).abs() > SETTLE_BAND);
        match self.history.iter().rposition(|(_, g)| outside(g)) {
            None => Some(0.0),
            Some(k) if k + 2 < self.history.len() => Some(self.history[k + 1].0 - self.fault_time),
            Some(_) => None,
        }
    }
}

impl Recorder for CaseWatch {
    fn begin(&mut self, _: &Layout) -> Result<(), RecorderError> {
        Ok(())
    }

    fn sample_interval(&self) -> Option<f64> {
        Some(1e-3)
    }

    fn sample(&mut self, s: &Sample<'_>) -> Result<(), RecorderError> {
        if s.time >= self.fault_time {
            self.history
                .push((s.time, s.magnets.iter().map(|m| m.gap).collect()));
        }
        Ok(())
    }

    fn event(&mut self, e: &Event) -> Result<(), RecorderError> {
        let contact = matches!(e.kind, EventKind::SkidContact | EventKind::RailContact);
        if contact && e.time >= self.fault_time && self.first_contact.is_none() {
            self.first_contact = Some(e.time);
        }
        Ok(())
    }

    fn finish(&mut self, _: &str) -> Result<(), RecorderError> {
        Ok(())
    }
}

/// What a sweep (or one shard of it) writes; `maglev merge` joins shards.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepReport {
    pub scenario: String,
    /// Hash of the scenario text and the sweep options: shards of one sweep
    /// share it, and merge refuses to join different sweeps.
    pub fingerprint: String,
    /// Cases of the whole sweep (all shards).
    pub total_cases: usize,
    /// `None` for a whole sweep.
    pub shard: Option<Shard>,
    /// Where and how long a shard ran; absent from whole and merged
    /// reports (which therefore equal each other byte for byte).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run: Option<ShardRun>,
    pub cases: Vec<CaseResult>,
}

impl SweepReport {
    pub fn disagreements(&self) -> impl Iterator<Item = &CaseResult> {
        self.cases.iter().filter(|c| !c.agree)
    }

    /// Whether this is the finished result of `shard` (`None`: the whole
    /// sweep) of the sweep `fingerprint`: what a resubmitted batch task may
    /// skip. A report is written whole or not at all, so one that parses
    /// and carries both is complete.
    pub fn completes(&self, fingerprint: &str, shard: Option<Shard>) -> bool {
        self.fingerprint == fingerprint && self.shard == shard
    }
}

/// The report at `path` when it [completes](SweepReport::completes) `shard`
/// of the sweep `fingerprint`; `None` when the file is absent, unreadable,
/// not a report, or of another sweep or shard (then it is to be redone).
pub fn finished_report(
    path: &std::path::Path,
    fingerprint: &str,
    shard: Option<Shard>,
) -> Option<SweepReport> {
    let text = std::fs::read_to_string(path).ok()?;
    let report: SweepReport = serde_json::from_str(&text).ok()?;
    report.completes(fingerprint, shard).then_some(report)
}

/// The fingerprint of a sweep: the scenario's text, the sweep options, the
/// time steps and whether it proves. Shards of one sweep share it (a batch
/// script may name their directory by it); merge refuses to join others.
pub fn sweep_fingerprint(
    scenario_text: &str,
    spec: &SweepSpec,
    base: &Setup,
    prove: bool,
    robust: bool,
    transient: bool,
) -> String {
    let (spec, steps) = (format!("{spec:?}"), format!("{:?}", base.steps));
    let proofs = format!("prove: {prove}, robust: {robust}");
    let mut parts = vec![scenario_text, &spec, &steps, &proofs];
    // Only when set, so that the fingerprints of other sweeps stay.
    if transient {
        parts.push("transient");
    }
    fingerprint(&parts)
}

/// FNV-1a, 64 bit: a stable fingerprint (std's hasher is not stable across
/// releases, and shards may run on different machines).
pub fn fingerprint(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for b in part.bytes().chain([0xff]) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> SweepSpec {
        SweepSpec::modes_of(0, FaultKind::SwitchOpen, 0.1)
    }

    #[test]
    fn shards_partition_the_cases() {
        let all = cases(&spec(), 1, 4);
        assert_eq!(all.len(), 16);
        let shards: Vec<Shard> = (0..3).map(|k| Shard { index: k, count: 3 }).collect();
        for c in &all {
            assert_eq!(shards.iter().filter(|s| s.owns(c.index)).count(), 1);
        }
        assert!("3/3".parse::<Shard>().is_err());
        assert!("1/0".parse::<Shard>().is_err());
        assert_eq!(
            "2/5".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 5 }
        );
    }

    #[test]
    fn vehicle_cases_cover_every_channel_and_kind() {
        let s = SweepSpec {
            modes_of: Some(3),
            single_magnet: true,
            single_chopper: true,
            monte_carlo: 2,
            ..spec()
        };
        let all = cases(&s, 10, 4);
        // (16 modes + 40 open coils + 5 × 40 chopper faults) × 3 samples.
        assert_eq!(all.len(), (16 + 40 + 200) * 3);
        assert!(all.iter().enumerate().all(|(i, c)| c.index == i));
    }

    #[test]
    fn kinds_and_voltages_multiply_the_cases() {
        let s = SweepSpec {
            mode_kinds: vec![FaultKind::SwitchOpen, FaultKind::MagnetOpen],
            dc_voltages: vec![280.0, 330.0, 400.0],
            ..spec()
        };
        let all = cases(&s, 1, 4);
        assert_eq!(all.len(), 16 * 2 * 3);
        let names = |_: usize| String::new();
        let slugs: std::collections::BTreeSet<String> =
            all.iter().map(|c| slug(c, 1, &names)).collect();
        assert_eq!(slugs.len(), all.len());
        assert!(slugs.contains("mode05_magnet_open_280v"));
        assert!(slugs.contains("mode05_400v"));
        let coil_break = all
            .iter()
            .find(|c| {
                c.dc_voltage == Some(280.0) && slug(c, 1, &names) == "mode05_magnet_open_280v"
            })
            .unwrap();
        assert_eq!(
            label(coil_break, 1, &names),
            "mode 5 {1,3}: magnet open at 280 V"
        );
        // Every kind a mode takes removes its actuators but a single short.
        assert_eq!(coil_break.fault.mode().map(|(_, m)| m.index()), Some(5));
    }

    /// Slugs name the recording's subtrees: unique per case, path-safe, and
    /// sorting in case order within a kind.
    #[test]
    fn slugs_are_unique_and_path_safe() {
        let s = SweepSpec {
            modes_of: Some(3),
            single_magnet: true,
            single_chopper: true,
            monte_carlo: 1,
            ..spec()
        };
        let all = cases(&s, 10, 4);
        let names = |m: usize| format!("bogie{} {}", m / 2, ["left", "right"][m % 2]);
        let slugs: Vec<String> = all.iter().map(|c| slug(c, 10, &names)).collect();
        let unique: std::collections::BTreeSet<_> = slugs.iter().collect();
        assert_eq!(unique.len(), all.len());
        assert!(slugs
            .iter()
            .all(|s| s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')));
        assert!(slugs.contains(&"bogie1_right_mode09".to_owned()));
        assert!(slugs.contains(&"bogie0_left_magnet2_bridge_short_s01".to_owned()));
        let lone: Vec<String> = cases(&spec(), 1, 4)
            .iter()
            .map(|c| slug(c, 1, &names))
            .collect();
        assert_eq!(lone[9], "mode09");
        assert!(lone.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn agreement_rules() {
        use SimOutcome::*;
        assert!(agreement(Some(true), Some(true), None, Levitated).is_none());
        assert!(agreement(Some(true), Some(true), None, LandedOnSkids).is_some());
        assert!(agreement(Some(false), Some(false), None, Levitated).is_some());
        assert!(agreement(Some(false), Some(false), None, LandedOnSkids).is_none());
        // Linearly stable but not certified: no claim either way.
        assert!(agreement(Some(true), Some(false), None, RailStrike).is_none());
        assert!(agreement(None, None, None, RailStrike).is_none());
        // A proof decides instead of the certificate: not proven allows
        // either outcome, a proven verdict must hold.
        let reason = String::new;
        let not_proven = proof::Verdict::NotProven { reason: reason() };
        let up = proof::Verdict::ProvenLevitated { reason: reason() };
        let down = proof::Verdict::ProvenLost { reason: reason() };
        assert!(agreement(Some(true), Some(true), Some(&not_proven), RailStrike).is_none());
        assert!(agreement(Some(true), Some(true), Some(&up), RailStrike).is_some());
        assert!(agreement(Some(false), Some(false), Some(&down), Levitated).is_some());
        assert!(agreement(Some(false), Some(false), Some(&down), LandedOnSkids).is_none());
    }

    #[test]
    fn fingerprint_is_stable() {
        // FNV-1a of the empty input plus the separator byte.
        assert_eq!(fingerprint(&["a"]), fingerprint(&["a"]));
        assert_ne!(fingerprint(&["ab", "c"]), fingerprint(&["a", "bc"]));
    }
}
