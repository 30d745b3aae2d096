//! Monte Carlo samples of the plant: the factors each sample draws on the
//! force constant, the beam masses and the car mass, and the spread that
//! encloses them all (for a proof that covers every sample).

use crate::spec::Spread;
use maglev_model::rng::SplitMix64;
use maglev_robust::proof;
use maglev_sim::Setup;

/// Perturbs the plant (not the controller, which keeps the nominal model)
/// for Monte Carlo sample `sample`; sample 0 is the nominal plant.
pub fn perturb(setup: &mut Setup, spread: &Spread, seed: u64, sample: usize) {
    if sample == 0 {
        return;
    }
    let [fc, fb, fm] = sample_factors(spread, seed, sample);
    let v = &mut setup.vehicle;
    v.coil.magnet.force_constant *= fc;
    for c in &mut v.carriers {
        c.mass *= fb;
        c.inertia = c.inertia.map(|i| i * fb);
    }
    if let Some(car) = &mut v.car {
        car.mass *= fm;
        car.inertia = car.inertia.map(|i| i * fm);
    }
    for s in &mut v.springs {
        s.preload *= fm;
    }
    for l in &mut v.loads {
        l.force *= fm;
    }
}

/// The factors of Monte Carlo sample `sample` (1 for sample 0) on the
/// force constant, the beam masses and the car mass, as [`perturb`]
/// applies them.
pub fn sample_factors(spread: &Spread, seed: u64, sample: usize) -> [f64; 3] {
    if sample == 0 {
        return [1.0; 3];
    }
    let mut rng = SplitMix64::new(seed ^ (sample as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut factor = |sigma: f64| 1.0 + sigma * rng.normal();
    [
        factor(spread.magnet),
        factor(spread.beam_mass),
        factor(spread.car_mass),
    ]
}

/// The relative half-widths that enclose every sample a sweep draws: the
/// largest `|factor − 1|` of each parameter over samples `1..=samples`,
/// for a proof that covers them all ([`Analyses::prove`](crate::Analyses::prove)).
pub fn realized_spread(spread: &Spread, seed: u64, samples: usize) -> proof::Spread {
    let mut w = [0.0f64; 3];
    for sample in 1..=samples {
        for (w, f) in w.iter_mut().zip(sample_factors(spread, seed, sample)) {
            *w = w.max((f - 1.0).abs());
        }
    }
    proof::Spread {
        force_constant: w[0],
        beam_mass: w[1],
        car_mass: w[2],
    }
}
