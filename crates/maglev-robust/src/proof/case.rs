//! What one proof is about: the fault, its kind, the DC link and the
//! parameter spread covered.

use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_model::units::Voltage;
use serde::{Deserialize, Serialize};

/// The fault kinds a proof covers: the failed coil's current goes to zero
/// at once (coil break), by de-excitation at `−U_dc` (gate-drive loss) or
/// by freewheeling at 0 V (one switch open); or the coil stays controlled
/// by a bridge that can no longer reverse (one switch shorted: `0..+U_dc`,
/// which holds the healthy equilibrium where the law asks `0 < u* < U_dc`).
/// For the other kinds [`prove`](super::prove) answers
/// [`Verdict::NotProven`](super::Verdict::NotProven) and says why.
pub const PROVABLE_KINDS: [FaultKind; 4] = [
    FaultKind::MagnetOpen,
    FaultKind::GateDriveLoss,
    FaultKind::SwitchOpen,
    FaultKind::SwitchShort,
];

/// One case: which magnets fail, how, and the DC-link voltage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProofCase {
    pub mode: FaultMode,
    pub kind: FaultKind,
    /// `U_dc`.
    pub dc_voltage: Voltage,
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

/// The kind a case is proven under: a healthy mode fails nothing, so its
/// kind does not matter (it is proven as a coil break).
pub(super) fn proven_kind(case: &ProofCase) -> FaultKind {
    if case.mode.failed_count() == 0 {
        FaultKind::MagnetOpen
    } else {
        case.kind
    }
}
