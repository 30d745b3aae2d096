//! The proof of the post-fault module: verdicts that the physics fixes,
//! soundness of the enclosure against the model's own vector field, and a
//! proof check that rejects perturbed certificates and marginal LMIs.

mod common;

use common::*;
use maglev_control::chopper::FaultKind;
use maglev_control::{seed001, FaultMode};
use maglev_model::module::{ModuleCarState, ModuleInput, ModuleModel};
use maglev_model::{Current, Gap};
use maglev_robust::proof::check::{check, neg_psi, Certificate};
use maglev_robust::proof::enclosure::{
    enclose, BoxShape, Bridges, Centre, Factor, LawData, Layout, Voltages,
};
use maglev_robust::proof::equilibrium::closed_loop_equilibrium;
use maglev_robust::proof::interval::Interval;
use maglev_robust::proof::spd::is_spd;
use maglev_robust::proof::unstable::unsaturated_vertex_fails;
use maglev_robust::proof::{prove, ProofOptions};

/// The healthy equilibrium is exponentially stable, so on a box small
/// enough for the enclosure to be tight (±0.2 mm, ±8 mm/s, ±1.5 A) a
/// certificate exists; the check proves it (and there is no fault transient).
#[test]
fn healthy_module_is_proven_levitated() {
    let r = healthy();
    assert!(r.verdict.is_levitated(), "{:?}", r.verdict);
    let c = r.check.as_ref().unwrap();
    assert!(c.proven() && c.bound < 1.0, "{c:?}");
}

/// The test that lets a proof skip a solve agrees with the check: it does
/// not exclude the healthy certificate's own decay rate (the check passes
/// there), and at a decay rate far beyond the healthy loop's slowest mode
/// (about 15 1/s) it excludes the box, and the check indeed rejects the
/// healthy certificate there.
#[test]
fn an_unstable_unsaturated_vertex_excludes_every_certificate() {
    let (sys, tr) = healthy_system();
    let cert = healthy().certificate.clone().unwrap();
    assert!(!unsaturated_vertex_fails(&sys, cert.decay_rate));
    let fast = 100.0;
    assert!(unsaturated_vertex_fails(&sys, fast));
    let rushed = Certificate {
        decay_rate: fast,
        ..cert
    };
    assert!(!check(&sys, &rushed, &tr).set_certified());
}

/// Both magnets of one end, or three or four magnets, lost: every working
/// magnet lies on one side of the centre of mass, so no pitch balance exists
/// and the moment argument proves the module lost — whatever U_dc, for a
/// coil break and for gate-drive loss (whose lift is gone by ψ0/U_dc).
#[test]
fn one_sided_modes_are_proven_lost() {
    let (m, k) = (model(), seed001::k_prime());
    for mode in [3u8, 7, 11, 12, 13, 14, 15] {
        for kind in [FaultKind::MagnetOpen, FaultKind::GateDriveLoss] {
            for u in [280.0, 330.0, 400.0] {
                let r = prove(&m, &k, seed001::ALPHA, &case(mode, kind, u), &quick()).unwrap();
                assert!(
                    r.verdict.is_lost(),
                    "mode {mode} {kind:?} {u} V: {:?}",
                    r.verdict
                );
                assert_eq!(r.solves, 0, "statics decide it without an LMI");
            }
        }
    }
}

/// The simulator finds modes 5 and 10 under a coil break at 330 V striking
/// the rail: a "proven levitated" there would be a soundness bug. (They are
/// statically balanced, so not proven lost by the moment argument either.)
#[test]
fn coil_break_of_magnets_1_and_3_at_330_v_is_not_proven_levitated() {
    let (m, k) = (model(), seed001::k_prime());
    for mode in [5u8, 10] {
        let r = prove(
            &m,
            &k,
            seed001::ALPHA,
            &case(mode, FaultKind::MagnetOpen, 330.0),
            &ProofOptions {
                box_scales: vec![1.0, 0.5],
                fallback_scales: vec![0.2],
                decay_rates: vec![1.0],
                ..ProofOptions::default()
            },
        )
        .unwrap();
        assert!(!r.verdict.is_levitated(), "mode {mode}: {:?}", r.verdict);
        assert!(!r.verdict.is_lost(), "mode {mode}: {:?}", r.verdict);
        // The best certified set, if any, leaves the fault state outside.
        if let Some(c) = r.check.as_ref().filter(|c| c.set_certified()) {
            assert!(c.bound >= 1.0, "mode {mode}: {c:?}");
            println!("mode {mode}: {}", r.verdict.reason());
        }
    }
}

