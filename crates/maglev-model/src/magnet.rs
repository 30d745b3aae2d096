//! One electromagnet: force law, inductance and the coil circuit.

use crate::units::Gap;

/// Vacuum permeability (H/m).
pub const MU0: f64 = 4.0e-7 * std::f64::consts::PI;

/// Standard gravity (m/s²).
pub const G: f64 = 9.81;

/// A U-shaped lifting electromagnet under a ferromagnetic rail.
///
/// The force law is the ideal one of the seeds: `F = C i² / a²` with
/// `C = μ0 N² A / 4`, and the inductance `L(a) = 2C / a`.
///
/// ```
/// use maglev_model::{Gap, Magnet};
/// let m = Magnet::from_coil(324.0, 0.021, 0.5);
/// let f = m.force(26.0, Gap::from_mm(8.0));
/// assert!((f - 7316.0).abs() < 1.0); // a quarter of the CMS-3 module's load
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Magnet {
    /// Force constant `C` (N·m²/A²).
    pub force_constant: f64,
    /// Coil resistance (Ω).
    pub resistance: f64,
}

impl Magnet {
    /// A magnet of `turns` turns on a pole face of `pole_area` m².
    pub fn from_coil(turns: f64, pole_area: f64, resistance: f64) -> Self {
        Self {
            force_constant: MU0 * turns * turns * pole_area / 4.0,
            resistance,
        }
    }

    /// Attractive force (N, upwards on the magnet) at current `i` and gap `a`.
    pub fn force(&self, i: f64, a: Gap) -> f64 {
        let a = a.m();
        self.force_constant * i * i / (a * a)
    }

    /// Coil inductance `2C/a` (H).
    pub fn inductance(&self, a: Gap) -> f64 {
        2.0 * self.force_constant / a.m()
    }

    /// Current sensitivity `∂F/∂i = 2 C i / a²` (N/A): the seed's `k_i`.
    pub fn k_i(&self, i: f64, a: Gap) -> f64 {
        let a = a.m();
        2.0 * self.force_constant * i / (a * a)
    }

    /// Gap stiffness `-∂F/∂a = 2 C i² / a³` (N/m): the seed's `k_z`.
    pub fn k_z(&self, i: f64, a: Gap) -> f64 {
        let a = a.m();
        2.0 * self.force_constant * i * i / (a * a * a)
    }

    /// The current that carries `force` at gap `a`.
    pub fn current_for(&self, force: f64, a: Gap) -> f64 {
        a.m() * (force.max(0.0) / self.force_constant).sqrt()
    }

    /// `di/dt` from `v = R i + L(a) di/dt − (2 C i / a²) da/dt`.
    pub fn current_rate(&self, v: f64, i: f64, a: Gap, a_dot: f64) -> f64 {
        (v - self.resistance * i + self.k_i(i, a) * a_dot) / self.inductance(a)
    }
}
