//! The module model's data as intervals over the parameter spread.

use super::magnet::MagnetLaw;
use crate::proof::case::Spread;
use crate::proof::interval::Interval;
use maglev_model::module::ModuleModel;
use maglev_model::G;

/// The model's data as intervals (the parameter spread included).
pub(crate) struct Data {
    pub(crate) law: MagnetLaw,
    /// `1/ρ` of beam and car masses (1 without spread).
    pub(crate) inv_rho_b: Interval,
    pub(crate) inv_rho_c: Interval,
    /// Nominal mobilities (beam: magnets → ends; beam ends → ends; car).
    pub(crate) mob: [[Interval; 4]; 2],
    pub(crate) ends: [[Interval; 2]; 2],
    pub(crate) car: [[Interval; 2]; 2],
    pub(crate) k: Interval,
    pub(crate) d: Interval,
    pub(crate) w: [[f64; 2]; 4],
    pub(crate) car_half_load: Interval,
    /// `ρ` of the car mass: the springs' static load is `ρ_C M_C g / 2`.
    pub(crate) rho_c: Interval,
}

fn mobility<const K: usize, const J: usize>(
    m: f64,
    inertia: f64,
    at: &[f64; K],
    from: &[f64; J],
) -> [[Interval; J]; K] {
    let (m, i) = (Interval::point(m), Interval::point(inertia));
    std::array::from_fn(|k| {
        std::array::from_fn(|j| m.recip() + Interval::point(at[k]) * Interval::point(from[j]) / i)
    })
}

fn spread_interval(rel: f64) -> Interval {
    Interval::new(1.0 - rel, 1.0 + rel)
}

impl Data {
    pub(crate) fn new(model: &ModuleModel, spread: &Spread) -> Self {
        Self::with_factors(
            model,
            [
                spread_interval(spread.force_constant),
                spread_interval(spread.beam_mass),
                spread_interval(spread.car_mass),
            ],
        )
    }

    /// The data for parameter factors `[C/C0, M_B/M_B0, M_C/M_C0]`.
    pub(crate) fn with_factors(model: &ModuleModel, f: [Interval; 3]) -> Self {
        let w = std::array::from_fn(|j| [model.weights[(j, 0)], model.weights[(j, 1)]]);
        Self {
            law: MagnetLaw::new(&model.magnet, f[0]),
            inv_rho_b: f[1].recip(),
            inv_rho_c: f[2].recip(),
            mob: mobility(
                model.beam_mass,
                model.beam_inertia,
                &model.end_x,
                &model.magnet_x,
            ),
            ends: mobility(
                model.beam_mass,
                model.beam_inertia,
                &model.end_x,
                &model.end_x,
            ),
            car: mobility(
                model.car_mass,
                model.car_inertia,
                &model.end_x,
                &model.end_x,
            ),
            k: Interval::point(model.spring_stiffness),
            d: Interval::point(model.spring_damping),
            w,
            car_half_load: Interval::point(model.car_mass) * Interval::point(G) * 0.5,
            rho_c: f[2],
        }
    }
}

/// The lift the failed magnet `j` gave at the fault instant, and its flux
/// linkage (interval, over the spread): `F0 = ψ0²/(4C)`.
pub fn failed_flux(
    model: &ModuleModel,
    spread: &Spread,
    i: Interval,
    a: Interval,
) -> (Interval, Interval) {
    let data = Data::new(model, spread);
    (data.law.force(i, a), data.law.flux(i, a))
}

/// `2C` over the spread (for the freewheel decay rate `R a_min / (2C)`).
pub fn two_c(model: &ModuleModel, spread: &Spread) -> Interval {
    Data::new(model, spread).law.c * 2.0
}
