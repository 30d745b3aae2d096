//! One electromagnet: force law with iron saturation, flux linkage and the
//! coil circuit.

use crate::units::Gap;

/// Vacuum permeability (H/m).
pub const MU0: f64 = 4.0e-7 * std::f64::consts::PI;

/// Standard gravity (m/s²).
pub const G: f64 = 9.81;

/// Saturation flux density of the magnet iron (T) when a parameter file
/// gives none: the knee of a non-oriented electrical steel's B–H curve
/// (M270-50A needs about 5 kA/m for 1.6 T and ten times that for 1.8 T),
/// above which the iron's permeability collapses.
pub const ELECTRICAL_STEEL_SATURATION: f64 = 1.6;

/// A U-shaped lifting electromagnet under a ferromagnetic rail.
///
/// Well below saturation the force law is the ideal one of the seeds,
/// `F = C i² / a²` with `C = μ0 N² A / 4`, and the flux linkage is
/// `ψ = L(a) i` with `L(a) = 2C / a`. The air-gap flux density
/// `B = μ0 N i / (2a)` of that law is limited by the iron: the flux linkage
/// saturates smoothly at `ψ_s = 2 √(C F_s)`,
///
/// `ψ = ψ_lin (1 + x⁸)^(−1/8)`, `x = ψ_lin / ψ_s`, `ψ_lin = 2C i / a`,
///
/// and the force is the air-gap flux's, `F = ψ² / (4C)`, so it never exceeds
/// the saturation force `F_s = A B_s² / μ0` however small the gap or large
/// the current. In force terms `F = F_lin (1 + q⁴)^(−1/4)` with
/// `F_lin = C i²/a²` and `q = F_lin / F_s = x²`. The eighth power keeps the
/// law within 0.07 % of the ideal one up to half the saturation flux (the
/// CMS-3 module runs at 0.66 T of 1.6 T), and every function here is smooth.
///
/// ```
/// use maglev_model::{Gap, Magnet};
/// let m = Magnet::from_coil(324.0, 0.021, 0.5);
/// let f = m.force(26.0, Gap::from_mm(8.0));
/// assert!((f - 7314.0).abs() < 1.0); // a quarter of the CMS-3 module's load
/// // However hard the coil is driven, the iron bounds the force.
/// assert!(m.force(600.0, Gap::from_mm(1.0)) <= m.saturation_force);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Magnet {
    /// Force constant `C` (N·m²/A²).
    pub force_constant: f64,
    /// Coil resistance (Ω).
    pub resistance: f64,
    /// Saturation force `F_s = A B_s² / μ0` (N); `f64::INFINITY` is ideal
    /// iron (the seeds' law).
    pub saturation_force: f64,
}

impl Magnet {
    /// A magnet of `turns` turns on a pole face of `pole_area` m², iron
    /// saturating at [`ELECTRICAL_STEEL_SATURATION`].
    pub fn from_coil(turns: f64, pole_area: f64, resistance: f64) -> Self {
        Self {
            force_constant: MU0 * turns * turns * pole_area / 4.0,
            resistance,
            saturation_force: saturation_force(pole_area, ELECTRICAL_STEEL_SATURATION),
        }
    }

    /// The same magnet with ideal (never saturating) iron.
    pub fn ideal(self) -> Self {
        Self {
            saturation_force: f64::INFINITY,
            ..self
        }
    }

    /// `q = F_lin / F_s`, the ideal law's force as a fraction of the bound.
    #[inline]
    fn saturation_ratio(&self, i: f64, a: f64) -> f64 {
        self.force_constant * i * i / (a * a * self.saturation_force)
    }

    /// Attractive force (N, upwards on the magnet) at current `i` and gap `a`.
    #[inline]
    pub fn force(&self, i: f64, a: Gap) -> f64 {
        let a = a.m();
        let q = self.saturation_ratio(i, a);
        self.force_constant * i * i / (a * a) * root4(1.0 + q * q * q * q)
    }

    /// The ideal iron's inductance `2C/a` (H): the flux linkage per ampere
    /// well below saturation.
    #[inline]
    pub fn inductance(&self, a: Gap) -> f64 {
        2.0 * self.force_constant / a.m()
    }

    /// Flux linkage `ψ` (Wb) at current `i` and gap `a`.
    #[inline]
    pub fn flux_linkage(&self, i: f64, a: Gap) -> f64 {
        let q = self.saturation_ratio(i, a.m());
        self.inductance(a) * i * root8_1p(q * q * q * q)
    }

