//! The sweep report as `maglev sweep` and `maglev merge` print it: the
//! case table, the double failures by place, the outcome per mode, kind and
//! voltage, the summary with the proof coverage, and the exit code.

use crate::output::{num, Format, Table};
use maglev_model::units::Time;
use maglev_sweep::{self as sweep, CaseResult, SweepReport};
use std::process::ExitCode;

/// 0 when every case agrees, 1 otherwise.
pub fn exit_code(report: &SweepReport) -> ExitCode {
    if report.disagreements().next().is_none() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// Prints the report as a table (with a summary), JSON or CSV.
pub fn print_report(format: Format, report: &SweepReport) -> Result<(), serde_json::Error> {
    if format == Format::Json {
        println!("{}", serde_json::to_string_pretty(report)?);
        return Ok(());
    }
    let table = report_table(report);
    if format == Format::Csv {
        print!("{}", table.to_csv());
        return Ok(());
    }
    print!("{}", table.to_text());
    let pairs = sweep::pairs::summarize(&report.cases);
    if !pairs.is_empty() {
        println!("\nDouble failures by where the two channels sit (a lone module loses: the eigenvalues of the mode(s) it is left in):");
        let proven = report
            .cases
            .iter()
            .any(|c| c.place.is_some() && c.proof.is_some());
        print!("{}", pair_table(&pairs, proven).to_text());
    }
    if let Some(matrix) = outcome_matrix(report) {
        println!("\nSimulated outcome per mode, fault kind and DC-link voltage ((!): the analyses disagree):");
        print!("{}", matrix.to_text());
    }
    println!("\n{}", summary(report));
    Ok(())
}

/// One row per fault kind and place of the double failures; with the
/// coupled vehicle's proven verdicts when the sweep proved.
fn pair_table(rows: &[sweep::pairs::PairRow], proven: bool) -> Table {
    let mut header = vec![
        "kind",
        "where",
        "pairs",
        "levitated",
        "came down",
        "lone module loses",
        "vehicle holds those",
        "vehicle unstable",
    ];
    if proven {
        header.extend(["proven levitated", "proven lost"]);
    }
    header.push("disagree");
    let mut table = Table::new(&header);
    for r in rows {
        let mut row = vec![
            r.kind.name().to_owned(),
            r.place.name().to_owned(),
            r.cases.to_string(),
            r.levitated.to_string(),
            (r.cases - r.levitated).to_string(),
            r.module_loses.to_string(),
            r.vehicle_holds.to_string(),
            r.vehicle_unstable.to_string(),
        ];
        if proven {
            row.extend([r.proven_levitated.to_string(), r.proven_lost.to_string()]);
        }
        row.push(r.disagree.to_string());
        table.push(row);
    }
    table
}

/// One row per case, as printed. A vehicle sweep's cases of actuator-loss
/// kinds also get the coupled vehicle's own linear verdict (`vehicle`,
/// `vehicle max Re`) beside the lone module's (`linear`, `max Re`).
pub fn report_table(report: &SweepReport) -> Table {
    let with_vehicle = report.cases.iter().any(|c| c.vehicle.is_some());
    let mut header = vec!["case", "fault", "kind", "U_dc V", "linear", "max Re"];
    if with_vehicle {
        header.extend(["vehicle", "vehicle max Re"]);
    }
    header.extend([
        "certified",
        "margin",
        "decay",
        "proof",
        "simulated",
        "max dev mm",
        "max A",
        "max V",
        "settle s",
        "contact s",
        "agree",
    ]);
    let mut table = Table::new(&header);
    let opt = |x: Option<f64>, sig| x.map_or("-".to_owned(), |v| num(v, sig));
    let flag = |b: Option<bool>, yes: &str, no: &str| {
        b.map_or("-".to_owned(), |b| if b { yes } else { no }.to_owned())
    };
    for c in &report.cases {
        let mut row = vec![
            c.case.index.to_string(),
            c.label.clone(),
            c.case.fault.kind().name().to_owned(),
            num(c.dc_voltage.v(), 3),
            flag(c.linear_stable, "stable", "unstable"),
            opt(c.max_re, 3),
        ];
        if with_vehicle {
            row.push(match c.vehicle {
                Some(v) if v.max_re.is_none() => "no equilibrium".to_owned(),
                v => flag(v.map(|v| v.stable), "stable", "unstable"),
            });
            row.push(opt(c.vehicle.and_then(|v| v.max_re), 3));
        }
        row.extend([
            flag(c.certified, "yes", "no"),
            opt(c.certificate_margin, 3),
            opt(c.decay_rate, 3),
            c.proof.clone().unwrap_or_else(|| "-".to_owned()),
            c.outcome.as_str().to_owned(),
            num(c.max_gap_deviation_mm, 3),
            num(c.max_current.a(), 3),
            num(c.max_voltage.v(), 3),
            opt(c.settle_time.map(Time::s), 3),
            opt(c.contact_time.map(Time::s), 3),
            if c.agree { "yes" } else { "NO" }.to_owned(),
        ]);
        table.push(row);
    }
    table
}

/// ` Proof coverage: switch open 3 of 16 (1 levitated, 2 lost), ...`, and
/// the proofs' reasons (each once), when the sweep proved.
fn proof_coverage(report: &SweepReport) -> String {
    let coverage = sweep::summary::proof_coverage(&report.cases);
    if coverage.is_empty() {
        return String::new();
    }
    let parts: Vec<String> = coverage
        .iter()
        .map(|k| {
            format!(
                "{} {} of {} ({} levitated, {} lost)",
                k.kind.name(),
                k.levitated + k.lost,
                k.proved,
                k.levitated,
                k.lost
            )
        })
        .collect();
    let mut text = format!(
        "\nProof coverage (proven / proved cases): {}.",
        parts.join("; ")
    );
    for c in report.cases.iter().filter(|c| c.proof.is_some()) {
        if let Some(reason) = &c.proof_reason {
            text.push_str(&format!(
                "\n  {}: {}: {reason}",
                c.label,
                c.proof.as_deref().unwrap_or("")
            ));
        }
    }
    text
}

/// The simulated outcome of every mode under every fault kind and voltage
/// of the report, one row per mode (nominal samples only); `None` when the
/// report has a single kind and voltage.
fn outcome_matrix(report: &SweepReport) -> Option<Table> {
    let matrix = sweep::summary::outcome_matrix(&report.cases)?;
    let headers: Vec<String> = std::iter::once("mode".to_owned())
        .chain(
            matrix
                .columns
                .iter()
                .map(|(k, u)| format!("{} {} V", k.name(), num(u.v(), 3))),
        )
        .collect();
    let mut table = Table::new(&headers.iter().map(String::as_str).collect::<Vec<_>>());
    for (mode, cells) in matrix.modes.iter().zip(&matrix.cells) {
        let mut row = vec![mode.to_string()];
        for cell in cells {
            row.push(cell.map_or("-".to_owned(), |i| {
                let c = &report.cases[i];
                let mark = if c.agree { "" } else { " (!)" };
                format!("{}{mark}", c.outcome.short_str())
            }));
        }
        table.push(row);
    }
    Some(table)
}

/// The counts, the disagreements case by case, and the proof coverage.
pub fn summary(report: &SweepReport) -> String {
    let count = |f: &dyn Fn(&CaseResult) -> bool| report.cases.iter().filter(|c| f(c)).count();
    let levitated = count(&|c| c.outcome == sweep::SimOutcome::Levitated);
    let certified = count(&|c| c.certified == Some(true));
    let mut text = format!(
        "{} cases{}: {levitated} levitated, {} came down; {certified} certified.",
        report.cases.len(),
        report.shard.map_or(String::new(), |s| format!(
            " (shard {s} of {} in all)",
            report.total_cases
        )),
        report.cases.len() - levitated,
    );
    let bad: Vec<&CaseResult> = report.disagreements().collect();
    if bad.is_empty() {
        text.push_str(" The eigenvalues, the certificates and the simulation agree on every case.");
    } else {
        text.push_str(&format!("\nDISAGREEMENT in {} case(s):", bad.len()));
        for c in bad {
            text.push_str(&format!(
                "\n  case {} ({}): {}",
                c.case.index,
                c.label,
                c.disagreement.as_deref().unwrap_or("")
            ));
        }
    }
    text.push_str(&proof_coverage(report));
    text
}
