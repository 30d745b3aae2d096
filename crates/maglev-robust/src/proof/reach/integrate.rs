//! The integration loop: scaled coordinates, the rail, the target and
//! domain checks, the step control and the failed lift's bound.

use super::options::ReachOptions;
use super::pt;
use super::report::{ReachEnd, ReachReport};
use super::step::{step, Set};
use crate::proof::check::Parallelotope;
use crate::proof::field::{FailedLift, Field};
use crate::proof::interval::Interval;
use crate::proof::transient::lift_bound;
use maglev_control::chopper::FaultKind;
use maglev_model::units::{Current, Time};
use nalgebra::DMatrix;

/// What the targets are asked at a check: the set's hull (SI, the field's
/// states, the reduced layout's first) and each failed magnet's
/// flux-linkage bound (Wb).
pub(crate) struct Probe<'a> {
    pub(crate) hull: &'a [Interval],
    /// The set itself (SI, the same states), of which `hull` is the box.
    pub(crate) set: &'a Parallelotope,
    pub(crate) psi: &'a [f64],
}

/// Power-of-two scales of the reduced states (state = scale · scaled):
/// those of the Parlett–Reinsch balancing of the loop's Jacobian at the
/// fault-instant state, so that rows and columns of the Jacobian have
/// comparable norms. The loop couples a gap to its coil's current rate by
/// ~10⁶ V/m over the inductance: in plain units (mm, A) it is so far from
/// normal that the boxes of Lohner's method inflate at ~10²/s along a
/// trajectory whose every frozen Jacobian is stable; balanced, the set
/// stays thin for the whole transient.
fn scales(field: &Field, x0: &[Interval]) -> Vec<f64> {
    let n = x0.len();
    let coils: Vec<FailedLift> = (0..field.failed.len())
        .map(|m| match field.coil(m) {
            Some(_) => FailedLift::Coil,
            None => FailedLift::Input(pt(0.0)),
        })
        .collect();
    let j = field.jacobian(x0, &coils).full(field);
    let mid = DMatrix::from_fn(n, n, |r, c| j[r][c].mid_rad().0);
    let t = crate::scaling::balancing(&mid);
    t.diagonal().iter().map(|t| 1.0 / t).collect()
}

/// A failed magnet after the fault: a coil that still de-excites as a
/// state of the field, or one whose flux linkage is bounded.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Failed {
    /// Its current is the field's state, positive on every a-priori box so
    /// far: the diodes conduct and the coil is at `−U_dc`.
    Conducting,
    /// `ψ ≤` this (Wb), and the lift `F = ψ²/(4C)` is an input in
    /// `[0, ψ²/(4C)]`.
    Flux(f64),
}

impl Failed {
    fn lift(self, field: &Field) -> FailedLift {
        match self {
            Failed::Conducting => FailedLift::Coil,
            Failed::Flux(p) => {
                FailedLift::Input(Interval::new(0.0, lift_bound(p, field.data.law.c.lo)))
            }
        }
    }

    /// Its flux-linkage bound (Wb) on the set with hull `hull` (SI).
    fn flux(self, field: &Field, m: usize, hull: &[Interval]) -> f64 {
        match self {
            Failed::Conducting => {
                field
                    .coil_flux(m, hull)
                    .expect("a conducting coil is a state")
                    .hi
            }
            Failed::Flux(p) => p,
        }
    }
}

/// The domain test of one a-priori box: `Err(reason)` when the field may
/// not be the real loop on it.
fn in_domain(field: &Field, b: &[Interval], opts: &ReachOptions, skid: f64) -> Result<(), String> {
    let lay = field.layout;
    for (kk, &j) in lay.working.iter().enumerate() {
        let i = b[lay.cur(kk)];
        if i.lo <= 0.0 {
            return Err(format!(
                "magnet {}'s current may reach zero (the diodes block)",
                j + 1
            ));
        }
        if let Some(trip) = opts.trip_current {
            if i.hi >= trip.a() {
                return Err(format!(
                    "magnet {}'s current may reach the {} A trip",
                    j + 1,
                    trip.a()
                ));
            }
        }
    }
    if let Some(l) = (0..2).find(|&l| b[l].hi >= skid) {
        return Err(format!("end {} may touch its skids", l + 1));
    }
    Ok(())
}

