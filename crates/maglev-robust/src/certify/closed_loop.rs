//! The closed loop a mode is certified for, at the gap points the
//! certificates need.

use crate::polytope::{dynamic, linearize_at, GapBox};
use crate::scaling::StateScaling;
use maglev_control::linear;
use maglev_control::{FaultMode, ModuleGain};
use maglev_model::module::ModuleModel;
use nalgebra::DMatrix;

/// The gain and plant a mode is certified for.
#[derive(Debug, Clone, Copy)]
pub struct Loop<'a> {
    pub model: &'a ModuleModel,
    pub gain: &'a ModuleGain,
    pub alpha: f64,
}

impl Loop<'_> {
    /// `A − αBLK` at force balance with end gaps `ends`.
    pub(super) fn closed_at(&self, ends: [maglev_model::Gap; 2], mode: FaultMode) -> DMatrix<f64> {
        let v = linearize_at(self.model, ends);
        dynamic(&linear::closed_loop(
            &v.a, &v.b, mode, self.alpha, self.gain,
        ))
    }

    /// The scaled closed loops `T(A_v − αB_vLK)T⁻¹` at the corners of `gaps`.
    pub fn vertex_closed_loops(
        &self,
        mode: FaultMode,
        gaps: &GapBox,
        scaling: &StateScaling,
    ) -> Vec<DMatrix<f64>> {
        gaps.corners()
            .iter()
            .map(|&c| scaling.system(&self.closed_at(c, mode)))
            .collect()
    }

    /// `A − αBLK` at the seed's nominal point (the one of the eigenvalue table).
    pub(super) fn closed_nominal(&self, mode: FaultMode) -> DMatrix<f64> {
        let (a, b) = self.model.linearize(&self.model.nominal_point());
        dynamic(&linear::closed_loop(&a, &b, mode, self.alpha, self.gain))
    }
}
