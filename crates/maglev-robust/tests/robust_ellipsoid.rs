//! Seed 000's ellipsoid formula against hand-computed cases, its grid on the
//! inferred plant, and the LMI ellipsoid: invariance checked on the boundary.

use maglev_control::double_loop::DoubleLoopGains;
use maglev_model::point::PointModel;
use maglev_model::{PointParams, Voltage};
use maglev_robust::ellipsoid::{
    grid_search, invariant_ellipsoid, seed_ellipsoid, Grid, SaturatedPlant,
};
use maglev_robust::StateScaling;
use nalgebra::DMatrix;

#[test]
fn one_state_case_by_hand() {
    // ẋ = x + sat(−3x), u_m = 2: A + BK = −2, P = 1/4 (2(−2)P + 1 = 0),
    // E = 2·(−3)·P = −3/2, μ0 = 1 + 1/E = 1/3, K P⁻¹ Kᵀ = 9·4 = 36,
    // r = u_m²/(36 μ0²) = 1, {x²/4 < 1} = (−2, 2), length 4 — the exact
    // basin (sat = −2 beats the drift x for |x| < 2).
    let plant = SaturatedPlant {
        a: DMatrix::from_element(1, 1, 1.0),
        b: DMatrix::from_element(1, 1, 1.0),
        u_max: Voltage::from_v(2.0),
    };
    let e = seed_ellipsoid(
        &plant,
        &DMatrix::from_element(1, 1, -3.0),
        &StateScaling::identity(1),
    )
    .unwrap();
    // Exact rational arithmetic up to a few roundings: 1e-12.
    assert!((e.lambda_min_e + 1.5).abs() < 1e-12, "{e:?}");
    assert!((e.r - 1.0).abs() < 1e-12, "{e:?}");
    assert!((e.volume - 4.0).abs() < 1e-12, "{e:?}");
    assert!(!e.globally_stable);
}

#[test]
fn two_state_case_by_hand() {
    // A = diag(1, −1), B = [1, 0]ᵀ, K = [−3, 0], u_m = 2:
    // P = diag(1/4, 1/2), E = diag(−3/2, 0), r = 1 as above,
    // area π r/√det P = π √8.
    let plant = SaturatedPlant {
        a: DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]),
        b: DMatrix::from_row_slice(2, 1, &[1.0, 0.0]),
        u_max: Voltage::from_v(2.0),
    };
    let k = DMatrix::from_row_slice(1, 2, &[-3.0, 0.0]);
    let e = seed_ellipsoid(&plant, &k, &StateScaling::identity(2)).unwrap();
    assert!((e.r - 1.0).abs() < 1e-12, "{e:?}");
    let area = std::f64::consts::PI * 8f64.sqrt();
    assert!((e.volume / area - 1.0).abs() < 1e-12, "{e:?}");
}

fn plant() -> SaturatedPlant {
    SaturatedPlant::point(
        &PointModel::new(&PointParams::nudt()),
        Voltage::from_v(280.0),
    )
}

#[test]
fn seed_grid_on_the_inferred_plant() {
    let p = plant();
    let g = grid_search(&p, &Grid::seed(), &StateScaling::identity(3));
    assert_eq!(g.points, 101 * 101);
    assert_eq!(g.stable_points, g.points);
    // docs/physics.md, "The suspension point": λmin(E) ≈ −1e7 everywhere,
    // so the "≥ −1" test never passes.
    assert!(!g.any_globally_stable);
    assert!(
        g.lambda_min_e_range[0] > -3e7 && g.lambda_min_e_range[1] < -3e6,
        "{g:?}"
    );
    // In mm the same recipe gives a different λmin(E) (unit dependence).
    let gm = grid_search(&p, &Grid::seed(), &StateScaling::point_mm());
    assert!(gm.lambda_min_e_range[1] > -1e4, "{gm:?}");
}

