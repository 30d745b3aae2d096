//! The scaled vertex systems and switch matrices a synthesis poses its LMIs
//! on, and the module's mirror symmetry that halves them.

use super::options::SynthesisOptions;
use crate::lmi::{Affine, Problem};
use crate::polytope::{dynamic, vertices};
use maglev_control::{FaultMode, ModuleGain};
use maglev_model::module::{ModuleModel, STATE_MIRROR};
use nalgebra::DMatrix;

/// The module's mirror image on the input: input `k` maps to
/// `INPUT_MIRROR[k]` (the state's is [`STATE_MIRROR`]).
const INPUT_MIRROR: [usize; 4] = [3, 2, 1, 0];

/// The scaled vertex systems `(A_v, B_v)` and switch matrices of a problem.
pub(super) struct Plant {
    pub(super) vertices: Vec<(DMatrix<f64>, DMatrix<f64>)>,
    pub(super) switches: Vec<DMatrix<f64>>,
    pub(super) alpha: f64,
    /// One `(vertex, mode)` index pair per mirror orbit, when the vertex
    /// systems and the tolerated modes are mirror-invariant.
    pub(super) orbits: Option<Vec<(usize, usize)>>,
}

impl Plant {
    pub(super) fn new(model: &ModuleModel, opts: &SynthesisOptions) -> Self {
        let s = &opts.scaling;
        let corners = opts.gaps.corners();
        let vertices: Vec<_> = vertices(model, &opts.gaps)
            .iter()
            .map(|v| (s.system(&dynamic(&v.a)), s.input(&dynamic(&v.b))))
            .collect();
        let orbits = mirror_orbits(&corners, &vertices, &opts.tolerated);
        Self {
            vertices,
            switches: opts
                .tolerated
                .iter()
                .map(|m| dynamic(&m.switch_matrix()))
                .collect(),
            alpha: opts.alpha,
            orbits,
        }
    }

    /// `α B_v L` for every vertex and tolerated mode.
    fn inputs(&self) -> impl Iterator<Item = (&DMatrix<f64>, DMatrix<f64>)> + '_ {
        self.vertices
            .iter()
            .flat_map(move |(a, b)| self.switches.iter().map(move |l| (a, b * l * self.alpha)))
    }

    /// `(A_v, α B_v L)` for one representative of each mirror orbit (all
    /// pairs when the problem is not mirror-invariant).
    pub(super) fn representatives(&self) -> Vec<(&DMatrix<f64>, DMatrix<f64>)> {
        match &self.orbits {
            Some(reps) => reps
                .iter()
                .map(|&(v, l)| {
                    let (a, b) = &self.vertices[v];
                    (a, b * &self.switches[l] * self.alpha)
                })
                .collect(),
            None => self.inputs().collect(),
        }
    }

    /// The scaled closed loops `A_v − α B_v L K_s`.
    pub(super) fn closed_loops(&self, k_s: &DMatrix<f64>) -> Vec<DMatrix<f64>> {
        self.inputs().map(|(a, bl)| a - bl * k_s).collect()
    }
}

/// Mirror orbits of the `(vertex, mode)` pairs, or `None` unless the vertex
/// set, its systems (to 1e-9 relative) and the modes are mirror-invariant.
/// Then a feasible `(P, Y)` has a feasible mirror image, hence a feasible
/// mirror-symmetric average, whose LMIs for mirror-image pairs are
/// congruent: one per orbit suffices.
fn mirror_orbits(
    corners: &[[maglev_model::Gap; 2]],
    systems: &[(DMatrix<f64>, DMatrix<f64>)],
    modes: &[FaultMode],
) -> Option<Vec<(usize, usize)>> {
    let vertex_image: Vec<usize> = corners
        .iter()
        .map(|c| corners.iter().position(|d| d[0] == c[1] && d[1] == c[0]))
        .collect::<Option<_>>()?;
    let mode_image: Vec<usize> = modes
        .iter()
        .map(|&m| modes.iter().position(|&n| n == m.mirror()))
        .collect::<Option<_>>()?;
    for (v, (a, b)) in systems.iter().enumerate() {
        let (a2, b2) = &systems[vertex_image[v]];
        let ja = DMatrix::from_fn(8, 8, |i, j| a[(STATE_MIRROR[i], STATE_MIRROR[j])]);
        let jb = DMatrix::from_fn(8, 4, |i, j| b[(STATE_MIRROR[i], INPUT_MIRROR[j])]);
        if (ja - a2).amax() > 1e-9 * a.amax() || (jb - b2).amax() > 1e-9 * b.amax() {
            return None;
        }
    }
    let reps = vertex_image
        .iter()
        .enumerate()
        .flat_map(|(v, &v2)| {
            mode_image
                .iter()
                .enumerate()
                .filter(move |&(l, &l2)| (v, l) <= (v2, l2))
                .map(move |(l, _)| (v, l))
        })
        .collect();
    Some(reps)
}

/// `P = J P J` (symmetric) and `Y = J_u Y J` as patterned variables: one
/// scalar per mirror orbit of entries.
pub(super) fn mirror_symmetric(prob: &mut Problem) -> (Affine, Affine) {
    let pair = |i: usize, j: usize| if i <= j { i * 8 + j } else { j * 8 + i };
    let p = prob.patterned(8, 8, |i, j| {
        Some(pair(i, j).min(pair(STATE_MIRROR[i], STATE_MIRROR[j])))
    });
    let y = prob.patterned(4, 8, |r, c| {
        Some((r * 8 + c).min(INPUT_MIRROR[r] * 8 + STATE_MIRROR[c]))
    });
    (p, y)
}

pub(super) fn to_module_gain(k: &DMatrix<f64>) -> ModuleGain {
    ModuleGain::from_fn(|r, c| k[(r, c)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use maglev_model::ModuleParams;

    #[test]
    fn the_module_problem_is_mirror_symmetric() {
        let model = ModuleModel::new(&ModuleParams::cms3());
        let opts = SynthesisOptions::seed(&model);
        let plant = Plant::new(&model, &opts);
        // 9 modes × 4 vertices: modes 0, 6, 9 are their own mirror images
        // (3 orbits of vertices each), 1↔8, 2↔4, 5↔10 pair up (4 each).
        assert_eq!(plant.orbits.as_ref().map(Vec::len), Some(3 * 3 + 3 * 4));
        assert_eq!(FaultMode::new(1).unwrap().mirror().index(), 8);
        assert_eq!(FaultMode::new(6).unwrap().mirror().index(), 6);
        // Not mirror-invariant: mode 1 without mode 8.
        let mut one = opts.clone();
        one.tolerated = vec![FaultMode::new(1).unwrap()];
        assert!(Plant::new(&model, &one).orbits.is_none());
    }

    #[test]
    fn mirror_symmetric_variables_are_invariant() {
        let mut prob = Problem::new();
        let (p, y) = mirror_symmetric(&mut prob);
        assert_eq!(prob.n_vars(), 20 + 16);
        let x: Vec<f64> = (0..prob.n_vars()).map(|k| 1.0 + k as f64).collect();
        let (p, y) = (p.value(&x), y.value(&x));
        for i in 0..8 {
            for j in 0..8 {
                assert_eq!(p[(i, j)], p[(j, i)]);
                assert_eq!(p[(i, j)], p[(STATE_MIRROR[i], STATE_MIRROR[j])]);
            }
        }
        for r in 0..4 {
            for c in 0..8 {
                assert_eq!(y[(r, c)], y[(INPUT_MIRROR[r], STATE_MIRROR[c])]);
            }
        }
    }
}
