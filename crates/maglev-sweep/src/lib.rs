//! maglev-sweep: fault sweeps of a base scenario.
//!
//! A sweep runs in these stages, each in its own module:
//!
//! 1. [`spec`]: which faults it sweeps. A [`SweepRequest`] gets the
//!    scenario's defaults (the 16 modes of a lone module; every single
//!    magnet and chopper fault of a vehicle) and becomes a [`SweepSpec`].
//! 2. [`mod@cases`]: the spec expands to numbered [`Case`]s (each fault,
//!    [`fault`], under each DC-link voltage and Monte Carlo sample), which
//!    [`names`] labels and slugs.
//! 3. [`shard`]: a batch task runs the cases of its [`Shard`] only;
//!    [`mod@fingerprint`] names the sweep its shards share.
//! 4. [`analyses`]: the eigenvalues and certificates of the base gain in
//!    every mode, once, and the proofs of the mode cases when asked for.
//! 5. [`run`]: each case is simulated on the rapier model ([`run_case`], in
//!    parallel by [`run_cases`], with [`Hooks`] for progress and per-case
//!    trace recorders): its setup ([`case_setup`]), perturbed for its sample
//!    ([`monte_carlo`]), watched by a [`CaseWatch`] ([`watch`]), with the
//!    coupled vehicle's own eigenvalues and, when proving, its own proof
//!    ([`vehicle`]), and the place of a
//!    double failure ([`place`]); the analyses and the simulation are
//!    compared by [`agreement()`] ([`mod@agreement`]). [`progress`] logs it
//!    on a scheduler.
//! 6. [`report`]: the results become a [`SweepReport`]; [`merge()`] joins
//!    the shards' (and names the shards a resubmission must rerun), and
//!    [`summary`] and [`pairs`] sum them up for a reader.
//!
//! Results depend only on the case, never on the thread or the shard that
//! ran it, so a sharded sweep merged is the unsharded sweep, byte for byte.
//!
//! ```no_run
//! use maglev_sweep::{cases, run_cases, Analyses, Hooks, Spread, SweepSpec};
//! use maglev_control::{chopper::FaultKind, FaultMode};
//! use maglev_sim::{setup::Setup, vehicle::CarModel};
//! let base = Setup::module(&maglev_model::ModuleParams::cms3(), CarModel::Body);
//! let spec = SweepSpec::modes_of(0, FaultKind::SwitchOpen, maglev_model::Time::from_s(0.1));
//! let all = cases(&spec, 1, 4);
//! let analyses = Analyses::of(&base).unwrap();
//! let results = run_cases(&base, &all, &spec, analyses.as_ref(), &Hooks::default()).unwrap();
//! assert_eq!(results.iter().filter(|r| r.agree).count(), 16);
//! ```

pub mod agreement;
pub mod analyses;
pub mod cases;
pub mod fault;
pub mod fingerprint;
pub mod merge;
pub mod monte_carlo;
pub mod names;
pub mod pairs;
pub mod place;
pub mod progress;
pub mod report;
pub mod run;
pub mod shard;
pub mod spec;
pub mod summary;
pub mod vehicle;
pub mod watch;

pub use agreement::{agreement, SimOutcome};
pub use analyses::{module_loop, Analyses, Proving, SweptViews};
pub use cases::{case_setup, cases, cases_on, Case};
pub use fault::Fault;
pub use fingerprint::{fingerprint, fingerprint_of, sweep_fingerprint};
pub use merge::{merge, MergeError};
pub use monte_carlo::{perturb, realized_spread, sample_factors};
pub use names::{case_slug, channel_names, label, mode_slug, module_name, slug};
pub use report::{finished_report, CaseResult, ShardRun, SweepReport};
pub use run::{run_case, run_cases, CaseError, Hooks, RecorderFor, SweepError};
pub use shard::{owned_cases, Shard};
pub use spec::{SpecError, Spread, SweepRequest, SweepSpec, CHOPPER_KINDS};
pub use watch::{CaseWatch, SETTLE_BAND};
