//! The coupled vehicle's quadratic certificate: a Lyapunov matrix from the
//! linearisation at the post-fault equilibrium, its level set fitted to
//! the state at the fault, and the rigorous check on the box around it.

use super::field::Field;
use crate::lyapunov::{lyapunov_doubling, spectrum};
use crate::proof::check::{imul_point, level};
use crate::proof::enclosure::{izeros, IMat};
use crate::proof::interval::Interval;
use crate::proof::spd::is_spd;
use crate::proof::Verdict;
use maglev_model::coupled::CoupledLoop;
use nalgebra::DMatrix;

/// Scaled coordinates: positions and rates in mm (mrad), currents in A.
const MECHANICAL_SCALE: f64 = 1e3;
/// The decay rates tried, as fractions of the linearisation's slowest
/// decay: a rate near it leaves the certificate no room for the
/// enclosure's width, a small one makes `Q` ill-conditioned.
const DECAY_FRACTIONS: [f64; 2] = [0.5, 0.2];
/// How far the level set is drawn beyond the state at the fault (and the
/// residual's drift), so that the strict bound `√V < 1` survives rounding.
const LEVEL_MARGIN: f64 = 1.05;
/// The set sizes tried below the one the fault needs, each `1/SHRINK` of
/// the last (in `Q`), then bisected `REFINE_STEPS` times, to say by how
/// much the fault state lies outside.
const SHRINK: f64 = 10.0;
const SHRINK_STEPS: usize = 12;
const REFINE_STEPS: usize = 4;

/// A case of the coupled vehicle to prove.
#[derive(Debug, Clone, Copy)]
pub struct VehicleCase<'a> {
    pub lp: &'a CoupledLoop,
    /// The post-fault equilibrium, as Newton found it (its residual is
    /// bounded and carried, not assumed zero).
    pub equilibrium: &'a [f64],
    /// The state at the fault instant, in the post-fault state's layout.
    pub fault_state: &'a [f64],
    /// The magnets' names, in the order of `lp.magnets`, for the reasons.
    pub names: &'a [String],
}

/// What the proof found.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleProof {
    pub verdict: Verdict,
    /// The decay rate of the best certificate tried (1/s).
    pub decay_rate: Option<f64>,
    /// By how much the state at the fault lies outside the largest set
    /// certified (`√` of the level ratio); `None` when proven.
    pub outside_by: Option<f64>,
    /// Rigorous checks run.
    pub checks: usize,
}

/// Proves the case levitated, or says why not.
pub fn prove_vehicle(case: &VehicleCase) -> VehicleProof {
    let lp = case.lp;
    let ns = lp.n_states;
    let not_proven = |reason: String| VehicleProof {
        verdict: Verdict::NotProven { reason },
        decay_rate: None,
        outside_by: None,
        checks: 0,
    };
    if case.equilibrium.len() != ns || case.fault_state.len() != ns {
        return not_proven(format!(
            "the states have {} and {} entries, the vehicle {ns}",
            case.equilibrium.len(),
            case.fault_state.len()
        ));
    }
    if !case
        .equilibrium
        .iter()
        .chain(case.fault_state)
        .all(|v| v.is_finite())
    {
        return not_proven("the equilibrium or the state at the fault is not finite".into());
    }
    let scale: Vec<f64> = (0..ns)
        .map(|k| {
            if k < 2 * lp.n_dof {
                MECHANICAL_SCALE
            } else {
                1.0
            }
        })
        .collect();
    let star: Vec<Interval> = case
        .equilibrium
        .iter()
        .map(|&x| Interval::point(x))
        .collect();
    let field = match Field::on(lp, &star, case.names) {
        Ok(f) => f,
        Err(why) => {
            return not_proven(format!(
                "the post-fault equilibrium is outside the region: {why}"
            ))
        }
    };
    let residual: Vec<Interval> = field
        .eval()
        .iter()
        .zip(&scale)
        .map(|(r, t)| *r * *t)
        .collect();
    let j_mid = DMatrix::from_fn(ns, ns, {
        let j = scaled(&field.jacobian(), &scale);
        move |r, c| j[r][c].mid_rad().0
    });
    let Some(spectrum) = spectrum(&j_mid) else {
        return not_proven("the eigenvalues of the linearisation did not converge".into());
    };
    let slowest = spectrum
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    if slowest.is_nan() || slowest >= 0.0 {
        return not_proven(format!(
            "the linearisation at the post-fault equilibrium is not stable (max Re λ = {slowest:.3} 1/s)"
        ));
    }
    let e0: Vec<Interval> = (0..ns)
        .map(|k| {
            (Interval::point(case.fault_state[k]) - Interval::point(case.equilibrium[k])) * scale[k]
        })
        .collect();
    let mut best: Option<VehicleProof> = None;
    let mut checks = 0;
    for fraction in DECAY_FRACTIONS {
        let lambda = -slowest * fraction;
        let shifted = &j_mid + DMatrix::identity(ns, ns) * lambda;
        // (J + λI) Q + Q (J + λI)ᵀ + I = 0, i.e. Aᵀ Q + Q A + I = 0, A = (J + λI)ᵀ.
        let Ok(q) = lyapunov_doubling(&shifted.transpose(), &DMatrix::identity(ns, ns)) else {
            continue;
        };
        let attempt = fit(case, &scale, &residual, &e0, &q, lambda, &mut checks);
        let better = match (&best, &attempt) {
            (None, _) => true,
            (Some(b), a) => rank(a) < rank(b),
        };
        if better {
            best = Some(attempt);
        }
        if best.as_ref().is_some_and(|b| b.verdict.is_levitated()) {
            break;
        }
    }
    let mut out = best
        .unwrap_or_else(|| not_proven("no Lyapunov matrix of the linearisation was found".into()));
    out.checks = checks;
    out
}

