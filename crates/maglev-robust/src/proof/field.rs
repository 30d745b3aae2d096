//! The post-fault closed loop as a vector field over boxes: its value and
//! its Jacobian in outward-rounded interval arithmetic, for the validated
//! integration of the fault transient ([`crate::proof::reach`]).
//!
//! The state is the reduced layout of [`Layout`] in SI units (`c1, c2, ċ1,
//! ċ2`, the working currents, the car's `y1, y2, ẏ1, ẏ2`). The field is the
//! module model's own (`ModuleModel::derivative_with_car`): the saturating
//! force law and the coil's `di/dt = (v − R i)/L_inc + (i/a) ȧ`, both at the
//! floored gap `max(a, FORCE_FLOOR)`, the law `u = u_bias − α K' (x − x_ref)`
//! and the chopper `v = clamp(u, ±U_dc)`. A failed magnet's lift enters
//! either as a bounded input ([`FailedLift::Input`]) or, for a coil that
//! de-excites through both diodes at `−U_dc` (gate-drive loss), from its
//! current, carried as a state after the reduced layout's with the same
//! coil law at `v = −U_dc` ([`FailedLift::Coil`]): the lift of a coil
//! that still carries 20 A is then a function of the state, not any value
//! between zero and its flux linkage's bound. Rail and skid contact and the
//! diodes' blocking are not in it: [`crate::proof::reach`] checks that the
//! enclosure stays where they do not act (a de-exciting coil's state is
//! dropped for a flux bound before its current may reach zero), or stops at
//! the contact it proves.
//!
//! The two clamps (voltage and gap floor) are Lipschitz, not smooth: their
//! slope between any two points lies in `[0, 1]`, so a Jacobian that takes
//! the clamp's slope as `1`, `0` or `[0, 1]` (inside, beyond, straddling)
//! still encloses every difference quotient along a segment in the box,
//! which is all the mean-value form needs.

use super::case::Spread;
use super::enclosure::{izeros, k_si_exact, Data, IMat, LawData, Layout};
use super::interval::Interval;
use maglev_model::contact::FORCE_FLOOR;
use maglev_model::module::ModuleModel;
use maglev_model::G;

fn pt(x: f64) -> Interval {
    Interval::point(x)
}

/// `clamp(x, lo, hi)` over an interval (monotone: the bounds clamp).
pub(crate) fn clamp(x: Interval, lo: f64, hi: f64) -> Interval {
    Interval::new(x.lo.clamp(lo, hi), x.hi.clamp(lo, hi))
}

/// The slopes of `clamp(·, lo, hi)` between points of `x`.
pub(crate) fn clamp_slope(x: Interval, lo: f64, hi: f64) -> Interval {
    if x.lo > lo && x.hi < hi {
        pt(1.0)
    } else if x.lo >= hi || x.hi <= lo {
        pt(0.0)
    } else {
        Interval::new(0.0, 1.0)
    }
}

/// How a failed magnet's lift enters the field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum FailedLift {
    /// An input anywhere in this interval (N); the coil's state, if it has
    /// one, is frozen (`ẋ = 0`, no coupling).
    Input(Interval),
    /// The coil de-excites at `−U_dc` while its current (the state
    /// [`Field::coil`]) is positive; the force law gives its lift.
    Coil,
}

/// The closed loop of one posed case.
pub(crate) struct Field<'a> {
    pub(crate) data: Data,
    law: &'a LawData<'a>,
    pub(crate) layout: &'a Layout,
    dc_voltage: f64,
    /// The failed magnets (0-based), in the order of the lift inputs.
    pub(crate) failed: Vec<usize>,
    /// Whether the failed coils' currents are states (after the reduced
    /// layout's, in the order of `failed`).
    coil_states: bool,
    /// `−α K'_{j s}` of each working magnet on each state.
    gains: Vec<Vec<Interval>>,
}

/// What the field's rows need of one magnet on a box.
struct MagnetOnBox {
    /// The raw gap (m) and its rate.
    a: Interval,
    a_dot: Interval,
    /// The gap the force law sees, `max(a, FORCE_FLOOR)`, and its slope.
    a_eff: Interval,
    floor_slope: Interval,
}

