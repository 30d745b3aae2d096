//! The coupled vehicle's linearisation: its Jacobian against central
//! differences of its right-hand side, its equilibria against where the
//! simulation settles, and the eigenvalue verdict of every single coil
//! break against the simulated sweep.

mod common;

use maglev_control::chopper::FaultKind;
use maglev_model::rng::SplitMix64;
use maglev_model::ModuleParams;
use maglev_sim::fault::ScheduledFault;
use maglev_sim::linearize::{MagnetId, State, VehicleModel};
use maglev_sim::Setup;
use nalgebra::{DMatrix, DVector};

fn train() -> Setup {
    Setup::train(&ModuleParams::cms3())
}

fn magnet(carrier: usize, magnet: usize) -> MagnetId {
    MagnetId { carrier, magnet }
}

/// A typical excursion of each state: 1 mm of heave, 1 mrad of rotation,
/// 10 mm/s and 10 mrad/s of their rates, 1 A of current.
fn typical(model: &VehicleModel) -> DVector<f64> {
    let s = model.states();
    DVector::from_iterator(
        s.len(),
        s.iter().map(|s| match s {
            State::Position(_) => 1e-3,
            State::Velocity(_) => 1e-2,
            State::Current(_) => 1.0,
        }),
    )
}

/// Central differences of the right-hand side at `x`, each state stepped
/// by `1e-4` of its typical excursion.
fn central_differences(model: &VehicleModel, x: &DVector<f64>) -> DMatrix<f64> {
    let s = typical(model);
    let n = x.len();
    let mut j = DMatrix::zeros(n, n);
    for k in 0..n {
        let h = 1e-4 * s[k];
        let (mut up, mut down) = (x.clone(), x.clone());
        up[k] += h;
        down[k] -= h;
        j.set_column(
            k,
            &((model.derivative(&up) - model.derivative(&down)) / (2.0 * h)),
        );
    }
    j
}

/// The largest difference of each row of `a` and `b`, over the row's own
/// scale `max_k |a_rk| s_k` (its response to a typical excursion of the
/// state that moves it most).
fn row_errors(model: &VehicleModel, a: &DMatrix<f64>, b: &DMatrix<f64>) -> Vec<f64> {
    let s = typical(model);
    (0..a.nrows())
        .map(|r| {
            let scale = (0..a.ncols())
                .map(|k| (a[(r, k)] * s[k]).abs())
                .fold(0.0, f64::max);
            let err = (0..a.ncols())
                .map(|k| ((a[(r, k)] - b[(r, k)]) * s[k]).abs())
                .fold(0.0, f64::max);
            if scale > 0.0 {
                err / scale
            } else {
                err
            }
        })
        .collect()
}

/// The equilibrium moved by a pseudo-random fraction (±½) of each state's
/// typical excursion: every force, current and gain term away from
/// balance, but no magnet near the rail, the skids or the force floor.
fn perturbed(model: &VehicleModel, x: &DVector<f64>) -> DVector<f64> {
    let s = typical(model);
    let mut rng = SplitMix64::new(14);
    DVector::from_fn(x.len(), |k, _| x[k] + (rng.uniform() - 0.5) * s[k])
}

/// The assembled Jacobian (force law `k_i`, `k_z`; the circuit's
/// inductance, back-EMF and their slopes; spring rates; the weighted law's
/// gains) is the derivative of the right-hand side built from the
/// simulation's functions, row by row, at the healthy equilibrium, at a
/// coil break's, and at a perturbed state away from balance (where the
/// circuit's `N/L` term and the inductance's slope count).
///
/// Tolerance 1e-6 of each row's scale: the central difference's truncation
/// is `(h/8 mm)² ≈ 2e-10` at steps of 1e-4 of a millimetre-sized excursion
/// (the force law's curvature scale is the gap), its round-off
/// `ε |f| / h` is below 1e-9 of the row scales here; 1e-6 leaves a margin
/// for the rows that sum many large terms (a current's rate reads the law's
/// gains of 10⁵ V/m), yet a wrong sign, a missing term or a factor 2 in any
/// entry is 1e-2 or more.
#[test]
fn jacobian_is_the_central_difference_of_the_right_hand_side() {
    let setup = train();
    for open in [vec![], vec![magnet(3, 0)]] {
        let model = VehicleModel::new(&setup, &open).unwrap();
        let eq = model.equilibrium().unwrap();
        for (what, x) in [
            ("equilibrium", eq.state.clone()),
            ("perturbed", perturbed(&model, &eq.state)),
        ] {
            let errors = row_errors(
                &model,
                &model.jacobian(&x),
                &central_differences(&model, &x),
            );
            let (row, worst) = errors
                .iter()
                .copied()
                .enumerate()
                .fold((0, 0.0), |w, (r, e)| if e > w.1 { (r, e) } else { w });
            eprintln!(
                "{open:?} {what}: worst row {row} ({:?}) {worst:.2e}",
                model.states()[row]
            );
            assert!(
                worst < 1e-6,
                "{open:?} {what}: row {row} ({:?}) off by {worst:e}",
                model.states()[row]
            );
        }
    }
}

