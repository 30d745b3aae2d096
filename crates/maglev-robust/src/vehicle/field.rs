//! The coupled vehicle's right-hand side over a box, in outward-rounded
//! interval arithmetic: its value (for the equilibrium's residual) and its
//! Jacobian (for the mean-value enclosure `f(x) − f(x*) ∈ [J](x − x*)`).
//!
//! The equations are those of [`CoupledLoop`]; the magnet law is the
//! module proofs' ([`MagnetLaw`]). The box must keep every gap above the
//! force law's floor and below the skids, every working current positive
//! and below the trip, and the current limit's cap above `U_dc` (so the
//! chopper's voltage is `clamp(u, v_min, U_dc)`, `v_min` = `−U_dc` or 0 for
//! a bridge with a shorted switch): [`Field::on`] refuses a box
//! that does not, with the reason. Inside such a box the only kink left is
//! the voltage clamp, whose slope between two points lies in `[0, 1]`.

use crate::proof::enclosure::{izeros, IMat, MagnetLaw};
use crate::proof::field::{clamp, clamp_slope};
use crate::proof::interval::Interval;
use maglev_model::contact::FORCE_FLOOR;
use maglev_model::coupled::CoupledLoop;
use nalgebra::DVector;

fn pt(x: f64) -> Interval {
    Interval::point(x)
}

/// `Σ_k a_k x_k` for f64 `a` over intervals `x`, skipping zero terms (an
/// outward-rounded `0·x` is not exactly 0).
pub(super) fn dot(a: impl IntoIterator<Item = f64>, x: &[Interval]) -> Interval {
    a.into_iter()
        .zip(x)
        .filter(|(a, _)| *a != 0.0)
        .fold(pt(0.0), |acc, (a, x)| acc + *x * a)
}

/// One working magnet's quantities on a box.
struct OnBox<'a> {
    current: usize,
    /// The law's gains on the state.
    gains: &'a DVector<f64>,
    a: Interval,
    a_dot: Interval,
    i: Interval,
    /// The law's command and the chopper's voltage, within
    /// `[min_voltage, U_dc]`.
    u: Interval,
    v: Interval,
    min_voltage: f64,
}

/// The vehicle's field on one box.
pub(crate) struct Field<'a> {
    lp: &'a CoupledLoop,
    law: MagnetLaw,
    x: &'a [Interval],
    /// Per magnet; `None` for a broken coil.
    magnets: Vec<Option<OnBox<'a>>>,
    /// `M⁻¹ h_m` of every magnet, over the degrees of freedom.
    lever: Vec<Vec<Interval>>,
    /// The hulls of every magnet's gap and every working current.
    gaps: Interval,
    currents: Interval,
}

impl<'a> Field<'a> {
    /// The field on the box `x`, or why the box leaves the region where the
    /// field is smooth but for the voltage clamp.
    /// `names` names the magnets in the reasons (by their index if short).
    pub(crate) fn on(
        lp: &'a CoupledLoop,
        x: &'a [Interval],
        names: &[String],
    ) -> Result<Self, String> {
        let name = |m: usize| {
            names
                .get(m)
                .cloned()
                .unwrap_or_else(|| format!("magnet {}", m + 1))
        };
        let n = lp.n_dof;
        let law = MagnetLaw::new(&lp.magnet, pt(1.0));
        let (q, rates) = (&x[..n], &x[n..2 * n]);
        let u_dc = lp.dc_voltage.v();
        let trip = lp.protection.trip_current.a();
        let mut magnets = Vec::with_capacity(lp.magnets.len());
        let (mut gaps, mut currents): (Option<Interval>, Option<Interval>) = (None, None);
        for (m, site) in lp.magnets.iter().enumerate() {
            let a = pt(site.rest_gap.m()) - dot(site.height.iter().copied(), q);
            if !(a.lo > FORCE_FLOOR && a.hi < lp.skid_gap.m()) {
                return Err(format!(
                    "{} may reach a gap of [{:.2}, {:.2}] mm, outside ({:.1}, {:.1}) mm",
                    name(m),
                    a.lo * 1e3,
                    a.hi * 1e3,
                    FORCE_FLOOR * 1e3,
                    lp.skid_gap.mm()
                ));
            }
            gaps = Some(gaps.map_or(a, |g| g.hull(a)));
            let Some(drive) = &site.drive else {
                magnets.push(None);
                continue;
            };
            let i = x[drive.current];
            currents = Some(currents.map_or(i, |c| c.hull(i)));
            if !(i.lo > 0.0 && i.hi < trip) {
                return Err(format!(
                    "{} may carry [{:.1}, {:.1}] A, outside (0, {trip:.0}) A",
                    name(m),
                    i.lo,
                    i.hi
                ));
            }
            if let Some(limit) = lp.protection.current_limit {
                // cap = R i_max + L (i_max − i)/T, with 1/L from the law.
                let (inv_l, _) = law.inv_inductance(i, a);
                let cap = law.r * limit.a() + (pt(limit.a()) - i) / (inv_l * lp.period);
                if cap.lo.is_nan() || cap.lo <= u_dc {
                    return Err(format!(
                        "{}'s current limit may cap its voltage below {u_dc:.0} V",
                        name(m)
                    ));
                }
            }
            let u = pt(drive.bias) + dot(drive.gains.iter().copied(), x);
            magnets.push(Some(OnBox {
                current: drive.current,
                gains: &drive.gains,
                a_dot: -dot(site.height.iter().copied(), rates),
                a,
                i,
                v: clamp(u, drive.min_voltage, u_dc),
                u,
                min_voltage: drive.min_voltage,
            }));
        }
        let lever = lp
            .magnets
            .iter()
            .map(|site| {
                (0..n)
                    .map(|r| {
                        dot(
                            lp.inverse_mass.row(r).iter().copied(),
                            &to_points(&site.height),
                        )
                    })
                    .collect()
            })
            .collect();
        Ok(Self {
            lp,
            law,
            x,
            magnets,
            lever,
            gaps: gaps.unwrap_or(pt(0.0)),
            currents: currents.unwrap_or(pt(0.0)),
        })
    }