impl<'a> Field<'a> {
    /// The loop of `layout` at `dc_voltage`; with `coil_states`, the
    /// failed coils' currents are states (they de-excite at `−U_dc`).
    pub(crate) fn new(
        model: &ModuleModel,
        law: &'a LawData<'a>,
        layout: &'a Layout,
        dc_voltage: f64,
        spread: &Spread,
        coil_states: bool,
    ) -> Self {
        let failed: Vec<usize> = (0..4).filter(|j| !layout.working.contains(j)).collect();
        let dim = layout.n() + if coil_states { failed.len() } else { 0 };
        let gains = (0..layout.nw())
            .map(|kk| {
                // The law feeds back no failed coil's current (k_si_exact
                // is 0 beyond the reduced layout).
                (0..dim)
                    .map(|s| match k_si_exact(law, layout, kk, s) {
                        // Exactly zero (not a rounded product's ±tiny).
                        0.0 => pt(0.0),
                        k => pt(-law.alpha) * pt(k),
                    })
                    .collect()
            })
            .collect();
        Self {
            data: Data::new(model, spread),
            law,
            layout,
            dc_voltage,
            failed,
            coil_states,
            gains,
        }
    }

    /// The number of states: the reduced layout's and the failed coils'
    /// currents when they are states.
    pub(crate) fn dim(&self) -> usize {
        self.layout.n()
            + if self.coil_states {
                self.failed.len()
            } else {
                0
            }
    }

    /// The state of failed magnet `m`'s current (in the order of
    /// [`Field::failed`]), if the failed coils have states.
    pub(crate) fn coil(&self, m: usize) -> Option<usize> {
        self.coil_states.then(|| self.layout.n() + m)
    }

    /// The flux linkage of failed magnet `m`'s coil on the box `x` (Wb),
    /// from its current state.
    pub(crate) fn coil_flux(&self, m: usize, x: &[Interval]) -> Option<Interval> {
        let c = self.coil(m)?;
        let a = self.magnet(self.failed[m], x).a_eff;
        Some(self.data.law.flux(x[c], a))
    }

    /// Magnet `j`'s gap quantities on the box `x`.
    fn magnet(&self, j: usize, x: &[Interval]) -> MagnetOnBox {
        let w = self.data.w[j];
        let a = x[0] * w[0] + x[1] * w[1];
        MagnetOnBox {
            a,
            a_dot: x[2] * w[0] + x[3] * w[1],
            a_eff: a.max(pt(FORCE_FLOOR)),
            floor_slope: clamp_slope(a, FORCE_FLOOR, f64::INFINITY),
        }
    }

    /// The raw gap of magnet `j` (m) on the box `x`.
    pub(crate) fn gap(&self, j: usize, x: &[Interval]) -> Interval {
        self.magnet(j, x).a
    }

    /// The law's voltage `u` of working magnet `kk` on the box `x`.
    pub(crate) fn command(&self, kk: usize, x: &[Interval]) -> Interval {
        let mut u = pt(self.law.bias[self.layout.working[kk]]);
        // K' acts on x − x_ref: the reduced states' references are the
        // module's (the car's columns of K are zero).
        for (s, g) in self.gains[kk].iter().enumerate() {
            if g.lo == 0.0 && g.hi == 0.0 {
                continue;
            }
            let r = match s {
                0..=3 => self.law.reference[s],
                _ => self.law.reference[4 + self.layout.working[s - 4]],
            };
            u = u + *g * (x[s] - pt(r));
        }
        u
    }

    /// The downward force of the air spring at beam end `l` (N).
    fn spring(&self, l: usize, x: &[Interval]) -> Interval {
        let (y, yd) = (self.layout.y(l), self.layout.yd(l));
        self.data.car_half_load * self.data.rho_c
            + self.data.k * (x[y] - x[l])
            + self.data.d * (x[yd] - x[2 + l])
    }

    /// The current rate `(v − R i)/L_inc + (i/a) ȧ` of magnet `j`'s coil,
    /// current `i`, at the voltage `v` on the box `x`.
    fn current_rate(&self, j: usize, i: Interval, v: Interval, x: &[Interval]) -> Interval {
        let m = self.magnet(j, x);
        let (inv_l, _) = self.data.law.inv_inductance(i, m.a_eff);
        (v - self.data.law.r * i) * inv_l + i / m.a_eff * m.a_dot
    }

