//! Seed 000's attraction ellipsoid under output saturation, its grid search
//! over `(kp, kd)`, and the largest invariant ellipsoid by LMI (Hu & Lin).
//!
//! The loop is `ẋ = Ax + B sat(Kx)`, `x = [Δz, Δż, Δi]`, `K = [kp, kd, −kc]`,
//! `|u| ≤ u_m`. Seed 000 solves `(A+BK)ᵀP + P(A+BK) + I = 0`, forms
//! `E = (BK)ᵀP + P(BK)` and, when `λmin(E) < −1`, takes
//! `r = u_m² / ((K P⁻¹ Kᵀ)(1 + 1/λmin(E))²)`: on `{xᵀPx < r}` the saturation
//! factor `μ = u_m/|Kx|` stays above `μ0 = 1 + 1/λmin(E)`, which keeps
//! `V̇ = xᵀ(−I + (μ − 1)E)x` negative. The volume of the ellipsoid is
//! `V_n r^(n/2)/√det P`. The `+ I` makes all of this depend on the units of
//! the state, so it is computed in the coordinates of a [`StateScaling`].
//!
//! Seed 000's sector argument is the special case `H = μ0 K` of Hu & Lin's
//! condition: `{xᵀQ⁻¹x ≤ 1}` is contractively invariant if some `H` has
//! `|Hx| ≤ u_m` on it and both `A + BK` and `A + BH` satisfy the Lyapunov
//! inequality with `Q⁻¹`. With `Z = HQ` (and `Y = KQ` when the gain is
//! designed too) this is an LMI, and `det(Q)^(1/3)` is maximized exactly.

use crate::lmi::{Affine, LmiError, Problem, Solution};
use crate::lyapunov::lyapunov_static;
use crate::scaling::StateScaling;
use maglev_control::double_loop::DoubleLoopGains;
use maglev_model::point::PointModel;
use nalgebra::{DMatrix, Matrix3, RowVector3, SMatrix, Vector3};
use rayon::prelude::*;
use serde::Serialize;

/// Volume of the unit ball in `n` dimensions.
pub fn unit_ball_volume(n: usize) -> f64 {
    match n {
        0 => 1.0,
        1 => 2.0,
        _ => unit_ball_volume(n - 2) * 2.0 * std::f64::consts::PI / n as f64,
    }
}

/// The single-point plant with saturated input, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct SaturatedPlant {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    /// `u_m` (V).
    pub u_max: f64,
}

impl SaturatedPlant {
    /// The linearized point model and its chopper limit.
    pub fn point(model: &PointModel, u_max: f64) -> Self {
        let (a, b) = model.linearize();
        Self {
            a: crate::polytope::dynamic(&a),
            b: crate::polytope::dynamic(&b),
            u_max,
        }
    }

    /// `K = [kp, kd, −kc]`: seed 000's loop without the integral.
    pub fn pd_gain(kp: f64, kd: f64, kc: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(1, 3, &[kp, kd, -kc])
    }
}

/// Seed 000's ellipsoid for one gain, in the coordinates it was computed in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeedEllipsoid {
    /// `λmin(E)`; `≥ −1` would make the saturated loop globally stable.
    pub lambda_min_e: f64,
    /// `r` of `{xᵀPx < r}` (infinite when globally stable).
    pub r: f64,
    /// Volume of the ellipsoid (product of the state units).
    pub volume: f64,
    /// `λmin(E) ≥ −1`.
    pub globally_stable: bool,
}

/// Seed 000's recipe for gain `k` (SI) in the coordinates `s`; `None` when
/// `A + BK` is not Hurwitz (no positive definite `P`) or the plant has more
/// than 4 states (the recipe is for a single suspension point).
pub fn seed_ellipsoid(
    plant: &SaturatedPlant,
    k: &DMatrix<f64>,
    s: &StateScaling,
) -> Option<SeedEllipsoid> {
    let (a, b, k) = (s.system(&plant.a), s.input(&plant.b), s.gain(k));
    let u = plant.u_max;
    match a.nrows() {
        1 => recipe1(&fixed(&a), &fixed(&b), &fixed(&k), u),
        2 => recipe2(&fixed(&a), &fixed(&b), &fixed(&k), u),
        3 => recipe3(&fixed(&a), &fixed(&b), &fixed(&k), u),
        4 => recipe4(&fixed(&a), &fixed(&b), &fixed(&k), u),
        _ => None,
    }
}

