//! The vehicle as one system: its continuous-time right-hand side, its
//! levitated equilibrium and the Jacobian there.
//!
//! The state is every mechanical degree of freedom rapier leaves free (a
//! module's heave and pitch, the car body's heave, pitch and roll; lateral
//! motion and yaw are locked), their rates, and the current of every coil
//! that is not broken. The right-hand side is assembled from the
//! simulation's own pieces: rapier's mass properties with its axis locks
//! ([`Mobility`]), the small-rotation kinematics of the time loop's
//! prediction ([`Motion`]), the coil's force law and circuit ([`Coil`]),
//! the air springs' [`AirSpring::force`], each carrier's [`Controller`] and
//! the averaged chopper with its protection. What it leaves out, and why
//! that is safe at a levitated equilibrium: contacts (nothing touches),
//! the track (flat: its irregularity is a disturbance, not a parameter),
//! the controllers' sample-and-hold (half a 0.1 ms sample of delay against
//! closed-loop poles below ~10³ rad/s) and the turning of lever arms
//! (second order in rotations of ~10⁻³ rad).
//!
//! Heave is rapier's `z` (up, m), roll and pitch its rotations about `x`
//! and `y` (rad), all from the configuration the simulation starts in.

use crate::coil::Coil;
use crate::control::{Controller, Reading, Sensitivity};
use crate::setup::Setup;
use crate::vehicle::AirSpring;
use crate::world::{Mobility, Motion, SimWorld, WorldBuilder};
use maglev_control::chopper::{AveragedChopper, Protection};
use maglev_model::contact::FORCE_FLOOR;
use nalgebra::{DMatrix, DVector};
use rapier3d::math::Vector;

mod equilibrium;
mod modes;

pub use equilibrium::Equilibrium;
pub use modes::{modes, Mode};

/// Why a vehicle cannot be linearised.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearizeError {
    #[error("the vehicle's law: {0}")]
    Law(String),
    #[error("module {carrier} has no magnet {}", magnet + 1)]
    NoSuchMagnet { carrier: usize, magnet: usize },
    #[error("{0}")]
    Body(String),
    #[error("no levitated equilibrium: {0}")]
    NoEquilibrium(String),
}

/// A body of the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyId {
    Car,
    /// A carrier (module beam) by its index.
    Carrier(usize),
}

/// A rigid-body motion rapier leaves free.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// Translation along `z` (m, up).
    Heave,
    /// Rotation about `x`, the direction of travel (rad).
    Roll,
    /// Rotation about `y`, to the left (rad).
    Pitch,
}

impl Axis {
    const ALL: [Axis; 3] = [Axis::Heave, Axis::Roll, Axis::Pitch];

    pub fn name(self) -> &'static str {
        match self {
            Axis::Heave => "heave",
            Axis::Roll => "roll",
            Axis::Pitch => "pitch",
        }
    }

    /// The body motion of a unit displacement along this axis.
    fn unit_motion(self) -> Motion {
        let mut m = Motion::default();
        match self {
            Axis::Heave => m.dx = Vector::Z,
            Axis::Roll => m.dtheta = Vector::X,
            Axis::Pitch => m.dtheta = Vector::Y,
        }
        m
    }

    /// The unit generalized force along this axis: a force or a torque.
    fn unit_load(self) -> (Vector, Vector) {
        match self {
            Axis::Heave => (Vector::Z, Vector::ZERO),
            Axis::Roll => (Vector::ZERO, Vector::X),
            Axis::Pitch => (Vector::ZERO, Vector::Y),
        }
    }

    /// This axis's component of a (linear, angular) acceleration.
    fn of(self, (a, alpha): (Vector, Vector)) -> f64 {
        match self {
            Axis::Heave => a.z,
            Axis::Roll => alpha.x,
            Axis::Pitch => alpha.y,
        }
    }
}

/// One mechanical degree of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Dof {
    pub body: BodyId,
    pub axis: Axis,
}

