//! Faults at scheduled times and the state of each magnet channel.
//!
//! A channel is a magnet, its chopper and (at the sensor magnets) its gap
//! sensor. The plant carries the faults; the controllers are not told (the
//! seed's switch matrix `L` is what a bridge that can only freewheel does to
//! the loop, so a mode preset is open-switch faults by default). The
//! chopper's over-current protection watches every channel, faulty or not.

use maglev_control::chopper::{FaultKind, TripWatch};
use maglev_control::FaultMode;
use maglev_model::units::Time;

/// One fault of one channel at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduledFault {
    /// Time the fault strikes.
    pub time: Time,
    /// Carrier (module) index.
    pub module: usize,
    /// Magnet index within the module, 0-based.
    pub magnet: usize,
    pub kind: FaultKind,
    /// Seed of the noise of a `SensorNoise` fault.
    pub rng_seed: u64,
}

impl ScheduledFault {
    /// The faults of a mode preset: `kind` at every failed actuator of
    /// `mode` (1-based actuators are magnets 0..4).
    pub fn mode(time: Time, module: usize, mode: FaultMode, kind: FaultKind) -> Vec<Self> {
        mode.failed()
            .map(|k| Self {
                time,
                module,
                magnet: k - 1,
                kind,
                rng_seed: 0,
            })
            .collect()
    }
}

/// What the gap sensor of a channel does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorState {
    Healthy,
    /// Reports the gap it read when the fault struck, and no motion.
    Stuck {
        gap: f64,
    },
    /// Adds white noise of this standard deviation (m) to every reading.
    Noisy {
        std_dev: f64,
    },
}

/// The faults active on one channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Channel {
    /// Coil broken: no current, ever again.
    pub open: bool,
    /// The chopper-side fault, if any (the latest one wins).
    pub chopper: Option<FaultKind>,
    pub sensor: SensorState,
    /// The over-current protection's state.
    pub trip: TripWatch,
}

impl Default for Channel {
    fn default() -> Self {
        Self {
            open: false,
            chopper: None,
            sensor: SensorState::Healthy,
            trip: TripWatch::default(),
        }
    }
}

impl Channel {
    pub fn is_faulty(&self) -> bool {
        self.open
            || self.chopper.is_some()
            || self.sensor != SensorState::Healthy
            || self.trip.tripped()
    }

    /// Healthy and its protection idle: the chopper passes the command
    /// through, and the protection has nothing to do while the current
    /// stays at or below its threshold.
    pub fn is_plain(&self) -> bool {
        !self.is_faulty() && self.trip.is_idle()
    }

    /// Applies a fault; `gap` is the sensor reading at that instant.
    pub fn strike(&mut self, kind: FaultKind, gap: f64) {
        match kind {
            FaultKind::MagnetOpen => self.open = true,
            FaultKind::GateDriveLoss
            | FaultKind::SwitchOpen
            | FaultKind::SwitchShort
            | FaultKind::BridgeShort
            | FaultKind::ChopperGainLoss { .. } => self.chopper = Some(kind),
            FaultKind::SensorStuck => self.sensor = SensorState::Stuck { gap },
            FaultKind::SensorNoise { std_dev } => {
                self.sensor = SensorState::Noisy {
                    std_dev: std_dev.m(),
                }
            }
        }
    }

    /// The voltage the chopper applies for its healthy output `v`: a
    /// broken coil takes none, a tripped channel de-excites as in a
    /// gate-drive loss whatever else failed, and a chopper fault applies
    /// what its bridge has left.
    pub fn chopper_output(&self, v: f64, dc_voltage: f64) -> f64 {
        let kind = if self.open {
            Some(FaultKind::MagnetOpen)
        } else if self.trip.tripped() {
            Some(FaultKind::GateDriveLoss)
        } else {
            self.chopper
        };
        kind.map_or(v, |k| k.chopper_output(v, dc_voltage))
    }
}

