//! Validated integration of the fault transient: a rigorous enclosure of
//! every trajectory of the post-fault loop from the state at the fault
//! instant, until it enters a certified ellipsoid (proven levitated), every
//! trajectory strikes the rail or lands (proven lost), or it proves neither.
//!
//! A certificate alone needs the fault-instant state inside its ellipsoid,
//! and the ellipsoid inside a box on which the loop's enclosure is tight
//! enough for one quadratic Lyapunov function: after a coil break the state
//! lies outside every such set by a factor of 3 to 13. The transient,
//! however, is one trajectory (or a thin bundle, the Krawczyk box of the
//! pre-fault state), and it can be enclosed directly:
//!
//! * **Step**: with an a-priori box `B ⊇ x([t, t+h])` from Picard's test
//!   `X + [0, h] f(B) ⊆ B`, the centre `x̂` of the set moves by
//!   `x̂ + h f₀(x̂) + (h²/2) J(B) f(B) + h G_w [0, W]` (`f₀` the field without
//!   the failed lift `w ∈ [0, W]`, `J` its interval Jacobian,
//!   [`crate::proof::field`]), and the rest of the set by the flow's
//!   derivative `V(h)`, enclosed by Picard's series of `V' = J V` over `B`
//!   to sixth order with its remainder: `x(t+h) ∈ Φ_h(x̂) + V (X − x̂)`.
//! * **Wrapping** (Lohner's QR method): the set is `x̂ + A r` with `r` an
//!   interval vector and `A` an orthogonal basis that follows the flow, so
//!   a bundle that rotates and shears is not re-boxed at every step; the
//!   new `r` is formed with a verified inverse of the new `A`, and the
//!   `n³` products use floating-point matrix products with a derived
//!   rounding bound (`MidRad`).
//! * **Coordinates**: the states are scaled by the exact powers of two that
//!   balance the loop's Jacobian at the fault (`scales`): without that,
//!   the loop's 10⁶ V/m from gap to coil voltage makes it so far from
//!   normal that the boxes inflate at ~10²/s where the flow contracts.
//! * **Steps** are controlled by the remainder's width: an absolute rate
//!   per second, or a small share of the set's width where the field has a
//!   kink (the voltage limit) inside the step.
//! * **The failed lift**: the failed coil's flux linkage `ψ` bounds it
//!   (`F = ψ²/(4C)`, [`crate::proof::transient`]) and is tracked as an upper
//!   bound: 0 after a coil break, `ψ − U_dc h` per step under gate-drive loss,
//!   `ψ / (1 + R a_min h / (2C))` freewheeling with `a_min` the failed
//!   magnet's smallest (floored) gap on the step's a-priori box.
//! * **Domain**: the field is the real loop only while the diodes do not
//!   block (working currents positive), the trip does not fire (below the
//!   trip current) and nothing touches the skids or the rail. Every a-priori
//!   box is checked against the first three; the rail is the fourth:
//!   an enclosure that has touched it proves levitation no more, and one whose
//!   whole set lies beyond it at some instant proves that every trajectory
//!   struck the rail by then. (A landing is never decided here: the skids
//!   would have to be in the field. The moment argument proves those.)

use super::enclosure::{izeros, IMat};
use super::field::Field;
use super::interval::Interval;
use super::transient::lift_bound;
use maglev_control::chopper::FaultKind;
use nalgebra::DMatrix;
use serde::Serialize;

fn pt(x: f64) -> Interval {
    Interval::point(x)
}

/// How the enclosure is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReachOptions {
    /// First step (s).
    pub initial_step: f64,
    /// Largest and smallest steps (s).
    pub max_step: f64,
    pub min_step: f64,
    /// Give up after this long (s).
    pub horizon: f64,
    /// Test for entry into the target every this long (s).
    pub check_every: f64,
    /// Growth of the remainder's width that the step control allows per
    /// second, in scaled units (about mm and A).
    pub width_rate: f64,
    /// Give up when a gap's enclosure is wider than this (m).
    pub max_gap_width: f64,
    /// The chopper's trip current (A): the field holds below it.
    pub trip_current: Option<f64>,
    /// The chopper's current limit (A), if it has one: the field does not
    /// model that limiter, so no transient is enclosed under it.
    pub current_limit: Option<f64>,
}

