//! What a sweep reports: a [`CaseResult`] per case, and the [`SweepReport`]
//! a sweep or one shard of it writes (`maglev merge` joins the shards'
//! with `merge::merge`).

use crate::agreement::SimOutcome;
use crate::cases::Case;
use crate::place::PairPlace;
use crate::shard::Shard;
use crate::vehicle::VehicleLinear;
use maglev_model::units::{Current, Time, Voltage};
use serde::{Deserialize, Serialize};

/// Everything a sweep reports about one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    #[serde(flatten)]
    pub case: Case,
    pub label: String,
    /// Where the two channels of a double failure sit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub place: Option<PairPlace>,
    /// The DC-link voltage the case ran at.
    pub dc_voltage: Voltage,
    /// Eigenvalue verdict of the lone module(s) in the mode(s) the fault
    /// leaves (`None`: not an actuator-loss fault).
    pub linear_stable: Option<bool>,
    /// The coupled vehicle's own eigenvalue verdict at its post-fault
    /// equilibrium ([`crate::vehicle`]; vehicle cases of actuator-loss kinds). When
    /// present it is the linear verdict the agreement rule uses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<VehicleLinear>,
    /// Spectral abscissa of the nominal closed loop of the mode (1/s).
    pub max_re: Option<f64>,
    /// Quadratic stability over the 7..9 mm polytope, verified.
    pub certified: Option<bool>,
    pub certificate_margin: Option<f64>,
    /// Decay rate the certificate proves (1/s).
    pub decay_rate: Option<f64>,
    /// The proof about the nonlinear, voltage-limited module after the
    /// fault (`levitated`, `lost` or `not proven`), when the sweep proves;
    /// for a vehicle case, about the coupled vehicle ([`crate::vehicle::prove`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proof: Option<String>,
    /// Why, in words.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proof_reason: Option<String>,
    pub outcome: SimOutcome,
    /// Largest |gap − nominal| over all magnets after the fault (mm).
    pub max_gap_deviation_mm: f64,
    pub max_current: Current,
    pub max_voltage: Voltage,
    /// Time from the fault until every gap stays within [`SETTLE_BAND`](crate::SETTLE_BAND) of
    /// its final value, for a levitated case.
    pub settle_time: Option<Time>,
    /// Time from the fault to the first skid or rail contact.
    pub contact_time: Option<Time>,
    /// The analyses and the simulation agree (see [`agreement`](crate::agreement())).
    pub agree: bool,
    /// Why they do not, when they do not.
    pub disagreement: Option<String>,
}

/// What a sweep (or one shard of it) writes; `maglev merge` joins shards.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepReport {
    pub scenario: String,
    /// Hash of the scenario text and the sweep options: shards of one sweep
    /// share it, and merge refuses to join different sweeps.
    pub fingerprint: String,
    /// Cases of the whole sweep (all shards).
    pub total_cases: usize,
    /// `None` for a whole sweep.
    pub shard: Option<Shard>,
    /// Where and how long a shard ran; absent from whole and merged
    /// reports (which therefore equal each other byte for byte).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run: Option<ShardRun>,
    pub cases: Vec<CaseResult>,
}

impl SweepReport {
    /// The report of the cases of `shard` (`None`: the whole sweep) of the
    /// sweep `fingerprint` of `total_cases` cases. Only a shard's report
    /// says where and how long it ran, so that the shards merged equal the
    /// whole sweep byte for byte.
    pub fn new(
        scenario: String,
        fingerprint: String,
        total_cases: usize,
        shard: Option<(Shard, ShardRun)>,
        cases: Vec<CaseResult>,
    ) -> Self {
        let (shard, run) = shard.unzip();
        Self {
            scenario,
            fingerprint,
            total_cases,
            shard,
            run,
            cases,
        }
    }

    pub fn disagreements(&self) -> impl Iterator<Item = &CaseResult> {
        self.cases.iter().filter(|c| !c.agree)
    }

    /// Whether this is the finished result of `shard` (`None`: the whole
    /// sweep) of the sweep `fingerprint`: what a resubmitted batch task may
    /// skip. A report is written whole or not at all, so one that parses
    /// and carries both is complete.
    pub fn completes(&self, fingerprint: &str, shard: Option<Shard>) -> bool {
        self.fingerprint == fingerprint && self.shard == shard
    }
}

/// The report at `path` when it [completes](SweepReport::completes) `shard`
/// of the sweep `fingerprint`; `None` when the file is absent, unreadable,
/// not a report, or of another sweep or shard (then it is to be redone).
pub fn finished_report(
    path: &std::path::Path,
    fingerprint: &str,
    shard: Option<Shard>,
) -> Option<SweepReport> {
    let text = std::fs::read_to_string(path).ok()?;
    let report: SweepReport = serde_json::from_str(&text).ok()?;
    report.completes(fingerprint, shard).then_some(report)
}

/// Where and how long one shard ran. Only shard reports carry it: the
/// merged report leaves it out, so it equals the unsharded report byte for
/// byte.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardRun {
    /// The machine's host name (empty when it could not be read).
    pub host: String,
    /// Worker threads the shard ran on.
    pub threads: usize,
    /// Wall time of the cases, seconds (proofs included).
    pub elapsed_s: f64,
}

impl ShardRun {
    /// A shard that ran here on `threads` threads for `elapsed`.
    pub fn here(threads: usize, elapsed: std::time::Duration) -> Self {
        Self {
            host: host_name(),
            threads,
            elapsed_s: elapsed.as_secs_f64(),
        }
    }
}

/// The host name, from the kernel (Linux) or `$HOSTNAME`; empty if neither.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_owned())
        .unwrap_or_default()
}
