//! Faults: checked against the vehicle, struck when due, and the
//! protection's trips reported.

use super::error::Stop;
use super::{SimError, Simulation};
use crate::feed::Feed;
use crate::recorder::{Event, EventKind, EventLevel};
use crate::setup::Setup;
use maglev_model::units::Time;

/// Every fault must name a magnet the vehicle has.
pub(super) fn check_faults(setup: &Setup) -> Result<(), SimError> {
    let carriers = &setup.vehicle.carriers;
    match setup.faults.iter().find(|f| {
        carriers
            .get(f.module)
            .is_none_or(|c| f.magnet >= c.magnet_x.len())
    }) {
        Some(f) => Err(SimError::Setup(format!(
            "fault on module {} magnet {}: no such magnet",
            f.module,
            f.magnet + 1
        ))),
        None => Ok(()),
    }
}

impl Simulation {
    pub(super) fn strike_faults(&mut self, t: f64, feed: &mut Feed<'_, '_>) -> Result<(), Stop> {
        let due = self.schedule.due(t).to_vec();
        for f in due {
            let g = self.magnets_of[f.module].start + f.magnet;
            self.magnets.channel[g].strike(f.kind, self.magnets.gap[g]);
            if self.magnets.channel[g].open {
                self.magnets.current[g] = 0.0;
            }
            self.magnets.refresh_irregular();
            feed.event(&Event {
                time: Time::from_s(t),
                kind: EventKind::Fault,
                level: EventLevel::Warn,
                module: Some(f.module),
                magnet: Some(f.magnet),
                message: format!("{} on magnet {}", f.kind.name(), f.magnet + 1),
            })
            .map_err(Stop::Recorder)?;
        }
        Ok(())
    }

    /// Logs the trips of the last electrical step, at time `t`.
    pub(super) fn report_trips(&mut self, t: f64, feed: &mut Feed<'_, '_>) -> Result<(), Stop> {
        let limit = self.setup.vehicle.protection.trip_current.a();
        for (g, current) in self.trips.drain(..) {
            let (module, magnet) = self.magnets.owner[g];
            feed.event(&Event {
                time: Time::from_s(t),
                kind: EventKind::Trip,
                level: EventLevel::Warn,
                module: Some(module),
                magnet: Some(magnet),
                message: format!(
                    "over-current trip on magnet {} at {current:.1} A (threshold {limit:.0} A): de-exciting",
                    magnet + 1
                ),
            })
            .map_err(Stop::Recorder)?;
        }
        Ok(())
    }
}
