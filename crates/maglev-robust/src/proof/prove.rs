//! The proof of one case: boxes and decay rates searched for a certificate
//! that the check proves; the transient into a certified set when none
//! holds the state at the fault.

use super::case::{proven_kind, ProofCase};
use super::check::{self, CheckReport};
use super::enclosure::{self, Layout, ProofBox, Voltages};
use super::entry::{self, CertifiedSet};
use super::options::ProofOptions;
use super::pose::{pose, targets, Enclosed, Posing};
use super::report::{ProofError, ProofReport};
use super::verdict::Verdict;
use super::{lmi, transient, unstable};
use maglev_control::chopper::FaultKind;
use maglev_control::{FaultMode, ModuleGain};
use maglev_model::module::ModuleModel;
use maglev_model::units::Voltage;
use rayon::prelude::*;
use std::time::Instant;

/// Proves one case (see the module documentation): poses it (`pose`),
/// then, for each box (fitted to the state at the fault first, then plain)
/// and decay rate, encloses the loop, solves the LMI and checks the
/// certificate, until one proves the transient; when none does and
/// [`ProofOptions::reach`] asks for it, integrates the transient into the
/// certified sets found (`entry`).
pub fn prove(
    model: &ModuleModel,
    gain: &ModuleGain,
    alpha: f64,
    case: &ProofCase,
    opts: &ProofOptions,
) -> Result<ProofReport, ProofError> {
    let start = Instant::now();
    let mut report = ProofReport {
        case: *case,
        verdict: Verdict::NotProven {
            reason: String::new(),
        },
        equilibrium_mm: None,
        proof_box: None,
        check: None,
        certificate: None,
        reach: None,
        solves: 0,
        lmis: Vec::new(),
        seconds: 0.0,
    };
    let done = |mut r: ProofReport, v: Verdict| {
        r.verdict = v;
        r.seconds = start.elapsed().as_secs_f64();
        Ok(r)
    };
    let posed = match pose(model, gain, alpha, case, &opts.spread)? {
        Posing::Decided(v) => return done(report, v),
        Posing::Posed(p) => p,
    };
    report.equilibrium_mm = Some(posed.equilibrium_mm);
    let layout = &posed.layout;
    let lift = posed.lift();
    let mut best: Option<(f64, String)> = None;
    // Every certified set found, for the validated transient below.
    let mut sets: Vec<CertifiedSet> = Vec::new();
    let note = |best: &mut Option<(f64, String)>, score: f64, why: String| {
        if best.as_ref().is_none_or(|(s, _)| score < *s) {
            *best = Some((score, why));
        }
    };
    // Boxes fitted to the fault-instant state first; then, to measure by
    // what factor that state lies outside the best set that can be
    // certified, plain boxes (the fault state need not fit in them).
    //
    // Under gate-drive loss with the validated transient, the plain boxes
    // are also solved for the state alone (no lift in the objective): the
    // coil is de-excited within ψ0/U_dc (13 ms at 330 V), and the transient
    // then needs the sets a coil break's would, which the objective with
    // the lift shapes otherwise. Every such set is checked with the case's
    // own transient like any other.
    let nonzero_reach = posed.reach.iter().any(|r| *r > 0.0);
    let de_excites = opts.reach.is_some() && posed.kind == FaultKind::GateDriveLoss;
    let plain = |ignore_lift: bool| {
        opts.fallback_scales
            .iter()
            .filter(move |_| nonzero_reach)
            .map(move |&s| (s, false, ignore_lift))
    };
    let attempts: Vec<(f64, bool, bool)> = opts
        .box_scales
        .iter()
        .map(|&s| (s, true, false))
        .chain(plain(false))
        .chain(plain(true).filter(|_| de_excites))
        .collect();
    for (scale, fit, ignore_lift) in attempts {
        let Enclosed {
            bx,
            sys,
            fault_state: e0,
            window,
        } = match posed.enclosed(
            model,
            opts,
            case.dc_voltage.v(),
            (scale, fit),
            Voltages::Commanded,
        ) {
            Ok(e) => e,
            Err(e) => {
                note(&mut best, f64::INFINITY, format!("box ×{scale}: {}", e.0));
                continue;
            }
        };
        let tr = check::Transient {
            fault_state: e0.clone(),
            fault_set: None,
            lift: lift.clone(),
            window,
        };
        for &lambda in &opts.decay_rates {
            // Its certificate could not pass the check (score ∞), and a
            // failure never displaces the reason and check already kept:
            // the solve would change nothing.
            if best.is_some()
                && report.check.is_some()
                && unstable::unsaturated_vertex_fails(&sys, lambda)
            {
                continue;
            }
            let phi = transient::phi_bound(window, lambda);
            // The objective's window (the check's is always the case's).
            let phi_objective = if ignore_lift { 0.0 } else { phi };
            let mut split = if phi_objective > 0.0 { 0.5 } else { 1.0 };
            for _round in 0..2 {
                let targets = targets(&e0, &sys, &lift, split, lambda, phi_objective);
                report.solves += 1;
                let data = lmi::LmiData::new(&sys, lambda, &targets);
                let prop = lmi::solve(&data, opts.solver);
                if opts.record_lmis {
                    report.lmis.push(data);
                }
                let prop = match prop {
                    Ok(p) => p,
                    Err(e) => {
                        note(&mut best, f64::INFINITY, format!("solver: {e}"));
                        break;
                    }
                };
                let rep = check::check(&sys, &prop.cert, &tr);
                let label = match (fit, ignore_lift) {
                    (true, _) => format!("box ×{scale} fitted to the fault state"),
                    (false, false) => format!("plain box ×{scale}"),
                    (false, true) => format!("plain box ×{scale} (shaped without the lift)"),
                };
                // Kept only for the validated transient, which alone uses them.
                if opts.reach.is_some() && rep.set_certified() && !rep.proven() {
                    sets.push(CertifiedSet {
                        sys: sys.clone(),
                        cert: prop.cert.clone(),
                        bx: bx.clone(),
                        window,
                        label: label.clone(),
                    });
                }
                let score = if rep.set_certified() {
                    rep.bound
                } else {
                    f64::INFINITY
                };
                let why = describe_failure(&rep, &sys, &prop.status, &label, lambda);
                if report.check.as_ref().is_none_or(|c: &CheckReport| {
                    score
                        < if c.set_certified() {
                            c.bound
                        } else {
                            f64::INFINITY
                        }
                }) || report.check.is_none()
                {
                    report.check = Some(rep.clone());
                    report.certificate = Some(prop.cert.clone());
                    report.proof_box = Some(bx.clone());
                }
                if rep.proven() {
                    let about = if posed.centre.per_parameter.is_some() {
                        " about each plant's own equilibrium (Krawczyk's box over the spread)"
                    } else {
                        ""
                    };
                    let reason = format!(
                        "certified ellipsoid{about} in the box {} (decay {lambda} 1/s); the \
                         transient stays at √V ≤ {:.3} < 1",
                        describe_box(layout, &bx),
                        rep.bound
                    );
                    report.check = Some(rep);
                    report.certificate = Some(prop.cert);
                    report.proof_box = Some(bx.clone());
                    return done(report, Verdict::ProvenLevitated { reason });
                }
                note(&mut best, score, why);
                // Re-split between the state and the lift from the check.
                if phi_objective > 0.0 && rep.set_certified() {
                    let a = rep.fault_level.max(rep.residual_level / lambda);
                    let b = rep.lift_level * phi;
                    let next = if a + b > 0.0 {
                        (a / (a + b)).clamp(0.05, 0.95)
                    } else {
                        split
                    };
                    // A split the check returns unchanged (to round-off,
                    // far below the solver's 1e-8) poses the same LMIs.
                    if (next - split).abs() > 1e-9 {
                        split = next;
                        continue;
                    }
                }
                break;
            }
        }
    }
    let reason = best.map_or("no box tried".to_owned(), |(_, w)| w);
    // The validated transient's field has every working bridge at ±U_dc.
    let transient_modelled = posed.one_way.is_empty();
    let Some(reach_opts) = opts
        .reach
        .as_ref()
        .filter(|_| nonzero_reach && transient_modelled)
    else {
        return done(report, Verdict::NotProven { reason });
    };
    // No certified set holds the fault-instant state: enclose the
    // transient itself until it enters one (or strikes the rail).
    let (verdict, reached) = entry::transient(
        model,
        &posed,
        &sets,
        (case, opts, reach_opts),
        &mut report,
        reason,
    );
    report.reach = Some(reached);
    done(report, verdict)
}

