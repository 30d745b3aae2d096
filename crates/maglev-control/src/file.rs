//! Controller files: gains a user (or `maglev synthesize`) writes and the
//! simulator loads.
//!
//! ```toml
//! name = "synthesized, tolerated modes 0,1,2,4,5,6,8,9,10"
//! law = "weighted_state_feedback"
//! alpha = 320.0
//! # Row m drives magnet m; columns c1, c2, c1', c2', i1..i4 (SI).
//! gain = [
//!   [-3117.3, 1258.2, -77.6, -19.3, 0.12, 0.0, 0.0, 0.0],
//!   ...
//! ]
//! ```

use crate::double_loop::DoubleLoopGains;
use crate::seed001::ModuleGain;
use maglev_model::config::{self, finite, positive, ConfigError, FieldError, Validate};
use serde::{Deserialize, Serialize};

/// A controller file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    pub name: String,
    pub law: LawKind,
    /// Chopper gain α of the weighted law.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// Weighted law: 4 rows of 8; row m drives magnet m; columns c1, c2,
    /// ċ1, ċ2, i1..i4 (SI).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain: Option<Vec<Vec<f64>>>,
    /// Double loop: its four gains.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gains: Option<DoubleLoopGains>,
    /// Free text: how the gains were made, and what they were certified for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
}

/// The law a controller file describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LawKind {
    /// Seed 001's `U = L(R − αK'X)` for a 4-magnet module.
    WeightedStateFeedback,
    /// Seed 000's double loop, one per suspension point.
    DoubleLoop,
}

impl Validate for ControllerFile {
    fn validate(&self) -> Result<(), FieldError> {
        match self.law {
            LawKind::WeightedStateFeedback => {
                let alpha = self.alpha.ok_or_else(|| {
                    FieldError::new("alpha", "missing (the weighted law needs the chopper gain)")
                })?;
                positive("alpha", alpha)?;
                let gain = self
                    .gain
                    .as_ref()
                    .ok_or_else(|| FieldError::new("gain", "missing (4 rows of 8)"))?;
                if gain.len() != 4 {
                    return Err(FieldError::new(
                        "gain",
                        format!("must have 4 rows (one per magnet), got {}", gain.len()),
                    ));
                }
                for (r, row) in gain.iter().enumerate() {
                    if row.len() != 8 {
                        return Err(FieldError::new(
                            "gain",
                            format!(
                                "row {} must have 8 columns (c1, c2, c1', c2', i1..i4), got {}",
                                r + 1,
                                row.len()
                            ),
                        ));
                    }
                    for &g in row {
                        finite("gain", g)?;
                    }
                }
                Ok(())
            }
            LawKind::DoubleLoop => {
                let gains = self
                    .gains
                    .ok_or_else(|| FieldError::new("gains", "missing (kp, kd, ki, kc)"))?;
                for (name, v) in [
                    ("kp", gains.kp),
                    ("kd", gains.kd),
                    ("ki", gains.ki),
                    ("kc", gains.kc),
                ] {
                    finite(name, v).map_err(|e| e.within("gains"))?;
                }
                Ok(())
            }
        }
    }
}

impl ControllerFile {
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        config::parse(text, origin)
    }

    /// A weighted state-feedback file for `gain`.
    pub fn weighted(
        name: impl Into<String>,
        alpha: f64,
        gain: &ModuleGain,
        notes: Option<String>,
    ) -> Self {
        Self {
            name: name.into(),
            law: LawKind::WeightedStateFeedback,
            alpha: Some(alpha),
            gain: Some(
                gain.row_iter()
                    .map(|r| r.iter().copied().collect())
                    .collect(),
            ),
            gains: None,
            notes,
        }
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("controller files always serialize")
    }

    /// The 4×8 gain and α of a (validated) weighted state-feedback file.
    pub fn module_gain(&self) -> Option<(ModuleGain, f64)> {
        match (self.law, &self.gain, self.alpha) {
            (LawKind::WeightedStateFeedback, Some(gain), Some(alpha)) => {
                Some((ModuleGain::from_fn(|r, c| gain[r][c]), alpha))
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed001;

    #[test]
    fn round_trip() {
        let f = ControllerFile::weighted("seed", 320.0, &seed001::k_prime(), None);
        let back = ControllerFile::from_toml(&f.to_toml(), "x.toml").unwrap();
        assert_eq!(back.module_gain().unwrap().0, seed001::k_prime());
    }

    #[test]
    fn short_row_is_rejected() {
        let text = "name = \"x\"\nlaw = \"weighted_state_feedback\"\nalpha = 320.0\ngain = [[1,2,3,4,5,6,7,8],[1,2],[1,2,3,4,5,6,7,8],[1,2,3,4,5,6,7,8]]\n";
        let err = ControllerFile::from_toml(text, "c.toml").unwrap_err();
        assert_eq!(err.field, "gain");
        assert_eq!(err.line, Some(4));
        assert!(err.reason.contains("row 2 must have 8 columns"), "{err}");
    }
}
