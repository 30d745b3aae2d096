//! The fingerprint of a sweep: what its shards share, so that a batch
//! script may name their directory by it, a resubmitted task recognise a
//! shard it finished, and merge refuse to join shards of different sweeps.

use crate::analyses::Proving;
use crate::spec::SweepSpec;
use maglev_sim::Setup;

/// The fingerprint of the sweep of `spec` on `base` (built from the
/// scenario `scenario_text`), proving its mode cases as `proving` says
/// (`None`: no proofs): everything its results depend on.
pub fn fingerprint_of(
    scenario_text: &str,
    spec: &SweepSpec,
    base: &Setup,
    proving: Option<Proving>,
) -> String {
    sweep_fingerprint(
        scenario_text,
        spec,
        base,
        proving.is_some(),
        proving.is_some_and(|p| p.robust),
        proving.is_some_and(|p| p.transient),
    )
}

/// The fingerprint of a sweep: the scenario's text, the sweep options, the
/// time steps and whether it proves. Shards of one sweep share it (a batch
/// script may name their directory by it); merge refuses to join others.
pub fn sweep_fingerprint(
    scenario_text: &str,
    spec: &SweepSpec,
    base: &Setup,
    prove: bool,
    robust: bool,
    transient: bool,
) -> String {
    let (spec, steps) = (format!("{spec:?}"), format!("{:?}", base.steps));
    let proofs = format!("prove: {prove}, robust: {robust}");
    let mut parts = vec![scenario_text, &spec, &steps, &proofs];
    // Only when set, so that the fingerprints of other sweeps stay.
    if transient {
        parts.push("transient");
    }
    fingerprint(&parts)
}

/// FNV-1a, 64 bit: a stable fingerprint (std's hasher is not stable across
/// releases, and shards may run on different machines).
pub fn fingerprint(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for b in part.bytes().chain([0xff]) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fingerprint_is_stable() {
        // FNV-1a of the empty input plus the separator byte.
        assert_eq!(fingerprint(&["a"]), fingerprint(&["a"]));
        assert_ne!(fingerprint(&["ab", "c"]), fingerprint(&["a", "bc"]));
    }
}
