//! The gain a synthesis ships: which modes it may be asked to tolerate,
//! which candidate of a [`Design`] is written, and the controller file made
//! of it.

use crate::synthesis::{tolerable_modes, Design, Method};
use maglev_control::file::ControllerFile;
use maglev_control::FaultMode;

/// A mode no gain can tolerate: both magnets of one end failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{mode} loses both magnets of one end; no gain can tolerate it (tolerable: {})", list(&tolerable_modes()))]
pub struct Untolerable {
    pub mode: FaultMode,
}

/// `modes`, refused if one of them loses an end.
pub fn tolerable(modes: &[FaultMode]) -> Result<&[FaultMode], Untolerable> {
    match modes.iter().find(|m| m.loses_an_end()) {
        Some(&mode) => Err(Untolerable { mode }),
        None => Ok(modes),
    }
}

/// `0,1,9`: the mode numbers.
pub fn list(modes: &[FaultMode]) -> String {
    modes
        .iter()
        .map(|m| m.index().to_string())
        .collect::<Vec<_>>()
        .join(",")
}

/// The candidate of `d` to write: the one `method` made, or the design's
/// choice ([`Design::chosen`]) for `None`.
pub fn pick(d: &Design, method: Option<Method>) -> Option<usize> {
    let Some(method) = method else {
        return d.chosen;
    };
    d.candidates.iter().position(|c| c.method == method)
}

/// Candidate `pick` of `d` as a controller file, its notes saying what it
/// was made and certified for.
pub fn controller_file(d: &Design, pick: usize) -> ControllerFile {
    let chosen = &d.candidates[pick];
    let mut shipped = d.clone();
    shipped.chosen = Some(pick);
    ControllerFile::weighted(
        format!("synthesized: {}", chosen.method.describe()),
        d.alpha,
        &chosen.module_gain(),
        Some(shipped.notes()),
    )
}
