//! Equilibria of the nonlinear closed loop (f64 Newton) and the moment
//! argument that proves a module lost.
//!
//! At an equilibrium of the 12-state model the car body rests on its springs
//! at their static load (`y = c`, each spring carries `M_C g / 2`: the car
//! is symmetric about the beam centre), so the beam sees the seed's constant
//! end loads and the equilibrium is that of the 8-state model: force and
//! pitch balance of the beam, and for each working magnet the law's
//! voltage equal to `R i` (no current change). Newton's point is only an
//! approximation: the proof never assumes `f(x*) = 0`, it encloses the
//! residual `f(x*)` rigorously and carries it as a constant disturbance
//! ([`crate::proof::enclosure`]).

use super::case::Spread;
use maglev_control::ModuleGain;
use maglev_model::contact::FORCE_FLOOR;
use maglev_model::module::{ModuleModel, ModuleState};
use maglev_model::{Gap, Voltage, G};
use nalgebra::{DMatrix, DVector};

/// An approximate equilibrium of the closed loop with the magnets in
/// `working` (0-based) driven by the law and the others carrying no current.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The 8-state module state (rates zero, failed currents zero).
    pub x: ModuleState,
    /// The law's voltages `u*` of the working magnets (unsaturated).
    pub voltage: [Voltage; 4],
    /// Largest residual of the Newton equations (m/s², V).
    pub residual: f64,
}

/// Why Newton found no usable equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub enum NoEquilibrium {
    /// Newton did not converge from the nominal point.
    NoConvergence { residual: f64 },
    /// It converged to a state outside the free-floating region.
    Outside { what: String },
}

/// The equations: beam heave and pitch balance, and `u_j − R i_j = 0` for
/// the working magnets. Unknowns `(c1, c2, i_j for j in working)`.
fn equations(
    model: &ModuleModel,
    gain: &ModuleGain,
    alpha: f64,
    law_ref: &ModuleState,
    bias: &[f64; 4],
    working: &[usize],
    z: &DVector<f64>,
) -> (DVector<f64>, DMatrix<f64>, ModuleState, [f64; 4]) {
    let m = working.len();
    let mut x = ModuleState::zeros();
    x[0] = z[0];
    x[1] = z[1];
    for (k, &j) in working.iter().enumerate() {
        x[4 + j] = z[2 + k];
    }
    let a = model.magnet_gaps([x[0], x[1]]);
    let mob = model.mobility();
    let ends = maglev_model::module::mobility(
        model.beam_mass,
        model.beam_inertia,
        &model.end_x,
        &model.end_x,
    );
    let half = model.car_load() / 2.0;
    let mut h = DVector::zeros(2 + m);
    let mut jac = DMatrix::zeros(2 + m, 2 + m);
    for k in 0..2 {
        h[k] = G + (ends[(k, 0)] + ends[(k, 1)]) * half;
    }
    let mut volts = [0.0; 4];
    for (kk, &j) in working.iter().enumerate() {
        let gap = Gap::from_m(a[j]);
        let i = x[4 + j];
        let f = model.magnet.force(i, gap);
        let (ki, kz) = (model.magnet.k_i(i, gap), model.magnet.k_z(i, gap));
        for k in 0..2 {
            h[k] -= mob[(k, j)] * f;
            jac[(k, 2 + kk)] = -mob[(k, j)] * ki;
            for l in 0..2 {
                jac[(k, l)] += mob[(k, j)] * kz * model.weights[(j, l)];
            }
        }
        let dx = x - law_ref;
        let u = bias[j] - alpha * (gain.row(j) * dx)[0];
        volts[j] = u;
        h[2 + kk] = u - model.magnet.resistance * i;
        for l in 0..2 {
            jac[(2 + kk, l)] = -alpha * gain[(j, l)];
        }
        for (ll, &jj) in working.iter().enumerate() {
            jac[(2 + kk, 2 + ll)] = -alpha * gain[(j, 4 + jj)];
        }
        jac[(2 + kk, 2 + kk)] -= model.magnet.resistance;
    }
    (h, jac, x, volts)
}

/// Damped Newton from the nominal point (the law's reference).
pub fn closed_loop_equilibrium(
    model: &ModuleModel,
    gain: &ModuleGain,
    alpha: f64,
    working: &[usize],
    dc_voltage: f64,
) -> Result<Equilibrium, NoEquilibrium> {
    let op = model.nominal_point();
    let law_ref = model.state_at(&op);
    let hv = model.holding_voltage(&op);
    let bias = [hv[0], hv[1], hv[2], hv[3]];
    let m = working.len();
    let mut z = DVector::zeros(2 + m);
    z[0] = law_ref[0];
    z[1] = law_ref[1];
    for k in 0..m {
        z[2 + k] = model.nominal_current.a();
    }
    // Residual scales: accelerations (m/s²) and volts.
    let scale = |h: &DVector<f64>| {
        h.iter()
            .enumerate()
            .map(|(k, v)| if k < 2 { v.abs() / G } else { v.abs() })
            .fold(0.0, f64::max)
    };
    let mut last = f64::INFINITY;
    for _ in 0..100 {
        let (h, jac, x, volts) = equations(model, gain, alpha, &law_ref, &bias, working, &z);
        let r = scale(&h);
        last = r;
        // Round-off of the equations is ~1e-13 g and ~1e-12 V.
        if r < 1e-11 {
            return accept(model, x, volts, working, dc_voltage, r);
        }
        let Some(step) = jac.lu().solve(&(-&h)) else {
            break;
        };
        // Keep gaps and currents physical: at most 1 mm and 5 A per step.
        let mut t: f64 = 1.0;
        for k in 0..2 + m {
            let lim = if k < 2 { 1e-3 } else { 5.0 };
            if step[k].abs() * t > lim {
                t = lim / step[k].abs();
            }
        }
        z += step * t;
    }
    Err(NoEquilibrium::NoConvergence { residual: last })
}

