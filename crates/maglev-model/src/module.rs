//! The reduced nonlinear model of the 4-magnet module (docs/physics.md) and
//! its linearization.
//!
//! A rigid uniform beam of mass `M_B` and length `4d` carries four magnets at
//! `−3d/2, −d/2, d/2, 3d/2`; the gap sensors sit at the end magnets and give
//! the two states `c1`, `c2`. Gaps at the inner magnets are interpolated:
//! `a = W c` with `W = [[1,0],[2/3,1/3],[1/3,2/3],[0,1]]`. Downward is
//! positive, so a larger gap is a beam that moved down. The car body is either
//! a constant load at the two module ends (the seed's model) or a rigid body
//! of its own on two air springs ([`ModuleModel::derivative_with_car`]).

use crate::contact::{Contact, ContactLaw};
use crate::magnet::{Magnet, G};
use crate::params::ModuleParams;
use crate::units::{Current, Gap};
use nalgebra::{SMatrix, SVector};

/// `[c1, c2, ċ1, ċ2, i1, i2, i3, i4]`: end gaps (m), their rates (m/s) and
/// the four coil currents (A).
pub type ModuleState = SVector<f64, 8>;
/// The four magnet voltages (V).
pub type ModuleInput = SVector<f64, 4>;
/// The module state plus the car body at the two spring points:
/// `[.., y1, y2, ẏ1, ẏ2]` (downward, equal to `c` when the springs carry
/// exactly their static load).
pub type ModuleCarState = SVector<f64, 12>;
/// System matrix of the 8-state module.
pub type ModuleA = SMatrix<f64, 8, 8>;
/// Input matrix of the 8-state module.
pub type ModuleB = SMatrix<f64, 8, 4>;

/// The module's mirror image (magnets 1 ↔ 4 and 2 ↔ 3, ends swapped) on the
/// state: state `k` maps to `STATE_MIRROR[k]`.
pub const STATE_MIRROR: [usize; 8] = [1, 0, 3, 2, 7, 6, 5, 4];

/// Where the module is linearized: gap and current at each magnet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// End gaps `c1`, `c2`.
    pub ends: [Gap; 2],
    /// Gaps at the four magnets, interpolated from the ends.
    pub gaps: [Gap; 4],
    /// Coil currents.
    pub currents: [Current; 4],
}

/// The reduced module model built from a parameter set.
#[derive(Debug, Clone, PartialEq)]
pub struct ModuleModel {
    pub magnet: Magnet,
    pub beam_mass: f64,
    /// Beam pitch inertia `M_B (4d)² / 12` (kg·m²).
    pub beam_inertia: f64,
    pub car_mass: f64,
    /// Car-body share pitch inertia, same length as the beam (kg·m²).
    pub car_inertia: f64,
    /// Magnet positions along the beam (m).
    pub magnet_x: [f64; 4],
    /// Sensor and air-spring positions: the end magnets (m).
    pub end_x: [f64; 2],
    /// Interpolation of magnet gaps from end gaps.
    pub weights: SMatrix<f64, 4, 2>,
    pub spring_stiffness: f64,
    pub spring_damping: f64,
    pub nominal_gap: Gap,
    pub nominal_current: Current,
    /// Landing skids (at the module ends) and rail contact.
    pub contact: ContactLaw,
}

impl ModuleModel {
    pub fn new(p: &ModuleParams) -> Self {
        let magnet_x = p.magnet_x();
        let end_x = [magnet_x[0], magnet_x[3]];
        let length = p.beam_length();
        let mut weights = SMatrix::<f64, 4, 2>::zeros();
        for (j, &x) in magnet_x.iter().enumerate() {
            let s = (x - end_x[0]) / (end_x[1] - end_x[0]);
            weights[(j, 0)] = 1.0 - s;
            weights[(j, 1)] = s;
        }
        Self {
            magnet: p.magnet(),
            beam_mass: p.module.beam_mass,
            beam_inertia: p.module.beam_mass * length * length / 12.0,
            car_mass: p.module.car_mass,
            car_inertia: p.module.car_mass * length * length / 12.0,
            magnet_x,
            end_x,
            weights,
            spring_stiffness: p.secondary.stiffness,
            spring_damping: p.secondary.damping,
            nominal_gap: p.nominal_gap(),
            nominal_current: p.module.nominal_current,
            contact: ContactLaw::for_mass(p.module.beam_mass + p.module.car_mass, p.skid_gap()),
        }
    }

    /// Gaps at the four magnets from the end gaps.
    pub fn magnet_gaps(&self, c: [f64; 2]) -> [f64; 4] {
        let a = self.weights * SVector::<f64, 2>::from(c);
        [a[0], a[1], a[2], a[3]]
    }

    /// `∂c̈_k/∂f_j`: end accelerations per unit downward force at each magnet.
    pub fn mobility(&self) -> SMatrix<f64, 2, 4> {
        mobility(
            self.beam_mass,
            self.beam_inertia,
            &self.end_x,
            &self.magnet_x,
        )
    }

