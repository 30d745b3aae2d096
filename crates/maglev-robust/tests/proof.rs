use maglev_control::{seed001, FaultMode};
use maglev_model::{module::ModuleModel, ModuleParams};
use maglev_robust::proof::{prove, FaultKind, ProofCase, ProofOptions};

#[test]
#[ignore]
fn explore() {
    let model = ModuleModel::new(&ModuleParams::cms3());
    let k = seed001::k_prime();
    let modes: Vec<u8> = std::env::var("MODES")
        .map(|s| s.split(',').map(|x| x.parse().unwrap()).collect())
        .unwrap_or(vec![0, 1, 5]);
    let kind = match std::env::var("KIND").as_deref() {
        Ok("g") => FaultKind::GateDriveLoss,
        Ok("s") => FaultKind::SwitchOpen,
        _ => FaultKind::MagnetOpen,
    };
    let u: f64 = std::env::var("UDC")
        .map(|s| s.parse().unwrap())
        .unwrap_or(330.0);
    for m in modes {
        let case = ProofCase {
            mode: FaultMode::new(m).unwrap(),
            kind,
            dc_voltage: u,
        };
        let r = prove(&model, &k, seed001::ALPHA, &case, &ProofOptions::default()).unwrap();
        println!(
            "mode {m} {:?} {:.1}s solves {}: {} — {}",
            r.equilibrium_mm,
            r.seconds,
            r.solves,
            r.verdict.tag(),
            r.verdict.reason()
        );
        if let Some(c) = &r.check {
            println!("   {:?}", c);
        }
    }
}

