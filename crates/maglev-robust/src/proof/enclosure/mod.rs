//! The rigorous enclosure of the post-fault closed loop on a box `B`.
//!
//! The post-fault state is `x = [c1, c2, ċ1, ċ2, i_j (working j), y1, y2,
//! ẏ1, ẏ2]`: the failed magnets' currents are not states; their forces enter
//! as a disturbance `w ≥ 0` ([`crate::proof::transient`]). With the law's
//! `u = u* + K e` (`e = x − x*`, `K = −α K'` on the module states) and the
//! chopper's `v = sat(u)`,
//!
//! `ė = [f(x* + e, v) − f(x*, u*)] + f(x*, u*) + G_w w`.
//!
//! The bracket is a sum, over the working magnets, of the increments of two
//! scalar functions of the model: the force `F_j(i_j, a_j)` and the current
//! rate `g_j(i_j, a_j, ȧ_j, v_j)`. Each increment is taken along a path that
//! changes one variable at a time — the force along `(i*, a*) → (i*, a) →
//! (i, a)`, the rate along `(i*, a*, 0, u*) → v → a → i → ȧ` — and each
//! step is, by the mean-value theorem, a derivative at an intermediate point
//! times that variable's increment (the force's current step in the secant
//! form `G'(ξ)(i + i*) Δi` of `F = G(i²)`). Every intermediate point lies in
//! `B × V` (`V` the voltage range the law can command on `B`, clipped to
//! `±U_dc`), so each coefficient lies in its interval hull over the
//! variables its step still lets vary, computed in outward-rounded interval
//! arithmetic on the real law (saturation, incremental inductance, back-EMF,
//! and the `v − R i` factor of the rate's gap and current steps away from
//! equilibrium). The voltage step's coefficient is `1/L_inc(i*, a*)` itself,
//! so the input matrix carries no uncertainty. Each hull `[θ]` becomes
//! `θ = θ_c + θ_r δ`, `|δ| ≤ 1`: a rank-one term `δ d fᵀ` (norm-bounded, one
//! S-procedure multiplier per `δ`). A polytope of hulls would need
//! `2^{5 n_w}` vertices per saturation vertex; the rank-one LFT needs one
//! multiplier per hull, so it is the description used. The voltage step
//! keeps `Δv_j = sat(u) − u*` as its factor: Hu–Lin puts
//! `Δv_j ∈ co{K_j e, H_j e}`.
//!
//! The car-body and spring rows are linear; the masses' spread scales whole
//! rows (`mobility ∝ 1/M` for a uniform beam, `I ∝ M`), so it enters as a
//! factor of those hulls. Intervals narrower than 1e-9 of their centre stay
//! in the (interval) centre matrix instead of getting a `δ`: the check
//! ([`crate::proof::check`]) proves the LMIs for every matrix in it.
//!
//! The parts, each in its own file: the reduced state and the box
//! (`layout`), the enclosed system it produces (`system`), the model's data
//! as intervals with the force and current-rate increments (`data`), the
//! law (`law`), and [`enclose`] itself, which builds the system from them
//! (`enclose`).

mod data;
mod enclose;
mod law;
mod layout;
mod magnet;
mod system;

pub(crate) use data::Data;
pub use data::{failed_flux, two_c};
pub use enclose::{enclose, Bridges, Voltages};
pub(crate) use law::k_si_exact;
pub use law::{law_voltage, LawData};
pub use layout::{BoxOutside, BoxShape, Centre, Layout, ProofBox, CAR_BOX};
pub(crate) use magnet::MagnetLaw;
pub use system::{izeros, Delta, Factor, IMat, UncertainSystem};