fn accept(
    model: &ModuleModel,
    x: ModuleState,
    voltage: [f64; 4],
    working: &[usize],
    dc_voltage: f64,
    residual: f64,
) -> Result<Equilibrium, NoEquilibrium> {
    let a = model.magnet_gaps([x[0], x[1]]);
    let skid = model.contact.skid_gap.m();
    if let Some(j) = (0..4).find(|&j| a[j] <= FORCE_FLOOR) {
        return Err(NoEquilibrium::Outside {
            what: format!("magnet {} gap {:.3} mm at the rail", j + 1, a[j] * 1e3),
        });
    }
    if let Some(k) = (0..2).find(|&k| x[k] >= skid) {
        return Err(NoEquilibrium::Outside {
            what: format!("end {} gap {:.3} mm on the skids", k + 1, x[k] * 1e3),
        });
    }
    for &j in working {
        if x[4 + j] <= 0.0 {
            return Err(NoEquilibrium::Outside {
                what: format!("magnet {} current {:.2} A", j + 1, x[4 + j]),
            });
        }
        if voltage[j].abs() >= dc_voltage {
            return Err(NoEquilibrium::Outside {
                what: format!(
                    "magnet {} needs {:.1} V at rest, beyond U_dc = {dc_voltage} V",
                    j + 1,
                    voltage[j]
                ),
            });
        }
    }
    Ok(Equilibrium {
        x,
        voltage: voltage.map(Voltage::from_v),
        residual,
    })
}

/// The moment argument that a module is lost: `Some(reason)` when every
/// working magnet lies strictly on one side of the centre of mass (or none
/// works), with failed forces that are zero (`failed_bound = None`) or
/// bounded by `failed_bound[j]` (N) for all time.
///
/// Let `M_p = Σ m (x − p) z` be the first moment of beam and car about a
/// transverse line at `p` (`z` down). Springs act at the same `x` on beam and
/// car, so they cancel; gravity acts at the centre `x = 0` and a magnet's
/// lift `F_j ≥ 0` at `x_j`. Take `p` the working magnet nearest the centre
/// (all working magnets at `x ≥ p > 0`, say). Then
/// `M̈_p = −p W + Σ_j (p − x_j) F_j ≤ −p W + Σ_failed (p − x_j)⁺ F̄_j`,
/// a negative constant when the bracket is. So `M_p → −∞` quadratically,
/// while a levitated module keeps every gap in `(0, skid)`, hence a bounded
/// beam, and a bounded car body (a damped linear oscillator driven by the
/// bounded beam through a strictly proper transfer `(ds + k)/(Ms² + ds + k)`):
/// the module must touch the skids or the rail in finite time.
pub fn moment_argument(
    model: &ModuleModel,
    working: &[usize],
    failed_bound: Option<&[f64; 4]>,
    spread: &Spread,
) -> Option<String> {
    // The lightest module the spread allows: the argument must hold for it.
    let weight =
        (model.beam_mass * (1.0 - spread.beam_mass) + model.car_mass * (1.0 - spread.car_mass)) * G;
    let xs = model.magnet_x;
    if working.is_empty() {
        // Heave: M z̈_cm = W − Σ F_j, so the centre of mass runs away when
        // the failed lift stays below W (a levitated module keeps it bounded).
        let lift: f64 = failed_bound.map_or(0.0, |b| b.iter().sum());
        if lift >= weight * (1.0 - 1e-9) {
            return None;
        }
        return Some(format!(
            "no magnet works: at most {lift:.0} N of lift for a weight of {weight:.0} N"
        ));
    }
    let pos = working.iter().all(|&j| xs[j] > 0.0);
    let neg = working.iter().all(|&j| xs[j] < 0.0);
    if !(pos || neg) {
        return None;
    }
    let p = if pos {
        working.iter().map(|&j| xs[j]).fold(f64::INFINITY, f64::min)
    } else {
        working
            .iter()
            .map(|&j| xs[j])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    // Worst failed contribution, in the direction that helps the module.
    let mut help = 0.0;
    if let Some(b) = failed_bound {
        for j in (0..4).filter(|j| !working.contains(j)) {
            let lever = if pos { p - xs[j] } else { xs[j] - p };
            help += lever.max(0.0) * b[j];
        }
    }
    // Both sides with a 1e-9 relative guard for the round-off of W and help.
    let need = p.abs() * weight;
    if help >= need * (1.0 - 1e-9) {
        return None;
    }
    let side = if pos { "rear" } else { "front" };
    let mags: Vec<String> = working.iter().map(|j| (j + 1).to_string()).collect();
    Some(format!(
        "no equilibrium: the working magnets {{{}}} all lie on the {side} half, so the \
         first moment about magnet {} falls at {:.0} N·m or faster while levitated \
         (it must stay bounded): the module touches down",
        mags.join(","),
        working.iter().find(|&&j| xs[j] == p).map_or(0, |j| j + 1),
        need - help
    ))
}