/// A magnet by its carrier and its 0-based index on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct MagnetId {
    pub carrier: usize,
    pub magnet: usize,
}

/// What one entry of the state vector is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum State {
    /// Displacement (m or rad).
    Position(Dof),
    /// Its rate (m/s or rad/s).
    Velocity(Dof),
    /// A coil current (A).
    Current(MagnetId),
}

/// A body with its rapier mass properties and the axes they leave free.
#[derive(Debug, Clone)]
struct Body {
    mobility: Mobility,
    /// Free axes with their index among the degrees of freedom.
    axes: Vec<(Axis, usize)>,
}

/// A point of a body where a vertical force acts.
#[derive(Debug, Clone, Copy)]
struct Point {
    body: usize,
    /// From the body's centre of mass at rest (m, world).
    lever: Vector,
}

#[derive(Debug, Clone)]
struct MagnetSite {
    id: MagnetId,
    at: Point,
    /// Gap at rest (m).
    rest_gap: f64,
    /// Index of its current in the state; `None` for a broken coil.
    current: Option<usize>,
}

#[derive(Debug, Clone)]
struct SpringSite {
    spec: AirSpring,
    carrier: Point,
    car: Point,
}

/// A carrier's controller and the magnets and sensors it drives.
#[derive(Debug, Clone)]
struct Drive {
    controller: Controller,
    sensitivity: Sensitivity,
    /// Global indices of its magnets and of each point's sensor magnet.
    magnets: Vec<usize>,
    sensors: Vec<usize>,
}

/// The coupled vehicle of a [`Setup`], some coils broken.
#[derive(Debug, Clone)]
pub struct VehicleModel {
    coil: Coil,
    chopper: AveragedChopper,
    protection: Protection,
    /// The controllers' sample period (s) and gap reference (m).
    period: f64,
    reference: f64,
    gravity: Vector,
    bodies: Vec<Body>,
    dofs: Vec<Dof>,
    magnets: Vec<MagnetSite>,
    springs: Vec<SpringSite>,
    /// Constant downward loads (N) at points.
    loads: Vec<(Point, f64)>,
    drives: Vec<Drive>,
    /// `b0_left`, .. per carrier.
    names: Vec<String>,
    /// Where the skids stop a carrier, and the protection trips (m, A).
    skid_gap: f64,
    states: Vec<State>,
    /// The simulation's starting currents, per magnet (A).
    start_currents: Vec<f64>,
}

/// One case of the vehicle linearised: its equilibrium, the Jacobian there
/// and its modes.
#[derive(Debug, Clone)]
pub struct Analysis {
    pub equilibrium: Equilibrium,
    pub jacobian: DMatrix<f64>,
    /// Sorted by decreasing real part.
    pub modes: Vec<Mode>,
}

impl Analysis {
    /// The spectral abscissa (1/s).
    pub fn max_re(&self) -> f64 {
        self.modes.first().map_or(f64::NEG_INFINITY, Mode::re)
    }

    /// Every eigenvalue in the open left half-plane.
    pub fn stable(&self) -> bool {
        self.max_re() < 0.0
    }
}

/// A row of partial derivatives over the positions or the whole state.
type Row = DVector<f64>;