    /// The car load `M_C g` (N), carried at the two module ends.
    pub fn car_load(&self) -> f64 {
        self.car_mass * G
    }

    /// The nominal operating point of the seed: both ends at `a0`, `i0` in
    /// every magnet.
    pub fn nominal_point(&self) -> OperatingPoint {
        let a = self.nominal_gap;
        OperatingPoint {
            ends: [a; 2],
            gaps: [a; 4],
            currents: [self.nominal_current; 4],
        }
    }

    /// The operating point with end gaps `c1`, `c2` where each magnet carries a
    /// quarter of the load, which balances both heave and pitch.
    pub fn balanced_point(&self, c1: Gap, c2: Gap) -> OperatingPoint {
        let gaps = self.magnet_gaps([c1.m(), c2.m()]).map(Gap::from_m);
        let quarter = (self.beam_mass + self.car_mass) * G / 4.0;
        OperatingPoint {
            ends: [c1, c2],
            gaps,
            currents: gaps.map(|a| Current::from_a(self.magnet.current_for(quarter, a))),
        }
    }

    /// The equilibrium state at an operating point (rates zero).
    pub fn state_at(&self, op: &OperatingPoint) -> ModuleState {
        let mut x = ModuleState::zeros();
        x[0] = op.ends[0].m();
        x[1] = op.ends[1].m();
        x.fixed_rows_mut::<4>(4)
            .copy_from_slice(&op.currents.map(Current::a));
        x
    }

    /// The voltages that hold an operating point (`R i`).
    pub fn holding_voltage(&self, op: &OperatingPoint) -> ModuleInput {
        ModuleInput::from(op.currents.map(|i| self.magnet.resistance * i.a()))
    }

    /// Magnet forces (N, upwards) at a state.
    pub fn forces(&self, x: &ModuleState) -> [f64; 4] {
        let a = self.magnet_gaps([x[0], x[1]]);
        std::array::from_fn(|j| self.magnet.force(x[4 + j], self.contact.floor(a[j])))
    }

    /// The nonlinear ODE with the car body as a constant load (the seed's model).
    pub fn derivative(&self, x: &ModuleState, u: &ModuleInput) -> ModuleState {
        let half_load = self.car_load() / 2.0;
        let (accel, di) = self.beam_dynamics(x, u, [half_load; 2]);
        let mut dx = ModuleState::zeros();
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = accel[0];
        dx[3] = accel[1];
        dx.fixed_rows_mut::<4>(4).copy_from(&di);
        dx
    }

    /// The nonlinear ODE with the car body on two air springs.
    pub fn derivative_with_car(&self, x: &ModuleCarState, u: &ModuleInput) -> ModuleCarState {
        let beam = x.fixed_rows::<8>(0).into_owned();
        let (y, y_dot) = ([x[8], x[9]], [x[10], x[11]]);
        let springs: [f64; 2] = std::array::from_fn(|k| {
            self.car_load() / 2.0
                + self.spring_stiffness * (y[k] - beam[k])
                + self.spring_damping * (y_dot[k] - beam[2 + k])
        });
        let (accel, di) = self.beam_dynamics(&beam, u, springs);
        let car = mobility(self.car_mass, self.car_inertia, &self.end_x, &self.end_x)
            * SVector::<f64, 2>::from(springs.map(|f| -f));
        let mut dx = ModuleCarState::zeros();
        dx[0] = x[2];
        dx[1] = x[3];
        dx[2] = accel[0];
        dx[3] = accel[1];
        dx.fixed_rows_mut::<4>(4).copy_from(&di);
        dx[8] = x[10];
        dx[9] = x[11];
        dx[10] = G + car[0];
        dx[11] = G + car[1];
        dx
    }

    /// End accelerations and current rates, given the downward spring forces
    /// on the beam at its two ends.
    fn beam_dynamics(
        &self,
        x: &ModuleState,
        u: &ModuleInput,
        springs: [f64; 2],
    ) -> ([f64; 2], SVector<f64, 4>) {
        let c = [x[0], x[1]];
        let a = self.magnet_gaps(c);
        let a_dot = self.weights * SVector::<f64, 2>::new(x[2], x[3]);
        let forces = self.forces(x);
        let mut down = SVector::<f64, 4>::from(forces.map(|f| -f));
        // Rail contact acts at each magnet.
        for j in 0..4 {
            down[j] += self.contact.rail_force(a[j], a_dot[j]);
        }
        let mob = self.mobility();
        let ends = mobility(self.beam_mass, self.beam_inertia, &self.end_x, &self.end_x);
        let skid: [f64; 2] = std::array::from_fn(|k| self.contact.skid_force(c[k], x[2 + k]));
        let on_ends = SVector::<f64, 2>::new(springs[0] + skid[0], springs[1] + skid[1]);
        let accel = mob * down + ends * on_ends;
        let di = SVector::<f64, 4>::from_fn(|j, _| {
            let rate = self
                .magnet
                .current_rate(u[j], x[4 + j], self.contact.floor(a[j]), a_dot[j]);
            // Freewheel diodes: the current of a two-quadrant chopper never
            // reverses.
            if x[4 + j] <= 0.0 && rate < 0.0 {
                0.0
            } else {
                rate
            }
        });
        ([G + accel[0], G + accel[1]], di)
    }

