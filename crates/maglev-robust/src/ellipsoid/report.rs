//! Seed 000's analysis every way, on its gains and the optima found, with
//! the differences to the seed.

use super::grid::{grid_search, Grid, GridSearch};
use super::invariant::{invariant_ellipsoid, InvariantEllipsoid};
use super::seed::{seed_ellipsoid, SaturatedPlant, SeedEllipsoid};
use crate::lmi::LmiError;
use crate::scaling::StateScaling;
use maglev_control::double_loop::DoubleLoopGains;
use maglev_model::units::Voltage;
use serde::Serialize;

/// One gain evaluated every way.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    pub name: String,
    pub kp: f64,
    pub kd: f64,
    pub kc: f64,
    /// Seed 000's recipe in SI coordinates (m, m/s, A).
    pub seed_si: Option<SeedEllipsoid>,
    /// Seed 000's recipe in scaled coordinates (mm, mm/s, A).
    pub seed_scaled: Option<SeedEllipsoid>,
    /// The largest Hu–Lin invariant ellipsoid for this gain.
    pub lmi: Option<InvariantEllipsoid>,
    /// The same inside the state box.
    pub lmi_box: Option<InvariantEllipsoid>,
}

/// Seed 000's analysis, its grid search in two unit systems, and the LMI
/// ellipsoids, with the differences to the seed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    pub grid: Grid,
    /// The chopper's limit `u_m`.
    pub u_max: Voltage,
    /// The state box of the bounded LMI problems (SI; `None` = unbounded).
    pub bounds: Vec<Option<f64>>,
    /// The grid search in SI coordinates.
    pub grid_si: GridSearch,
    /// The grid search in scaled coordinates.
    pub grid_scaled: GridSearch,
    /// Seed 000's original and optimized gains, the two grid optima and the
    /// LMI design.
    pub cases: Vec<Case>,
    /// Where seed 000's optimum sits on this grid (fractional `i`, `j`).
    pub seed_optimum_index: [f64; 2],
    pub seed_optimum_on_grid: bool,
    /// The differences between what is computed here and the seed.
    pub notes: Vec<String>,
}

/// Evaluates gain `[kp, kd, −kc]` every way.
pub fn case(
    plant: &SaturatedPlant,
    name: &str,
    kp: f64,
    kd: f64,
    kc: f64,
    bounds: &[Option<f64>],
) -> Result<Case, LmiError> {
    let k = SaturatedPlant::pd_gain(kp, kd, kc);
    let n = plant.a.nrows();
    let (si, mm) = (StateScaling::identity(n), StateScaling::point_mm());
    let seed_si = seed_ellipsoid(plant, &k, &si);
    let lmi = |b: &[Option<f64>]| -> Result<Option<InvariantEllipsoid>, LmiError> {
        if seed_si.is_none() {
            return Ok(None);
        }
        invariant_ellipsoid(plant, Some(&k), &mm, b).map(Some)
    };
    Ok(Case {
        name: name.to_owned(),
        kp,
        kd,
        kc,
        seed_scaled: seed_ellipsoid(plant, &k, &mm),
        lmi: lmi(&vec![None; n])?,
        lmi_box: lmi(bounds)?,
        seed_si,
    })
}

/// The full seed-000 comparison for the single-point plant.
pub fn report(
    plant: &SaturatedPlant,
    grid: &Grid,
    bounds: &[Option<f64>],
) -> Result<Report, LmiError> {
    let n = plant.a.nrows();
    let grid_si = grid_search(plant, grid, &StateScaling::identity(n));
    let grid_scaled = grid_search(plant, grid, &StateScaling::point_mm());
    let (orig, opt) = (
        DoubleLoopGains::SEED000_ORIGINAL,
        DoubleLoopGains::SEED000_OPTIMIZED,
    );
    let mut cases = vec![
        case(
            plant,
            "seed 000 original",
            orig.kp,
            orig.kd,
            orig.kc,
            bounds,
        )?,
        case(plant, "seed 000 optimized", opt.kp, opt.kd, opt.kc, bounds)?,
    ];
    let same = grid_si.optimum.map(|o| (o.i, o.j)) == grid_scaled.optimum.map(|o| (o.i, o.j));
    let optima = if same {
        vec![("grid optimum (SI and mm)", &grid_si)]
    } else {
        vec![
            ("grid optimum (SI)", &grid_si),
            ("grid optimum (mm)", &grid_scaled),
        ]
    };
    for (label, g) in optima {
        if let Some(o) = g.optimum {
            cases.push(case(plant, label, o.kp, o.kd, grid.kc, bounds)?);
        }
    }
    let design = invariant_ellipsoid(plant, None, &StateScaling::point_mm(), bounds)?;
    if design.verified {
        let [kp, kd, minus_kc] = design.gain;
        cases.push(case(
            plant,
            "LMI design (K = H, in box)",
            kp,
            kd,
            -minus_kc,
            bounds,
        )?);
    }
    let index = grid.index_of(opt.kp, opt.kd);
    let mut out = Report {
        grid: *grid,
        u_max: plant.u_max,
        bounds: bounds.to_vec(),
        seed_optimum_index: [index.0, index.1],
        seed_optimum_on_grid: grid.contains(index),
        notes: Vec::new(),
        grid_si,
        grid_scaled,
        cases,
    };
    out.notes = notes(&out, opt);
    Ok(out)
}