    /// The hulls of every magnet's gap (m) and every working current (A)
    /// over the box.
    pub(crate) fn ranges(&self) -> (Interval, Interval) {
        (self.gaps, self.currents)
    }

    /// `ẋ` on the box.
    pub(crate) fn eval(&self) -> Vec<Interval> {
        let (lp, x) = (self.lp, self.x);
        let n = lp.n_dof;
        let mut dx = vec![pt(0.0); lp.n_states];
        dx[..n].copy_from_slice(&x[n..2 * n]);
        // Generalized forces: magnets up, springs and loads down.
        let mut gen: Vec<Interval> = lp.loads.iter().map(|&l| -pt(l)).collect();
        for (site, m) in lp.magnets.iter().zip(&self.magnets) {
            let Some(m) = m else { continue };
            let f = self.law.force(m.i, m.a);
            add_scaled(&mut gen, site.height.iter().copied(), f);
            let (inv_l, _) = self.law.inv_inductance(m.i, m.a);
            dx[m.current] = (m.v - self.law.r * m.i) * inv_l + m.i / m.a * m.a_dot;
        }
        for s in &lp.springs {
            let f = pt(s.preload.n())
                + dot(s.row.iter().copied(), &x[..n]) * s.stiffness
                + dot(s.row.iter().copied(), &x[n..2 * n]) * s.damping;
            add_scaled(&mut gen, s.row.iter().copied(), -f);
        }
        for r in 0..n {
            dx[n + r] = dot(lp.inverse_mass.row(r).iter().copied(), &gen) + pt(lp.gravity[r]);
        }
        dx
    }

    /// `[J] ∋ ∂f/∂x` at every point of the box (the clamp's slope as `0`,
    /// `1` or `[0, 1]`).
    pub(crate) fn jacobian(&self) -> IMat {
        let lp = self.lp;
        let n = lp.n_dof;
        let mut j = izeros(lp.n_states, lp.n_states);
        for d in 0..n {
            j[d][n + d] = pt(1.0);
        }
        for s in &lp.springs {
            // −M⁻¹ r (k r·q + d r·q̇).
            let lever: Vec<Interval> = (0..n)
                .map(|r| dot(lp.inverse_mass.row(r).iter().copied(), &to_points(&s.row)))
                .collect();
            for (r, l) in lever.iter().enumerate() {
                for (c, &rc) in s.row.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                    j[n + r][c] = j[n + r][c] - *l * (rc * s.stiffness);
                    j[n + r][n + c] = j[n + r][n + c] - *l * (rc * s.damping);
                }
            }
        }
        for ((site, m), lever) in lp.magnets.iter().zip(&self.magnets).zip(&self.lever) {
            let Some(m) = m else { continue };
            let h = &site.height;
            // Force: ∂F/∂i on the current, ∂F/∂a · (−h) on the positions.
            let (f_i, f_a) = self.law.force_partials(m.i, m.a);
            for (r, l) in lever.iter().enumerate() {
                j[n + r][m.current] = j[n + r][m.current] + *l * f_i;
                for (c, &hc) in h.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                    j[n + r][c] = j[n + r][c] - *l * f_a * hc;
                }
            }
            // Current rate: through i, a = a0 − h·q, ȧ = −h·q̇ and v.
            let [g_i, g_a, g_adot, g_v] = self.law.rate_partials(m.i, m.a, m.a_dot, m.v);
            let row = &mut j[m.current];
            row[m.current] = row[m.current] + g_i;
            for (c, &hc) in h.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                row[c] = row[c] - g_a * hc;
                row[n + c] = row[n + c] - g_adot * hc;
            }
            let through = g_v * clamp_slope(m.u, m.min_voltage, lp.dc_voltage.v());
            for (c, &k) in m.gains.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                row[c] = row[c] + through * k;
            }
        }
        j
    }
}

fn to_points(v: &DVector<f64>) -> Vec<Interval> {
    v.iter().map(|&x| pt(x)).collect()
}

/// `acc += a f` for f64 `a` and interval `f`.
fn add_scaled(acc: &mut [Interval], a: impl IntoIterator<Item = f64>, f: Interval) {
    for (acc, a) in acc.iter_mut().zip(a) {
        if a != 0.0 {
            *acc = *acc + f * a;
        }
    }
}
