//! Proofs about the coupled vehicle after a fault: the whole vehicle (car
//! body, every carrier, every coil current, every law) as one nonlinear,
//! voltage-limited system ([`maglev_model::coupled::CoupledLoop`]).
//!
//! A lone module's proof ([`crate::proof`]) poses its LMIs on a
//! norm-bounded enclosure with one Hu–Lin vertex per saturating chopper;
//! the vehicle has ~90 states and 40 choppers, so that SDP (a 2⁴⁰-vertex
//! family, or one ~250-wide block) is out of reach of an interior-point
//! method. The vehicle's certificate is therefore structured the other way
//! round: the Lyapunov matrix is not searched for but computed, from the
//! linearisation at the post-fault equilibrium (`(J + λI)Q + Q(J + λI)ᵀ =
//! −I` in mm, mm/s and A, solved by [`crate::lyapunov::lyapunov_doubling`]
//! in milliseconds), and everything the proof rests on is then checked
//! rigorously, as the module's check does:
//!
//! * the box around the equilibrium that holds the ellipsoid
//!   `{eᵀQ⁻¹e ≤ 1}` keeps every gap between the force law's floor and the
//!   skids, every current between zero and the trip, and the current
//!   limit inactive ([`field`]);
//! * on that box the interval Jacobian `[J]` of the nonlinear field
//!   (saturating force law, incremental inductance, back-EMF, the voltage
//!   clamp's slope in `[0, 1]`, so saturation is inside the enclosure)
//!   satisfies `[J]Q + Q[J]ᵀ + 2λQ ≺ 0`, proven by the floating-point
//!   Cholesky with Rump's shift ([`crate::proof::spd`]): by the mean-value
//!   form, `V = eᵀQ⁻¹e` falls at rate `2λ` up to the residual of the
//!   equilibrium Newton found;
//! * the state at the fault (the healthy equilibrium, the broken coils'
//!   lift gone at once) and the residual's drift give
//!   `√V ≤ max(β0, β_r/λ) < 1` ([`crate::proof::check::level`]).
//!
//! Then the vehicle stays levitated for all time on level track. The other
//! verdict, proven lost, is the proof that no levitated equilibrium exists
//! ([`prove_lost`]): a point of a carrier that its working magnets can only
//! tip down, over every position the gaps allow. When the
//! fault's set fails, the largest certified set (shrinking by decades) says
//! by how much the state at the fault lies outside it.

mod field;
mod lost;
mod prove;

pub use lost::{prove_lost, NoBalance};
pub use prove::{prove_vehicle, VehicleCase, VehicleProof};