/// Soundness of the enclosure against the model crate's own vector field
/// (`derivative_with_car` with the law and the clamped chopper, mode 2 coil
/// break, the failed coil at zero current): at 400 pseudo-random points of
/// the box, each row of `f(x) − f(x*)` (scaled) lies within
/// `[A] e + [B] Δv ± Σ_k |d_k| |f_kᵀ e|` (`Δv_j` itself, since the
/// enclosure's term multiplies `Δv_j` exactly). A tolerance of 1e-9 of the
/// row's scale covers the f64 round-off of the model's own evaluation
/// (~1e-13 relative); a wrong partial would miss by percents.
#[test]
fn enclosure_contains_the_model_vector_field() {
    let (m, k) = (model(), seed001::k_prime());
    let mode = FaultMode::new(2).unwrap();
    let working = vec![0, 2, 3];
    let post = closed_loop_equilibrium(&m, &k, seed001::ALPHA, &working, 330.0).unwrap();
    let layout = Layout {
        working: working.clone(),
    };
    let (centre, law) = centre_and_law(&m, &k, &layout, &post);
    // A wide box (the hulls are wide) and a tight one (they are narrow, so
    // a wrong partial or centre shows).
    for shape in [
        BoxShape {
            gap: Gap::from_m(1.5e-3),
            rate: 0.1,
            current: Current::from_a(12.0),
        },
        BoxShape {
            gap: Gap::from_m(1e-7),
            rate: 1e-5,
            current: Current::from_a(1e-3),
        },
    ] {
        enclosure_holds_on(&m, &k, mode, &layout, &centre, &law, shape);
    }
}

fn enclosure_holds_on(
    m: &ModuleModel,
    k: &maglev_control::ModuleGain,
    mode: FaultMode,
    layout: &Layout,
    centre: &Centre,
    law: &LawData<'_>,
    shape: BoxShape,
) {
    let working = layout.working.clone();
    let bx = layout.boxed(shape, None);
    let sys = enclose(
        m,
        law,
        layout,
        centre,
        &bx,
        &Bridges::full(330.0),
        &Default::default(),
        Voltages::Commanded,
    )
    .unwrap();
    let t: Vec<f64> = sys.scaling.diagonal().iter().copied().collect();
    let wl = maglev_control::law::WeightedLaw::new(*k, seed001::ALPHA, m, &m.nominal_point());
    let to12 = |x: &[f64]| {
        let mut s = ModuleCarState::zeros();
        for l in 0..4 {
            s[l] = x[l];
        }
        for (kk, &j) in working.iter().enumerate() {
            s[4 + j] = x[layout.cur(kk)];
        }
        for l in 0..2 {
            s[8 + l] = x[layout.y(l)];
            s[10 + l] = x[layout.yd(l)];
        }
        s
    };
    let volts = |s: &ModuleCarState| -> ModuleInput {
        let beam = s.fixed_rows::<8>(0).into_owned();
        wl.voltage(&beam, mode).map(|v| v.clamp(-330.0, 330.0))
    };
    let reduce = |d: &ModuleCarState| -> Vec<f64> {
        let mut v = vec![0.0; layout.n()];
        for l in 0..4 {
            v[l] = d[l];
        }
        for (kk, &j) in working.iter().enumerate() {
            v[layout.cur(kk)] = d[4 + j];
        }
        for l in 0..2 {
            v[layout.y(l)] = d[8 + l];
            v[layout.yd(l)] = d[10 + l];
        }
        v
    };
    let s0 = to12(&centre.x);
    let u0 = volts(&s0);
    let f0 = reduce(&m.derivative_with_car(&s0, &u0));
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let n = layout.n();
    for _ in 0..400 {
        let x: Vec<f64> = (0..n).map(|s| centre.x[s] + rnd() * bx.half[s]).collect();
        let s1 = to12(&x);
        let u1 = volts(&s1);
        let f1 = reduce(&m.derivative_with_car(&s1, &u1));
        let e: Vec<f64> = (0..n).map(|s| (x[s] - centre.x[s]) * t[s]).collect();
        let dv: Vec<f64> = working.iter().map(|&j| u1[j] - u0[j]).collect();
        for r in 0..n {
            let got = (f1[r] - f0[r]) * t[r];
            let mut lo = 0.0;
            let mut hi = 0.0;
            let mut scale = got.abs();
            for (arc, ec) in sys.a[r].iter().zip(&e) {
                let v = *arc * Interval::point(*ec);
                lo += v.lo;
                hi += v.hi;
                scale += v.mag();
            }
            for (j, dvj) in dv.iter().enumerate() {
                let v = sys.b[r][j] * Interval::point(*dvj);
                lo += v.lo;
                hi += v.hi;
                scale += v.mag();
            }
            for d in &sys.deltas {
                let fe = match &d.f {
                    Factor::State(f) => f
                        .iter()
                        .zip(&e)
                        .map(|(fi, ei)| fi.mag() * ei.abs())
                        .sum::<f64>(),
                    Factor::Input(j, p) => (dv[*j] * p).abs(),
                };
                let w = d.d[r].mag() * fe;
                lo -= w;
                hi += w;
                scale += w;
            }
            let tol = 1e-9 * scale;
            assert!(
                got >= lo - tol && got <= hi + tol,
                "row {}: {got} not in [{lo}, {hi}]",
                layout.name(r)
            );
        }
    }
}

