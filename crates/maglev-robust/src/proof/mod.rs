//! Proofs about the nonlinear, voltage-limited module after a fault.
//!
//! [`prove`] answers, for one fault mode, fault kind and DC-link voltage,
//! one of three [`Verdict`]s about the 12-state module (beam, four coils,
//! car body on its air springs) under seed 001's weighted law and the
//! averaged chopper `v = clamp(u, ±U_dc)` (`0..+U_dc` for a bridge with a
//! shorted switch, [`enclosure::Bridges`]):
//!
//! * **proven lost** — every working magnet lies on one side of the centre
//!   of mass, so no force and pitch balance exists and the first moment of
//!   beam and car runs away ([`equilibrium::moment_argument`]);
//! * **proven levitated** — a certificate `(B, Q, Z, μ, λ)` that the checker
//!   ([`check`]) verifies rigorously: the ellipsoid `{eᵀQ⁻¹e ≤ 1}` around
//!   the post-fault equilibrium lies in the box `B` and in the linear region
//!   of the Hu–Lin auxiliary gain `H = Z Q⁻¹`, `V = eᵀQ⁻¹e` decreases at
//!   rate `2λ` for every vector field in the interval enclosure of the real
//!   loop on `B` ([`enclosure`]: saturating force law, incremental
//!   inductance, back-EMF, `v ∈ [−U_dc, U_dc]`), and the fault transient
//!   (the state at the fault instant, the failed coils' decaying lift, the
//!   equilibrium's residual) keeps `√V` below 1 ([`transient`]);
//! * **not proven** — with the reason (e.g. the factor by which the state at
//!   the fault lies outside the best certified set).
//!
//! The LMIs are posed on the crate's LMI layer ([`crate::lmi`], clarabel or
//! the dense backend) in scaled coordinates (mm, mm/s, A); the solver only
//! proposes: the check forms every matrix in outward-rounded interval
//! arithmetic and proves definiteness by a floating-point Cholesky with
//! Rump's shift ([`spd`]).
//!
//! ```
//! use maglev_control::{seed001, FaultMode};
//! use maglev_model::{module::ModuleModel, ModuleParams};
//! use maglev_control::chopper::FaultKind;
//! use maglev_robust::proof::{prove, ProofCase, ProofOptions};
//! let model = ModuleModel::new(&ModuleParams::cms3());
//! let case = ProofCase {
//!     mode: FaultMode::new(3).unwrap(),
//!     kind: FaultKind::MagnetOpen,
//!     dc_voltage: maglev_model::Voltage::from_v(330.0),
//! };
//! let report = prove(&model, &seed001::k_prime(), seed001::ALPHA, &case, &ProofOptions::default()).unwrap();
//! // Magnets 1 and 2 lost: the front end has no lift.
//! assert!(report.verdict.is_lost());
//! ```
//!
//! [`prove`] runs the stages, each in its own file: the case is posed
//! (`pose`: the moment argument, the pre-fault enclosure, the post-fault
//! equilibrium), the loop enclosed on a box ([`enclosure`]), an LMI solved
//! for a certificate ([`lmi`]) and checked rigorously ([`check`]), and,
//! when no certified set holds the state at the fault, the transient
//! integrated into one (`entry`, [`reach`]). A solve whose certificate the
//! check provably rejects, once a reason and a check are kept, is skipped
//! ([`unstable`]). `case`, `options` and `report` hold what goes in and
//! what comes out.

mod case;
pub mod check;
pub mod enclosure;
mod entry;
pub mod equilibrium;
pub(crate) mod field;
pub mod interval;
pub mod lmi;
mod options;
mod pose;
pub mod prefault;
mod prove;
pub mod reach;
mod report;
pub mod spd;
pub mod synthesis;
pub mod transient;
pub mod unstable;
pub mod verdict;

pub use case::{ProofCase, Spread, PROVABLE_KINDS};
pub use check::{Certificate, CheckReport};
pub use enclosure::{BoxShape, ProofBox};
pub use options::ProofOptions;
pub use prove::{prove, prove_all};
pub use report::{ProofError, ProofReport};
pub use verdict::Verdict;
