//! Fault-tolerant state-feedback synthesis for the module (seed 001's
//! design problem, over the gap polytope), and seed 001's weighting.
//!
//! **Free synthesis.** With `Y = K P` (`P` the inverse of a Lyapunov
//! matrix), the closed loops `A_v − α B_v L K` of every vertex `v` and every
//! tolerated switch matrix `L` share the decay rate `λ` when
//! `A_v P + P A_vᵀ − α(B_v L Y + Yᵀ L B_vᵀ) + 2λP ≺ 0`, `P ≽ I`, and
//! `[[κ² I, Y], [Yᵀ, P]] ≽ 0` bounds the gain (`KᵀK ≼ κ² P⁻¹ ≼ κ² I`, so
//! `‖K_s‖₂ ≤ κ` in scaled coordinates). `λ` is maximized by
//! [`search_rate`](crate::quadratic::search_rate); `K = Y P⁻¹`. The
//! module, the gap box and the default tolerated modes are
//! mirror-symmetric (magnets 1 ↔ 4, 2 ↔ 3), so `P` and `Y` are taken
//! mirror-symmetric and one LMI per mirror orbit of
//! `(vertex, mode)` is posed (21 instead of 36, 36 variables instead of 68);
//! the rate is re-checked in f64 on all of them. These SDPs go to the dense
//! interior-point method of [`crate::sdp`] (clarabel on request:
//! [`SynthesisOptions::solver`]).
//!
//! **Weighting.** Seed 001's `k1' = k2' = (2k1 + k2)/3`,
//! `k3' = k4' = (k3 + 2k4)/3` on the gap/velocity columns is linear in `K`
//! but not in `Y`, so weighting a synthesized gain afterwards can break its
//! certificate (here it breaks it in every mode). The weighted form is built
//! in by a P–K iteration in the primal variables: with the Lyapunov
//! matrices `X_L` fixed, `(A_v − αB_vLK)ᵀX_L + X_L(A_v − αB_vLK) + 2λX_L ≺ 0`
//! is jointly linear in a weighted `K` (front row, back row, one current
//! gain per magnet) and `λ`, so one SDP maximizes `λ`; with `K` fixed, the
//! per-mode analysis maximizes each mode's rate over its `X_L`. Each step
//! keeps the previous point feasible, so the worst verified rate never
//! decreases. It starts from seed 001's `K'` (weighted and certified per
//! mode) and uses one `X_L` per mode — the criterion of the certificate —
//! because no weighted gain with one `X` for all modes was found: `K'` has
//! none, and the K step from the free synthesis's `X` is infeasible. A
//! block-diagonal `P = diag(P_m, P_i)` in the `Y` form (which makes the
//! mechanical columns `Y_m P_m⁻¹`) is infeasible for every gain bound.
//!
//! [`design`] runs the stages, each in its own file: the scaled vertex
//! plant and its mirror orbits (`plant`), the free synthesis (`free`), the
//! weighted P–K iteration (`weighted`), and the candidates' certificates
//! and the choice among them (`design`).

mod design;
mod free;
mod options;
mod plant;
mod weighted;

pub use design::{design, worst_rate, Candidate, Design};
pub use free::free_gain;
pub use options::{tolerable_modes, Method, SynthesisOptions};
