//! Proven lost: the coupled vehicle has no levitated equilibrium.
//!
//! Take a point `P` of a carrier, on the line of its magnets, and its
//! vertical acceleration at rest: `z̈_P = yᵀ gen + h_Pᵀ g` with
//! `y = M⁻ᵀ h_P` and the generalized forces `gen = Σ_m h_m F_m − Σ_s r_s f_s
//! − loads`. A magnet pulls (`F_m ≥ 0`), so where every working magnet has
//! `yᵀh_m ≤ 0` (they all sit on the far side of `P`'s centre of
//! percussion: beyond a dead end, lifting the live end only tips `P`
//! down), `z̈_P` is at most the springs', gravity's and the loads' share.
//! That share is bounded above over every position the vehicle can rest
//! at levitated: each carrier's heave and pitch lie in the box that its
//! magnets' gaps between rail (0) and skid allow, and the car body's rest
//! position solves its own balance on the springs (an interval Gaussian
//! elimination over those boxes). Where the bound is negative, no position
//! balances `P`: there is no levitated equilibrium, which is what this
//! verdict claims (a claim about rest, not a bound on the time to touch
//! down, which the module's dynamic moment argument gives for a lone
//! module).

use super::field::dot;
use crate::proof::enclosure::{izeros, IMat};
use crate::proof::interval::Interval;
use maglev_model::coupled::CoupledLoop;

fn pt(x: f64) -> Interval {
    Interval::point(x)
}

/// Where `P` sits: beyond magnet `from`, on the line from magnet `toward`
/// through it, `t` times their spacing.
const REACH: [f64; 7] = [0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0];

/// The proof that no levitated equilibrium exists.
#[derive(Debug, Clone, PartialEq)]
pub struct NoBalance {
    /// The carrier, and where `P` sits on it: `reach` times the spacing of
    /// magnets `toward` and `magnet` beyond `magnet` (0-based, global
    /// magnet indices).
    pub carrier: usize,
    pub magnet: usize,
    pub toward: usize,
    pub reach: f64,
    /// `P`'s downward acceleration at best (m/s², positive).
    pub deceleration: f64,
}

impl NoBalance {
    /// The reason in words, with `name` naming a magnet by its index.
    pub fn describe(&self, name: impl Fn(usize) -> String) -> String {
        format!(
            "no levitated equilibrium: at every position with each gap between rail and skid, the \
             carrier's working magnets can only tip down its point {} spacings of {} and {} beyond \
             {}, which then falls at {:.2} m/s² or more",
            self.reach,
            name(self.toward),
            name(self.magnet),
            name(self.magnet),
            self.deceleration
        )
    }
}

/// Proves that no levitated equilibrium exists, when one carrier's working
/// magnets cannot balance a point of it.
pub fn prove_lost(lp: &CoupledLoop) -> Option<NoBalance> {
    let q = rest_box(lp)?;
    let carriers = lp
        .magnets
        .iter()
        .map(|m| m.carrier)
        .max()
        .map_or(0, |c| c + 1);
    (0..carriers).find_map(|c| balance_of(lp, &q, c))
}

/// The support (nonzero entries) of a row.
fn support(row: &nalgebra::DVector<f64>) -> Vec<usize> {
    (0..row.len()).filter(|&d| row[d] != 0.0).collect()
}

