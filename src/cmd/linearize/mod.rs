//! `maglev linearize`: the linearized matrices of a parameter set, or the
//! coupled vehicle's eigenvalues per fault case ([`vehicle`]).

mod vehicle;

use super::CmdResult;
use crate::args::flag_value;
use crate::files::load_params;
use crate::output::{num, Format, Table};
use maglev_model::ball_rig::BallRigModel;
use maglev_model::module::ModuleModel;
use maglev_model::point::PointModel;
use maglev_model::{BallRigParams, Gap, ModuleParams, PointParams};
use nalgebra::DMatrix;
use std::path::PathBuf;
use std::process::ExitCode;

/// Print A and B of `ẋ = A Δx + B Δu` at an operating point, with the
/// open-loop eigenvalues; for the vehicle, its closed loop at each fault
/// case's equilibrium, with eigenvalues and mode shapes.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Which model to linearize.
    #[arg(value_enum, default_value_t = Model::Module)]
    pub model: Model,
    /// Parameter file [default: the shipped file of the model].
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Module only: end gaps c1,c2 in mm of the operating point (`--gaps
    /// 7,9`), each magnet carrying a quarter of the load [default: the
    /// seed's a0 = 8 mm, i0 = 26 A].
    #[arg(long, value_name = "C1,C2", value_delimiter = ',', num_args = 1..=2)]
    pub gaps: Option<Vec<f64>>,
    /// Vehicle only: the scenario whose vehicle, law and gap reference are
    /// linearised [default: the 20-point vehicle of --params under seed
    /// 001's law].
    #[arg(long, value_name = "FILE", conflicts_with = "params")]
    pub scenario: Option<PathBuf>,
    /// Vehicle only: one case in detail, `healthy` or a coil break
    /// `MODULE:MAGNET` such as `b2_left:3` [default: the healthy vehicle
    /// and every single coil break, one line each].
    #[arg(long, value_name = "CASE")]
    pub case: Option<String>,
    /// Vehicle only: modes listed per case, slowest first.
    #[arg(long, value_name = "N", default_value_t = 6)]
    pub modes: usize,
    /// Output format (the module, point and ball rig print their matrices
    /// as text, JSON, or their eigenvalues as CSV).
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Print JSON instead of text (`--format json`).
    #[arg(long, conflicts_with = "format")]
    pub json: bool,
}

/// The models `linearize` knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Model {
    /// The 4-magnet module, state [c1, c2, ċ1, ċ2, i1..i4] (seed 001).
    Module,
    /// One suspension point, state [z, ż, i] (seed 000, inferred plant).
    Point,
    /// The ball rig, state [Δx, Δẋ, Δẍ] (seed 002, corrected mass).
    BallRig,
    /// The coupled vehicle (car body, modules, coils, controllers) closed
    /// loop, healthy and after each single coil break.
    Vehicle,
}

#[derive(Debug, serde::Serialize)]
struct Linearization {
    model: String,
    states: Vec<&'static str>,
    /// Row-major.
    a: Vec<Vec<f64>>,
    /// Row-major.
    b: Vec<Vec<f64>>,
    eigenvalues: Vec<[f64; 2]>,
}

pub fn run(args: Args) -> CmdResult {
    let format = if args.json { Format::Json } else { args.format };
    if args.model == Model::Vehicle {
        return vehicle::run(&args, format);
    }
    if args.scenario.is_some() || args.case.is_some() {
        return Err("--scenario and --case are for `linearize vehicle`".into());
    }
    let lin = linearize(&args)?;
    match format {
        Format::Json => println!("{}", serde_json::to_string_pretty(&lin)?),
        Format::Csv => print!("{}", eigenvalue_table(&lin).to_csv()),
        Format::Table => print_text(&lin),
    }
    Ok(ExitCode::SUCCESS)
}

fn eigenvalue_table(lin: &Linearization) -> Table {
    let mut t = Table::new(&["re", "im"]);
    for [re, im] in &lin.eigenvalues {
        t.push(vec![num(*re, 6), num(*im, 6)]);
    }
    t
}

fn print_text(lin: &Linearization) {
    println!("{}", lin.model);
    println!("states: [{}]", lin.states.join(", "));
    println!("A ={:.6e}", matrix(&lin.a));
    println!("B ={:.6e}", matrix(&lin.b));
    let ev: Vec<String> = lin
        .eigenvalues
        .iter()
        .map(|[re, im]| format!("{re:.4}{im:+.4}j"))
        .collect();
    println!("open-loop eigenvalues (1/s): {}", ev.join(", "));
}

fn linearize(args: &Args) -> Result<Linearization, Box<dyn std::error::Error>> {
    let p = args.params.as_deref();
    let (model, states, a, b) = match args.model {
        Model::Module => {
            let params = load_params::<ModuleParams>(p)?;
            let m = ModuleModel::new(&params);
            let op = match args.gaps.as_deref() {
                Some([c1, c2]) => {
                    let gap = maglev_model::contact::NOMINAL_GAP;
                    let mm = maglev_model::config::Range::above(gap.min * 1e3, gap.max * 1e3, "mm");
                    let c1 = flag_value("--gaps", *c1, mm)?;
                    let c2 = flag_value("--gaps", *c2, mm)?;
                    m.balanced_point(Gap::from_mm(c1), Gap::from_mm(c2))
                }
                Some(one) => {
                    let n = one.len();
                    return Err(
                        format!("--gaps: two end gaps C1,C2 in mm expected, got {n}").into(),
                    );
                }
                None => m.nominal_point(),
            };
            let (a, b) = m.linearize(&op);
            let name = format!(
                "{} at c = ({:.3}, {:.3}) mm, i = {:?} A",
                params.name,
                op.ends[0].mm(),
                op.ends[1].mm(),
                op.currents.map(|i| (i.a() * 1e3).round() / 1e3)
            );
            let states = vec!["c1", "c2", "c1'", "c2'", "i1", "i2", "i3", "i4"];
            (name, states, dyn_of(&a), dyn_of(&b))
        }
        Model::Point => {
            let params = load_params::<PointParams>(p)?;
            let (a, b) = PointModel::new(&params).linearize();
            (params.name, vec!["z", "z'", "i"], dyn_of(&a), dyn_of(&b))
        }
        Model::Vehicle => return Err("the vehicle has its own analysis, `vehicle::run`".into()),
        Model::BallRig => {
            let params = load_params::<BallRigParams>(p)?;
            let m = BallRigModel::corrected(&params);
            (
                params.name,
                vec!["dx", "dx'", "dx''"],
                dyn_of(&m.a),
                dyn_of(&m.b),
            )
        }
    };
    let mut eigenvalues: Vec<[f64; 2]> = a
        .complex_eigenvalues()
        .iter()
        .map(|l| [l.re, l.im])
        .collect();
    eigenvalues.sort_by(|x, y| y[0].total_cmp(&x[0]));
    Ok(Linearization {
        model,
        states,
        a: rows(&a),
        b: rows(&b),
        eigenvalues,
    })
}

fn dyn_of<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |r, c| m[(r, c)])
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn matrix(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c])
}