/// Order of preference: proven, then the smallest factor outside.
fn rank(p: &VehicleProof) -> f64 {
    if p.verdict.is_levitated() {
        0.0
    } else {
        p.outside_by.unwrap_or(f64::INFINITY)
    }
}

/// `T J T⁻¹` of an interval matrix.
fn scaled(j: &IMat, t: &[f64]) -> IMat {
    j.iter()
        .enumerate()
        .map(|(r, row)| {
            row.iter()
                .enumerate()
                .map(|(c, x)| {
                    if t[r] == t[c] {
                        *x
                    } else {
                        *x * t[r] / Interval::point(t[c])
                    }
                })
                .collect()
        })
        .collect()
}

/// The levels through the fault state and the residual's drift, the set
/// drawn there, and, when its check fails, the largest set that passes.
fn fit(
    case: &VehicleCase,
    scale: &[f64],
    residual: &[Interval],
    e0: &[Interval],
    q: &DMatrix<f64>,
    lambda: f64,
    checks: &mut usize,
) -> VehicleProof {
    let ns = case.lp.n_states;
    let rows = |c: f64| -> Vec<Vec<f64>> {
        (0..ns)
            .map(|i| (0..ns).map(|j| c * 0.5 * (q[(i, j)] + q[(j, i)])).collect())
            .collect()
    };
    let unit = rows(1.0);
    let (Some(b0), Some(br)) = (level(&unit, e0), level(&unit, residual)) else {
        return VehicleProof {
            verdict: Verdict::NotProven {
                reason: "the Lyapunov matrix of the linearisation is not positive definite".into(),
            },
            decay_rate: Some(lambda),
            outside_by: None,
            checks: 0,
        };
    };
    let need = (b0.max(br / lambda) * LEVEL_MARGIN)
        .powi(2)
        .max(f64::MIN_POSITIVE);
    *checks += 1;
    let first = check(case, scale, residual, e0, &rows(need), lambda);
    if let Ok(done) = first {
        return VehicleProof {
            verdict: Verdict::ProvenLevitated { reason: done },
            decay_rate: Some(lambda),
            outside_by: None,
            checks: 0,
        };
    }
    let why = first.unwrap_err();
    // Bracket the largest certified set by decades, then bisect (in log)
    // to a factor of 10^(1/32).
    let mut fails = need;
    let mut passes = None;
    for _ in 0..SHRINK_STEPS {
        let c = fails / SHRINK;
        *checks += 1;
        if certified(case, scale, &rows(c), lambda) {
            passes = Some(c);
            break;
        }
        fails = c;
    }
    if let Some(mut ok) = passes {
        for _ in 0..REFINE_STEPS {
            let mid = (ok * fails).sqrt();
            *checks += 1;
            if certified(case, scale, &rows(mid), lambda) {
                ok = mid;
            } else {
                fails = mid;
            }
        }
        let factor = (need / ok).sqrt();
        return VehicleProof {
            verdict: Verdict::NotProven {
                reason: format!(
                    "the state at the fault lies outside the coupled vehicle's largest certified set (decay rate {lambda:.2} 1/s) by a factor {factor:.3e}; the set that would hold it fails: {why}"
                ),
            },
            decay_rate: Some(lambda),
            outside_by: Some(factor),
            checks: 0,
        };
    }
    VehicleProof {
        verdict: Verdict::NotProven {
            reason: format!("no set of the coupled vehicle is certified, down to a millionth of the fault's size (decay rate {lambda:.2} 1/s); the fault's fails: {why}"),
        },
        decay_rate: Some(lambda),
        outside_by: None,
        checks: 0,
    }
}

