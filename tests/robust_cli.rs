//! `maglev certify`, `maglev synthesize` and `maglev ellipsoid` run as
//! documented, and reject malformed input with file:line: field: reason.

mod common;

use common::*;

#[test]
fn certify_reports_nine_certified_modes_in_every_format() {
    let table = maglev(&["certify"]);
    assert_ok(&table);
    let text = stdout(&table);
    assert!(text.contains("9 of 16 modes certified"), "{text}");
    assert!(text.contains("uncontrollable end"), "{text}");
    assert!(text.contains("LMI (15) with D = F = I"), "{text}");

    let out = maglev(&["certify", "--format", "json", "--modes", "0,3,9"]);
    assert_ok(&out);
    let v = json(&out);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 3);
    let verdicts: Vec<&str> = modes
        .iter()
        .map(|m| m["polytope"]["verdict"].as_str().unwrap())
        .collect();
    assert_eq!(verdicts, ["certified", "uncontrollable_end", "certified"]);
    assert!(modes[0]["polytope"]["decay_rate"].as_f64().unwrap() > 0.0);
    assert_eq!(modes[0]["seed_lmi"]["feasible"], false);

    let csv = maglev(&["certify", "--format", "csv", "--modes", "1"]);
    let lines: Vec<String> = stdout(&csv).lines().map(str::to_owned).collect();
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(lines[0].starts_with("mode,failed,seed,"), "{}", lines[0]);
    assert!(lines[1].starts_with("1,{1},L1,"), "{}", lines[1]);
}

#[test]
fn malformed_controller_file_is_rejected_with_file_line_field_reason() {
    let dir = Scratch::new("robust-bad");
    let path = dir.path("bad.toml");
    std::fs::write(
        &path,
        "name = \"bad\"\nlaw = \"weighted_state_feedback\"\nalpha = 320.0\n\
         gain = [[1,2,3,4,5,6,7,8],[1,2,3,4,5,6,7],[1,2,3,4,5,6,7,8],[1,2,3,4,5,6,7,8]]\n",
    )
    .unwrap();
    let out = maglev(&["certify", "--controller", path.to_str().unwrap()]);
    let err = assert_refused(&out);
    let expect = format!(
        "{}:4: field `gain`: row 2 must have 8 columns (c1, c2, c1', c2', i1..i4), got 7",
        path.display()
    );
    assert!(err.contains(&expect), "{err}");
    let _ = std::fs::remove_file(path);
}

