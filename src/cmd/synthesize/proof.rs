//! `maglev synthesize --prove`: the weighted gain that the proof certifies
//! best under the harshest fault kinds, and the free-gain relaxation that
//! bounds what any gain can certify.

use crate::args::mode_kinds;
use crate::cmd::CmdResult;
use crate::output::{num, print, Format, Table};
use maglev_control::chopper::FaultKind;
use maglev_control::file::ControllerFile;
use maglev_control::FaultMode;
use maglev_model::module::ModuleModel;
use maglev_model::params::Protection;
use maglev_robust::proof::synthesis::{Bound, Relaxation};
use maglev_robust::proof::ProofReport;
use maglev_robust::proof_batch::{design_at, AtVoltage};
use maglev_robust::synthesis::tolerable_modes;
use maglev_robust::synthesis_pick::list;
use std::path::Path;
use std::process::ExitCode;

/// The cases `synthesize --prove` designs for.
#[derive(Debug, clap::Args)]
pub struct ProofArgs {
    /// With --prove: the fault kinds designed for (the `--mode-kind` names
    /// of `sweep` and `certify`).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "KIND,..",
        default_value = "magnet-open,gate-drive-loss"
    )]
    pub proof_kinds: Vec<String>,
    /// With --prove: DC-link voltages (V); each gets its relaxation and its
    /// own search; the gain written is the best at the first.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "V,..",
        default_value = "330"
    )]
    pub proof_udc: Vec<f64>,
    /// With --prove: most gains the search judges per voltage (each is
    /// proven on every case).
    #[arg(long, default_value_t = 24, value_name = "N")]
    pub evaluations: usize,
    /// With --prove: judge each gain with the validated transient too
    /// (`certify --prove-transient`), where no certificate holds the state
    /// at the fault. Tens of seconds per case and gain.
    #[arg(long)]
    pub prove_transient: bool,
}

/// `synthesize --prove` for `modes` (none: the tolerable ones), writing
/// the gain to `out` (none: standard error) and the report in `format`.
pub fn run(
    args: &ProofArgs,
    modes: &[FaultMode],
    out: Option<&Path>,
    format: Format,
    model: &ModuleModel,
    protection: &Protection,
) -> CmdResult {
    let kinds = mode_kinds(&args.proof_kinds)?;
    if let Some(u) = args
        .proof_udc
        .iter()
        .find(|u| !(u.is_finite() && **u > 0.0))
    {
        return Err(format!("--proof-udc: {u} V is not a positive DC-link voltage").into());
    }
    if args.evaluations == 0 {
        return Err("--evaluations must be at least 1".into());
    }
    let modes = if modes.is_empty() {
        tolerable_modes()
    } else {
        modes.to_vec()
    };
    let transient = args.prove_transient.then_some(protection);
    let outcomes = args
        .proof_udc
        .iter()
        .map(|&u| design_at(model, &modes, &kinds, u, args.evaluations, transient))
        .collect::<Result<Vec<_>, _>>()?;
    let first = &outcomes[0];
    let best = &first.search.best;
    let (gain, alpha) = first.best_gain();
    let file = ControllerFile::weighted(
        format!(
            "seed 001's K' scaled for the proof at {} V (gaps x{}, rates x{}, currents x{})",
            first.dc_voltage.v(),
            num(best.scales.gap, 4),
            num(best.scales.rate, 4),
            num(best.scales.current, 4)
        ),
        alpha,
        &gain,
        Some(notes(first, &kinds, &modes, args.prove_transient)),
    );
    let mut text = String::new();
    for o in &outcomes {
        text.push_str(&format!(
            "\n## U_dc = {} V\n{}{}\n",
            o.dc_voltage.v(),
            table(o).to_text(),
            summary(o)
        ));
    }
    if format == Format::Table {
        print!("{text}");
    } else {
        print(format, &outcomes, &table(first))?;
    }
    match out {
        Some(path) => {
            maglev_sim::atomic::write_atomic(path, file.to_toml().as_bytes())?;
            eprintln!("wrote {}", path.display());
        }
        None => eprint!("{}", file.to_toml()),
    }
    if best.proven == best.reports.len() {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "warning: the written gain is proven levitated in {} of {} cases",
            best.proven,
            best.reports.len()
        );
        Ok(ExitCode::from(1))
    }
}

/// `proven`, `lost` or the factor outside the certified set.
fn cell(r: &ProofReport) -> String {
    match &r.verdict {
        v if v.is_levitated() => "levitated".to_owned(),
        v if v.is_lost() => "lost".to_owned(),
        _ => match r.check.as_ref().filter(|c| c.set_certified()) {
            Some(c) => format!("x{}", num(c.bound, 3)),
            None => "no set".to_owned(),
        },
    }
}

fn table(o: &AtVoltage) -> Table {
    let mut t = Table::new(&["mode", "kind", "any gain >=", "K'", "best"]);
    for ((rx, k), b) in o
        .relaxations
        .iter()
        .zip(&o.search.start.reports)
        .zip(&o.search.best.reports)
    {
        t.push(vec![
            rx.case.mode.index().to_string(),
            rx.case.kind.name().to_owned(),
            relaxed(rx),
            cell(k),
            cell(b),
        ]);
    }
    t
}

/// What the relaxation allows any gain: `-` (decided without one), the
/// lowest level over the attempts the solver settled with how many of all
/// settled (`26.3 (3/8)`), `infeasible` (every attempt infeasible), or
/// `unsettled (0/8)`.
fn relaxed(rx: &Relaxation) -> String {
    if rx.decided.is_some() {
        return "-".to_owned();
    }
    let settled = rx
        .attempts
        .iter()
        .filter(|a| !matches!(a.bound, Bound::Unsettled(_)))
        .count();
    let of = format!("({settled}/{})", rx.attempts.len());
    match rx.lowest_level() {
        Some(l) => format!("{} {of}", num(l, 3)),
        None if rx.excludes_every_gain() => "infeasible".to_owned(),
        None => format!("unsettled {of}"),
    }
}

fn summary(o: &AtVoltage) -> String {
    let open: Vec<&Relaxation> = o
        .relaxations
        .iter()
        .filter(|r| r.decided.is_none())
        .collect();
    let excluded = open.iter().filter(|r| r.excludes_every_gain()).count();
    let possible = open
        .iter()
        .filter(|r| r.lowest_level().is_some_and(|l| l < 1.0))
        .count();
    let b = &o.search.best;
    format!(
        "any gain >=: the free-gain relaxation's lowest certifiable level of the fault transient \
         over the boxes and decay rates the solver settled (settled/tried; >= 1 or infeasible on \
         every box: no gain of any structure has a certificate there); of \
         the {} cases that need a certificate, {excluded} are out of every gain's reach and \
         {possible} within it. K' proves {} levitated; the best weighted gain found (gaps x{}, \
         rates x{}, currents x{}; {} gains judged) proves {}.",
        open.len(),
        o.search.start.proven,
        num(b.scales.gap, 4),
        num(b.scales.rate, 4),
        num(b.scales.current, 4),
        o.search.history.len(),
        b.proven
    )
}

fn notes(o: &AtVoltage, kinds: &[FaultKind], modes: &[FaultMode], transient: bool) -> String {
    let names: Vec<&str> = kinds.iter().map(|k| k.name()).collect();
    format!(
        "Made by `maglev synthesize --prove{}` for modes {} under {} at {} V: {}",
        if transient { " --prove-transient" } else { "" },
        list(modes),
        names.join(", "),
        o.dc_voltage.v(),
        summary(o)
    )
}
