//! The switching two-quadrant chopper: a pulse pattern instead of an average.
//!
//! An asymmetric half bridge feeds each coil: both switches on apply `+U_dc`,
//! one on lets the current freewheel through a diode at 0 V, both off return
//! it to the DC link through both diodes at `−U_dc`. The diodes also keep the
//! current from reversing (the coil models enforce `i ≥ 0`). A command `v` is
//! modulated three-level (unipolar) against a symmetric triangle carrier: in
//! every carrier period one pulse of `sign(v)·U_dc`, centred in the period, of
//! width `|v|/U_dc` of the period, and 0 V otherwise. Its average over a
//! period is `v`, so it differs from [`crate::chopper::AveragedChopper`] only
//! by the ripple.

use maglev_model::units::Voltage;

/// A pulse-width-modulated two-quadrant chopper.
///
/// ```
/// use maglev_control::pwm::PwmChopper;
/// use maglev_model::units::Voltage;
/// let pwm = PwmChopper { dc_voltage: Voltage::from_v(300.0), carrier_frequency: 1e4 };
/// let mut pattern = Vec::new();
/// // 75 V is a quarter duty: 0 V, then +300 V for 25 µs, then 0 V.
/// pwm.pattern(75.0, 0.0, 1e-4, |dt, v| pattern.push((dt, v)));
/// assert_eq!(pattern.len(), 3);
/// assert!((pattern[1].0 - 25e-6).abs() < 1e-15 && pattern[1].1 == 300.0);
/// let mean: f64 = pattern.iter().map(|(dt, v)| dt * v).sum::<f64>() / 1e-4;
/// assert!((mean - 75.0).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PwmChopper {
    /// DC-link voltage `U_dc`.
    pub dc_voltage: Voltage,
    /// Carrier frequency (Hz), 10 kHz in the scenarios.
    pub carrier_frequency: f64,
}

/// Segments shorter than this fraction of a carrier period are rounding
/// residue of the period arithmetic (a 10 s run at 10 kHz has phases of
/// 1e5 periods, good to ~1e-11), not pulses: they join the open segment.
const SLIVER: f64 = 1e-10;

impl PwmChopper {
    /// Calls `segment(duration, voltage)` for the pieces of the pulse pattern
    /// over `[t0, t0 + h]`, in time order, for the averaged voltage `v` held
    /// over the interval (clamped to ±U_dc). The durations sum to `h`.
    pub fn pattern(&self, v: f64, t0: f64, h: f64, mut segment: impl FnMut(f64, f64)) {
        let period = 1.0 / self.carrier_frequency;
        let u_dc = self.dc_voltage.v();
        let duty = (v.abs() / u_dc).min(1.0);
        let level = u_dc.copysign(v);
        // Pulse edges as phases within a period.
        let (on, off) = ((1.0 - duty) / 2.0, (1.0 + duty) / 2.0);
        let end = t0 + h;
        let mut t = t0;
        // The open segment's voltage, and the time handed out before it.
        let mut open: Option<f64> = None;
        let mut emitted = 0.0;
        while end - t > SLIVER * period {
            let cycles = t / period;
            let mut n = cycles.floor();
            if cycles - n > 1.0 - SLIVER {
                n += 1.0;
            }
            let phase = (cycles - n).max(0.0);
            let (next_phase, voltage) = if phase < on {
                (on, 0.0)
            } else if phase < off {
                (off, level)
            } else {
                (1.0, 0.0)
            };
            let stop = ((n + next_phase) * period).min(end);
            // A sliver belongs to the open segment, whatever its level.
            if stop - t > SLIVER * period {
                match open {
                    Some(u) if u != voltage => {
                        segment((t - t0) - emitted, u);
                        emitted = t - t0;
                        open = Some(voltage);
                    }
                    None => open = Some(voltage),
                    Some(_) => {}
                }
            }
            t = stop.max(t + SLIVER * period);
        }
        let last = open.unwrap_or(if duty >= 1.0 { level } else { 0.0 });
        segment(h - emitted, last);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn collect(pwm: &PwmChopper, v: f64, t0: f64, h: f64) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        pwm.pattern(v, t0, h, |dt, u| out.push((dt, u)));
        out
    }

    const PWM: PwmChopper = PwmChopper {
        dc_voltage: Voltage::from_v(330.0),
        carrier_frequency: 1e4,
    };

    #[test]
    fn average_over_any_window_of_whole_periods_is_the_command() {
        for &v in &[-330.0, -200.0, -1.0, 0.0, 13.0, 165.0, 329.0, 330.0, 500.0] {
            // Three periods starting mid-period.
            let segs = collect(&PWM, v, 0.37e-4, 3e-4);
            let total: f64 = segs.iter().map(|s| s.0).sum();
            let mean: f64 = segs.iter().map(|s| s.0 * s.1).sum::<f64>() / 3e-4;
            // Durations are differences of edge times: 1e-15 s is round-off.
            assert!((total - 3e-4).abs() < 1e-15, "{v}: {total}");
            // Slivers below 1e-10 of a period join a neighbour of another
            // level: two per period at 330 V move the mean by < 7e-8 V.
            assert!((mean - v.clamp(-330.0, 330.0)).abs() < 1e-7, "{v}: {mean}");
        }
    }

    #[test]
    fn levels_are_the_three_bridge_states() {
        for &v in &[-100.0, 100.0] {
            for (_, u) in collect(&PWM, v, 0.0, 2.5e-4) {
                assert!(u == 0.0 || u == 330.0_f64.copysign(v), "{u}");
            }
        }
        // Full duty is one segment at +U_dc.
        assert_eq!(collect(&PWM, 400.0, 0.0, 1e-4), vec![(1e-4, 330.0)]);
        assert_eq!(collect(&PWM, 0.0, 5e-4, 1e-4), vec![(1e-4, 0.0)]);
    }

    #[test]
    fn steps_aligned_with_the_carrier_see_one_centred_pulse() {
        // Step k of 1e-4 s at 10 kHz: t0 = k·1e-4 is not exact in binary, and
        // must not produce a sliver of the previous period.
        for k in [1u32, 3, 7, 1000, 12345] {
            let segs = collect(&PWM, 33.0, f64::from(k) * 1e-4, 1e-4);
            assert_eq!(segs.len(), 3, "{k}: {segs:?}");
            assert!((segs[0].0 - 45e-6).abs() < 1e-12, "{k}: {segs:?}");
            assert!((segs[1].0 - 10e-6).abs() < 1e-12, "{k}: {segs:?}");
        }
    }
}