/// A certificate that passes must fail once perturbed: `Q` scaled up until
/// the ellipsoid pokes 0.1 % out of the box, one entry of `Q` changed (the Lyapunov
/// LMI breaks), a multiplier zeroed (the S-procedure block loses
/// definiteness), the box shrunk below the ellipsoid, and a decay rate the
/// loop does not have.
#[test]
fn perturbed_certificates_are_rejected() {
    let (sys, tr) = healthy_system();
    let cert = healthy().certificate.clone().unwrap();
    assert!(check(&sys, &cert, &tr).proven(), "the original passes");
    // The LMIs are homogeneous in (Q, Z, μ), so a uniformly scaled
    // certificate stays one as long as the ellipsoid fits the box: scale it
    // to 0.1 % beyond the box in its tightest coordinate.
    let f = 1.001
        * (0..cert.q.len())
            .map(|s| sys.half[s].unwrap().powi(2) / cert.q[s][s])
            .fold(f64::INFINITY, f64::min);
    let mut big = cert.clone();
    big.q.iter_mut().flatten().for_each(|v| *v *= f);
    big.z.iter_mut().flatten().for_each(|v| *v *= f);
    big.multipliers.iter_mut().flatten().for_each(|v| *v *= f);
    let r = check(&sys, &big, &tr);
    assert!(!r.proven() && !r.in_box, "Q scaled by {f}: {r:?}");
    let mut entry = cert.clone();
    // Couple gap c1 with rate ċ2 strongly (symmetrically): Q stays positive
    // definite but the Lyapunov inequality fails.
    let v = 0.9 * (entry.q[0][0] * entry.q[3][3]).sqrt();
    entry.q[0][3] = v;
    entry.q[3][0] = v;
    let r = check(&sys, &entry, &tr);
    assert!(!r.proven(), "one entry changed: {r:?}");
    let mut mu = cert.clone();
    mu.multipliers[0][0] = 0.0;
    assert!(!check(&sys, &mu, &tr).proven(), "a multiplier zeroed");
    let mut shrunk = sys.clone();
    let qmax = (0..4).map(|s| cert.q[s][s]).fold(0.0, f64::max);
    let s = (0..4).find(|&s| cert.q[s][s] == qmax).unwrap();
    shrunk.half[s] = Some(0.9 * cert.q[s][s].sqrt());
    assert!(
        !check(&shrunk, &cert, &tr).in_box,
        "the box shrunk below the ellipsoid"
    );
    let mut fast = cert.clone();
    fast.decay_rate = 1e4;
    assert!(!check(&sys, &fast, &tr).proven(), "decay rate 1e4 /s");
    // An asymmetric Q is not a certificate.
    let mut asym = cert;
    asym.q[1][2] += 1e-12;
    assert!(!check(&sys, &asym, &tr).q_positive);
}

