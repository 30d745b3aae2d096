//! The coil circuit of one magnet, advanced exactly over a piece of a step.
//!
//! `v = R i + d(L i)/dt` with `L(a) = 2C/a` ([`Magnet::inductance`]) is, in
//! the flux linkage `ψ = L(a) i`, the linear equation `dψ/dt = v − (R/L) ψ`:
//! the back-EMF `(2 C i/a²) da/dt` is the change of `i = ψ/L(a)` with the gap
//! at constant flux. With the voltage and `R/L` held over a piece (the gap at
//! its midpoint), `ψ` relaxes exponentially towards `v L/R`: exact for a
//! frozen gap, unconditionally stable, second order in the gap's motion.
//! The force law `F = C i²/a²` ([`Magnet::force`]) is, in the flux,
//! `ψ²/(4C)`: the step takes the mean of its two ends (exact to second order)
//! in that form, which needs two divisions where the current form needs
//! seven (the coil step is the innermost loop of a run). Gaps go through the
//! reduced models' [`ContactLaw::floor`], so both see the same force law near
//! the rail.

use maglev_model::contact::ContactLaw;
use maglev_model::magnet::{root8_1p, root8_1p_series, unsaturation_capped, ROOT8_SERIES_BOUND};
use maglev_model::{Gap, Magnet};

mod batch;
pub use batch::{Advances, Batch};

/// What a piece of a step did to a coil.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advance {
    /// Current at the end of the piece (A).
    pub current: f64,
    /// Force at the start of the piece (N), upwards.
    pub force: f64,
    /// `∫ F dt` over the piece (N·s), upwards.
    pub impulse: f64,
    /// `∫ v dt` actually across the coil (V·s): 0 while the diodes block.
    pub volt_seconds: f64,
}

impl Advance {
    /// A broken coil: no current, no force.
    pub const OPEN: Advance = Advance {
        current: 0.0,
        force: 0.0,
        impulse: 0.0,
        volt_seconds: 0.0,
    };
}

/// One magnet's circuit: the force law and the gap floor near the rail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coil {
    pub magnet: Magnet,
    pub contact: ContactLaw,
}

impl Coil {
    pub fn gap(&self, a: f64) -> Gap {
        self.contact.floor(a)
    }

    /// Attractive force (N) at current `i` and gap `a` (m).
    pub fn force(&self, i: f64, a: f64) -> f64 {
        self.magnet.force(i, self.gap(a))
    }

    /// Advances the current `i0` over `dt` at voltage `v`, the gap moving
    /// from `a0` to `a1`. The freewheel diodes keep `i ≥ 0`: a negative
    /// voltage drives the current to zero, where it stays.
    pub fn advance(&self, i0: f64, v: f64, a0: f64, a1: f64, dt: f64) -> Advance {
        self.stepper().advance(i0, v, a0, a1, dt)
    }

    /// The coil with the constants of its step worked out, for a loop that
    /// advances it many times.
    pub fn stepper(&self) -> Stepper {
        let m = &self.magnet;
        let psi_s = m.saturation_flux();
        Stepper {
            coil: *self,
            two_c: 2.0 * m.force_constant,
            inv_two_c: 0.5 / m.force_constant,
            c_over_fs: m.force_constant / m.saturation_force,
            psi_s,
            inv_psi_s: 1.0 / psi_s,
            unsaturation_cap: unsaturate(1.0),
        }
    }
}

/// A [`Coil`] with the constants of [`Coil::advance`] (square roots and
/// divisions) worked out once rather than at every magnet and step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stepper {
    coil: Coil,
    /// `2C` (N·m²/A²) and its inverse.
    two_c: f64,
    inv_two_c: f64,
    /// `C/F_s` (m²/A²): `q = (C/F_s)(i/a)²`; 0 for ideal iron.
    c_over_fs: f64,
    /// The saturation flux `ψ_s` (Wb) and its inverse.
    psi_s: f64,
    inv_psi_s: f64,
    /// The largest factor [`unsaturate`] gives (56).
    unsaturation_cap: f64,
}

