//! Time responses of the reduced models under the seed controllers, and the
//! step-response figures engineers read off them.

use crate::double_loop::{DoubleLoop, DoubleLoopGains};
use crate::place::PiGains;
use maglev_model::ball_rig::BallRigModel;
use maglev_model::contact::Contact;
use maglev_model::integrate::rk4_step;
use maglev_model::point::{PointModel, PointState};
use maglev_model::units::{Gap, Time, Voltage};
use nalgebra::{SVector, Vector4};

/// A sampled response: time, output (the model's: a gap in m for the
/// point, a position in m for the ball rig) and control voltage.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub time: Vec<Time>,
    pub output: Vec<f64>,
    pub voltage: Vec<Voltage>,
}

impl Trace {
    fn push(&mut self, t: f64, y: f64, u: f64) {
        self.time.push(Time::from_s(t));
        self.output.push(y);
        self.voltage.push(Voltage::from_v(u));
    }
}

/// Figures of a step from `start` to `target`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StepMetrics {
    /// Time after which the output stays within the band around the
    /// target; `None` if it never settles within the trace.
    pub settling_time: Option<Time>,
    /// Overshoot beyond the target, in percent of the step.
    pub overshoot_percent: f64,
    /// `target − final output`.
    pub steady_state_error: Gap,
    /// Largest |voltage|.
    pub peak_voltage: Voltage,
}

impl StepMetrics {
    /// Reads the figures off a trace; `band` is the settling band as a
    /// fraction of the step (0.02 for the usual 2 % criterion).
    pub fn from_trace(trace: &Trace, start: f64, target: f64, band: f64) -> Self {
        let step = target - start;
        let tol = band * step.abs();
        let last_out = trace.output.iter().rposition(|y| (y - target).abs() > tol);
        let settling_time = match last_out {
            None => Some(Time::ZERO),
            Some(k) if k + 1 < trace.time.len() => Some(trace.time[k + 1]),
            Some(_) => None,
        };
        // Overshoot: how far past the target, in the direction of the step.
        let beyond = trace
            .output
            .iter()
            .map(|y| (y - target) * step.signum())
            .fold(0.0, f64::max);
        Self {
            settling_time,
            overshoot_percent: 100.0 * beyond / step.abs(),
            steady_state_error: Gap::from_m(target - trace.output.last().copied().unwrap_or(start)),
            peak_voltage: Voltage::from_v(
                trace
                    .voltage
                    .iter()
                    .map(|u| u.v().abs())
                    .fold(0.0, f64::max),
            ),
        }
    }
}

/// How a lift-off ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LiftOffOutcome {
    /// Settled within the band around the target.
    Levitated,
    /// Left the skids but did not settle within the run.
    Oscillating,
    /// Never left the skids, or fell back on them.
    OnSkids,
    /// The magnet struck the rail.
    RailStrike,
}

/// The seed 000 lift-off of one suspension point.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftOff {
    pub trace: Trace,
    pub metrics: StepMetrics,
    pub min_gap: Gap,
    pub outcome: LiftOffOutcome,
    /// First rail contact.
    pub rail_strike_at: Option<Time>,
}

/// Lifts the point from its skids to `target` (m) with seed 000's double
/// loop (output clamped to `u_max` when given), integrated by RK4 at `dt`
/// with the controller updated every step.
pub fn point_lift_off(
    model: &PointModel,
    gains: DoubleLoopGains,
    u_max: Option<Voltage>,
    target: f64,
    duration: f64,
    dt: f64,
) -> LiftOff {
    let mut ctrl = DoubleLoop::new(gains, u_max);
    let mut x = model.on_skids();
    let start = model.contact.skid_gap.m();
    let mut trace = Trace::default();
    let mut rail_strike_at = None;
    let steps = (duration / dt).round() as usize;
    for n in 0..=steps {
        let t = n as f64 * dt;
        let u = ctrl.voltage(x[0], x[1], x[2], target, dt);
        trace.push(t, x[0], u);
        if rail_strike_at.is_none() && model.contact_at(&x) == Contact::Rail {
            rail_strike_at = Some(t);
        }
        x = rk4_step(|s: &PointState| model.derivative(s, u), &x, dt);
    }
    let metrics = StepMetrics::from_trace(&trace, start, target, 0.02);
    let min_gap = trace.output.iter().copied().fold(f64::INFINITY, f64::min);
    let outcome = if rail_strike_at.is_some() {
        LiftOffOutcome::RailStrike
    } else if x[0] >= start {
        LiftOffOutcome::OnSkids
    } else if metrics.settling_time.is_some() {
        LiftOffOutcome::Levitated
    } else {
        LiftOffOutcome::Oscillating
    };
    LiftOff {
        trace,
        metrics,
        min_gap: Gap::from_m(min_gap),
        outcome,
        rail_strike_at: rail_strike_at.map(Time::from_s),
    }
}

/// A reference step of size `step` (m) on the linear ball rig under seed
/// 002's PI state feedback `u = K x + K_s ∫(x₁ − r)`.
pub fn ball_rig_step(
    model: &BallRigModel,
    gains: &PiGains,
    step: f64,
    duration: f64,
    dt: f64,
) -> (Trace, StepMetrics) {
    let cl = gains.closed_loop(&model.a, &model.b);
    let cl = nalgebra::Matrix4::from_fn(|r, c| cl[(r, c)]);
    let input = Vector4::new(0.0, 0.0, 0.0, -step);
    let feedback = Vector4::new(gains.k[0], gains.k[1], gains.k[2], gains.k_s);
    let mut z = SVector::<f64, 4>::zeros();
    let mut trace = Trace::default();
    let steps = (duration / dt).round() as usize;
    for n in 0..=steps {
        trace.push(n as f64 * dt, z[0], feedback.dot(&z));
        z = rk4_step(|z: &Vector4<f64>| cl * z + input, &z, dt);
    }
    let metrics = StepMetrics::from_trace(&trace, 0.0, step, 0.02);
    (trace, metrics)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_a_first_order_step() {
        // y = 1 − e^{−t/τ}, τ = 0.1: settles into 2 % at τ ln 50 = 0.391 s,
        // no overshoot. The sample spacing 1e-3 bounds the error.
        let mut tr = Trace::default();
        for n in 0..=2000 {
            let t = n as f64 * 1e-3;
            tr.push(t, 1.0 - (-t / 0.1).exp(), 2.0);
        }
        let m = StepMetrics::from_trace(&tr, 0.0, 1.0, 0.02);
        assert!((m.settling_time.unwrap().s() - 0.1 * 50f64.ln()).abs() < 1.5e-3);
        assert_eq!(m.overshoot_percent, 0.0);
        assert_eq!(m.peak_voltage.v(), 2.0);
    }
}