impl VehicleModel {
    /// The vehicle of `setup` (its bodies as rapier builds them, its coils,
    /// springs, loads and controllers) with the coils of `open` broken:
    /// they carry no current and have no state.
    pub fn new(setup: &Setup, open: &[MagnetId]) -> Result<Self, LinearizeError> {
        let v = &setup.vehicle;
        let world = WorldBuilder::new(v)
            .step(setup.steps.mechanical_dt)
            .start_gap(v.nominal_gap)
            .build();
        let mut handles: Vec<_> = world.carriers.iter().map(|c| c.body).collect();
        handles.extend(world.car);
        let (bodies, dofs) = free_bodies(&world, &handles)?;
        let car = world.car.map(|_| handles.len() - 1);
        let offsets = v.magnet_offsets();
        for m in open {
            if v.carriers.get(m.carrier).map_or(0, |c| c.magnet_x.len()) <= m.magnet {
                return Err(LinearizeError::NoSuchMagnet {
                    carrier: m.carrier,
                    magnet: m.magnet,
                });
            }
        }
        let mut states: Vec<State> = dofs.iter().map(|d| State::Position(*d)).collect();
        states.extend(dofs.iter().map(|d| State::Velocity(*d)));
        let point = |b: usize, local: [f64; 3]| {
            let st = world.state(handles[b]);
            let p = st.pose.transform_point(Vector::from(local));
            (
                Point {
                    body: b,
                    lever: p - st.com,
                },
                p,
            )
        };
        let mut magnets = Vec::with_capacity(v.magnet_count());
        for (c, carrier) in v.carriers.iter().enumerate() {
            for (j, &x) in carrier.magnet_x.iter().enumerate() {
                let id = MagnetId {
                    carrier: c,
                    magnet: j,
                };
                let (at, p) = point(c, [x, 0.0, 0.0]);
                let current = (!open.contains(&id)).then(|| {
                    states.push(State::Current(id));
                    states.len() - 1
                });
                magnets.push(MagnetSite {
                    id,
                    at,
                    rest_gap: -p.z,
                    current,
                });
            }
        }
        let springs = match car {
            Some(car) => v
                .springs
                .iter()
                .map(|s| SpringSite {
                    spec: *s,
                    carrier: point(s.carrier, s.at).0,
                    car: point(car, s.car_at).0,
                })
                .collect(),
            None => Vec::new(),
        };
        let loads = v
            .loads
            .iter()
            .map(|l| (point(l.carrier, l.at).0, l.force))
            .collect();
        let controllers = setup.controllers().map_err(LinearizeError::Law)?;
        let drives = controllers
            .into_iter()
            .zip(&v.carriers)
            .enumerate()
            .map(|(c, (controller, carrier))| {
                let off = offsets[c];
                Ok(Drive {
                    sensitivity: controller.sensitivity().map_err(LinearizeError::Law)?,
                    controller,
                    magnets: (off..off + carrier.magnet_x.len()).collect(),
                    sensors: carrier.points.iter().map(|p| off + p.sensor).collect(),
                })
            })
            .collect::<Result<_, LinearizeError>>()?;
        let period = setup.control_steps() as f64 * setup.steps.dt;
        Ok(Self {
            coil: v.coil,
            chopper: AveragedChopper {
                dc_voltage: v.dc_voltage,
            },
            protection: v.protection,
            period,
            reference: setup.gap_reference,
            gravity: world.gravity(),
            bodies,
            dofs,
            magnets,
            springs,
            loads,
            drives,
            names: v
                .carriers
                .iter()
                .map(|c| format!("b{}_{}", c.info.bogie, c.info.side))
                .collect(),
            skid_gap: v.skid_gap,
            states,
            start_currents: v.levitation_currents(),
        })
    }

    /// The equilibrium, the Jacobian there and its modes.
    pub fn analyse(&self) -> Result<Analysis, LinearizeError> {
        let equilibrium = self.equilibrium()?;
        let jacobian = self.jacobian(&equilibrium.state);
        let modes = modes(&jacobian, &self.dofs, &self.masses())?;
        Ok(Analysis {
            equilibrium,
            jacobian,
            modes,
        })
    }

    /// What each entry of the state vector is.
    pub fn states(&self) -> &[State] {
        &self.states
    }

    /// The name of carrier `c` (`b2_left`).
    pub fn carrier_name(&self, c: usize) -> &str {
        &self.names[c]
    }

    /// `car heave`, `b2_left pitch`.
    pub fn dof_name(&self, d: &Dof) -> String {
        match d.body {
            BodyId::Car => format!("car {}", d.axis.name()),
            BodyId::Carrier(c) => format!("{} {}", self.names[c], d.axis.name()),
        }
    }