/// Every position the vehicle can rest at levitated, enclosed: the
/// carriers' degrees of freedom from pairs of their magnets' gaps, the
/// others (the car body) from their balance on the springs.
fn rest_box(lp: &CoupledLoop) -> Option<Vec<Interval>> {
    let n = lp.n_dof;
    let mut q: Vec<Option<Interval>> = vec![None; n];
    let skid = lp.skid_gap.m();
    for (j, mj) in lp.magnets.iter().enumerate() {
        for mk in lp
            .magnets
            .iter()
            .skip(j + 1)
            .filter(|m| m.carrier == mj.carrier)
        {
            let dofs = support(&mj.height);
            if dofs.len() != 2 || support(&mk.height) != dofs {
                continue;
            }
            let (d0, d1) = (dofs[0], dofs[1]);
            // h·q ∈ [rest − skid, rest] for each; Cramer's rule on the pair.
            let s = |m: &maglev_model::coupled::CoupledMagnet| {
                Interval::new(m.rest_gap.m() - skid, m.rest_gap.m())
            };
            let (a, b, c, d) = (
                pt(mj.height[d0]),
                pt(mj.height[d1]),
                pt(mk.height[d0]),
                pt(mk.height[d1]),
            );
            let det = a * d - b * c;
            if det.lo <= 0.0 && det.hi >= 0.0 {
                continue;
            }
            let (sj, sk) = (s(mj), s(mk));
            for (dof, v) in [(d0, (sj * d - b * sk) / det), (d1, (a * sk - sj * c) / det)] {
                q[dof] = Some(match q[dof] {
                    Some(old) => old.intersect(v)?,
                    None => v,
                });
            }
        }
    }
    let free: Vec<usize> = (0..n).filter(|&d| q[d].is_none()).collect();
    let bounded: Vec<Interval> = q.iter().map(|v| v.unwrap_or(pt(0.0))).collect();
    let car = body_at_rest(lp, &free, &bounded)?;
    let mut out = bounded;
    for (&d, v) in free.iter().zip(car) {
        out[d] = v;
    }
    Some(out)
}

/// The free degrees of freedom at rest: `M⁻¹_UU (Σ_s k r_sU r_sUᵀ) q_U =
/// g_U − M⁻¹_UU (loads_U + Σ_s r_sU (f0 + k r_sR·q_R))`, no magnet acting
/// on them.
fn body_at_rest(lp: &CoupledLoop, free: &[usize], q: &[Interval]) -> Option<Vec<Interval>> {
    let u = free.len();
    if u == 0 {
        return Some(Vec::new());
    }
    let n = lp.n_dof;
    if lp
        .magnets
        .iter()
        .any(|m| free.iter().any(|&d| m.height[d] != 0.0))
    {
        return None;
    }
    // M⁻¹ must not couple the free block to the rest.
    for &r in free {
        if (0..n).any(|c| !free.contains(&c) && lp.inverse_mass[(r, c)] != 0.0) {
            return None;
        }
    }
    let mut stiff = izeros(u, u);
    let mut push = vec![pt(0.0); u];
    for (a, &da) in free.iter().enumerate() {
        push[a] = pt(lp.loads[da]);
    }
    for s in &lp.springs {
        let rest: Interval = (0..n)
            .filter(|d| !free.contains(d) && s.row[*d] != 0.0)
            .fold(pt(0.0), |acc, d| acc + q[d] * s.row[d]);
        let f = pt(s.preload.n()) + rest * s.stiffness;
        for (a, &da) in free.iter().enumerate() {
            if s.row[da] == 0.0 {
                continue;
            }
            push[a] = push[a] + f * s.row[da];
            for (b, &db) in free.iter().enumerate() {
                stiff[a][b] = stiff[a][b] + pt(s.row[da]) * s.row[db] * s.stiffness;
            }
        }
    }
    let minv = |a: usize, b: usize| pt(lp.inverse_mass[(free[a], free[b])]);
    let mut a_mat = izeros(u, u);
    let mut rhs = vec![pt(0.0); u];
    for r in 0..u {
        rhs[r] = pt(lp.gravity[free[r]]);
        for k in 0..u {
            rhs[r] = rhs[r] - minv(r, k) * push[k];
            for c in 0..u {
                a_mat[r][c] = a_mat[r][c] + minv(r, k) * stiff[k][c];
            }
        }
    }
    solve(a_mat, rhs)
}

