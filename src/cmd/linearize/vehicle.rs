//! `maglev linearize vehicle`: the coupled vehicle's closed loop at the
//! equilibrium of each fault case, with eigenvalues and mode shapes.
//!
//! The cases are those of `maglev sweep --single-magnet`: the healthy
//! vehicle and a coil break (magnet open) of each magnet in turn.

use super::{rows, Args};
use crate::cmd::CmdResult;
use crate::files::{load_params, load_scenario};
use crate::output::{num, print, Format, Table};
use maglev_model::ModuleParams;
use maglev_sim::linearize::{Analysis, MagnetId, Mode, State, VehicleModel};
use maglev_sim::scenario::Overrides;
use maglev_sim::Setup;
use std::process::ExitCode;

/// Shares below this are left out of a mode's shape (JSON and table).
const SHOWN_SHARE: f64 = 0.005;
/// Shares the table's one-line shape names.
const TABLE_SHARE: f64 = 0.1;

/// One fault case, analysed or refused.
#[derive(Debug, serde::Serialize)]
struct Case {
    /// `healthy` or `b2_left:3`.
    case: String,
    /// The broken coil, if any.
    fault: Option<MagnetId>,
    /// `stable`, `unstable` or `no equilibrium`.
    verdict: &'static str,
    /// Why there is no equilibrium.
    #[serde(skip_serializing_if = "Option::is_none")]
    reason: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    equilibrium: Option<Equilibrium>,
    /// Spectral abscissa (1/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    max_re: Option<f64>,
    /// The slowest modes (largest real part first).
    modes: Vec<ModeRow>,
    /// `--case` only: the states and the row-major Jacobian.
    #[serde(skip_serializing_if = "Option::is_none")]
    states: Option<Vec<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    a: Option<Vec<Vec<f64>>>,
}

#[derive(Debug, serde::Serialize)]
struct Equilibrium {
    /// Per magnet, module-major (mm, A).
    gaps_mm: Vec<f64>,
    currents: Vec<f64>,
    newton_steps: usize,
}

#[derive(Debug, serde::Serialize)]
struct ModeRow {
    re: f64,
    im: f64,
    multiplicity: usize,
    /// `(degree of freedom, share of the kinetic energy)`, largest first.
    shape: Vec<(String, f64)>,
}

pub fn run(args: &Args, format: Format) -> CmdResult {
    let setup = vehicle_setup(args)?;
    let faults = cases(&setup, args.case.as_deref())?;
    let detail = args.case.is_some();
    let results: Vec<Case> = faults
        .into_iter()
        .map(|f| analyse(&setup, f, args.modes, detail))
        .collect::<Result<_, _>>()?;
    let table = if detail {
        mode_table(&results[0])
    } else {
        case_table(&results)
    };
    print(format, &results, &table)?;
    if format == Format::Table {
        println!("\n{}", footer(&setup, &results, detail));
    }
    Ok(ExitCode::SUCCESS)
}

/// The vehicle of `--scenario`, or the 20-point vehicle of `--params`.
fn vehicle_setup(args: &Args) -> Result<Setup, Box<dyn std::error::Error>> {
    let setup = match &args.scenario {
        Some(path) => load_scenario(path, &Overrides::default())?.setup,
        None => {
            let p = load_params::<ModuleParams>(args.params.as_deref())?;
            Setup::train(&p)
        }
    };
    if setup.vehicle.car.is_none() || setup.vehicle.carriers.len() < 2 {
        return Err(format!(
            "linearize vehicle: `{}` is not a vehicle of modules under a car body",
            setup.name
        )
        .into());
    }
    Ok(setup)
}

/// `None` for the healthy vehicle, else the broken coil: every case, or
/// the one `--case` names.
fn cases(setup: &Setup, case: Option<&str>) -> Result<Vec<Option<MagnetId>>, String> {
    let all: Vec<Option<MagnetId>> = std::iter::once(None)
        .chain(
            setup
                .vehicle
                .carriers
                .iter()
                .enumerate()
                .flat_map(|(c, carrier)| {
                    (0..carrier.magnet_x.len()).map(move |j| {
                        Some(MagnetId {
                            carrier: c,
                            magnet: j,
                        })
                    })
                }),
        )
        .collect();
    let Some(name) = case else { return Ok(all) };
    all.into_iter()
        .find(|f| case_name(setup, *f) == name.trim())
        .map(|f| vec![f])
        .ok_or_else(|| {
            format!(
                "--case {name}: no such case (`healthy`, or MODULE:MAGNET such as {})",
                case_name(
                    setup,
                    Some(MagnetId {
                        carrier: 0,
                        magnet: 0
                    })
                )
            )
        })
}

fn case_name(setup: &Setup, fault: Option<MagnetId>) -> String {
    match fault {
        None => "healthy".into(),
        Some(m) => {
            let info = &setup.vehicle.carriers[m.carrier].info;
            format!("b{}_{}:{}", info.bogie, info.side, m.magnet + 1)
        }
    }
}