fn notes(r: &Report, opt: DoubleLoopGains) -> Vec<String> {
    let g = &r.grid;
    let half = g.n as f64 / 2.0;
    let steps = (opt.kp - g.kp0) / g.alpha;
    let mut notes = vec![format!(
        "seed 000's optimum kp = {:.5e} is {:.0} steps of alpha = {} from kp0 = {:.5e} (grid index i = {:.0}); \
         the grid reaches +-{half:.0} steps, so it is {}. The smallest step that reaches it is alpha = {:.4e}; \
         with alpha = 1e4 it sits at i = {:.1}.",
        opt.kp,
        steps,
        g.alpha,
        g.kp0,
        r.seed_optimum_index[0],
        if r.seed_optimum_on_grid { "on the grid" } else { "unreachable" },
        (opt.kp - g.kp0).abs() / half,
        (opt.kp - g.kp0) / 1e4 + half,
    )];
    if let Some(o) = r.grid_si.optimum {
        notes.push(format!(
            "lambda_min(E) lies in [{:.4e}, {:.4e}] over the {} Hurwitz grid points (SI): the seed's \
             global-stability test lambda_min(E) >= -1 {}.",
            r.grid_si.lambda_min_e_range[0],
            r.grid_si.lambda_min_e_range[1],
            r.grid_si.stable_points,
            if r.grid_si.any_globally_stable { "passes somewhere" } else { "never passes" },
        ));
        let edge = |i: usize| i == 0 || i == g.n;
        notes.push(format!(
            "the SI volume optimum is at (i, j) = ({}, {}), kp = {:.5e}, kd = {:.5e}{}; seed 000 \
             reports kd = {:.4e} (j = {:.0}).",
            o.i,
            o.j,
            o.kp,
            o.kd,
            if edge(o.i) || edge(o.j) {
                ", on the edge of the grid (the volume keeps growing beyond it)"
            } else {
                ""
            },
            opt.kd,
            r.seed_optimum_index[1],
        ));
    }
    if let (Some(a), Some(b)) = (r.grid_si.optimum, r.grid_scaled.optimum) {
        notes.push(format!(
            "the recipe depends on the state units (the +I of the Lyapunov equation): the optimum is \
             at (i, j) = ({}, {}) in SI and ({}, {}) in mm, mm/s, A, and lambda_min(E) is {:.3e} vs {:.3e} there.",
            a.i, a.j, b.i, b.j, a.ellipsoid.lambda_min_e, b.ellipsoid.lambda_min_e
        ));
    }
    let seed_cases: Vec<&Case> = r.cases.iter().take(2).collect();
    if let [orig, opt_case] = seed_cases[..] {
        if let (Some(a), Some(b)) = (orig.seed_si, opt_case.seed_si) {
            notes.push(format!(
                "seed recipe volume, optimized / original gains: {:.3} in SI, {}.",
                b.volume / a.volume,
                match (orig.seed_scaled, opt_case.seed_scaled) {
                    (Some(x), Some(y)) => format!("{:.3} in mm, mm/s, A", y.volume / x.volume),
                    _ => "n/a in mm".to_owned(),
                }
            ));
        }
        if let (Some(s), Some(l)) = (orig.seed_si, &orig.lmi) {
            notes.push(format!(
                "the Hu-Lin LMI ellipsoid at the original gains is {:.3e} times the seed recipe's (SI \
                 volume {:.4e} vs {:.4e}); seed 000's sector argument is the special case H = mu0 K. \
                 LMI volumes do not depend on the units (scaled = SI x {:.0e}).",
                l.volume_si / s.volume,
                l.volume_si,
                s.volume,
                StateScaling::point_mm().determinant()
            ));
        }
    }
    notes
}