    /// The flux linkage at which the iron saturates, `ψ_s = 2 √(C F_s)` (Wb);
    /// the same at every gap.
    #[inline]
    pub fn saturation_flux(&self) -> f64 {
        2.0 * (self.force_constant * self.saturation_force).sqrt()
    }

    /// The current that carries flux linkage `psi` at gap `a`: the inverse
    /// of [`Magnet::flux_linkage`], `ψ_lin = ψ (1 − y⁸)^(−1/8)` with
    /// `y = ψ/ψ_s`. Infinite at and above `ψ_s`.
    #[inline]
    pub fn current_for_flux(&self, psi: f64, a: Gap) -> f64 {
        psi / self.inductance(a) * unsaturation(psi / self.saturation_flux())
    }

    /// Incremental inductance `∂ψ/∂i = (2C/a) (1 + q⁴)^(−9/8)` (H).
    #[inline]
    pub fn incremental_inductance(&self, i: f64, a: Gap) -> f64 {
        let q = self.saturation_ratio(i, a.m());
        let q4 = q * q * q * q;
        self.inductance(a) * root8_1p(q4) / (1.0 + q4)
    }

    /// `(∂L/∂i, ∂L/∂a)` of the incremental inductance (H/A, H/m): what
    /// the circuit's `di/dt = (v − R i + L i ȧ/a)/L` needs for its slope away
    /// from an equilibrium, where the bracket is not zero. With
    /// `s = 1 + q⁴`: `∂L/∂i = −9 L q⁴/(i s)`, `∂L/∂a = (L/a)(9 q⁴/s − 1)`.
    pub fn incremental_inductance_slopes(&self, i: f64, a: Gap) -> (f64, f64) {
        let a = a.m();
        let q = self.saturation_ratio(i, a);
        let q3 = q * q * q;
        let s = 1.0 + q3 * q;
        let l = self.incremental_inductance(i, Gap::from_m(a));
        // q⁴/i written as q³ (q/i): finite at i = 0.
        let q_per_i = self.force_constant * i / (a * a * self.saturation_force);
        (
            -9.0 * l * q3 * q_per_i / s,
            l / a * (9.0 * q3 * q / s - 1.0),
        )
    }

    /// Motional back-EMF coefficient `−∂ψ/∂a = (2C i/a²) (1 + q⁴)^(−9/8)`
    /// (V·s/m): the voltage a gap opening at 1 m/s induces.
    pub fn back_emf(&self, i: f64, a: Gap) -> f64 {
        self.incremental_inductance(i, a) * i / a.m()
    }

    /// Current sensitivity `∂F/∂i = (2 C i / a²) (1 + q⁴)^(−5/4)` (N/A):
    /// the seed's `k_i`.
    pub fn k_i(&self, i: f64, a: Gap) -> f64 {
        let a = a.m();
        2.0 * self.force_constant * i / (a * a) * self.force_slope(i, a)
    }

    /// Gap stiffness `−∂F/∂a = (2 C i² / a³) (1 + q⁴)^(−5/4)` (N/m): the
    /// seed's `k_z`.
    pub fn k_z(&self, i: f64, a: Gap) -> f64 {
        let a = a.m();
        2.0 * self.force_constant * i * i / (a * a * a) * self.force_slope(i, a)
    }

    /// `∂F/∂F_lin = (1 + q⁴)^(−5/4)`.
    fn force_slope(&self, i: f64, a: f64) -> f64 {
        let q = self.saturation_ratio(i, a);
        let s = 1.0 + q * q * q * q;
        root4(s) / s
    }

    /// The current that carries `force` at gap `a`: `F_lin = F (1 − (F/F_s)⁴)^(−1/4)`,
    /// `i = a √(F_lin / C)`. Infinite for a force the iron cannot give.
    pub fn current_for(&self, force: f64, a: Gap) -> f64 {
        let f = force.max(0.0);
        let r = f / self.saturation_force;
        let r4 = (r * r) * (r * r);
        if r4 >= 1.0 {
            return f64::INFINITY;
        }
        let linear = f * root4(1.0 - r4);
        a.m() * (linear / self.force_constant).sqrt()
    }

    /// `di/dt` from `v = R i + dψ/dt`, `dψ/dt = (∂ψ/∂i) di/dt + (∂ψ/∂a) da/dt`.
    pub fn current_rate(&self, v: f64, i: f64, a: Gap, a_dot: f64) -> f64 {
        let l = self.incremental_inductance(i, a);
        (v - self.resistance * i + l * i / a.m() * a_dot) / l
    }
}