/// `V̇ = 2xᵀW(Ax + B sat(Kx))` at `n` points of the boundary `xᵀWx = c`
/// (in a plane through the first and third axes and a generic direction).
fn max_vdot_on_boundary(p: &SaturatedPlant, k: &DMatrix<f64>, w: &DMatrix<f64>, c: f64) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    let dirs = 400;
    for i in 0..dirs {
        for j in 0..dirs / 20 {
            let th = std::f64::consts::TAU * i as f64 / dirs as f64;
            let ph = std::f64::consts::PI * (j as f64 + 0.5) / (dirs / 20) as f64;
            let d = DMatrix::from_column_slice(
                3,
                1,
                &[ph.sin() * th.cos(), ph.sin() * th.sin(), ph.cos()],
            );
            let x = &d * (c / (d.transpose() * w * &d)[0]).sqrt();
            let u = (k * &x)[0].clamp(-p.u_max.v(), p.u_max.v());
            let xdot = &p.a * &x + &p.b * u;
            worst = worst.max((x.transpose() * w * xdot)[0] * 2.0 / c);
        }
    }
    worst
}

#[test]
fn lmi_ellipsoid_is_invariant_and_contains_the_seed_one() {
    let p = plant();
    let g = DoubleLoopGains::SEED000_ORIGINAL;
    let k = SaturatedPlant::pd_gain(g.kp, g.kd, g.kc);
    let unbounded = [None, None, None];
    let lmi = invariant_ellipsoid(&p, Some(&k), &StateScaling::point_mm(), &unbounded).unwrap();
    assert!(lmi.verified, "{lmi:?}");
    let seed = seed_ellipsoid(&p, &k, &StateScaling::identity(3)).unwrap();
    // Seed 000's sector argument is Hu-Lin with H = μ0 K, so the optimum
    // over all H and Q is at least as large.
    assert!(
        lmi.volume_si >= seed.volume,
        "{} < {}",
        lmi.volume_si,
        seed.volume
    );
    // The max-volume ellipsoid does not depend on the units. In other
    // well-scaled units (0.1 mm, cm/s, 0.1 A) it agrees to the solver's
    // accuracy (1e-3 relative on a volume); in raw SI, the badly scaled
    // problem the layer's scaling exists to avoid, still to 2 %.
    let other = StateScaling::new(&[1e4, 1e2, 10.0]);
    let lmi_other = invariant_ellipsoid(&p, Some(&k), &other, &unbounded).unwrap();
    assert!(
        (lmi_other.volume_si / lmi.volume_si - 1.0).abs() < 1e-3,
        "{lmi_other:?}"
    );
    let lmi_si = invariant_ellipsoid(&p, Some(&k), &StateScaling::identity(3), &unbounded).unwrap();
    assert!(
        (lmi_si.volume_si / lmi.volume_si - 1.0).abs() < 2e-2,
        "{lmi_si:?}"
    );
    // Contractive invariance, checked on the saturated nonlinear loop: the
    // Lyapunov function decreases everywhere on the boundary of the LMI
    // ellipsoid {xᵀQ⁻¹x = 1} (Q⁻¹ brought to SI).
    let s = StateScaling::point_mm();
    let q_s = DMatrix::from_fn(3, 3, |i, j| lmi.q_scaled[i][j]);
    let q_inv = s.form_to_si(&q_s.try_inverse().unwrap());
    assert!(max_vdot_on_boundary(&p, &k, &q_inv, 1.0) < 0.0);
}

#[test]
fn seed_ellipsoid_is_invariant_too() {
    // The seed's own region {xᵀPx < r} is sound for this plant: V̇ < 0 on
    // its boundary for the saturated loop.
    let p = plant();
    for g in [
        DoubleLoopGains::SEED000_ORIGINAL,
        DoubleLoopGains::SEED000_OPTIMIZED,
    ] {
        let k = SaturatedPlant::pd_gain(g.kp, g.kd, g.kc);
        let e = seed_ellipsoid(&p, &k, &StateScaling::identity(3)).unwrap();
        let cl = &p.a + &p.b * &k;
        let pm = maglev_robust::lyapunov::lyapunov(&cl, &DMatrix::identity(3, 3)).unwrap();
        assert!(max_vdot_on_boundary(&p, &k, &pm, e.r) < 0.0, "{g:?}");
    }
}