/// Integrates the enclosure from `x0` (SI, the field's states) with the
/// failed magnets' flux-linkage bounds `psi0` under `kind`; at every check,
/// `target` returns the best bound (`< 1`: inside) and which target gave it.
///
/// A failed coil that is a state of the field (gate-drive loss) stays one
/// while its current is positive on every a-priori box. Before a step whose
/// box may reach zero (the diodes would block, and the coil law with them),
/// it is dropped for the bound of its flux linkage over the set at the
/// step's start, `ψ ≤ max ψ(i, a)`, which from then on falls by at least
/// `U_dc` per second (`dψ/dt = −U_dc − R i` while `i > 0`), as under
/// gate-drive loss without the state; its state is frozen.
#[allow(clippy::too_many_arguments)]
pub(crate) fn reach(
    field: &Field,
    x0: &[Interval],
    psi0: &[f64],
    kind: FaultKind,
    dc_voltage: f64,
    skid: f64,
    opts: &ReachOptions,
    mut target: impl FnMut(&Probe) -> Option<(usize, f64)>,
) -> ReachReport {
    let lay = field.layout;
    let n = field.dim();
    let mut report = ReachReport {
        end: ReachEnd::Undecided {
            reason: String::new(),
        },
        time: Time::ZERO,
        steps: 0,
        gap_range_mm: [[f64::INFINITY, f64::NEG_INFINITY]; 4],
        peak_current: Current::ZERO,
        best_level: f64::INFINITY,
        de_excited: None,
        refinements: 0,
    };
    let undecided = |mut r: ReachReport, t: f64, reason: String| {
        r.end = ReachEnd::Undecided { reason };
        r.time = Time::from_s(t);
        r
    };
    if let Some(limit) = opts.current_limit {
        let reason = format!(
            "the chopper's {} A current limit is not in the field",
            limit.a()
        );
        return undecided(report, 0.0, reason);
    }
    let s = scales(field, x0);
    let to_si = |xi: &[Interval]| -> Vec<Interval> {
        xi.iter().zip(&s).map(|(v, k)| *v * *k).collect::<Vec<_>>()
    };
    let to_scaled = |x: &[Interval]| -> Vec<Interval> {
        x.iter().zip(&s).map(|(v, k)| *v / *k).collect::<Vec<_>>()
    };
    let xi0 = to_scaled(x0);
    let mut set = Set {
        centre: xi0.iter().map(|v| v.mid_rad().0).collect(),
        basis: DMatrix::identity(n, n),
        r: vec![pt(0.0); n],
    };
    for (k, v) in xi0.iter().enumerate() {
        set.r[k] = *v - pt(set.centre[k]);
    }
    let mut failed: Vec<Failed> = (0..psi0.len())
        .map(|m| match (kind, field.coil(m)) {
            (FaultKind::MagnetOpen, _) => Failed::Flux(0.0),
            (_, Some(_)) => Failed::Conducting,
            _ => Failed::Flux(psi0[m]),
        })
        .collect();
    let mut touched_rail = false;
    let mut h = opts.initial_step.s();
    let mut t = 0.0f64;
    let mut next_check = 0.0f64;
    loop {
        let hull_xi = set.hull();
        let hull = to_si(&hull_xi);
        // The rail on every set (the field ignores contact, so it is the
        // real loop only up to the first touch).
        for j in 0..4 {
            if field.gap(j, &hull).hi <= 0.0 {
                report.end = ReachEnd::StruckRail { magnet: j + 1 };
                report.time = Time::from_s(t);
                return report;
            }
        }
        if t >= next_check && !touched_rail {
            next_check = t + opts.check_every.s();
            let psi: Vec<f64> = (failed.iter().enumerate())
                .map(|(m, f)| f.flux(field, m, &hull))
                .collect();
            let shape = set.parallelotope(&s);
            let probe = Probe {
                hull: &hull,
                set: &shape,
                psi: &psi,
            };
            if let Some((which, level)) = target(&probe) {
                report.best_level = report.best_level.min(level);
                if level < 1.0 {
                    report.end = ReachEnd::Entered {
                        target: which,
                        level,
                    };
                    report.time = Time::from_s(t);
                    return report;
                }
            }
        }
        if t >= opts.horizon.s() {
            let best = report.best_level;
            return undecided(
                report,
                t,
                format!(
                    "the enclosure had not entered a certified set by t = {:.2} s \
                     (best level {best:.2})",
                    opts.horizon.s()
                ),
            );
        }
        let width = (0..4)
            .map(|j| field.gap(j, &hull).width())
            .fold(0.0, f64::max);
        if width > opts.max_gap_width.m() {
            return undecided(
                report,
                t,
                format!(
                    "the enclosure grew to {:.2} mm wide by t = {:.1} ms",
                    width * 1e3,
                    t * 1e3
                ),
            );
        }
        let w: Vec<FailedLift> = failed.iter().map(|f| f.lift(field)).collect();
        match step(field, &set, &hull, &w, h, &s) {
            Some((next, b, rem_width)) => {
                let b_si = to_si(&b);
                if let Some(m) = (0..failed.len()).find(|&m| {
                    failed[m] == Failed::Conducting
                        && field.coil(m).is_some_and(|c| b_si[c].lo <= 0.0)
                }) {
                    // The coil may stop conducting within the step: redo
                    // it with the coil's flux bound at the step's start.
                    failed[m] = Failed::Flux(failed[m].flux(field, m, &hull));
                    report.de_excited.get_or_insert(Time::from_s(t));
                    continue;
                }
                if let Err(why) = in_domain(field, &b_si, opts, skid) {
                    return undecided(report, t, format!("at t = {:.2} ms {why}", t * 1e3));
                }
                for j in 0..4 {
                    let a = field.gap(j, &b_si);
                    report.gap_range_mm[j][0] = report.gap_range_mm[j][0].min(a.lo * 1e3);
                    report.gap_range_mm[j][1] = report.gap_range_mm[j][1].max(a.hi * 1e3);
                    touched_rail |= a.lo <= 0.0;
                }
                for kk in 0..lay.nw() {
                    report.peak_current = report
                        .peak_current
                        .max(Current::from_a(b_si[lay.cur(kk)].hi));
                }
                for (m, f) in failed.iter_mut().enumerate() {
                    if let Failed::Flux(p) = f {
                        *p = next_psi(field, m, *p, kind, dc_voltage, &b_si, h);
                    }
                }
                set = next;
                t += h;
                report.steps += 1;
                // Step control on the remainder's width (∝ h³ where the
                // field is smooth on the step, ∝ h² across the chopper's
                // limit): an absolute rate, or a small share of the set's
                // own width, whichever is larger (a crossing of the limit
                // costs one step's kink, not a collapse of the step).
                let set_width = set.r.iter().map(|v| v.width()).fold(0.0, f64::max);
                let allowed = (opts.width_rate * h).max(opts.width_share * set_width);
                let ratio = (allowed / rem_width.max(1e-300)).sqrt();
                h = (h * ratio.clamp(0.5, 1.25)).min(opts.max_step.s());
            }
            None => {
                h *= 0.5;
                if h < opts.min_step.s() {
                    return undecided(
                        report,
                        t,
                        format!(
                            "no a-priori enclosure for a step of {:.0e} s at t = {:.2} ms",
                            opts.min_step.s(),
                            t * 1e3
                        ),
                    );
                }
            }
        }
    }
}

/// Failed magnet `m`'s flux-linkage bound after a step of `h` from `psi` on
/// the a-priori box `b` (SI).
fn next_psi(
    field: &Field,
    m: usize,
    psi: f64,
    kind: FaultKind,
    dc_voltage: f64,
    b: &[Interval],
    h: f64,
) -> f64 {
    match kind {
        FaultKind::GateDriveLoss => (pt(psi) - pt(dc_voltage) * h).hi.max(0.0),
        FaultKind::SwitchOpen => {
            let a_min = field
                .gap(field.failed[m], b)
                .max(pt(maglev_model::contact::FORCE_FLOOR))
                .lo;
            let decay = pt(field.data.law.r.lo) * a_min * h / (field.data.law.c.hi * 2.0);
            (pt(psi) / (pt(1.0) + pt(decay.lo))).hi
        }
        _ => 0.0,
    }
}
