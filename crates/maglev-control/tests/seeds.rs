//! The control laws against what the seeds report.

use maglev_control::{linear, place, seed001, FaultMode};
use maglev_model::ball_rig::BallRigModel;
use maglev_model::module::ModuleModel;
use maglev_model::{BallRigParams, ModuleParams};

/// Seed 001 (with the reconstruction in docs/physics.md, "The 4-magnet
/// module"): the weighted gain keeps the healthy module, every single
/// failure and one failure at each end stable, with and without ΔA; it
/// cannot hold a module that lost both magnets of one end, or three or
/// more magnets.
#[test]
fn sixteen_mode_eigenvalue_verdict_at_the_seed_gain() {
    let model = ModuleModel::new(&ModuleParams::cms3());
    let (a, b) = model.linearize(&model.nominal_point());
    let table = linear::mode_table(
        &a,
        &b,
        &seed001::delta_a(),
        seed001::ALPHA,
        &seed001::k_prime(),
    );
    let stable: Vec<u8> = table
        .iter()
        .filter(|r| r.stable)
        .map(|r| r.mode.index())
        .collect();
    assert_eq!(stable, vec![0, 1, 2, 4, 5, 6, 8, 9, 10]);
    for row in &table {
        // The seed's L1..L5 are all among the stable ones.
        if row.seed_name.is_some() {
            assert!(row.stable, "{} ({:?})", row.mode, row.seed_name);
        }
        // Unstable modes are so by a clear margin, not by round-off: the
        // verdict must not hinge on the last digits of K' or ΔA.
        let margin = row.max_re_nominal.abs().min(row.max_re_perturbed.abs());
        assert!(
            margin > 1e-3,
            "{}: abscissa {} / {}",
            row.mode,
            row.max_re_nominal,
            row.max_re_perturbed
        );
    }
    for mode in FaultMode::all() {
        let expected_unstable = mode.loses_an_end() || mode.failed_count() >= 3;
        assert_eq!(
            !table[mode.index() as usize].stable,
            expected_unstable,
            "{mode}"
        );
    }
}

/// Seed 002: pole placement at −15, −110±110j, −200 on the ball rig with the
/// equilibrium mass reproduces the printed gains.
#[test]
fn pole_placement_reproduces_the_seed002_gains() {
    let p = BallRigParams::seed002();
    let model = BallRigModel::corrected(&p);
    let gains = place::place_pi(&model.a, &model.b, &place::seed002_poles()).unwrap();
    // Every gain is proportional to the mass here, and the equilibrium mass
    // k_i i0 / (2 g) = 0.21726 kg comes from 4-digit k_i and 3-digit i0
    // (±0.1 %) and the choice of g: the seed's gains fit m = 0.2176 kg
    // (g ≈ 9.79) to 4 digits. 0.2 % is the agreement the printed data allow.
    let expect = [13267.5, 158.2, 0.6703];
    for (k, e) in gains.k.iter().zip(expect) {
        assert!((k / e - 1.0).abs() < 2e-3, "K = {} vs {e}", k);
    }
    assert!(
        (gains.k_s / 1.542e5 - 1.0).abs() < 2e-3,
        "K_s = {}",
        gains.k_s
    );
    // The closed loop has exactly the requested poles.
    let mut re: Vec<f64> = gains
        .closed_loop(&model.a, &model.b)
        .complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .collect();
    re.sort_by(f64::total_cmp);
    for (r, e) in re.iter().zip([-200.0, -110.0, -110.0, -15.0]) {
        assert!((r - e).abs() < 1e-6 * 200.0, "{re:?}");
    }
}

/// With the printed mass (0.629 kg) the same poles give different gains: the
/// reason the mass is corrected.
#[test]
fn printed_mass_does_not_reproduce_the_gains() {
    let p = BallRigParams::seed002();
    let model = BallRigModel::new(&p, p.printed_mass);
    let gains = place::place_pi(&model.a, &model.b, &place::seed002_poles()).unwrap();
    assert!(
        (gains.k[0] / 13267.5 - 1.0).abs() > 0.5,
        "K1 = {}",
        gains.k[0]
    );
}

