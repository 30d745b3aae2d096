//! Each fault kind changes the physics the way it should.

mod common;

use maglev_control::chopper::{FaultKind, Protection};
use maglev_model::{Current, Gap, ModuleParams, PointParams, Time};
use maglev_sim::fault::ScheduledFault;
use maglev_sim::recorder::EventKind;
use maglev_sim::setup::{ChopperModel, Initial};
use maglev_sim::vehicle::CarModel;
use maglev_sim::{Setup, Verdict};

fn fault(time: f64, magnet: usize, kind: FaultKind) -> ScheduledFault {
    ScheduledFault {
        time: Time::from_s(time),
        module: 0,
        magnet,
        kind,
        rng_seed: 7,
    }
}

fn module(duration: f64, faults: Vec<ScheduledFault>) -> Setup {
    let mut s = Setup::module(&ModuleParams::cms3(), CarModel::Body);
    s.steps.duration = maglev_model::Time::from_s(duration);
    s.faults = faults;
    s
}

/// The module with no over-current protection (an ideal source).
fn unprotected(duration: f64, faults: Vec<ScheduledFault>) -> Setup {
    let mut s = module(duration, faults);
    s.vehicle.protection = Protection::NONE;
    s
}

#[test]
fn open_coil_loses_its_current_at_once() {
    let (mem, result) = common::run(
        module(0.15, vec![fault(0.1, 0, FaultKind::MagnetOpen)]),
        1e-4,
    );
    result.unwrap();
    for s in &mem.samples {
        let m = &s.magnets[0];
        if s.time.s() < 0.1 - 1e-9 {
            // Levitating on the balanced current until the fault.
            assert!(
                (m.current.a() - 26.07).abs() < 0.01,
                "{}: {}",
                s.time.s(),
                m.current.a()
            );
        } else {
            // From the fault's step on: no current, no force, exactly.
            assert_eq!(
                (m.current.a(), m.force.n()),
                (0.0, 0.0),
                "t = {}",
                s.time.s()
            );
        }
    }
}

/// On its skids (the gap cannot move) a coil whose chopper stops decays
/// with `L(a)/R`.
#[test]
fn switch_open_decays_with_the_coil_time_constant() {
    let p = PointParams::nudt();
    let mut s = Setup::point(&p);
    // 8 A pulls 490 N against a 4385 N weight: the point stays on its skids.
    s.initial = Initial::OnSkids { current: 8.0 };
    s.faults = vec![fault(0.0, 0, FaultKind::SwitchOpen)];
    s.steps.duration = maglev_model::Time::from_s(0.6);
    let magnet = s.vehicle.coil.magnet;
    let (mem, result) = common::run(s, 1e-3);
    assert_eq!(result.unwrap().points[0].verdict, Verdict::LandedOnSkids);
    let gap = mem.samples[1].magnets[0].gap;
    let tau = magnet.inductance(gap) / magnet.resistance;
    // τ = 2C/(aR) = 0.487 s at 16 mm.
    assert!((tau - 0.487).abs() < 2e-3, "{tau}");
    for s in mem.samples.iter().filter(|s| s.time.s() > 0.0) {
        let expect = 8.0 * (-s.time.s() / tau).exp();
        let i = s.magnets[0].current.a();
        assert_eq!(s.magnets[0].voltage.v(), 0.0);
        // The coil step is exact at a fixed gap; the skid contact lets the
        // gap breathe by micrometres (1e-4 of 16 mm changes L by as much).
        assert!(
            (i / expect - 1.0).abs() < 1e-3,
            "t = {}: {i} vs {expect}",
            s.time.s()
        );
    }
}

#[test]
fn unprotected_bridge_short_drives_its_magnet_into_the_rail() {
    let (mem, result) = common::run(
        unprotected(0.2, vec![fault(0.05, 0, FaultKind::BridgeShort)]),
        1e-3,
    );
    let summary = result.unwrap();
    let strike = mem
        .events
        .iter()
        .find(|e| e.kind == EventKind::RailContact)
        .expect("a rail strike");
    assert_eq!(
        (strike.module, strike.magnet),
        (Some(0), Some(0)),
        "{strike:?}"
    );
    // +330 V on 0.17 H: the magnet closes its 8 mm gap in tens of ms.
    assert!(
        strike.time.s() > 0.05 && strike.time.s() < 0.1,
        "{strike:?}"
    );
    assert_eq!(summary.points[0].verdict, Verdict::RailStrike);
    // Until it strikes, magnet 1 sees +U_dc whatever it is asked.
    for s in mem
        .samples
        .iter()
        .filter(|s| s.time.s() >= 0.05 && s.time.s() < strike.time.s())
    {
        assert_eq!(s.magnets[0].voltage.v(), 330.0, "t = {}", s.time.s());
    }
}

