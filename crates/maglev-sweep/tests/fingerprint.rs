//! The fingerprint of a sweep is stable: shards of one sweep run on
//! different machines and at different times (a resubmitted task, a merge
//! days later) must compute the same one, and a change of what it covers
//! must change it.

mod common;

use common::{cli_request, scenario};
use maglev_sweep::{fingerprint_of, Proving};

/// `maglev sweep scenarios/vehicle-fault-sweep.toml --single-magnet
/// --print-fingerprint` printed `4e301e96aeed5e13` at 7824ebe, before the
/// fingerprint was built in this crate: the library gives the CLI's value,
/// so shard directories named by it and reports written before stay valid.
#[test]
fn the_vehicle_single_magnet_sweep_keeps_its_fingerprint() {
    let (file, base) = scenario("vehicle-fault-sweep.toml");
    let mut request = cli_request();
    request.single_magnet = true;
    let spec = request.spec(&base).unwrap();
    assert_eq!(
        fingerprint_of(&file.text, &spec, &base, None),
        "4e301e96aeed5e13"
    );
}

/// The same for the module sweep with every default, and with robust
/// transient proofs over 3 Monte Carlo samples: `82c8b596a1ecdbb7` and
/// (`--prove --robust --prove-transient`) `a344b56e9ba77f80` at 7824ebe.
/// The proof flags are in the fingerprint (a proving sweep's reports differ).
#[test]
fn the_module_sweep_keeps_its_fingerprints_with_and_without_proofs() {
    let (file, base) = scenario("module-fault-sweep.toml");
    let spec = cli_request().spec(&base).unwrap();
    assert_eq!(
        fingerprint_of(&file.text, &spec, &base, None),
        "82c8b596a1ecdbb7"
    );
    let proving = Proving {
        robust: true,
        transient: true,
    };
    assert_eq!(
        fingerprint_of(&file.text, &spec, &base, Some(proving)),
        "a344b56e9ba77f80"
    );
}

/// Every input the results depend on is covered: the spec (here the seed),
/// the steps (a shorter run) and the scenario's text; the same inputs give
/// the same fingerprint.
#[test]
fn what_changes_the_results_changes_the_fingerprint() {
    let (file, base) = scenario("module-fault-sweep.toml");
    let spec = cli_request().spec(&base).unwrap();
    let reference = fingerprint_of(&file.text, &spec, &base, None);
    assert_eq!(fingerprint_of(&file.text, &spec, &base, None), reference);
    let mut seeded = cli_request();
    seeded.seed = 2;
    let other_seed = seeded.spec(&base).unwrap();
    assert_ne!(
        fingerprint_of(&file.text, &other_seed, &base, None),
        reference
    );
    let mut shorter = base.clone();
    shorter.steps.duration = shorter.steps.duration / 2.0;
    assert_ne!(fingerprint_of(&file.text, &spec, &shorter, None), reference);
    let edited = format!("{}\n# edited\n", file.text);
    assert_ne!(fingerprint_of(&edited, &spec, &base, None), reference);
}
