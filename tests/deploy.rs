//! The cluster recipes in `deploy/`: what can be checked without a cluster.
//!
//! The Slurm scripts run for real in `deploy/slurm/live-test.sh` (a
//! single-node Slurm on localhost; `.ci/run` runs it where it can). The
//! Kubernetes manifests cannot run here, so this test holds them to what
//! the scheduler and `maglev` need: an Indexed Job whose completions match
//! the shard count its pods are told, one results claim shared by the
//! shards and the merge, shell steps that parse, and sweep arguments that
//! `maglev` accepts from the image's working directory (laid out like the
//! repository root).

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;
use yaml_rust2::{Yaml, YamlLoader};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn read(path: &str) -> String {
    std::fs::read_to_string(repo(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The YAML documents of a manifest file.
fn manifests(path: &str) -> Vec<Yaml> {
    YamlLoader::load_from_str(&read(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn kind<'a>(docs: &'a [Yaml], kind: &str, name: &str) -> &'a Yaml {
    docs.iter()
        .find(|d| d["kind"].as_str() == Some(kind) && d["metadata"]["name"].as_str() == Some(name))
        .unwrap_or_else(|| panic!("a {kind} named {name}"))
}

fn str_of<'a>(y: &'a Yaml, what: &str) -> &'a str {
    y.as_str().unwrap_or_else(|| panic!("{what} is a string"))
}

/// The one container of a Job's pods.
fn container(job: &Yaml) -> &Yaml {
    let containers = job["spec"]["template"]["spec"]["containers"]
        .as_vec()
        .expect("containers");
    assert_eq!(containers.len(), 1, "one container per pod");
    &containers[0]
}

/// The claim behind the volume mounted at `/results`.
fn results_claim(job: &Yaml) -> &str {
    let mount = container(job)["volumeMounts"]
        .as_vec()
        .expect("volumeMounts")
        .iter()
        .find(|m| m["mountPath"].as_str() == Some("/results"))
        .expect("/results is mounted");
    let volume = job["spec"]["template"]["spec"]["volumes"]
        .as_vec()
        .expect("volumes")
        .iter()
        .find(|v| v["name"] == mount["name"])
        .expect("the mounted volume is declared");
    str_of(
        &volume["persistentVolumeClaim"]["claimName"],
        "the claim name",
    )
}

/// `sh -n`: the container's shell step parses.
fn assert_shell_parses(script: &str, what: &str) {
    let out = Command::new("sh")
        .args(["-n", "-c", script])
        .output()
        .expect("sh runs");
    assert!(out.status.success(), "{what}: {}", stderr(&out));
}

fn shell_step(job: &Yaml) -> &str {
    let c = container(job);
    assert_eq!(
        c["command"]
            .as_vec()
            .map(|v| v.iter().filter_map(Yaml::as_str).collect::<Vec<_>>()),
        Some(vec!["/bin/sh", "-c"])
    );
    str_of(&c["args"][0], "the shell step")
}

#[test]
fn the_indexed_job_runs_one_shard_per_index_into_the_shared_claim() {
    let sweep = manifests("deploy/k8s/sweep.yaml");
    let merge = manifests("deploy/k8s/merge.yaml");
    let config = &kind(&sweep, "ConfigMap", "maglev-sweep")["data"];
    let shards: i64 = str_of(&config["SHARDS"], "SHARDS").parse().unwrap();
    let job = kind(&sweep, "Job", "maglev-sweep");
    let spec = &job["spec"];
    assert_eq!(spec["completionMode"].as_str(), Some("Indexed"));
    // One pod per shard, all at once: index K is shard K of SHARDS.
    assert_eq!(spec["completions"].as_i64(), Some(shards));
    assert_eq!(spec["parallelism"].as_i64(), Some(shards));
    // Bad input (exit 2) fails the Job instead of being retried.
    let rules = spec["podFailurePolicy"]["rules"].as_vec().expect("rules");
    assert!(rules.iter().any(|r| r["action"].as_str() == Some("FailJob")
        && r["onExitCodes"]["values"].as_vec() == Some(&vec![Yaml::Integer(2)])));
    let step = shell_step(job);
    for needed in [
        "$JOB_COMPLETION_INDEX/$SHARDS",
        "--out",
        "--print-fingerprint",
        "--skip-done",
        "--disagreement-ok",
    ] {
        assert!(step.contains(needed), "the shard step uses {needed}");
    }
    assert_shell_parses(step, "the shard step");

    let claim = kind(&sweep, "PersistentVolumeClaim", "maglev-results");
    assert_eq!(
        claim["spec"]["accessModes"][0].as_str(),
        Some("ReadWriteMany"),
        "pods on many nodes write the one directory"
    );
    let merge_job = kind(&merge, "Job", "maglev-merge");
    assert_eq!(results_claim(job), "maglev-results");
    assert_eq!(results_claim(merge_job), "maglev-results");
    assert_eq!(container(job)["image"], container(merge_job)["image"]);
    let merge_step = shell_step(merge_job);
    assert!(merge_step.contains("maglev merge"));
    assert_shell_parses(merge_step, "the merge step");
    for job in [job, merge_job] {
        assert_eq!(
            job["spec"]["template"]["spec"]["restartPolicy"].as_str(),
            Some("Never"),
            "a failed pod is the Job's to retry"
        );
        let env = container(job)["envFrom"][0]["configMapRef"]["name"].as_str();
        assert_eq!(
            env,
            Some("maglev-sweep"),
            "both read the one sweep definition"
        );
    }
}

/// The ConfigMap's sweep is one `maglev` accepts: its scenario ships in the
/// image (laid out like the repository root) and its options parse.
#[test]
fn the_manifests_sweep_is_a_valid_sweep() {
    let sweep = manifests("deploy/k8s/sweep.yaml");
    let args = str_of(
        &kind(&sweep, "ConfigMap", "maglev-sweep")["data"]["SWEEP_ARGS"],
        "SWEEP_ARGS",
    );
    let mut argv = vec!["sweep"];
    argv.extend(args.split_whitespace());
    argv.push("--print-fingerprint");
    let out = maglev(&argv);
    assert_ok(&out);
    let fingerprint = String::from_utf8(out.stdout).unwrap();
    assert_eq!(fingerprint.trim().len(), 16, "a 64-bit hex fingerprint");
}

/// The image builds with the workspace's Rust and copies what the
/// scenarios read.
#[test]
fn the_dockerfile_matches_the_workspace() {
    let dockerfile = read("deploy/k8s/Dockerfile");
    let manifest: toml::Value = toml::from_str(&read("Cargo.toml")).unwrap();
    let rust = manifest["workspace"]["package"]["rust-version"]
        .as_str()
        .unwrap();
    assert!(
        dockerfile.contains(&format!("FROM rust:{rust}-")),
        "the build stage uses Rust {rust}"
    );
    for dir in ["scenarios", "assets"] {
        assert!(dockerfile.contains(&format!("COPY {dir} /opt/maglev/{dir}")));
        assert!(repo(dir).is_dir());
    }
    assert!(dockerfile.contains("cargo build --release --locked"));
}

/// `bash -n` on every Slurm script; the README gives the commands the live
/// test runs.
#[test]
fn the_slurm_scripts_parse_and_the_readme_gives_their_commands() {
    for script in [
        "deploy/slurm/submit.sh",
        "deploy/slurm/maglev-shard.sbatch",
        "deploy/slurm/maglev-merge.sbatch",
        "deploy/slurm/live-test.sh",
    ] {
        let out = Command::new("bash")
            .arg("-n")
            .arg(repo(script))
            .output()
            .expect("bash runs");
        assert!(out.status.success(), "{script}: {}", stderr(&out));
    }
    let readme = read("README.md");
    let live = read("deploy/slurm/live-test.sh");
    for command in [
        "deploy/slurm/submit.sh --shards 4",
        "deploy/slurm/live-test.sh",
        "kubectl apply -f deploy/k8s/sweep.yaml",
        "docker build -f deploy/k8s/Dockerfile",
    ] {
        assert!(readme.contains(command), "README gives `{command}`");
    }
    assert!(live.contains(r#""$here/submit.sh" --shards "$shards""#));
    assert!(live.contains("scenarios/vehicle-fault-sweep.toml"));
}
