//! `maglev step`: time responses of the reduced single-point models.

use super::CmdResult;
use crate::files::load_params;
use crate::output::{num, print, Format, Table};
use maglev_control::double_loop::DoubleLoopGains;
use maglev_control::place;
use maglev_control::response::{ball_rig_step, point_lift_off, LiftOffOutcome, StepMetrics};
use maglev_model::ball_rig::BallRigModel;
use maglev_model::point::PointModel;
use maglev_model::units::Gap;
use maglev_model::{BallRigParams, PointParams};
use std::path::PathBuf;
use std::process::ExitCode;

/// Reference steps of the reduced models: seed 002's PI loop on the ball rig
/// (1 mm step) and seed 000's double loop lifting the point from its skids at
/// 16 mm to 8 mm, with original and optimized gains, unsaturated and at the
/// ±U_dc output limit. Prints settling time (2 % band), overshoot,
/// steady-state error, peak voltage, closest approach to the rail and the
/// outcome.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Which experiment to run.
    #[arg(value_enum, default_value_t = Experiment::All)]
    pub experiment: Experiment,
    /// Point parameter file [default: assets/params/nudt-point.toml].
    #[arg(long, value_name = "FILE")]
    pub point_params: Option<PathBuf>,
    /// Ball-rig parameter file [default: assets/params/ball-rig.toml].
    #[arg(long, value_name = "FILE")]
    pub ball_params: Option<PathBuf>,
    /// Chopper of the point: two-quadrant (the seeds', i ≥ 0) or
    /// four-quadrant (the current may reverse).
    #[arg(long, value_enum, default_value_t = Chopper::TwoQuadrant)]
    pub chopper: Chopper,
    /// Simulated time (s).
    #[arg(long, default_value_t = 1.0)]
    pub duration: f64,
    /// Integration step (s); the controller runs at every step.
    #[arg(long, default_value_t = 1e-5)]
    pub dt: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// The experiments of `maglev step`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Experiment {
    All,
    /// Seed 002's ball rig, PI state feedback, 1 mm reference step.
    BallRig,
    /// Seed 000's point, double loop, lift-off 16 -> 8 mm.
    Point,
}

/// The chopper topology of the point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Chopper {
    TwoQuadrant,
    FourQuadrant,
}

#[derive(Debug, serde::Serialize)]
struct Case {
    case: String,
    #[serde(flatten)]
    metrics: StepMetrics,
    /// Closest gap, for the lift-offs.
    min_gap: Option<Gap>,
    outcome: String,
}

pub fn run(args: Args) -> CmdResult {
    if !(args.dt > 0.0 && args.dt <= 1e-3 && args.duration > 0.0 && args.duration <= 100.0) {
        return Err(format!(
            "--dt must be in (0, 1e-3] s and --duration in (0, 100] s, got dt = {} and duration = {}",
            args.dt, args.duration
        )
        .into());
    }
    let mut cases = Vec::new();
    if args.experiment != Experiment::Point {
        cases.push(ball_rig_case(&args)?);
    }
    if args.experiment != Experiment::BallRig {
        cases.extend(point_cases(&args)?);
    }
    let mut table = Table::new(&[
        "case",
        "settling s",
        "overshoot %",
        "ss error mm",
        "peak V",
        "min gap mm",
        "outcome",
    ]);
    for c in &cases {
        table.push(vec![
            c.case.clone(),
            c.metrics
                .settling_time
                .map_or("never".into(), |t| num(t.s(), 3)),
            num(c.metrics.overshoot_percent, 3),
            num(c.metrics.steady_state_error.mm(), 3),
            num(c.metrics.peak_voltage.v(), 4),
            c.min_gap.map_or("-".into(), |g| num(g.mm(), 3)),
            c.outcome.clone(),
        ]);
    }
    print(args.format, &cases, &table)?;
    Ok(ExitCode::SUCCESS)
}

fn ball_rig_case(args: &Args) -> Result<Case, Box<dyn std::error::Error>> {
    let p = load_params::<BallRigParams>(args.ball_params.as_deref())?;
    let model = BallRigModel::corrected(&p);
    let gains = place::place_pi(&model.a, &model.b, &place::seed002_poles())?;
    let (_, metrics) = ball_rig_step(&model, &gains, 1e-3, args.duration, args.dt);
    Ok(Case {
        case: "ball rig, PI, 1 mm step".into(),
        outcome: if metrics.settling_time.is_some() {
            "settled"
        } else {
            "not settled"
        }
        .into(),
        metrics,
        min_gap: None,
    })
}

fn point_cases(args: &Args) -> Result<Vec<Case>, Box<dyn std::error::Error>> {
    let p = load_params::<PointParams>(args.point_params.as_deref())?;
    let model = PointModel {
        current_reverses: args.chopper == Chopper::FourQuadrant,
        ..PointModel::new(&p)
    };
    let target = p.nominal_gap.m();
    let mut cases = Vec::new();
    for (name, gains) in [
        ("original", DoubleLoopGains::SEED000_ORIGINAL),
        ("optimized", DoubleLoopGains::SEED000_OPTIMIZED),
    ] {
        for u_max in [None, Some(p.dc_voltage)] {
            let r = point_lift_off(&model, gains, u_max, target, args.duration, args.dt);
            let limit = u_max.map_or("unsaturated".into(), |u| format!("±{} V", u.v()));
            let outcome = match (r.outcome, r.rail_strike_at) {
                (LiftOffOutcome::RailStrike, Some(t)) => format!("rail strike at {:.4} s", t.s()),
                (LiftOffOutcome::Levitated, _) => "levitated".into(),
                (LiftOffOutcome::OnSkids, _) => "on skids".into(),
                _ => "not settled".into(),
            };
            cases.push(Case {
                case: format!(
                    "point {} -> {} mm, {name} gains, {limit}",
                    p.skid_gap.mm(),
                    target * 1e3
                ),
                metrics: r.metrics,
                min_gap: Some(r.min_gap),
                outcome,
            });
        }
    }
    Ok(cases)
}
