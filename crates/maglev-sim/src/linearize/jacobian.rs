//! The Jacobian `∂ẋ/∂x`, from the analytic slopes of every piece of the
//! right-hand side.

use super::model::{Point, VehicleModel};
use maglev_model::contact::FORCE_FLOOR;
use nalgebra::{DMatrix, DVector};
use rapier3d::math::Vector;

/// A row of partial derivatives over the positions or the whole state.
type Row = DVector<f64>;

impl VehicleModel {
    /// `∂(height)/∂(positions)` of a point: the displacement of each free
    /// axis's unit motion there.
    pub(super) fn height_row(&self, p: &Point) -> Row {
        let mut row = Row::zeros(self.n_dof());
        for &(axis, d) in &self.bodies[p.body].axes {
            row[d] = axis.unit_motion().displacement(p.lever).z;
        }
        row
    }

    /// `∂(accelerations)/∂(generalized forces)`, block diagonal per body.
    pub(super) fn inverse_mass(&self) -> DMatrix<f64> {
        let n = self.n_dof();
        let mut m = DMatrix::zeros(n, n);
        for b in &self.bodies {
            for &(load, e) in &b.axes {
                let (f, tq) = load.unit_load();
                let acc = b.mobility.accel(f, tq, Vector::ZERO);
                for &(axis, d) in &b.axes {
                    m[(d, e)] = axis.of(acc);
                }
            }
        }
        m
    }

    /// The Jacobian `∂ẋ/∂x` at state `x`, assembled from the analytic
    /// slopes of each piece: the force law's `k_i`, `k_z`, the circuit's
    /// inductance and back-EMF with their slopes, the springs' stiffness
    /// and damping, and the controllers' gains.
    pub fn jacobian(&self, x: &DVector<f64>) -> DMatrix<f64> {
        let (n, ns) = (self.n_dof(), self.states.len());
        let gaps = self.gaps(x);
        let currents = self.currents(x);
        let rows: Vec<Row> = self
            .magnets
            .iter()
            .map(|m| self.height_row(&m.at))
            .collect();
        let mut dq = DMatrix::zeros(n, ns);
        for ((m, h), &(a_raw, _)) in self.magnets.iter().zip(&rows).zip(&gaps) {
            let Some(k) = m.current else { continue };
            let (i, a) = (x[k], self.coil.gap(a_raw));
            let floor = floor_slope(a_raw);
            // Q += F h with a = a0 − h·q: ∂Q/∂q = k_z h hᵀ, ∂Q/∂i = k_i h.
            let kz = self.coil.magnet.k_z(i, a) * floor;
            let mut pos = dq.columns_mut(0, n);
            pos.ger(kz, h, h, 1.0);
            dq.column_mut(k).axpy(self.coil.magnet.k_i(i, a), h, 1.0);
        }
        for s in &self.springs {
            // Q −= f s with f = f0 + k s·q + d s·q̇, s the compression's row.
            let r = self.height_row(&s.carrier) - self.height_row(&s.car);
            dq.columns_mut(0, n).ger(-s.spec.stiffness, &r, &r, 1.0);
            dq.columns_mut(n, n).ger(-s.spec.damping, &r, &r, 1.0);
        }
        let mut j = DMatrix::zeros(ns, ns);
        j.view_mut((0, n), (n, n)).fill_with_identity();
        j.rows_mut(n, n).copy_from(&(self.inverse_mass() * dq));
        let commands = self.commands(&gaps, &currents);
        for (g, m) in self.magnets.iter().enumerate() {
            if let Some(k) = m.current {
                let row = self.current_row(g, k, x, &gaps, &rows, commands[g]);
                j.row_mut(k).copy_from(&row.transpose());
            }
        }
        j
    }