#[test]
#[ignore]
fn dump() {
    use maglev_robust::proof::enclosure::*;
    use maglev_robust::proof::equilibrium::closed_loop_equilibrium;
    let model = ModuleModel::new(&ModuleParams::cms3());
    let k = seed001::k_prime();
    let working = vec![1, 2, 3];
    let post = closed_loop_equilibrium(&model, &k, seed001::ALPHA, &working, 330.0).unwrap();
    let layout = Layout {
        working: working.clone(),
    };
    let mut x = vec![0.0; layout.n()];
    x[0] = post.x[0];
    x[1] = post.x[1];
    for (kk, &j) in working.iter().enumerate() {
        x[4 + kk] = post.x[4 + j];
    }
    x[layout.y(0)] = post.x[0];
    x[layout.y(1)] = post.x[1];
    let op = model.nominal_point();
    let hv = model.holding_voltage(&op);
    let xr = model.state_at(&op);
    let law = LawData {
        gain: &k,
        alpha: seed001::ALPHA,
        bias: [hv[0], hv[1], hv[2], hv[3]],
        reference: std::array::from_fn(|l| xr[l]),
    };
    let centre = Centre {
        x,
        u: working.iter().map(|&j| post.voltage[j]).collect(),
    };
    let sys = enclose(
        &model,
        &law,
        &layout,
        &centre,
        BoxShape {
            gap: 2e-3,
            rate: 0.08,
            current: 15.0,
        },
        330.0,
        &Default::default(),
    )
    .unwrap();
    for (i, row) in sys.a.iter().enumerate() {
        println!(
            "A {:>4}: {}",
            layout.name(i),
            row.iter()
                .map(|v| format!("{:10.3e}", v.mid_rad().0))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    for (i, row) in sys.b.iter().enumerate() {
        println!(
            "B {:>4}: {}",
            layout.name(i),
            row.iter()
                .map(|v| format!("{:10.3e}", v.mid_rad().0))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    for (i, row) in sys.k.iter().enumerate() {
        println!(
            "K {i}: {}",
            row.iter()
                .map(|v| format!("{:10.3e}", v.mid_rad().0))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    for d in &sys.deltas {
        let dn: f64 = d.d.iter().map(|v| v.mag()).fold(0.0, f64::max);
        let fnn = match &d.f {
            Factor::State(f) => f.iter().map(|v| v.mag()).fold(0.0, f64::max),
            Factor::Input(..) => -1.0,
        };
        println!("δ {}: |d| {dn:.3e} |f| {fnn:.3e}", d.what);
    }
    println!(
        "room {:?} residual {:?}",
        sys.u_room,
        sys.residual.iter().map(|v| v.mag()).collect::<Vec<_>>()
    );
}

#[test]
#[ignore]
fn healthy_scales() {
    use maglev_robust::proof::BoxShape;
    let model = ModuleModel::new(&ModuleParams::cms3());
    let k = seed001::k_prime();
    let scales: Vec<f64> = std::env::var("SCALES")
        .map(|s| s.split(',').map(|x| x.parse().unwrap()).collect())
        .unwrap_or(vec![0.05, 0.2]);
    let m: u8 = std::env::var("MODE")
        .map(|s| s.parse().unwrap())
        .unwrap_or(0);
    for s in scales {
        let opts = ProofOptions {
            box_scales: vec![s],
            decay_rates: vec![1.0],
            box_shape: BoxShape {
                gap: 2e-3,
                rate: 0.08,
                current: 15.0,
            },
            ..Default::default()
        };
        let case = ProofCase {
            mode: FaultMode::new(m).unwrap(),
            kind: FaultKind::MagnetOpen,
            dc_voltage: 330.0,
        };
        let r = prove(&model, &k, seed001::ALPHA, &case, &opts).unwrap();
        println!(
            "scale {s}: {:.1}s {} — {}",
            r.seconds,
            r.verdict.tag(),
            r.verdict.reason()
        );
        if let Some(c) = &r.check {
            println!("   {:?}", c);
        }
    }
}

#[test]
#[ignore]
fn eig() {
    use maglev_robust::proof::enclosure::*;
    use maglev_robust::proof::equilibrium::closed_loop_equilibrium;
    let model = ModuleModel::new(&ModuleParams::cms3());
    let k = seed001::k_prime();
    let working = vec![0, 1, 2, 3];
    let post = closed_loop_equilibrium(&model, &k, seed001::ALPHA, &working, 330.0).unwrap();
    let layout = Layout {
        working: working.clone(),
    };
    let mut x = vec![0.0; layout.n()];
    x[0] = post.x[0];
    x[1] = post.x[1];
    for (kk, &j) in working.iter().enumerate() {
        x[4 + kk] = post.x[4 + j];
    }
    x[layout.y(0)] = post.x[0];
    x[layout.y(1)] = post.x[1];
    let op = model.nominal_point();
    let hv = model.holding_voltage(&op);
    let xr = model.state_at(&op);
    let law = LawData {
        gain: &k,
        alpha: seed001::ALPHA,
        bias: [hv[0], hv[1], hv[2], hv[3]],
        reference: std::array::from_fn(|l| xr[l]),
    };
    let centre = Centre {
        x,
        u: working.iter().map(|&j| post.voltage[j]).collect(),
    };
    let sys = enclose(
        &model,
        &law,
        &layout,
        &centre,
        BoxShape {
            gap: 2e-4,
            rate: 0.008,
            current: 1.5,
        },
        330.0,
        &Default::default(),
    )
    .unwrap();
    let n = layout.n();
    let a = nalgebra::DMatrix::from_fn(n, n, |i, j| sys.a[i][j].mid_rad().0);
    let b = nalgebra::DMatrix::from_fn(n, 4, |i, j| sys.b[i][j].mid_rad().0);
    let kk = nalgebra::DMatrix::from_fn(4, n, |i, j| sys.k[i][j].mid_rad().0);
    let cl = &a + &b * &kk;
    println!(
        "eig A+BK: {:?}",
        cl.complex_eigenvalues()
            .iter()
            .map(|l| format!("{:.2}{:+.2}i", l.re, l.im))
            .collect::<Vec<_>>()
    );
    println!("deltas {}", sys.deltas.len());
}

#[test]
#[ignore]
fn lyap_only() {
    use maglev_robust::proof::enclosure::*;
    use maglev_robust::proof::equilibrium::closed_loop_equilibrium;
    use maglev_robust::proof::lmi::{propose, Targets};
    let model = ModuleModel::new(&ModuleParams::cms3());
    let k = seed001::k_prime();
    let working = vec![0, 1, 2, 3];
    let post = closed_loop_equilibrium(&model, &k, seed001::ALPHA, &working, 330.0).unwrap();
    let layout = Layout {
        working: working.clone(),
    };
    let mut x = vec![0.0; layout.n()];
    x[0] = post.x[0];
    x[1] = post.x[1];
    for (kk, &j) in working.iter().enumerate() {
        x[4 + kk] = post.x[4 + j];
    }
    x[layout.y(0)] = post.x[0];
    x[layout.y(1)] = post.x[1];
    let op = model.nominal_point();
    let hv = model.holding_voltage(&op);
    let xr = model.state_at(&op);
    let law = LawData {
        gain: &k,
        alpha: seed001::ALPHA,
        bias: [hv[0], hv[1], hv[2], hv[3]],
        reference: std::array::from_fn(|l| xr[l]),
    };
    let centre = Centre {
        x,
        u: working.iter().map(|&j| post.voltage[j]).collect(),
    };
    let s: f64 = std::env::var("S")
        .map(|s| s.parse().unwrap())
        .unwrap_or(0.05);
    let mut sys = enclose(
        &model,
        &law,
        &layout,
        &centre,
        BoxShape {
            gap: 2e-3 * s,
            rate: 0.08 * s,
            current: 15.0 * s,
        },
        330.0,
        &Default::default(),
    )
    .unwrap();
    let keep: usize = std::env::var("KEEP")
        .map(|s| s.parse().unwrap())
        .unwrap_or(0);
    sys.deltas.truncate(keep);
    let backend = if std::env::var("DENSE").is_ok() {
        maglev_robust::lmi::Backend::Dense
    } else {
        Default::default()
    };
    let opts = maglev_robust::lmi::SolveOptions {
        backend,
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let p = propose(&sys, 1.0, &Targets { vectors: vec![] }, opts).unwrap();
    println!(
        "{:.1}s status {} t {}",
        t0.elapsed().as_secs_f64(),
        p.status,
        p.t
    );
    let q = &p.cert.q;
    println!(
        "diag Q {:?}",
        (0..layout.n())
            .map(|i| format!("{:.3e}", q[i][i]))
            .collect::<Vec<_>>()
    );
}
