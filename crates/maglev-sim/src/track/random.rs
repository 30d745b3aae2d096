//! A random profile: a PSD, synthesized into a table by a seeded sum of
//! sinusoids, evaluated by cubic Hermite interpolation.

use maglev_model::rng::SplitMix64;
use std::f64::consts::{PI, TAU};

/// The one-sided vertical-irregularity PSD
/// `S(Ω) = A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))` (m²/(rad/m)), Ω in rad/m:
/// the common form of the German track-irregularity spectra. The defaults
/// are the "low irregularity" coefficients A_v = 4.032e-7 m·rad,
/// Ω_c = 0.8246 rad/m, Ω_r = 0.0206 rad/m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Psd {
    pub a_v: f64,
    pub omega_c: f64,
    pub omega_r: f64,
}

impl Default for Psd {
    fn default() -> Self {
        Self {
            a_v: 4.032e-7,
            omega_c: 0.8246,
            omega_r: 0.0206,
        }
    }
}

impl Psd {
    pub fn density(&self, omega: f64) -> f64 {
        let w2 = omega * omega;
        self.a_v * self.omega_c.powi(2)
            / ((w2 + self.omega_r.powi(2)) * (w2 + self.omega_c.powi(2)))
    }

    /// `∫ S dΩ` over `[lo, hi]` in closed form (partial fractions), the
    /// variance (m²) of a profile band-limited to it.
    pub fn variance(&self, lo: f64, hi: f64) -> f64 {
        let (c, r) = (self.omega_c, self.omega_r);
        // Ω_c²/((Ω²+Ω_r²)(Ω²+Ω_c²)) = Ω_c²/(Ω_c²−Ω_r²) (1/(Ω²+Ω_r²) − 1/(Ω²+Ω_c²))
        let prim = |w: f64| (w / r).atan() / r - (w / c).atan() / c;
        self.a_v * c * c / (c * c - r * r) * (prim(hi) - prim(lo))
    }
}

/// How to synthesize a random profile: the PSD, its band, and the seed of
/// its random generator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomSpec {
    pub psd: Psd,
    /// Shortest and longest wavelength synthesized (m).
    pub wavelength_min: f64,
    pub wavelength_max: f64,
    /// Number of sinusoids (log-spaced frequency bins).
    pub components: usize,
    pub rng_seed: u64,
    /// The profile is zero before `start` and fades in over `taper` (m), so
    /// a run starts from a flat track under the vehicle.
    pub start: f64,
    pub taper: f64,
}

impl RandomSpec {
    /// Defaults of the synthesis, for what a scenario leaves out: the
    /// band's shortest and longest wavelength (m), the sinusoids, the
    /// fade-in (m) and the generator's seed.
    pub const WAVELENGTH_MIN: f64 = 0.5;
    pub const WAVELENGTH_MAX: f64 = 50.0;
    pub const COMPONENTS: usize = 200;
    pub const TAPER: f64 = 5.0;
    pub const RNG_SEED: u64 = 1;
}

/// One sinusoid of a synthesized profile.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Component {
    amplitude: f64,
    omega: f64,
    phase: f64,
}

/// A profile tabulated on a uniform grid: values and slopes, evaluated by
/// cubic Hermite interpolation (a sum of hundreds of sinusoids per magnet
/// and step would cost more than the rest of the simulation).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    s0: f64,
    ds: f64,
    inv_ds: f64,
    z: Vec<f64>,
    slope: Vec<f64>,
}

/// Grid points per shortest wavelength of a random profile.
const POINTS_PER_WAVELENGTH: f64 = 40.0;

impl Table {
    /// Points of the table [`Table::synthesize`] builds over `[s_min, s_max]`
    /// (what the cost estimate charges; saturating).
    pub fn samples(spec: &RandomSpec, s_min: f64, s_max: f64) -> u64 {
        let ds = spec.wavelength_min / POINTS_PER_WAVELENGTH;
        (((s_max - s_min) / ds).ceil() as u64).saturating_add(2)
    }

    /// Points of the table.
    pub fn len(&self) -> usize {
        self.z.len()
    }

    pub fn is_empty(&self) -> bool {
        self.z.is_empty()
    }

    /// Synthesizes `spec` over `[s_min, s_max]` by a seeded sum of sinusoids:
    /// one per log-spaced bin, at a random frequency inside it, amplitude
    /// `√(2 S(Ω) ΔΩ)`, random phase.
    pub fn synthesize(spec: &RandomSpec, s_min: f64, s_max: f64) -> Self {
        let components = components(spec);
        let ds = spec.wavelength_min / POINTS_PER_WAVELENGTH;
        let n = Self::samples(spec, s_min, s_max) as usize;
        let (mut z, mut slope) = (vec![0.0; n], vec![0.0; n]);
        // Each sinusoid on the uniform grid, added in the components' order
        // as `sum` adds them: its phase advances by `ω ds` from point to
        // point, a rotation of (cos, sin) instead of a `sin_cos` per term
        // and point (a sweep case builds a table of thousands of points from
        // hundreds of terms). Every RESYNC points the phase is set exactly
        // again, so the rotations' round-off (~1e-16 a step) stays below
        // 1e-14 of an amplitude.
        const RESYNC: usize = 64;
        for c in &components {
            let (step_sin, step_cos) = (c.omega * ds).sin_cos();
            let (mut sin, mut cos) = (0.0, 0.0);
            for k in 0..n {
                if k % RESYNC == 0 {
                    let s = s_min + k as f64 * ds - spec.start;
                    (sin, cos) = (c.omega * s + c.phase).sin_cos();
                }
                z[k] += c.amplitude * cos;
                slope[k] -= c.amplitude * c.omega * sin;
                (sin, cos) = (
                    sin * step_cos + cos * step_sin,
                    cos * step_cos - sin * step_sin,
                );
            }
        }
        for k in 0..n {
            let s = s_min + k as f64 * ds;
            (z[k], slope[k]) = taper(spec, s, (z[k], slope[k]));
        }
        Self {
            s0: s_min,
            ds,
            inv_ds: 1.0 / ds,
            z,
            slope,
        }
    }