    /// `∂(di/dt)/∂x` of magnet `g` (state `k`): `di/dt = N/L` with
    /// `N = v − R i + e ȧ`, `e = L i/a`, so `∂(N/L) = ∂N/L − N ∂L/L²`.
    fn current_row(
        &self,
        g: usize,
        k: usize,
        x: &DVector<f64>,
        gaps: &[(f64, f64)],
        rows: &[Row],
        cmd: f64,
    ) -> Row {
        let (n, ns) = (self.n_dof(), self.states.len());
        let magnet = &self.coil.magnet;
        let ((a_raw, a_dot), i) = (gaps[g], x[k]);
        let a = self.coil.gap(a_raw);
        let (l, (l_i, l_a)) = (
            magnet.incremental_inductance(i, a),
            magnet.incremental_inductance_slopes(i, a),
        );
        let am = a.m();
        let e = l * i / am;
        let v = self.voltage(cmd, i, a_raw);
        let big_n = v - magnet.resistance * i + e * a_dot;
        if i <= 0.0 && big_n / l < 0.0 {
            return Row::zeros(ns);
        }
        // Rows over the whole state of the floored gap, its rate and i.
        let mut d_a = Row::zeros(ns);
        d_a.rows_mut(0, n).axpy(-floor_slope(a_raw), &rows[g], 0.0);
        let mut d_adot = Row::zeros(ns);
        d_adot.rows_mut(n, n).axpy(-1.0, &rows[g], 0.0);
        let mut d_i = Row::zeros(ns);
        d_i[k] = 1.0;
        let d_v = self.voltage_row(g, i, a_raw, cmd, &d_a, &d_i, rows);
        let d_l = &d_i * l_i + &d_a * l_a;
        let d_e = &d_i * ((l_i * i + l) / am) + &d_a * (l_a * i / am - e / am);
        let d_n = d_v - &d_i * magnet.resistance + d_e * a_dot + d_adot * e;
        d_n / l - d_l * (big_n / (l * l))
    }

    /// `∂v/∂x` of magnet `g`'s chopper: the law's gains through the
    /// current limit and the DC link (zero slope where either clamps).
    #[allow(clippy::too_many_arguments)]
    fn voltage_row(
        &self,
        g: usize,
        i: f64,
        a_raw: f64,
        cmd: f64,
        d_a: &Row,
        d_i: &Row,
        rows: &[Row],
    ) -> Row {
        let ns = self.states.len();
        let magnet = &self.coil.magnet;
        let a = self.coil.gap(a_raw);
        let l = magnet.incremental_inductance(i, a);
        let cap = self
            .protection
            .voltage_cap(i, magnet.resistance, l, self.period);
        let limited = cmd.min(cap);
        if self.chopper.output(limited).1 {
            return Row::zeros(ns);
        }
        if let (Some(limit), true) = (self.protection.current_limit, cap < cmd) {
            // cap = R i_max + L (i_max − i)/T.
            let (l_i, l_a) = magnet.incremental_inductance_slopes(i, a);
            let headroom = limit.a() - i;
            return (d_i * (l_i * headroom - l) + d_a * (l_a * headroom)) / self.period;
        }
        self.command_row(g, rows)
    }

    /// `∂u/∂x` of the command of magnet `g`: its law's gains on its
    /// carrier's sensor readings and currents.
    pub(super) fn command_row(&self, g: usize, rows: &[Row]) -> Row {
        let (n, ns) = (self.n_dof(), self.states.len());
        let mut row = Row::zeros(ns);
        let Some(d) = self.drives.iter().find(|d| d.magnets.contains(&g)) else {
            return row;
        };
        let j = d.magnets.iter().position(|&m| m == g).unwrap_or(0);
        let s = &d.sensitivity;
        for (p, &sensor) in d.sensors.iter().enumerate() {
            // A reading's gap is a0 − h·q, its rate −h·q̇.
            row.rows_mut(0, n).axpy(-s.gap[(j, p)], &rows[sensor], 1.0);
            row.rows_mut(n, n).axpy(-s.rate[(j, p)], &rows[sensor], 1.0);
        }
        for (l, &other) in d.magnets.iter().enumerate() {
            if let Some(k) = self.magnets[other].current {
                row[k] += s.current[(j, l)];
            }
        }
        row
    }
}

/// `∂(floored gap)/∂(gap)`: the force law sees no gap below the floor.
fn floor_slope(a: f64) -> f64 {
    if a > FORCE_FLOOR {
        1.0
    } else {
        0.0
    }
}
