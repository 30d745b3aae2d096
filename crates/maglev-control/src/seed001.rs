//! Seed 001's fault-tolerant gain, its uncertainty and its chopper gain.

use maglev_model::module::ModuleA;
use nalgebra::SMatrix;

/// The 4×8 gain of the weighted law `U = L(R − αK'X)`; row `m` drives magnet `m`.
pub type ModuleGain = SMatrix<f64, 4, 8>;

/// Chopper gain `α` of seed 001.
pub const ALPHA: f64 = 320.0;

/// The seed's weighted gain `K'` (SI state: m, m/s, A).
#[rustfmt::skip]
pub fn k_prime() -> ModuleGain {
    ModuleGain::from_row_slice(&[
        -3117.3,  1258.2, -77.6, -19.3, 0.12, 0.0,  0.0,  0.0,
        -3117.3,  1258.2, -77.6, -19.3, 0.0,  0.12, 0.0,  0.0,
         1258.2, -3117.3, -19.3, -77.6, 0.0,  0.0,  0.12, 0.0,
         1258.2, -3117.3, -19.3, -77.6, 0.0,  0.0,  0.0,  0.12,
    ])
}

/// The seed's bounded perturbation `ΔA` for gap variations of ±1 mm, as
/// printed (rows 3..8 nonzero).
#[rustfmt::skip]
pub fn delta_a() -> ModuleA {
    ModuleA::from_row_slice(&[
        0.0,   0.0,   0.0,  0.0,  0.0,   0.0,   0.0,   0.0,
        0.0,   0.0,   0.0,  0.0,  0.0,   0.0,   0.0,   0.0,
        -0.76, 0.34,  0.0,  0.0,  -0.02, -0.01, -0.01, 0.01,
        0.34,  -0.76, 0.0,  0.0,  0.01,  -0.01, -0.01, -0.02,
        0.0,   0.0,   0.01, 0.0,  0.04,  0.0,   0.0,   0.0,
        0.0,   0.0,   0.05, 0.03, 0.0,   0.04,  0.0,   0.0,
        0.0,   0.0,   0.03, 0.05, 0.0,   0.0,   0.04,  0.0,
        0.0,   0.0,   0.0,  0.08, 0.0,   0.0,   0.0,   0.04,
    ])
}

/// Seed 001's weighting of a 4×8 gain: the controller of each module end
/// drives its two magnets alike, so the gap and velocity columns of rows 1
/// and 2 become `(2k1 + k2)/3` and those of rows 3 and 4 `(k3 + 2k4)/3`
/// (lever-arm weights); the current columns are kept.
///
/// ```
/// use maglev_control::seed001::{k_prime, weight};
/// // The seed's K' is already weighted: weighting it again changes nothing.
/// assert!((weight(&k_prime()) - k_prime()).amax() < 1e-9);
/// ```
pub fn weight(k: &ModuleGain) -> ModuleGain {
    let mut w = *k;
    for c in 0..4 {
        let front = (2.0 * k[(0, c)] + k[(1, c)]) / 3.0;
        let back = (k[(2, c)] + 2.0 * k[(3, c)]) / 3.0;
        w[(0, c)] = front;
        w[(1, c)] = front;
        w[(2, c)] = back;
        w[(3, c)] = back;
    }
    w
}