    /// `ẋ` on the box `x` with the failed magnets' lift `lift` (N, upward,
    /// in the order of [`Field::failed`]).
    pub(crate) fn eval(&self, x: &[Interval], lift: &[FailedLift]) -> Vec<Interval> {
        let lay = self.layout;
        let d = &self.data;
        let mut dx = vec![pt(0.0); self.dim()];
        let springs = [self.spring(0, x), self.spring(1, x)];
        let mut up = [pt(0.0); 4];
        for (kk, &j) in lay.working.iter().enumerate() {
            let i = x[lay.cur(kk)];
            up[j] = d.law.force(i, self.magnet(j, x).a_eff);
            let v = clamp(self.command(kk, x), -self.dc_voltage, self.dc_voltage);
            dx[lay.cur(kk)] = self.current_rate(j, i, v, x);
        }
        for (m, (&j, lift)) in self.failed.iter().zip(lift).enumerate() {
            up[j] = match (lift, self.coil(m)) {
                (FailedLift::Input(w), _) => *w,
                (FailedLift::Coil, Some(c)) => {
                    let i = x[c];
                    dx[c] = self.current_rate(j, i, pt(-self.dc_voltage), x);
                    d.law.force(i, self.magnet(j, x).a_eff)
                }
                (FailedLift::Coil, None) => unreachable!("a coil's lift needs its state"),
            };
        }
        for r in 0..2 {
            dx[r] = x[2 + r];
            let mut acc = pt(0.0);
            for (e, f) in d.ends[r].iter().zip(&springs) {
                acc = acc + *e * *f;
            }
            for (j, f) in up.iter().enumerate() {
                acc = acc - d.mob[r][j] * *f;
            }
            dx[2 + r] = pt(G) + acc * d.inv_rho_b;
            dx[lay.y(r)] = x[lay.yd(r)];
            let mut car = pt(0.0);
            for (c, f) in d.car[r].iter().zip(&springs) {
                car = car + *c * *f;
            }
            dx[lay.yd(r)] = pt(G) - car * d.inv_rho_c;
        }
        dx
    }

    /// The Jacobian `∂ẋ/∂x` over the box `x` with the failed magnets' lift
    /// `lift` (an input has no state derivative), as [`Jacobian`]'s parts.
    pub(crate) fn jacobian(&self, x: &[Interval], lift: &[FailedLift]) -> Jacobian {
        let lay = self.layout;
        let d = &self.data;
        let n = self.dim();
        let mut jac = izeros(n, n);
        let mut through = Vec::with_capacity(lay.nw());
        for r in 0..2 {
            jac[r][2 + r] = pt(1.0);
            jac[lay.y(r)][lay.yd(r)] = pt(1.0);
            for l in 0..2 {
                // Springs: k (y_l − c_l) + d (ẏ_l − ċ_l), down on the beam,
                // up on the car.
                let e = d.ends[r][l] * d.inv_rho_b;
                let c = d.car[r][l] * d.inv_rho_c;
                for (col, coef) in [(lay.y(l), d.k), (l, -d.k), (lay.yd(l), d.d), (2 + l, -d.d)] {
                    jac[2 + r][col] = jac[2 + r][col] + e * coef;
                    jac[lay.yd(r)][col] = jac[lay.yd(r)][col] - c * coef;
                }
            }
        }
        for (kk, &j) in lay.working.iter().enumerate() {
            let u = self.command(kk, x);
            let v = clamp(u, -self.dc_voltage, self.dc_voltage);
            let g_v = self.coil_rows(&mut jac, j, lay.cur(kk), x, v);
            through.push(g_v * clamp_slope(u, -self.dc_voltage, self.dc_voltage));
        }
        for (m, (&j, lift)) in self.failed.iter().zip(lift).enumerate() {
            if let (FailedLift::Coil, Some(c)) = (lift, self.coil(m)) {
                // The voltage is −U_dc whatever the state: no path through
                // the law.
                self.coil_rows(&mut jac, j, c, x, pt(-self.dc_voltage));
            }
        }
        Jacobian { rest: jac, through }
    }