#[test]
fn synthesize_writes_a_certified_controller_file() {
    let dir = Scratch::new("robust-synth");
    let path = dir.path("synth.toml");
    let out = maglev(&[
        "synthesize",
        "--modes",
        "0,1,8",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert_ok(&out);
    let report = stdout(&out);
    assert!(report.contains("free+weighting"), "{report}");
    assert!(stderr(&out).contains("wrote"), "{}", stderr(&out));
    // The file loads as a controller file and certifies where promised.
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("weighted_state_feedback") && text.contains("notes"),
        "{text}"
    );
    let out = maglev(&[
        "certify",
        "--controller",
        path.to_str().unwrap(),
        "--modes",
        "0,1,8",
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v = json(&out);
    for m in v["modes"].as_array().unwrap() {
        assert_eq!(m["polytope"]["verdict"], "certified", "{m}");
    }
    let _ = std::fs::remove_file(path);
}

#[test]
fn synthesize_to_stdout_keeps_stdout_a_toml_file() {
    let out = maglev(&["synthesize", "--modes", "0", "--method", "free"]);
    assert_ok(&out);
    let text = stdout(&out);
    let value: toml::Value = toml::from_str(&text).expect("stdout is the controller file");
    assert_eq!(value["law"].as_str(), Some("weighted_state_feedback"));
    assert!(stderr(&out).contains("method"), "the report goes to stderr");
}

/// `--solver clarabel` cross-checks the default dense solver: the free
/// gains differ, both prove a common decay rate, and the two rates bracket
/// one optimum (the searches stop within 5 %; see tests/robust_synthesis.rs).
#[test]
fn synthesize_solvers_cross_check() {
    let rate = |solver: &str| {
        let out = maglev(&[
            "synthesize",
            "--modes",
            "0",
            "--method",
            "free",
            "--solver",
            solver,
            "--format",
            "json",
        ]);
        assert_ok(&out);
        // stdout is the controller file; the JSON report goes to stderr.
        let v: serde_json::Value = serde_json::from_str(&stderr(&out)).unwrap();
        assert_eq!(v["solver"], solver);
        v["candidates"][0]["common_decay_rate"].as_f64().unwrap()
    };
    let (dense, clarabel) = (rate("dense"), rate("clarabel"));
    assert!(dense > 0.0 && clarabel > 0.0);
    assert!(
        (dense - clarabel).abs() <= 0.06 * dense.max(clarabel),
        "dense {dense} vs clarabel {clarabel}"
    );
}

/// The gain shipped in assets/controllers/ft-weighted.toml (and swept by
/// the synthesized-gain regression) is what `maglev synthesize` makes: a
/// change to the synthesis must come with the file made again. 1e-6 of the
/// largest entry absorbs the last bits another CPU's gemm kernels change;
/// the smallest real change so far moved the gain by 3 %.
#[test]
fn shipped_gain_is_what_synthesize_makes() {
    let out = maglev(&["synthesize"]);
    assert_ok(&out);
    let made: toml::Value = toml::from_str(&stdout(&out)).unwrap();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/controllers/ft-weighted.toml"
    );
    let shipped: toml::Value = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let rows = |v: &toml::Value| -> Vec<f64> {
        v["gain"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_float().unwrap()))
            .collect()
    };
    let (made, shipped) = (rows(&made), rows(&shipped));
    let scale = shipped.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (k, (a, b)) in made.iter().zip(&shipped).enumerate() {
        assert!(
            (a - b).abs() <= 1e-6 * scale,
            "entry {k}: made {a}, shipped {b}; run `maglev synthesize --out {path}`"
        );
    }
}

/// Over 6..10 mm no common Lyapunov matrix exists for the free synthesis:
/// an error that says over what and why, not an empty file.
#[test]
fn synthesize_explains_an_infeasible_design() {
    let out = maglev(&["synthesize", "--gap-band", "2", "--method", "free"]);
    let err = assert_refused(&out);
    assert!(
        err.contains("no gain was synthesized for modes 0,1,2,4,5,6,8,9,10 over gaps 6.0..10.0 mm")
            && err.contains("not even at decay rate 0"),
        "{err}"
    );
    assert!(stdout(&out).is_empty(), "no controller file on stdout");
}

#[test]
fn synthesize_refuses_a_mode_that_loses_an_end() {
    let out = maglev(&["synthesize", "--modes", "0,3"]);
    assert_refused(&out);
    assert!(
        stderr(&out).contains("mode 3 {1,2} loses both magnets of one end"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn ellipsoid_reports_the_grid_the_lmi_and_the_seed_differences() {
    let out = maglev(&["ellipsoid"]);
    assert_ok(&out);
    let text = stdout(&out);
    for needle in [
        "seed 000 original",
        "LMI design",
        "unreachable",
        "never passes",
        "i = 4.0",
    ] {
        assert!(text.contains(needle), "missing `{needle}` in\n{text}");
    }
    let out = maglev(&[
        "ellipsoid",
        "--format",
        "json",
        "--n",
        "10",
        "--alpha",
        "1e4",
    ]);
    assert_ok(&out);
    let v = json(&out);
    assert_eq!(v["grid_si"]["points"], 121);
    // With α = 1e4 and n = 10 the seed's optimum (i = 5 − 46) is still off the grid.
    assert_eq!(v["seed_optimum_on_grid"], false);
    let bad = maglev(&["ellipsoid", "--alpha", "-1"]);
    assert_refused(&bad);
}

/// `certify --rrd`: one subtree per mode with its eigenvalues (8 states,
/// so 8 points, with and without seed 001's ΔA) and its certificate, and
/// the charts across the modes.
#[test]
fn certify_recording_has_every_mode() {
    use maglev_rerun::readback::read_rrd;
    use maglev_rerun::rerun::{BarChart, Points2D, TextDocument};

    let dir = Scratch::new("certify-rrd");
    let rrd = dir.path("certify.rrd");
    let out = maglev(&["certify", "--rrd", rrd.to_str().unwrap()]);
    assert_ok(&out);
    let back = read_rrd(&rrd).unwrap();
    let labels = Points2D::descriptor_labels().component;
    let text = TextDocument::descriptor_text().component;
    for mode in 0..16 {
        let base = format!("mode{mode:02}/analysis");
        for points in ["eigenvalues", "eigenvalues_delta_a"] {
            let rows = back.string_rows(&format!("{base}/{points}"), labels);
            assert_eq!(rows.len(), 1, "{base}/{points}: one static row");
            assert_eq!(rows[0].1.len(), 8, "{base}/{points}: {:?}", rows[0].1);
        }
        let doc = back.string_rows(&format!("{base}/certificate"), text);
        let expected = if [3, 7, 11, 12, 13, 14, 15].contains(&mode) {
            "uncontrollable end"
        } else {
            "certified"
        };
        assert!(
            doc[0].1[0].contains(expected),
            "mode {mode}: {}",
            doc[0].1[0]
        );
    }
    let values = BarChart::descriptor_values().component;
    for chart in ["max_re", "max_re_delta_a", "decay_rate", "margin"] {
        assert_eq!(
            back.count_static(&format!("analysis/{chart}"), values),
            1,
            "{chart}"
        );
    }
    let report = back.string_rows(maglev_rerun::REPORT, text);
    assert!(
        report[0].1[0].contains("9 of 16 modes certified"),
        "{report:?}"
    );
}

/// The method of centers and clarabel's SDP bisection are independent routes
/// to the polytopic certificate: the same 9 modes certified, and decay rates
/// that agree within the bisection's 2 % stopping width (both are lower
/// bounds within 2 % of the best common rate; 3 % allowed).
#[test]
fn both_solvers_certify_the_same_modes_at_the_same_rates() {
    let run = |solver: &str| -> serde_json::Value {
        let out = maglev(&["certify", "--solver", solver, "--format", "json"]);
        assert_ok(&out);
        json(&out)
    };
    let (centers, clarabel) = (run("centers"), run("clarabel"));
    let pairs = centers["modes"]
        .as_array()
        .unwrap()
        .iter()
        .zip(clarabel["modes"].as_array().unwrap());
    let mut certified = 0;
    for (a, b) in pairs {
        let (pa, pb) = (&a["polytope"], &b["polytope"]);
        assert_eq!(pa["verdict"], pb["verdict"], "mode {}", a["mode"]);
        if pa["verdict"] == "certified" {
            certified += 1;
            let (ra, rb) = (
                pa["decay_rate"].as_f64().unwrap(),
                pb["decay_rate"].as_f64().unwrap(),
            );
            assert!(
                (ra - rb).abs() <= 0.03 * ra.max(rb),
                "mode {}: {ra} vs {rb}",
                a["mode"]
            );
            assert!(
                pb["solves"].as_u64().unwrap() >= 1,
                "clarabel solved mode {}",
                a["mode"]
            );
        }
    }
    assert_eq!(certified, 9);
}

/// `certify --prove`: the three-verdict proofs per mode, kind and voltage
/// beside the certificates, in the JSON too. Mode 3 loses end 1 (proven
/// lost whatever the voltage); the healthy mode 0 is proven levitated.
#[test]
fn certify_prove_gives_the_proofs_per_kind_and_voltage() {
    let out = maglev(&[
        "certify",
        "--modes",
        "0,3",
        "--prove",
        "--mode-kind",
        "magnet-open",
        "--udc",
        "280,400",
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v = json(&out);
    let proofs = v["proofs"].as_array().unwrap();
    assert_eq!(proofs.len(), 4, "2 modes x 1 kind x 2 voltages");
    let verdicts: Vec<&str> = proofs
        .iter()
        .map(|p| p["verdict"]["verdict"].as_str().unwrap())
        .collect();
    assert_eq!(
        verdicts,
        [
            "proven_levitated",
            "proven_lost",
            "proven_levitated",
            "proven_lost"
        ]
    );
    assert_eq!(v["certificates"]["modes"].as_array().unwrap().len(), 2);
    let out = maglev(&["certify", "--prove", "--mode-kind", "chopper-off"]);
    assert_refused(&out);
}

/// `synthesize --prove` on a lost end (magnets 1 and 2, mode 3): no
/// certificate is needed, so the relaxation is decided without an LMI, K'
/// is proven lost, the exit code 1 says the written gain is not proven
/// levitated everywhere, and `certify` reads the controller file back.
/// (The relaxation itself is tested in maglev-robust's proof_synthesis.)
#[test]
fn synthesize_prove_writes_the_gain_the_proof_judged() {
    let dir = Scratch::new("synthesize-prove");
    let out_path = dir.path("proof.toml");
    let out = maglev(&[
        "synthesize",
        "--prove",
        "--modes",
        "3",
        "--proof-kinds",
        "magnet-open",
        "--evaluations",
        "1",
        "--format",
        "json",
        "--out",
        out_path.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("proven levitated in 0 of 1 cases"));
    let v = json(&out);
    let at = &v[0];
    assert_eq!(at["dc_voltage"], 330.0);
    let reports = at["search"]["best"]["reports"].as_array().unwrap();
    assert_eq!(reports.len(), 1);
    assert_eq!(reports[0]["verdict"]["verdict"], "proven_lost");
    assert_eq!(at["relaxations"][0]["decided"]["verdict"], "proven_lost");
    let certify = maglev(&[
        "certify",
        "--controller",
        out_path.to_str().unwrap(),
        "--modes",
        "0",
    ]);
    assert_ok(&certify);
}
