//! `maglev ellipsoid`: seed 000's attraction ellipsoid under output
//! saturation, its grid search over (kp, kd), and the largest invariant
//! ellipsoid by LMI.

use super::CmdResult;
use crate::args::flag_value;
use crate::files::load_params;
use crate::output::{num, print, Format, Table};
use maglev_control::double_loop::DoubleLoopGains;
use maglev_model::config::Range;
use maglev_model::contact::RUNAWAY_GAP;
use maglev_model::point::PointModel;
use maglev_model::{PointParams, Voltage};
use maglev_robust::ellipsoid::{report, Case, Grid, Report, SaturatedPlant};
use maglev_robust::ellipsoid_bounds;
use std::path::PathBuf;
use std::process::ExitCode;

/// Seed 000's saturation analysis of one suspension point (u = K x,
/// K = [kp, kd, -kc], |u| <= u_m): the ellipsoid of (A+BK)'P + P(A+BK) + I = 0
/// on a grid around the seed's gains, in SI and in mm, and the largest
/// invariant ellipsoid by LMI (Hu-Lin), compared.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Single-point parameter file [default: the shipped NUDT point,
    /// assets/params/nudt-point.toml (inferred plant)].
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Grid size n: (n + 1) x (n + 1) points, i, j = 0..=n.
    #[arg(long, default_value_t = 100)]
    pub n: usize,
    /// kp step (seed: 1000).
    #[arg(long, default_value_t = 1000.0)]
    pub alpha: f64,
    /// kd step (seed: 200).
    #[arg(long, default_value_t = 200.0)]
    pub beta: f64,
    /// Grid centre kp [default: seed 000's 1.7424e6].
    #[arg(long)]
    pub kp0: Option<f64>,
    /// Grid centre kd [default: seed 000's 2.029e4].
    #[arg(long)]
    pub kd0: Option<f64>,
    /// Current gain kc [default: seed 000's 358.6].
    #[arg(long)]
    pub kc: Option<f64>,
    /// Output saturation u_m (V) [default: the parameter file's dc_voltage].
    #[arg(long, value_name = "VOLTS")]
    pub u_max: Option<f64>,
    /// Largest |gap deviation| of the bounded LMI ellipsoids (mm)
    /// [default: nominal gap, i.e. rail to skids around 8 mm].
    #[arg(long, value_name = "MM")]
    pub gap_bound: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

pub fn run(args: Args) -> CmdResult {
    let params = load_params::<PointParams>(args.params.as_deref())?;
    let model = PointModel::new(&params);
    let u_max = args.u_max.unwrap_or(params.dc_voltage.v());
    let seed = DoubleLoopGains::SEED000_ORIGINAL;
    let grid = Grid {
        kp0: args.kp0.unwrap_or(seed.kp),
        kd0: args.kd0.unwrap_or(seed.kd),
        kc: args.kc.unwrap_or(seed.kc),
        n: args.n,
        alpha: args.alpha,
        beta: args.beta,
    };
    for (name, v) in [
        ("--alpha", grid.alpha),
        ("--beta", grid.beta),
        ("--u-max", u_max),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("{name} must be positive, got {v}").into());
        }
    }
    if grid.n == 0 || grid.n > 2000 {
        return Err(format!("--n must be in 1..=2000, got {}", grid.n).into());
    }
    flag_value("--kc", grid.kc, Range::FINITE)?;
    let gap_bound = match args.gap_bound {
        Some(mm) => flag_value("--gap-bound", mm, Range::positive(1e3 * RUNAWAY_GAP, "mm"))? * 1e-3,
        None => params.nominal_gap.m(),
    };
    let bounds = ellipsoid_bounds::physical(&model, gap_bound);
    let plant = SaturatedPlant::point(&model, Voltage::from_v(u_max));
    let r = report(&plant, &grid, &bounds)?;
    print(args.format, &r, &table(&r))?;
    if args.format == Format::Table {
        println!("{}", footer(&r));
    }
    Ok(ExitCode::SUCCESS)
}

fn table(r: &Report) -> Table {
    let mut t = Table::new(&[
        "case",
        "kp",
        "kd",
        "kc",
        "lmin(E) SI",
        "V seed SI",
        "V seed mm",
        "V LMI SI",
        "V LMI box SI",
    ]);
    for c in &r.cases {
        t.push(row(c));
    }
    t
}

fn row(c: &Case) -> Vec<String> {
    let opt = |v: Option<f64>| v.map_or("-".to_owned(), |x| num(x, 4));
    vec![
        c.name.clone(),
        num(c.kp, 5),
        num(c.kd, 5),
        num(c.kc, 4),
        opt(c.seed_si.map(|e| e.lambda_min_e)),
        opt(c.seed_si.map(|e| e.volume)),
        opt(c.seed_scaled.map(|e| e.volume)),
        opt(c.lmi.as_ref().filter(|e| e.verified).map(|e| e.volume_si)),
        opt(c
            .lmi_box
            .as_ref()
            .filter(|e| e.verified)
            .map(|e| e.volume_si)),
    ]
}

fn footer(r: &Report) -> String {
    let g = &r.grid;
    let mut lines = vec![
        String::new(),
        format!(
            "grid: kp = {:.5e} + (i - {})·{}, kd = {:.5e} + (j - {})·{}, i, j = 0..={}; kc = {}; u_m = {} V. \
             {} of {} grid points Hurwitz (SI), any globally stable (lmin(E) >= -1): {}.",
            g.kp0,
            g.n / 2,
            g.alpha,
            g.kd0,
            g.n / 2,
            g.beta,
            g.n,
            g.kc,
            r.u_max.v(),
            r.grid_si.stable_points,
            r.grid_si.points,
            if r.grid_si.any_globally_stable { "yes" } else { "no" }
        ),
        "V: volume of the ellipsoid; SI in m·(m/s)·A, mm in mm·(mm/s)·A. V seed: seed 000's recipe \
         (P from the Lyapunov equation with +I in those units). V LMI: the largest contractively \
         invariant ellipsoid (Hu-Lin, |Hx| <= u_m on it, max det Q), unit-independent; box: inside \
         |dz| <= gap bound and |di| <= i_e."
            .to_owned(),
        "Differences to seed 000:".to_owned(),
    ];
    lines.extend(r.notes.iter().map(|n| format!("  - {n}")));
    lines.join("\n")
}