impl ReachOptions {
    /// These options for a chopper with protection `p`.
    pub fn protected_by(self, p: &maglev_model::params::Protection) -> Self {
        Self {
            trip_current: p.trip_current.is_finite().then_some(p.trip_current),
            current_limit: p.current_limit,
            ..self
        }
    }
}

impl Default for ReachOptions {
    fn default() -> Self {
        Self {
            initial_step: 2e-6,
            max_step: 2e-4,
            min_step: 1e-9,
            horizon: 3.0,
            check_every: 1e-3,
            width_rate: 2e-4,
            max_gap_width: 1.5e-3,
            trip_current: None,
            current_limit: None,
        }
    }
}

/// How the enclosure ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "end", rename_all = "snake_case")]
pub enum ReachEnd {
    /// The whole set entered target `target` with the bound `level < 1`.
    Entered { target: usize, level: f64 },
    /// Every trajectory had struck the rail (magnet 1-based) by `time`.
    StruckRail { magnet: usize },
    /// Neither: why.
    Undecided { reason: String },
}

/// The enclosure's record: where it ended and the bounds it proved on the
/// way (over every trajectory, from the fault to `time`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReachReport {
    pub end: ReachEnd,
    /// Time of the end (s after the fault).
    pub time: f64,
    pub steps: usize,
    /// Each magnet's gap range over the enclosure (mm, raw gap).
    pub gap_range_mm: [[f64; 2]; 4],
    /// The largest working current on the enclosure (A).
    pub peak_current: f64,
    /// The best (smallest) target bound seen (∞ if never finite).
    pub best_level: f64,
}

/// What the targets are asked at a check: the set's hull (SI, reduced
/// layout) and each failed magnet's flux-linkage bound (Wb).
pub(crate) struct Probe<'a> {
    pub(crate) hull: &'a [Interval],
    pub(crate) psi: &'a [f64],
}

/// Power-of-two scales of the reduced states (state = scale · scaled):
/// those of the Parlett–Reinsch balancing of the loop's Jacobian at the
/// fault-instant state, so that rows and columns of the Jacobian have
/// comparable norms. The loop couples a gap to its coil's current rate by
/// ~10⁶ V/m over the inductance: in plain units (mm, A) it is so far from
/// normal that the boxes of Lohner's method inflate at ~10²/s along a
/// trajectory whose every frozen Jacobian is stable; balanced, the set
/// stays thin for the whole transient.
fn scales(field: &Field, x0: &[Interval]) -> Vec<f64> {
    let n = x0.len();
    let j = field.jacobian(x0).full(field);
    let mid = DMatrix::from_fn(n, n, |r, c| j[r][c].mid_rad().0);
    let t = crate::scaling::balancing(&mid);
    t.diagonal().iter().map(|t| 1.0 / t).collect()
}

/// The Lohner set `x̂ + A r` in scaled coordinates.
struct Set {
    centre: Vec<f64>,
    basis: DMatrix<f64>,
    r: Vec<Interval>,
}

impl Set {
    fn hull(&self) -> Vec<Interval> {
        let n = self.centre.len();
        (0..n)
            .map(|i| {
                let mut acc = pt(self.centre[i]);
                for (k, rk) in self.r.iter().enumerate() {
                    acc = acc + *rk * self.basis[(i, k)];
                }
                acc
            })
            .collect()
    }
}

fn imat_vec(m: &IMat, v: &[Interval]) -> Vec<Interval> {
    m.iter()
        .map(|row| row.iter().zip(v).fold(pt(0.0), |acc, (a, b)| acc + *a * *b))
        .collect()
}

/// Every entry of `inner` lies in `outer`.
fn inside(inner: &[Interval], outer: &[Interval]) -> bool {
    inner
        .iter()
        .zip(outer)
        .all(|(a, b)| b.lo <= a.lo && a.hi <= b.hi)
}

/// The failed magnets' lift bound `[0, ψ²/(4C)]` (N).
fn lift(field: &Field, psi: &[f64]) -> Vec<Interval> {
    psi.iter()
        .map(|&p| Interval::new(0.0, lift_bound(p, field.data.c.lo)))
        .collect()
}

