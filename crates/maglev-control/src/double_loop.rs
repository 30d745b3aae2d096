//! Seed 000's current-position double loop for one suspension point.

use maglev_model::units::Voltage;

/// Gains of `u = kp (z − z_ref) + kd ż + kI ∫(z − z_ref) dt − kc i`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DoubleLoopGains {
    pub kp: f64,
    pub kd: f64,
    pub ki: f64,
    pub kc: f64,
}

impl DoubleLoopGains {
    /// The seed's original gains.
    pub const SEED000_ORIGINAL: DoubleLoopGains = DoubleLoopGains {
        kp: 1.7424e6,
        kd: 2.029e4,
        ki: 1.815e7,
        kc: 358.6,
    };

    /// The seed's gains after its maximal-ellipsoid optimization of kp, kd.
    pub const SEED000_OPTIMIZED: DoubleLoopGains = DoubleLoopGains {
        kp: 1.2824e6,
        kd: 1.669e4,
        ki: 1.815e7,
        kc: 358.6,
    };
}

/// The double loop with its integrator state and optional output saturation.
///
/// ```
/// use maglev_control::double_loop::{DoubleLoop, DoubleLoopGains};
/// use maglev_model::units::Voltage;
/// let mut c = DoubleLoop::new(DoubleLoopGains::SEED000_ORIGINAL, Some(Voltage::from_v(280.0)));
/// // On the skids at 16 mm with an 8 mm reference the output saturates.
/// assert_eq!(c.voltage(0.016, 0.0, 0.0, 0.008, 1e-4), 280.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DoubleLoop {
    pub gains: DoubleLoopGains,
    /// `±u_max` output clamp; `None` for the unsaturated loop.
    pub u_max: Option<Voltage>,
    integral: f64,
}

impl DoubleLoop {
    pub fn new(gains: DoubleLoopGains, u_max: Option<Voltage>) -> Self {
        Self {
            gains,
            u_max,
            integral: 0.0,
        }
    }

    /// The unclamped output at the current integrator state.
    pub fn raw(&self, z: f64, z_dot: f64, i: f64, z_ref: f64) -> f64 {
        let g = &self.gains;
        g.kp * (z - z_ref) + g.kd * z_dot + g.ki * self.integral - g.kc * i
    }

    /// Advances the integrator by `dt` and returns the (clamped) voltage.
    pub fn voltage(&mut self, z: f64, z_dot: f64, i: f64, z_ref: f64, dt: f64) -> f64 {
        let u = self.raw(z, z_dot, i, z_ref);
        self.integral += (z - z_ref) * dt;
        match self.u_max.map(Voltage::v) {
            Some(m) => u.clamp(-m, m),
            None => u,
        }
    }

    pub fn integral(&self) -> f64 {
        self.integral
    }
}
