//! `maglev modes`: the closed-loop eigenvalue verdict of all 16 fault modes.

use super::CmdResult;
use crate::args::{GainArgs, ModuleArgs};
use crate::output::{num, print, Format, Table};
use maglev_control::{linear, seed001};
use maglev_model::module::ModuleModel;
use std::process::ExitCode;

/// Largest real part of `A − αBLK'` (and of `A + ΔA − αBLK'`) for each of
/// the 16 actuator-failure modes of a module, and the verdict.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub module: ModuleArgs,
    #[command(flatten)]
    pub gain: GainArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

pub fn run(args: Args) -> CmdResult {
    let params = args.module.load()?;
    let (gain, alpha) = args.gain.load()?;
    let model = ModuleModel::new(&params);
    let (a, b) = model.linearize(&model.nominal_point());
    let rows = linear::mode_table(&a, &b, &seed001::delta_a(), alpha, &gain);

    let mut table = Table::new(&[
        "mode",
        "failed",
        "seed",
        "max Re (A-aBLK)",
        "max Re (+dA)",
        "verdict",
    ]);
    for r in &rows {
        table.push(vec![
            r.mode.index().to_string(),
            format!(
                "{{{}}}",
                r.failed
                    .iter()
                    .map(|k| k.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            ),
            r.seed_name.unwrap_or("").to_owned(),
            num(r.max_re_nominal, 4),
            num(r.max_re_perturbed, 4),
            if r.stable { "stable" } else { "unstable" }.to_owned(),
        ]);
    }
    print(args.format, &rows, &table)?;
    if args.format == Format::Table {
        let stable = rows.iter().filter(|r| r.stable).count();
        println!(
            "\n{stable} of 16 modes stable (max Re < 0 with and without seed 001's dA); \
             1/s, at a0 = {:.1} mm, i0 = {} A, alpha = {alpha}.",
            params.module.nominal_gap.mm(),
            params.module.nominal_current.a()
        );
    }
    Ok(ExitCode::SUCCESS)
}
