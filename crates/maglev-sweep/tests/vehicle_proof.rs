//! The coupled vehicle's proofs (`maglev_robust::vehicle`, posed by
//! `maglev_sweep::vehicle::prove`): the verdicts they must reach, and the
//! certificates they must refuse.

use maglev_control::chopper::FaultKind;
use maglev_model::ModuleParams;
use maglev_robust::proof::Verdict;
use maglev_robust::vehicle::{prove_vehicle, VehicleCase, VehicleProof};
use maglev_sim::linearize::{State, VehicleModel};
use maglev_sim::Setup;
use maglev_sweep::{vehicle, Fault};

fn train() -> Setup {
    Setup::train(&ModuleParams::cms3())
}

fn pair(module: usize, magnet: usize, other_module: usize, other_magnet: usize) -> Fault {
    Fault::Pair {
        module,
        magnet,
        other_module,
        other_magnet,
        kind: FaultKind::MagnetOpen,
    }
}

/// The healthy vehicle's proof from `fault_state` (`None`: its equilibrium)
/// with its data changed by `tamper`.
fn healthy_proof(
    shift: impl Fn(&mut [f64], &[State]),
    tamper: impl Fn(&mut maglev_model::coupled::CoupledLoop),
) -> VehicleProof {
    let model = VehicleModel::new(&train(), &[]).unwrap();
    let eq = model.equilibrium().unwrap();
    let mut lp = model.coupled_loop();
    tamper(&mut lp);
    let mut at_fault = eq.state.as_slice().to_vec();
    shift(&mut at_fault, model.states());
    let names: Vec<String> = model
        .magnet_ids()
        .iter()
        .map(|m| model.magnet_name(m))
        .collect();
    prove_vehicle(&VehicleCase {
        lp: &lp,
        equilibrium: eq.state.as_slice(),
        fault_state: &at_fault,
        names: &names,
    })
}

/// Without a fault the state at the "fault" is the equilibrium itself, so
/// the check only has to hold the residual of Newton's equilibrium: a set
/// of any size certified around it proves the vehicle levitated.
#[test]
fn the_healthy_vehicle_is_proven_levitated() {
    let proof = healthy_proof(|_, _| {}, |_| {});
    assert!(proof.verdict.is_levitated(), "{:?}", proof.verdict);
    assert!(proof.decay_rate.is_some_and(|l| l > 0.0));
}

/// A perturbed case must be refused: the check re-derives everything from
/// the data and the states it is given.
#[test]
fn perturbed_certificates_are_refused() {
    // A carrier 2 mm below its equilibrium at the "fault": far outside any
    // set the check can certify (the set that holds it leaves the region
    // where the gap and current bounds hold).
    let dropped = healthy_proof(
        |x, states| {
            let heave = states
                .iter()
                .position(|s| matches!(s, State::Position(d) if d.axis == maglev_sim::linearize::Axis::Heave))
                .unwrap();
            x[heave] -= 2e-3;
        },
        |_| {},
    );
    assert!(
        matches!(dropped.verdict, Verdict::NotProven { .. }),
        "{:?}",
        dropped.verdict
    );
    assert!(dropped.outside_by.is_some_and(|f| f > 1.0));
    // A law with the sign of one magnet's gap gains flipped: the
    // linearisation is unstable, so no Lyapunov matrix exists.
    let unstable = healthy_proof(
        |_, _| {},
        |lp| {
            let n = lp.n_dof;
            let drive = lp.magnets[0].drive.as_mut().unwrap();
            for k in 0..2 * n {
                drive.gains[k] = -drive.gains[k];
            }
        },
    );
    assert!(
        matches!(unstable.verdict, Verdict::NotProven { .. }),
        "{:?}",
        unstable.verdict
    );
    // Gravity 1 % stronger than the equilibrium was found for: its residual
    // (0.1 m/s² on every body) drifts the state out of every set.
    let heavier = healthy_proof(|_, _| {}, |lp| lp.gravity *= 1.01);
    assert!(
        matches!(heavier.verdict, Verdict::NotProven { .. }),
        "{:?}",
        heavier.verdict
    );
}

/// Both magnets of one end of a carrier broken: the other end's magnets can
/// only tip that end down, so no levitated equilibrium exists (the
/// simulation lands that carrier on its skids). A break at each end, or on
/// two carriers, leaves every end with lift: not proven lost.
#[test]
fn a_carrier_end_without_lift_is_proven_lost() {
    let setup = train();
    for (module, a, b) in [(0, 1, 2), (2, 1, 2), (2, 3, 4), (9, 3, 4)] {
        let v = vehicle::prove(&setup, &pair(module, a, module, b)).unwrap();
        assert!(v.is_lost(), "module {module} magnets {a},{b}: {v:?}");
        assert!(
            v.reason().contains("no levitated equilibrium"),
            "{}",
            v.reason()
        );
    }
    for f in [pair(2, 1, 2, 3), pair(2, 1, 4, 1), pair(0, 2, 1, 2)] {
        let v = vehicle::prove(&setup, &f).unwrap();
        assert!(!v.is_lost(), "{f:?}: {v:?}");
    }
}

/// A single coil break: the post-fault equilibrium exists and is stable,
/// but the jump of the working currents at the fault lies far outside any
/// set this certificate proves, so the honest answer is not proven, with
/// the factor.
#[test]
fn a_single_coil_break_is_not_proven_and_says_by_how_much() {
    let fault = Fault::Channel {
        module: 2,
        magnet: 1,
        kind: FaultKind::MagnetOpen,
    };
    let v = vehicle::prove(&train(), &fault).unwrap();
    assert!(matches!(v, Verdict::NotProven { .. }), "{v:?}");
    assert!(v.reason().contains("by a factor"), "{}", v.reason());
}

/// A shorted switch leaves its coil controlled by a bridge that can no
/// longer reverse (`0..+U_dc`); the law holds the healthy equilibrium with
/// about 13 V on every coil, so nothing moves at the fault: one channel, or
/// both magnets of one carrier end (which a coil break would bring down),
/// is proven levitated by the healthy vehicle's certificate with those
/// bridges one-way.
#[test]
fn shorted_switches_are_proven_levitated() {
    let setup = train();
    let single = Fault::Channel {
        module: 3,
        magnet: 2,
        kind: FaultKind::SwitchShort,
    };
    let end = Fault::Pair {
        module: 0,
        magnet: 1,
        other_module: 0,
        other_magnet: 2,
        kind: FaultKind::SwitchShort,
    };
    for fault in [single, end] {
        let v = vehicle::prove(&setup, &fault).unwrap();
        assert!(v.is_levitated(), "{fault:?}: {v:?}");
    }
}