fn fixed<const R: usize, const C: usize>(m: &DMatrix<f64>) -> SMatrix<f64, R, C> {
    SMatrix::from_fn(|i, j| m[(i, j)])
}

/// The recipe in one set of coordinates (`a`, `b`, `k` already scaled),
/// statically sized: the grid evaluates it 10⁴ times. One body, instantiated
/// for `N` states (`M = N(N+1)/2` Lyapunov unknowns) by the macro below.
macro_rules! recipe {
    ($name:ident, $n:literal, $m:literal) => {
        fn $name(
            a: &SMatrix<f64, $n, $n>,
            b: &SMatrix<f64, $n, 1>,
            k: &SMatrix<f64, 1, $n>,
            u_max: f64,
        ) -> Option<SeedEllipsoid> {
            let bk = b * k;
            let cl = a + bk;
            // With Q = I ≻ 0, A + BK is Hurwitz exactly when the (unique)
            // solution is positive definite: the Cholesky factorization is
            // the test.
            let p = lyapunov_static::<$n, $m>(&cl, &SMatrix::identity()).ok()?;
            let chol = p.cholesky()?;
            let e = bk.transpose() * p + p * bk;
            finish(
                e.symmetric_eigenvalues().min(),
                (k * chol.solve(&k.transpose()))[0],
                chol.determinant(),
                $n,
                u_max,
            )
        }
    };
}

recipe!(recipe1, 1, 1);
recipe!(recipe2, 2, 3);
recipe!(recipe3, 3, 6);
recipe!(recipe4, 4, 10);

/// `r = u_m² / ((K P⁻¹ Kᵀ)(1 + 1/λmin(E))²)` and the volume
/// `V_n r^(n/2) / √det P`.
fn finish(lambda_min_e: f64, kpk: f64, det_p: f64, n: usize, u_max: f64) -> Option<SeedEllipsoid> {
    let globally_stable = lambda_min_e >= -1.0;
    let r = if globally_stable {
        f64::INFINITY
    } else {
        let mu0 = 1.0 + 1.0 / lambda_min_e;
        u_max * u_max / (kpk * mu0 * mu0)
    };
    Some(SeedEllipsoid {
        lambda_min_e,
        r,
        volume: unit_ball_volume(n) * r.powf(n as f64 / 2.0) / det_p.sqrt(),
        globally_stable,
    })
}

/// Seed 000's grid: `kp(i) = kp0 + (i − n/2) α`, `kd(j) = kd0 + (j − n/2) β`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Grid {
    pub kp0: f64,
    pub kd0: f64,
    pub kc: f64,
    /// `n`: the grid has `n + 1` points per axis.
    pub n: usize,
    pub alpha: f64,
    pub beta: f64,
}

impl Grid {
    /// The seed's grid around its original gains: `n = 100`, `α = 1000`,
    /// `β = 200`.
    pub fn seed() -> Self {
        let g = DoubleLoopGains::SEED000_ORIGINAL;
        Self {
            kp0: g.kp,
            kd0: g.kd,
            kc: g.kc,
            n: 100,
            alpha: 1000.0,
            beta: 200.0,
        }
    }

    pub fn kp(&self, i: usize) -> f64 {
        self.kp0 + (i as f64 - self.n as f64 / 2.0) * self.alpha
    }

    pub fn kd(&self, j: usize) -> f64 {
        self.kd0 + (j as f64 - self.n as f64 / 2.0) * self.beta
    }

    /// The (fractional) grid indices of a gain pair: where it would sit.
    pub fn index_of(&self, kp: f64, kd: f64) -> (f64, f64) {
        (
            (kp - self.kp0) / self.alpha + self.n as f64 / 2.0,
            (kd - self.kd0) / self.beta + self.n as f64 / 2.0,
        )
    }

    /// Whether the fractional indices land on the grid.
    pub fn contains(&self, index: (f64, f64)) -> bool {
        let inside = |x: f64| x >= -1e-9 && x <= self.n as f64 + 1e-9;
        inside(index.0) && inside(index.1)
    }
}

