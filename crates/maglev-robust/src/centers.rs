//! The largest common quadratic decay rate of a few small systems without a
//! conic solver: the method of centers for the generalized eigenvalue
//! problem
//!
//! ```text
//! maximize λ  s.t.  G_v(P) = −(A_vᵀP + PA_v + 2λP) ≻ 0  for every v,  tr P = n,
//! ```
//!
//! with a dense damped Newton method on the barrier `−Σ_v log det G_v(P)`
//! in the `n(n+1)/2` entries of `P` (Boyd & El Ghaoui, *Method of centres
//! for minimizing generalized eigenvalues*, 1993). After every step the
//! rate the current `P` proves is computed in closed form
//! ([`crate::lyapunov::decay_rate`]) and the target `λ` moves towards it.
//!
//! Every iterate also yields an upper bound: for any `Z_v ≽ 0` (not all
//! zero), with `S = Σ Z_v` and `T = Σ (A_vZ_v + Z_vA_vᵀ)`, no `P ≻ 0`
//! proves a rate above `μ = −½ λmin(L⁻¹TL⁻ᵀ)` (`S = LLᵀ`), since
//! `Σ ⟨Z_v, −(A_vᵀP + PA_v + 2λP)⟩ = ⟨P, −(T + 2λS)⟩ < 0` for `λ > μ`. At
//! the analytic centre `Z_v = G_v⁻¹` makes this bound tight to
//! `O(n·#vertices/λmin(S))`; the search stops when the proven rate is within
//! the requested relative gap of it.
//!
//! Nothing here is a proof by itself: the caller re-checks the returned `P`
//! in f64 (the rate is recomputed from `P` and the systems), and falls back
//! to the SDP when no `P` is found.

use crate::lmi::min_eigenvalue;
use crate::lyapunov::decay_rate;
use nalgebra::{DMatrix, DVector};

/// What the method of centers found.
#[derive(Debug, Clone, PartialEq)]
pub struct CenterSearch {
    /// The best `P` (`tr P = n`) and the rate it proves, when it is
    /// positive definite.
    pub best: Option<(DMatrix<f64>, f64)>,
    /// The smallest dual bound met: no common `P` proves a faster rate (up
    /// to round-off); infinite when none was computed.
    pub upper: f64,
    /// Newton steps taken.
    pub steps: usize,
}

/// `(i, j)`, `i ≤ j`, in the order of the unknowns (upper triangle column
/// by column, as the LMI layer's `svec`).
fn basis(n: usize) -> Vec<(usize, usize)> {
    (0..n).flat_map(|j| (0..=j).map(move |i| (i, j))).collect()
}

/// The dual bound `μ` of the Gram-form multipliers `Z_v`.
fn dual_bound(systems: &[DMatrix<f64>], zs: &[DMatrix<f64>]) -> Option<f64> {
    let n = systems[0].nrows();
    let mut s = DMatrix::zeros(n, n);
    let mut t = DMatrix::zeros(n, n);
    for (a, z) in systems.iter().zip(zs) {
        s += z;
        let az = a * z;
        t += &az + az.transpose();
    }
    let l = s.cholesky()?.l();
    let li = l.solve_lower_triangular(&DMatrix::identity(n, n))?;
    let m = &li * t * li.transpose();
    let mu = -0.5 * min_eigenvalue(&((&m + m.transpose()) * 0.5));
    mu.is_finite().then_some(mu)
}

