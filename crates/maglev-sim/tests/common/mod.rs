//! Shared helpers: running a setup into memory, and the reduced model of
//! maglev-model run under the same sampled controller.
#![allow(dead_code)]

use maglev_control::law::WeightedLaw;
use maglev_control::{seed001, FaultMode};
use maglev_model::integrate::rk4_step;
use maglev_model::module::{ModuleCarState, ModuleInput, ModuleModel, ModuleState};
use maglev_sim::memory::MemoryRecorder;
use maglev_sim::recorder::Tee;
use maglev_sim::sim::{RunControl, SimError, Simulation};
use maglev_sim::{Setup, Summary};

/// Runs `setup`, keeping a sample every `interval` seconds.
pub fn run(setup: Setup, interval: f64) -> (MemoryRecorder, Result<Summary, SimError>) {
    let mut memory = MemoryRecorder::every(interval);
    let result = Simulation::new(setup).and_then(|mut sim| {
        let mut tee = Tee::new();
        tee.push(&mut memory);
        sim.run(&mut tee, RunControl::default())
    });
    (memory, result)
}

/// A run of the reduced module: from the levitation equilibrium, the gap
/// reference `reference`, fault mode `mode` from `fault_time` on.
pub struct Reduced {
    pub reference: f64,
    pub mode: FaultMode,
    pub fault_time: f64,
    pub duration: f64,
    /// RK4 step (s), a divisor of the 0.1 ms controller period.
    pub h: f64,
    /// The 12-state model with the car body on its springs, else the car as
    /// a constant load.
    pub car: bool,
}

/// The reduced module under seed 001's law sampled at 10 kHz (zero-order
/// hold), integrated by RK4; the state every `interval` seconds.
pub fn reduced(model: &ModuleModel, run: &Reduced, interval: f64) -> Vec<(f64, ModuleState)> {
    let Reduced {
        reference,
        mode,
        fault_time,
        duration,
        h,
        car,
    } = *run;
    let op = model.balanced_point(model.nominal_gap, model.nominal_gap);
    let x0 = model.state_at(&op);
    let mut law = WeightedLaw::new(seed001::k_prime(), seed001::ALPHA, model, &op);
    law.set_gap_reference(reference, reference);
    let per_sample = (1e-4 / h).round() as usize;
    let per_out = (interval / h).round() as usize;
    let mut x = ModuleCarState::zeros();
    x.fixed_rows_mut::<8>(0).copy_from(&x0);
    x[8] = x0[0];
    x[9] = x0[1];
    let steps = (duration / h).round() as usize;
    let mut u = ModuleInput::zeros();
    let mut out = Vec::new();
    for k in 0..=steps {
        let t = k as f64 * h;
        let beam: ModuleState = x.fixed_rows::<8>(0).into_owned();
        if k % per_out == 0 {
            out.push((t, beam));
        }
        if k % per_sample == 0 {
            let m = if t >= fault_time - 1e-12 {
                mode
            } else {
                FaultMode::HEALTHY
            };
            u = law.voltage(&beam, m);
        }
        x = if car {
            rk4_step(|x| model.derivative_with_car(x, &u), &x, h)
        } else {
            let b = rk4_step(|b: &ModuleState| model.derivative(b, &u), &beam, h);
            let mut next = x;
            next.fixed_rows_mut::<8>(0).copy_from(&b);
            next
        };
    }
    out
}

/// The shipped scenario `name` (in `scenarios/`), resolved with the files
/// it names, with its duration replaced when given.
pub fn scenario(name: &str, duration: Option<f64>) -> Setup {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    let file = maglev_sim::ScenarioFile::parse(&text, &path.display().to_string()).unwrap();
    let overrides = maglev_sim::scenario::Overrides {
        duration: duration.map(maglev_model::Time::from_s),
        ..Default::default()
    };
    file.resolve(&dir, &overrides, &mut |p| std::fs::read_to_string(p))
        .unwrap()
}

/// Largest gap difference (m) over all magnets and samples of two runs.
pub fn max_gap_difference(a: &MemoryRecorder, b: &MemoryRecorder) -> f64 {
    assert_eq!(a.samples.len(), b.samples.len());
    a.samples
        .iter()
        .zip(&b.samples)
        .flat_map(|(x, y)| {
            x.magnets
                .iter()
                .zip(&y.magnets)
                .map(|(m, n)| (m.gap - n.gap).abs().m())
        })
        .fold(0.0, f64::max)
}

/// Largest excursion (m) of any magnet's gap from `nominal` over a run.
pub fn max_excursion(a: &MemoryRecorder, nominal: f64) -> f64 {
    a.samples
        .iter()
        .flat_map(|s| s.magnets.iter().map(move |m| (m.gap.m() - nominal).abs()))
        .fold(0.0, f64::max)
}