/// One grid point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GridPoint {
    pub i: usize,
    pub j: usize,
    pub kp: f64,
    pub kd: f64,
    pub ellipsoid: SeedEllipsoid,
}

/// The grid search in one set of coordinates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GridSearch {
    /// Points evaluated with a Hurwitz `A + BK`.
    pub stable_points: usize,
    pub points: usize,
    /// The largest volume on the grid.
    pub optimum: Option<GridPoint>,
    /// Some point had `λmin(E) ≥ −1` (seed 000's test for global stability).
    pub any_globally_stable: bool,
    /// The range of `λmin(E)` over the stable points.
    pub lambda_min_e_range: [f64; 2],
}

/// Evaluates seed 000's recipe on every grid point (rows in parallel) of
/// the 3-state point plant.
///
/// # Panics
/// When the plant does not have 3 states.
pub fn grid_search(plant: &SaturatedPlant, grid: &Grid, s: &StateScaling) -> GridSearch {
    let a: Matrix3<f64> = fixed(&s.system(&plant.a));
    let b: Vector3<f64> = fixed(&s.input(&plant.b));
    let t = s.diagonal();
    let points: Vec<GridPoint> = (0..=grid.n)
        .into_par_iter()
        .flat_map_iter(|i| {
            (0..=grid.n).filter_map(move |j| {
                let (kp, kd) = (grid.kp(i), grid.kd(j));
                let k = RowVector3::new(kp / t[0], kd / t[1], -grid.kc / t[2]);
                recipe3(&a, &b, &k, plant.u_max).map(|ellipsoid| GridPoint {
                    i,
                    j,
                    kp,
                    kd,
                    ellipsoid,
                })
            })
        })
        .collect();
    let lambdas = points.iter().map(|p| p.ellipsoid.lambda_min_e);
    GridSearch {
        stable_points: points.len(),
        points: (grid.n + 1) * (grid.n + 1),
        any_globally_stable: points.iter().any(|p| p.ellipsoid.globally_stable),
        lambda_min_e_range: [
            lambdas.clone().fold(f64::INFINITY, f64::min),
            lambdas.fold(f64::NEG_INFINITY, f64::max),
        ],
        optimum: points
            .iter()
            .copied()
            .max_by(|x, y| x.ellipsoid.volume.total_cmp(&y.ellipsoid.volume)),
    }
}

/// The largest contractively invariant ellipsoid found by the Hu–Lin LMI.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InvariantEllipsoid {
    /// The gain (SI): fixed for analysis, designed otherwise.
    pub gain: [f64; 3],
    /// The auxiliary gain `H` (SI) with `|Hx| ≤ u_m` on the ellipsoid.
    pub aux_gain: [f64; 3],
    /// Volume of `{xᵀQ⁻¹x ≤ 1}` in SI units (m · m/s · A).
    pub volume_si: f64,
    /// The same in the scaled coordinates (mm · mm/s · A).
    pub volume_scaled: f64,
    /// Semi-axis extents along Δz (mm), Δż (mm/s), Δi (A): `√Q_kk`.
    pub extent: [f64; 3],
    /// `Q` (rows) in the scaled coordinates it was solved in: the ellipsoid
    /// is `{x_s : x_sᵀ Q⁻¹ x_s ≤ 1}`.
    pub q_scaled: Vec<Vec<f64>>,
    /// Every constraint re-checked in f64.
    pub verified: bool,
    pub solver_status: String,
}

