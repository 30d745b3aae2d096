//! A case posed for a certificate: everything about it that does not
//! depend on the box, and its enclosure on one box.

use super::case::{proven_kind, ProofCase, Spread, PROVABLE_KINDS};
use super::enclosure::{
    enclose, failed_flux, two_c, BoxOutside, Bridges, Centre, LawData, Layout, ProofBox,
    UncertainSystem, Voltages,
};
use super::equilibrium::{closed_loop_equilibrium, moment_argument, NoEquilibrium};
use super::interval::Interval;
use super::options::ProofOptions;
use super::report::ProofError;
use super::transient::Window;
use super::verdict::Verdict;
use super::{enclosure, lmi, prefault};
use maglev_control::chopper::FaultKind;
use maglev_control::ModuleGain;
use maglev_model::module::ModuleModel;

/// A case posed for a certificate: the post-fault equilibrium the box is
/// centred on, the reduced layout, and the state and lift at the fault
/// instant. [`prove`](super::prove) searches boxes and decay rates on it;
/// [`synthesis`](super::synthesis) searches gains.
pub(crate) struct Posed<'a> {
    pub(crate) kind: FaultKind,
    /// The magnets that lost their lift (their currents are not states).
    pub(crate) failed: Vec<usize>,
    /// Working magnets whose bridge can no longer reverse (one switch
    /// shorted): their voltage is `0..+U_dc`.
    pub(crate) one_way: Vec<usize>,
    pub(crate) layout: Layout,
    pub(crate) law: LawData<'a>,
    pub(crate) centre: Centre,
    pub(crate) equilibrium_mm: [f64; 2],
    /// The fault-instant state (interval, reduced layout, SI).
    pub(crate) x_fault: Vec<Interval>,
    /// Its distance from the centre, per state (SI).
    pub(crate) reach: Vec<f64>,
    /// The failed magnets' lift (N) and flux linkage (Wb) at the fault.
    pub(crate) flux: Vec<(Interval, Interval)>,
    /// The failed magnets' currents at the fault (A): where a coil
    /// de-excites, the validated transient carries it as a state from there.
    pub(crate) failed_current: Vec<Interval>,
}

/// One box of a posed case: the loop enclosed on it, and the fault state
/// and the failed lift's window in its coordinates.
pub(crate) struct Enclosed {
    pub(crate) bx: ProofBox,
    pub(crate) sys: UncertainSystem,
    pub(crate) fault_state: Vec<Interval>,
    pub(crate) window: Window,
}

impl Posed<'_> {
    /// The box `opts.box_shape` × `scale` (fitted to the fault state when
    /// `fit`) with the loop enclosed on it over `voltages`.
    pub(crate) fn enclosed(
        &self,
        model: &ModuleModel,
        opts: &ProofOptions,
        dc_voltage: f64,
        (scale, fit): (f64, bool),
        voltages: Voltages,
    ) -> Result<Enclosed, BoxOutside> {
        let bx = self.layout.boxed(
            opts.box_shape.scaled(scale),
            fit.then_some((&self.reach[..], opts.box_fit)),
        );
        let bridges = Bridges {
            dc_voltage,
            one_way: self.one_way.clone(),
        };
        let sys = enclose(
            model,
            &self.law,
            &self.layout,
            &self.centre,
            &bx,
            &bridges,
            &opts.spread,
            voltages,
        )?;
        Ok(Enclosed {
            fault_state: self.scaled_fault_state(&sys),
            window: self.window(model, &sys, dc_voltage, &opts.spread),
            bx,
            sys,
        })
    }

    pub(crate) fn lift(&self) -> Vec<Interval> {
        self.flux.iter().map(|f| f.0).collect()
    }

    /// The fault-instant state relative to the centre, in `sys`'s scaled
    /// coordinates.
    pub(crate) fn scaled_fault_state(&self, sys: &enclosure::UncertainSystem) -> Vec<Interval> {
        if self.centre.per_parameter.is_some() {
            // The fault strikes at the equilibrium the error is taken from.
            return vec![Interval::point(0.0); self.layout.n()];
        }
        let t = sys.scaling.diagonal();
        (0..self.layout.n())
            .map(|s| (self.x_fault[s] - Interval::point(self.centre.x[s])) * t[s])
            .collect()
    }

    /// The shape of the failed lift's bound after the fault, on `sys`'s box.
    pub(crate) fn window(
        &self,
        model: &ModuleModel,
        sys: &enclosure::UncertainSystem,
        dc_voltage: f64,
        spread: &Spread,
    ) -> Window {
        match self.kind {
            // No lift lost: a shorted switch's coil is still controlled.
            FaultKind::MagnetOpen | FaultKind::SwitchShort => Window::None,
            FaultKind::GateDriveLoss => {
                let psi = self.flux.iter().map(|f| f.1.hi).fold(0.0, f64::max);
                Window::Quadratic {
                    duration: (Interval::point(psi) / dc_voltage).hi,
                }
            }
            FaultKind::SwitchOpen => {
                let a_min = self
                    .failed
                    .iter()
                    .map(|&j| sys.gap_min[j])
                    .fold(f64::INFINITY, f64::min);
                // μ = 2 λ_ψ = 2 R a_min / (2C), rounded down.
                let mu = (Interval::point(2.0 * model.magnet.resistance) * a_min
                    / two_c(model, spread))
                .lo;
                Window::Exponential { rate: mu }
            }
            _ => unreachable!("only provable kinds are posed"),
        }
    }
}

