//! The averaged two-quadrant chopper, the fault kinds of a magnet channel
//! and the chopper's over-current protection.

use maglev_model::units::{Gap, Time, Voltage};
use serde::{Deserialize, Serialize};

/// A two-quadrant chopper averaged over its switching period: it applies
/// `clamp(u, −U_dc, U_dc)`; its diodes keep the coil current from reversing
/// (the coil models enforce `i ≥ 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AveragedChopper {
    /// DC-link voltage `U_dc`.
    pub dc_voltage: Voltage,
}

impl AveragedChopper {
    /// The output voltage for command `u`, and whether it saturated.
    #[inline]
    pub fn output(&self, u: f64) -> (f64, bool) {
        let u_dc = self.dc_voltage.v();
        let v = u.clamp(-u_dc, u_dc);
        (v, v != u)
    }
}

/// What can go wrong in one magnet channel (magnet, chopper, gap sensor),
/// named for what breaks.
///
/// The chopper is a two-quadrant asymmetric half-bridge: switch S1 from the
/// DC link's + rail to one coil end, S2 from the other end to the − rail,
/// and a freewheel diode across each pair. Both switches on apply `+U_dc`;
/// one on lets the current freewheel through it and a diode at ~0 V; both
/// off return it to the link through both diodes at `−U_dc` while `i > 0`.
/// Each chopper failure leaves the bridge some of those three states, and
/// [`FaultKind::chopper_output`] applies the average of what is left.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FaultKind {
    /// Coil break: the current is zero at once and stays zero.
    MagnetOpen,
    /// Gate-drive loss (both switches open): the coil discharges through
    /// both diodes at `−U_dc` until its current is zero (fast
    /// de-excitation, ~14 ms from 26 A here), then carries none.
    GateDriveLoss,
    /// One switch open: the bridge can only freewheel (~0 V) or
    /// de-excite, and its drive holds the surviving switch on, so the
    /// current decays with the coil's L/R time constant (the seed's `l = 0`).
    SwitchOpen,
    /// One switch shorted: the other still switches between `+U_dc` and
    /// freewheel, so the coil sees the command clamped to `[0, U_dc]` and
    /// can no longer be de-excited.
    SwitchShort,
    /// Both switches shorted: `+U_dc` whatever is commanded, until the
    /// over-current protection trips.
    BridgeShort,
    /// The chopper delivers only `fraction` of the commanded voltage.
    ChopperGainLoss { fraction: f64 },
    /// The gap sensor reports the value it had when the fault struck.
    SensorStuck,
    /// The gap sensor adds white noise of the given standard deviation.
    SensorNoise { std_dev: Gap },
}

impl FaultKind {
    /// Every chopper-side fault kind, in the order sweeps list them.
    pub const CHOPPER: [FaultKind; 5] = [
        FaultKind::GateDriveLoss,
        FaultKind::SwitchOpen,
        FaultKind::SwitchShort,
        FaultKind::BridgeShort,
        FaultKind::ChopperGainLoss { fraction: 0.5 },
    ];

    /// Whether the channel ends with no control of its coil, whose current
    /// goes to zero (the seed's `l_k = 0`): a coil break, a gate-drive
    /// loss, an open switch, and a bridge short once the protection has
    /// tripped.
    pub fn disables_actuator(self) -> bool {
        matches!(
            self,
            FaultKind::MagnetOpen
                | FaultKind::GateDriveLoss
                | FaultKind::SwitchOpen
                | FaultKind::BridgeShort
        )
    }

    /// The average voltage the bridge applies for the healthy output `v`
    /// (already within `±U_dc`).
    pub fn chopper_output(self, v: f64, dc_voltage: f64) -> f64 {
        match self {
            FaultKind::MagnetOpen | FaultKind::SwitchOpen => 0.0,
            FaultKind::GateDriveLoss => -dc_voltage,
            FaultKind::SwitchShort => v.clamp(0.0, dc_voltage),
            FaultKind::BridgeShort => dc_voltage,
            FaultKind::ChopperGainLoss { fraction } => v * fraction,
            FaultKind::SensorStuck | FaultKind::SensorNoise { .. } => v,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            FaultKind::MagnetOpen => "magnet open",
            FaultKind::GateDriveLoss => "gate-drive loss",
            FaultKind::SwitchOpen => "switch open",
            FaultKind::SwitchShort => "switch short",
            FaultKind::BridgeShort => "bridge short",
            FaultKind::ChopperGainLoss { .. } => "chopper gain loss",
            FaultKind::SensorStuck => "gap sensor stuck",
            FaultKind::SensorNoise { .. } => "gap sensor noise",
        }
    }
}

