//! Which cases a sweep runs: the [`SweepSpec`], and the defaults a
//! scenario gives a [`SweepRequest`] (a lone module sweeps its 16 modes, a
//! vehicle every single magnet and chopper fault).

use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_model::config::Range;
use maglev_model::units::{Time, Voltage};
use maglev_sim::Setup;
use serde::{Deserialize, Serialize};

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
    /// DC-link voltages, one case each; empty: the scenario's.
    pub dc_voltages: Vec<Voltage>,
    /// When the faults strike.
    pub fault_time: Time,
    /// Monte Carlo samples per fault case beyond the nominal one.
    pub monte_carlo: usize,
    pub seed: u64,
    /// Relative standard deviation of the Monte Carlo spread.
    pub spread: Spread,
}

impl SweepSpec {
    /// All 16 modes of module `module`, nominal plant only.
    pub fn modes_of(module: usize, mode_kind: FaultKind, fault_time: Time) -> Self {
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

/// What a caller asks of a sweep, before the scenario fills in the
/// defaults ([`SweepRequest::spec`]); the fields are those of
/// [`SweepSpec`], with `None` or `false` where a default applies.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRequest {
    /// Sweep the 16 modes of this module [default: module 0 of a lone
    /// module; none for a vehicle].
    pub module: Option<usize>,
    /// Only these modes [default: all 16].
    pub modes: Option<Vec<FaultMode>>,
    /// Every single open-coil magnet failure [default: on for a vehicle
    /// when no fault is named].
    pub single_magnet: bool,
    /// Every single chopper fault kind on every channel [default: on for a
    /// vehicle when no fault is named].
    pub single_chopper: bool,
    /// Every pair of magnet channels, under each of these kinds.
    pub pair_kinds: Vec<FaultKind>,
    pub mode_kinds: Vec<FaultKind>,
    /// DC-link voltages, one case each; empty: the scenario's.
    pub dc_voltages: Vec<Voltage>,
    /// When the faults strike: at or after 0, before the run ends.
    pub fault_time: Time,
    pub monte_carlo: usize,
    pub seed: u64,
    /// Each relative standard deviation in `[0, 0.5]`.
    pub spread: Spread,
}

/// Why a sweep cannot be run as asked. The messages name the options by
/// their `maglev sweep` flags, as [`crate::MergeError`] names the shards to
/// rerun.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    #[error("--module {module}: the scenario has {modules} module(s), 0..{}", .modules - 1)]
    NoSuchModule { module: usize, modules: usize },
    /// A number out of its range, e.g. a spread that would make masses
    /// negative.
    #[error("{option}: {reason}")]
    OutOfRange {
        option: &'static str,
        reason: String,
    },
    #[error("--fault-time {fault_time} s is not before the end of the run ({duration} s)")]
    FaultAfterEnd { fault_time: f64, duration: f64 },
    #[error("the sweep has no cases: name --module, --single-magnet, --single-chopper or --pairs")]
    NoCases,
}

impl SweepRequest {
    /// The spec of this request on the scenario `base`. When it names no
    /// fault (no module, single faults or pairs), a lone module (with a
    /// module model) sweeps the 16 modes of module 0, and a vehicle every
    /// single magnet and chopper fault.
    pub fn spec(&self, base: &Setup) -> Result<SweepSpec, SpecError> {
        let modules = base.vehicle.carriers.len();
        let lone_module = modules == 1 && base.module_model.is_some();
        let vehicle = modules > 1;
        if let Some(module) = self.module {
            if module >= modules {
                return Err(SpecError::NoSuchModule { module, modules });
            }
        }
        let any_explicit = self.module.is_some()
            || self.single_magnet
            || self.single_chopper
            || !self.pair_kinds.is_empty();
        // A relative spread of half the value would already make masses negative.
        let spread = Range::closed(0.0, 0.5, "");
        let spec = SweepSpec {
            modes_of: self.module.or(lone_module.then_some(0)),
            modes: self
                .modes
                .clone()
                .unwrap_or_else(|| FaultMode::all().collect()),
            single_magnet: self.single_magnet || (vehicle && !any_explicit),
            single_chopper: self.single_chopper || (vehicle && !any_explicit),
            pair_kinds: self.pair_kinds.clone(),
            mode_kinds: self.mode_kinds.clone(),
            dc_voltages: self.dc_voltages.clone(),
            fault_time: Time::from_s(checked(
                "--fault-time",
                self.fault_time.s(),
                Range::NON_NEGATIVE,
            )?),
            monte_carlo: self.monte_carlo,
            seed: self.seed,
            spread: Spread {
                magnet: checked("--spread-magnet", self.spread.magnet, spread)?,
                beam_mass: checked("--spread-beam-mass", self.spread.beam_mass, spread)?,
                car_mass: checked("--spread-car-mass", self.spread.car_mass, spread)?,
            },
        };
        if spec.fault_time.s() >= base.steps.duration.s() {
            return Err(SpecError::FaultAfterEnd {
                fault_time: spec.fault_time.s(),
                duration: base.steps.duration.s(),
            });
        }
        Ok(spec)
    }
}

/// `value` if it is in `range`, else [`SpecError::OutOfRange`].
fn checked(option: &'static str, value: f64, range: Range) -> Result<f64, SpecError> {
    range
        .check(option, value)
        .map_err(|e| SpecError::OutOfRange {
            option,
            reason: e.reason,
        })
}