/// `F_s = A B_s² / μ0` (N) for a magnet of pole area `A` (m²) whose iron
/// saturates at `B_s` (T).
pub fn saturation_force(pole_area: f64, flux_density: f64) -> f64 {
    pole_area * flux_density * flux_density / MU0
}

/// `(1 − y⁸)^(−1/8)` for `y = ψ/ψ_s`: the current that carries a flux
/// over the ideal iron's current for it; infinite at and above `y = 1`.
#[inline]
pub fn unsaturation(y: f64) -> f64 {
    unsaturation_capped(y, 1.0)
}

/// [`unsaturation`] with `y⁸` held at or below `y8_max` (finite for
/// `y8_max < 1`).
#[inline]
pub fn unsaturation_capped(y: f64, y8_max: f64) -> f64 {
    let y2 = y * y;
    let y8 = (y2 * y2) * (y2 * y2);
    root8_1p(-y8.min(y8_max))
}

/// `s^(−1/4)` by two square roots (the innermost loops call it).
#[inline]
fn root4(s: f64) -> f64 {
    1.0 / s.sqrt().sqrt()
}

/// Below this `|u|` [`root8_1p`] sums its binomial series (2⁻⁸: `q < 0.25`,
/// a quarter of the saturation force, which covers the operating points).
pub const ROOT8_SERIES_BOUND: f64 = 1.0 / 256.0;

/// `(1 + u)^(−1/8)`, the saturation factor of the force law at `u = q⁴` and
/// its inverse at `u = −y⁸`. The coil step evaluates it three times per
/// magnet and electrical step; three dependent square roots and a division
/// were most of a run's time. Near the operating points (`|u| ≤ 2⁻⁸`) the
/// binomial series to `u⁶` (truncation `< 4e-19`) replaces them, evaluated
/// in Estrin's form for a short dependency chain; it agrees with the square
/// roots to round-off (a few units in the last place, tested below).
#[inline]
pub fn root8_1p(u: f64) -> f64 {
    if u.abs() > ROOT8_SERIES_BOUND {
        return 1.0 / (1.0 + u).sqrt().sqrt().sqrt();
    }
    root8_1p_series(u)
}