    /// The Jacobian's entries of magnet `j`'s coil, whose current is state
    /// `ci`, at the voltage `v`: its force on the beam ends' rows and its
    /// current rate's row (without the voltage's own dependence on the
    /// state); returns `∂(di/dt)/∂v`.
    fn coil_rows(
        &self,
        jac: &mut IMat,
        j: usize,
        ci: usize,
        x: &[Interval],
        v: Interval,
    ) -> Interval {
        let d = &self.data;
        let m = self.magnet(j, x);
        let i = x[ci];
        let w = d.w[j];
        let (f_i, f_a) = d.law.force_partials(i, m.a_eff);
        let f_a = f_a * m.floor_slope;
        for r in 0..2 {
            let mob = d.mob[r][j] * d.inv_rho_b;
            jac[2 + r][ci] = jac[2 + r][ci] - mob * f_i;
            for l in 0..2 {
                jac[2 + r][l] = jac[2 + r][l] - mob * f_a * w[l];
            }
        }
        let [g_i, g_a, g_adot, g_v] = d.law.rate_partials(i, m.a_eff, m.a_dot, v);
        let g_a = g_a * m.floor_slope;
        for l in 0..2 {
            jac[ci][l] = jac[ci][l] + g_a * w[l];
            jac[ci][2 + l] = jac[ci][2 + l] + g_adot * w[l];
        }
        jac[ci][ci] = jac[ci][ci] + g_i;
        g_v
    }

    /// `−α K'_{j s}` of working magnet `kk` on reduced state `s`.
    pub(crate) fn gain(&self, kk: usize, s: usize) -> Interval {
        self.gains[kk][s]
    }
}

/// `J = rest + Σ_k e_{i_k} through_k g_kᵀ`: the law's path through the
/// chopper (`∂(di_k/dt)/∂v · clamp′(u_k)`, one scalar interval per working
/// magnet, times the law's gain row `g_k = −α K'_k`) kept apart from the
/// rest. The clamp's slope is one unknown per magnet, shared by the whole
/// row: folding it into every entry would let each entry pick its own
/// slope, and a set that is thin along `u_k` (as it is where the command
/// rides the voltage limit) would be widened as if it were not.
pub(crate) struct Jacobian {
    pub(crate) rest: IMat,
    pub(crate) through: Vec<Interval>,
}