#[test]
fn gain_loss_delivers_its_fraction_of_the_command() {
    let mut setup = module(
        0.2,
        vec![fault(0.05, 1, FaultKind::ChopperGainLoss { fraction: 0.4 })],
    );
    setup.gap_reference = Gap::from_m(0.0085);
    let (mem, result) = common::run(setup, 1e-4);
    assert!(result.unwrap().all_levitated());
    for s in &mem.samples {
        let m = &s.magnets[1];
        let healthy = m.command.v().clamp(-330.0, 330.0);
        let want = if s.time.s() >= 0.05 - 1e-12 {
            0.4 * healthy
        } else {
            healthy
        };
        // The averaged chopper applies it exactly over each step (the coil
        // conducts throughout: the current never reaches zero here).
        assert!(
            (m.voltage.v() - want).abs() <= 1e-9 * want.abs().max(1.0),
            "t = {}: {} vs {want}",
            s.time.s(),
            m.voltage.v()
        );
    }
}

/// A stuck gap sensor freezes its end's gap loop: asked to move to 8.5 mm,
/// the end it measures no longer follows and falls onto its skid, where the
/// healthy module moves.
#[test]
fn stuck_sensor_loses_its_end() {
    let run = |faults| {
        let mut s = module(0.6, faults);
        s.gap_reference = Gap::from_m(0.0085);
        s.reference_ramp = Time::from_s(0.3);
        common::run(s, 1e-3).1.unwrap()
    };
    let healthy = run(vec![]);
    assert!(healthy.all_levitated(), "{healthy}");
    let stuck = run(vec![fault(0.05, 0, FaultKind::SensorStuck)]);
    assert_eq!(stuck.points[0].verdict, Verdict::LandedOnSkids, "{stuck}");
}

/// Gap-sensor noise reaches the voltages, not the verdict: 0.1 mm of noise
/// is 0.1 mm · αK' ≈ 100 V of command noise on a loop that filters it.
#[test]
fn sensor_noise_shakes_the_voltages_not_the_module() {
    let run = |faults| common::run(module(0.5, faults), 1e-3).1.unwrap();
    let quiet = run(vec![]);
    let noisy = run(vec![fault(
        0.05,
        3,
        FaultKind::SensorNoise {
            std_dev: Gap::from_m(1e-4),
        },
    )]);
    assert!(noisy.all_levitated(), "{noisy}");
    let v = |s: &maglev_sim::Summary| s.points[1].max_voltage.v();
    // Healthy and at rest the module holds 13 V; noisy, its end 2 sees
    // command spikes of several 100 V (≥ 5 times).
    assert!(
        v(&noisy) > 5.0 * v(&quiet),
        "{} vs {}",
        v(&noisy),
        v(&quiet)
    );
    // The gaps stay within 0.2 mm of 8 mm: the magnets filter the noise.
    for p in &noisy.points {
        assert!(p.min_gap.mm() > 7.8 && p.max_gap.mm() < 8.2, "{p:?}");
    }
}

/// Seed 001's mode 9 (an actuator lost at each end) is tolerated; mode 3
/// (both actuators of end 1) is not: end 1 lands on its skid.
#[test]
fn mode_nine_levitates_and_mode_three_lands() {
    let (_, r9) = common::run(common::scenario("module-mode9.toml", None), 1e-3);
    let s9 = r9.unwrap();
    assert!(
        s9.all_levitated() && s9.points.iter().all(|p| p.settled),
        "{s9}"
    );
    let (_, r3) = common::run(common::scenario("module-mode3.toml", None), 1e-3);
    let s3 = r3.unwrap();
    assert_eq!(s3.points[0].verdict, Verdict::LandedOnSkids, "{s3}");
    assert_eq!(s3.points[1].verdict, Verdict::Levitated, "{s3}");
}