    /// Height and slope at `s`; constant beyond the ends.
    pub fn eval(&self, s: f64) -> (f64, f64) {
        let u = (s - self.s0) * self.inv_ds;
        if u <= 0.0 {
            return (self.z[0], 0.0);
        }
        let last = self.z.len() - 1;
        if u >= last as f64 {
            return (self.z[last], 0.0);
        }
        let k = u as usize;
        let t = u - k as f64;
        let (y0, y1) = (self.z[k], self.z[k + 1]);
        let (m0, m1) = (self.slope[k] * self.ds, self.slope[k + 1] * self.ds);
        let (t2, t3) = (t * t, t * t * t);
        let z = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * y1
            + (t3 - t2) * m1;
        let dz = (6.0 * t2 - 6.0 * t) * y0
            + (3.0 * t2 - 4.0 * t + 1.0) * m0
            + (-6.0 * t2 + 6.0 * t) * y1
            + (3.0 * t2 - 2.0 * t) * m1;
        (z, dz * self.inv_ds)
    }
}

fn components(spec: &RandomSpec) -> Vec<Component> {
    let mut rng = SplitMix64::new(spec.rng_seed);
    let lo = TAU / spec.wavelength_max;
    let hi = TAU / spec.wavelength_min;
    let n = spec.components.max(1);
    let ratio = (hi / lo).powf(1.0 / n as f64);
    (0..n)
        .map(|k| {
            let a = lo * ratio.powi(k as i32);
            let b = a * ratio;
            let omega = a + (b - a) * rng.uniform();
            Component {
                amplitude: (2.0 * spec.psd.variance(a, b)).sqrt(),
                omega,
                phase: TAU * rng.uniform(),
            }
        })
        .collect()
}

/// Sum of the sinusoids and its derivative at `s`: what the table holds at
/// its points.
#[cfg(test)]
fn sum(components: &[Component], s: f64) -> (f64, f64) {
    components.iter().fold((0.0, 0.0), |(z, m), c| {
        let (sin, cos) = (c.omega * s + c.phase).sin_cos();
        (z + c.amplitude * cos, m - c.amplitude * c.omega * sin)
    })
}

/// Applies the fade-in window (raised cosine) to a value and its slope.
fn taper(spec: &RandomSpec, s: f64, (z, m): (f64, f64)) -> (f64, f64) {
    let u = (s - spec.start) / spec.taper.max(f64::MIN_POSITIVE);
    if u <= 0.0 {
        (0.0, 0.0)
    } else if u >= 1.0 {
        (z, m)
    } else {
        let w = (1.0 - (PI * u).cos()) / 2.0;
        let dw = PI * (PI * u).sin() / (2.0 * spec.taper);
        (w * z, w * m + dw * z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> RandomSpec {
        RandomSpec {
            psd: Psd::default(),
            wavelength_min: 0.5,
            wavelength_max: 50.0,
            components: 200,
            rng_seed: 3,
            start: 0.0,
            taper: 1.0,
        }
    }

    #[test]
    fn synthesized_variance_matches_the_psd() {
        let spec = spec();
        let table = Table::synthesize(&spec, 0.0, 2000.0);
        let n = 200_000;
        let var: f64 = (0..n)
            .map(|k| table.eval(10.0 + k as f64 * 0.00995).0.powi(2))
            .sum::<f64>()
            / n as f64;
        let expect = spec.psd.variance(TAU / 50.0, TAU / 0.5);
        // The band is dominated by its longest waves (50 m): 2 km holds
        // only ~40 of them, so the sample variance scatters by ~20 %.
        assert!((var / expect - 1.0).abs() < 0.3, "{var} vs {expect}");
    }

    #[test]
    fn hermite_table_reproduces_the_sum_and_its_slope() {
        let spec = spec();
        let table = Table::synthesize(&spec, -5.0, 50.0);
        let comps = components(&spec);
        for k in 0..400 {
            let s = 2.0 + k as f64 * 0.1173;
            let (z, m) = table.eval(s);
            let (ze, me) = sum(&comps, s - spec.start);
            // 40 grid points per shortest wave: cubic Hermite error
            // ~(2π/40)⁴/384 ≈ 2e-6 of an amplitude (~1e-4 m): below 1e-8 m;
            // the slope loses one order.
            assert!((z - ze).abs() < 1e-8, "{s}: {z} vs {ze}");
            assert!((m - me).abs() < 1e-6, "{s}: {m} vs {me}");
        }
    }

    #[test]
    fn table_points_are_the_sum() {
        // The rotations between resynchronisations add round-off only.
        let spec = RandomSpec {
            taper: 0.0,
            start: -10.0,
            ..spec()
        };
        let table = Table::synthesize(&spec, 0.0, 30.0);
        let comps = components(&spec);
        for k in 0..table.len() {
            let s = k as f64 * table.ds;
            let (ze, me) = sum(&comps, s - spec.start);
            assert!(
                (table.z[k] - ze).abs() < 1e-15,
                "{s}: {} vs {ze}",
                table.z[k]
            );
            assert!((table.slope[k] - me).abs() < 1e-13, "{s}");
        }
    }
}
