//! The reduced models against their analytic linearizations and the
//! integrator against its order of convergence.

use maglev_model::integrate::{jacobian, rk4_step};
use maglev_model::module::{ModuleInput, ModuleModel, ModuleState};
use maglev_model::point::{PointModel, PointState};
use maglev_model::{Gap, ModuleParams, PointParams};
use nalgebra::{SMatrix, SVector};

/// Relative agreement of two matrices, entry-wise against the largest entry
/// of each row (rows mix m/s², A/s and m/s, so each row has its own scale).
fn assert_rows_close<const R: usize, const C: usize>(
    analytic: &SMatrix<f64, R, C>,
    numeric: &SMatrix<f64, R, C>,
    tol: f64,
) {
    for r in 0..R {
        let scale = analytic.row(r).amax().max(1e-300);
        for c in 0..C {
            let err = (analytic[(r, c)] - numeric[(r, c)]).abs() / scale;
            assert!(
                err < tol,
                "entry ({r},{c}): analytic {} numeric {} (rel {err:e})",
                analytic[(r, c)],
                numeric[(r, c)]
            );
        }
    }
}

#[test]
fn module_linearization_matches_the_numerical_jacobian() {
    let model = ModuleModel::new(&ModuleParams::cms3());
    // The nominal point and the corners of the ±1 mm polytope.
    let mut points = vec![model.nominal_point()];
    for (c1, c2) in [(7.0, 7.0), (7.0, 9.0), (9.0, 7.0), (9.0, 9.0)] {
        points.push(model.balanced_point(Gap::from_mm(c1), Gap::from_mm(c2)));
    }
    for op in points {
        let x0 = model.state_at(&op);
        let u0 = model.holding_voltage(&op);
        let (a, b) = model.linearize(&op);
        let scale = ModuleState::from([1e-2, 1e-2, 1e-1, 1e-1, 10.0, 10.0, 10.0, 10.0]);
        let ja = jacobian(|x| model.derivative(x, &u0), &x0, &scale);
        let jb = jacobian(
            |u: &ModuleInput| model.derivative(&x0, u),
            &u0,
            &SVector::from([10.0; 4]),
        );
        // Central differences with a 1e-6 relative step are accurate to
        // ~1e-9 relative on these smooth rational functions; 1e-6 leaves room.
        assert_rows_close(&a, &ja, 1e-6);
        assert_rows_close(&b, &jb, 1e-6);
    }
}

#[test]
fn point_linearization_matches_the_numerical_jacobian() {
    let model = PointModel::new(&PointParams::nudt());
    let x0 = PointState::new(model.nominal_gap.m(), 0.0, model.nominal_current.a());
    let v0 = model.magnet.resistance * model.nominal_current.a();
    let (a, b) = model.linearize();
    let ja = jacobian(
        |x| model.derivative(x, v0),
        &x0,
        &PointState::new(1e-2, 1e-1, 10.0),
    );
    let jb = jacobian(
        |u: &SVector<f64, 1>| model.derivative(&x0, u[0]),
        &SVector::from([v0]),
        &SVector::from([10.0]),
    );
    assert_rows_close(&a, &ja, 1e-6);
    assert_rows_close(&SMatrix::<f64, 3, 1>::from(b), &jb, 1e-6);
    // The equilibrium really is one: the file's C has six digits, so the
    // force balance holds to ~1e-5 of the weight, i.e. 1e-4 m/s².
    assert!(model.derivative(&x0, v0).amax() < 1e-4);
}

#[test]
fn rk4_converges_at_fourth_order_on_the_open_loop_module() {
    // A small initial gap error on the unstable open-loop module over 20 ms:
    // smooth, with growth rate ~60 1/s, so RK4's global error shrinks 16×
    // per halving of the step.
    let model = ModuleModel::new(&ModuleParams::cms3());
    let op = model.nominal_point();
    let u = model.holding_voltage(&op);
    let mut x0 = model.state_at(&op);
    x0[0] += 1e-4;
    let run = |h: f64| {
        let steps = (0.02 / h).round() as usize;
        (0..steps).fold(x0, |x, _| rk4_step(|x| model.derivative(x, &u), &x, h))
    };
    let reference = run(1.25e-5);
    let errors: Vec<f64> = [4e-4, 2e-4, 1e-4]
        .iter()
        .map(|&h| (run(h) - reference).fixed_rows::<2>(0).amax())
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        // Fourth order gives 16; the reference's own error and the
        // asymptotic regime allow 12..20.
        assert!(
            (12.0..20.0).contains(&ratio),
            "ratio {ratio} from {errors:?}"
        );
    }
}
