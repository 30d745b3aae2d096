//! (c): quadratic stability over the gap polytope, a common Lyapunov
//! matrix for the vertex closed loops with the largest decay rate found.

use super::closed_loop::Loop;
use super::options::{CertifyOptions, PolytopeSolver};
use super::report::{Certificate, PolytopeOutcome};
use crate::centers::max_decay_rate_centers;
use crate::lmi::LmiError;
use crate::quadratic::max_decay_rate;
use maglev_control::FaultMode;
use maglev_model::module::STATE_MIRROR;
use nalgebra::DMatrix;

/// The method of centers stops within this fraction of
/// [`CertifyOptions::decay_tol`] of its upper bound.
const CENTERS_TOL: f64 = 0.5;
/// Most Newton steps of the method of centers per mode.
const CENTERS_STEPS: usize = 300;

/// (c): a common `P` for the scaled vertex closed loops, maximal decay rate.
/// `mirror`, the certificate of the mirror-image mode, is reused as
/// `J P J` when the vertex systems are its exact mirror images.
pub(super) fn polytope_certificate(
    lp: Loop<'_>,
    mode: FaultMode,
    opts: &CertifyOptions,
    mirror: Option<&Certificate>,
) -> Result<PolytopeOutcome, LmiError> {
    let corners = opts.gaps.corners();
    let systems = lp.vertex_closed_loops(mode, &opts.gaps, &opts.scaling);
    for (c, a) in corners.iter().zip(&systems) {
        let max_re = crate::quadratic::abscissa(a);
        if max_re >= 0.0 {
            return Ok(PolytopeOutcome::VertexUnstable {
                corner_mm: [c[0].mm(), c[1].mm()],
                max_re,
            });
        }
    }
    let centers = opts.solver == PolytopeSolver::Centers;
    if let Some(found) = mirror
        .filter(|_| centers)
        .and_then(|c| from_mirror(lp, mode, opts, &systems, c))
    {
        return Ok(PolytopeOutcome::Certified(found));
    }
    // The method of centers first (dense Newton steps, no conic solver);
    // the SDP bisection only when it finds no P proving a positive rate.
    let from_centers = centers
        .then(|| max_decay_rate_centers(&systems, CENTERS_TOL * opts.decay_tol, CENTERS_STEPS))
        .and_then(|c| {
            let (p, rate) = c.best.as_ref()?;
            let found = (*rate > 0.0)
                .then(|| crate::quadratic::normalize(p, &systems))
                .flatten()?;
            Some((found, c.upper))
        });
    let (best, upper, solves) = match from_centers {
        Some((c, upper)) => (c, upper, 0),
        None => {
            let (search, status) =
                max_decay_rate(&systems, opts.decay_start, opts.decay_tol, opts.max_solves)?;
            let Some((best, _)) = search.best else {
                return Ok(PolytopeOutcome::NotCertified {
                    reason: "no common P re-checked in f64 at λ = 0 over the four vertices"
                        .to_owned(),
                    solver_status: status,
                });
            };
            (best, search.upper, search.solves)
        }
    };
    Ok(PolytopeOutcome::Certified(certificate(
        lp, mode, opts, &systems, best, upper, solves,
    )))
}

/// The mirror image `J P J` of `twin`'s Lyapunov matrix as this mode's
/// certificate, re-checked in f64 on this mode's own vertex systems; `None`
/// unless those are the mirror images of the twin's (to 1e-9 relative, so
/// that the twin's upper bound carries over too) and the re-check holds.
fn from_mirror(
    lp: Loop<'_>,
    mode: FaultMode,
    opts: &CertifyOptions,
    systems: &[DMatrix<f64>],
    twin: &Certificate,
) -> Option<Certificate> {
    let j = |m: &DMatrix<f64>| {
        DMatrix::from_fn(m.nrows(), m.ncols(), |r, c| {
            m[(STATE_MIRROR[r], STATE_MIRROR[c])]
        })
    };
    let images: Vec<DMatrix<f64>> = lp
        .vertex_closed_loops(mode.mirror(), &opts.gaps, &opts.scaling)
        .iter()
        .map(j)
        .collect();
    let matched = systems
        .iter()
        .all(|a| images.iter().any(|b| (a - b).amax() <= 1e-9 * a.amax()));
    let best = crate::quadratic::normalize(&j(&twin.p()), systems).filter(|_| matched)?;
    Some(certificate(
        lp,
        mode,
        opts,
        systems,
        best,
        twin.decay_upper,
        0,
    ))
}

/// The certificate of a verified `P`: the claimed rate, its margins on the
/// vertices and on the interior grid.
fn certificate(
    lp: Loop<'_>,
    mode: FaultMode,
    opts: &CertifyOptions,
    systems: &[DMatrix<f64>],
    best: crate::quadratic::CommonLyapunov,
    upper: f64,
    solves: usize,
) -> Certificate {
    // Claim 0.1 % less than the rate P proves, so the claim has a margin
    // well above round-off.
    let decay_rate = best.decay_rate * (1.0 - 1e-3);
    let decay_margin = crate::lyapunov::lyapunov_margin(&best.p, systems, decay_rate);
    let interior: Vec<DMatrix<f64>> = opts
        .gaps
        .grid(opts.interior_grid)
        .into_iter()
        .map(|c| opts.scaling.system(&lp.closed_at(c, mode)))
        .collect();
    Certificate {
        margin: best.margin,
        decay_rate,
        decay_margin,
        decay_upper: upper,
        p_condition: crate::lyapunov::condition(&best.p),
        interior_margin: crate::lyapunov::lyapunov_margin(&best.p, &interior, decay_rate),
        solves,
        p_scaled: best
            .p
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
    }
}
