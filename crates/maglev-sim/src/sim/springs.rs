//! The held forces of a step: the end loads, and the air springs' ends at
//! the step start (their forces follow the predicted motion, `motion.rs`).

use super::bodies::push_force;
use super::Simulation;
use crate::setup::Initial;
use rapier3d::math::Vector;

/// An air spring over one mechanical step.
#[derive(Debug, Clone, Copy)]
pub(super) struct SpringStep {
    /// Body indices of its carrier and the car.
    pub(super) carrier: usize,
    pub(super) car: usize,
    /// World attachment points (carrier, car) and their lever arms.
    pub(super) at: (Vector, Vector),
    pub(super) lever: (Vector, Vector),
    /// Compression (m) and its rate (m/s) at the step start.
    pub(super) compression: f64,
    pub(super) rate: f64,
    /// Impulse over the step (N·s, upwards on the car).
    pub(super) impulse: f64,
}

impl Simulation {
    /// End loads, held over the step, and the air springs' ends at the
    /// step start (their forces follow the predicted motion in the step).
    pub(super) fn hold_forces(&mut self) {
        let v = &self.setup.vehicle;
        let lift = self.start_lift();
        let bodies = &mut self.bodies;
        self.springs.clear();
        if let (Some(car), Some(car_body)) = (self.car, &v.car) {
            for s in &v.springs {
                let c = s.carrier;
                let (cb, cs) = (bodies[c].state, bodies[car].state);
                let p_c = cb.pose.transform_point(Vector::from(s.at));
                let p_car = cs.pose.transform_point(Vector::from(s.car_at));
                let (r_c, r_car) = (p_c - cb.com, p_car - cs.com);
                // Compression: the carrier point risen relative to the car point.
                let rise_c = p_c.z - (v.carriers[c].centre[2] + s.at[2] + lift);
                let rise_car = p_car.z - (car_body.centre[2] + s.car_at[2] + lift);
                self.springs.push(SpringStep {
                    carrier: c,
                    car,
                    at: (p_c, p_car),
                    lever: (r_c, r_car),
                    compression: rise_c - rise_car,
                    rate: (cb.linvel + cb.angvel.cross(r_c)).z
                        - (cs.linvel + cs.angvel.cross(r_car)).z,
                    impulse: 0.0,
                });
            }
        }
        for l in &v.loads {
            let b = &mut bodies[l.carrier];
            let p = b.state.pose.transform_point(Vector::from(l.at));
            push_force(b, Vector::new(0.0, 0.0, -l.force.n()), p);
        }
    }

    /// How far the run started above the nominal configuration (m).
    fn start_lift(&self) -> f64 {
        match self.setup.initial {
            Initial::Levitated => 0.0,
            Initial::OnSkids { .. } => {
                self.setup.vehicle.nominal_gap.m() - self.setup.vehicle.skid_gap.m()
            }
        }
    }
}