/// The domain test of one a-priori box: `Err(reason)` when the field may
/// not be the real loop on it.
fn in_domain(field: &Field, b: &[Interval], opts: &ReachOptions, skid: f64) -> Result<(), String> {
    let lay = field.layout;
    for (kk, &j) in lay.working.iter().enumerate() {
        let i = b[lay.cur(kk)];
        if i.lo <= 0.0 {
            return Err(format!(
                "magnet {}'s current may reach zero (the diodes block)",
                j + 1
            ));
        }
        if let Some(trip) = opts.trip_current {
            if i.hi >= trip {
                return Err(format!(
                    "magnet {}'s current may reach the {trip} A trip",
                    j + 1
                ));
            }
        }
    }
    if let Some(l) = (0..2).find(|&l| b[l].hi >= skid) {
        return Err(format!("end {} may touch its skids", l + 1));
    }
    Ok(())
}

/// Integrates the enclosure from `x0` (SI, reduced layout) with the failed
/// magnets' flux-linkage bounds `psi0` under `kind`; at every check,
/// `target` returns the best bound (`< 1`: inside) and which target gave it.
#[allow(clippy::too_many_arguments)]
pub(crate) fn reach(
    field: &Field,
    x0: &[Interval],
    psi0: &[f64],
    kind: FaultKind,
    dc_voltage: f64,
    skid: f64,
    opts: &ReachOptions,
    mut target: impl FnMut(&Probe) -> Option<(usize, f64)>,
) -> ReachReport {
    let lay = field.layout;
    let n = lay.n();
    let mut report = ReachReport {
        end: ReachEnd::Undecided {
            reason: String::new(),
        },
        time: 0.0,
        steps: 0,
        gap_range_mm: [[f64::INFINITY, f64::NEG_INFINITY]; 4],
        peak_current: 0.0,
        best_level: f64::INFINITY,
    };
    let undecided = |mut r: ReachReport, t: f64, reason: String| {
        r.end = ReachEnd::Undecided { reason };
        r.time = t;
        r
    };
    if let Some(limit) = opts.current_limit {
        let reason = format!("the chopper's {limit} A current limit is not in the field");
        return undecided(report, 0.0, reason);
    }
    let s = scales(field, x0);
    let to_si = |xi: &[Interval]| -> Vec<Interval> {
        xi.iter().zip(&s).map(|(v, k)| *v * *k).collect::<Vec<_>>()
    };
    let to_scaled = |x: &[Interval]| -> Vec<Interval> {
        x.iter().zip(&s).map(|(v, k)| *v / *k).collect::<Vec<_>>()
    };
    let xi0 = to_scaled(x0);
    let mut set = Set {
        centre: xi0.iter().map(|v| v.mid_rad().0).collect(),
        basis: DMatrix::identity(n, n),
        r: vec![pt(0.0); n],
    };
    for (k, v) in xi0.iter().enumerate() {
        set.r[k] = *v - pt(set.centre[k]);
    }
    let mut psi: Vec<f64> = match kind {
        FaultKind::MagnetOpen => vec![0.0; psi0.len()],
        _ => psi0.to_vec(),
    };
    let mut touched_rail = false;
    let mut h = opts.initial_step;
    let mut t = 0.0f64;
    let mut next_check = 0.0f64;
    loop {
        let hull_xi = set.hull();
        let hull = to_si(&hull_xi);
        // The rail on every set (the field ignores contact, so it is the
        // real loop only up to the first touch).
        for j in 0..4 {
            if field.gap(j, &hull).hi <= 0.0 {
                report.end = ReachEnd::StruckRail { magnet: j + 1 };
                report.time = t;
                return report;
            }
        }
        if t >= next_check && !touched_rail {
            next_check = t + opts.check_every;
            let probe = Probe {
                hull: &hull,
                psi: &psi,
            };
            if let Some((which, level)) = target(&probe) {
                report.best_level = report.best_level.min(level);
                if level < 1.0 {
                    report.end = ReachEnd::Entered {
                        target: which,
                        level,
                    };
                    report.time = t;
                    return report;
                }
            }
        }
        if t >= opts.horizon {
            let best = report.best_level;
            return undecided(
                report,
                t,
                format!(
                    "the enclosure had not entered a certified set by t = {:.2} s \
                     (best level {best:.2})",
                    opts.horizon
                ),
            );
        }
        let width = (0..4)
            .map(|j| field.gap(j, &hull).width())
            .fold(0.0, f64::max);
        if width > opts.max_gap_width {
            return undecided(
                report,
                t,
                format!(
                    "the enclosure grew to {:.2} mm wide by t = {:.1} ms",
                    width * 1e3,
                    t * 1e3
                ),
            );
        }
        let w = lift(field, &psi);
        match step(field, &set, &hull, &w, h, &s) {
            Some((next, b, rem_width)) => {
                let b_si = to_si(&b);
                if let Err(why) = in_domain(field, &b_si, opts, skid) {
                    return undecided(report, t, format!("at t = {:.2} ms {why}", t * 1e3));
                }
                for j in 0..4 {
                    let a = field.gap(j, &b_si);
                    report.gap_range_mm[j][0] = report.gap_range_mm[j][0].min(a.lo * 1e3);
                    report.gap_range_mm[j][1] = report.gap_range_mm[j][1].max(a.hi * 1e3);
                    touched_rail |= a.lo <= 0.0;
                }
                for kk in 0..lay.nw() {
                    report.peak_current = report.peak_current.max(b_si[lay.cur(kk)].hi);
                }
                psi = next_psi(field, &psi, kind, dc_voltage, &b_si, h);
                set = next;
                t += h;
                report.steps += 1;
                // Step control on the remainder's width (∝ h³ where the
                // field is smooth on the step, ∝ h² across the chopper's
                // limit): an absolute rate, or a small share of the set's
                // own width, whichever is larger (a crossing of the limit
                // costs one step's kink, not a collapse of the step).
                let set_width = set.r.iter().map(|v| v.width()).fold(0.0, f64::max);
                let allowed = (opts.width_rate * h).max(1e-5 * set_width);
                let ratio = (allowed / rem_width.max(1e-300)).sqrt();
                h = (h * ratio.clamp(0.5, 1.25)).min(opts.max_step);
            }
            None => {
                h *= 0.5;
                if h < opts.min_step {
                    return undecided(
                        report,
                        t,
                        format!(
                            "no a-priori enclosure for a step of {:.0e} s at t = {:.2} ms",
                            opts.min_step,
                            t * 1e3
                        ),
                    );
                }
            }
        }
    }
}

