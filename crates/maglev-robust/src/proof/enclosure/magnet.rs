//! The saturating magnet law in outward-rounded interval arithmetic: the
//! force, the incremental inductance and the current rate with their
//! partials, and their increments along the enclosure's paths. One law
//! serves the module's proofs and the coupled vehicle's.

use crate::proof::interval::Interval;
use maglev_model::Magnet;

/// The constants of [`Magnet`] as intervals (the force constant over the
/// parameter spread).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MagnetLaw {
    pub(crate) c: Interval,
    pub(crate) r: Interval,
    pub(crate) fs: Interval,
}

impl MagnetLaw {
    /// `magnet` with its force constant scaled by `force_factor`.
    pub(crate) fn new(magnet: &Magnet, force_factor: Interval) -> Self {
        Self {
            c: Interval::point(magnet.force_constant) * force_factor,
            r: Interval::point(magnet.resistance),
            fs: Interval::point(magnet.saturation_force),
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
