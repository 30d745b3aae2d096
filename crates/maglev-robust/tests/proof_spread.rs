//! Proofs over a parameter spread (`--robust`): Krawczyk's box of the
//! healthy equilibrium over the spread, and the certificate centred on each
//! plant's own equilibrium where the fault moves nothing.

mod common;

use common::*;
use maglev_control::chopper::FaultKind;
use maglev_control::seed001;
use maglev_robust::proof::enclosure::{enclose, Bridges, Centre, LawData, Layout, Voltages};
use maglev_robust::proof::equilibrium::closed_loop_equilibrium;
use maglev_robust::proof::interval::Interval;
use maglev_robust::proof::prefault::{enclose_prefault, plant};
use maglev_robust::proof::{prove, ProofOptions, Spread};

/// The spread a sweep's `--robust` covers for 20 samples at the default
/// deviations (2 % force constant, 5 % beam mass, 10 % car mass): the
/// realised extremes, about 2.5 σ.
const WIDE: Spread = Spread {
    force_constant: 0.05,
    beam_mass: 0.11,
    car_mass: 0.2,
};

/// Krawczyk's box of the healthy equilibrium over a spread holds the
/// equilibrium of every plant in it: checked at the spread's eight corners
/// and centre, for a narrow spread and for the wide one, whose equilibria
/// lie 0.1 mm and 1.6 A apart (the box is found by halving the pieces on
/// which the test fails). The plants' equilibria are Newton's, each to
/// round-off, so containment is checked exactly.
#[test]
fn the_pre_fault_box_holds_every_plants_equilibrium() {
    let m = model();
    let k = seed001::k_prime();
    let law = LawData::of(&m, &k, seed001::ALPHA);
    let all = [0, 1, 2, 3];
    let nominal = closed_loop_equilibrium(&m, &k, seed001::ALPHA, &all, f64::INFINITY).unwrap();
    let z = |x: &maglev_model::module::ModuleState| [x[0], x[1], x[4], x[5], x[6], x[7]];
    for spread in [
        Spread {
            force_constant: 0.01,
            beam_mass: 0.01,
            car_mass: 0.01,
        },
        WIDE,
    ] {
        let zbox = enclose_prefault(&m, &law, z(&nominal.x), &spread)
            .unwrap_or_else(|| panic!("no enclosure over {spread:?}"));
        let rel = [spread.force_constant, spread.beam_mass, spread.car_mass];
        for corner in 0..9 {
            let f: [f64; 3] = std::array::from_fn(|p| match corner {
                8 => 1.0,
                _ if corner & (1 << p) != 0 => 1.0 + rel[p],
                _ => 1.0 - rel[p],
            });
            let e = closed_loop_equilibrium(&plant(&m, f), &k, seed001::ALPHA, &all, f64::INFINITY)
                .unwrap();
            for (s, v) in z(&e.x).iter().enumerate() {
                assert!(
                    zbox[s].contains(*v),
                    "{f:?}: state {s} = {v} outside {:?}",
                    zbox[s]
                );
            }
        }
    }
}

/// A fault that moves nothing (the healthy mode, or every switch shorted)
/// leaves each plant of the spread at its own healthy equilibrium: centred
/// there, the certificate carries no residual drift, and over a spread of
/// ±2.5 % in every parameter both are proven levitated (centred on the
/// nominal equilibrium, the residual drift left mode 0 150 times outside
/// its set already at σ = 0.1 % over two samples). The limit today: over
/// the wide spread the LMI has no solution on the box, not proven.
#[test]
fn faults_that_move_nothing_are_proven_over_a_parameter_spread() {
    let narrow = Spread {
        force_constant: 0.025,
        beam_mass: 0.025,
        car_mass: 0.025,
    };
    for (mode, kind) in [(0, FaultKind::MagnetOpen), (15, FaultKind::SwitchShort)] {
        let c = case(mode, kind, 330.0);
        let opts = ProofOptions {
            spread: narrow,
            ..quick()
        };
        let r = prove(&model(), &seed001::k_prime(), seed001::ALPHA, &c, &opts).unwrap();
        assert!(r.verdict.is_levitated(), "mode {mode}: {:?}", r.verdict);
        let wide = ProofOptions {
            spread: WIDE,
            ..quick()
        };
        let r = prove(&model(), &seed001::k_prime(), seed001::ALPHA, &c, &wide).unwrap();
        assert!(!r.verdict.is_levitated(), "mode {mode}: {:?}", r.verdict);
    }
}