/// The series of [`root8_1p`] alone, valid for `|u| ≤`
/// [`ROOT8_SERIES_BOUND`]: without the branch, a loop over many magnets
/// that checks the bound itself can run it on all of them at once.
#[inline]
pub fn root8_1p_series(u: f64) -> f64 {
    // c_k = binom(−1/8, k) = c_{k−1} (−1/8 − (k−1))/k.
    const C1: f64 = -1.0 / 8.0;
    const C2: f64 = C1 * (-9.0 / 8.0) / 2.0;
    const C3: f64 = C2 * (-17.0 / 8.0) / 3.0;
    const C4: f64 = C3 * (-25.0 / 8.0) / 4.0;
    const C5: f64 = C4 * (-33.0 / 8.0) / 5.0;
    const C6: f64 = C5 * (-41.0 / 8.0) / 6.0;
    let u2 = u * u;
    let u4 = u2 * u2;
    (1.0 + C1 * u) + u2 * (C2 + C3 * u) + u4 * ((C4 + C5 * u) + C6 * u2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cms3() -> Magnet {
        Magnet::from_coil(324.0, 0.021, 0.5)
    }

    /// Central difference of `f` at `x` with step `h`.
    fn diff(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    #[test]
    fn saturated_law_is_the_ideal_law_at_the_operating_points() {
        // The CMS-3 module hangs at 8 mm on 26 A; ±1 mm at that current.
        let (m, ideal) = (cms3(), cms3().ideal());
        for mm in [7.0, 8.0, 9.0] {
            let a = Gap::from_mm(mm);
            let rel = m.force(26.0, a) / ideal.force(26.0, a) - 1.0;
            assert!(rel < 0.0 && rel > -1e-3, "{mm} mm: {rel:e}");
            let rel = m.flux_linkage(26.0, a) / ideal.flux_linkage(26.0, a) - 1.0;
            assert!(rel < 0.0 && rel > -1e-3, "{mm} mm: {rel:e}");
        }
    }

    #[test]
    fn force_is_bounded_by_the_saturation_force() {
        let m = cms3();
        // 42.8 kN: a 0.021 m² pole at 1.6 T.
        assert!(
            (m.saturation_force - 42_781.0).abs() < 1.0,
            "{}",
            m.saturation_force
        );
        let mut last = 0.0;
        for mm in [16.0, 8.0, 4.0, 2.0, 1.0, 0.3, 0.01] {
            let f = m.force(660.0, Gap::from_mm(mm));
            // Never above the bound; rising until it rounds to it.
            assert!(f <= m.saturation_force && f >= last, "{mm} mm: {f}");
            last = f;
        }
        // Deep in saturation the bound is approached: q = 1e4 leaves 1e-16.
        assert!(m.force(660.0, Gap::from_mm(0.01)) > 0.999 * m.saturation_force);
        assert!(m.force(0.0, Gap::from_mm(8.0)) == 0.0);
    }

    #[test]
    fn derivatives_are_those_of_the_law() {
        let m = cms3();
        // The operating point (q = 0.17), the knee (q = 1) and beyond it.
        for (i, mm) in [(26.0, 8.0), (63.0, 8.0), (40.0, 4.0), (30.0, 2.0)] {
            let a = Gap::from_mm(mm);
            let am = a.m();
            // Central differences at h = 1e-5 of the argument: truncation
            // ~ h² f'''/6 ≲ 1e-9 and round-off ~ 1e-16/1e-5 = 1e-11 of the
            // natural scale of each derivative (F/i, F/a, ψ/i, ψ/a).
            let (f, psi) = (m.force(i, a), m.flux_linkage(i, a));
            let close = |x: f64, y: f64, scale: f64| (x - y).abs() < 1e-7 * scale;
            let k_i = diff(|i| m.force(i, a), i, 1e-5 * i);
            assert!(close(m.k_i(i, a), k_i, f / i), "k_i at {i} A {mm} mm");
            let k_z = -diff(|x| m.force(i, Gap::from_m(x)), am, 1e-5 * am);
            assert!(close(m.k_z(i, a), k_z, f / am), "k_z at {i} A {mm} mm");
            let l = diff(|i| m.flux_linkage(i, a), i, 1e-5 * i);
            assert!(close(m.incremental_inductance(i, a), l, psi / i));
            let e = -diff(|x| m.flux_linkage(i, Gap::from_m(x)), am, 1e-5 * am);
            assert!(close(m.back_emf(i, a), e, psi / am));
            // The inductance's slopes, on its own scales L/i and L/a.
            let l = m.incremental_inductance(i, a);
            let (dl_di, dl_da) = m.incremental_inductance_slopes(i, a);
            let li = diff(|i| m.incremental_inductance(i, a), i, 1e-5 * i);
            assert!(close(dl_di, li, l / i), "dL/di at {i} A {mm} mm");
            let la = diff(
                |x| m.incremental_inductance(i, Gap::from_m(x)),
                am,
                1e-5 * am,
            );
            assert!(close(dl_da, la, l / am), "dL/da at {i} A {mm} mm");
            // The force is the flux's, ψ²/(4C), and the inverses invert.
            let f = psi * psi / (4.0 * m.force_constant);
            assert!((f / m.force(i, a) - 1.0).abs() < 1e-13);
            assert!((m.current_for_flux(psi, a) / i - 1.0).abs() < 1e-12);
            assert!((m.current_for(m.force(i, a), a) / i - 1.0).abs() < 1e-12);
        }
        assert_eq!(
            m.current_for_flux(m.saturation_flux(), Gap::from_mm(8.0)),
            f64::INFINITY
        );
        assert_eq!(
            m.current_for(m.saturation_force, Gap::from_mm(8.0)),
            f64::INFINITY
        );
    }

    #[test]
    fn eighth_root_series_is_the_square_roots() {
        // Across the series' range and past both of its ends.
        let chain = |u: f64| 1.0 / (1.0 + u).sqrt().sqrt().sqrt();
        let bound = ROOT8_SERIES_BOUND;
        for k in -2000..=2000 {
            let u = bound * k as f64 / 1000.0;
            let (fast, slow) = (root8_1p(u), chain(u));
            assert!(
                (fast / slow - 1.0).abs() < 4.0 * f64::EPSILON,
                "{u}: {fast} vs {slow}"
            );
        }
        assert_eq!(root8_1p(0.0), 1.0);
        assert_eq!(unsaturation(0.0), 1.0);
    }

    #[test]
    fn ideal_iron_is_the_seeds_law() {
        let m = cms3().ideal();
        let (i, a) = (26.0, Gap::from_mm(8.0));
        let c = m.force_constant;
        assert_eq!(m.force(i, a), c * i * i / (0.008 * 0.008));
        assert_eq!(m.incremental_inductance(i, a), m.inductance(a));
        assert!((m.k_i(i, a) - 2.0 * c * i / 0.008f64.powi(2)).abs() < 1e-9);
    }
}
