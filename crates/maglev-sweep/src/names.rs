//! How a case is named: a label a user reads, and a slug that is also an
//! entity-path part and a file name (the subtree of the case's traces in a
//! recording).

use crate::cases::Case;
use crate::fault::Fault;
use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_sim::Setup;

/// A label a user reads: `mode 9 {1,4}`, `mode 5 {1,3}: magnet open`,
/// `module 3 magnet 2: bridge short`, `bogie0 left magnet 1 + bogie2 right
/// magnet 3: magnet open`, with ` at 280 V` when the case sets
/// the voltage. A mode's kind is named unless it is the seed's
/// [`FaultKind::SwitchOpen`].
pub fn label(case: &Case, modules: usize, names: &dyn Fn(usize) -> String) -> String {
    let kind_of =
        |kind: FaultKind| Fault::mode_kind_name(kind).map_or(String::new(), |k| format!(": {k}"));
    let mut what = match case.fault {
        Fault::Mode { mode, kind, .. } if modules == 1 => format!("{mode}{}", kind_of(kind)),
        Fault::Mode { module, mode, kind } => {
            format!("{} {mode}{}", names(module), kind_of(kind))
        }
        Fault::Channel {
            module,
            magnet,
            kind,
        } => format!("{} magnet {magnet}: {}", names(module), kind.name()),
        Fault::Pair {
            module,
            magnet,
            other_module,
            other_magnet,
            kind,
        } => format!(
            "{} magnet {magnet} + {} magnet {other_magnet}: {}",
            names(module),
            names(other_module),
            kind.name()
        ),
    };
    if let Some(u) = case.dc_voltage {
        what.push_str(&format!(" at {} V", u.v()));
    }
    if case.sample == 0 {
        what
    } else {
        format!("{what} [sample {}]", case.sample)
    }
}

/// A name for a case that is also a valid entity-path part and file name:
/// `mode09`, `mode05_magnet_open`, `bogie2_left_mode09`,
/// `bogie2_left_magnet3_bridge_short`, `mode05_280v`, with `_s03` for Monte
/// Carlo sample 3. Zero-padded so that names sort in case order.
pub fn slug(case: &Case, modules: usize, names: &dyn Fn(usize) -> String) -> String {
    let mode = |m: FaultMode, kind: FaultKind| {
        let mut s = mode_slug(m);
        if let Some(k) = Fault::mode_kind_name(kind) {
            s.push(' ');
            s.push_str(k);
        }
        s
    };
    let mut what = match case.fault {
        Fault::Mode { mode: m, kind, .. } if modules == 1 => mode(m, kind),
        Fault::Mode {
            module,
            mode: m,
            kind,
        } => format!("{} {}", names(module), mode(m, kind)),
        Fault::Channel {
            module,
            magnet,
            kind,
        } => format!("{} magnet{magnet} {}", names(module), kind.name()),
        Fault::Pair {
            module,
            magnet,
            other_module,
            other_magnet,
            kind,
        } => format!(
            "{} magnet{magnet} {} magnet{other_magnet} {}",
            names(module),
            names(other_module),
            kind.name()
        ),
    };
    if let Some(u) = case.dc_voltage {
        what.push_str(&format!(" {}v", u.v()));
    }
    let mut slug = String::new();
    for c in what.chars() {
        if c.is_ascii_alphanumeric() {
            slug.push(c.to_ascii_lowercase());
        } else if !slug.ends_with('_') {
            slug.push('_');
        }
    }
    if case.sample > 0 {
        slug.push_str(&format!("_s{:02}", case.sample));
    }
    slug
}

/// `bogie{b} {side}`: how labels and slugs name module `m` of `base`.
pub fn module_name(base: &Setup, m: usize) -> String {
    let info = &base.vehicle.carriers[m].info;
    format!("bogie{} {}", info.bogie, info.side)
}

/// The [`slug`] of `case` on the vehicle of `base`: the subtree its traces
/// (and its mode's analyses) are logged under.
pub fn case_slug(base: &Setup, case: &Case) -> String {
    slug(case, base.vehicle.carriers.len(), &|m| module_name(base, m))
}

/// `mode09`: the slug of mode `mode` of a lone module under the seed's
/// [`FaultKind::SwitchOpen`], the subtree `maglev certify` logs the mode's
/// analyses under, as a sweep of the module logs its case.
pub fn mode_slug(mode: FaultMode) -> String {
    format!("mode{:02}", mode.index())
}

/// `bogie0 left magnet 1`, ...: every channel of the vehicle of `base`, in
/// channel order (module-major, magnet-minor, as many magnets as the first
/// module has), as labels name them.
pub fn channel_names(base: &Setup) -> Vec<String> {
    let modules = base.vehicle.carriers.len();
    let magnets = base.vehicle.carriers[0].magnet_x.len();
    (0..modules)
        .flat_map(|m| {
            let name = module_name(base, m);
            (1..=magnets).map(move |k| format!("{name} magnet {k}"))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cases::cases;
    use crate::spec::SweepSpec;

    fn spec() -> SweepSpec {
        SweepSpec::modes_of(
            0,
            FaultKind::SwitchOpen,
            maglev_model::units::Time::from_s(0.1),
        )
    }

    /// Slugs name the recording's subtrees: unique per case, path-safe, and
    /// sorting in case order within a kind.
    #[test]
    fn slugs_are_unique_and_path_safe() {
        let s = SweepSpec {
            modes_of: Some(3),
            single_magnet: true,
            single_chopper: true,
            monte_carlo: 1,
            ..spec()
        };
        let all = cases(&s, 10, 4);
        let names = |m: usize| format!("bogie{} {}", m / 2, ["left", "right"][m % 2]);
        let slugs: Vec<String> = all.iter().map(|c| slug(c, 10, &names)).collect();
        let unique: std::collections::BTreeSet<_> = slugs.iter().collect();
        assert_eq!(unique.len(), all.len());
        assert!(slugs
            .iter()
            .all(|s| s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')));
        assert!(slugs.contains(&"bogie1_right_mode09".to_owned()));
        assert!(slugs.contains(&"bogie0_left_magnet2_bridge_short_s01".to_owned()));
        let lone: Vec<String> = cases(&spec(), 1, 4)
            .iter()
            .map(|c| slug(c, 1, &names))
            .collect();
        assert_eq!(lone[9], "mode09");
        assert!(lone.windows(2).all(|w| w[0] < w[1]));
    }
}