/// A starting `P ≻ 0`: the best (by proven rate) of `I` and the Lyapunov
/// solutions `(A_c + sI)ᵀP + P(A_c + sI) + I = 0` of the centroid `A_c` at a
/// few shifts `s` below its own bound.
fn start(systems: &[DMatrix<f64>]) -> Option<(DMatrix<f64>, f64)> {
    let n = systems[0].nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let centroid =
        systems.iter().fold(DMatrix::zeros(n, n), |acc, a| acc + a) / systems.len() as f64;
    let own = -crate::quadratic::abscissa(&centroid);
    let mut candidates = vec![eye.clone()];
    if own > 0.0 {
        for f in [0.0, 0.5, 0.9] {
            if let Ok(p) = crate::lyapunov::lyapunov(&(&centroid + &eye * (f * own)), &eye) {
                candidates.push((&p + p.transpose()) * 0.5);
            }
        }
    }
    candidates
        .into_iter()
        .filter_map(|p| {
            let p = &p * (n as f64 / p.trace());
            let r = decay_rate(&p, systems)?;
            r.is_finite().then_some((p, r))
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// `G_v = −(C_vᵀP + PC_v)` with `C_v = A_v + λI`: the inverse Cholesky
/// factor `L⁻¹` of every `G_v` and the barrier `−Σ log det G_v`, or `None`
/// when one is not positive definite.
fn factors(
    systems: &[DMatrix<f64>],
    p: &DMatrix<f64>,
    lambda: f64,
) -> Option<(Vec<DMatrix<f64>>, f64)> {
    let n = p.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let mut barrier = 0.0;
    let w = systems
        .iter()
        .map(|a| {
            let q = a.transpose() * p;
            let g = -(&q + q.transpose()) - p * (2.0 * lambda);
            let l = g.cholesky()?.l();
            barrier -= 2.0 * l.diagonal().iter().map(|d| d.ln()).sum::<f64>();
            l.solve_lower_triangular(&eye)
        })
        .collect::<Option<Vec<_>>>()?;
    barrier.is_finite().then_some((w, barrier))
}

/// Maximizes the common decay rate of `systems` by the method of centers;
/// stops when the proven rate is within `rel_tol` of the dual bound, or
/// after `max_steps` Newton steps.
pub fn max_decay_rate_centers(
    systems: &[DMatrix<f64>],
    rel_tol: f64,
    max_steps: usize,
) -> CenterSearch {
    let mut out = CenterSearch {
        best: None,
        upper: f64::INFINITY,
        steps: 0,
    };
    let Some((mut p, r0)) = start(systems) else {
        return out;
    };
    let n = p.nrows();
    let idx = basis(n);
    let m = idx.len();
    let sqrt2 = std::f64::consts::SQRT_2;
    out.best = Some((p.clone(), r0));
    let mut rate = r0;
    let vertex_bound = systems
        .iter()
        .map(|a| -crate::quadratic::abscissa(a))
        .fold(f64::INFINITY, f64::min);
    out.upper = vertex_bound;
    // Move λ by 70 % of its gap to the proven rate once the Newton
    // decrement is below 0.5; start 10 % below the starting rate.
    let (theta, centre, gap0) = (0.7, 0.5, 0.1);
    let mut lambda = r0 - gap0 * r0.abs().max(1e-3);
    // Tr P = n: the constraint's normal in the unknowns.
    let a_eq = DVector::from_iterator(m, idx.iter().map(|&(i, j)| if i == j { 1.0 } else { 0.0 }));
    let mut h = DMatrix::zeros(m, m);
    let mut s_blk = DMatrix::zeros(m, m);
    let mut g = DVector::zeros(m);
    let mut current = factors(systems, &p, lambda);
    let mut stall = 0;
    let mut at_update = f64::NEG_INFINITY;
    while out.steps < max_steps {
        let Some((winv, barrier)) = current.take() else {
            break;
        };
        h.fill(0.0);
        g.fill(0.0);
        for (a, w) in systems.iter().zip(&winv) {
            // U = L⁻¹ C_vᵀ; S_k = L⁻¹ G_k L⁻ᵀ = −(X_k + X_kᵀ),
            // X_k = u_i w_jᵀ + u_j w_iᵀ (u_i w_iᵀ on the diagonal).
            let c = a + DMatrix::identity(n, n) * lambda;
            let u = w * c.transpose();
            let (us, ws) = (u.as_slice(), w.as_slice());
            let st = s_blk.as_mut_slice();
            for (k, &(i, j)) in idx.iter().enumerate() {
                let (ui, uj) = (&us[i * n..(i + 1) * n], &us[j * n..(j + 1) * n]);
                let (wi, wj) = (&ws[i * n..(i + 1) * n], &ws[j * n..(j + 1) * n]);
                // Column k of `st` is svec(S_k).
                let out = &mut st[k * m..(k + 1) * m];
                let mut col = 0;
                let mut tr = 0.0;
                for cc in 0..n {
                    for rr in 0..=cc {
                        // X_k(r, c) + X_k(c, r)
                        let x = if i == j {
                            ui[rr] * wi[cc] + ui[cc] * wi[rr]
                        } else {
                            ui[rr] * wj[cc] + uj[rr] * wi[cc] + ui[cc] * wj[rr] + uj[cc] * wi[rr]
                        };
                        if rr == cc {
                            tr -= x;
                            out[col] = -x;
                        } else {
                            out[col] = -sqrt2 * x;
                        }
                        col += 1;
                    }
                }
                g[k] -= tr;
            }
            // Through a transposed copy: nalgebra's gemm_tr is a loop of dot
            // products, gemm a blocked kernel.
            h.gemm(1.0, &s_blk.transpose(), &s_blk, 1.0);
        }
        // Newton step with tr(dP) = 0.
        let Some(chol) = h.clone().cholesky() else {
            break;
        };
        let y1 = chol.solve(&g);
        let y2 = chol.solve(&a_eq);
        let nu = -a_eq.dot(&y1) / a_eq.dot(&y2);
        let dx = -(&y1 + &y2 * nu);
        let slope = g.dot(&dx);
        let dec = (-slope).max(0.0).sqrt();
        out.steps += 1;
        // Backtracking (Armijo) on the barrier, staying strictly feasible.
        let mut t = 1.0;
        let mut next = None;
        for _ in 0..30 {
            let mut q = p.clone();
            for (k, &(i, j)) in idx.iter().enumerate() {
                q[(i, j)] += t * dx[k];
                if i != j {
                    q[(j, i)] += t * dx[k];
                }
            }
            if let Some(f) = factors(systems, &q, lambda) {
                if f.1 <= barrier + 0.25 * t * slope {
                    next = Some((q, f));
                    break;
                }
            }
            t *= 0.5;
        }
        let Some((q, f)) = next else {
            break;
        };
        p = q;
        current = Some(f);
        // The proven rate (eigenvalues, the costliest part of a step) is
        // needed only near the centre, where the target moves.
        if dec >= centre {
            continue;
        }
        let best = out.best.as_ref().map_or(f64::NEG_INFINITY, |b| b.1);
        if let Some(r) = decay_rate(&p, systems) {
            rate = r;
            if r > best {
                out.best = Some((p.clone(), r));
            }
        }
        let best = out.best.as_ref().map_or(f64::NEG_INFINITY, |b| b.1);
        if best > 0.0 && best >= vertex_bound * (1.0 - rel_tol) {
            break;
        }
        // Move the target towards the proven rate; stop when two such
        // moves gained less than a tenth of the tolerance.
        if rate > lambda {
            stall = if best - at_update < 0.1 * rel_tol * best.abs() {
                stall + 1
            } else {
                0
            };
            if stall >= 2 && best > 0.0 {
                break;
            }
            at_update = best;
            lambda += theta * (rate - lambda);
            current = factors(systems, &p, lambda);
        }
    }
    if let Some(zs) = factors(systems, &p, lambda)
        .map(|(w, _)| w.iter().map(|w| w.transpose() * w).collect::<Vec<_>>())
    {
        if let Some(mu) = dual_bound(systems, &zs) {
            out.upper = out.upper.min(mu);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_system_approaches_its_abscissa() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -1.0]);
        let s = max_decay_rate_centers(std::slice::from_ref(&a), 1e-3, 200);
        let (_, rate) = s.best.clone().unwrap();
        assert!(rate <= 0.5 + 1e-9 && rate > 0.5 * 0.99, "{rate} {s:?}");
        assert!(s.upper >= rate && s.upper < 0.5 * 1.01 + 1e-9, "{s:?}");
    }
}
