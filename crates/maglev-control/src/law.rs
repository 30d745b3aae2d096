//! Seed 001's weighted state feedback for a module: `U = L(R − αK'(X − X_ref))`.

use crate::fault::FaultMode;
use crate::seed001::ModuleGain;
use maglev_model::module::{ModuleInput, ModuleModel, ModuleState, OperatingPoint};

/// The weighted state-feedback law of one module.
///
/// `bias` is the seed's `R(t)`: the holding voltage `R i0` of each magnet;
/// `reference` is the state the law regulates to (end gaps and the nominal
/// currents, rates zero).
///
/// ```
/// use maglev_control::{law::WeightedLaw, seed001, FaultMode};
/// use maglev_model::{module::ModuleModel, ModuleParams};
/// let model = ModuleModel::new(&ModuleParams::cms3());
/// let law = WeightedLaw::new(seed001::k_prime(), seed001::ALPHA, &model, &model.nominal_point());
/// let x = model.state_at(&model.nominal_point());
/// // At the reference the law applies exactly the holding voltage R i0 = 13 V.
/// let u = law.voltage(&x, FaultMode::HEALTHY);
/// assert!((u[0] - 13.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct WeightedLaw {
    pub gain: ModuleGain,
    pub alpha: f64,
    pub bias: ModuleInput,
    pub reference: ModuleState,
}

impl WeightedLaw {
    pub fn new(gain: ModuleGain, alpha: f64, model: &ModuleModel, op: &OperatingPoint) -> Self {
        Self {
            gain,
            alpha,
            bias: model.holding_voltage(op),
            reference: model.state_at(op),
        }
    }

    /// Moves the gap reference (both ends) without changing the gains.
    pub fn set_gap_reference(&mut self, c1: f64, c2: f64) {
        self.reference[0] = c1;
        self.reference[1] = c2;
    }

    /// The voltages the law asks for at measured state `x`, with the
    /// actuators of `mode` switched off (`L`).
    pub fn voltage(&self, x: &ModuleState, mode: FaultMode) -> ModuleInput {
        let u = self.bias - self.gain * (x - self.reference) * self.alpha;
        u.component_mul(&mode.switch_diagonal())
    }
}