/// Interval Gaussian elimination with partial pivoting on the midpoints:
/// an enclosure of every solution, or `None` when a pivot may vanish.
fn solve(mut a: IMat, mut b: Vec<Interval>) -> Option<Vec<Interval>> {
    let n = b.len();
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i][k].mag().total_cmp(&a[j][k].mag()))?;
        a.swap(k, p);
        b.swap(k, p);
        let pivot = a[k][k];
        if pivot.lo <= 0.0 && pivot.hi >= 0.0 {
            return None;
        }
        let row_k = a[k].clone();
        for i in k + 1..n {
            let f = a[i][k] / pivot;
            for (x, y) in a[i][k..].iter_mut().zip(&row_k[k..]) {
                *x = *x - f * *y;
            }
            b[i] = b[i] - f * b[k];
        }
    }
    let mut x = vec![pt(0.0); n];
    for k in (0..n).rev() {
        let mut s = b[k];
        for j in k + 1..n {
            s = s - a[k][j] * x[j];
        }
        x[k] = s / a[k][k];
    }
    Some(x)
}

/// A point of carrier `c` that no position at rest balances, if any.
fn balance_of(lp: &CoupledLoop, q: &[Interval], c: usize) -> Option<NoBalance> {
    let n = lp.n_dof;
    let on: Vec<usize> = (0..lp.magnets.len())
        .filter(|&m| lp.magnets[m].carrier == c)
        .collect();
    if !on.iter().any(|&m| lp.magnets[m].drive.is_none()) {
        return None;
    }
    for &from in &on {
        for &toward in on.iter().filter(|&&m| m != from) {
            let (hf, ht) = (&lp.magnets[from].height, &lp.magnets[toward].height);
            if hf == ht {
                continue;
            }
            for t in REACH {
                let hp: Vec<Interval> = (0..n)
                    .map(|d| match (hf[d], ht[d]) {
                        (0.0, 0.0) => pt(0.0),
                        (f, o) => pt(f) + (pt(f) - pt(o)) * t,
                    })
                    .collect();
                if let Some(accel) = upper_accel(lp, q, &hp) {
                    if accel.hi < 0.0 {
                        return Some(NoBalance {
                            carrier: c,
                            magnet: from,
                            toward,
                            reach: t,
                            deceleration: -accel.hi,
                        });
                    }
                }
            }
        }
    }
    None
}

/// `z̈_P` at rest with every magnet at zero force, over the rest box; `None`
/// when a working magnet could lift `P` (`yᵀh_m > 0` somewhere).
fn upper_accel(lp: &CoupledLoop, q: &[Interval], hp: &[Interval]) -> Option<Interval> {
    let n = lp.n_dof;
    // Exact zeros stay exact (an outward-rounded 0·x is not 0), so that the
    // other carriers' magnets, which cannot move `P`, do not seem to.
    let nonzero = |x: &Interval| x.lo != 0.0 || x.hi != 0.0;
    let y: Vec<Interval> = (0..n)
        .map(|d| {
            (0..n)
                .filter(|&r| nonzero(&hp[r]) && lp.inverse_mass[(r, d)] != 0.0)
                .fold(pt(0.0), |acc, r| acc + hp[r] * lp.inverse_mass[(r, d)])
        })
        .collect();
    let along = |row: &nalgebra::DVector<f64>| {
        (0..n)
            .filter(|&d| row[d] != 0.0 && nonzero(&y[d]))
            .fold(pt(0.0), |acc, d| acc + y[d] * row[d])
    };
    for m in lp.magnets.iter().filter(|m| m.drive.is_some()) {
        if along(&m.height).hi > 0.0 {
            return None;
        }
    }
    let mut acc = (0..n)
        .filter(|&d| nonzero(&hp[d]))
        .fold(pt(0.0), |acc, d| acc + hp[d] * lp.gravity[d]);
    acc = acc - along(&lp.loads);
    for s in &lp.springs {
        let lever = along(&s.row);
        if lever.lo == 0.0 && lever.hi == 0.0 {
            continue;
        }
        let compression = dot(s.row.iter().copied(), q);
        let f = pt(s.preload.n()) + compression * s.stiffness;
        acc = acc - lever * f;
    }
    Some(acc)
}