/// How a step evaluates its saturation factors and its relaxation: the
/// library functions, valid everywhere ([`Exact`]), or their series alone,
/// valid near the operating points but free of branches ([`Series`]).
trait Evaluation {
    /// `(1 + u)^(−1/8)`.
    fn root8_1p(u: f64) -> f64;
    /// `φ(x) = (1 − e^{−x})/x`.
    fn relax(x: f64) -> f64;
}

/// [`root8_1p`] and [`relax`]: their series where those hold, the roots
/// and the exponential beyond.
enum Exact {}

/// [`root8_1p_series`] and [`relax_series`] alone: the caller checks that
/// the arguments lay within their bounds.
enum Series {}

impl Evaluation for Exact {
    #[inline(always)]
    fn root8_1p(u: f64) -> f64 {
        root8_1p(u)
    }
    #[inline(always)]
    fn relax(x: f64) -> f64 {
        relax(x)
    }
}

impl Evaluation for Series {
    #[inline(always)]
    fn root8_1p(u: f64) -> f64 {
        root8_1p_series(u)
    }
    #[inline(always)]
    fn relax(x: f64) -> f64 {
        relax_series(x)
    }
}

/// `(1 − y⁸)^(−1/8)` with `y⁸` held 1e-14 below saturation ([`unsaturate`])
/// by `E`, and the `y⁸` it was evaluated at.
#[inline(always)]
fn unsaturation<E: Evaluation>(y: f64) -> (f64, f64) {
    let y2 = y * y;
    let y8 = ((y2 * y2) * (y2 * y2)).min(1.0 - 1e-14);
    (E::root8_1p(-y8), y8)
}

/// The part of a step that [`Stepper::advance`] and its common case share:
/// the flux at the start and, by the exponential step, at the end.
struct Flux {
    /// The floored gaps at the end and the midpoint (m).
    g1: f64,
    gm: f64,
    /// Flux linkage at the start and, before the saturated step and the
    /// diodes, at the end (Wb).
    psi0: f64,
    psi1: f64,
    /// `R dt/L` at mid-step.
    x: f64,
    /// `(1 + u)^(−1/8)`'s arguments at the start and at mid-step.
    u0: f64,
    u_half: f64,
    lambda: f64,
}

impl Stepper {
    /// [`Coil::advance`].
    pub fn advance(&self, i0: f64, v: f64, a0: f64, a1: f64, dt: f64) -> Advance {
        let f = self.flux::<Exact>(i0, v, a0, a1, dt);
        let (psi0, psi_s) = (f.psi0, self.psi_s);
        let mut psi1 = f.psi1;
        if v > 0.0 && psi1.max(psi0) > 0.9 * psi_s {
            // Near saturation the current grows ever more steeply with the
            // flux, and a frozen R/L over- or undershoots: take the step
            // implicitly there (the trapezoidal rule, second order like the
            // exponential step it replaces).
            psi1 = self.coil.saturated_step(psi0, v, Gap::from_m(f.gm), dt);
        }
        let mut conducting = dt;
        if psi1 < 0.0 {
            // The current reaches zero at t* and the diodes block after it;
            // ψ relaxes towards v/λ < 0.
            let psi_inf = v / f.lambda;
            conducting = if psi0 > 0.0 {
                ((psi0 - psi_inf) / -psi_inf).ln() / f.lambda
            } else {
                0.0
            };
            psi1 = 0.0;
        }
        self.end::<Exact>(&f, psi1, v, conducting, dt).0
    }

