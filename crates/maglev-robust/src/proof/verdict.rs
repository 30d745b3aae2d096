//! The three verdicts of a proof, each with its reason in words.

use serde::{Deserialize, Serialize};

/// What was proven about one (fault mode, fault kind, `U_dc`) case.
///
/// `ProvenLevitated` and `ProvenLost` are mathematical claims about the
/// nonlinear, voltage-limited module model; `NotProven` is always an honest
/// answer (the method found no proof either way) and says what failed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum Verdict {
    /// From the state at the fault instant the module stays in a certified
    /// ellipsoid inside the box (every gap inside `(0, skid)`) for all time.
    ProvenLevitated { reason: String },
    /// The module must touch the skids or the rail.
    ProvenLost { reason: String },
    /// Neither could be shown.
    NotProven { reason: String },
}

impl Verdict {
    pub fn reason(&self) -> &str {
        match self {
            Verdict::ProvenLevitated { reason }
            | Verdict::ProvenLost { reason }
            | Verdict::NotProven { reason } => reason,
        }
    }

    /// A short tag: `levitated`, `lost` or `not proven`.
    pub fn tag(&self) -> &'static str {
        match self {
            Verdict::ProvenLevitated { .. } => "levitated",
            Verdict::ProvenLost { .. } => "lost",
            Verdict::NotProven { .. } => "not proven",
        }
    }

    pub fn is_levitated(&self) -> bool {
        matches!(self, Verdict::ProvenLevitated { .. })
    }

    pub fn is_lost(&self) -> bool {
        matches!(self, Verdict::ProvenLost { .. })
    }
}
