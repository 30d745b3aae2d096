//! The polytope of module linearizations over a box of end gaps.
//!
//! Seed 001 bounds the gap variation by ±1 mm; the vertices of the box
//! `(c1, c2) ∈ {min, max}²` are linearized at force balance
//! ([`ModuleModel::balanced_point`]), and a certificate over the polytope is a
//! certificate for every convex combination of the vertex matrices.

use maglev_model::module::{ModuleA, ModuleB, ModuleModel};
use maglev_model::Gap;
use nalgebra::DMatrix;

/// A box of end gaps `[min, max]²`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GapBox {
    pub min: Gap,
    pub max: Gap,
}

impl GapBox {
    /// Seed 001's ±1 mm around the nominal gap (7..9 mm for CMS-3).
    pub fn seed(model: &ModuleModel) -> Self {
        let a0 = model.nominal_gap.mm();
        Self {
            min: Gap::from_mm(a0 - 1.0),
            max: Gap::from_mm(a0 + 1.0),
        }
    }

    /// The four corners `(c1, c2)`.
    pub fn corners(&self) -> [[Gap; 2]; 4] {
        let (lo, hi) = (self.min, self.max);
        [[lo, lo], [lo, hi], [hi, lo], [hi, hi]]
    }

    /// `(c1, c2)` on an `n × n` grid over the box (corners included).
    pub fn grid(&self, n: usize) -> Vec<[Gap; 2]> {
        let at = |k: usize| {
            let s = k as f64 / (n - 1) as f64;
            Gap::from_m(self.min.m() + s * (self.max.m() - self.min.m()))
        };
        (0..n)
            .flat_map(|i| (0..n).map(move |j| [at(i), at(j)]))
            .collect()
    }
}

/// The linearization at one corner of the gap box.
#[derive(Debug, Clone, PartialEq)]
pub struct Vertex {
    pub ends: [Gap; 2],
    pub a: ModuleA,
    pub b: ModuleB,
}

/// The linearization at force balance with end gaps `ends`.
pub fn linearize_at(model: &ModuleModel, ends: [Gap; 2]) -> Vertex {
    let (a, b) = model.linearize(&model.balanced_point(ends[0], ends[1]));
    Vertex { ends, a, b }
}

/// The four corner linearizations of `gaps`.
pub fn vertices(model: &ModuleModel, gaps: &GapBox) -> Vec<Vertex> {
    gaps.corners()
        .iter()
        .map(|&ends| linearize_at(model, ends))
        .collect()
}

/// A statically sized matrix as a dynamic one.
pub fn dynamic<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

#[cfg(test)]
mod tests {
    use super::*;
    use maglev_model::ModuleParams;

    #[test]
    fn corners_span_seven_to_nine_mm() {
        let model = ModuleModel::new(&ModuleParams::cms3());
        let v = vertices(&model, &GapBox::seed(&model));
        assert_eq!(v.len(), 4);
        assert!((v[1].ends[0].mm() - 7.0).abs() < 1e-12);
        assert!((v[1].ends[1].mm() - 9.0).abs() < 1e-12);
        // A larger gap needs more current for the same force: the gap
        // stiffness k_z = 2F/a falls, so t1 = A[2][0] is smaller at 9 mm.
        assert!(v[3].a[(2, 0)] < v[0].a[(2, 0)]);
    }
}