/// One case: its model, equilibrium and modes; no equilibrium is a
/// verdict, any other refusal an error.
fn analyse(
    setup: &Setup,
    fault: Option<MagnetId>,
    modes: usize,
    detail: bool,
) -> Result<Case, Box<dyn std::error::Error>> {
    use maglev_sim::linearize::LinearizeError;
    let model = VehicleModel::new(setup, &fault.into_iter().collect::<Vec<_>>())?;
    let mut case = Case {
        case: case_name(setup, fault),
        fault,
        verdict: "no equilibrium",
        reason: None,
        equilibrium: None,
        max_re: None,
        modes: Vec::new(),
        states: None,
        a: None,
    };
    let analysis = match model.analyse() {
        Ok(a) => a,
        Err(LinearizeError::NoEquilibrium(why)) => {
            case.reason = Some(why);
            return Ok(case);
        }
        Err(e) => return Err(e.into()),
    };
    case.verdict = if analysis.stable() {
        "stable"
    } else {
        "unstable"
    };
    case.max_re = Some(analysis.max_re());
    case.modes = analysis
        .modes
        .iter()
        .take(modes)
        .map(|m| mode_row(&model, m))
        .collect();
    case.equilibrium = Some(equilibrium(&analysis));
    if detail {
        case.states = Some(
            model
                .states()
                .iter()
                .map(|s| state_name(&model, s))
                .collect(),
        );
        case.a = Some(rows(&analysis.jacobian));
    }
    Ok(case)
}

fn equilibrium(a: &Analysis) -> Equilibrium {
    let e = &a.equilibrium;
    Equilibrium {
        gaps_mm: e.gaps.iter().map(|g| g.mm()).collect(),
        currents: e.currents.iter().map(|i| i.a()).collect(),
        newton_steps: e.steps,
    }
}

fn mode_row(model: &VehicleModel, m: &Mode) -> ModeRow {
    ModeRow {
        re: m.eigenvalue[0],
        im: m.eigenvalue[1],
        multiplicity: m.multiplicity,
        shape: m
            .participation
            .iter()
            .filter(|(_, s)| *s >= SHOWN_SHARE)
            .map(|(d, s)| (model.dof_name(d), *s))
            .collect(),
    }
}

fn state_name(model: &VehicleModel, s: &State) -> String {
    match s {
        State::Position(d) => model.dof_name(d),
        State::Velocity(d) => format!("{}'", model.dof_name(d)),
        State::Current(m) => format!("{} i", model.magnet_name(m)),
    }
}

/// `car heave 71%, b2_left heave 12%`: the shares of at least `min`.
fn shape(m: &ModeRow, min: f64) -> String {
    let parts: Vec<String> = m
        .shape
        .iter()
        .filter(|(_, s)| *s >= min)
        .map(|(d, s)| format!("{d} {:.0}%", s * 100.0))
        .collect();
    if parts.is_empty() {
        "(no motion)".into()
    } else {
        parts.join(", ")
    }
}

fn eigenvalue(m: &ModeRow) -> String {
    if m.im == 0.0 {
        num(m.re, 4)
    } else {
        format!("{}±{}j", num(m.re, 4), num(m.im, 4))
    }
}

/// One line per case: the equilibrium's gap range, the slowest mode.
fn case_table(cases: &[Case]) -> Table {
    let mut t = Table::new(&[
        "case",
        "min gap (mm)",
        "max gap (mm)",
        "max i (A)",
        "max Re (1/s)",
        "slowest eigenvalue (1/s)",
        "x",
        "moves",
        "verdict",
    ]);
    for c in cases {
        let (lo, hi, i) = c.equilibrium.as_ref().map_or((None, None, None), |e| {
            let fold = |f: fn(f64, f64) -> f64, init| e.gaps_mm.iter().copied().fold(init, f);
            (
                Some(fold(f64::min, f64::INFINITY)),
                Some(fold(f64::max, f64::NEG_INFINITY)),
                e.currents.iter().copied().reduce(f64::max),
            )
        });
        let cell = |x: Option<f64>, sig| x.map_or_else(String::new, |x| num(x, sig));
        let slowest = c.modes.first();
        t.push(vec![
            c.case.clone(),
            cell(lo, 4),
            cell(hi, 4),
            cell(i, 4),
            cell(c.max_re, 4),
            slowest.map_or_else(String::new, eigenvalue),
            slowest.map_or_else(String::new, |m| m.multiplicity.to_string()),
            slowest.map_or_else(
                || c.reason.clone().unwrap_or_default(),
                |m| shape(m, TABLE_SHARE),
            ),
            c.verdict.to_owned(),
        ]);
    }
    t
}

/// One line per mode of one case.
fn mode_table(case: &Case) -> Table {
    let mut t = Table::new(&[
        "re (1/s)",
        "im (1/s)",
        "x",
        "moves (share of kinetic energy)",
    ]);
    for m in &case.modes {
        t.push(vec![
            num(m.re, 5),
            num(m.im, 5),
            m.multiplicity.to_string(),
            shape(m, 0.05),
        ]);
    }
    t
}

fn footer(setup: &Setup, cases: &[Case], detail: bool) -> String {
    let law = setup.law.name();
    let gap = setup.gap_reference.mm();
    if detail {
        let c = &cases[0];
        return match &c.reason {
            Some(why) => format!("{}: no equilibrium: {why}.", c.case),
            None => format!(
                "{}: {} (max Re {} 1/s), {law}, reference {gap:.1} mm; x: multiplicity.",
                c.case,
                c.verdict,
                c.max_re.map_or_else(String::new, |r| num(r, 4))
            ),
        };
    }
    let stable = cases.iter().filter(|c| c.verdict == "stable").count();
    let none = cases
        .iter()
        .filter(|c| c.verdict == "no equilibrium")
        .count();
    format!(
        "{stable} of {} cases linearly stable, {none} without a levitated equilibrium \
         ({law}, reference {gap:.1} mm; coil breaks as `sweep --single-magnet`); \
         x: multiplicity of the slowest eigenvalue, moves: its shares of kinetic energy >= 10 %.",
        cases.len()
    )
}