/// The failed magnets' flux-linkage bounds after a step of `h` on the
/// a-priori box `b` (SI).
fn next_psi(
    field: &Field,
    psi: &[f64],
    kind: FaultKind,
    dc_voltage: f64,
    b: &[Interval],
    h: f64,
) -> Vec<f64> {
    psi.iter()
        .enumerate()
        .map(|(m, &p)| match kind {
            FaultKind::GateDriveLoss => (pt(p) - pt(dc_voltage) * h).hi.max(0.0),
            FaultKind::SwitchOpen => {
                let a_min = field
                    .gap(field.failed[m], b)
                    .max(pt(maglev_model::contact::FORCE_FLOOR))
                    .lo;
                let decay = pt(field.data.r.lo) * a_min * h / (field.data.c.hi * 2.0);
                (pt(p) / (pt(1.0) + pt(decay.lo))).hi
            }
            _ => 0.0,
        })
        .collect()
}

/// One step of `h` from `set` (hull `hull`, SI) with the failed lift in
/// `w`: the next set, the a-priori box (scaled) and the remainder's largest
/// scaled width; `None` when Picard's test fails at this step.
fn step(
    field: &Field,
    set: &Set,
    hull: &[Interval],
    w: &[Interval],
    h: f64,
    s: &[f64],
) -> Option<(Set, Vec<Interval>, f64)> {
    let n = hull.len();
    let hi = Interval::new(0.0, h);
    // A-priori box B ⊇ x([t, t+h]) (SI).
    let f_x = field.eval(hull, w);
    let mut b: Vec<Interval> = hull.iter().zip(&f_x).map(|(x, f)| *x + hi * *f).collect();
    let inflate = |b: &mut Vec<Interval>| {
        for v in b.iter_mut() {
            let (c, r) = v.mid_rad();
            *v = Interval::around(c, r * 1.1 + 1e-15 * (1.0 + c.abs()));
        }
    };
    inflate(&mut b);
    let mut accepted = None;
    for _ in 0..8 {
        let f_b = field.eval(&b, w);
        let next: Vec<Interval> = hull.iter().zip(&f_b).map(|(x, f)| *x + hi * *f).collect();
        if inside(&next, &b) {
            accepted = Some(next);
            break;
        }
        b = b.iter().zip(&next).map(|(a, c)| a.hull(*c)).collect();
        inflate(&mut b);
    }
    let b = accepted?;
    let f_b = field.eval(&b, w);
    // Remainder (h²/2) J(B) f(B) and the lift's integral h G_w [0, W], SI.
    let jacobian = field.jacobian(&b);
    let j_b = &jacobian;
    let half_h2 = pt(h) * h * 0.5;
    let mut jf = imat_vec(&j_b.rest, &f_b);
    for (kk, c) in j_b.through.iter().enumerate() {
        // The command's rate g_k · f(B), then the chopper's slope.
        let du = (0..n).fold(pt(0.0), |acc, s| acc + field.gain(kk, s) * f_b[s]);
        let ci = field.layout.cur(kk);
        jf[ci] = jf[ci] + *c * du;
    }
    let mut rest: Vec<Interval> = jf.iter().map(|v| *v * half_h2).collect();
    let zero_lift = vec![pt(0.0); w.len()];
    for (end, rest) in rest[2..4].iter_mut().enumerate() {
        // ∫ G_w w over the step: the lift only accelerates the beam ends.
        let mut acc = pt(0.0);
        for (m, &j) in field.failed.iter().enumerate() {
            acc = acc - field.data.mob[end][j] * field.data.inv_rho_b * w[m];
        }
        *rest = *rest + acc * h;
    }
    // The centre's Euler step φ(x̂) = x̂ + h f₀(x̂), scaled.
    let centre_si: Vec<Interval> = set.centre.iter().zip(s).map(|(c, k)| pt(*c) * *k).collect();
    let f_c = field.eval(&centre_si, &zero_lift);
    let z: Vec<Interval> = (0..n)
        .map(|i| pt(set.centre[i]) + (f_c[i] * h + rest[i]) / s[i])
        .collect();
    let rem_width = rest
        .iter()
        .zip(s)
        .map(|(v, k)| (*v / *k).width())
        .fold(0.0, f64::max);
    // The flow's derivative over the step, V(h) = ∂x(t+h)/∂x(t), for every
    // trajectory in B: V' = J(x(s)) V with J(x(s)) ∈ [J] = S J(B) S⁻¹, so
    // by Picard's series V(h) ∈ Σ_{k≤P} (h[J])^k/k! + R with
    // ‖R‖∞ ≤ (h‖[J]‖)^{P+1}/(P+1)! · e^{h‖[J]‖}. (Euler's I + h[J] alone
    // amplifies the fast, lightly damped current–gap modes, |1 + hλ| > 1,
    // and the enclosure would grow where the flow contracts.) Then
    // x(t+h) ∈ Φ_h(x̂) + V (X − x̂), and C = V A.
    let j_b = jacobian.full(field);
    let mut hj = izeros(n, n);
    for i in 0..n {
        for k in 0..n {
            hj[i][k] = j_b[i][k] * h * (s[k] / s[i]);
        }
    }
    let hj = MidRad::from_intervals(&hj);
    let norm = (0..n)
        .map(|i| {
            (0..n).fold(0.0f64, |acc, k| {
                (acc + (hj.c[(i, k)].abs() + hj.r[(i, k)])).next_up()
            })
        })
        .fold(0.0, f64::max);
    if norm >= 0.5 {
        return None;
    }
    const ORDER: usize = 6;
    let mut term = MidRad {
        c: DMatrix::identity(n, n),
        r: DMatrix::zeros(n, n),
    };
    let mut v = MidRad {
        c: DMatrix::identity(n, n),
        r: DMatrix::zeros(n, n),
    };
    for k in 1..=ORDER {
        term = hj.times(&term).scaled(1.0 / k as f64);
        v = v.plus(&term);
    }
    // (h‖J‖)^{P+1}/(P+1)! e^{h‖J‖}, with e^x ≤ 1/(1 − x) for x < 1.
    let mut tail = pt(norm);
    let mut fact = pt(1.0);
    for k in 1..=ORDER {
        tail = tail * norm;
        fact = fact * (k + 1) as f64;
    }
    let tail = (tail / fact / (pt(1.0) - pt(norm))).hi;
    v.r = v.r.map(|x| (x + tail).next_up());
    let c_int = v.times_point(&set.basis);
    let c: IMat = (0..n)
        .map(|i| (0..n).map(|j| c_int.entry(i, j)).collect())
        .collect();
    // The new basis: QR of mid(C), columns ordered by their share of the
    // set (|column| · rad r), so the widest directions are kept exactly.
    let mid_c = DMatrix::from_fn(n, n, |i, k| c[i][k].mid_rad().0);
    let mut order: Vec<usize> = (0..n).collect();
    let weight = |k: usize| mid_c.column(k).norm() * set.r[k].mid_rad().1;
    order.sort_by(|&p, &q| weight(q).total_cmp(&weight(p)));
    let sorted = DMatrix::from_fn(n, n, |i, k| mid_c[(i, order[k])]);
    let q = sorted.qr().q();
    let delta = orthogonal_inverse_radius(&q)?;
    let centre: Vec<f64> = z.iter().map(|v| v.mid_rad().0).collect();
    let q_c = MidRad::from_intervals(&c).left_times(&q.transpose(), delta);
    let shift: Vec<Interval> = z.iter().zip(&centre).map(|(v, c)| *v - pt(*c)).collect();
    let q_inv = MidRad {
        c: q.transpose(),
        r: DMatrix::from_element(n, n, delta),
    };
    let prop = q_c.times_vec(&set.r);
    let loc = q_inv.times_vec(&shift);
    let r: Vec<Interval> = prop.iter().zip(loc).map(|(a, b)| *a + b).collect();
    let b_scaled = b.iter().zip(s).map(|(v, k)| *v / *k).collect();
    Some((
        Set {
            centre,
            basis: q,
            r,
        },
        b_scaled,
        rem_width,
    ))
}

