//! The model's data as intervals over the parameter spread, and the
//! increments of the force and the current rate along the enclosure's
//! paths.

use crate::proof::case::Spread;
use crate::proof::interval::Interval;
use maglev_model::module::ModuleModel;
use maglev_model::G;

/// The model's data as intervals (the parameter spread included).
pub(crate) struct Data {
    pub(crate) c: Interval,
    pub(crate) r: Interval,
    pub(crate) fs: Interval,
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
            c: Interval::point(model.magnet.force_constant) * f[0],
            r: Interval::point(model.magnet.resistance),
            fs: Interval::point(model.magnet.saturation_force),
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

    /// `s = 1 + q⁴`, `q = C i²/(a² F_s)`, and `q³ C i/(a² F_s) = q⁴/i`.
    fn sat(&self, i: Interval, a: Interval) -> (Interval, Interval, Interval) {
        let ca = self.c / a.sqr();
        let q = ca * i.sqr() / self.fs;
        let q2 = q.sqr();
        let q4 = q2.sqr();
        let q4_over_i = q2 * q * ca * i / self.fs;
        (Interval::point(1.0) + q4, q4, q4_over_i)
    }

    /// `∂F/∂i`, `∂F/∂a` of `F = C i²/a² s^(−1/4)`.
    pub(crate) fn force_partials(&self, i: Interval, a: Interval) -> (Interval, Interval) {
        let (s, _, _) = self.sat(i, a);
        let s54 = s.sqrt().sqrt().recip() / s;
        let two_c = self.c * 2.0;
        let ki = two_c * i / a.sqr() * s54;
        let kz = two_c * i.sqr() / (a.sqr() * a) * s54;
        (ki, -kz)
    }

    /// `F`, as a function of `(i, a)`.
    pub(crate) fn force(&self, i: Interval, a: Interval) -> Interval {
        let (s, _, _) = self.sat(i, a);
        self.c * i.sqr() / a.sqr() * s.sqrt().sqrt().recip()
    }

    /// The flux linkage `ψ = 2 √(C F(i, a))` (Wb; `F = ψ²/(4C)`, saturation
    /// included).
    pub(crate) fn flux(&self, i: Interval, a: Interval) -> Interval {
        (self.c * self.force(i, a)).sqrt() * 2.0
    }

    /// The force's increments along `(i*, a*) → (i*, a) → (i, a)`, each in
    /// secant form. At fixed `i*`, `F = H(1/a²)` with
    /// `H'(w) = C i*² s^(−5/4)`, so `F(i*, a) − F(i*, a*) =
    /// −H'(ξ) (a + a*)/(a² a*²) Δa`; at fixed `a`, `F = G(i²)` with
    /// `G'(u) = (C/a²) s^(−5/4)`, so `F(i, a) − F(i*, a) = G'(ξ)(i + i*) Δi`
    /// (`ξ` between the end values, so `s` over the box). The sums `a + a*`,
    /// `i + i*` halve the relative width of the plain partials' `a`, `i`.
    /// Returns `(θ_a, θ_i)`.
    pub(crate) fn force_steps(
        &self,
        i_star: Interval,
        i: Interval,
        a_star: Interval,
        a: Interval,
    ) -> (Interval, Interval) {
        let s54 = |s: Interval| s.sqrt().sqrt().recip() / s;
        let (s_a, _, _) = self.sat(i_star, a);
        let da = -(self.c * i_star.sqr() * s54(s_a) * (a + a_star) / (a.sqr() * a_star.sqr()));
        let (s, _, _) = self.sat(i, a);
        let di = self.c / a.sqr() * s54(s) * (i + i_star);
        (da, di)
    }

    /// The current rate's increments along `(i*, a*, 0, u*) → (i*, a*, 0, v)
    /// → (i*, a, 0, v) → (i, a, 0, v) → (i, a, ȧ, v)`: `∂g/∂v = 1/L_inc`
    /// at the equilibrium point itself, `∂g/∂a` at `i = i*`, `ȧ = 0`,
    /// `∂g/∂i` at `ȧ = 0`, and the exact `i/a` of the term linear in `ȧ`.
    /// Returns `(θ_v, θ_a, θ_i, θ_ȧ)`.
    pub(crate) fn rate_steps(
        &self,
        i_star: Interval,
        i: Interval,
        a_star: Interval,
        a: Interval,
        v: Interval,
    ) -> [Interval; 4] {
        let (inv_l, _) = self.inv_inductance(i_star, a_star);
        let zero = Interval::point(0.0);
        let [_, da, _, _] = self.rate_partials(i_star, a, zero, v);
        let [di, _, dadot, _] = self.rate_partials(i, a, zero, v);
        [inv_l, da, di, dadot]
    }

    /// `1/L_inc = a/(2C) s^(9/8)` and `s^(1/8)`.
    pub(crate) fn inv_inductance(&self, i: Interval, a: Interval) -> (Interval, Interval) {
        let (s, _, _) = self.sat(i, a);
        let s8 = s.sqrt().sqrt().sqrt();
        (a / (self.c * 2.0) * s * s8, s8)
    }

    /// Partials of `g = (v − R i)/L_inc + (i/a) ȧ`: `(∂i, ∂a, ∂ȧ, ∂v)`.
    pub(crate) fn rate_partials(
        &self,
        i: Interval,
        a: Interval,
        a_dot: Interval,
        v: Interval,
    ) -> [Interval; 4] {
        let (s, q4, q4_over_i) = self.sat(i, a);
        let s8 = s.sqrt().sqrt().sqrt();
        let two_c = self.c * 2.0;
        let drive = v - self.r * i;
        let di = a / two_c * s8 * (-(self.r * s) + drive * q4_over_i * 9.0) + a_dot / a;
        let da = drive / two_c * s8 * (Interval::point(1.0) - q4 * 8.0) - i * a_dot / a.sqr();
        let dadot = i / a;
        let dv = a / two_c * s * s8;
        [di, da, dadot, dv]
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
    (data.force(i, a), data.flux(i, a))
}

/// `2C` over the spread (for the freewheel decay rate `R a_min / (2C)`).
pub fn two_c(model: &ModuleModel, spread: &Spread) -> Interval {
    Data::new(model, spread).c * 2.0
}
