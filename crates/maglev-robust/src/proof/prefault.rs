//! A rigorous enclosure of the healthy (pre-fault) equilibrium over the
//! parameter spread, by Krawczyk's operator.
//!
//! The unknowns are `z = (c1, c2, i1..i4)`, the equations `h(z; θ) = 0` those
//! of [`super::equilibrium`] (beam heave and pitch balance, `u_j = R i_j`).
//! With `z0` the nominal Newton point, `Y ≈ (∂h/∂z)⁻¹` and a box `Z ∋ z0`,
//! `K(Z) = z0 − Y h(z0; Θ) + (I − Y [∂h/∂z](Z; Θ)) (Z − z0)`. If
//! `K(Z) ⊂ Z`, then for every `θ ∈ Θ` the equations have exactly one
//! solution in `Z` (Krawczyk 1969; Moore, Kearfott & Cloud, *Introduction to
//! Interval Analysis*, Thm 8.2), so the state at the fault instant lies in
//! `Z` whatever the parameters.

use super::case::Spread;
use super::enclosure::{Data, LawData};
use super::interval::Interval;
use maglev_model::contact::FORCE_FLOOR;
use maglev_model::module::ModuleModel;
use maglev_model::G;
use nalgebra::DMatrix;

/// `h(Z; Θ)` and `[∂h/∂z](Z; Θ)` for the healthy loop (index loops: the
/// entries of the formulas).
#[allow(clippy::needless_range_loop)]
fn system(
    data: &Data,
    law: &LawData<'_>,
    z: &[Interval; 6],
) -> ([Interval; 6], [[Interval; 6]; 6]) {
    let zero = Interval::point(0.0);
    let mut h = [zero; 6];
    let mut jac = [[zero; 6]; 6];
    let gaps: [Interval; 4] = std::array::from_fn(|j| z[0] * data.w[j][0] + z[1] * data.w[j][1]);
    for k in 0..2 {
        let mut acc = zero;
        for l in 0..2 {
            acc = acc + data.ends[k][l] * data.car_half_load * data.rho_c;
        }
        for j in 0..4 {
            let i = z[2 + j];
            acc = acc - data.mob[k][j] * data.law.force(i, gaps[j]);
            let (fi, fa) = data.law.force_partials(i, gaps[j]);
            jac[k][2 + j] = -(data.mob[k][j] * fi) * data.inv_rho_b;
            for l in 0..2 {
                jac[k][l] = jac[k][l] - data.mob[k][j] * fa * data.w[j][l] * data.inv_rho_b;
            }
        }
        h[k] = Interval::point(G) + acc * data.inv_rho_b;
    }
    for j in 0..4 {
        let mut u = Interval::point(law.bias[j]);
        for l in 0..8 {
            let xl = match l {
                0 | 1 => z[l],
                2 | 3 => zero,
                _ => z[2 + (l - 4)],
            };
            let dx = xl - Interval::point(law.reference[l]);
            u = u - Interval::point(law.alpha) * Interval::point(law.gain[(j, l)]) * dx;
        }
        h[2 + j] = u - data.law.r * z[2 + j];
        for l in 0..2 {
            jac[2 + j][l] = Interval::point(-law.alpha) * Interval::point(law.gain[(j, l)]);
        }
        for jj in 0..4 {
            jac[2 + j][2 + jj] =
                Interval::point(-law.alpha) * Interval::point(law.gain[(j, 4 + jj)]);
        }
        jac[2 + j][2 + j] = jac[2 + j][2 + j] - data.law.r;
    }
    (h, jac)
}

/// Pieces each parameter interval is cut into: Krawczyk's test runs on each
/// of the `PIECES³` sub-boxes (a narrower `Θ` has a narrower residual
/// `h(z0; Θ)`), and the enclosure is the hull of theirs.
pub const PIECES: usize = 4;

/// The box `Z` of `(c1, c2, i1..i4)` that contains the healthy equilibrium
/// for every parameter in the spread, or `None` when Krawczyk's test fails.
pub fn enclose_prefault(
    model: &ModuleModel,
    law: &LawData<'_>,
    z0: [f64; 6],
    spread: &Spread,
) -> Option<[Interval; 6]> {
    if spread.is_zero() {
        return krawczyk(model, law, z0, &Data::new(model, spread));
    }
    let rel = [spread.force_constant, spread.beam_mass, spread.car_mass];
    let piece = |p: usize, k: usize| {
        let w = 2.0 * rel[p] / PIECES as f64;
        let lo = 1.0 - rel[p] + w * k as f64;
        let hi = if k + 1 == PIECES {
            1.0 + rel[p]
        } else {
            lo + w
        };
        // Outward by one ulp so that neighbouring pieces overlap.
        Interval::new(lo.next_down(), hi.next_up())
    };
    let mut hull: Option<[Interval; 6]> = None;
    for a in 0..PIECES {
        for b in 0..PIECES {
            for c in 0..PIECES {
                let f = [piece(0, a), piece(1, b), piece(2, c)];
                let z = enclose_piece(model, law, z0, f, SPLITS)?;
                hull = Some(match hull {
                    None => z,
                    Some(h) => std::array::from_fn(|i| h[i].hull(z[i])),
                });
            }
        }
    }
    hull
}

