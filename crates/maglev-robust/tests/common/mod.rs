//! What the module-proof tests share: the CMS-3 model, a case, the
//! one-solve options and the healthy module's proof with its enclosure.
#![allow(dead_code)] // each test binary uses its own part of it

use maglev_control::chopper::FaultKind;
use maglev_control::{seed001, FaultMode};
use maglev_model::module::ModuleModel;
use maglev_model::ModuleParams;
use maglev_robust::proof::check::Transient;
use maglev_robust::proof::enclosure::{enclose, Bridges, Centre, LawData, Layout, Voltages};
use maglev_robust::proof::equilibrium::closed_loop_equilibrium;
use maglev_robust::proof::interval::Interval;
use maglev_robust::proof::transient::Window;
use maglev_robust::proof::{prove, ProofCase, ProofOptions, ProofReport};
use std::sync::OnceLock;

pub fn model() -> ModuleModel {
    ModuleModel::new(&ModuleParams::cms3())
}

pub fn case(mode: u8, kind: FaultKind, dc_voltage: f64) -> ProofCase {
    ProofCase {
        mode: FaultMode::new(mode).unwrap(),
        kind,
        dc_voltage: maglev_model::units::Voltage::from_v(dc_voltage),
    }
}

/// One small box, one decay rate: a single LMI solve per case.
pub fn quick() -> ProofOptions {
    ProofOptions {
        box_scales: vec![0.1],
        fallback_scales: vec![],
        decay_rates: vec![1.0],
        ..ProofOptions::default()
    }
}

/// The healthy module's proof (solved once for the tests that perturb it).
pub fn healthy() -> &'static ProofReport {
    static R: OnceLock<ProofReport> = OnceLock::new();
    R.get_or_init(|| {
        let c = case(0, FaultKind::MagnetOpen, 330.0);
        prove(&model(), &seed001::k_prime(), seed001::ALPHA, &c, &quick()).unwrap()
    })
}

/// The healthy loop's enclosure on the box the healthy proof used.
pub fn healthy_system() -> (maglev_robust::proof::enclosure::UncertainSystem, Transient) {
    system_with(&Bridges::full(330.0))
}

/// [`healthy_system`] with `bridges` instead of four healthy ones.
pub fn system_with(
    bridges: &Bridges,
) -> (maglev_robust::proof::enclosure::UncertainSystem, Transient) {
    let m = model();
    let k = seed001::k_prime();
    let working = vec![0, 1, 2, 3];
    let post = closed_loop_equilibrium(&m, &k, seed001::ALPHA, &working, 330.0).unwrap();
    let layout = Layout { working };
    let (centre, law) = centre_and_law(&m, &k, &layout, &post);
    let bx = healthy().proof_box.clone().unwrap();
    let sys = enclose(
        &m,
        &law,
        &layout,
        &centre,
        &bx,
        bridges,
        &Default::default(),
        Voltages::Commanded,
    )
    .unwrap();
    let tr = Transient {
        fault_state: vec![Interval::point(0.0); layout.n()],
        fault_set: None,
        lift: vec![],
        window: Window::None,
    };
    (sys, tr)
}

pub fn centre_and_law<'a>(
    m: &ModuleModel,
    k: &'a maglev_control::ModuleGain,
    layout: &Layout,
    post: &maglev_robust::proof::equilibrium::Equilibrium,
) -> (Centre, LawData<'a>) {
    let mut x = vec![0.0; layout.n()];
    x[0] = post.x[0];
    x[1] = post.x[1];
    for (kk, &j) in layout.working.iter().enumerate() {
        x[layout.cur(kk)] = post.x[4 + j];
    }
    x[layout.y(0)] = post.x[0];
    x[layout.y(1)] = post.x[1];
    let op = m.nominal_point();
    let hv = m.holding_voltage(&op);
    let xr = m.state_at(&op);
    let law = LawData {
        gain: k,
        alpha: seed001::ALPHA,
        bias: [hv[0], hv[1], hv[2], hv[3]],
        reference: std::array::from_fn(|l| xr[l]),
    };
    let centre = Centre {
        x,
        u: layout
            .working
            .iter()
            .map(|&j| post.voltage[j].v())
            .collect(),
        per_parameter: None,
    };
    (centre, law)
}