/// An interval matrix in midpoint-radius form, `[c − r, c + r]` entrywise,
/// multiplied with floating-point matrix products and a derived rounding
/// bound (Higham's `|fl(AB) − AB| ≤ γ_n |A||B|`, `γ_n = n u/(1 − n u)`, for
/// any summation order) instead of one interval operation per term: the
/// `n³` products of a step then cost two or three f64 matrix products.
struct MidRad {
    c: DMatrix<f64>,
    r: DMatrix<f64>,
}

const UNIT: f64 = 1.0 / 9_007_199_254_740_992.0; // 2⁻⁵³

/// `γ_n` rounded up (`n u < 2⁻³⁰` here).
fn gamma(n: usize) -> f64 {
    let nu = n as f64 * UNIT;
    (nu * (1.0 + 2.0 * nu)).next_up()
}

/// An upper bound of the exact `X·Y` for nonnegative `X`, `Y` from
/// `fl(X·Y)` (`exact ≤ fl/(1 − γ_n)`), plus underflow.
fn upper_product(x: &DMatrix<f64>, y: &DMatrix<f64>) -> DMatrix<f64> {
    let g = gamma(x.ncols());
    (x * y).map(|v| (v * (1.0 + 2.0 * g)).next_up() + f64::MIN_POSITIVE)
}

