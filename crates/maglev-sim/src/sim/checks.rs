//! What stops a diverged run: a non-finite quantity anywhere in the step,
//! a gap run away, a magnet in the rail, a body rapier quarantined.

use super::error::Stop;
use super::Simulation;
use maglev_model::contact::RUNAWAY_GAP;
use rapier3d::math::Vector;

/// Penetration of the rail beyond which its contact has failed (m).
const RAIL_PENETRATION: f64 = 5e-3;

impl Simulation {
    /// Every state the step integrated, and what the controllers and the
    /// force law made of it, must be finite: the first that is not stops
    /// the run, named with its module and magnet (or body) and quantity.
    pub(super) fn check_finite(&mut self) -> Result<(), Stop> {
        let m = &self.magnets;
        // The sum of finite numbers times zero is zero, and NaN if any was
        // not: one pass of additions clears a healthy step, the search for
        // the culprit below runs only when it fails.
        let all = [
            &m.command, &m.current, &m.gap, &m.rate, &m.force, &m.impulse,
        ];
        let magnets: f64 = all.iter().flat_map(|q| q.iter()).map(|&x| x * 0.0).sum();
        let bodies: f64 = self
            .bodies
            .iter()
            .flat_map(|b| {
                [
                    b.motion.dx,
                    b.motion.dv,
                    b.motion.dtheta,
                    b.motion.domega,
                    b.accel,
                    b.alpha,
                ]
            })
            .map(|v| v.element_sum() * 0.0)
            .sum();
        if magnets + bodies == 0.0 {
            return Ok(());
        }
        for g in 0..m.current.len() {
            let quantities = [
                ("controller command", m.command[g], "V"),
                ("current", m.current[g], "A"),
                ("gap", m.gap[g], "m"),
                ("gap rate", m.rate[g], "m/s"),
                ("force", m.force[g], "N"),
                ("impulse", m.impulse[g], "N·s"),
            ];
            if let Some((what, x, unit)) = quantities.into_iter().find(|q| !q.1.is_finite()) {
                let (c, j) = m.owner[g];
                self.summary.diverged(self.summary.point_of(c, j));
                return Err(Stop::Diverged {
                    module: Some(c),
                    magnet: Some(j),
                    reason: format!("non-finite {what} {x} {unit}"),
                });
            }
        }
        for (k, b) in self.bodies.iter().enumerate() {
            let quantities = [
                ("displacement", b.motion.dx),
                ("velocity change", b.motion.dv),
                ("rotation", b.motion.dtheta),
                ("angular velocity change", b.motion.domega),
                ("acceleration", b.accel),
                ("angular acceleration", b.alpha),
            ];
            if let Some((what, v)) = quantities.into_iter().find(|q| !q.1.is_finite()) {
                let (module, body) = if self.car == Some(k) {
                    (None, "the car body".to_owned())
                } else {
                    (Some(k), format!("module {k}'s beam"))
                };
                return Err(Stop::Diverged {
                    module,
                    magnet: None,
                    reason: format!("non-finite {what} of {body}: {v:?}"),
                });
            }
        }
        Ok(())
    }

    pub(super) fn check_diverged(&mut self) -> Result<(), Stop> {
        if self.world.quarantined() {
            return Err(Stop::Diverged {
                module: None,
                magnet: None,
                reason: "rapier disabled a body with a non-finite state".into(),
            });
        }
        let t = self.time();
        for (c, carrier) in self.setup.vehicle.carriers.iter().enumerate() {
            let st = self.world.state(self.world.carriers[c].body);
            for (j, &x) in carrier.magnet_x.iter().enumerate() {
                let p = st.pose.transform_point(Vector::new(x, 0.0, 0.0));
                let gap = self.setup.track.under(p.x, t).0 - p.z;
                let reason = if !gap.is_finite() {
                    Some(format!("non-finite gap {gap}"))
                } else if gap > RUNAWAY_GAP {
                    Some(format!("gap runaway: {:.1} mm", gap * 1e3))
                } else if gap < -RAIL_PENETRATION {
                    Some(format!("magnet {:.1} mm into the rail", -gap * 1e3))
                } else {
                    None
                };
                if let Some(reason) = reason {
                    let point = self.summary.point_of(c, j);
                    self.summary.diverged(point);
                    return Err(Stop::Diverged {
                        module: Some(c),
                        magnet: Some(j),
                        reason,
                    });
                }
            }
        }
        Ok(())
    }
}
