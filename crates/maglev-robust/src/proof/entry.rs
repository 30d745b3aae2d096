//! The validated transient of a posed case into a certified set: the last
//! stage of [`prove`](super::prove), when no certificate holds the state at
//! the fault.

use super::case::ProofCase;
use super::check::{self, Certificate};
use super::enclosure::{ProofBox, UncertainSystem};
use super::interval::Interval;
use super::options::ProofOptions;
use super::pose::Posed;
use super::report::ProofReport;
use super::transient::{self, Window};
use super::verdict::Verdict;
use super::{field, reach};
use maglev_control::chopper::FaultKind;
use maglev_model::module::ModuleModel;

/// A certified (contractive, invariant) ellipsoid whose set does not hold
/// the fault-instant state: a target for the validated transient.
pub(super) struct CertifiedSet {
    pub(super) sys: UncertainSystem,
    pub(super) cert: Certificate,
    pub(super) bx: ProofBox,
    pub(super) window: Window,
    pub(super) label: String,
}

impl CertifiedSet {
    /// The check's transient data for a state in the probe's set whose
    /// failed magnets have flux linkages at most `psi` (lift `ψ²/(4C)`).
    fn transient_at(
        &self,
        posed: &Posed,
        probe: &reach::Probe,
        force_constant_lo: f64,
        dc_voltage: f64,
    ) -> check::Transient {
        let t = self.sys.scaling.diagonal();
        let n = posed.layout.n();
        let to_cert = |s: usize, v: Interval| (v - Interval::point(posed.centre.x[s])) * t[s];
        let fault_state = (0..n).map(|s| to_cert(s, probe.hull[s])).collect();
        // The set's projection on the reduced states (a de-exciting coil's
        // current, a state of the field after them, is not one of the
        // certificate's).
        let fault_set = check::Parallelotope {
            centre: (0..n).map(|s| to_cert(s, probe.set.centre[s])).collect(),
            columns: (probe.set.columns.iter())
                .map(|(radius, m)| (*radius, (0..n).map(|s| m[s] * t[s]).collect()))
                .collect(),
        };
        let psi = probe.psi;
        let lift: Vec<Interval> = psi
            .iter()
            .map(|&p| Interval::point(transient::lift_bound(p, force_constant_lo)))
            .collect();
        let peak = psi.iter().copied().fold(0.0, f64::max);
        let window = match posed.kind {
            FaultKind::GateDriveLoss if peak > 0.0 => Window::Quadratic {
                duration: (Interval::point(peak) / dc_voltage).hi,
            },
            FaultKind::SwitchOpen if peak > 0.0 => self.window,
            _ => Window::None,
        };
        check::Transient {
            fault_state,
            fault_set: Some(fault_set),
            lift,
            window,
        }
    }
}