    /// Analytic linearization of [`ModuleModel::derivative`] at an operating
    /// point held by its holding voltage: `ẋ = A Δx + B Δu` (the seed's
    /// t1..t4), with the derivatives of the saturating force law.
    pub fn linearize(&self, op: &OperatingPoint) -> (ModuleA, ModuleB) {
        let mob = self.mobility();
        let mut a = ModuleA::zeros();
        let mut b = ModuleB::zeros();
        a[(0, 2)] = 1.0;
        a[(1, 3)] = 1.0;
        for j in 0..4 {
            let (i, gap) = (op.currents[j].a(), op.gaps[j]);
            let (k_i, k_z) = (self.magnet.k_i(i, gap), self.magnet.k_z(i, gap));
            // Incremental inductance and motional back-EMF of the coil.
            let l = self.magnet.incremental_inductance(i, gap);
            let emf = self.magnet.back_emf(i, gap);
            for k in 0..2 {
                // c̈_k = Σ_j mob_kj (−ΔF_j), ΔF_j = k_i Δi_j − k_z Σ_l W_jl Δc_l
                a[(2 + k, 4 + j)] = -mob[(k, j)] * k_i;
                for l in 0..2 {
                    a[(2 + k, l)] += mob[(k, j)] * k_z * self.weights[(j, l)];
                }
            }
            // di_j/dt = (v_j − R i_j + e_j ȧ_j) / L_j: at a holding voltage
            // the bracket vanishes, so L_j's own variation drops out.
            a[(4 + j, 4 + j)] = -self.magnet.resistance / l;
            for m in 0..2 {
                a[(4 + j, 2 + m)] = emf * self.weights[(j, m)] / l;
            }
            b[(4 + j, j)] = 1.0 / l;
        }
        (a, b)
    }
}

/// End accelerations of a free rigid bar (mass `m`, pitch inertia `inertia`)
/// at points `at` per unit downward force at points `from`:
/// `c̈_k = Σ_j f_j (1/m + x_k x_j / I)`.
pub fn mobility<const K: usize, const J: usize>(
    m: f64,
    inertia: f64,
    at: &[f64; K],
    from: &[f64; J],
) -> SMatrix<f64, K, J> {
    SMatrix::from_fn(|k, j| 1.0 / m + at[k] * from[j] / inertia)
}

/// Contact state of the reduced module, for reporting.
impl ModuleModel {
    pub fn contact_at(&self, x: &ModuleState) -> Contact {
        let a = self.magnet_gaps([x[0], x[1]]);
        self.contact.classify(&a, &[x[0], x[1]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> ModuleModel {
        ModuleModel::new(&ModuleParams::cms3())
    }

    #[test]
    fn mobility_reproduces_the_seed_coefficients() {
        // c̈1 = (1/(16 M_B))(−43ΔF1 − 25ΔF2 − 7ΔF3 + 11ΔF4) for upward ΔF.
        let m = model();
        let mob = m.mobility() * (16.0 * m.beam_mass);
        let expect = [[43.0, 25.0, 7.0, -11.0], [-11.0, 7.0, 25.0, 43.0]];
        for k in 0..2 {
            for j in 0..4 {
                assert!((mob[(k, j)] - expect[k][j]).abs() < 1e-9, "{k},{j}");
            }
        }
    }

    #[test]
    fn seed_t1_matches_the_linearization() {
        let m = model();
        let op = m.nominal_point();
        let (a, _) = m.linearize(&op);
        let kz = m.magnet.k_z(26.0, m.nominal_gap);
        let t1 = (43.0 * kz + 50.0 * kz / 3.0 + 7.0 * kz / 3.0) / (16.0 * m.beam_mass);
        let t2 = (25.0 * kz / 3.0 + 14.0 * kz / 3.0 - 11.0 * kz) / (16.0 * m.beam_mass);
        assert!((a[(2, 0)] / t1 - 1.0).abs() < 1e-12);
        assert!((a[(2, 1)] / t2 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn balanced_point_is_an_equilibrium() {
        let m = model();
        for (c1, c2) in [(7.0, 9.0), (9.0, 7.0), (8.0, 8.0)] {
            let op = m.balanced_point(Gap::from_mm(c1), Gap::from_mm(c2));
            let dx = m.derivative(&m.state_at(&op), &m.holding_voltage(&op));
            // Accelerations are sums of ~1e4 N / 1e3 kg terms: 1e-9 m/s² is
            // round-off.
            assert!(dx.amax() < 1e-9, "{dx}");
        }
    }
}