#[test]
fn fault_mode_parsing_and_naming() {
    assert_eq!("9".parse::<FaultMode>().unwrap().index(), 9);
    assert_eq!("{1,4}".parse::<FaultMode>().unwrap().index(), 9);
    assert_eq!("2+3".parse::<FaultMode>().unwrap().index(), 6);
    assert!("16".parse::<FaultMode>().is_err());
    assert!("{5}".parse::<FaultMode>().is_err());
    assert_eq!(FaultMode::new(10).unwrap().to_string(), "mode 10 {2,4}");
    let named: Vec<u8> = FaultMode::all()
        .filter(|m| m.seed_name().is_some())
        .map(|m| m.index())
        .collect();
    assert_eq!(named, vec![1, 2, 6, 9, 10]);
}

/// Seed 002 reports its PI loop settling in about 0.35 s with no overshoot
/// and no steady-state error.
#[test]
fn ball_rig_step_settles_like_the_seed_reports() {
    use maglev_control::response::ball_rig_step;
    let p = BallRigParams::seed002();
    let model = BallRigModel::corrected(&p);
    let gains = place::place_pi(&model.a, &model.b, &place::seed002_poles()).unwrap();
    let (_, m) = ball_rig_step(&model, &gains, 1e-3, 1.0, 1e-4);
    let ts = m.settling_time.unwrap().s();
    // The dominant pole at −15 alone gives ln(50)/15 = 0.26 s; the other
    // poles add a little: the seed's "about 0.35 s" allows ±0.1 s.
    assert!((0.25..0.45).contains(&ts), "settling {ts}");
    assert!(
        m.overshoot_percent < 1.0,
        "overshoot {}",
        m.overshoot_percent
    );
    // Integral action: the error after 1 s is below 1e-6 of the step.
    assert!(
        m.steady_state_error.m().abs() < 1e-9,
        "{}",
        m.steady_state_error.m()
    );
}

/// Seed 000 on the inferred plant (docs/physics.md, "The suspension
/// point"): unsaturated, the original gains settle 16 -> 8 mm. Saturated
/// at ±280 V, the seed's claim (original gains strike the rail, optimized
/// ones settle) holds only when the coil current may reverse: with the
/// two-quadrant chopper's i ≥ 0 both settle, the original gains passing
/// closer to the rail.
#[test]
fn point_lift_off_reproduces_the_seed000_outcomes() {
    use maglev_control::double_loop::DoubleLoopGains as G;
    use maglev_control::response::{point_lift_off, LiftOffOutcome};
    use maglev_model::point::PointModel;
    use maglev_model::{PointParams, Voltage};
    let two_quadrant = PointModel::new(&PointParams::nudt());
    let four_quadrant = PointModel {
        current_reverses: true,
        ..two_quadrant.clone()
    };
    let run = |m: &PointModel, g, u: Option<f64>| {
        point_lift_off(m, g, u.map(Voltage::from_v), 0.008, 1.0, 1e-5)
    };
    for model in [&two_quadrant, &four_quadrant] {
        assert_eq!(
            run(model, G::SEED000_ORIGINAL, None).outcome,
            LiftOffOutcome::Levitated
        );
        assert_eq!(
            run(model, G::SEED000_OPTIMIZED, Some(280.0)).outcome,
            LiftOffOutcome::Levitated
        );
    }
    assert_eq!(
        run(&four_quadrant, G::SEED000_ORIGINAL, Some(280.0)).outcome,
        LiftOffOutcome::RailStrike
    );
    let original = run(&two_quadrant, G::SEED000_ORIGINAL, Some(280.0));
    let optimized = run(&two_quadrant, G::SEED000_OPTIMIZED, Some(280.0));
    assert_eq!(original.outcome, LiftOffOutcome::Levitated);
    // 2.9 mm against 3.4 mm closest approach: a 0.3 mm margin is far above
    // the 0.01 mm the step size changes it by (1e-5 vs 1e-4 s).
    assert!(
        original.min_gap.mm() + 0.3 < optimized.min_gap.mm(),
        "{} vs {} mm",
        original.min_gap.mm(),
        optimized.min_gap.mm()
    );
}
