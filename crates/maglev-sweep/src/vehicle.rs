//! The coupled vehicle's own linear analysis of a fault case.
//!
//! A vehicle case used to borrow the verdict of a lone module in the mode
//! the fault leaves it, although the vehicle couples its modules through
//! the air springs and one car body: an end that a lone module cannot hold
//! may be held by its neighbours. Here the whole vehicle (car body, every
//! module's beam, every coil current, the controllers) is linearised at its
//! own post-fault levitated equilibrium ([`maglev_sim::linearize`]), with
//! the failed channels carrying no current, and its eigenvalues give the
//! case's linear verdict. The lone module's verdict stays beside it. When
//! the sweep proves, the case's proof is the coupled vehicle's own as well
//! ([`prove`], [`maglev_robust::vehicle`]).

use crate::fault::Fault;
use maglev_control::chopper::FaultKind;
use maglev_robust::proof::Verdict;
use maglev_robust::vehicle::{prove_lost, prove_vehicle, VehicleCase};
use maglev_sim::linearize::{LinearizeError, MagnetId, State, VehicleModel};
use maglev_sim::Setup;
use serde::{Deserialize, Serialize};

/// The vehicle's own eigenvalue verdict of a case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VehicleLinear {
    /// Every eigenvalue at the post-fault equilibrium lies in the open left
    /// half-plane; `false` also when no levitated equilibrium was found.
    pub stable: bool,
    /// The spectral abscissa (1/s); `None` when no levitated equilibrium
    /// was found.
    pub max_re: Option<f64>,
}

/// The channels (carrier, 0-based magnet) that `fault` leaves without
/// current, on a vehicle of more than one module and for a kind that ends
/// in no current; `None` otherwise (a lone module has its own analyses, and
/// the other kinds do not move the equilibrium).
pub fn open_magnets(setup: &Setup, fault: &Fault) -> Option<Vec<MagnetId>> {
    if setup.vehicle.carriers.len() < 2 || !fault.kind().disables_actuator() {
        return None;
    }
    let open = fault
        .channels()
        .into_iter()
        .map(|(carrier, magnet)| MagnetId {
            carrier,
            magnet: magnet - 1,
        })
        .collect();
    Some(open)
}

/// The vehicle's verdict of `fault`, when [`open_magnets`] applies and the
/// vehicle's law can be linearised.
///
/// ```no_run
/// # fn demo(setup: &maglev_sim::Setup) {
/// use maglev_control::chopper::FaultKind;
/// use maglev_sweep::{vehicle, Fault};
/// let fault = Fault::Channel { module: 2, magnet: 1, kind: FaultKind::MagnetOpen };
/// let v = vehicle::analyse(setup, &fault).expect("a vehicle case");
/// assert!(v.stable); // the vehicle holds any single coil break
/// # }
/// ```
pub fn analyse(setup: &Setup, fault: &Fault) -> Option<VehicleLinear> {
    let open = open_magnets(setup, fault)?;
    let abscissa = VehicleModel::new(setup, &open).and_then(|m| m.spectral_abscissa());
    match abscissa {
        Ok(max_re) => Some(VehicleLinear {
            stable: max_re < 0.0,
            max_re: Some(max_re),
        }),
        Err(LinearizeError::NoEquilibrium(_)) => Some(VehicleLinear {
            stable: false,
            max_re: None,
        }),
        // A law the linearisation does not model: no vehicle verdict.
        Err(_) => None,
    }
}

/// The coupled vehicle's proof of `fault`, when [`open_magnets`] applies:
/// proven lost when no levitated equilibrium exists (at rest every failed
/// channel carries no current, whatever the kind), proven levitated when a
/// certified set of the post-fault vehicle holds the healthy equilibrium
/// with the failed coils' lift gone (a coil break's transient; the other
/// kinds' decaying currents are not in the proof). A shorted switch is
/// proven on the healthy vehicle with those bridges one-way
/// ([`prove_one_way`]); other kinds get no proof (`None`).
pub fn prove(setup: &Setup, fault: &Fault) -> Option<Verdict> {
    if fault.kind() == FaultKind::SwitchShort && setup.vehicle.carriers.len() > 1 {
        return prove_one_way(setup, fault);
    }
    let open = open_magnets(setup, fault)?;
    let post = VehicleModel::new(setup, &open).ok()?;
    let lp = post.coupled_loop();
    let ids = post.magnet_ids();
    if let Some(no) = prove_lost(&lp) {
        let reason = no.describe(|m| post.magnet_name(&ids[m]));
        return Some(Verdict::ProvenLost { reason });
    }
    let not_proven = |reason: String| Some(Verdict::NotProven { reason });
    if fault.kind() != FaultKind::MagnetOpen {
        return not_proven(format!(
            "the {} transient (a current that decays rather than vanishes) is not in the coupled vehicle's proof",
            fault.kind().name()
        ));
    }
    let equilibrium = match post.equilibrium() {
        Ok(e) => e,
        Err(e) => {
            return not_proven(format!(
                "no levitated equilibrium was found ({e}), nor proven absent"
            ))
        }
    };
    let healthy = VehicleModel::new(setup, &[]).ok()?;
    let before = match healthy.equilibrium() {
        Ok(e) => e,
        Err(e) => {
            return not_proven(format!(
                "the healthy vehicle has no levitated equilibrium ({e})"
            ))
        }
    };
    let fault_state = restrict(&healthy, before.state.as_slice(), post.states())?;
    let names: Vec<String> = ids.iter().map(|m| post.magnet_name(m)).collect();
    let case = VehicleCase {
        lp: &lp,
        equilibrium: equilibrium.state.as_slice(),
        fault_state: &fault_state,
        names: &names,
    };
    Some(prove_vehicle(&case).verdict)
}

/// A shorted switch leaves its coil controlled, by a bridge that can no
/// longer reverse (`0..+U_dc`): where the law holds the healthy equilibrium
/// with a positive voltage on those coils, the fault moves nothing. The
/// state at the fault is that equilibrium, and the proof is the healthy
/// vehicle's with those bridges one-way (the clamp's lower end at 0 V).
fn prove_one_way(setup: &Setup, fault: &Fault) -> Option<Verdict> {
    let model = VehicleModel::new(setup, &[]).ok()?;
    let mut lp = model.coupled_loop();
    let ids = model.magnet_ids();
    for (carrier, magnet) in fault.channels() {
        let id = MagnetId {
            carrier,
            magnet: magnet - 1,
        };
        let m = ids.iter().position(|x| *x == id)?;
        lp.magnets[m].drive.as_mut()?.min_voltage = 0.0;
    }
    let equilibrium = match model.equilibrium() {
        Ok(e) => e,
        Err(e) => {
            return Some(Verdict::NotProven {
                reason: format!("the healthy vehicle has no levitated equilibrium ({e})"),
            })
        }
    };
    let names: Vec<String> = ids.iter().map(|m| model.magnet_name(m)).collect();
    let at_rest = equilibrium.state.as_slice();
    let case = VehicleCase {
        lp: &lp,
        equilibrium: at_rest,
        fault_state: at_rest,
        names: &names,
    };
    Some(prove_vehicle(&case).verdict)
}

/// The entries of the healthy vehicle's state `x` that the post-fault state
/// `to` keeps (the broken coils' currents are gone).
fn restrict(healthy: &VehicleModel, x: &[f64], to: &[State]) -> Option<Vec<f64>> {
    to.iter()
        .map(|s| healthy.states().iter().position(|h| h == s).map(|k| x[k]))
        .collect()
}