/// A case either posed for a certificate or already decided (proven lost,
/// or not provable with its reason).
pub(crate) enum Posing<'a> {
    Posed(Box<Posed<'a>>),
    Decided(Verdict),
}

/// The part of a proof that does not depend on the box: the moment
/// argument, the pre-fault enclosure, the post-fault equilibrium.
pub(crate) fn pose<'a>(
    model: &ModuleModel,
    gain: &'a ModuleGain,
    alpha: f64,
    case: &ProofCase,
    spread: &Spread,
) -> Result<Posing<'a>, ProofError> {
    let not_proven = |reason: String| Ok(Posing::Decided(Verdict::NotProven { reason }));
    let kind = proven_kind(case);
    if !PROVABLE_KINDS.contains(&kind) {
        return not_proven(format!(
            "{}: the proof covers coil break, gate-drive loss, open switch and shorted switch only",
            case.kind.name()
        ));
    }
    let hit = |j: usize| case.mode.is_failed(j + 1);
    // A shorted switch leaves its magnet working (one-way): it loses no lift.
    let loses_lift = kind != FaultKind::SwitchShort;
    let working: Vec<usize> = (0..4).filter(|&j| !(loses_lift && hit(j))).collect();
    let failed: Vec<usize> = (0..4).filter(|&j| loses_lift && hit(j)).collect();
    let one_way: Vec<usize> = (0..4).filter(|&j| !loses_lift && hit(j)).collect();
    // A coil break or a gate-drive loss leaves no lift on the failed
    // magnets (at once, or by T = ψ0/U_dc): the moment argument needs
    // nothing of the state at the fault, for any positive masses.
    if matches!(kind, FaultKind::MagnetOpen | FaultKind::GateDriveLoss) {
        if let Some(reason) = moment_argument(model, &working, None, spread) {
            return Ok(Posing::Decided(Verdict::ProvenLost { reason }));
        }
    }
    let pre = closed_loop_equilibrium(model, gain, alpha, &[0, 1, 2, 3], case.dc_voltage.v())
        .map_err(|e| ProofError::PreFault(format!("{e:?}")))?;
    let law = LawData::of(model, gain, alpha);
    // The fault strikes the module at rest at its healthy equilibrium, for
    // whatever parameters it has: Krawczyk's box of that equilibrium.
    let z0 = [pre.x[0], pre.x[1], pre.x[4], pre.x[5], pre.x[6], pre.x[7]];
    let Some(zpre) = prefault::enclose_prefault(model, &law, z0, spread) else {
        return not_proven(
            "Krawczyk's test found no enclosure of the healthy equilibrium over \
             the parameter spread: the state at the fault is not bounded"
                .into(),
        );
    };
    let w = &model.weights;
    let pre_gaps: [Interval; 4] =
        std::array::from_fn(|j| zpre[0] * w[(j, 0)] + zpre[1] * w[(j, 1)]);
    // The failed magnets' lift and flux at the fault instant.
    let flux: Vec<(Interval, Interval)> = failed
        .iter()
        .map(|&j| failed_flux(model, spread, zpre[2 + j], pre_gaps[j]))
        .collect();
    let bound: [f64; 4] = std::array::from_fn(|j| {
        failed
            .iter()
            .position(|&f| f == j)
            .map_or(0.0, |k| flux[k].0.hi)
    });
    let lasting = match kind {
        // The lift is gone at once, or by T = ψ0/U_dc: from then on the
        // moment argument applies with no failed lift.
        FaultKind::MagnetOpen | FaultKind::GateDriveLoss => None,
        // ψ never increases: the lift stays below its pre-fault value.
        FaultKind::SwitchOpen => Some(&bound),
        // Every magnet still works: no moment argument.
        FaultKind::SwitchShort => None,
        _ => unreachable!("only provable kinds get here"),
    };
    if !failed.is_empty() {
        if let Some(reason) = moment_argument(model, &working, lasting, spread) {
            return Ok(Posing::Decided(Verdict::ProvenLost { reason }));
        }
    }
    let post = match closed_loop_equilibrium(model, gain, alpha, &working, case.dc_voltage.v()) {
        Ok(e) => e,
        Err(NoEquilibrium::NoConvergence { residual }) => {
            return not_proven(format!(
                "Newton found no post-fault equilibrium (residual {residual:.1e})"
            ))
        }
        Err(NoEquilibrium::Outside { what }) => {
            return not_proven(format!(
                "the law's post-fault equilibrium is not levitated: {what}"
            ))
        }
    };
    let layout = Layout {
        working: working.clone(),
    };
    let reduced = |x: &maglev_model::module::ModuleState| -> Vec<f64> {
        let mut v = vec![0.0; layout.n()];
        v[..4].copy_from_slice(&[x[0], x[1], x[2], x[3]]);
        for (k, &j) in working.iter().enumerate() {
            v[layout.cur(k)] = x[4 + j];
        }
        v[layout.y(0)] = x[0];
        v[layout.y(1)] = x[1];
        v
    };
    // The fault-instant state (interval): beam at rest at the healthy
    // equilibrium, the car on its static springs (y = c).
    let mut x_fault = vec![Interval::point(0.0); layout.n()];
    for l in 0..2 {
        x_fault[l] = zpre[l];
        x_fault[layout.y(l)] = zpre[l];
    }
    for (k, &j) in working.iter().enumerate() {
        x_fault[layout.cur(k)] = zpre[2 + j];
    }
    // A fault that moves nothing leaves every parameter's module at its
    // own healthy equilibrium, which Krawczyk's box holds: over a spread
    // the certificate is centred there (no residual drift, and the state
    // at the fault is that equilibrium itself).
    let per_parameter = (failed.is_empty() && !spread.is_zero()).then(|| x_fault.clone());
    let centre = Centre {
        x: reduced(&post.x),
        u: working.iter().map(|&j| post.voltage[j].v()).collect(),
        per_parameter,
    };
    let reach: Vec<f64> = (0..layout.n())
        .map(|s| (x_fault[s] - Interval::point(centre.x[s])).mag())
        .collect();
    let failed_current = failed.iter().map(|&j| zpre[2 + j]).collect();
    Ok(Posing::Posed(Box::new(Posed {
        kind,
        failed,
        one_way,
        equilibrium_mm: [post.x[0] * 1e3, post.x[1] * 1e3],
        layout,
        law,
        centre,
        x_fault,
        reach,
        failed_current,
        flux,
    })))
}

/// The vectors the LMI's objective fits in the ellipsoid: the fault-instant
/// state and the residual drift with weight `split`, and, when the window
/// has a lift (`Φ > 0`), each subset's lift with weight `(1 − split)/Φ`.
pub(crate) fn targets(
    e0: &[Interval],
    sys: &enclosure::UncertainSystem,
    lift: &[Interval],
    split: f64,
    lambda: f64,
    phi: f64,
) -> lmi::Targets {
    let mut vectors = vec![(mid(e0), split), (mid(&sys.residual), split * lambda)];
    if phi > 0.0 {
        for subset in 1..1usize << lift.len() {
            let g: Vec<f64> = (0..sys.layout.n())
                .map(|i| {
                    (0..lift.len())
                        .filter(|k| subset & (1 << k) != 0)
                        .map(|k| sys.g_w[i][k].mid_rad().0 * lift[k].mid_rad().0)
                        .sum()
                })
                .collect();
            vectors.push((g, (1.0 - split) / phi));
        }
    }
    lmi::Targets { vectors }
}

fn mid(v: &[Interval]) -> Vec<f64> {
    v.iter().map(|x| x.mid_rad().0).collect()
}
