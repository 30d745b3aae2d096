//! What a viewer or a report shows of a module's certificates: each mode's
//! closed-loop eigenvalues (nominal and with seed 001's `ΔA`, recomputed
//! from the loop, since a certificate keeps only the spectral abscissa),
//! its verdicts in words and as markdown, and figures across the modes.

use crate::certify::{Certificate, Loop, ModeCertificate, PolytopeOutcome};
use maglev_control::{linear, FaultMode};
use maglev_model::module::ModuleA;

/// One mode as a viewer shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeView {
    pub mode: FaultMode,
    /// What a user reads, e.g. `mode 9 {1,4}`.
    pub title: String,
    /// Closed-loop eigenvalues at the nominal point, `(re, im)` in 1/s.
    pub eigenvalues: Vec<(f64, f64)>,
    /// The same with `ΔA`.
    pub eigenvalues_delta_a: Vec<(f64, f64)>,
    /// The verdicts in all analyses, as markdown ([`markdown`]).
    pub document: String,
}

/// One figure per mode, for a bar chart over the mode numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeFigure {
    /// A short name, e.g. `decay_rate`.
    pub name: &'static str,
    /// With the unit, e.g. `proven decay rate [1/s] (0: none)`.
    pub title: &'static str,
    /// The mode numbers (the bars' abscissa).
    pub modes: Vec<f64>,
    /// The value of each mode, in the order of `modes`.
    pub values: Vec<f64>,
}

/// The [`ModeView`] of each of `modes` under `lp`, `delta_a` added to the
/// nominal linearization for the perturbed eigenvalues.
pub fn views(lp: &Loop, delta_a: &ModuleA, modes: &[ModeCertificate]) -> Vec<ModeView> {
    let (a, b) = lp.model.linearize(&lp.model.nominal_point());
    let eig = |a: &ModuleA, mode| -> Vec<(f64, f64)> {
        linear::eigenvalues(&linear::closed_loop(a, &b, mode, lp.alpha, lp.gain))
            .iter()
            .map(|l| (l.re, l.im))
            .collect()
    };
    modes
        .iter()
        .map(|m| ModeView {
            mode: m.mode(),
            title: format!("mode {} {}", m.mode().index(), failed_set(m)),
            eigenvalues: eig(&a, m.mode()),
            eigenvalues_delta_a: eig(&(a + delta_a), m.mode()),
            document: markdown(m),
        })
        .collect()
}

/// The spectral abscissa with and without `ΔA`, the proven decay rate and
/// the certificate margin of each of `modes` (0 where nothing is proven).
pub fn figures(modes: &[ModeCertificate]) -> Vec<ModeFigure> {
    let figure = |name, title, f: &dyn Fn(&ModeCertificate) -> f64| ModeFigure {
        name,
        title,
        modes: modes.iter().map(|m| m.mode().index() as f64).collect(),
        values: modes.iter().map(f).collect(),
    };
    let cert =
        |m: &ModeCertificate, f: fn(&Certificate) -> f64| m.polytope.certificate().map_or(0.0, f);
    vec![
        figure("max_re", "max Re λ, nominal [1/s]", &|m| {
            m.eigen.max_re_nominal
        }),
        figure("max_re_delta_a", "max Re λ with ΔA [1/s]", &|m| {
            m.eigen.max_re_perturbed
        }),
        figure("decay_rate", "proven decay rate [1/s] (0: none)", &|m| {
            cert(m, |c| c.decay_rate)
        }),
        figure("margin", "certificate margin (0: none)", &|m| {
            cert(m, |c| c.margin)
        }),
    ]
}

/// One mode's verdicts in all analyses, for a user reading it in a viewer.
pub fn markdown(m: &ModeCertificate) -> String {
    let e = &m.eigen;
    let mut doc = format!(
        "# Mode {} {}{}\n\n**{}**\n\n",
        m.mode().index(),
        failed_set(m),
        e.seed_name
            .map_or(String::new(), |n| format!(" (seed 001: {n})")),
        verdict(&m.polytope),
    );
    doc.push_str(&format!(
        "- (a) eigenvalues: max Re {:.4} 1/s nominal, {:.4} 1/s with seed 001's ΔA: {}\n",
        e.max_re_nominal,
        e.max_re_perturbed,
        if e.stable { "stable" } else { "unstable" }
    ));
    doc.push_str(&format!(
        "- (b) seed 001's LMI (15), D = F = I: {}; {}\n",
        if m.seed_lmi.feasible {
            "feasible"
        } else {
            "infeasible"
        },
        m.seed_lmi.reason
    ));
    let polytope = match &m.polytope {
        PolytopeOutcome::Certified(c) => format!(
            "quadratically stable over the gap box, margin {:.4}, decay rate {:.4} 1/s \
             (cond P = {:.3e}; interior-grid margin {:.4}), re-checked in f64",
            c.margin, c.decay_rate, c.p_condition, c.interior_margin
        ),
        PolytopeOutcome::UncontrollableEnd { reason, .. } => reason.clone(),
        other => failure_reason(other).unwrap_or_default(),
    };
    doc.push_str(&format!("- (c) polytope: {polytope}\n"));
    if let Some(s) = &m.structured {
        doc.push_str(&format!(
            "- (d) structured ΔA: δ = {} (frequency domain {:.4}); {}\n",
            s.delta.map_or("-".to_owned(), |d| format!("{d:.4}")),
            s.radius.upper,
            if s.covers_seed_delta_a {
                "covers seed 001's ΔA"
            } else {
                "does not cover seed 001's ΔA"
            }
        ));
    }
    doc
}

/// `{1,4}`: the failed magnets of the mode.
pub fn failed_set(m: &ModeCertificate) -> String {
    let f: Vec<String> = m.eigen.failed.iter().map(|k| k.to_string()).collect();
    format!("{{{}}}", f.join(","))
}

/// The polytope verdict in a word or three: `certified`, `uncontrollable
/// end 1`, `vertex unstable`, `not certified`.
pub fn verdict(p: &PolytopeOutcome) -> String {
    match p {
        PolytopeOutcome::Certified(_) => "certified".to_owned(),
        PolytopeOutcome::UncontrollableEnd { end, .. } => format!("uncontrollable end {end}"),
        PolytopeOutcome::VertexUnstable { .. } => "vertex unstable".to_owned(),
        PolytopeOutcome::NotCertified { .. } => "not certified".to_owned(),
    }
}

/// Why a controllable mode is not certified (`None` when it is, or when
/// it loses an end: its callers say that in their own words).
pub fn failure_reason(p: &PolytopeOutcome) -> Option<String> {
    match p {
        PolytopeOutcome::VertexUnstable { corner_mm, max_re } => Some(format!(
            "the closed loop at gaps ({:.1}, {:.1}) mm has max Re {max_re:.4} 1/s",
            corner_mm[0], corner_mm[1]
        )),
        PolytopeOutcome::NotCertified {
            reason,
            solver_status,
        } => Some(format!("{reason} (clarabel: {solver_status})")),
        PolytopeOutcome::Certified(_) | PolytopeOutcome::UncontrollableEnd { .. } => None,
    }
}
