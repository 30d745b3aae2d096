//! The regression suite over every fault mode: the CMS-3 module under seed
//! 001's K' and under the synthesized fault-tolerant gain must give, in all
//! three analyses, the verdicts reviewed in `assets/regression/*.toml`; every
//! single magnet failure of the vehicle must be tolerated. A failing case
//! prints the mode, what was expected and what was measured.

mod common;

use common::*;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Expectations {
    scenario: String,
    max_deviation_mm: f64,
    max_landing_time_s: f64,
    modes: Vec<ExpectedMode>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExpectedMode {
    mode: u8,
    linear: String,
    certified: bool,
    outcome: String,
}

fn sweep(args: &[&str]) -> serde_json::Value {
    let out = maglev(&[&["sweep"], args, &["--format", "json"]].concat());
    assert!(
        out.status.code() == Some(0) || out.status.code() == Some(1),
        "sweep failed: {}",
        stderr(&out)
    );
    serde_json::from_slice(&out.stdout).expect("sweep prints JSON")
}

/// A reviewed expectations file under `assets/regression/`.
fn expectations<T: serde::de::DeserializeOwned>(name: &str) -> T {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/regression")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Sweeps the 16 modes of the file's scenario and checks them all.
fn check_sweep(name: &str) {
    let exp: Expectations = expectations(name);
    let report = sweep(&[&exp.scenario]);
    let failures = check_modes(&report, &exp);
    assert!(failures.is_empty(), "{name}:\n{}", failures.join("\n"));
}

/// Checks every case of a 16-mode report against the reviewed file and
/// returns the failures, one line each.
fn check_modes(report: &serde_json::Value, exp: &Expectations) -> Vec<String> {
    let cases = report["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 16, "one case per fault mode");
    let mut failures = Vec::new();
    for (case, e) in cases.iter().zip(&exp.modes) {
        assert_eq!(case["mode"], e.mode);
        let linear = if case["linear_stable"].as_bool().unwrap() {
            "stable"
        } else {
            "unstable"
        };
        let certified = case["certified"].as_bool().unwrap();
        let outcome = case["outcome"].as_str().unwrap();
        let dev = case["max_gap_deviation_mm"].as_f64().unwrap();
        let mut problems = Vec::new();
        if linear != e.linear {
            problems.push(format!("linear: expected {}, measured {linear}", e.linear));
        }
        if certified != e.certified {
            problems.push(format!(
                "certified: expected {}, measured {certified}",
                e.certified
            ));
        }
        if outcome != e.outcome {
            problems.push(format!(
                "simulation: expected {}, measured {outcome}",
                e.outcome
            ));
        }
        if e.outcome == "levitated" && dev > exp.max_deviation_mm {
            problems.push(format!(
                "gap deviation: expected <= {} mm, measured {dev:.3} mm",
                exp.max_deviation_mm
            ));
        }
        if e.outcome != "levitated" {
            match case["contact_time"].as_f64() {
                Some(t) if t <= exp.max_landing_time_s => {}
                t => problems.push(format!(
                    "landing: expected within {} s, measured {t:?}",
                    exp.max_landing_time_s
                )),
            }
        }
        if !case["agree"].as_bool().unwrap() {
            problems.push(format!("analyses disagree: {}", case["disagreement"]));
        }
        if !problems.is_empty() {
            failures.push(format!("mode {}: {}", e.mode, problems.join("; ")));
        }
    }
    failures
}

#[test]
fn every_fault_mode_of_the_module_with_the_seed_gain() {
    check_sweep("module-modes.toml");
}

/// The gain `maglev synthesize` ships must do what it was made for: hold the
/// 9 tolerable modes (certified and levitated), and it cannot save the 7
/// that lose an end.
#[test]
fn every_fault_mode_of_the_module_with_the_synthesized_gain() {
    check_sweep("module-modes-synthesized.toml");
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VehicleExpectations {
    scenario: String,
    duration_s: f64,
    cases: usize,
    outcome: String,
    max_deviation_mm: f64,
    /// The coupled vehicle's own linearisation at each post-fault
    /// equilibrium: its spectral abscissa must lie below this (1/s).
    vehicle_max_re_below: f64,
    /// The coupled vehicle's own proof of every case.
    proof: String,
}

/// The coupled vehicle's own linear verdict of a case, as the regression
/// files name it: `stable`, `unstable` or `no equilibrium`; and its
/// spectral abscissa.
fn vehicle_verdict(case: &serde_json::Value) -> (String, Option<f64>) {
    let v = &case["vehicle"];
    let max_re = v["max_re"].as_f64();
    let verdict = match (v["stable"].as_bool(), max_re) {
        (None, _) => "none",
        (Some(_), None) => "no equilibrium",
        (Some(true), _) => "stable",
        (Some(false), _) => "unstable",
    };
    (verdict.to_owned(), max_re)
}

/// Every single magnet failure of the 20-point vehicle is tolerated: it is
/// certified (a single failure of its module), the coupled vehicle is
/// linearly stable at its own post-fault equilibrium, and it stays
/// levitated within the reviewed band.
#[test]
fn every_single_magnet_failure_of_the_vehicle_is_tolerated() {
    let exp: VehicleExpectations = expectations("vehicle-single-magnet.toml");
    let duration = exp.duration_s.to_string();
    let report = sweep(&[
        &exp.scenario,
        "--single-magnet",
        "--duration",
        &duration,
        "--prove",
    ]);
    let cases = report["cases"].as_array().unwrap();
    assert_eq!(cases.len(), exp.cases);
    let mut failures = Vec::new();
    for c in cases {
        let dev = c["max_gap_deviation_mm"].as_f64().unwrap();
        let outcome = c["outcome"].as_str().unwrap();
        let certified = c["certified"].as_bool();
        if outcome != exp.outcome || dev > exp.max_deviation_mm || certified != Some(true) {
            failures.push(format!(
                "{}: expected {} within {} mm and certified, measured {outcome}, {dev:.3} mm, certified {certified:?}",
                c["label"], exp.outcome, exp.max_deviation_mm
            ));
        }
        let (vehicle, max_re) = vehicle_verdict(c);
        if vehicle != "stable" || max_re.is_none_or(|re| re >= exp.vehicle_max_re_below) {
            failures.push(format!(
                "{}: the vehicle's own linearisation is {vehicle} (max Re {max_re:?}), \
                 expected stable below {} 1/s",
                c["label"], exp.vehicle_max_re_below
            ));
        }
        check_vehicle_proof(c, &exp.proof, &mut failures);
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct KindExpectations {
    scenario: String,
    dc_voltage: f64,
    max_deviation_mm: f64,
    kinds: Vec<ExpectedKind>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExpectedKind {
    /// The `--mode-kind` name.
    kind: String,
    /// The simulated outcome of modes 0..15, in order.
    outcomes: Vec<String>,
    /// Modes whose analyses the simulation contradicts (reviewed and
    /// explained in the file); any other disagreement fails.
    disagree: Vec<u8>,
}

/// The 16-mode sweep of `scenario` under each `--mode-kind` of `kinds` at
/// one voltage: 16 cases per kind, kind by kind.
fn sweep_kinds(scenario: &str, kinds: &[&str], udc: f64, extra: &[&str]) -> serde_json::Value {
    let (kinds, udc) = (kinds.join(","), udc.to_string());
    let report = sweep(&[&[scenario, "--mode-kind", &kinds, "--udc", &udc], extra].concat());
    let cases = report["cases"].as_array().unwrap().len();
    assert_eq!(
        cases,
        16 * kinds.split(',').count(),
        "one case per mode and kind"
    );
    report
}

/// Every fault mode under every way its failed actuators can fail (coil
/// break, gate-drive loss, open switch, shorted switch, shorted bridge with
/// its over-current trip) at 330 V must end as reviewed.
#[test]
fn every_fault_mode_under_every_fault_kind() {
    let exp: KindExpectations = expectations("module-modes-kinds.toml");
    let kinds: Vec<&str> = exp.kinds.iter().map(|k| k.kind.as_str()).collect();
    let report = sweep_kinds(&exp.scenario, &kinds, exp.dc_voltage, &[]);
    let cases = report["cases"].as_array().unwrap();
    let mut failures = Vec::new();
    for (chunk, e) in cases.chunks(16).zip(&exp.kinds) {
        for (m, (case, want)) in chunk.iter().zip(&e.outcomes).enumerate() {
            assert_eq!(case["mode"], m, "cases come kind by kind, mode by mode");
            assert_eq!(case["dc_voltage"].as_f64(), Some(exp.dc_voltage));
            let outcome = case["outcome"].as_str().unwrap();
            let dev = case["max_gap_deviation_mm"].as_f64().unwrap();
            let agree = case["agree"].as_bool().unwrap();
            let mut problems = Vec::new();
            if outcome != want {
                problems.push(format!("expected {want}, measured {outcome}"));
            }
            if outcome == "levitated" && dev > exp.max_deviation_mm {
                problems.push(format!(
                    "gap deviation {dev:.3} mm above {} mm",
                    exp.max_deviation_mm
                ));
            }
            if agree == e.disagree.contains(&(m as u8)) {
                problems.push(format!(
                    "analyses {} (reviewed: {})",
                    if agree { "agree" } else { "disagree" },
                    if agree { "disagree" } else { "agree" },
                ));
            }
            if !problems.is_empty() {
                failures.push(format!("{} mode {m}: {}", e.kind, problems.join("; ")));
            }
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProofExpectations {
    scenario: String,
    dc_voltages: String,
    /// Monte Carlo samples per case; 0 is the nominal plant alone.
    monte_carlo: usize,
    /// One proof over the samples' spread (`--robust`).
    robust: bool,
    kinds: Vec<String>,
    /// The Monte Carlo deviations, where not the sweep's defaults.
    #[serde(default)]
    spread: Option<SpreadArgs>,
    /// Per kind, the verdict of modes 0..15 at every voltage and sample.
    proofs: Vec<Vec<String>>,
}

/// Relative standard deviations of the Monte Carlo draws
/// (`--spread-magnet`, `--spread-beam-mass`, `--spread-car-mass`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpreadArgs {
    magnet: f64,
    beam_mass: f64,
    car_mass: f64,
}

/// Runs the proof sweep of a reviewed file and lists every case that
/// contradicts its proof (proven levitated comes down, proven lost stays
/// up), disagrees, or has another verdict than the reviewed one.
fn proof_failures(file: &str) -> Vec<String> {
    let exp: ProofExpectations = expectations(file);
    let samples = exp.monte_carlo.to_string();
    let kinds = exp.kinds.join(",");
    let mut args = vec![
        exp.scenario.as_str(),
        "--mode-kind",
        &kinds,
        "--udc",
        &exp.dc_voltages,
        "--prove",
    ];
    if exp.robust {
        args.push("--robust");
    }
    if exp.monte_carlo > 0 {
        args.extend(["--monte-carlo", &samples]);
    }
    let spread: Vec<String> = exp
        .spread
        .iter()
        .flat_map(|s| [s.magnet, s.beam_mass, s.car_mass])
        .map(|v| v.to_string())
        .collect();
    for (flag, value) in ["--spread-magnet", "--spread-beam-mass", "--spread-car-mass"]
        .iter()
        .zip(&spread)
    {
        args.extend([*flag, value.as_str()]);
    }
    let report = sweep(&args);
    let cases = report["cases"].as_array().unwrap();
    let voltages = exp.dc_voltages.split(',').count();
    let per_kind = 16 * (exp.monte_carlo + 1);
    assert_eq!(cases.len(), voltages * exp.kinds.len() * per_kind);
    let mut failures = Vec::new();
    for c in cases {
        let (mode, proof) = (
            c["mode"].as_u64().unwrap() as usize,
            c["proof"].as_str().unwrap_or("none"),
        );
        let outcome = c["outcome"].as_str().unwrap();
        // Cases run voltage by voltage, kind by kind, mode by mode.
        let kind = (c["index"].as_u64().unwrap() as usize / per_kind) % exp.kinds.len();
        let want = &exp.proofs[kind][mode];
        let mut fail = |why: String| failures.push(format!("{}: {why}", c["label"]));
        if proof == "levitated" && outcome != "levitated" {
            fail(format!("proven levitated, simulated {outcome}"));
        }
        if proof == "lost" && outcome == "levitated" {
            fail("proven lost, simulated levitated".into());
        }
        if proof != want {
            fail(format!(
                "proof expected {want}, got {proof} ({})",
                c["proof_reason"]
            ));
        }
        if !c["agree"].as_bool().unwrap() {
            fail(format!("disagrees: {}", c["disagreement"]));
        }
    }
    failures
}

/// The proofs about the nonlinear, voltage-limited module hold in the
/// simulation under every fault kind at 280, 330 and 400 V: no proven-
/// levitated case comes down, no proven-lost case stays up (the sweep's
/// agreement rule), and each verdict is the reviewed one, so that a change
/// in proof coverage is seen.
#[test]
fn proofs_hold_in_the_simulation_at_every_voltage() {
    let failures = proof_failures("module-proofs.toml");
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// One proof over the Monte Carlo spread stands for every sample: under
/// every fault kind at 280, 330 and 400 V, no sample contradicts its
/// case's proof, every case agrees, and the verdicts are the reviewed ones.
#[test]
fn robust_proofs_hold_for_every_sample_at_every_voltage() {
    let failures = proof_failures("module-proofs-robust.toml");
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// Over a narrower spread (1 % deviations) the faults that move nothing
/// are proven levitated for every sample, centred on each plant's own
/// equilibrium: the healthy mode and all 16 modes of shorted switches,
/// and every sample of them stays up.
#[test]
fn robust_proofs_over_a_narrow_spread_hold_for_every_sample() {
    let failures = proof_failures("module-proofs-robust-narrow.toml");
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PairExpectations {
    scenario: String,
    kind: String,
    shard: String,
    cases: usize,
    max_deviation_mm: f64,
    /// A stable vehicle's spectral abscissa lies below this (1/s).
    vehicle_max_re_below: f64,
    rules: Vec<PairRule>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PairRule {
    place: String,
    /// Within one module: the failed magnets this rule is for.
    #[serde(default)]
    magnets: Vec<[u64; 2]>,
    outcome: String,
    agree: bool,
    /// The coupled vehicle's own linear verdict: `stable` or `no
    /// equilibrium`.
    vehicle: String,
    /// The coupled vehicle's own proof: `levitated`, `lost` or `not proven`.
    proof: String,
}

/// The case's proof is the coupled vehicle's and reads `expected`; a
/// proven verdict must hold in the simulation (the sweep's agreement rule,
/// checked here again on the outcome itself).
fn check_vehicle_proof(c: &serde_json::Value, expected: &str, failures: &mut Vec<String>) {
    let proof = c["proof"].as_str().unwrap_or("none");
    let reason = c["proof_reason"].as_str().unwrap_or("");
    let levitated = c["outcome"].as_str() == Some("levitated");
    if proof != expected {
        failures.push(format!(
            "{}: the vehicle's proof is {proof} ({reason}), expected {expected}",
            c["label"]
        ));
    }
    if (proof == "levitated" && !levitated) || (proof == "lost" && levitated) {
        failures.push(format!(
            "{}: proven {proof}, but the simulation ended {}",
            c["label"], c["outcome"]
        ));
    }
}

/// Double magnet failures of the vehicle, a reviewed subset: where the two
/// failed coils sit decides the outcome (a module end without lift lands,
/// a module that loses one side's pair strikes the rail, two modules with
/// one failure each are held), and the coupled vehicle's own linearisation
/// says which keep an equilibrium.
#[test]
fn double_magnet_failures_of_the_vehicle_by_place() {
    check_pairs("vehicle-pairs.toml");
}

/// Double shorted switches of the vehicle, the same subset: a bridge that
/// cannot reverse still holds its coil at the healthy equilibrium, so every
/// pair stays levitated wherever it sits, and the coupled vehicle's proof
/// (the healthy vehicle with those bridges one-way) says so.
#[test]
fn double_shorted_switches_of_the_vehicle_are_proven_levitated() {
    check_pairs("vehicle-pairs-switch-short.toml");
}

/// Sweeps the pairs of the expectations `file` and checks every case
/// against its place's rule.
fn check_pairs(file: &str) {
    let exp: PairExpectations = expectations(file);
    let report = sweep(&[
        &exp.scenario,
        "--pairs",
        &exp.kind,
        "--shard",
        &exp.shard,
        "--prove",
    ]);
    let cases = report["cases"].as_array().unwrap();
    assert_eq!(cases.len(), exp.cases);
    let mut failures = Vec::new();
    let mut used = vec![0; exp.rules.len()];
    for c in cases {
        let place = c["place"].as_str().unwrap_or("none");
        let magnets = [
            c["magnet"].as_u64().unwrap(),
            c["other_magnet"].as_u64().unwrap(),
        ];
        let rule = exp.rules.iter().position(|r| {
            r.place == place && (r.magnets.is_empty() || r.magnets.contains(&magnets))
        });
        let Some(k) = rule else {
            failures.push(format!("{}: no rule for {place} {magnets:?}", c["label"]));
            continue;
        };
        used[k] += 1;
        let r = &exp.rules[k];
        let outcome = c["outcome"].as_str().unwrap();
        let agree = c["agree"].as_bool().unwrap();
        let dev = c["max_gap_deviation_mm"].as_f64().unwrap();
        let band = outcome != "levitated" || dev <= exp.max_deviation_mm;
        if outcome != r.outcome || agree != r.agree || !band {
            failures.push(format!(
                "{}: expected {} (agree {}), measured {outcome} (agree {agree}), {dev:.3} mm",
                c["label"], r.outcome, r.agree
            ));
        }
        let (vehicle, max_re) = vehicle_verdict(c);
        let slow = vehicle == "stable" && max_re.is_none_or(|re| re >= exp.vehicle_max_re_below);
        if vehicle != r.vehicle || slow {
            failures.push(format!(
                "{}: the vehicle's own linearisation is {vehicle} (max Re {max_re:?}), expected {}",
                c["label"], r.vehicle
            ));
        }
        check_vehicle_proof(c, &r.proof, &mut failures);
    }
    for (rule, n) in exp.rules.iter().zip(&used) {
        if *n < 2 {
            failures.push(format!(
                "rule {} {:?} checked {n} times, not >= 2",
                rule.place, rule.magnets
            ));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// Sweeps `modes` under `kind` at 330 V with the validated transient and
/// checks that each is proven levitated through it, simulated levitated,
/// and agrees.
fn assert_proven_through_the_transient(modes: &str, kind: &str) {
    let report = sweep(&[
        "scenarios/module-fault-sweep.toml",
        "--modes",
        modes,
        "--mode-kind",
        kind,
        "--udc",
        "330",
        "--prove",
        "--prove-transient",
    ]);
    let cases = report["cases"].as_array().unwrap();
    assert_eq!(cases.len(), modes.split(',').count());
    for c in cases {
        let reason = c["proof_reason"].as_str().unwrap_or("");
        assert_eq!(c["proof"], "levitated", "{}: {reason}", c["label"]);
        assert!(
            reason.starts_with("the validated enclosure of the transient"),
            "{reason}"
        );
        assert_eq!(c["outcome"], "levitated");
        assert_eq!(c["agree"], true);
    }
}

/// A single coil break at 330 V, whose state at the fault lies outside every
/// certified ellipsoid (by 7×), is proven levitated through its transient:
/// the validated enclosure of every trajectory from that state enters a
/// certified set before it can touch the rail, and the simulation levitates.
/// Magnets 1 and 2 sit at different lever arms (mode 8, magnet 4, mirrors
/// mode 1; the sweep at 330 V proves all four single breaks).
#[test]
fn single_coil_breaks_are_proven_levitated_through_their_transient() {
    assert_proven_through_the_transient("1,2", "magnet-open");
}

/// A single gate-drive loss at 330 V (fault state outside every certified
/// set by 10–20×) is proven levitated through its transient with the
/// de-exciting coil as a state: its current falls at −U_dc through the
/// diodes (to zero by 13.4 ms) and its lift is the force law's, not any
/// value up to the ~10 kN its flux linkage allows; the simulation levitates
/// (0.87 and 0.49 mm).
#[test]
fn single_gate_drive_losses_are_proven_levitated_through_their_transient() {
    assert_proven_through_the_transient("1,2", "gate-drive-loss");
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TransientExpectations {
    scenario: String,
    dc_voltage: String,
    modes: Vec<u8>,
    kinds: Vec<String>,
    /// Per kind, the verdict of each mode of `modes`.
    proofs: Vec<Vec<String>>,
}

/// The gain shipped for the proof (`assets/controllers/proof-2k.toml`, 2 K')
/// is proven levitated through the transient on the four tolerable double
/// failures 5 {1,3}, 6 {2,3}, 9 {1,4} and 10 {2,4} under coil break and
/// under gate-drive loss at 330 V (coil break 5 and 10 only by the second,
/// refined integration). Each verdict is the reviewed one, none contradicts
/// the simulation, and every case agrees.
#[test]
fn the_gain_for_the_proof_is_proven_on_the_double_failures() {
    let exp: TransientExpectations = expectations("module-proofs-proof-gain.toml");
    let modes: Vec<String> = exp.modes.iter().map(u8::to_string).collect();
    let (modes, kinds) = (modes.join(","), exp.kinds.join(","));
    let report = sweep(&[
        &exp.scenario,
        "--modes",
        &modes,
        "--mode-kind",
        &kinds,
        "--udc",
        &exp.dc_voltage,
        "--prove",
        "--prove-transient",
    ]);
    let cases = report["cases"].as_array().unwrap();
    assert_eq!(cases.len(), exp.modes.len() * exp.kinds.len());
    let mut failures = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        // Cases run kind by kind, mode by mode.
        let want = &exp.proofs[k / exp.modes.len()][k % exp.modes.len()];
        let (proof, outcome) = (
            c["proof"].as_str().unwrap_or("none"),
            c["outcome"].as_str().unwrap(),
        );
        let mut fail = |why: String| failures.push(format!("{}: {why}", c["label"]));
        if proof != want {
            fail(format!(
                "proof expected {want}, got {proof} ({})",
                c["proof_reason"]
            ));
        }
        if proof == "levitated" && outcome != "levitated" {
            fail(format!("proven levitated, simulated {outcome}"));
        }
        if !c["agree"].as_bool().unwrap() {
            fail(format!("disagrees: {}", c["disagreement"]));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}