/// Hu–Lin analysis (`k = Some(K)`, SI) or design (`None`) of the largest
/// invariant ellipsoid, solved in the coordinates `s`. `bounds` (SI, one per
/// state, `None` for unbounded) keep the ellipsoid inside `|x_k| ≤ b_k`
/// (`Q_kk ≤ b_k²`, linear in `Q`): without them the design problem is
/// unbounded — the ellipsoid stretches along the stable directions.
pub fn invariant_ellipsoid(
    plant: &SaturatedPlant,
    k: Option<&DMatrix<f64>>,
    s: &StateScaling,
    bounds: &[Option<f64>],
) -> Result<InvariantEllipsoid, LmiError> {
    let (a, b) = (s.system(&plant.a), s.input(&plant.b));
    let n = a.nrows();
    let mut prob = Problem::new();
    let q = prob.symmetric(n);
    let z = prob.matrix(1, n);
    let qe = q.expr();
    // Design: K = H, i.e. Y = Z. Any Y that satisfies the K vertex with the
    // optimal (Q, Z) gives the same ellipsoid, and Y = Z always does, so the
    // optimum is that of a free Y with a well-defined gain (the saturation
    // is then never active on the ellipsoid).
    let y = match k {
        Some(k) => qe.lmul(&s.gain(k)),
        None => z.expr(),
    };
    let lyap = |g: &Affine| qe.lmul(&a).sym() + g.lmul(&b).sym();
    prob.strict_nsd_shaped("(A + BK)Q + Q(A + BK)ᵀ", lyap(&y), &qe);
    prob.strict_nsd_shaped("(A + BH)Q + Q(A + BH)ᵀ", lyap(&z.expr()), &qe);
    let um2 = DMatrix::from_element(1, 1, plant.u_max * plant.u_max);
    prob.psd(
        "[[u_m², Z], [Zᵀ, Q]]",
        Affine::sym_block(Affine::constant(um2), z.expr(), qe.clone()),
        0.0,
    );
    for (i, b) in bounds.iter().enumerate() {
        if let Some(b) = b {
            let bs = b * s.diagonal()[i];
            let qii = Affine::from(q.entry(i, i));
            prob.psd(
                format!("Q{i}{i} <= b{i}²"),
                Affine::constant(DMatrix::from_element(1, 1, bs * bs)) - qii,
                0.0,
            );
        }
    }
    let t = prob.det_root("volume", &qe);
    prob.maximize(&Affine::from(t));
    let sol = prob.solve()?;
    Ok(describe(&sol, &q, &z, k, s, n))
}

fn describe(
    sol: &Solution,
    q: &crate::lmi::SymVar,
    z: &crate::lmi::MatVar,
    k: Option<&DMatrix<f64>>,
    s: &StateScaling,
    n: usize,
) -> InvariantEllipsoid {
    let qv = sol.sym(q);
    let q_inv = qv
        .clone()
        .try_inverse()
        .unwrap_or_else(|| DMatrix::zeros(n, n));
    let h_si = s.gain_to_si(&(sol.mat(z) * &q_inv));
    let h = [h_si[0], h_si[1], h_si[2]];
    let gain = k.map_or(h, |k| [k[0], k[1], k[2]]);
    let det = qv.determinant().max(0.0);
    let volume_scaled = unit_ball_volume(n) * det.sqrt();
    InvariantEllipsoid {
        gain,
        aux_gain: h,
        volume_si: volume_scaled / s.determinant(),
        volume_scaled,
        extent: [qv[(0, 0)].sqrt(), qv[(1, 1)].sqrt(), qv[(2, 2)].sqrt()],
        q_scaled: qv.row_iter().map(|r| r.iter().copied().collect()).collect(),
        verified: sol.verified(),
        solver_status: sol.status.clone(),
    }
}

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
    pub u_max: f64,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_ball_volumes() {
        assert_eq!(unit_ball_volume(1), 2.0);
        assert!((unit_ball_volume(2) - std::f64::consts::PI).abs() < 1e-15);
        assert!((unit_ball_volume(3) - 4.0 * std::f64::consts::PI / 3.0).abs() < 1e-15);
    }

    #[test]
    fn grid_indices_of_the_seed_optimum() {
        // DESIGN.md 4.2: 460 steps of α = 1000 from kp0; α = 1e4 puts it at i = 4.
        let g = Grid::seed();
        let opt = DoubleLoopGains::SEED000_OPTIMIZED;
        let (i, j) = g.index_of(opt.kp, opt.kd);
        assert!((i - (50.0 - 460.0)).abs() < 1e-9);
        assert!((j - 32.0).abs() < 1e-9);
        assert!(!g.contains((i, j)));
        let g4 = Grid { alpha: 1e4, ..g };
        assert!((g4.index_of(opt.kp, opt.kd).0 - 4.0).abs() < 1e-9);
    }
}
