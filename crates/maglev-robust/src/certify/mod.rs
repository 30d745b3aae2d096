//! Robust stability of a module gain in each of the 16 fault modes.
//!
//! For every mode `L` and the law `U = L(R − αKX)` this reports
//!
//! * (a) the eigenvalue verdict at the nominal point and with seed 001's
//!   `ΔA` ([`maglev_control::linear::mode_table`]);
//! * (b) seed 001's LMI (15) with `D = F = I`, and the reason it fails:
//!   (15) with `D = F = I` demands robustness to every `‖ΔA‖ ≤ 1`, i.e. a
//!   complex stability radius above 1, and the radius of the closed loop is
//!   computed (frequency domain, Hamiltonian-checked); when it is below 1
//!   that settles (15), otherwise the LMI is handed to the solver as posed;
//! * (c) quadratic stability over the gap polytope (vertex linearizations at
//!   `(c1, c2) ∈ {7, 9}²` mm, a common `P`) with the largest decay rate
//!   found — the certificate that decides the verdict. `P` comes from the
//!   method of centers ([`crate::centers`], dense Newton steps, no conic
//!   solver), or, when that finds none, from the SDP bisection; either way
//!   it is re-checked in f64;
//! * (d) the largest `δ` such that `A_cl + δ D E F`, `‖E‖ ≤ 1`, is
//!   quadratically stable, where `ΔA = D F` factors seed 001's `ΔA` (in the
//!   scaled coordinates; so `δ ≥ 1` covers it), by the bounded-real LMI and,
//!   as a cross-check, in the frequency domain. The LMI's point comes from
//!   the stabilizing Riccati solution ([`crate::quadratic::bounded_real`]),
//!   the solver only when that does not re-check.
//!
//! A mode whose mirror image (magnets 1 ↔ 4, 2 ↔ 3) is certified first
//! starts from its twin's `J P J`, re-checked in f64 on its own vertices.
//!
//! Modes that lose both magnets of one end are not handed to the solver:
//! no force can hold that end up, so no equilibrium and no gain exists.
//!
//! [`certify_modes`] runs the stages in that order for each mode, each in
//! its own file: (a) is maglev-control's table, (b) `seed_lmi`, (d)
//! `structured`, (c) `common_lyapunov`; `options` and `report` hold what
//! goes in and what comes out, `closed_loop` the loop being certified.

mod closed_loop;
mod common_lyapunov;
mod modes;
mod options;
mod report;
mod seed_lmi;
mod structured;

pub use closed_loop::Loop;
pub use modes::{certify_all, certify_modes, lost_end, polytope_certificates};
pub use options::{CertifyOptions, PolytopeSolver};
pub use report::{
    Certificate, ModeCertificate, ModuleCertificate, PolytopeOutcome, SeedLmi, StructuredBound,
};
pub use structured::factor;
