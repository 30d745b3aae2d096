//! What a proof reports, and what stops one.

use super::case::ProofCase;
use super::check::{Certificate, CheckReport};
use super::enclosure::ProofBox;
use super::verdict::Verdict;
use super::{lmi, reach};
use crate::lmi::LmiError;
use serde::Serialize;

/// The outcome of one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProofReport {
    pub case: ProofCase,
    pub verdict: Verdict,
    /// Post-fault equilibrium end gaps (mm), when one was found.
    pub equilibrium_mm: Option<[f64; 2]>,
    /// The box of the best attempt (SI half-widths per state).
    pub proof_box: Option<ProofBox>,
    /// The check of the best attempt.
    pub check: Option<CheckReport>,
    /// The certificate of the best attempt (scaled coordinates: mm, mm/s, A).
    pub certificate: Option<Certificate>,
    /// The validated integration of the transient, when one was run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reach: Option<reach::ReachReport>,
    /// LMI solves made.
    pub solves: usize,
    /// The data of each solve, in order, with
    /// [`ProofOptions::record_lmis`](super::ProofOptions::record_lmis).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub lmis: Vec<lmi::LmiData>,
    /// Wall time (s).
    pub seconds: f64,
}

/// What stops a proof from being attempted at all.
#[derive(Debug, thiserror::Error)]
pub enum ProofError {
    #[error("the healthy loop has no equilibrium to fail from: {0}")]
    PreFault(String),
    #[error(transparent)]
    Lmi(#[from] LmiError),
}
