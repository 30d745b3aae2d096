//! One case linearised: the equilibrium, the Jacobian there, its modes.

use super::equilibrium::Equilibrium;
use super::error::LinearizeError;
use super::model::VehicleModel;
use super::modes::{modes, spectral_abscissa, Mode};
use nalgebra::DMatrix;

/// One case of the vehicle linearised: its equilibrium, the Jacobian there
/// and its modes.
#[derive(Debug, Clone)]
pub struct Analysis {
    pub equilibrium: Equilibrium,
    pub jacobian: DMatrix<f64>,
    /// Sorted by decreasing real part.
    pub modes: Vec<Mode>,
}

impl Analysis {
    /// The spectral abscissa (1/s).
    pub fn max_re(&self) -> f64 {
        self.modes.first().map_or(f64::NEG_INFINITY, Mode::re)
    }

    /// Every eigenvalue in the open left half-plane.
    pub fn stable(&self) -> bool {
        self.max_re() < 0.0
    }
}

impl VehicleModel {
    /// The equilibrium, the Jacobian there and its modes.
    pub fn analyse(&self) -> Result<Analysis, LinearizeError> {
        let equilibrium = self.equilibrium()?;
        let jacobian = self.jacobian(&equilibrium.state);
        let modes = modes(&jacobian, &self.dofs, &self.masses())?;
        Ok(Analysis {
            equilibrium,
            jacobian,
            modes,
        })
    }

    /// [`Analysis::max_re`] of [`VehicleModel::analyse`], without the mode
    /// shapes (a sweep's stability verdict): the same figure, to the bit.
    pub fn spectral_abscissa(&self) -> Result<f64, LinearizeError> {
        let equilibrium = self.equilibrium()?;
        spectral_abscissa(&self.jacobian(&equilibrium.state))
    }
}
