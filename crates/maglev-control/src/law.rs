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
    /// Inline, so that a caller's `voltage` right after it takes the
    /// reference from registers rather than reloading what was just stored.
    #[inline]
    pub fn set_gap_reference(&mut self, c1: f64, c2: f64) {
        self.reference[0] = c1;
        self.reference[1] = c2;
    }

    /// The voltages the law asks for at measured state `x`, with the
    /// actuators of `mode` switched off (`L`).
    ///
    /// The product `K'(X − X_ref)` is summed as nalgebra's `gemv` sums it,
    /// column by column in order (the same bits), but written out over the
    /// column-major gain: a controller runs at every electrical step of a
    /// run, and this compiles to a few vector operations where the generic
    /// product loops element by element.
    #[inline]
    pub fn voltage(&self, x: &ModuleState, mode: FaultMode) -> ModuleInput {
        let dx: [f64; 8] = std::array::from_fn(|j| x[j] - self.reference[j]);
        let k = self.gain.as_slice();
        let mut kx: [f64; 4] = std::array::from_fn(|i| k[i] * dx[0]);
        for (column, &d) in k.chunks_exact(4).zip(&dx).skip(1) {
            for (y, &g) in kx.iter_mut().zip(column) {
                *y += g * d;
            }
        }
        let u = ModuleInput::from_fn(|i, _| self.bias[i] - kx[i] * self.alpha);
        u.component_mul(&mode.switch_diagonal())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed001;
    use maglev_model::rng::SplitMix64;
    use maglev_model::ModuleParams;

    #[test]
    fn the_written_out_product_is_nalgebras_to_the_bit() {
        let model = ModuleModel::new(&ModuleParams::cms3());
        let law = WeightedLaw::new(
            seed001::k_prime(),
            seed001::ALPHA,
            &model,
            &model.nominal_point(),
        );
        let mut rng = SplitMix64::new(14);
        for case in 0..2000 {
            let x = law.reference
                + ModuleState::from_fn(|j, _| {
                    let scale = if j < 4 { 1e-3 } else { 10.0 };
                    scale * rng.normal()
                });
            let mode = FaultMode::new((case % 16) as u8).unwrap();
            let nalgebra = (law.bias - law.gain * (x - law.reference) * law.alpha)
                .component_mul(&mode.switch_diagonal());
            let got = law.voltage(&x, mode);
            assert_eq!(got.map(f64::to_bits), nalgebra.map(f64::to_bits), "{x}");
        }
    }
}
