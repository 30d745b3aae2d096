//! A gap box of a chosen half-width around the nominal gap, for the
//! certificate ([`crate::certify::CertifyOptions::gaps`]) and the synthesis
//! ([`crate::synthesis::SynthesisOptions::gaps`]) to work over.

use crate::polytope::GapBox;
use maglev_model::module::ModuleModel;
use maglev_model::Gap;

/// A half-width that leaves the box outside `(0, a0)`: its low corner
/// would touch the rail.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("must be in (0, {nominal_mm}) mm (the nominal gap), got {band_mm}")]
pub struct GapBandError {
    pub nominal_mm: f64,
    pub band_mm: f64,
}

impl GapBox {
    /// `a0 ± band_mm` (mm) around the nominal gap `a0` of `model`, checked
    /// to stay above the rail (seed 001's is `band_mm = 1`, [`GapBox::seed`]).
    pub fn around_nominal(model: &ModuleModel, band_mm: f64) -> Result<Self, GapBandError> {
        let a0 = model.nominal_gap.mm();
        if !(band_mm.is_finite() && band_mm > 0.0 && band_mm < a0) {
            return Err(GapBandError {
                nominal_mm: a0,
                band_mm,
            });
        }
        Ok(GapBox {
            min: Gap::from_mm(a0 - band_mm),
            max: Gap::from_mm(a0 + band_mm),
        })
    }
}