    /// `b2_left m3` (1-based magnet).
    pub fn magnet_name(&self, m: &MagnetId) -> String {
        format!("{} m{}", self.names[m.carrier], m.magnet + 1)
    }

    /// The mechanical degrees of freedom, in the order of the state.
    pub fn dofs(&self) -> &[Dof] {
        &self.dofs
    }

    /// The generalized mass of each degree of freedom (kg or kg·m²).
    pub fn masses(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.dofs.len()];
        for b in &self.bodies {
            for &(axis, d) in &b.axes {
                m[d] = 1.0
                    / axis.of(b.mobility.accel(
                        axis.unit_load().0,
                        axis.unit_load().1,
                        Vector::ZERO,
                    ));
            }
        }
        m
    }

    /// The state the simulation starts a levitated run in: every body at
    /// rest where it was built, the levitation currents in the coils.
    pub fn start(&self) -> DVector<f64> {
        let mut x = DVector::zeros(self.states.len());
        for (m, &i) in self.magnets.iter().zip(&self.start_currents) {
            if let Some(k) = m.current {
                x[k] = i;
            }
        }
        x
    }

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

    /// The magnets in their order (module-major, as the simulation's).
    pub fn magnet_ids(&self) -> Vec<MagnetId> {
        self.magnets.iter().map(|m| m.id).collect()
    }

    fn n_dof(&self) -> usize {
        self.dofs.len()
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
    fn commands(&self, gaps: &[(f64, f64)], currents: &[f64]) -> Vec<f64> {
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
    fn voltage(&self, cmd: f64, i: f64, a: f64) -> f64 {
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

    /// `∂(height)/∂(positions)` of a point: the displacement of each free
    /// axis's unit motion there.
    fn height_row(&self, p: &Point) -> Row {
        let mut row = Row::zeros(self.n_dof());
        for &(axis, d) in &self.bodies[p.body].axes {
            row[d] = axis.unit_motion().displacement(p.lever).z;
        }
        row
    }

    /// `∂(accelerations)/∂(generalized forces)`, block diagonal per body.
    fn inverse_mass(&self) -> DMatrix<f64> {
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
            let headroom = limit - i;
            return (d_i * (l_i * headroom - l) + d_a * (l_a * headroom)) / self.period;
        }
        self.command_row(g, rows)
    }

    /// `∂u/∂x` of the command of magnet `g`: its law's gains on its
    /// carrier's sensor readings and currents.
    fn command_row(&self, g: usize, rows: &[Row]) -> Row {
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

/// Each body's free axes, from rapier's mass properties with its locks: an
/// axis is free when a unit load along it accelerates the body along it.
/// Loads along a free axis must not move a locked one (yaw, sideways),
/// which this model has no state for.
fn free_bodies(
    world: &SimWorld,
    handles: &[rapier3d::prelude::RigidBodyHandle],
) -> Result<(Vec<Body>, Vec<Dof>), LinearizeError> {
    let n_carriers = world.carriers.len();
    let mut bodies = Vec::new();
    let mut dofs = Vec::new();
    for (b, &h) in handles.iter().enumerate() {
        let mobility = world.mobility(h);
        let id = if b < n_carriers {
            BodyId::Carrier(b)
        } else {
            BodyId::Car
        };
        let mut axes = Vec::new();
        for axis in Axis::ALL {
            let (f, tq) = axis.unit_load();
            let (a, alpha) = mobility.accel(f, tq, Vector::ZERO);
            if a.x != 0.0 || a.y != 0.0 || alpha.z != 0.0 {
                return Err(LinearizeError::Body(format!(
                    "a {} load on {id:?} moves it sideways or in yaw",
                    axis.name()
                )));
            }
            if axis.of((a, alpha)) > 0.0 {
                axes.push((axis, dofs.len()));
                dofs.push(Dof { body: id, axis });
            }
        }
        bodies.push(Body { mobility, axes });
    }
    Ok((bodies, dofs))
}