impl Jacobian {
    /// The plain interval matrix (each entry with its own slope).
    pub(crate) fn full(&self, field: &Field) -> IMat {
        let mut jac = self.rest.clone();
        for (kk, c) in self.through.iter().enumerate() {
            let ci = field.layout.cur(kk);
            for (s, entry) in jac[ci].iter_mut().enumerate() {
                let g = field.gain(kk, s);
                if g.lo != 0.0 || g.hi != 0.0 {
                    *entry = *entry + *c * g;
                }
            }
        }
        jac
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::proof::enclosure::LawData;
    use maglev_control::seed001;
    use maglev_model::module::ModuleCarState;
    use maglev_model::ModuleParams;

    /// A state off equilibrium, in the module model's 12-state layout.
    fn state(model: &ModuleModel) -> ModuleCarState {
        let op = model.nominal_point();
        let x8 = model.state_at(&op);
        let mut x = ModuleCarState::zeros();
        x.fixed_rows_mut::<8>(0).copy_from(&x8);
        x[0] += 0.4e-3;
        x[1] -= 0.2e-3;
        x[2] = 0.03;
        x[3] = -0.01;
        x[4] *= 1.1;
        x[6] *= 0.95;
        x[8] = x[0] + 0.1e-3;
        x[9] = x[1] - 0.3e-3;
        x[10] = 0.01;
        x
    }

    /// `x` in the field's state order: the reduced layout's, then the
    /// failed coils' currents when they are states.
    fn ordered(field: &Field, x: &ModuleCarState) -> Vec<f64> {
        let lay = field.layout;
        let mut v = vec![0.0; field.dim()];
        v[..4].copy_from_slice(&[x[0], x[1], x[2], x[3]]);
        for (k, &j) in lay.working.iter().enumerate() {
            v[lay.cur(k)] = x[4 + j];
        }
        for l in 0..2 {
            v[lay.y(l)] = x[8 + l];
            v[lay.yd(l)] = x[10 + l];
        }
        for (m, &j) in field.failed.iter().enumerate() {
            if let Some(c) = field.coil(m) {
                v[c] = x[4 + j];
            }
        }
        v
    }

    /// The module model's rows of the field's states, in the field's order.
    fn model_rows(field: &Field) -> Vec<usize> {
        let lay = field.layout;
        let coils = (0..field.failed.len()).filter_map(|m| field.coil(m).map(|_| field.failed[m]));
        (0..4)
            .chain(lay.working.iter().map(|j| 4 + j))
            .chain(8..12)
            .chain(coils.map(|j| 4 + j))
            .collect()
    }

    /// The field equals `derivative_with_car` for magnet 2 failed: a coil
    /// break (no current, no lift) and a gate-drive loss (its current a
    /// state, the coil driven at −U_dc).
    #[test]
    fn the_field_is_the_module_models_own() {
        let model = ModuleModel::new(&ModuleParams::cms3());
        let gain = seed001::k_prime();
        let law = LawData::of(&model, &gain, seed001::ALPHA);
        let layout = Layout {
            working: vec![0, 2, 3],
        };
        for coil_states in [false, true] {
            let field = Field::new(
                &model,
                &law,
                &layout,
                330.0,
                &Spread::default(),
                coil_states,
            );
            let mut x = state(&model);
            let (lift, u_failed) = if coil_states {
                (FailedLift::Coil, -330.0)
            } else {
                x[5] = 0.0;
                (FailedLift::Input(pt(0.0)), 0.0)
            };
            let xr: Vec<Interval> = ordered(&field, &x).into_iter().map(pt).collect();
            // The model's voltages: the law's, clamped; the failed coil's.
            let mut u = maglev_model::module::ModuleInput::zeros();
            u[1] = u_failed;
            for (k, &j) in layout.working.iter().enumerate() {
                let c = field.command(k, &xr);
                u[j] = c.mid_rad().0.clamp(-330.0, 330.0);
            }
            let want = model.derivative_with_car(&x, &u);
            let got = field.eval(&xr, &[lift]);
            for (s, &row) in model_rows(&field).iter().enumerate() {
                // The interval encloses the f64 evaluation up to its
                // rounding (a few ulps of the largest term: the currents'
                // ~1e4 A/s).
                let tol = 1e-9 * (1.0 + want[row].abs());
                assert!(
                    got[s].lo - tol <= want[row] && want[row] <= got[s].hi + tol,
                    "coil states {coil_states}, row {row}: {:?} vs {}",
                    got[s],
                    want[row]
                );
            }
        }
    }

    /// Every secant of the field between two points of a small box lies in
    /// the interval Jacobian over the box (mean-value theorem): healthy,
    /// and with magnet 2 de-exciting as a state.
    #[test]
    fn the_jacobian_encloses_central_differences() {
        let model = ModuleModel::new(&ModuleParams::cms3());
        let gain = seed001::k_prime();
        let law = LawData::of(&model, &gain, seed001::ALPHA);
        let healthy = Layout {
            working: vec![0, 1, 2, 3],
        };
        let faulted = Layout {
            working: vec![0, 2, 3],
        };
        for (layout, lift) in [(&healthy, vec![]), (&faulted, vec![FailedLift::Coil])] {
            let field = Field::new(&model, &law, layout, 330.0, &Spread::default(), true);
            let mid = ordered(&field, &state(&model));
            // A box of ±1 % of typical scales around the state.
            let scale = |s: usize| match s {
                0 | 1 => 1e-5,
                2 | 3 => 1e-4,
                _ if s == layout.y(0) || s == layout.y(1) => 1e-5,
                _ if s == layout.yd(0) || s == layout.yd(1) => 1e-4,
                _ => 1e-2,
            };
            let bx: Vec<Interval> = mid
                .iter()
                .enumerate()
                .map(|(s, &v)| Interval::around(v, scale(s)))
                .collect();
            let jac = field.jacobian(&bx, &lift).full(&field);
            let f = |p: &[f64]| -> Vec<f64> {
                let pi: Vec<Interval> = p.iter().map(|&v| pt(v)).collect();
                field
                    .eval(&pi, &lift)
                    .iter()
                    .map(|v| v.mid_rad().0)
                    .collect()
            };
            for c in 0..field.dim() {
                let h = scale(c) * 0.5;
                let (mut p, mut m) = (mid.clone(), mid.clone());
                p[c] += h;
                m[c] -= h;
                let (fp, fm) = (f(&p), f(&m));
                for r in 0..field.dim() {
                    let slope = (fp[r] - fm[r]) / (2.0 * h);
                    let tol = 1e-6 * (1.0 + slope.abs());
                    assert!(
                        jac[r][c].lo - tol <= slope && slope <= jac[r][c].hi + tol,
                        "∂{r}/∂{c}: {:?} vs {slope}",
                        jac[r][c]
                    );
                }
            }
        }
    }
}