/// The switching chopper: pulses (visible with a carrier slower than the
/// step), and the same motion as the averaged chopper up to the ripple.
#[test]
fn pwm_chopper_switches_and_matches_the_averaged_one() {
    let run = |chopper| {
        let mut s = module(0.3, vec![fault(0.05, 0, FaultKind::SwitchOpen)]);
        s.chopper = chopper;
        let (mem, result) = common::run(s, 1e-4);
        assert!(result.unwrap().all_levitated());
        mem
    };
    let averaged = run(ChopperModel::Averaged);
    let pwm = run(ChopperModel::Pwm {
        carrier_frequency: 2.5e3,
    });
    // At 2.5 kHz a period spans four 0.1 ms steps: the 13 V holding
    // voltage is a 4 % pulse of 330 V in one of them, 0 V in the others.
    let zero_steps = pwm
        .samples
        .iter()
        .filter(|s| s.magnets[2].voltage.v() == 0.0)
        .count();
    assert!(
        zero_steps > pwm.samples.len() / 2,
        "{zero_steps} of {}",
        pwm.samples.len()
    );
    let deviation = common::max_gap_difference(&averaged, &pwm);
    let excursion = common::max_excursion(&averaged, 0.008);
    // The ripple is 330 V × 16 µs / 0.17 H ≈ 30 mA on 26 A (1e-3), its
    // force ripple averages out over a period: the gaps agree to 1e-3 of
    // the excursion.
    assert!(
        deviation < 1e-3 * excursion,
        "{deviation:.3e} of {excursion:.3e}"
    );
}

/// Mode 5 (magnets 1 and 3, one at each end) is tolerated when the
/// choppers switch off (the currents fade with L/R), but a simultaneous coil
/// break of both drops half the lift at once: at the assumed U_dc = 330 V
/// the saturated loop swings into a limit cycle and strikes the rail; with
/// 400 V of headroom it recovers (the threshold lies between 380 and 400 V).
#[test]
fn mode_five_coil_breaks_need_more_than_330_volts() {
    let run = |dc: f64, kind| {
        let mut s = Setup::module(&ModuleParams::cms3(), CarModel::Body).with_mode(
            0.05,
            0,
            maglev_control::FaultMode::new(5).unwrap(),
            kind,
        );
        s.vehicle.dc_voltage = maglev_model::Voltage::from_v(dc);
        s.steps.duration = maglev_model::Time::from_s(1.0);
        common::run(s, 1e-3).1.unwrap()
    };
    assert!(run(330.0, FaultKind::SwitchOpen).all_levitated());
    let broken = run(330.0, FaultKind::MagnetOpen);
    assert!(
        broken
            .points
            .iter()
            .any(|p| p.verdict == Verdict::RailStrike),
        "{broken}"
    );
    assert!(run(400.0, FaultKind::MagnetOpen).all_levitated());
}

/// The module with a chopper protection of its own: trip above 60 A after
/// 1 ms (the shipped parameter file's own values are checked elsewhere).
fn protected(duration: f64, faults: Vec<ScheduledFault>) -> Setup {
    let mut s = module(duration, faults);
    s.vehicle.protection = Protection {
        trip_current: Current::from_a(60.0),
        trip_delay: Time::from_s(1e-3),
        current_limit: None,
    };
    s
}

/// The samples of magnet 1 from `t0` on, as (time, current, voltage).
fn magnet1_from(mem: &maglev_sim::memory::MemoryRecorder, t0: f64) -> Vec<(f64, f64, f64)> {
    mem.samples
        .iter()
        .filter(|s| s.time.s() >= t0 - 1e-9)
        .map(|s| {
            (
                s.time.s(),
                s.magnets[0].current.a(),
                s.magnets[0].voltage.v(),
            )
        })
        .collect()
}

/// Checks a de-excitation from `start`: −U_dc across the coil for every
/// step that ends with current, then no voltage and no current; returns
/// when the current reached zero.
fn check_de_excitation(trace: &[(f64, f64, f64)], start: f64) -> f64 {
    let zero = trace
        .iter()
        .position(|&(t, i, _)| t > start && i == 0.0)
        .expect("the current reaches zero");
    for w in trace[..zero].windows(2) {
        let ((t, i, v), (_, next, _)) = (w[0], w[1]);
        if t >= start - 1e-9 && next > 0.0 {
            assert_eq!(v, -330.0, "t = {t}");
            assert!(next < i, "t = {t}: the current must fall");
        }
    }
    for &(t, i, v) in &trace[zero..] {
        assert_eq!((i, v), (0.0, 0.0), "t = {t}: the diodes block");
    }
    trace[zero].0
}

/// Both switches open: the coil returns its energy to the DC link through
/// both diodes at −U_dc, in about L i0 / U_dc = 0.173 H × 26 A / 330 V =
/// 13.6 ms, then carries nothing.
#[test]
fn gate_drive_loss_de_excites_at_minus_udc_then_blocks() {
    let (mem, result) = common::run(
        module(0.2, vec![fault(0.1, 0, FaultKind::GateDriveLoss)]),
        1e-4,
    );
    assert!(result.unwrap().all_levitated(), "mode 1 is tolerated");
    let zero = check_de_excitation(&magnet1_from(&mem, 0.1), 0.1);
    // R i and the back-EMF of the gap opening add ~0.5 ms; one step 0.1 ms.
    assert!((zero - 0.1 - 13.6e-3).abs() < 1.5e-3, "zero at {zero}");
}

