//! The weighted gain by the per-mode P–K iteration from seed 001's `K'`.

use super::options::SynthesisOptions;
use super::plant::{to_module_gain, Plant};
use crate::certify::{polytope_certificates, CertifyOptions, Loop};
use crate::lmi::{Affine, Backend, LmiError, Problem, SolveOptions};
use maglev_control::{seed001, ModuleGain};
use maglev_model::module::ModuleModel;
use nalgebra::DMatrix;

/// The weighted gain `[[f, c1 e1ᵀ], [f, c2 e2ᵀ], [b, c3 e3ᵀ], [b, c4 e4ᵀ]]`
/// as an expression: front row `f` and back row `b` on the gap/velocity
/// columns, one current gain per magnet.
fn weighted_gain(prob: &mut Problem) -> Affine {
    prob.patterned(4, 8, |r, c| match c {
        // Gap/velocity columns: rows 1, 2 share the front gains, 3, 4 the back.
        0..4 => Some(if r < 2 { c } else { 4 + c }),
        // Current columns: one gain per magnet, on its own current.
        _ => (c - 4 == r).then_some(8 + r),
    })
}

/// The K step: the weighted gain maximizing the common rate `λ` of every
/// tolerated mode `L` and vertex `v` for fixed per-mode Lyapunov matrices.
fn weighted_k_step(
    plant: &Plant,
    kappa: f64,
    backend: Backend,
    xs: &[DMatrix<f64>],
) -> Result<Option<DMatrix<f64>>, LmiError> {
    let mut prob = Problem::with_options(SolveOptions {
        backend,
        ..SolveOptions::default()
    });
    let k = weighted_gain(&mut prob);
    let lambda = prob.scalar();
    prob.psd(
        "[[κ²I, K], [Kᵀ, I]]",
        Affine::sym_block(
            Affine::constant(DMatrix::identity(4, 4) * (kappa * kappa)),
            k.clone(),
            Affine::constant(DMatrix::identity(8, 8)),
        ),
        0.0,
    );
    for (v, (a, b)) in plant.vertices.iter().enumerate() {
        for (l, x) in plant.switches.iter().zip(xs) {
            let bl = b * l * plant.alpha;
            let xa = x * a;
            let lmi = Affine::constant(&xa + xa.transpose()) - k.lmul(&(x * &bl)).sym()
                + Affine::scalar_times(lambda, x * 2.0);
            prob.strict_nsd(format!("vertex {v}, L = {}", l.diagonal()), lmi);
        }
    }
    prob.maximize(&Affine::from(lambda));
    let sol = prob.solve()?;
    Ok(sol.verified().then(|| sol.eval(&k)))
}

/// Per-mode Lyapunov matrices and the worst rate they prove.
type PerMode = (Vec<DMatrix<f64>>, f64);

/// The X step for one gain: each tolerated mode's best Lyapunov matrix over
/// its four vertices (certify's polytopic certificate (c), so the iteration
/// climbs the criterion the candidates are judged by), and the worst rate
/// they prove.
fn per_mode_x_step(
    model: &ModuleModel,
    opts: &SynthesisOptions,
    certify: &CertifyOptions,
    k_si: &ModuleGain,
) -> Result<Option<PerMode>, LmiError> {
    let lp = Loop {
        model,
        gain: k_si,
        alpha: opts.alpha,
    };
    let mut xs = Vec::with_capacity(opts.tolerated.len());
    let mut worst = f64::INFINITY;
    for outcome in polytope_certificates(lp, &opts.tolerated, certify)? {
        let Some(c) = outcome.certificate() else {
            return Ok(None);
        };
        xs.push(c.p());
        worst = worst.min(c.decay_rate);
    }
    Ok(Some((xs, worst)))
}

/// The per-mode P–K iteration from seed 001's `K'`: the weighted gain with
/// the best worst-mode rate found, that rate, and the SDPs the K steps took.
pub(super) fn synthesize_weighted(
    model: &ModuleModel,
    plant: &Plant,
    opts: &SynthesisOptions,
    certify: &CertifyOptions,
) -> Result<Option<(ModuleGain, f64, usize)>, LmiError> {
    let s = &opts.scaling;
    let mut k = seed001::k_prime();
    let Some((mut xs, mut rate)) = per_mode_x_step(model, opts, certify, &k)? else {
        return Ok(None);
    };
    let mut solves = 0;
    for _ in 0..opts.rounds {
        solves += 1;
        let Some(k_s) = weighted_k_step(plant, opts.max_gain, opts.solver, &xs)? else {
            break;
        };
        let next = seed001::weight(&to_module_gain(&s.gain_to_si(&k_s)));
        let Some((next_xs, next_rate)) = per_mode_x_step(model, opts, certify, &next)? else {
            break;
        };
        if next_rate <= rate {
            break;
        }
        let gained = next_rate > rate * (1.0 + opts.decay_tol);
        (k, xs, rate) = (next, next_xs, next_rate);
        if !gained {
            break;
        }
    }
    Ok(Some((k, rate, solves)))
}