    /// [`Stepper::advance`] in its common case, without a branch: the
    /// saturation factors and the relaxation summed by their series, the
    /// flux below 0.9 of saturation when the voltage raises it, and the
    /// current staying above zero. Returns the step and whether the case
    /// held; where it held the step is `advance`'s to the bit (the same
    /// code, with the series in place of the functions that would have
    /// summed them; tested below).
    #[inline(always)]
    fn common(&self, i0: f64, v: f64, a0: f64, a1: f64, dt: f64) -> (Advance, bool) {
        let f = self.flux::<Series>(i0, v, a0, a1, dt);
        let (adv, u1) = self.end::<Series>(&f, f.psi1, v, dt, dt);
        let series = f.u0 <= ROOT8_SERIES_BOUND
            && f.u_half <= ROOT8_SERIES_BOUND
            && u1 <= ROOT8_SERIES_BOUND
            && f.x < RELAX_SERIES_BOUND;
        let unsaturated = v <= 0.0 || f.psi1.max(f.psi0) <= 0.9 * self.psi_s;
        (adv, series & unsaturated & (f.psi1 >= 0.0))
    }

    /// The flux over a step by the exponential step (see the module's doc).
    #[inline(always)]
    fn flux<E: Evaluation>(&self, i0: f64, v: f64, a0: f64, a1: f64, dt: f64) -> Flux {
        let coil = &self.coil;
        let (g0, g1) = (coil.gap(a0).m(), coil.gap(a1).m());
        let gm = coil.gap(0.5 * (a0 + a1)).m();
        // ψ0 = [`Magnet::flux_linkage`] at i0: the ideal iron's `2C i/a`
        // times the saturation factor `(1 + q⁴)^(−1/8)`, `q = (C/F_s)(i/a)²`.
        let i0 = i0.max(0.0);
        let inv_a = 1.0 / g0;
        let linear0 = self.two_c * inv_a * i0;
        let q = self.c_over_fs * (i0 * inv_a) * (i0 * inv_a);
        let u0 = (q * q) * (q * q);
        let r0 = E::root8_1p(u0);
        let psi0 = linear0 * r0;
        // R/L at the midpoint gap, L = ψ/i the secant inductance: the ideal
        // iron's `2C/a` over the saturation factor at the flux of mid-step
        // (an Euler half step predicts it: second order, like the gap).
        let lambda_ideal = coil.magnet.resistance * gm * self.inv_two_c;
        // The factor at ψ0, `unsaturate(ψ0/ψ_s)`, is `1/r0`, so the flux's
        // resistive decay there is `λ_ideal ψ_lin`: no root or division,
        // `unsaturate`'s cap kept.
        let capped = lambda_ideal * self.unsaturation_cap * psi0;
        let decay0 = if r0 * self.unsaturation_cap >= 1.0 {
            lambda_ideal * linear0
        } else {
            capped
        };
        let half = psi0 + 0.5 * dt * (v - decay0);
        let (s_half, u_half) = unsaturation::<E>(half.max(0.0) * self.inv_psi_s);
        let lambda = lambda_ideal * s_half;
        // ψ(dt) = ψ0 e^{−λdt} + v (1 − e^{−λdt})/λ, the second term as
        // v dt φ(λdt): no division by λ, exact as λ → 0.
        let x = lambda * dt;
        let phi = E::relax(x);
        let psi1 = (psi0 * (1.0 - x * phi) + v * dt * phi).min(self.psi_s);
        Flux {
            g1,
            gm,
            psi0,
            psi1,
            x,
            u0,
            u_half,
            lambda,
        }
    }

