//! The coils of a run stepped together: their inputs and results as
//! arrays, every coil through the branch-free common case of
//! [`Stepper::advance`] in one loop, the few that leave it again one by one.

use super::{Advance, Stepper};
use crate::wide::with_avx;

/// What the steps of a batch of coils did, one slot per coil: the fields
/// of [`Advance`] as arrays, which a loop over the coils reads and writes
/// four at a time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Advances {
    pub current: Vec<f64>,
    pub force: Vec<f64>,
    pub impulse: Vec<f64>,
    pub volt_seconds: Vec<f64>,
}

impl Advances {
    /// `n` broken coils' steps.
    pub fn new(n: usize) -> Self {
        Self {
            current: vec![0.0; n],
            force: vec![0.0; n],
            impulse: vec![0.0; n],
            volt_seconds: vec![0.0; n],
        }
    }

    pub fn get(&self, k: usize) -> Advance {
        Advance {
            current: self.current[k],
            force: self.force[k],
            impulse: self.impulse[k],
            volt_seconds: self.volt_seconds[k],
        }
    }

    pub fn set(&mut self, k: usize, a: Advance) {
        self.current[k] = a.current;
        self.force[k] = a.force;
        self.impulse[k] = a.impulse;
        self.volt_seconds[k] = a.volt_seconds;
    }
}

/// The coils of a run advanced together ([`Stepper::advance_all`]): the
/// inputs their caller does not already hold, and what each step did, one
/// slot per magnet.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Batch {
    /// Voltage (V) over the step, and the gap (m) at its end.
    pub voltage: Vec<f64>,
    pub gap_end: Vec<f64>,
    /// The step of each coil.
    pub advance: Advances,
    /// Whether a coil's step took the common case (scratch).
    pub(super) common: Vec<bool>,
}

impl Batch {
    /// Room for `n` coils, all zero.
    pub fn new(n: usize) -> Self {
        Self {
            voltage: vec![0.0; n],
            gap_end: vec![0.0; n],
            advance: Advances::new(n),
            common: vec![false; n],
        }
    }
}

impl Stepper {
    /// [`Stepper::advance`] of every coil of `batch` over `dt`, from the
    /// currents `current` and the gaps `gap_start` at the step's start,
    /// into its `advance`. The coils are independent, and one coil's step
    /// is a long chain of dependent arithmetic: a loop without branches
    /// over all of them lets the processor overlap the chains (and the
    /// compiler pair them in vector registers), where one coil at a time
    /// waits on each. So every coil first takes `Stepper::common`; the few
    /// that leave the common case (near saturation or the series' bounds,
    /// a current reaching zero) are then stepped again by `advance`. The
    /// result is `advance`'s to the bit.
    pub fn advance_all(&self, current: &[f64], gap_start: &[f64], batch: &mut Batch, dt: f64) {
        // Compiled for AVX-512 or AVX where the processor has it: eight or
        // four coils to a vector register, the same IEEE operations.
        with_avx(
            #[inline(always)]
            || self.common_all(current, gap_start, batch, dt),
        );
        self.fall_back(current, gap_start, batch, dt);
    }

    /// Every coil of `batch` through [`Stepper::common`].
    #[inline(always)]
    fn common_all(&self, current: &[f64], gap_start: &[f64], batch: &mut Batch, dt: f64) {
        let n = batch.voltage.len();
        let Batch {
            voltage,
            gap_end,
            advance,
            common,
        } = batch;
        // Slices of one length, so that the loop indexes them unchecked.
        let (current, gap_start) = (&current[..n], &gap_start[..n]);
        let (voltage, gap_end, common) = (&voltage[..n], &gap_end[..n], &mut common[..n]);
        let (i1, force) = (&mut advance.current[..n], &mut advance.force[..n]);
        let (impulse, volt_seconds) = (&mut advance.impulse[..n], &mut advance.volt_seconds[..n]);
        for k in 0..n {
            let (adv, ok) = self.common(current[k], voltage[k], gap_start[k], gap_end[k], dt);
            i1[k] = adv.current;
            force[k] = adv.force;
            impulse[k] = adv.impulse;
            volt_seconds[k] = adv.volt_seconds;
            common[k] = ok;
        }
    }

    /// The coils of `batch` that left the common case, by [`Stepper::advance`].
    fn fall_back(&self, current: &[f64], gap_start: &[f64], batch: &mut Batch, dt: f64) {
        let b = batch;
        for k in (0..b.voltage.len()).filter(|&k| !b.common[k]) {
            let adv = self.advance(current[k], b.voltage[k], gap_start[k], b.gap_end[k], dt);
            b.advance.set(k, adv);
        }
    }
}
