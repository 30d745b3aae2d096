//! Seed 000's attraction ellipsoid under output saturation, its grid search
//! over `(kp, kd)`, and the largest invariant ellipsoid by LMI (Hu & Lin).
//!
//! The loop is `ẋ = Ax + B sat(Kx)`, `x = [Δz, Δż, Δi]`, `K = [kp, kd, −kc]`,
//! `|u| ≤ u_m`. Seed 000 solves `(A+BK)ᵀP + P(A+BK) + I = 0`, forms
//! `E = (BK)ᵀP + P(BK)` and, when `λmin(E) < −1`, takes
//! `r = u_m² / ((K P⁻¹ Kᵀ)(1 + 1/λmin(E))²)`: on `{xᵀPx < r}` the saturation
//! factor `μ = u_m/|Kx|` stays above `μ0 = 1 + 1/λmin(E)`, which keeps
//! `V̇ = xᵀ(−I + (μ − 1)E)x` negative. The volume of the ellipsoid is
//! `V_n r^(n/2)/√det P`. The `+ I` makes all of this depend on the units of
//! the state, so it is computed in the coordinates of a [`StateScaling`].
//!
//! Seed 000's sector argument is the special case `H = μ0 K` of Hu & Lin's
//! condition: `{xᵀQ⁻¹x ≤ 1}` is contractively invariant if some `H` has
//! `|Hx| ≤ u_m` on it and both `A + BK` and `A + BH` satisfy the Lyapunov
//! inequality with `Q⁻¹`. With `Z = HQ` (and `Y = KQ` when the gain is
//! designed too) this is an LMI, and `det(Q)^(1/3)` is maximized exactly.
//!
//! The stages, each in its own file: seed 000's closed-form recipe
//! (`seed`), its grid search (`grid`), the Hu–Lin LMI (`invariant`), and
//! [`report()`], which runs them on seed 000's gains and the optima found and
//! notes where the seed's numbers differ.

mod grid;
mod invariant;
mod report;
mod seed;

pub use grid::{grid_search, Grid, GridPoint, GridSearch};
pub use invariant::{invariant_ellipsoid, InvariantEllipsoid};
pub use report::{case, report, Case, Report};
pub use seed::{seed_ellipsoid, unit_ball_volume, SaturatedPlant, SeedEllipsoid};
