//! Free synthesis: one common Lyapunov matrix for every tolerated mode and
//! vertex, `Y = K P`, the decay rate maximized.

use super::options::SynthesisOptions;
use super::plant::{mirror_symmetric, to_module_gain, Plant};
use crate::lmi::{Affine, Backend, LmiError, Problem, SolveOptions};
use crate::lyapunov::decay_rate;
use crate::quadratic::search_rate;
use maglev_control::ModuleGain;
use maglev_model::module::ModuleModel;
use nalgebra::DMatrix;

/// A gain with the common Lyapunov matrix `X` (primal, scaled) that proves
/// its decay rate over every tolerated mode and vertex.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Proven {
    pub(super) k_s: DMatrix<f64>,
    pub(super) x: DMatrix<f64>,
}

/// Free synthesis at decay rate `λ` (mirror-reduced when the problem is
/// mirror-invariant); the proven rate is recomputed in f64 from `X = P⁻¹`
/// and the closed loops of every vertex and mode.
fn free_at(
    plant: &Plant,
    kappa: f64,
    backend: Backend,
    lambda: f64,
) -> Result<Option<(Proven, f64)>, LmiError> {
    let mut prob = Problem::with_options(SolveOptions {
        backend,
        ..SolveOptions::default()
    });
    let (p, y) = if plant.orbits.is_some() {
        mirror_symmetric(&mut prob)
    } else {
        (prob.symmetric(8).expr(), prob.matrix(4, 8).expr())
    };
    prob.psd(
        "P - I",
        p.clone() - Affine::constant(DMatrix::identity(8, 8)),
        0.0,
    );
    let kappa2 = DMatrix::identity(4, 4) * (kappa * kappa);
    prob.psd(
        "[[κ²I, Y], [Yᵀ, P]]",
        Affine::sym_block(Affine::constant(kappa2), y.clone(), p.clone()),
        0.0,
    );
    for (k, (a, bl)) in plant.representatives().into_iter().enumerate() {
        let lmi = p.lmul(a).sym() - y.lmul(&bl).sym() + p.clone() * (2.0 * lambda);
        prob.strict_nsd(format!("vertex/mode {k}"), lmi);
    }
    let sol = prob.solve()?;
    if !sol.verified() {
        return Ok(None);
    }
    let Some(x) = sol.eval(&p).try_inverse() else {
        return Ok(None);
    };
    let k_s = sol.eval(&y) * &x;
    Ok(prove(plant, k_s, x))
}

/// `(Proven, rate)` when `X` proves a non-negative rate for `K_s`.
fn prove(plant: &Plant, k_s: DMatrix<f64>, x: DMatrix<f64>) -> Option<(Proven, f64)> {
    let x = (&x + x.transpose()) * 0.5;
    let rate = decay_rate(&x, &plant.closed_loops(&k_s))?;
    (rate >= 0.0).then_some((Proven { k_s, x }, rate))
}

/// Where the free synthesis's rate search starts: the rate [`search_rate`]
/// would probe right after a feasible `λ = 0` (whose point proves next to
/// nothing), so that solve is skipped; when it fails, the search goes back
/// to `λ = 0` and bisects below it.
const FREE_START: f64 = 0.5;

/// Free synthesis; `None` when not even `λ = 0` is verified.
pub(super) fn synthesize_free(
    plant: &Plant,
    opts: &SynthesisOptions,
) -> Result<Option<(Proven, f64, usize)>, LmiError> {
    let search = search_rate(
        |lambda| free_at(plant, opts.max_gain, opts.solver, lambda),
        FREE_START,
        f64::INFINITY,
        opts.decay_tol,
        opts.max_solves,
    )?;
    Ok(search.best.map(|(p, rate)| (p, rate, search.solves)))
}

/// The free synthesis alone: the gain (SI), the common decay rate its
/// Lyapunov matrix proves over every tolerated mode and vertex, and the
/// SDPs solved; `None` when not even `λ = 0` is verified.
pub fn free_gain(
    model: &ModuleModel,
    opts: &SynthesisOptions,
) -> Result<Option<(ModuleGain, f64, usize)>, LmiError> {
    let plant = Plant::new(model, opts);
    Ok(synthesize_free(&plant, opts)?.map(|(p, rate, solves)| {
        (
            to_module_gain(&opts.scaling.gain_to_si(&p.k_s)),
            rate,
            solves,
        )
    }))
}
