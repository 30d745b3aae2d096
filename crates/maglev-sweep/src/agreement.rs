//! How a simulated case ended, and the rules by which the analyses
//! (eigenvalues, certificate, proof) and the simulation must agree.

use maglev_robust::proof;
use maglev_sim::summary::Verdict;
use serde::{Deserialize, Serialize};

/// How the simulated case ended, over all suspension points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimOutcome {
    Levitated,
    LandedOnSkids,
    RailStrike,
    Diverged,
}

impl SimOutcome {
    pub fn as_str(self) -> &'static str {
        match self {
            SimOutcome::Levitated => "levitated",
            SimOutcome::LandedOnSkids => "landed on skids",
            SimOutcome::RailStrike => "rail strike",
            SimOutcome::Diverged => "diverged",
        }
    }

    /// As [`SimOutcome::as_str`], with `landed` for landed on skids: the
    /// cells of a table of outcomes.
    pub fn short_str(self) -> &'static str {
        match self {
            SimOutcome::Levitated => "levitated",
            SimOutcome::LandedOnSkids => "landed",
            SimOutcome::RailStrike => "rail strike",
            SimOutcome::Diverged => "diverged",
        }
    }
}

/// The rules the analyses and the simulation must agree by.
///
/// With a proof, it decides: proven levitated
/// must stay levitated, proven lost must come down, not proven may do
/// either. Without one, the healthy-equilibrium certificate is held to the
/// same rule as a proof of levitation. Either way a mode the eigenvalues
/// reject must come down.
pub fn agreement(
    linear_stable: Option<bool>,
    certified: Option<bool>,
    proof: Option<&proof::Verdict>,
    outcome: SimOutcome,
) -> Option<String> {
    let levitated = outcome == SimOutcome::Levitated;
    match proof {
        Some(proof::Verdict::ProvenLevitated { .. }) if !levitated => {
            return Some(format!(
                "proven levitated, but the simulation ended {}",
                outcome.as_str()
            ))
        }
        Some(proof::Verdict::ProvenLost { .. }) if levitated => {
            return Some("proven lost, but the simulation stayed levitated".into())
        }
        Some(_) => {}
        None if certified == Some(true) && !levitated => {
            return Some(format!(
                "certified, but the simulation ended {}",
                outcome.as_str()
            ));
        }
        None => {}
    }
    if linear_stable == Some(false) && levitated {
        return Some("linearly unstable, but the simulation stayed levitated".into());
    }
    if certified == Some(true) && linear_stable == Some(false) {
        return Some("certified, but an eigenvalue is in the right half plane".into());
    }
    None
}

/// The worst verdict over the points decides the case.
pub(crate) fn outcome_of(verdicts: &[Verdict]) -> SimOutcome {
    let has = |v| verdicts.contains(&v);
    if has(Verdict::Diverged) {
        SimOutcome::Diverged
    } else if has(Verdict::RailStrike) {
        SimOutcome::RailStrike
    } else if has(Verdict::LandedOnSkids) {
        SimOutcome::LandedOnSkids
    } else {
        SimOutcome::Levitated
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agreement_rules() {
        use SimOutcome::*;
        assert!(agreement(Some(true), Some(true), None, Levitated).is_none());
        assert!(agreement(Some(true), Some(true), None, LandedOnSkids).is_some());
        assert!(agreement(Some(false), Some(false), None, Levitated).is_some());
        assert!(agreement(Some(false), Some(false), None, LandedOnSkids).is_none());
        // Linearly stable but not certified: no claim either way.
        assert!(agreement(Some(true), Some(false), None, RailStrike).is_none());
        assert!(agreement(None, None, None, RailStrike).is_none());
        // A proof decides instead of the certificate: not proven allows
        // either outcome, a proven verdict must hold.
        let reason = String::new;
        let not_proven = proof::Verdict::NotProven { reason: reason() };
        let up = proof::Verdict::ProvenLevitated { reason: reason() };
        let down = proof::Verdict::ProvenLost { reason: reason() };
        assert!(agreement(Some(true), Some(true), Some(&not_proven), RailStrike).is_none());
        assert!(agreement(Some(true), Some(true), Some(&up), RailStrike).is_some());
        assert!(agreement(Some(false), Some(false), Some(&down), Levitated).is_some());
        assert!(agreement(Some(false), Some(false), Some(&down), LandedOnSkids).is_none());
    }
}