impl MidRad {
    fn from_intervals(m: &IMat) -> Self {
        let (rows, cols) = (m.len(), m[0].len());
        let mut c = DMatrix::zeros(rows, cols);
        let mut r = DMatrix::zeros(rows, cols);
        for i in 0..rows {
            for j in 0..cols {
                let (mc, mr) = m[i][j].mid_rad();
                c[(i, j)] = mc;
                r[(i, j)] = mr;
            }
        }
        Self { c, r }
    }

    fn entry(&self, i: usize, j: usize) -> Interval {
        Interval::around(self.c[(i, j)], self.r[(i, j)])
    }

    /// `self · other` (both intervals).
    fn times(&self, other: &Self) -> Self {
        let c = &self.c * &other.c;
        let (ac, bc) = (self.c.abs(), other.c.abs());
        let rounding = upper_product(&ac, &bc) * gamma(self.c.ncols());
        // |A_c| B_r + A_r (|B_c| + B_r).
        let spread = upper_product(&ac, &other.r) + upper_product(&self.r, &(bc + &other.r));
        let r = (spread + rounding).map(|v| (v * (1.0 + 4.0 * UNIT)).next_up());
        Self { c, r }
    }

    /// `self · a` for an exact `a` (e.g. 1/k): each entry rounded outward.
    fn scaled(&self, a: f64) -> Self {
        let c = self.c.map(|x| x * a);
        let r = self.r.zip_map(&self.c, |r, x| {
            ((r * a.abs()).next_up() + (x * a).abs() * 2.0 * UNIT).next_up()
        });
        Self { c, r }
    }