/// The simulation starts a levitated run at rest: every magnet at the
/// nominal 8 mm with the current that carries its quarter of the module's
/// load. That is the healthy equilibrium, found with no Newton step.
#[test]
fn the_simulations_start_is_the_healthy_equilibrium() {
    let model = VehicleModel::new(&train(), &[]).unwrap();
    let eq = model.equilibrium().unwrap();
    assert_eq!(eq.steps, 0, "residual {:e}", eq.residual);
    // 40 currents and 10 × 2 + 3 mechanical degrees of freedom.
    assert_eq!(model.states().len(), 2 * 23 + 40);
    for a in &eq.gaps {
        assert!((a.m() - 0.008).abs() < 1e-12, "{a:?}");
    }
}

/// Where the simulation settles after a coil break on a flat track is the
/// equilibrium Newton finds for it: the same force law, springs and law.
/// The slowest mode, the car body's roll on its springs (Re = −0.72/s),
/// leaves e^(−0.72·8) ≈ 3e-3 of the fault's transient (~1 mm, ~1 A) after
/// 8 s. The simulation then sits 0.16 µm and 2.9 mA (1.1e-4 of 26 A) from
/// Newton's point, steadily from 4 s on: an offset this model does not
/// explain (not the transient, which decays; not the sampling, whose coil
/// step holds `v = R i` exactly), bounded here by 1 µm and 5 mA, while a
/// wrong force balance (a lever, a spring, a gain) would be off by
/// millimetres and amperes.
#[test]
fn a_coil_break_settles_where_newton_says() {
    let broken = magnet(4, 0);
    let model = VehicleModel::new(&train(), &[broken]).unwrap();
    let eq = model.equilibrium().unwrap();
    let mut setup = train();
    setup.steps.duration = maglev_model::Time::from_s(8.1);
    setup.faults = vec![ScheduledFault {
        time: maglev_model::Time::from_s(0.1),
        module: broken.carrier,
        magnet: broken.magnet,
        kind: FaultKind::MagnetOpen,
        rng_seed: 0,
    }];
    let (memory, result) = common::run(setup, 0.1);
    assert!(result.unwrap().all_levitated());
    let last = memory.samples.last().unwrap();
    let (mut da, mut di) = (0.0f64, 0.0f64);
    for (g, s) in last.magnets.iter().enumerate() {
        da = da.max((s.gap - eq.gaps[g]).abs().m());
        di = di.max((s.current - eq.currents[g]).abs().a());
    }
    eprintln!("settled: gap {da:.2e} m, current {di:.2e} A from Newton's equilibrium");
    assert!(da < 1e-6 && di < 5e-3, "gap {da:e} m, current {di:e} A");
}

/// The healthy vehicle levitates in the simulation, and so do all 40 single
/// coil breaks of `maglev sweep scenarios/vehicle-fault-sweep.toml
/// --single-magnet` (every case `levitated`, none touching; 1 s at 20 m/s
/// over the random track, the fault at 0.1 s). The linear verdict agrees
/// for every one: each has an equilibrium in the gap range, and all its
/// eigenvalues in the open left half-plane. The slowest modes are the car
/// body's on its air springs, healthy: roll −0.72 ± 4.85j, heave and pitch
/// ≈ −1.5 ± 6.9j (1/s). The spectral abscissa alone, as the sweep takes
/// it, is the analysis's.
#[test]
fn the_healthy_vehicle_and_every_single_coil_break_are_linearly_stable() {
    let setup = train();
    let healthy = VehicleModel::new(&setup, &[]).unwrap().analyse().unwrap();
    let slowest: Vec<[f64; 2]> = healthy.modes[..3].iter().map(|m| m.eigenvalue).collect();
    // To 1e-3 of each: the spring rates and masses fix them to round-off,
    // the digits here are those printed.
    for (got, want) in slowest
        .iter()
        .zip([[-0.7199, 4.8453], [-1.4947, 6.8981], [-1.5256, 6.9661]])
    {
        assert!(
            (got[0] - want[0]).abs() < 1e-3 && (got[1] - want[1]).abs() < 1e-3,
            "{got:?} vs {want:?}"
        );
    }
    assert!(healthy.stable());
    let abscissa = VehicleModel::new(&setup, &[]).unwrap().spectral_abscissa();
    assert_eq!(abscissa.unwrap(), healthy.max_re());
    let mut worst: f64 = f64::NEG_INFINITY;
    for (c, carrier) in setup.vehicle.carriers.iter().enumerate() {
        for j in 0..carrier.magnet_x.len() {
            let model = VehicleModel::new(&setup, &[magnet(c, j)]).unwrap();
            let a = model
                .analyse()
                .unwrap_or_else(|e| panic!("module {c} magnet {j}: {e}"));
            assert!(
                a.stable(),
                "module {c} magnet {}: max Re {}",
                j + 1,
                a.max_re()
            );
            // The sweep's verdict skips the mode shapes: the same
            // operations on the same eigenvalues, so the same bits.
            assert_eq!(model.spectral_abscissa().unwrap(), a.max_re());
            worst = worst.max(a.max_re());
        }
    }
    // The car's roll stays the slowest mode: no coil break brings a
    // module's own mode near it.
    assert!((worst - slowest[0][0]).abs() < 1e-3, "{worst}");
}