/// One switch of magnet 1's bridge shorted: the coil is still controlled,
/// but only within `0..+U_dc`. The healthy equilibrium holds (the law asks
/// `u* ≈ 13 V` there), the room left to the nearer limit is `u*` itself
/// rather than `U_dc − u*`, and a certificate whose ellipsoid asks magnet 1
/// for 1 % more than that room (`max |H_1 e| = √(Z_1 Q⁻¹ Z_1ᵀ)`) is refused
/// on the one-way bridge, while the same certificate passes with four
/// healthy bridges.
#[test]
fn a_shorted_switch_leaves_only_the_room_to_zero_volts() {
    let (full, tr) = healthy_system();
    let (one_way, _) = system_with(&Bridges {
        dc_voltage: 330.0,
        one_way: vec![0],
    });
    let u_star = 330.0 - full.u_room[0];
    assert!(u_star > 5.0 && u_star < 30.0, "u* = {u_star} V");
    // Both rooms are one rounded subtraction from the same u*: 1e-12 V.
    assert!(
        (one_way.u_room[0] - u_star).abs() < 1e-12,
        "{:?}",
        one_way.u_room
    );
    assert_eq!(one_way.u_room[1..], full.u_room[1..]);
    let cert = healthy().certificate.clone().unwrap();
    let n = cert.q.len();
    let q = nalgebra::DMatrix::from_fn(n, n, |r, c| cert.q[r][c]);
    let z = nalgebra::DVector::from_fn(n, |c, _| cert.z[0][c]);
    let reach = z.dot(&(q.cholesky().unwrap().solve(&z))).sqrt();
    // The LMIs are homogeneous: scaling (Q, Z, μ) by f scales the reach by √f.
    let f = (1.01 * one_way.u_room[0] / reach).powi(2);
    let mut scaled = cert.clone();
    scaled.q.iter_mut().flatten().for_each(|v| *v *= f);
    scaled.z.iter_mut().flatten().for_each(|v| *v *= f);
    scaled
        .multipliers
        .iter_mut()
        .flatten()
        .for_each(|v| *v *= f);
    let on_full = check(&full, &scaled, &tr);
    assert!(on_full.set_certified(), "f = {f}: {on_full:?}");
    let on_one_way = check(&one_way, &scaled, &tr);
    assert!(!on_one_way.in_linear_region, "f = {f}: {on_one_way:?}");
}

/// Every mode under a shorted switch keeps its lift and the healthy
/// equilibrium, so the fault moves nothing: mode 15 (all four bridges
/// one-way) is proven levitated like the healthy module.
#[test]
fn all_four_switches_shorted_are_proven_levitated() {
    let c = case(15, FaultKind::SwitchShort, 330.0);
    let r = prove(&model(), &seed001::k_prime(), seed001::ALPHA, &c, &quick()).unwrap();
    assert!(r.verdict.is_levitated(), "{:?}", r.verdict);
}

/// `S = I − (1 + ε) J/n` (`J` all ones, `n` a power of two, so `J/n` and
/// its products are exact up to the diagonal's rounding) has eigenvalues 1
/// (n − 1 times) and `1 − (1 + ε) = −ε` up to one rounding of the diagonal
/// (2⁻⁵³): the exact `λmin = d − (n − 1) o` is recomputed here in interval
/// arithmetic from the f64 entries `d`, `o`.
fn near_singular(n: usize, eps: f64) -> (Vec<Vec<Interval>>, Interval) {
    let o = (1.0 + eps) / n as f64;
    let d = 1.0 - o;
    let s: Vec<Vec<Interval>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| Interval::point(if i == j { d } else { -o }))
                .collect()
        })
        .collect();
    let lmin = Interval::point(d) - Interval::point(o) * ((n - 1) as f64);
    (s, lmin)
}

/// Rump's test on marginal matrices of size 64 (‖S‖ = 1): an LMI violated
/// by 1e-13 (λmin = −1e-13) is never accepted; one satisfied by 1e-13 is
/// below the derived rounding bound `Σ (k+2) u s_kk ≈ 2.4e-13` and is not
/// accepted either (an honest "not proven"); one satisfied by 1e-6 is; and
/// an interval radius of 1e-5 on the off-diagonal swamps a 1e-6 margin.
#[test]
fn marginal_lmis_are_judged_by_the_rounding_bound() {
    let (s, lmin) = near_singular(64, 1e-13);
    assert!(lmin.hi < 0.0);
    assert!(!is_spd(&s).proven, "indefinite by 1e-13");
    let (s, lmin) = near_singular(64, -1e-13);
    assert!(lmin.lo > 0.0);
    assert!(!is_spd(&s).proven, "definite by 1e-13, below the bound");
    let (s, lmin) = near_singular(64, -1e-6);
    assert!(lmin.lo > 0.9e-6);
    assert!(is_spd(&s).proven, "definite by 1e-6");
    let wide: Vec<Vec<Interval>> = s
        .iter()
        .enumerate()
        .map(|(i, r)| {
            r.iter()
                .enumerate()
                .map(|(j, v)| {
                    if i == j {
                        *v
                    } else {
                        Interval::around(v.lo, 1e-5)
                    }
                })
                .collect()
        })
        .collect();
    assert!(!is_spd(&wide).proven, "radius 1e-5 ≫ margin 1e-6");
    // And the LMI blocks the healthy check forms are proven as such.
    let (sys, _) = healthy_system();
    let cert: Certificate = healthy().certificate.clone().unwrap();
    assert!(is_spd(&neg_psi(&sys, &cert, 0)).proven);
}
