//! The cases a sweep expands to, in the order their indices give them
//! (voltage, then fault, then Monte Carlo sample), and the setup each runs.

use crate::fault::Fault;
use crate::spec::{SpecError, SweepSpec, CHOPPER_KINDS};
use maglev_control::chopper::FaultKind;
use maglev_model::units::Voltage;
use maglev_sim::fault::ScheduledFault;
use maglev_sim::Setup;
use serde::{Deserialize, Serialize};

/// One case of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Case {
    pub index: usize,
    #[serde(flatten)]
    pub fault: Fault,
    /// DC-link voltage (V) the case sets (`--udc`); `None`: the scenario's.
    /// Named apart from [`CaseResult::dc_voltage`](crate::CaseResult::dc_voltage) (the voltage the case ran
    /// at), which sits beside it in a report: one key for both was a
    /// duplicate that no report reader accepts.
    #[serde(
        default,
        rename = "dc_voltage_override",
        skip_serializing_if = "Option::is_none"
    )]
    pub dc_voltage: Option<Voltage>,
    /// Monte Carlo sample; 0 is the nominal plant.
    pub sample: usize,
}

/// The cases of `spec` on a vehicle of `modules` modules of `magnets` each.
pub fn cases(spec: &SweepSpec, modules: usize, magnets: usize) -> Vec<Case> {
    let mut faults = Vec::new();
    if let Some(module) = spec.modes_of {
        for &kind in &spec.mode_kinds {
            faults.extend(
                spec.modes
                    .iter()
                    .map(|&mode| Fault::Mode { module, mode, kind }),
            );
        }
    }
    let channels =
        || (0..modules).flat_map(|module| (1..=magnets).map(move |magnet| (module, magnet)));
    if spec.single_magnet {
        faults.extend(channels().map(|(module, magnet)| Fault::Channel {
            module,
            magnet,
            kind: FaultKind::MagnetOpen,
        }));
    }
    if spec.single_chopper {
        for kind in CHOPPER_KINDS {
            faults.extend(channels().map(|(module, magnet)| Fault::Channel {
                module,
                magnet,
                kind,
            }));
        }
    }
    for &kind in &spec.pair_kinds {
        let all: Vec<(usize, usize)> = channels().collect();
        for (i, &(module, magnet)) in all.iter().enumerate() {
            faults.extend(
                all[i + 1..]
                    .iter()
                    .map(|&(other_module, other_magnet)| Fault::Pair {
                        module,
                        magnet,
                        other_module,
                        other_magnet,
                        kind,
                    }),
            );
        }
    }
    let voltages: Vec<Option<Voltage>> = if spec.dc_voltages.is_empty() {
        vec![None]
    } else {
        spec.dc_voltages.iter().copied().map(Some).collect()
    };
    voltages
        .iter()
        .flat_map(|&dc_voltage| faults.iter().map(move |&fault| (dc_voltage, fault)))
        .flat_map(|(dc, fault)| (0..=spec.monte_carlo).map(move |sample| (dc, fault, sample)))
        .enumerate()
        .map(|(index, (dc_voltage, fault, sample))| Case {
            index,
            fault,
            dc_voltage,
            sample,
        })
        .collect()
}

/// The [`cases`] of `spec` on the vehicle of `base` (its modules, of as
/// many magnets as the first); a spec of no case is refused.
pub fn cases_on(spec: &SweepSpec, base: &Setup) -> Result<Vec<Case>, SpecError> {
    let magnets = base.vehicle.carriers[0].magnet_x.len();
    let all = cases(spec, base.vehicle.carriers.len(), magnets);
    if all.is_empty() {
        return Err(SpecError::NoCases);
    }
    Ok(all)
}

/// Builds the setup of one case from the base setup of its sample.
pub fn case_setup(base: &Setup, case: &Case, spec: &SweepSpec) -> Setup {
    let mut setup = base.clone();
    let t = spec.fault_time;
    if let Some(u) = case.dc_voltage {
        setup.vehicle.dc_voltage = u;
    }
    match case.fault {
        Fault::Mode { module, mode, kind } => {
            setup
                .faults
                .extend(ScheduledFault::mode(t, module, mode, kind));
        }
        Fault::Channel {
            module,
            magnet,
            kind,
        } => setup.faults.push(ScheduledFault {
            time: t,
            module,
            magnet: magnet - 1,
            kind,
            rng_seed: case.index as u64,
        }),
        fault @ Fault::Pair { kind, .. } => {
            let channels = fault.pair_channels().into_iter().flatten();
            setup.faults.extend(
                channels
                    .zip(0..)
                    .map(|((module, magnet), k)| ScheduledFault {
                        time: t,
                        module,
                        magnet: magnet - 1,
                        kind,
                        rng_seed: 2 * case.index as u64 + k,
                    }),
            );
        }
    }
    setup
        .faults
        .sort_by(|a, b| a.time.s().total_cmp(&b.time.s()));
    setup
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::names::{label, slug};
    use maglev_model::units::Time;

    fn spec() -> SweepSpec {
        SweepSpec::modes_of(0, FaultKind::SwitchOpen, Time::from_s(0.1))
    }

    #[test]
    fn vehicle_cases_cover_every_channel_and_kind() {
        let s = SweepSpec {
            modes_of: Some(3),
            single_magnet: true,
            single_chopper: true,
            monte_carlo: 2,
            ..spec()
        };
        let all = cases(&s, 10, 4);
        // (16 modes + 40 open coils + 5 × 40 chopper faults) × 3 samples.
        assert_eq!(all.len(), (16 + 40 + 200) * 3);
        assert!(all.iter().enumerate().all(|(i, c)| c.index == i));
    }

    #[test]
    fn kinds_and_voltages_multiply_the_cases() {
        let s = SweepSpec {
            mode_kinds: vec![FaultKind::SwitchOpen, FaultKind::MagnetOpen],
            dc_voltages: [280.0, 330.0, 400.0].map(Voltage::from_v).to_vec(),
            ..spec()
        };
        let all = cases(&s, 1, 4);
        assert_eq!(all.len(), 16 * 2 * 3);
        let names = |_: usize| String::new();
        let slugs: std::collections::BTreeSet<String> =
            all.iter().map(|c| slug(c, 1, &names)).collect();
        assert_eq!(slugs.len(), all.len());
        assert!(slugs.contains("mode05_magnet_open_280v"));
        assert!(slugs.contains("mode05_400v"));
        let coil_break = all
            .iter()
            .find(|c| {
                c.dc_voltage == Some(Voltage::from_v(280.0))
                    && slug(c, 1, &names) == "mode05_magnet_open_280v"
            })
            .unwrap();
        assert_eq!(
            label(coil_break, 1, &names),
            "mode 5 {1,3}: magnet open at 280 V"
        );
        // Every kind a mode takes removes its actuators but a single short.
        assert_eq!(coil_break.fault.mode().map(|(_, m)| m.index()), Some(5));
    }
}
