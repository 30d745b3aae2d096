//! One step of Lohner's method: Picard's a-priori box, the remainder, the
//! flow's derivative by its series, and the new orthogonal basis.

use super::midrad::{orthogonal_inverse_radius, MidRad};
use super::pt;
use crate::proof::check::Parallelotope;
use crate::proof::enclosure::{izeros, IMat};
use crate::proof::field::{FailedLift, Field};
use crate::proof::interval::Interval;
use nalgebra::DMatrix;

/// The Lohner set `x̂ + A r` in scaled coordinates.
pub(super) struct Set {
    pub(super) centre: Vec<f64>,
    pub(super) basis: DMatrix<f64>,
    pub(super) r: Vec<Interval>,
}

impl Set {
    pub(super) fn hull(&self) -> Vec<Interval> {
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

impl Set {
    /// The set itself in SI (`s` the scales) as a parallelotope: centre
    /// `S (x̂ + A mid r)`, columns `S A_k` with radii `rad r_k`.
    pub(super) fn parallelotope(&self, s: &[f64]) -> Parallelotope {
        let n = self.centre.len();
        let (mid, rad): (Vec<f64>, Vec<f64>) = self.r.iter().map(|v| v.mid_rad()).unzip();
        let centre = (0..n)
            .map(|i| {
                let c = (0..n).fold(pt(self.centre[i]), |acc, k| {
                    acc + pt(mid[k]) * self.basis[(i, k)]
                });
                c * s[i]
            })
            .collect();
        let columns = (0..n)
            .map(|k| {
                let m = (0..n).map(|i| pt(self.basis[(i, k)]) * s[i]).collect();
                (rad[k], m)
            })
            .collect();
        Parallelotope { centre, columns }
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

/// Picard's a-priori box `B ⊇ x([t, t+h])` of every trajectory from the box
/// `x` (SI) with the failed lift `w`: `x + [0, h] f(B) ⊆ B`; `None` when
/// the test fails at this step.
fn a_priori(field: &Field, x: &[Interval], w: &[FailedLift], h: f64) -> Option<Vec<Interval>> {
    // A box that has run away (no state of this loop comes within 10⁹ of
    // its SI unit) fails the test: its field might overflow.
    let runaway = |b: &[Interval]| b.iter().any(|v| v.mag() >= 1e9);
    if runaway(x) {
        return None;
    }
    let hi = Interval::new(0.0, h);
    let f_x = field.eval(x, w);
    let mut b: Vec<Interval> = x.iter().zip(&f_x).map(|(x, f)| *x + hi * *f).collect();
    let inflate = |b: &mut Vec<Interval>| {
        for v in b.iter_mut() {
            let (c, r) = v.mid_rad();
            *v = Interval::around(c, r * 1.1 + 1e-15 * (1.0 + c.abs()));
        }
    };
    inflate(&mut b);
    for _ in 0..8 {
        if runaway(&b) {
            return None;
        }
        let f_b = field.eval(&b, w);
        let next: Vec<Interval> = x.iter().zip(&f_b).map(|(x, f)| *x + hi * *f).collect();
        if inside(&next, &b) {
            return Some(next);
        }
        b = b.iter().zip(&next).map(|(a, c)| a.hull(*c)).collect();
        inflate(&mut b);
    }
    None
}

/// One step of `h` from `set` (hull `hull`, SI) with the failed lift
/// `w`: the next set, the a-priori box (scaled) and the remainder's largest
/// scaled width; `None` when Picard's test fails at this step.
pub(super) fn step(
    field: &Field,
    set: &Set,
    hull: &[Interval],
    w: &[FailedLift],
    h: f64,
    s: &[f64],
) -> Option<(Set, Vec<Interval>, f64)> {
    let n = hull.len();
    // The a-priori box of the whole set (for the flow's derivative and the
    // domain), and that of the centre's own trajectory (for its Taylor
    // remainder): the centre's is as thin as the step, so the remainder
    // does not grow with the set (with the set's box it adds
    // ~(h²/2) |J|² width(X) a step, a growth of ~h|J|²/2 ≈ 70/s here,
    // where the flow contracts).
    let b = a_priori(field, hull, w, h)?;
    let centre_si: Vec<Interval> = set.centre.iter().zip(s).map(|(c, k)| pt(*c) * *k).collect();
    let b_c = a_priori(field, &centre_si, w, h)?;
    let f_b = field.eval(&b_c, w);
    // Remainder (h²/2) J(B_c) f(B_c) and the lift's integral h G_w [0, W],
    // SI: x̂(s) − x̂ ∈ s f(B_c) for s ∈ [0, h], so ∫ f₀(x̂(s)) ds ∈
    // h f₀(x̂) + (h²/2) J(B_c) f(B_c).
    let jacobian = field.jacobian(&b_c, w);
    let j_b = &jacobian;
    let half_h2 = pt(h) * h * 0.5;
    let mut jf = imat_vec(&j_b.rest, &f_b);
    for (kk, c) in j_b.through.iter().enumerate() {
        // The command's rate g_k · f(B_c), then the chopper's slope.
        let du = (0..n).fold(pt(0.0), |acc, s| acc + field.gain(kk, s) * f_b[s]);
        let ci = field.layout.cur(kk);
        jf[ci] = jf[ci] + *c * du;
    }
    let mut rest: Vec<Interval> = jf.iter().map(|v| *v * half_h2).collect();
    // The centre moves without the input lifts; a coil's lift is the
    // field's own.
    let zero_lift: Vec<FailedLift> = w
        .iter()
        .map(|l| match l {
            FailedLift::Input(_) => FailedLift::Input(pt(0.0)),
            FailedLift::Coil => FailedLift::Coil,
        })
        .collect();
    for (end, rest) in rest[2..4].iter_mut().enumerate() {
        // ∫ G_w w over the step: the lift only accelerates the beam ends.
        let mut acc = pt(0.0);
        for (&j, lift) in field.failed.iter().zip(w) {
            if let FailedLift::Input(w) = lift {
                acc = acc - field.data.mob[end][j] * field.data.inv_rho_b * *w;
            }
        }
        *rest = *rest + acc * h;
    }
    // The centre's Euler step φ(x̂) = x̂ + h f₀(x̂), scaled.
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
    let j_b = field.jacobian(&b, w).full(field);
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