/// The half-widths (SI) of the box the ellipsoid `{eᵀQ⁻¹e ≤ 1}` (scaled)
/// lies in: `|e_s| ≤ √Q_ss`, rounded up and proven.
fn box_around(case: &VehicleCase, scale: &[f64], q: &[Vec<f64>]) -> Vec<Interval> {
    (0..q.len())
        .map(|s| {
            let mut b = q[s][s].sqrt().next_up();
            while Interval::point(b).sqr().lo < q[s][s] {
                b = b.next_up();
            }
            let half = (Interval::point(b) / scale[s]).hi;
            Interval::around(case.equilibrium[s], half)
        })
        .collect()
}

/// The ellipsoid `{eᵀQ⁻¹e ≤ 1}` is a certified contractive set: its box
/// stays in the smooth region and `[J]Q + Q[J]ᵀ + 2λQ ≺ 0` over the box.
fn certified(case: &VehicleCase, scale: &[f64], q: &[Vec<f64>], lambda: f64) -> bool {
    set_check(case, scale, q, lambda).is_ok()
}

/// [`certified`], or why not; `Ok` with the hulls of the gaps and the
/// working currents over the box.
fn set_check(
    case: &VehicleCase,
    scale: &[f64],
    q: &[Vec<f64>],
    lambda: f64,
) -> Result<(Interval, Interval), String> {
    let bx = box_around(case, scale, q);
    let field = Field::on(case.lp, &bx, case.names)?;
    let j = scaled(&field.jacobian(), scale);
    if !is_spd(&neg_lyapunov(&j, q, lambda)).proven {
        return Err("the Lyapunov inequality is not proven over its box".into());
    }
    Ok(field.ranges())
}

/// The whole check: the set, and the bound `max(β0, β_r/λ) < 1` that keeps
/// the trajectory from the fault in it. `Ok` with the reason in words.
fn check(
    case: &VehicleCase,
    scale: &[f64],
    residual: &[Interval],
    e0: &[Interval],
    q: &[Vec<f64>],
    lambda: f64,
) -> Result<String, String> {
    let (gaps, currents) = set_check(case, scale, q, lambda)?;
    let b0 = level(q, e0).unwrap_or(f64::INFINITY);
    let br = level(q, residual).unwrap_or(f64::INFINITY);
    let bound = b0.max((br / lambda).next_up());
    if bound.is_nan() || bound >= 1.0 {
        return Err(format!(
            "the state at the fault has √V ≤ {bound:.3}, not below 1"
        ));
    }
    Ok(format!(
        "the coupled vehicle's certified ellipsoid (decay rate {lambda:.2} 1/s) holds the state at the fault (√V ≤ {bound:.3} < 1); in it every gap stays within [{:.2}, {:.2}] mm and every current within [{:.1}, {:.1}] A",
        gaps.lo * 1e3,
        gaps.hi * 1e3,
        currents.lo,
        currents.hi
    ))
}

/// `−([J]Q + Q[J]ᵀ + 2λQ)`, built on the upper triangle and mirrored.
fn neg_lyapunov(j: &IMat, q: &[Vec<f64>], lambda: f64) -> IMat {
    let n = q.len();
    let jq = imul_point(j, q);
    let two_lambda = Interval::point(2.0) * Interval::point(lambda);
    let mut m = izeros(n, n);
    for r in 0..n {
        for c in r..n {
            let v = -(jq[r][c] + jq[c][r] + two_lambda * q[r][c]);
            m[r][c] = v;
            m[c][r] = v;
        }
    }
    m
}
