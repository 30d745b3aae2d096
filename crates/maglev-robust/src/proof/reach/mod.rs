//! Validated integration of the fault transient: a rigorous enclosure of
//! every trajectory of the post-fault loop from the state at the fault
//! instant, until it enters a certified ellipsoid (proven levitated), every
//! trajectory strikes the rail or lands (proven lost), or it proves neither.
//!
//! A certificate alone needs the fault-instant state inside its ellipsoid,
//! and the ellipsoid inside a box on which the loop's enclosure is tight
//! enough for one quadratic Lyapunov function: after a coil break the state
//! lies outside every such set by a factor of 3 to 13. The transient,
//! however, is one trajectory (or a thin bundle, the Krawczyk box of the
//! pre-fault state), and it can be enclosed directly:
//!
//! * **Step**: with a-priori boxes from Picard's test `X + [0, h] f(B) ⊆ B`,
//!   `B ⊇ x([t, t+h])` of the whole set and `B_c` of the centre's own
//!   trajectory, the centre `x̂` of the set moves by
//!   `x̂ + h f₀(x̂) + (h²/2) J(B_c) f(B_c) + h G_w [0, W]` (`f₀` the field
//!   without the failed lift input `w ∈ [0, W]`, `J` its interval Jacobian,
//!   [`crate::proof::field`]), and the rest of the set by the flow's
//!   derivative `V(h)`, enclosed by Picard's series of `V' = J V` over `B`
//!   to sixth order with its remainder: `x(t+h) ∈ Φ_h(x̂) + V (X − x̂)`.
//!   (The centre's box keeps the remainder as thin as the step: with `B`
//!   it adds about `(h²/2)|J|² width(X)` a step, which made the set grow
//!   at ~70/s where the flow contracts.)
//! * **Wrapping** (Lohner's QR method): the set is `x̂ + A r` with `r` an
//!   interval vector and `A` an orthogonal basis that follows the flow, so
//!   a bundle that rotates and shears is not re-boxed at every step; the
//!   new `r` is formed with a verified inverse of the new `A`, and the
//!   `n³` products use floating-point matrix products with a derived
//!   rounding bound (`MidRad`).
//! * **Coordinates**: the states are scaled by the exact powers of two that
//!   balance the loop's Jacobian at the fault (`scales`): without that,
//!   the loop's 10⁶ V/m from gap to coil voltage makes it so far from
//!   normal that the boxes inflate at ~10²/s where the flow contracts.
//! * **Steps** are controlled by the remainder's width: an absolute rate
//!   per second, or a small share of the set's width where the field has a
//!   kink (the voltage limit) inside the step. An integration that breaks
//!   down before the horizon (its set too wide, or out of the domain) is
//!   run again with the tighter rates of [`ReachOptions::refinements`]:
//!   after a double coil break the working voltages swing through ±U_dc
//!   for ~90 ms and amplify whatever width the remainder injects ~e¹².
//! * **Entry** is asked of the set as it is carried, the parallelotope
//!   `x̂ + A r` ([`crate::proof::check::Parallelotope`]), as well as of its
//!   box: a certified ellipsoid may be thin along a direction in which the
//!   set is thin but its box is not (the car's antisymmetric motion after a
//!   symmetric double failure).
//! * **The failed lift**: under gate-drive loss the de-exciting coil is a
//!   state of the field, its current driven at `−U_dc` by the model's own
//!   coil law, and its lift the force law's, as long as its current is
//!   positive on every a-priori box (the diodes conduct); otherwise the
//!   failed coil's flux linkage `ψ` bounds the lift (`F = ψ²/(4C)`,
//!   [`crate::proof::transient`]) as an input in `[0, ψ²/(4C)]`, and is
//!   tracked as an upper bound: 0 after a coil break,
//!   `ψ − U_dc h` per step under gate-drive loss once the coil's state is
//!   dropped (before a step on which its current may reach zero: from the
//!   bound of `ψ(i, a)` over the set), `ψ / (1 + R a_min h / (2C))`
//!   freewheeling with `a_min` the failed magnet's smallest (floored) gap
//!   on the step's a-priori box. (As an input from the fault on, the
//!   de-exciting lift was any value between zero and ~10 kN, which widened
//!   the set beyond the domain within 3 ms.)
//! * **Domain**: the field is the real loop only while the diodes do not
//!   block (working currents positive), the trip does not fire (below the
//!   trip current) and nothing touches the skids or the rail. Every a-priori
//!   box is checked against the first three; the rail is the fourth:
//!   an enclosure that has touched it proves levitation no more, and one whose
//!   whole set lies beyond it at some instant proves that every trajectory
//!   struck the rail by then. (A landing is never decided here: the skids
//!   would have to be in the field. The moment argument proves those.)
//!
//! [`reach`] runs the loop (`integrate`): the domain and entry checks, the
//! step control and the failed lift's bound around each Lohner step
//! (`step`), whose matrix products are bounded in `midrad`; `options` and
//! `report` hold what goes in and what comes out.

mod integrate;
mod midrad;
mod options;
mod report;
mod step;

pub(crate) use integrate::{reach, Probe};
pub use options::ReachOptions;
pub use report::{ReachEnd, ReachReport};

use super::interval::Interval;

fn pt(x: f64) -> Interval {
    Interval::point(x)
}
