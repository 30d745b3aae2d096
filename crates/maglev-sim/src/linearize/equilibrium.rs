//! The levitated equilibrium: Newton's method on the reduced right-hand
//! side (rates zero, so the unknowns are the positions and the currents).

use super::error::LinearizeError;
use super::model::VehicleModel;
use maglev_model::units::Current;
use maglev_model::{Gap, G};
use nalgebra::DVector;

/// Newton steps before giving up; from the nominal configuration a single
/// broken coil converges in well under ten.
const MAX_STEPS: usize = 60;
/// The scaled residual (accelerations over g, current rates over
/// `i0 R/L`) below which the point is an equilibrium: round-off of sums of
/// 10⁴ N forces on 10³ kg bodies is ~10⁻¹³ g.
const TOLERANCE: f64 = 1e-10;

/// Where the vehicle rests levitated.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    pub state: DVector<f64>,
    /// Gap and current of every magnet, module-major.
    pub gaps: Vec<Gap>,
    pub currents: Vec<Current>,
    /// Newton steps taken.
    pub steps: usize,
    /// The scaled residual left.
    pub residual: f64,
}

impl VehicleModel {
    /// The equilibrium next to the simulation's starting state, or why
    /// there is none the simulation could hold: Newton does not converge,
    /// or a magnet would hang outside the rail-to-skid range, need a
    /// negative current, saturate its chopper or trip its protection.
    pub fn equilibrium(&self) -> Result<Equilibrium, LinearizeError> {
        let (n, ns) = (self.n_dof(), self.states.len());
        let unknowns: Vec<usize> = (0..n).chain(2 * n..ns).collect();
        let equations: Vec<usize> = (n..ns).collect();
        let scale = self.residual_scale();
        let residual = |x: &DVector<f64>| {
            let f = self.derivative(x);
            DVector::from_iterator(equations.len(), equations.iter().map(|&e| f[e] * scale[e]))
        };
        let mut x = self.start();
        let mut r = residual(&x);
        let mut steps = 0;
        while r.amax() > TOLERANCE {
            if steps == MAX_STEPS {
                return Err(none(format!(
                    "Newton's method left a scaled residual of {:.1e} after {MAX_STEPS} steps",
                    r.amax()
                )));
            }
            let mut j = self.jacobian(&x).select_rows(&equations);
            for (row, &e) in equations.iter().enumerate() {
                j.row_mut(row).scale_mut(scale[e]);
            }
            let step = j
                .select_columns(&unknowns)
                .lu()
                .solve(&r)
                .ok_or_else(|| none("the Jacobian of the force balance is singular".into()))?;
            (x, r) = backtrack(&x, &r, &step, &unknowns, &residual);
            steps += 1;
            if !r.iter().all(|v| v.is_finite()) {
                return Err(none(
                    "Newton's method left the range of finite forces".into(),
                ));
            }
        }
        self.check(&x)?;
        Ok(Equilibrium {
            gaps: self
                .gaps(&x)
                .into_iter()
                .map(|(a, _)| Gap::from_m(a))
                .collect(),
            currents: self.currents(&x).into_iter().map(Current::from_a).collect(),
            state: x,
            steps,
            residual: r.amax(),
        })
    }

    /// Per state: accelerations over g, current rates over `i0 R/L` at the
    /// nominal gap (the rate at which a coil's current relaxes).
    fn residual_scale(&self) -> Vec<f64> {
        let n = self.n_dof();
        let m = &self.coil.magnet;
        let i0 = self.start_currents.iter().sum::<f64>() / self.start_currents.len().max(1) as f64;
        let rate = i0 * m.resistance / m.inductance(Gap::from_m(self.reference));
        (0..self.states.len())
            .map(|k| if k < 2 * n { 1.0 / G } else { 1.0 / rate })
            .collect()
    }

    /// Refuses an equilibrium the simulation cannot be in.
    fn check(&self, x: &DVector<f64>) -> Result<(), LinearizeError> {
        let gaps = self.gaps(x);
        let currents = self.currents(x);
        let commands = self.commands(&gaps, &currents);
        let trip = self.protection.trip_current.a();
        for (g, m) in self.magnets.iter().enumerate() {
            let name = self.magnet_name(&m.id);
            let a = gaps[g].0;
            if !(a > 0.0 && a < self.skid_gap) {
                return Err(none(format!(
                    "{name} would hang at {:.2} mm, outside the rail (0) to skid ({:.1} mm) range",
                    a * 1e3,
                    self.skid_gap * 1e3
                )));
            }
            if m.current.is_none() {
                continue;
            }
            let (i, u) = (currents[g], commands[g]);
            let reason = if i <= 0.0 {
                Some(format!("{name} would need {i:.2} A"))
            } else if i > trip {
                Some(format!(
                    "{name} would carry {i:.1} A, past the {trip:.0} A trip"
                ))
            } else if self.chopper.output(u).1 {
                Some(format!("{name}'s chopper would saturate ({u:.0} V)"))
            } else {
                None
            };
            if let Some(r) = reason {
                return Err(none(r));
            }
        }
        Ok(())
    }
}

fn none(reason: String) -> LinearizeError {
    LinearizeError::NoEquilibrium(reason)
}

/// The Newton step `x − t·step` on the unknowns, halving `t` while the
/// residual grows (at most ten times: a full step that overshoots far from
/// the root is cut back, one near it is taken whole).
fn backtrack(
    x: &DVector<f64>,
    r: &DVector<f64>,
    step: &DVector<f64>,
    unknowns: &[usize],
    residual: &impl Fn(&DVector<f64>) -> DVector<f64>,
) -> (DVector<f64>, DVector<f64>) {
    let mut t = 1.0;
    loop {
        let mut trial = x.clone();
        for (s, &u) in step.iter().zip(unknowns) {
            trial[u] -= t * s;
        }
        let rt = residual(&trial);
        if rt.norm() < r.norm() || t < 1e-3 {
            return (trial, rt);
        }
        t *= 0.5;
    }
}