/// How many times a piece on which Krawczyk's test fails may be halved
/// again (along its widest factor), so that a wide spread, whose
/// equilibria lie far apart, is still enclosed: each half has a narrower
/// residual and a Jacobian closer to its centre's.
const SPLITS: usize = 8;

/// The box of one piece `f` of the parameter factors, halving it up to
/// `splits` times where Krawczyk's test fails on it.
fn enclose_piece(
    model: &ModuleModel,
    law: &LawData<'_>,
    z0: [f64; 6],
    f: [Interval; 3],
    splits: usize,
) -> Option<[Interval; 6]> {
    let data = Data::with_factors(model, f);
    // Newton at the piece's midpoint parameters gives its centre.
    let zc = piece_centre(model, law, f).unwrap_or(z0);
    if let Some(z) = krawczyk(model, law, zc, &data) {
        return Some(z);
    }
    if splits == 0 {
        return None;
    }
    let widest = (0..3)
        .max_by(|&p, &q| f[p].mid_rad().1.total_cmp(&f[q].mid_rad().1))
        .expect("three factors");
    let mid = f[widest].mid_rad().0;
    let mut lower = f;
    let mut upper = f;
    // Outward by one ulp so that the halves overlap.
    lower[widest] = Interval::new(f[widest].lo, mid.next_up());
    upper[widest] = Interval::new(mid.next_down(), f[widest].hi);
    let a = enclose_piece(model, law, z0, lower, splits - 1)?;
    let b = enclose_piece(model, law, z0, upper, splits - 1)?;
    Some(std::array::from_fn(|i| a[i].hull(b[i])))
}

/// `model` with the parameter factors `[C/C0, M_B/M_B0, M_C/M_C0]` (each
/// mass with its inertia): one plant of a spread.
pub fn plant(model: &ModuleModel, [c, b, m]: [f64; 3]) -> ModuleModel {
    let mut scaled = model.clone();
    scaled.magnet.force_constant *= c;
    scaled.beam_mass *= b;
    scaled.beam_inertia *= b;
    scaled.car_mass *= m;
    scaled.car_inertia *= m;
    scaled
}

/// The f64 equilibrium of the model with the midpoint factors of `f`.
fn piece_centre(model: &ModuleModel, law: &LawData<'_>, f: [Interval; 3]) -> Option<[f64; 6]> {
    let scaled = plant(model, f.map(|x| x.mid_rad().0));
    let e = super::equilibrium::closed_loop_equilibrium(
        &scaled,
        law.gain,
        law.alpha,
        &[0, 1, 2, 3],
        f64::INFINITY,
    )
    .ok()?;
    Some([e.x[0], e.x[1], e.x[4], e.x[5], e.x[6], e.x[7]])
}

fn krawczyk(
    model: &ModuleModel,
    law: &LawData<'_>,
    z0: [f64; 6],
    data: &Data,
) -> Option<[Interval; 6]> {
    let zp: [Interval; 6] = z0.map(Interval::point);
    let (h0, _) = system(data, law, &zp);
    let point = Data::with_factors(
        model,
        [
            data.law.c / model.magnet.force_constant,
            data.inv_rho_b.recip(),
            data.rho_c,
        ]
        .map(|x| Interval::point(x.mid_rad().0)),
    );
    let (_, jm) = system(&point, law, &zp);
    let jm = DMatrix::from_fn(6, 6, |i, j| jm[i][j].mid_rad().0);
    let y = jm.try_inverse()?;
    // −Y h(z0; Θ) (interval).
    let yh: [Interval; 6] = std::array::from_fn(|i| {
        (0..6).fold(Interval::point(0.0), |acc, k| acc - h0[k] * y[(i, k)])
    });
    // Start from twice the Newton correction's magnitude, then ε-inflate.
    let mut r: [f64; 6] = std::array::from_fn(|i| 2.0 * yh[i].mag() + 1e-12 * z0[i].abs());
    for _ in 0..20 {
        let zb: [Interval; 6] = std::array::from_fn(|i| Interval::around(z0[i], r[i]));
        // The box must stay where the law is smooth: gaps above the force
        // floor, currents positive.
        let gaps_ok =
            (0..4).all(|j| (zb[0] * data.w[j][0] + zb[1] * data.w[j][1]).lo > FORCE_FLOOR);
        if !gaps_ok || zb[2..].iter().any(|i| i.lo <= 0.0) {
            return None;
        }
        let (_, jb) = system(data, law, &zb);
        let k: [Interval; 6] = std::array::from_fn(|i| {
            let mut acc = Interval::point(z0[i]) + yh[i];
            for c in 0..6 {
                // (I − Y J)_ic
                let mut m = Interval::point(if i == c { 1.0 } else { 0.0 });
                for l in 0..6 {
                    m = m - jb[l][c] * y[(i, l)];
                }
                acc = acc + m * (zb[c] - Interval::point(z0[c]));
            }
            acc
        });
        if (0..6).all(|i| k[i].lo > zb[i].lo && k[i].hi < zb[i].hi) {
            return Some(k);
        }
        for i in 0..6 {
            let need = (k[i].hi - z0[i]).max(z0[i] - k[i].lo);
            r[i] = (1.5 * need).max(1.1 * r[i]);
        }
    }
    None
}
