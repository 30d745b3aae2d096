//! Seed 001's weighted law on the working magnets, in interval arithmetic.

use super::layout::Layout;
use crate::proof::interval::Interval;
use maglev_control::ModuleGain;
use maglev_model::module::ModuleModel;

/// The law `U = bias − α K' (x − x_ref)` restricted to the working magnets.
pub struct LawData<'a> {
    pub gain: &'a ModuleGain,
    pub alpha: f64,
    pub bias: [f64; 4],
    pub reference: [f64; 8],
}

impl<'a> LawData<'a> {
    /// The weighted law `α K'` about the model's nominal operating point,
    /// biased by its holding voltages (seed 001's law, as the simulation
    /// runs it).
    pub fn of(model: &ModuleModel, gain: &'a ModuleGain, alpha: f64) -> Self {
        let op = model.nominal_point();
        let hv = model.holding_voltage(&op);
        let xr = model.state_at(&op);
        Self {
            gain,
            alpha,
            bias: [hv[0], hv[1], hv[2], hv[3]],
            reference: std::array::from_fn(|l| xr[l]),
        }
    }
}

/// The law's voltage at the reduced state `x` for working magnet `kk`,
/// `bias_j − α K'_j (x − x_ref)` in interval arithmetic (failed currents 0).
pub fn law_voltage(law: &LawData<'_>, layout: &Layout, x: &[f64], kk: usize) -> Interval {
    let j = layout.working[kk];
    let mut u = Interval::point(law.bias[j]);
    for l in 0..8 {
        let xl = if l < 4 {
            x[l]
        } else {
            layout
                .working
                .iter()
                .position(|&w| w == l - 4)
                .map_or(0.0, |p| x[layout.cur(p)])
        };
        let dx = Interval::point(xl) - Interval::point(law.reference[l]);
        u = u - Interval::point(law.alpha) * Interval::point(law.gain[(j, l)]) * dx;
    }
    u
}

/// `K'_{j s}` of the law for reduced state `s` (0 for car states and other
/// magnets' currents).
pub(crate) fn k_si_exact(law: &LawData<'_>, layout: &Layout, kk: usize, s: usize) -> f64 {
    let j = layout.working[kk];
    if s < 4 {
        law.gain[(j, s)]
    } else if s < 4 + layout.nw() {
        law.gain[(j, 4 + layout.working[s - 4])]
    } else {
        0.0
    }
}