    /// The step's current, force and impulse from its fluxes, the end's
    /// `psi1`, the coil conducting for the first `conducting` of `dt`; and
    /// the `y⁸` of the end's saturation factor.
    #[inline(always)]
    fn end<E: Evaluation>(
        &self,
        f: &Flux,
        psi1: f64,
        v: f64,
        conducting: f64,
        dt: f64,
    ) -> (Advance, f64) {
        let inv_two_c = self.inv_two_c;
        let (s1, u1) = unsaturation::<E>(psi1 * self.inv_psi_s);
        let current = psi1 * f.g1 * inv_two_c * s1;
        let f0 = 0.5 * f.psi0 * f.psi0 * inv_two_c;
        let f1 = 0.5 * psi1 * psi1 * inv_two_c;
        let impulse = if conducting < dt {
            // Up to t* the force falls to zero; the trapezoid over [0, t*].
            0.5 * f0 * conducting
        } else {
            0.5 * (f0 + f1) * dt
        };
        let adv = Advance {
            current,
            force: f0,
            impulse,
            volt_seconds: v * conducting,
        };
        (adv, u1)
    }
}

impl Coil {
    /// `ψ1 = ψ0 + dt (v − R (i(ψ0) + i(ψ1))/2)` for `v > 0`: the residual
    /// is increasing in `ψ1`, its root lies between `ψ0` and
    /// `ψ0 + dt (v − R i0)`, and never past the flux at which `R i = v`
    /// (which the exact solution cannot cross); found by Newton steps kept
    /// inside that bracket.
    fn saturated_step(&self, psi0: f64, v: f64, a: Gap, dt: f64) -> f64 {
        let m = &self.magnet;
        let r = m.resistance;
        let i0 = m.current_for_flux(psi0, a);
        let psi_eq = m.flux_linkage(v / r, a);
        let euler = psi0 + dt * (v - r * i0);
        let (mut lo, mut hi) = (psi0.min(euler), psi0.max(euler));
        if psi0 <= psi_eq {
            hi = hi.min(psi_eq);
        } else {
            lo = lo.max(psi_eq);
        }
        let residual = |psi: f64| {
            let i = m.current_for_flux(psi, a);
            (psi - psi0 - dt * (v - 0.5 * r * (i0 + i)), i)
        };
        if residual(hi).0 <= 0.0 {
            return hi;
        }
        let mut psi = 0.5 * (lo + hi);
        for _ in 0..100 {
            let (f, i) = residual(psi);
            if f > 0.0 {
                hi = psi;
            } else {
                lo = psi;
            }
            let slope = 1.0 + 0.5 * dt * r / m.incremental_inductance(i, a);
            let newton = psi - f / slope;
            psi = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= 1e-13 * hi || f.abs() <= 1e-15 * psi_eq {
                break;
            }
        }
        psi
    }
}

/// `(1 − y⁸)^(−1/8)` with `y⁸` held 1e-14 below saturation: a finite
/// current, 56 times the one at which the iron saturates, far past any
/// over-current trip.
fn unsaturate(y: f64) -> f64 {
    unsaturation_capped(y, 1.0 - 1e-14)
}

/// `φ(x) = (1 − e^{−x})/x` for `x ≥ 0`, so that `e^{−x} = 1 − xφ(x)`: the
/// series for the small arguments of a coil step (`R dt/L` ≈ 3e-4 at
/// 0.1 ms; four terms leave x⁴/120 < 1e-14 below 1e-3), the library
/// function above.
fn relax(x: f64) -> f64 {
    if x < RELAX_SERIES_BOUND {
        relax_series(x)
    } else {
        -(-x).exp_m1() / x
    }
}

/// Below this `x` [`relax`] sums its series.
const RELAX_SERIES_BOUND: f64 = 1e-3;

/// The series of [`relax`].
#[inline(always)]
fn relax_series(x: f64) -> f64 {
    const SIXTH: f64 = 1.0 / 6.0;
    1.0 - x * (0.5 - x * (SIXTH - x * (1.0 / 24.0)))
}