/// `c1 ±1.20 mm, …` for the beam states of a box.
fn describe_box(layout: &Layout, bx: &ProofBox) -> String {
    (0..4 + layout.nw())
        .map(|s| {
            let (v, unit) = match s {
                0..=3 => (bx.half[s] * 1e3, if s < 2 { "mm" } else { "mm/s" }),
                _ => (bx.half[s], "A"),
            };
            format!("{} ±{v:.2} {unit}", layout.name(s))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn describe_failure(
    rep: &CheckReport,
    sys: &enclosure::UncertainSystem,
    status: &str,
    label: &str,
    lambda: f64,
) -> String {
    let at = format!("{label}, λ = {lambda}");
    if !rep.q_positive {
        return format!("{at}: no certificate (solver: {status}; Q not positive definite)");
    }
    if let Some(v) = rep.failed_vertex {
        let sat: Vec<String> = sys
            .layout
            .working
            .iter()
            .enumerate()
            .filter(|(k, _)| v & (1 << k) != 0)
            .map(|(_, j)| (j + 1).to_string())
            .collect();
        let vertex = if sat.is_empty() {
            "the unsaturated vertex (u = u* + K e)".to_owned()
        } else {
            format!("the vertex where magnets {{{}}} saturate", sat.join(","))
        };
        return format!(
            "{at}: no certificate (solver: {status}); the Lyapunov LMI fails at {vertex} \
             on the enclosure of the box"
        );
    }
    if !rep.in_box || !rep.in_linear_region {
        return format!("{at}: the ellipsoid leaves the box or the linear region of H");
    }
    format!(
        "{at}: the state at the fault lies outside the certified set by a factor {:.2} \
         (fault state {:.2}, residual drift {:.2e}, failed lift {:.2})",
        rep.bound,
        rep.fault_level,
        rep.residual_level / lambda,
        rep.lift_level * rep.window_integral
    )
}

/// [`prove`] for the 16 modes × `kinds` at one `U_dc`, in parallel. Cases
/// that are proven alike (the healthy mode under every kind) are proven
/// once and the report is copied.
pub fn prove_all(
    model: &ModuleModel,
    gain: &ModuleGain,
    alpha: f64,
    dc_voltage: f64,
    kinds: &[FaultKind],
    opts: &ProofOptions,
) -> Result<Vec<ProofReport>, ProofError> {
    let cases: Vec<ProofCase> = FaultMode::all()
        .flat_map(|mode| {
            kinds.iter().map(move |&kind| ProofCase {
                mode,
                kind,
                dc_voltage: Voltage::from_v(dc_voltage),
            })
        })
        .collect();
    let proven_as = |c: &ProofCase| ProofCase {
        kind: proven_kind(c),
        ..*c
    };
    let mut distinct: Vec<ProofCase> = Vec::new();
    for c in cases.iter().map(proven_as) {
        if !distinct.contains(&c) {
            distinct.push(c);
        }
    }
    let reports: Vec<ProofReport> = distinct
        .par_iter()
        .map(|c| prove(model, gain, alpha, c, opts))
        .collect::<Result<_, _>>()?;
    Ok(cases
        .iter()
        .map(|c| {
            let at = distinct.iter().position(|d| *d == proven_as(c));
            let mut r = reports[at.expect("every case has its distinct one")].clone();
            r.case = *c;
            r
        })
        .collect())
}
