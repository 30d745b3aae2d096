//! The closed loop of the weighted law and its eigenvalue verdict per mode.

use crate::fault::FaultMode;
use crate::seed001::ModuleGain;
use maglev_model::module::{ModuleA, ModuleB};
use nalgebra::Complex;

/// `A − α B L K`: the closed loop of `U = L(R − αKX)` in fault mode `mode`.
pub fn closed_loop(
    a: &ModuleA,
    b: &ModuleB,
    mode: FaultMode,
    alpha: f64,
    k: &ModuleGain,
) -> ModuleA {
    a - b * mode.switch_matrix() * k * alpha
}

/// Eigenvalues of a closed loop, sorted by decreasing real part.
pub fn eigenvalues(a: &ModuleA) -> Vec<Complex<f64>> {
    let mut ev: Vec<Complex<f64>> = a.complex_eigenvalues().iter().copied().collect();
    ev.sort_by(|x, y| y.re.total_cmp(&x.re));
    ev
}

/// The spectral abscissa: the largest real part of the eigenvalues (1/s).
pub fn spectral_abscissa(a: &ModuleA) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// One row of the linear fault-mode table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ModeVerdict {
    pub mode: FaultMode,
    /// Failed magnets, 1-based.
    pub failed: Vec<usize>,
    /// Seed 001's name for the mode, if any.
    pub seed_name: Option<&'static str>,
    /// Spectral abscissa of `A − αBLK` (1/s).
    pub max_re_nominal: f64,
    /// Spectral abscissa of `A + ΔA − αBLK` (1/s).
    pub max_re_perturbed: f64,
    /// Both are negative.
    pub stable: bool,
}

/// The eigenvalue verdict of every fault mode for gain `k`.
pub fn mode_table(
    a: &ModuleA,
    b: &ModuleB,
    delta_a: &ModuleA,
    alpha: f64,
    k: &ModuleGain,
) -> Vec<ModeVerdict> {
    FaultMode::all()
        .map(|mode| {
            let cl = closed_loop(a, b, mode, alpha, k);
            let nominal = spectral_abscissa(&cl);
            let perturbed = spectral_abscissa(&(cl + delta_a));
            ModeVerdict {
                mode,
                failed: mode.failed().collect(),
                seed_name: mode.seed_name(),
                max_re_nominal: nominal,
                max_re_perturbed: perturbed,
                stable: nominal < 0.0 && perturbed < 0.0,
            }
        })
        .collect()
}