impl Coil {
    /// Advances through a voltage pattern over `h` (a switching chopper's
    /// pulses): `pattern` hands each piece `(duration, voltage)` in order;
    /// the gap moves linearly from `a0` to `a1` across them.
    pub fn advance_pattern(
        &self,
        i0: f64,
        a0: f64,
        a1: f64,
        h: f64,
        pattern: impl FnOnce(&mut dyn FnMut(f64, f64)),
    ) -> Advance {
        let mut out = Advance {
            current: i0,
            force: self.force(i0, a0),
            impulse: 0.0,
            volt_seconds: 0.0,
        };
        let mut elapsed = 0.0;
        let stepper = self.stepper();
        pattern(&mut |dt, v| {
            let ga = a0 + (a1 - a0) * elapsed / h;
            elapsed += dt;
            let gb = a0 + (a1 - a0) * elapsed / h;
            let piece = stepper.advance(out.current, v, ga, gb, dt);
            out.current = piece.current;
            out.impulse += piece.impulse;
            out.volt_seconds += piece.volt_seconds;
        });
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use maglev_model::ModuleParams;

    /// The CMS-3 coil with ideal iron: the exactness checks below compare
    /// with closed forms of the linear circuit.
    fn coil() -> Coil {
        let mut c = saturating_coil();
        c.magnet = c.magnet.ideal();
        c
    }

    fn saturating_coil() -> Coil {
        let p = ModuleParams::cms3();
        Coil {
            magnet: p.magnet(),
            contact: ContactLaw::for_mass(3000.0, p.skid_gap()),
        }
    }

    #[test]
    fn saturated_coil_holds_its_current_and_force_at_the_holding_voltage() {
        // v = R i is the circuit's equilibrium at any flux, saturated or not;
        // the force is the saturated law's.
        let c = saturating_coil();
        for (i, a) in [(26.0, 0.008), (60.0, 0.008), (120.0, 0.004), (400.0, 0.008)] {
            let v = c.magnet.resistance * i;
            let adv = c.advance(i, v, a, a, 1e-4);
            let f = c.magnet.force(i, c.gap(a));
            assert!((adv.impulse / 1e-4 / f - 1.0).abs() < 1e-9, "{i} A {a} m");
            assert!(
                (adv.current / i - 1.0).abs() < 1e-9,
                "{i} A {a} m: {}",
                adv.current
            );
        }
    }

    #[test]
    fn a_saturating_coil_never_passes_the_current_its_voltage_holds() {
        // +330 V on 0.5 Ω heads for 660 A; deep in saturation the current
        // rises steeply with the flux, and no step may overshoot U/R.
        let c = saturating_coil();
        let mut i = 26.0;
        for _ in 0..2000 {
            i = c.advance(i, 330.0, 0.008, 0.008, 1e-4).current;
            assert!(i <= 660.0 * (1.0 + 1e-9), "{i}");
        }
        assert!(i > 650.0, "{i}");
        // At and past saturation the step's current stays finite.
        assert!(unsaturate(1.0).is_finite() && unsaturate(2.0) == unsaturate(1.0));
    }

    #[test]
    fn small_steps_follow_current_rate_with_back_emf() {
        // The step's derivative at h → 0 is the reduced models' di/dt,
        // including the back-EMF of a moving gap.
        let c = coil();
        let (i, v, a, a_dot) = (26.0, 40.0, 0.008, 0.05);
        let h = 1e-7;
        let adv = c.advance(i, v, a, a + a_dot * h, h);
        let rate = (adv.current - i) / h;
        let expect = c.magnet.current_rate(v, i, Gap::from_m(a), a_dot);
        // First-order difference quotient: relative error ~ h·|di²/dt²|/|di/dt|
        // ≈ 1e-7 · 1e3 = 1e-4.
        assert!((rate / expect - 1.0).abs() < 1e-4, "{rate} vs {expect}");
    }

    #[test]
    fn flux_form_is_the_force_law() {
        // The impulse of a step at constant current and gap is F dt with
        // F = C i²/a² from maglev-model.
        let c = coil();
        for a in [0.0003, 0.004, 0.008, 0.016] {
            let i = 30.0;
            let v = c.magnet.resistance * i;
            let adv = c.advance(i, v, a, a, 1e-4);
            let f = c.magnet.force(i, c.gap(a));
            assert!((adv.impulse / 1e-4 / f - 1.0).abs() < 1e-12, "{a}");
            assert!((adv.current / i - 1.0).abs() < 1e-12, "{a}");
        }
        for x in [1e-9f64, 1e-6, 3e-4, 9.99e-4, 1e-3, 1e-2, 0.5] {
            let exact = -(-x).exp_m1() / x;
            assert!((relax(x) / exact - 1.0).abs() < 1e-14, "{x}");
        }
        assert_eq!(relax(0.0), 1.0);
    }

    #[test]
    fn the_batch_is_the_single_step_to_the_bit() {
        // Currents, voltages and gaps over the common case and out of it
        // (saturation, the diodes, the gap floor, the rail), in one batch.
        let c = saturating_coil();
        let (currents, volts) = (
            [0.0, 1.0, 26.0, 60.0, 400.0],
            [-330.0, 0.0, 13.0, 40.0, 330.0],
        );
        let gaps = [-1e-3, 2e-4, 4e-3, 8e-3, 8.3e-3, 16e-3];
        let mut cases = Vec::new();
        for &i in &currents {
            for &v in &volts {
                for &a0 in &gaps {
                    for a1 in [a0, a0 + 1e-5, a0 - 3e-6] {
                        cases.push((i, v, a0, a1));
                    }
                }
            }
        }
        let mut batch = Batch::new(cases.len());
        let (mut current, mut gap_start) = (vec![0.0; cases.len()], vec![0.0; cases.len()]);
        for (k, &(i, v, a0, a1)) in cases.iter().enumerate() {
            current[k] = i;
            batch.voltage[k] = v;
            gap_start[k] = a0;
            batch.gap_end[k] = a1;
        }
        let stepper = c.stepper();
        for dt in [1e-4, 1e-3] {
            stepper.advance_all(&current, &gap_start, &mut batch, dt);
            let mut common = 0;
            for (k, &(i, v, a0, a1)) in cases.iter().enumerate() {
                let one = stepper.advance(i, v, a0, a1, dt);
                let got = batch.advance.get(k);
                let bits =
                    |a: Advance| [a.current, a.force, a.impulse, a.volt_seconds].map(f64::to_bits);
                assert_eq!(bits(got), bits(one), "{i} A {v} V {a0}..{a1} m {dt} s");
                common += usize::from(batch.common[k]);
            }
            // Both paths were taken.
            assert!(common > 0 && common < cases.len(), "{common}");
        }
    }

    #[test]
    fn zero_voltage_decays_with_l_over_r() {
        let c = coil();
        let a = 0.008;
        let tau = c.magnet.inductance(Gap::from_m(a)) / c.magnet.resistance;
        let adv = c.advance(26.0, 0.0, a, a, tau);
        // Exact exponential: e^{-1} to round-off.
        assert!((adv.current / 26.0 - (-1.0f64).exp()).abs() < 1e-12);
    }

    #[test]
    fn diodes_stop_the_current_at_zero() {
        let c = coil();
        let adv = c.advance(1.0, -330.0, 0.008, 0.008, 1e-3);
        assert_eq!(adv.current, 0.0);
        // L = 0.173 H at 8 mm: 1 A at −330 V lasts ~0.52 ms, not the whole ms.
        let t_star = adv.volt_seconds / -330.0;
        assert!(t_star > 4e-4 && t_star < 6e-4, "{t_star}");
        let idle = c.advance(0.0, -330.0, 0.008, 0.008, 1e-3);
        assert_eq!(
            (idle.current, idle.impulse, idle.volt_seconds),
            (0.0, 0.0, 0.0)
        );
        assert!((adv.force / c.magnet.force(1.0, c.gap(0.008)) - 1.0).abs() < 1e-14);
    }
}