/// The schedule, sorted by time, consumed as the run passes each fault.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    faults: Vec<ScheduledFault>,
    next: usize,
}

impl Schedule {
    pub fn new(mut faults: Vec<ScheduledFault>) -> Self {
        faults.sort_by(|a, b| a.time.s().total_cmp(&b.time.s()));
        Self { faults, next: 0 }
    }

    /// The faults due at or before `t` that have not struck yet.
    pub fn due(&mut self, t: f64) -> &[ScheduledFault] {
        let start = self.next;
        while self.next < self.faults.len() && self.faults[self.next].time.s() <= t {
            self.next += 1;
        }
        &self.faults[start..self.next]
    }

    pub fn all(&self) -> &[ScheduledFault] {
        &self.faults
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mode_nine_fails_the_outer_magnets() {
        let f = ScheduledFault::mode(
            Time::from_s(0.1),
            0,
            FaultMode::new(9).unwrap(),
            FaultKind::SwitchOpen,
        );
        assert_eq!(f.iter().map(|f| f.magnet).collect::<Vec<_>>(), vec![0, 3]);
    }

    #[test]
    fn schedule_releases_faults_in_time_order_once() {
        let at = |time, magnet| ScheduledFault {
            time: Time::from_s(time),
            module: 0,
            magnet,
            kind: FaultKind::SwitchOpen,
            rng_seed: 0,
        };
        let mut s = Schedule::new(vec![at(0.2, 1), at(0.1, 0)]);
        assert!(s.due(0.05).is_empty());
        assert_eq!(s.due(0.15)[0].magnet, 0);
        assert_eq!(s.due(0.3).len(), 1);
        assert!(s.due(0.3).is_empty());
    }

    #[test]
    fn open_coil_outranks_a_later_chopper_fault() {
        let mut c = Channel::default();
        c.strike(FaultKind::MagnetOpen, 0.008);
        c.strike(FaultKind::BridgeShort, 0.008);
        assert_eq!(c.chopper_output(100.0, 330.0), 0.0);
        assert!(c.is_faulty());
    }

    #[test]
    fn a_tripped_channel_de_excites_whatever_its_bridge_fault() {
        let p = maglev_control::chopper::Protection {
            trip_current: maglev_model::Current::from_a(60.0),
            trip_delay: maglev_model::Time::ZERO,
            current_limit: None,
        };
        let mut c = Channel::default();
        c.strike(FaultKind::BridgeShort, 0.008);
        assert_eq!(c.chopper_output(0.0, 330.0), 330.0);
        assert!(c.trip.observe(&p, 0.2, 61.0));
        assert_eq!(c.chopper_output(0.0, 330.0), -330.0);
    }

    /// The simulation skips the chopper fault and the protection of a
    /// plain channel while its current stays at or below the threshold:
    /// every state in which they could act must leave it irregular.
    #[test]
    fn a_channel_is_plain_only_while_nothing_can_act_on_it() {
        let p = maglev_control::chopper::Protection {
            trip_current: maglev_model::Current::from_a(60.0),
            trip_delay: maglev_model::Time::from_s(1e-3),
            current_limit: None,
        };
        let mut c = Channel::default();
        assert!(c.is_plain());
        // Timing a current above the threshold: not plain; back below: plain.
        assert!(!c.trip.observe(&p, 0.1, 61.0));
        assert!(!c.is_plain());
        assert!(!c.trip.observe(&p, 0.1001, 59.0));
        assert!(c.is_plain());
        // Tripped, or any fault struck: never plain again.
        assert!(!c.trip.observe(&p, 0.2, 61.0));
        assert!(c.trip.observe(&p, 0.2011, 61.0));
        assert!(!c.is_plain());
        for kind in [
            FaultKind::MagnetOpen,
            FaultKind::SwitchShort,
            FaultKind::SensorStuck,
        ] {
            let mut c = Channel::default();
            c.strike(kind, 0.008);
            assert!(!c.is_plain(), "{kind:?}");
        }
    }
}
