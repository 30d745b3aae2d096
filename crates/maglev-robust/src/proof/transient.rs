//! The fault transient: the failed magnets' lift as a bounded, decaying
//! disturbance, and the comparison bound that keeps the state in the
//! certified ellipsoid.
//!
//! In flux linkage the coil is `dψ/dt = v − R i` and the force is
//! `F = ψ²/(4C)` (saturation included, [`maglev_model::Magnet`]), so a failed
//! channel's lift depends on `ψ` alone and `ψ` never increases once the
//! chopper no longer drives it:
//!
//! * coil break (`magnet_open`): `F = 0` at once;
//! * gate-drive loss: `dψ/dt = −U_dc − R i ≤ −U_dc` while `i > 0`, so
//!   `ψ(t) ≤ ψ0 − U_dc t`, the window ends by `T = ψ0/U_dc` and
//!   `F(t) ≤ F0 (1 − t/T)²₊`;
//! * one switch open (freewheel at 0 V): `dψ/dt = −R i` with
//!   `i = ψ/L_sec ≥ ψ a/(2C)` (the secant inductance never exceeds the ideal
//!   `2C/a`), so on the box (`a ≥ a_min`) `ψ(t) ≤ ψ0 e^{−λ_ψ t}`,
//!   `λ_ψ = R a_min/(2C)`, and `F(t) ≤ F0 e^{−2λ_ψ t}`.
//!
//! With `V = eᵀQ⁻¹e` and the LMI's `V̇ ≤ −2λV + 2√V ‖Q^{-1/2}(r + G_w w)‖` on
//! the ellipsoid, `d√V/dt ≤ −λ√V + β_r + β_w φ(t)` where `β_r` bounds the
//! residual `r = f(x*)` and `β_w φ(t)` the lift (the norm is convex in `w`,
//! so its maximum over `w ∈ [0, F0 φ(t)]` is at a vertex). By comparison,
//! `√V(t) ≤ max(√V(0), β_r/λ) + β_w Φ` with
//! `Φ = sup_t ∫_0^t e^{−λ(t−s)} φ(s) ds`. If that bound is below 1 the state
//! cannot reach the ellipsoid's boundary (at the first time it would, the
//! bound, valid up to then, says it is inside): it stays in the ellipsoid,
//! hence in the box, for all time.

/// An upper bound of the lift `F = ψ²/(4C)` (N) of a failed magnet whose
/// flux linkage is at most `psi` (Wb), for every force constant at least
/// `force_constant_lo`.
pub fn lift_bound(psi: f64, force_constant_lo: f64) -> f64 {
    use super::interval::Interval;
    (Interval::point(psi).sqr() / (Interval::point(force_constant_lo) * 4.0)).hi
}

/// The shape `φ` of the failed lift's bound `F0 φ(t)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "window", rename_all = "snake_case")]
pub enum Window {
    /// No lift after the fault.
    None,
    /// `φ = (1 − t/T)²` on `[0, T]`, then 0.
    Quadratic { duration: f64 },
    /// `φ = e^{−μ t}`.
    Exponential { rate: f64 },
}

/// An upper bound of `Φ = sup_t ∫_0^t e^{−λ(t−s)} φ(s) ds` (s).
pub fn phi_bound(window: Window, lambda: f64) -> f64 {
    match window {
        Window::None => 0.0,
        // e^{−λ(t−s)} ≤ 1 and ∫_0^T (1 − s/T)² ds = T/3.
        Window::Quadratic { duration } => (duration / 3.0).next_up().next_up(),
        Window::Exponential { rate } => {
            // ∫ ≤ min(1/λ, 1/μ) always (drop either exponential). The exact
            // supremum is (1/λ) ρ^{ρ/(1−ρ)}, ρ = μ/λ (at t* = ln(λ/μ)/(λ−μ));
            // libm's ln/exp are within a few ulps, so a relative 2⁻²⁰ on top
            // is a bound.
            let simple = (1.0 / lambda).max(0.0).min(1.0 / rate).next_up();
            let rho = rate / lambda;
            let exact = if (rho - 1.0).abs() < 1e-6 {
                1.0 / (std::f64::consts::E * lambda)
            } else {
                (rho.ln() * rho / (1.0 - rho)).exp() / lambda
            };
            // For |ρ − 1| < 1e-6 the exact value is e⁻¹(1 − (ρ−1)/2 + …)/λ,
            // within 5e-7 relative of 1/(eλ): inside the 2⁻²⁰ below.
            let exact = exact * (1.0 + 1.0 / 1_048_576.0);
            if exact.is_finite() {
                exact.min(simple)
            } else {
                simple
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_window_matches_its_supremum() {
        // λ = 2, μ = 1: I(t) = e^{−t} − e^{−2t}, maximal 1/4 at t = ln 2.
        let phi = phi_bound(Window::Exponential { rate: 1.0 }, 2.0);
        assert!((0.25..0.25 * (1.0 + 1e-5)).contains(&phi), "{phi}");
        let phi = phi_bound(Window::Exponential { rate: 3.0 }, 3.0);
        assert!(phi >= 1.0 / (3.0 * std::f64::consts::E));
        assert_eq!(phi_bound(Window::None, 1.0), 0.0);
    }
}
