//! `maglev modes`: the closed-loop eigenvalue verdict of all 16 fault modes.

use super::{load_or, CmdResult};
use crate::output::{num, print, Format, Table};
use maglev_control::{linear, seed001};
use maglev_model::module::ModuleModel;
use maglev_model::ModuleParams;
use std::path::PathBuf;
use std::process::ExitCode;

/// Largest real part of `A − αBLK'` (and of `A + ΔA − αBLK'`) for each of
/// the 16 actuator-failure modes of a module, and the verdict.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Module parameter file [default: the shipped CMS-3 module,
    /// assets/params/cms3-module.toml].
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Controller file with a weighted state-feedback gain
    /// [default: seed 001's K' with α = 320].
    #[arg(long, value_name = "FILE")]
    pub controller: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

pub fn run(args: Args) -> CmdResult {
    let params = load_or(
        args.params.as_deref(),
        ModuleParams::cms3,
        ModuleParams::from_toml,
    )?;
    let (gain, alpha) = super::module_gain(args.controller.as_deref())?;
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
            params.module.nominal_gap * 1e3,
            params.module.nominal_current
        );
    }
    Ok(ExitCode::SUCCESS)
}