    fn plus(&self, o: &Self) -> Self {
        let c = &self.c + &o.c;
        let r = (&self.r + &o.r).zip_map(&c, |r, x| {
            ((r * (1.0 + 2.0 * UNIT)).next_up() + x.abs() * UNIT).next_up()
        });
        Self { c, r }
    }

    /// `(c ± r) · D` for a point `D`.
    fn times_point(&self, d: &DMatrix<f64>) -> Self {
        let c = &self.c * d;
        let ad = d.abs();
        let rounding = upper_product(&self.c.abs(), &ad) * gamma(d.nrows());
        let spread = upper_product(&self.r, &ad);
        let r = (spread + rounding).map(|v| (v * (1.0 + 4.0 * UNIT)).next_up());
        Self { c, r }
    }

    /// `(P ± δ) · self` for a point `P` and a uniform radius `δ`.
    fn left_times(&self, p: &DMatrix<f64>, delta: f64) -> Self {
        let c = p * &self.c;
        let ap = p.abs();
        let rounding = upper_product(&ap, &self.c.abs()) * gamma(p.ncols());
        let spread = upper_product(&ap, &self.r);
        // δ Σ_k (|c_kj| + r_kj) for every row.
        let cols: Vec<f64> = (0..self.c.ncols())
            .map(|j| {
                (0..self.c.nrows()).fold(0.0f64, |acc, k| {
                    (acc + (self.c[(k, j)].abs() + self.r[(k, j)]).next_up()).next_up()
                })
            })
            .collect();
        let mut r = spread + rounding;
        for i in 0..r.nrows() {
            for j in 0..r.ncols() {
                let d = (delta * cols[j] * (1.0 + 4.0 * UNIT)).next_up();
                r[(i, j)] = ((r[(i, j)] + d) * (1.0 + 4.0 * UNIT)).next_up();
            }
        }
        Self { c, r }
    }

    /// `self · v` for an interval vector.
    fn times_vec(&self, v: &[Interval]) -> Vec<Interval> {
        (0..self.c.nrows())
            .map(|i| (0..self.c.ncols()).fold(pt(0.0), |acc, j| acc + self.entry(i, j) * v[j]))
            .collect()
    }
}

/// A uniform radius `δ` with `A⁻¹ ∈ Aᵀ ± δ` entrywise, for a nearly
/// orthogonal `A`: with `E = I − AᵀA` and `‖E‖∞ < 1`,
/// `A⁻¹ = (I − E)⁻¹ Aᵀ = Aᵀ + E (I − E)⁻¹ Aᵀ`, `|·| ≤ ‖E‖∞ ‖Aᵀ‖∞ / (1 − ‖E‖∞)`.
fn orthogonal_inverse_radius(a: &DMatrix<f64>) -> Option<f64> {
    let n = a.nrows();
    let r = a.transpose();
    let ra = &r * a;
    let rounding = upper_product(&r.abs(), &a.abs()) * gamma(n);
    let mut e = 0.0f64;
    let mut r_norm = 0.0f64;
    for i in 0..n {
        let mut row = 0.0f64;
        let mut rrow = 0.0f64;
        for j in 0..n {
            let id = if i == j { 1.0 } else { 0.0 };
            let dev = Interval::point(id) - Interval::point(ra[(i, j)]);
            row = (row + (dev.mag() + rounding[(i, j)]).next_up()).next_up();
            rrow = (rrow + r[(i, j)].abs()).next_up();
        }
        e = e.max(row);
        r_norm = r_norm.max(rrow);
    }
    if e >= 0.5 {
        return None;
    }
    Some((pt(e) * r_norm / (pt(1.0) - pt(e))).hi)
}
