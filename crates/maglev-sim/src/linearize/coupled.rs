//! The vehicle's closed loop as the plain data of
//! [`maglev_model::coupled`], for the proofs about the coupled vehicle.

use super::model::VehicleModel;
use maglev_model::coupled::{CoupledLoop, CoupledMagnet, CoupledSpring, Drive};
use maglev_model::Gap;
use nalgebra::DVector;
use rapier3d::math::Vector;

impl VehicleModel {
    /// The same right-hand side as [`VehicleModel::derivative`], as data:
    /// rapier's mass properties as the inverse mass matrix, each point's
    /// height as a row over the positions, and each law as its affine
    /// command (the laws this model accepts are affine in the readings and
    /// the currents, so the slope of [`VehicleModel::jacobian`] and the
    /// command at the start state give it exactly).
    pub fn coupled_loop(&self) -> CoupledLoop {
        let n = self.n_dof();
        let start = self.start();
        let gaps = self.gaps(&start);
        let commands = self.commands(&gaps, &self.currents(&start));
        let rows: Vec<_> = self
            .magnets
            .iter()
            .map(|m| self.height_row(&m.at))
            .collect();
        let magnets = self
            .magnets
            .iter()
            .enumerate()
            .map(|(g, m)| CoupledMagnet {
                carrier: m.id.carrier,
                height: rows[g].clone(),
                rest_gap: Gap::from_m(m.rest_gap),
                drive: m.current.map(|k| {
                    let gains = self.command_row(g, &rows);
                    Drive {
                        current: k,
                        bias: commands[g] - gains.dot(&start),
                        gains,
                        min_voltage: -self.chopper.dc_voltage.v(),
                    }
                }),
            })
            .collect();
        let springs = self
            .springs
            .iter()
            .map(|s| CoupledSpring {
                row: self.height_row(&s.carrier) - self.height_row(&s.car),
                preload: s.spec.preload,
                stiffness: s.spec.stiffness,
                damping: s.spec.damping,
            })
            .collect();
        let mut loads = DVector::zeros(n);
        for (p, f) in &self.loads {
            loads.axpy(*f, &self.height_row(p), 1.0);
        }
        let mut gravity = DVector::zeros(n);
        for b in &self.bodies {
            let acc = b.mobility.accel(Vector::ZERO, Vector::ZERO, self.gravity);
            for &(axis, d) in &b.axes {
                gravity[d] = axis.of(acc);
            }
        }
        CoupledLoop {
            n_dof: n,
            n_states: self.states.len(),
            inverse_mass: self.inverse_mass(),
            gravity,
            loads,
            magnet: self.coil.magnet,
            magnets,
            springs,
            dc_voltage: self.chopper.dc_voltage,
            protection: self.protection,
            period: self.period,
            skid_gap: Gap::from_m(self.skid_gap),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linearize::MagnetId;
    use crate::setup::Setup;
    use maglev_model::ModuleParams;

    /// The data's right-hand side in f64, written from its docs alone.
    fn rhs(c: &CoupledLoop, x: &DVector<f64>) -> DVector<f64> {
        let n = c.n_dof;
        let q = x.rows(0, n);
        let v = x.rows(n, n);
        let mut gen = -&c.loads;
        let mut dx = DVector::zeros(c.n_states);
        for m in &c.magnets {
            let a = m.rest_gap.m() - m.height.dot(&q);
            let a_dot = -m.height.dot(&v);
            let Some(d) = &m.drive else { continue };
            let i = x[d.current];
            let af = Gap::from_m(a.max(maglev_model::contact::FORCE_FLOOR));
            gen.axpy(c.magnet.force(i, af), &m.height, 1.0);
            let u = d.bias + d.gains.dot(x);
            let l = c.magnet.incremental_inductance(i, af);
            let cap = c
                .protection
                .voltage_cap(i, c.magnet.resistance, l, c.period);
            let volt = u.min(cap).clamp(-c.dc_voltage.v(), c.dc_voltage.v());
            dx[d.current] = c.magnet.current_rate(volt, i, af, a_dot);
        }
        for s in &c.springs {
            let f = s.preload.n() + s.stiffness * s.row.dot(&q) + s.damping * s.row.dot(&v);
            gen.axpy(-f, &s.row, 1.0);
        }
        dx.rows_mut(0, n).copy_from(&v);
        dx.rows_mut(n, n)
            .copy_from(&(&c.inverse_mass * gen + &c.gravity));
        dx
    }

    /// The data describes the linearisation's own right-hand side: the two
    /// agree at states away from rest (positions of a few mm and mrad,
    /// rates of cm/s, currents ±10 %) to round-off of 10⁴ N forces on
    /// 10³ kg bodies (relative 1e-9 of each entry's scale).
    #[test]
    fn the_data_is_the_right_hand_side() {
        let setup = Setup::train(&ModuleParams::cms3());
        let open = [MagnetId {
            carrier: 3,
            magnet: 1,
        }];
        let model = VehicleModel::new(&setup, &open).unwrap();
        let data = model.coupled_loop();
        assert_eq!(data.n_states, model.states().len());
        let n = data.n_dof;
        let mut x = model.start();
        for k in 0..x.len() {
            let wobble = ((k * 7919) % 13) as f64 / 13.0 - 0.5;
            x[k] += if k < n {
                2e-3 * wobble
            } else if k < 2 * n {
                2e-2 * wobble
            } else {
                0.2 * x[k] * wobble
            };
        }
        let (a, b) = (model.derivative(&x), rhs(&data, &x));
        for k in 0..x.len() {
            let scale = a[k].abs().max(1.0);
            assert!(
                (a[k] - b[k]).abs() <= 1e-9 * scale,
                "{:?}: {} against {}",
                model.states()[k],
                a[k],
                b[k]
            );
        }
    }
}