/// One switch shorted: the other still switches between +U_dc and the
/// freewheel, so the coil sees the command clamped to [0, U_dc], never
/// −U_dc; a module that needs no negative voltage keeps levitating.
#[test]
fn switch_short_cannot_de_excite() {
    let mut setup = module(0.3, vec![fault(0.0, 0, FaultKind::SwitchShort)]);
    // Raising the gap from the start asks for less current: the loop wants
    // negative voltages.
    setup.gap_reference = Gap::from_m(0.0085);
    let (mem, result) = common::run(setup, 1e-4);
    let summary = result.unwrap();
    let mut negative_asked = 0;
    for s in &mem.samples {
        let m = &s.magnets[0];
        let want = m.command.v().clamp(0.0, 330.0);
        negative_asked += usize::from(m.command.v() < 0.0);
        // The average over a step at a held voltage is exact but for the
        // diodes, which only block at zero current (not reached here).
        assert!(
            (m.voltage.v() - want).abs() < 1e-9,
            "t = {}: {} vs {want}",
            s.time.s(),
            m.voltage.v()
        );
    }
    assert!(
        negative_asked > 0,
        "the loop asks for de-excitation at some point"
    );
    assert!(summary.all_levitated(), "{summary}");
}

/// Both switches shorted: +U_dc whatever is commanded, until the current
/// has stayed above the trip current for the trip delay; then the channel
/// de-excites as in a gate-drive loss and an event says so.
#[test]
fn bridge_short_drives_until_the_trip_then_de_excites() {
    let (mem, result) = common::run(
        protected(0.3, vec![fault(0.05, 0, FaultKind::BridgeShort)]),
        1e-4,
    );
    result.unwrap();
    let trace = magnet1_from(&mem, 0.05);
    let trip = mem
        .events
        .iter()
        .find(|e| e.kind == EventKind::Trip)
        .expect("a trip event");
    // The last time the current rose above 60 A before the trip (as the
    // gap closes at constant flux the current dips, and the timer restarts).
    let over = trace
        .windows(2)
        .rfind(|w| w[0].1 <= 60.0 && w[1].1 > 60.0 && w[1].0 < trip.time.s())
        .expect("the current passes the trip threshold")[1]
        .0;
    assert_eq!((trip.module, trip.magnet), (Some(0), Some(0)));
    // The watch sees the current at the end of each 0.1 ms step: it trips
    // 1 ms after the first sample above 60 A, within one step.
    assert!(
        trip.time.s() >= over + 1e-3 - 1e-9 && trip.time.s() <= over + 1e-3 + 1e-4 + 1e-9,
        "over at {over}, trip at {}",
        trip.time.s()
    );
    for &(t, _, v) in trace
        .iter()
        .filter(|&&(t, _, _)| t < trip.time.s() - 1e-4 - 1e-9)
    {
        assert_eq!(v, 330.0, "t = {t}: shorted switches give +U_dc");
    }
    // No bound on the current at the trip: pulled towards the rail the
    // iron saturates (at 8 A at 1 mm), and the model's incremental
    // inductance, which has no leakage term, then lets the current run to
    // U_dc/R within the delay. What the protection guarantees is the time.
    check_de_excitation(&trace, trip.time.s());
}