/// The centred certificate's ellipsoid must fit in the box around every
/// plant's equilibrium: an enclosure of equilibria reaching past the box
/// is refused, and one inside it shrinks the box's half-widths by its
/// distance from the centre.
#[test]
fn the_box_must_hold_the_equilibria_and_the_ellipsoid() {
    let m = model();
    let k = seed001::k_prime();
    let layout = Layout {
        working: vec![0, 1, 2, 3],
    };
    let post = closed_loop_equilibrium(&m, &k, seed001::ALPHA, &layout.working, 330.0).unwrap();
    let (mut centre, law) = centre_and_law(&m, &k, &layout, &post);
    let bx = healthy().proof_box.clone().unwrap();
    let around = |f: f64| -> Vec<Interval> {
        centre
            .x
            .iter()
            .zip(&bx.half)
            .map(|(&x, &h)| Interval::around(x, f * h))
            .collect()
    };
    let enclose_with = |centre: &Centre| {
        enclose(
            &m,
            &law,
            &layout,
            centre,
            &bx,
            &Bridges::full(330.0),
            &Default::default(),
            Voltages::Commanded,
        )
    };
    let plain = enclose_with(&centre).unwrap();
    centre.per_parameter = Some(around(1.01));
    assert!(enclose_with(&centre).is_err(), "equilibria past the box");
    centre.per_parameter = Some(around(0.25));
    let shrunk = enclose_with(&centre).unwrap();
    for (s, (p, q)) in plain.half.iter().zip(&shrunk.half).enumerate() {
        let (p, q) = (p.unwrap(), q.unwrap());
        // A quarter of the half-width off the centre leaves three quarters,
        // up to the outward rounding of the difference.
        assert!((q / p - 0.75).abs() < 1e-12, "state {s}: {q} of {p}");
    }
    // No residual drift is left in the beam's and the coils' rows.
    for s in (2..4).chain(4..8) {
        assert_eq!(shrunk.residual[s], Interval::point(0.0), "state {s}");
    }
}

/// `--robust`: with C ±3 % and both masses ±5 %, Krawczyk's box of the
/// healthy equilibrium exists and contains the nominal Newton point, the
/// moment argument still proves the one-sided modes lost (it uses only
/// signs of lever arms), and the healthy mode, certified about each
/// plant's own equilibrium, keeps its small-box certificate.
#[test]
fn spread_is_enclosed_and_keeps_the_statics() {
    let (m, k) = (model(), seed001::k_prime());
    let spread = Spread {
        force_constant: 0.03,
        beam_mass: 0.05,
        car_mass: 0.05,
    };
    let pre = closed_loop_equilibrium(&m, &k, seed001::ALPHA, &[0, 1, 2, 3], 330.0).unwrap();
    let working = vec![0, 1, 2, 3];
    let layout = Layout { working };
    let (_, law) = centre_and_law(&m, &k, &layout, &pre);
    let z0 = [pre.x[0], pre.x[1], pre.x[4], pre.x[5], pre.x[6], pre.x[7]];
    let z = enclose_prefault(&m, &law, z0, &spread).expect("Krawczyk box");
    for (zi, z0i) in z.iter().zip(z0) {
        assert!(zi.contains(z0i), "{zi:?} ∌ {z0i}");
    }
    // ±3 % of C moves the equilibrium current by about ±1.5 % (F ∝ C i²):
    // the box must be at least that wide, and not absurdly wider.
    assert!(
        z[2].width() > 0.01 * z0[2] && z[2].width() < 0.2 * z0[2],
        "{:?}",
        z[2]
    );
    let opts = ProofOptions { spread, ..quick() };
    let r = prove(
        &m,
        &k,
        seed001::ALPHA,
        &case(3, FaultKind::MagnetOpen, 330.0),
        &opts,
    )
    .unwrap();
    assert!(r.verdict.is_lost(), "{:?}", r.verdict);
    let r = prove(
        &m,
        &k,
        seed001::ALPHA,
        &case(0, FaultKind::MagnetOpen, 330.0),
        &opts,
    )
    .unwrap();
    // Centred on each plant's own equilibrium, the healthy loop carries no
    // residual but the car rows' rounding (≈ 4e-11 against the set's 1):
    // its small-box certificate holds over the spread.
    let c = r.check.as_ref().unwrap();
    assert!(c.residual_level < 1e-9, "{c:?}");
    assert!(r.verdict.is_levitated(), "{:?}", r.verdict);
}
