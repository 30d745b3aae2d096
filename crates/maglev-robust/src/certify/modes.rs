//! The certificate of every mode asked for: the stages in order per mode,
//! the modes in parallel, mirror images after their twins.

use super::closed_loop::Loop;
use super::common_lyapunov::polytope_certificate;
use super::options::CertifyOptions;
use super::report::{Certificate, ModeCertificate, ModuleCertificate, PolytopeOutcome, SeedLmi};
use super::seed_lmi::seed_lmi_15;
use super::structured::structured_bound;
use crate::lmi::LmiError;
use maglev_control::linear::{self, ModeVerdict};
use maglev_control::FaultMode;
use rayon::prelude::*;

/// Certifies `gain` in every fault mode in `modes` (all 16 for the report).
pub fn certify_modes(
    lp: Loop<'_>,
    modes: &[FaultMode],
    opts: &CertifyOptions,
) -> Result<ModuleCertificate, LmiError> {
    let (a, b) = lp.model.linearize(&lp.model.nominal_point());
    let table = linear::mode_table(&a, &b, &opts.delta_a, lp.alpha, lp.gain);
    let certify = |mode: FaultMode, mirror: Option<&ModeCertificate>| {
        let eigen = table[mode.index() as usize].clone();
        certify_mode(
            lp,
            eigen,
            opts,
            mirror.and_then(|m| m.polytope.certificate()),
        )
    };
    let out = in_mirror_order(modes, certify)?;
    Ok(ModuleCertificate {
        alpha: lp.alpha,
        gain: lp
            .gain
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
        gaps_mm: [opts.gaps.min.mm(), opts.gaps.max.mm()],
        scaling: opts.scaling.diagonal().iter().copied().collect(),
        modes: out,
    })
}

/// All 16 modes.
pub fn certify_all(lp: Loop<'_>, opts: &CertifyOptions) -> Result<ModuleCertificate, LmiError> {
    let all: Vec<FaultMode> = FaultMode::all().collect();
    certify_modes(lp, &all, opts)
}

/// (c) alone for every mode in `modes`: the polytopic quadratic-stability
/// certificates (what a cvxpy reference computes), in parallel, without
/// the eigenvalue table, seed 001's LMI (15) or the norm-bounded bound.
pub fn polytope_certificates(
    lp: Loop<'_>,
    modes: &[FaultMode],
    opts: &CertifyOptions,
) -> Result<Vec<PolytopeOutcome>, LmiError> {
    in_mirror_order(
        modes,
        |mode, twin: Option<&PolytopeOutcome>| match lost_end(mode) {
            Some(end) => Ok(PolytopeOutcome::UncontrollableEnd {
                end,
                reason: "both magnets of one end failed (structural)".to_owned(),
            }),
            None => polytope_certificate(lp, mode, opts, twin.and_then(|t| t.certificate())),
        },
    )
}

/// `f` for every mode of `modes` (results in that order), in parallel: first
/// the modes whose mirror image comes later or is not asked for, then the
/// mirror images, each given its twin's result to start from.
fn in_mirror_order<T: Send + Sync>(
    modes: &[FaultMode],
    f: impl Fn(FaultMode, Option<&T>) -> Result<T, LmiError> + Sync,
) -> Result<Vec<T>, LmiError> {
    let twin = |m: FaultMode| {
        let image = m.mirror();
        (image.index() < m.index() && modes.contains(&image)).then_some(image)
    };
    let first: Vec<(FaultMode, T)> = modes
        .par_iter()
        .filter(|&&m| twin(m).is_none())
        .map(|&m| Ok((m, f(m, None)?)))
        .collect::<Result<_, LmiError>>()?;
    let found = |m: FaultMode| first.iter().find(|(n, _)| *n == m).map(|(_, c)| c);
    let second: Vec<(FaultMode, T)> = modes
        .par_iter()
        .filter_map(|&m| twin(m).map(|t| (m, t)))
        .map(|(m, t)| Ok((m, f(m, found(t))?)))
        .collect::<Result<_, LmiError>>()?;
    let mut all: Vec<(FaultMode, T)> = first.into_iter().chain(second).collect();
    let order = |m: &FaultMode| modes.iter().position(|n| n == m);
    all.sort_by_key(|(m, _)| order(m));
    Ok(all.into_iter().map(|(_, t)| t).collect())
}

/// The end (1 or 2) whose two magnets have both failed.
pub fn lost_end(mode: FaultMode) -> Option<usize> {
    if !mode.loses_an_end() {
        None
    } else if mode.is_failed(1) && mode.is_failed(2) {
        Some(1)
    } else {
        Some(2)
    }
}

/// Everything about one mode; `mirror` is the polytope certificate of its
/// mirror image, when known.
fn certify_mode(
    lp: Loop<'_>,
    eigen: ModeVerdict,
    opts: &CertifyOptions,
    mirror: Option<&Certificate>,
) -> Result<ModeCertificate, LmiError> {
    let mode = eigen.mode;
    let s = &opts.scaling;
    let nominal = s.system(&lp.closed_nominal(mode));
    if let Some(end) = lost_end(mode) {
        let lost = match (
            mode.is_failed(1) && mode.is_failed(2),
            mode.is_failed(3) && mode.is_failed(4),
        ) {
            (true, true) => "all four magnets failed: nothing can carry either end".to_owned(),
            _ => {
                let (k, l) = if end == 1 { (1, 2) } else { (3, 4) };
                format!("magnets {k} and {l} both failed: nothing can carry end {end}")
            }
        };
        return Ok(ModeCertificate {
            seed_lmi: SeedLmi {
                feasible: false,
                solver_status: None,
                radius: None,
                reason: format!(
                    "no P > 0 exists: the closed loop is not Hurwitz (max Re {:.4e} 1/s)",
                    eigen.max_re_nominal
                ),
            },
            polytope: PolytopeOutcome::UncontrollableEnd {
                end,
                reason: format!(
                    "{lost}, so the module has no equilibrium and no gain can hold it (structural)"
                ),
            },
            structured: None,
            eigen,
        });
    }
    let seed_lmi = seed_lmi_15(&nominal, s, opts.radius_tol)?;
    let structured = structured_bound(&nominal, s, &opts.delta_a, opts.radius_tol)?;
    let polytope = polytope_certificate(lp, mode, opts, mirror)?;
    Ok(ModeCertificate {
        eigen,
        seed_lmi,
        polytope,
        structured,
    })
}