/// Every chopper failure, averaged or pulsed: the faulted bridge's average
/// is the same voltage, so the motion agrees up to the healthy channels'
/// ripple (up to the first contact, after which the contact dynamics
/// differ by more than the ripple).
#[test]
fn pwm_and_averaged_choppers_agree_for_every_fault_kind() {
    for kind in [
        FaultKind::MagnetOpen,
        FaultKind::GateDriveLoss,
        FaultKind::SwitchOpen,
        FaultKind::SwitchShort,
        FaultKind::BridgeShort,
        FaultKind::ChopperGainLoss { fraction: 0.5 },
    ] {
        let run = |chopper| {
            let mut s = protected(0.15, vec![fault(0.05, 0, kind)]);
            s.chopper = chopper;
            let (mem, result) = common::run(s, 1e-4);
            result.unwrap();
            mem
        };
        let (averaged, pwm) = (
            run(ChopperModel::Averaged),
            run(ChopperModel::Pwm {
                carrier_frequency: 1e4,
            }),
        );
        let contact = |m: &maglev_sim::memory::MemoryRecorder| {
            m.events
                .iter()
                .find(|e| matches!(e.kind, EventKind::RailContact | EventKind::SkidContact))
                .map_or(f64::INFINITY, |e| e.time.s())
        };
        let until = contact(&averaged).min(contact(&pwm));
        let cut = |m: &maglev_sim::memory::MemoryRecorder| {
            let mut m = m.clone();
            m.samples.retain(|s| s.time.s() < until);
            m
        };
        let (a, p) = (cut(&averaged), cut(&pwm));
        let deviation = common::max_gap_difference(&a, &p);
        let excursion = common::max_excursion(&a, 0.008);
        // At 10 kHz the ripple is ~8 mA on 26 A (3e-4) and averages out over
        // a period; 1e-2 of the excursion leaves room for the step in which
        // a de-exciting coil's diodes block (pulsed: within the pulse). 1 nm
        // is the two integrations' round-off where nothing moves.
        assert!(
            deviation < 1e-2 * excursion + 1e-9,
            "{}: {deviation:.3e} of {excursion:.3e}",
            kind.name()
        );
    }
}

/// Iron saturation bounds the force: under a bridge short with no
/// protection the current heads for U_dc/R = 660 A, yet the magnet never
/// pulls harder than A B_s² / μ0 = 42.8 kN.
#[test]
fn saturated_iron_bounds_the_force_of_a_runaway_coil() {
    let (mem, result) = common::run(
        unprotected(0.3, vec![fault(0.05, 0, FaultKind::BridgeShort)]),
        1e-4,
    );
    result.unwrap();
    let bound = ModuleParams::cms3().magnet().saturation_force;
    let (peak_i, peak_f) = mem.samples.iter().fold((0.0f64, 0.0f64), |(i, f), s| {
        (
            i.max(s.magnets[0].current.a()),
            f.max(s.magnets[0].force.n()),
        )
    });
    assert!(peak_i > 200.0, "the current runs away: {peak_i}");
    assert!(
        peak_f <= bound && peak_f > 0.9 * bound,
        "{peak_f} vs {bound}"
    );
}

/// The optional current limit: coil breaks of magnets 1 and 3 ask the
/// survivors for up to 64 A; limited at 40 A, no coil carries more than the
/// limit plus what one control period at +U_dc can add against the
/// dead-beat cap (330 V × 0.1 ms / 0.17 H ≈ 0.2 A).
#[test]
fn current_limit_caps_every_coil() {
    let mut s = module(
        0.4,
        ScheduledFault::mode(
            Time::from_s(0.05),
            0,
            maglev_control::FaultMode::new(5).unwrap(),
            FaultKind::MagnetOpen,
        ),
    );
    s.vehicle.dc_voltage = maglev_model::Voltage::from_v(400.0);
    s.vehicle.protection.current_limit = Some(Current::from_a(40.0));
    let (mem, result) = common::run(s, 1e-4);
    result.unwrap();
    let peak = mem
        .samples
        .iter()
        .flat_map(|s| s.magnets.iter().map(|m| m.current.a()))
        .fold(0.0, f64::max);
    assert!(peak > 39.0 && peak < 40.2, "{peak}");
}

/// Without a current limit the simulation takes a shortcut: a plain
/// channel's voltage is the command within ±U_dc, and only the faulty or
/// watched channels go through their chopper fault and protection. A
/// limit far above any current (1e12 A: its cap never binds) takes the
/// general path for every channel; the two runs must agree to the bit,
/// through a bridge short that trips, an open switch and a coil break.
#[test]
fn the_plain_channel_shortcut_changes_nothing() {
    let faults = vec![
        fault(0.05, 0, FaultKind::BridgeShort),
        fault(0.08, 2, FaultKind::SwitchOpen),
        fault(0.12, 3, FaultKind::MagnetOpen),
    ];
    let plain = protected(0.3, faults);
    let mut general = plain.clone();
    general.vehicle.protection.current_limit = Some(Current::from_a(1e12));
    let (a, ra) = common::run(plain, 1e-4);
    let (b, rb) = common::run(general, 1e-4);
    ra.unwrap();
    rb.unwrap();
    assert!(a.events.iter().any(|e| e.kind == EventKind::Trip));
    assert_eq!(a.events, b.events);
    assert_eq!(a.samples.len(), b.samples.len());
    assert!(a.samples == b.samples, "the samples differ");
}
