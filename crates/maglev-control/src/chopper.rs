//! The averaged two-quadrant chopper and the fault kinds of a magnet channel.

use serde::{Deserialize, Serialize};

/// A two-quadrant chopper averaged over its switching period: it applies
/// `clamp(u, −U_dc, U_dc)`; its diodes keep the coil current from reversing
/// (the coil models enforce `i ≥ 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AveragedChopper {
    pub dc_voltage: f64,
}

impl AveragedChopper {
    /// The output voltage for command `u`, and whether it saturated.
    pub fn output(&self, u: f64) -> (f64, bool) {
        let v = u.clamp(-self.dc_voltage, self.dc_voltage);
        (v, v != u)
    }
}

/// What can go wrong in one magnet channel (magnet, chopper, gap sensor).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FaultKind {
    /// Coil break: the current is zero at once and stays zero.
    MagnetOpen,
    /// The chopper stops switching and applies 0 V; the current decays
    /// through the freewheel path with the coil's L/R time constant.
    ChopperOff,
    /// A switch is stuck closed: the coil sees `+U_dc` whatever is commanded.
    ChopperStuckOn,
    /// The chopper delivers only `fraction` of the commanded voltage.
    ChopperGainLoss { fraction: f64 },
    /// The gap sensor reports the value it had when the fault struck.
    SensorStuck,
    /// The gap sensor adds white noise of the given standard deviation (m).
    SensorNoise { std_dev: f64 },
}

impl FaultKind {
    /// Whether the fault removes the actuator (the seed's `l_k = 0`).
    pub fn disables_actuator(self) -> bool {
        matches!(self, FaultKind::MagnetOpen | FaultKind::ChopperOff)
    }

    /// Applies the chopper-side part of the fault to the healthy output `v`.
    pub fn chopper_output(self, v: f64, dc_voltage: f64) -> f64 {
        match self {
            FaultKind::ChopperOff | FaultKind::MagnetOpen => 0.0,
            FaultKind::ChopperStuckOn => dc_voltage,
            FaultKind::ChopperGainLoss { fraction } => v * fraction,
            FaultKind::SensorStuck | FaultKind::SensorNoise { .. } => v,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            FaultKind::MagnetOpen => "magnet open",
            FaultKind::ChopperOff => "chopper off",
            FaultKind::ChopperStuckOn => "chopper stuck on",
            FaultKind::ChopperGainLoss { .. } => "chopper gain loss",
            FaultKind::SensorStuck => "gap sensor stuck",
            FaultKind::SensorNoise { .. } => "gap sensor noise",
        }
    }
}