/// The validated transient of a posed case into the certified `sets`; the
/// verdict it supports, with `before` (why no certificate alone held) in
/// the reason when it proves nothing.
pub(super) fn transient(
    model: &ModuleModel,
    posed: &Posed,
    sets: &[CertifiedSet],
    (case, opts, reach_opts): (&ProofCase, &ProofOptions, &reach::ReachOptions),
    report: &mut ProofReport,
    before: String,
) -> (Verdict, reach::ReachReport) {
    // A coil that de-excites at −U_dc (gate-drive loss) is carried as a
    // state, from its current at the fault.
    let coil_states = posed.kind == FaultKind::GateDriveLoss;
    let field = field::Field::new(
        model,
        &posed.law,
        &posed.layout,
        case.dc_voltage.v(),
        &opts.spread,
        coil_states,
    );
    let mut x0 = posed.x_fault.clone();
    if coil_states {
        x0.extend_from_slice(&posed.failed_current);
    }
    let psi0: Vec<f64> = posed.flux.iter().map(|f| f.1.hi).collect();
    let c_lo = field.data.law.c.lo;
    // The enclosure with the step control of `ro`, and the entry's data.
    let integrate = |ro: &reach::ReachOptions| {
        let mut entry: Option<check::Transient> = None;
        let reached = reach::reach(
            &field,
            &x0,
            &psi0,
            posed.kind,
            case.dc_voltage.v(),
            model.contact.skid_gap.m(),
            ro,
            |probe| {
                let mut best: Option<(usize, f64, check::Transient)> = None;
                for (k, set) in sets.iter().enumerate() {
                    let tr = set.transient_at(posed, probe, c_lo, case.dc_voltage.v());
                    let bound = check::transient_levels(&set.sys, &set.cert, &tr).bound;
                    if best.as_ref().is_none_or(|b| bound < b.1) {
                        best = Some((k, bound, tr));
                    }
                }
                let (k, bound, tr) = best?;
                if bound < 1.0 {
                    entry = Some(tr);
                }
                Some((k, bound))
            },
        );
        (reached, entry)
    };
    // Smaller steps where the enclosure broke down before the horizon
    // (each integration is a proof of its own: the first that decides
    // stands).
    let (mut reached, mut entry) = integrate(reach_opts);
    let mut refinement = 0;
    while matches!(reached.end, reach::ReachEnd::Undecided { .. })
        && reached.time < reach_opts.horizon
    {
        let Some(ro) = reach_opts.refined(refinement) else {
            break;
        };
        refinement += 1;
        let steps = reached.steps;
        (reached, entry) = integrate(&ro);
        reached.steps += steps;
        reached.refinements = refinement;
    }
    let [lo, hi] = reached
        .gap_range_mm
        .iter()
        .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], r| {
            [lo.min(r[0]), hi.max(r[1])]
        });
    let verdict = match (&reached.end, entry) {
        (reach::ReachEnd::Entered { target, .. }, Some(tr)) => {
            let set = &sets[*target];
            // The full check of the certificate with the state at entry.
            let rep = check::check(&set.sys, &set.cert, &tr);
            report.check = Some(rep.clone());
            report.certificate = Some(set.cert.clone());
            report.proof_box = Some(set.bx.clone());
            if rep.proven() {
                let refined = match reached.refinements {
                    0 => String::new(),
                    k => format!(
                        " in {} integrations, the last with the remainder's width held to \
                         {:.0e}/s",
                        k + 1,
                        reach_opts.refinements[k - 1].0
                    ),
                };
                let coil = reached.de_excited.map_or(String::new(), |t| {
                    format!(
                        "; the de-exciting coil a state up to t = {:.1} ms",
                        t.s() * 1e3
                    )
                });
                Verdict::ProvenLevitated {
                    reason: format!(
                        "the validated enclosure of the transient ({} steps{refined}{coil}) keeps every \
                         gap within [{lo:.2}, {hi:.2}] mm and enters the set certified on the \
                         {} (decay {} 1/s) at t = {:.0} ms, where √V ≤ {:.3} < 1",
                        reached.steps,
                        set.label,
                        set.cert.decay_rate,
                        reached.time.s() * 1e3,
                        rep.bound
                    ),
                }
            } else {
                Verdict::NotProven {
                    reason: format!(
                        "{before}; the transient's entry into the set certified on the {} \
                         did not pass the full check (√V ≤ {:.3})",
                        set.label, rep.bound
                    ),
                }
            }
        }
        (reach::ReachEnd::StruckRail { magnet }, _) => Verdict::ProvenLost {
            reason: format!(
                "every trajectory from the state at the fault strikes the rail: magnet \
                 {magnet}'s gap reaches 0 by t = {:.1} ms (validated enclosure, {} steps)",
                reached.time.s() * 1e3,
                reached.steps
            ),
        },
        (reach::ReachEnd::Undecided { reason }, _) => Verdict::NotProven {
            reason: format!("{before}; the validated transient: {reason}"),
        },
        (reach::ReachEnd::Entered { .. }, None) => Verdict::NotProven {
            reason: format!("{before}; the validated transient entered no set"),
        },
    };
    (verdict, reached)
}