/// Names the program once used for a fault kind, and what replaced them.
pub const RENAMED_KINDS: [(&str, &str); 2] = [
    (
        "chopper_off",
        "switch_open (one switch open: the coil freewheels at ~0 V; \
         for both switches open use gate_drive_loss)",
    ),
    (
        "chopper_stuck_on",
        "bridge_short (both switches shorted: +U_dc until the over-current trip; \
         one shorted switch is switch_short)",
    ),
];

pub use maglev_model::params::Protection;

/// The protection's watch over one channel's current.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TripWatch {
    /// When the current last rose above the threshold, while it stays there.
    above_since: Option<f64>,
    /// When the protection tripped (latched).
    pub tripped_at: Option<Time>,
}

impl TripWatch {
    /// Feeds the current `i` at time `t`; returns `true` at the instant the
    /// protection trips.
    ///
    /// ```
    /// use maglev_control::chopper::{Protection, TripWatch};
    /// use maglev_model::units::{Current, Time};
    /// let p = Protection {
    ///     trip_current: Current::from_a(60.0),
    ///     trip_delay: Time::from_s(1e-3),
    ///     current_limit: None,
    /// };
    /// let mut w = TripWatch::default();
    /// assert!(!w.observe(&p, 0.0, 61.0)); // above, but not for long enough
    /// assert!(!w.observe(&p, 0.5e-3, 59.0)); // back below: the timer resets
    /// assert!(!w.observe(&p, 0.6e-3, 61.0));
    /// assert!(w.observe(&p, 1.6e-3, 62.0)); // 1 ms above: trips
    /// assert_eq!(w.tripped_at, Some(Time::from_s(1.6e-3)));
    /// ```
    #[inline]
    pub fn observe(&mut self, p: &Protection, t: f64, i: f64) -> bool {
        if self.tripped_at.is_some() {
            return false;
        }
        if i <= p.trip_current.a() {
            self.above_since = None;
            return false;
        }
        let since = *self.above_since.get_or_insert(t);
        if t - since >= p.trip_delay.s() {
            self.tripped_at = Some(Time::from_s(t));
            return true;
        }
        false
    }

    pub fn tripped(&self) -> bool {
        self.tripped_at.is_some()
    }

    /// Neither tripped nor timing a current above the threshold: for a
    /// current at or below the threshold, [`TripWatch::observe`] changes
    /// nothing.
    pub fn is_idle(&self) -> bool {
        self.above_since.is_none() && self.tripped_at.is_none()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use maglev_model::units::Current;

    #[test]
    fn each_bridge_failure_leaves_the_states_the_circuit_says() {
        let u = 330.0;
        for v in [-330.0, -50.0, 0.0, 80.0, 330.0] {
            // Both switches open: only the diodes conduct.
            assert_eq!(FaultKind::GateDriveLoss.chopper_output(v, u), -u);
            // One open: freewheel, held on by the drive.
            assert_eq!(FaultKind::SwitchOpen.chopper_output(v, u), 0.0);
            // One shorted: +U_dc or freewheel, never −U_dc.
            let s = FaultKind::SwitchShort.chopper_output(v, u);
            assert_eq!(s, v.max(0.0));
            assert_eq!(FaultKind::BridgeShort.chopper_output(v, u), u);
        }
        assert!(FaultKind::CHOPPER.iter().all(|k| !k.name().is_empty()));
        assert!(!FaultKind::SwitchShort.disables_actuator());
    }

    #[test]
    fn a_tripped_watch_stays_latched() {
        let p = Protection {
            trip_current: Current::from_a(10.0),
            trip_delay: Time::ZERO,
            current_limit: None,
        };
        let mut w = TripWatch::default();
        assert!(w.observe(&p, 0.1, 11.0));
        assert!(!w.observe(&p, 0.2, 0.0));
        assert!(w.tripped());
        assert!(!TripWatch::default().observe(&Protection::NONE, 0.0, 1e9));
    }

    #[test]
    fn the_current_limit_is_dead_beat() {
        let p = Protection {
            current_limit: Some(Current::from_a(50.0)),
            ..Protection::NONE
        };
        // At the limit it holds R i; 1 A below it asks L/T more.
        assert_eq!(p.voltage_cap(50.0, 0.5, 0.17, 1e-4), 25.0);
        assert!((p.voltage_cap(49.0, 0.5, 0.17, 1e-4) - (25.0 + 1700.0)).abs() < 1e-9);
        assert_eq!(
            Protection::NONE.voltage_cap(1e3, 0.5, 0.17, 1e-4),
            f64::INFINITY
        );
    }
}
