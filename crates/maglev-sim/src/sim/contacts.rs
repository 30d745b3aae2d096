//! Contacts: what rapier's step touched, turned into contact events (a
//! hold makes bounces one contact) and counted in the summary.

use super::error::Stop;
use super::Simulation;
use crate::feed::Feed;
use crate::recorder::{Event, EventKind, EventLevel};
use crate::setup::{Initial, Setup};
use crate::summary::SummaryBuilder;
use crate::vehicle::Vehicle;
use crate::world::{ContactPoint, SimWorld};
use maglev_model::units::Time;

/// A contact counts as lost after this long without force (s): bounces
/// within it are one contact.
const CONTACT_HOLD: f64 = 10e-3;

/// A contact point's state, with the hold that makes bounces one contact.
#[derive(Debug, Clone, Copy)]
pub(super) struct ContactState {
    point: ContactPoint,
    pub(super) touching: bool,
    /// Last time it carried a force (s).
    last: f64,
}

/// What became of a contact in a step.
#[derive(Debug, Clone, Copy)]
enum ContactChange {
    /// It started carrying this force (N).
    Touched(f64),
    /// It carried none for [`CONTACT_HOLD`].
    Lost,
}

impl ContactState {
    fn update(&mut self, force: Option<f64>, t: f64) -> Option<ContactChange> {
        match (force, self.touching) {
            (Some(f), touching) => {
                self.touching = true;
                self.last = t;
                (!touching).then_some(ContactChange::Touched(f))
            }
            (None, true) if t - self.last > CONTACT_HOLD => {
                self.touching = false;
                Some(ContactChange::Lost)
            }
            (None, _) => None,
        }
    }
}

impl Simulation {
    /// Contact events and counts from the contact forces of a rapier step.
    pub(super) fn track_contacts(
        &mut self,
        touched: &[(ContactPoint, f64)],
        feed: &mut Feed<'_, '_>,
    ) -> Result<(), Stop> {
        let t = self.time();
        for k in 0..self.contacts.len() {
            let point = self.contacts[k].point;
            let force = touched.iter().find(|(p, _)| *p == point).map(|p| p.1);
            if let Some(change) = self.contacts[k].update(force, t) {
                let event = self.contact_event(point, change, t);
                feed.event(&event).map_err(Stop::Recorder)?;
            }
        }
        Ok(())
    }

    /// The event of a contact change, counted in the summary.
    fn contact_event(&mut self, point: ContactPoint, change: ContactChange, t: f64) -> Event {
        let (module, magnet, kind, level, message) = match (point, change) {
            (ContactPoint::Rail { carrier, magnet }, ContactChange::Touched(f)) => {
                self.summary
                    .rail_contact(self.summary.point_of(carrier, magnet));
                let message = format!("magnet {} struck the rail ({f:.0} N)", magnet + 1);
                (
                    carrier,
                    Some(magnet),
                    EventKind::RailContact,
                    EventLevel::Error,
                    message,
                )
            }
            (ContactPoint::Rail { carrier, magnet }, ContactChange::Lost) => {
                let message = format!("magnet {} left the rail", magnet + 1);
                (
                    carrier,
                    Some(magnet),
                    EventKind::ContactLost,
                    EventLevel::Info,
                    message,
                )
            }
            (ContactPoint::Skid { carrier, skid }, change) => {
                let p = self.summary.point_of_skid(carrier, skid);
                let name = point_name(&self.setup.vehicle, p);
                let touched = matches!(change, ContactChange::Touched(_));
                self.summary.skid_contact(p, touched);
                match change {
                    ContactChange::Touched(f) => {
                        let message = format!("landed on skid {name} ({f:.0} N)");
                        (
                            carrier,
                            None,
                            EventKind::SkidContact,
                            EventLevel::Warn,
                            message,
                        )
                    }
                    ContactChange::Lost => {
                        let message = format!("lifted off skid {name}");
                        (
                            carrier,
                            None,
                            EventKind::ContactLost,
                            EventLevel::Info,
                            message,
                        )
                    }
                }
            }
        };
        Event {
            time: Time::from_s(t),
            kind,
            level,
            module: Some(module),
            magnet,
            message,
        }
    }
}

/// The contact points of every carrier; resting on the skids at the start
/// is not a landing.
pub(super) fn world_contacts(
    world: &SimWorld,
    setup: &Setup,
    summary: &mut SummaryBuilder,
) -> Vec<ContactState> {
    let resting = matches!(setup.initial, Initial::OnSkids { .. });
    let mut out = Vec::new();
    for (c, cb) in world.carriers.iter().enumerate() {
        let rails = (0..cb.magnets.len()).map(|j| ContactPoint::Rail {
            carrier: c,
            magnet: j,
        });
        let skids = (0..cb.skids.len()).map(|k| ContactPoint::Skid {
            carrier: c,
            skid: k,
        });
        for point in rails.chain(skids) {
            let touching = resting && matches!(point, ContactPoint::Skid { .. });
            if let (true, ContactPoint::Skid { carrier, skid }) = (touching, point) {
                summary.rest_on_skid(summary.point_of_skid(carrier, skid));
            }
            out.push(ContactState {
                point,
                touching,
                last: 0.0,
            });
        }
    }
    out
}

/// The name of suspension point `point` (in the summary's order).
fn point_name(v: &Vehicle, point: usize) -> String {
    v.carriers
        .iter()
        .flat_map(|c| c.points.iter())
        .nth(point)
        .map_or_else(|| point.to_string(), |p| p.name.clone())
}
