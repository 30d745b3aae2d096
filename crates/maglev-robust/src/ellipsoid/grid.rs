//! Seed 000's grid search of its recipe over `(kp, kd)`.

use super::seed::{fixed, recipe3, SaturatedPlant, SeedEllipsoid};
use crate::scaling::StateScaling;
use maglev_control::double_loop::DoubleLoopGains;
use nalgebra::{Matrix3, RowVector3, Vector3};
use rayon::prelude::*;
use serde::Serialize;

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
                recipe3(&a, &b, &k, plant.u_max.v()).map(|ellipsoid| GridPoint {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_indices_of_the_seed_optimum() {
        // docs/physics.md, "The suspension point": 460 steps of α = 1000
        // from kp0; α = 1e4 puts it at i = 4.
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
