//! The nonlinear right-hand side `ẋ = f(x)`: gaps and currents at a
//! state, the controllers' commands and the chopper's voltage on them, and
//! the forces, accelerations and current rates they give.

use super::model::{Point, VehicleModel};
use crate::control::Reading;
use crate::world::Motion;
use nalgebra::DVector;
use rapier3d::math::Vector;

impl VehicleModel {
    /// Gap (m) and gap rate (m/s) of every magnet at state `x`.
    pub fn gaps(&self, x: &DVector<f64>) -> Vec<(f64, f64)> {
        let motions = self.motions(x);
        self.magnets
            .iter()
            .map(|m| {
                let mo = &motions[m.at.body];
                (
                    m.rest_gap - mo.displacement(m.at.lever).z,
                    -mo.velocity(m.at.lever).z,
                )
            })
            .collect()
    }

    /// Every magnet's current (A) at state `x`: zero for a broken coil.
    pub fn currents(&self, x: &DVector<f64>) -> Vec<f64> {
        self.magnets
            .iter()
            .map(|m| m.current.map_or(0.0, |k| x[k]))
            .collect()
    }

    /// Each body's displacement from rest at state `x`.
    fn motions(&self, x: &DVector<f64>) -> Vec<Motion> {
        let n = self.n_dof();
        self.bodies
            .iter()
            .map(|b| {
                let mut m = Motion::default();
                for &(axis, d) in &b.axes {
                    let unit = axis.unit_motion();
                    m.dx += unit.dx * x[d];
                    m.dtheta += unit.dtheta * x[d];
                    m.dv += unit.dx * x[n + d];
                    m.domega += unit.dtheta * x[n + d];
                }
                m
            })
            .collect()
    }

    /// The command each magnet's controller asks for at the readings and
    /// currents of state `x` (V).
    pub(super) fn commands(&self, gaps: &[(f64, f64)], currents: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.magnets.len()];
        for d in &self.drives {
            let readings: Vec<Reading> = d
                .sensors
                .iter()
                .map(|&s| Reading {
                    gap: gaps[s].0,
                    rate: gaps[s].1,
                })
                .collect();
            let i: Vec<f64> = d.magnets.iter().map(|&g| currents[g]).collect();
            let mut u = vec![0.0; d.magnets.len()];
            // The laws this model accepts keep no state: a clone evaluates them.
            d.controller
                .clone()
                .update(&readings, &i, self.reference, self.period, &mut u);
            for (&g, u) in d.magnets.iter().zip(u) {
                out[g] = u;
            }
        }
        out
    }

    /// The chopper's voltage for command `cmd` at current `i` and gap `a`,
    /// as the time loop applies it (current limit, then the DC link).
    pub(super) fn voltage(&self, cmd: f64, i: f64, a: f64) -> f64 {
        let l = self.coil.magnet.incremental_inductance(i, self.coil.gap(a));
        let cap = self
            .protection
            .voltage_cap(i, self.coil.magnet.resistance, l, self.period);
        self.chopper.output(cmd.min(cap)).0
    }

    /// `ẋ` at state `x`: the nonlinear right-hand side.
    pub fn derivative(&self, x: &DVector<f64>) -> DVector<f64> {
        let n = self.n_dof();
        let motions = self.motions(x);
        let gaps = self.gaps(x);
        let currents = self.currents(x);
        let mut total = vec![(Vector::ZERO, Vector::ZERO); self.bodies.len()];
        let mut push = |p: &Point, f: f64| {
            let f = Vector::new(0.0, 0.0, f);
            total[p.body].0 += f;
            total[p.body].1 += p.lever.cross(f);
        };
        for (m, &(a, _)) in self.magnets.iter().zip(&gaps) {
            if let Some(k) = m.current {
                push(&m.at, self.coil.force(x[k], a));
            }
        }
        for s in &self.springs {
            let (mc, mcar) = (&motions[s.carrier.body], &motions[s.car.body]);
            let compression = mc.displacement(s.carrier.lever).z - mcar.displacement(s.car.lever).z;
            let rate = mc.velocity(s.carrier.lever).z - mcar.velocity(s.car.lever).z;
            let f = s.spec.force(compression, rate);
            push(&s.carrier, -f);
            push(&s.car, f);
        }
        for (p, f) in &self.loads {
            push(p, -f);
        }
        let mut dx = DVector::zeros(self.states.len());
        for d in 0..n {
            dx[d] = x[n + d];
        }
        for (b, &(f, tq)) in self.bodies.iter().zip(&total) {
            let acc = b.mobility.accel(f, tq, self.gravity);
            for &(axis, d) in &b.axes {
                dx[n + d] = axis.of(acc);
            }
        }
        let commands = self.commands(&gaps, &currents);
        for (g, m) in self.magnets.iter().enumerate() {
            let Some(k) = m.current else { continue };
            let ((a, a_dot), i) = (gaps[g], x[k]);
            let v = self.voltage(commands[g], i, a);
            let rate = self.coil.magnet.current_rate(v, i, self.coil.gap(a), a_dot);
            // Freewheel diodes: the current never reverses.
            dx[k] = if i <= 0.0 && rate < 0.0 { 0.0 } else { rate };
        }
        dx
    }
}
