//! What fails in a case: a mode of one module, one channel, or a pair of
//! channels, and the actuator-failure modes the linear analyses see of it.

use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use serde::{Deserialize, Serialize};

/// What fails in a case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "fault", rename_all = "snake_case")]
pub enum Fault {
    /// An actuator-failure mode of one module: `kind` at each of its
    /// failed actuators.
    Mode {
        module: usize,
        mode: FaultMode,
        kind: FaultKind,
    },
    /// One fault of one magnet channel.
    Channel {
        module: usize,
        /// 1-based magnet within the module.
        magnet: usize,
        kind: FaultKind,
    },
    /// The same fault of two magnet channels at once (`module`/`magnet`
    /// before `other_module`/`other_magnet` in channel order).
    Pair {
        module: usize,
        magnet: usize,
        other_module: usize,
        other_magnet: usize,
        kind: FaultKind,
    },
}

impl Fault {
    /// The fault kind: a mode's failed actuators', or the channel's.
    pub fn kind(&self) -> FaultKind {
        match *self {
            Fault::Mode { kind, .. } | Fault::Channel { kind, .. } | Fault::Pair { kind, .. } => {
                kind
            }
        }
    }

    /// How labels and slugs name a mode's kind: not at all for the seed's
    /// [`FaultKind::SwitchOpen`], the default.
    pub(crate) fn mode_kind_name(kind: FaultKind) -> Option<&'static str> {
        (kind != FaultKind::SwitchOpen).then(|| kind.name())
    }

    /// The actuator-failure mode the linear analyses see, if the fault is an
    /// actuator loss ([`FaultKind::disables_actuator`]).
    pub fn mode(&self) -> Option<(usize, FaultMode)> {
        match *self {
            Fault::Mode { module, mode, kind } if kind.disables_actuator() => Some((module, mode)),
            Fault::Channel {
                module,
                magnet,
                kind,
            } if kind.disables_actuator() => FaultMode::from_failed(&[magnet]).map(|m| (module, m)),
            Fault::Pair { kind, .. } if kind.disables_actuator() => match self.pair_channels()? {
                [(m, a), (n, b)] if m == n => FaultMode::from_failed(&[a, b]).map(|mode| (m, mode)),
                _ => None,
            },
            _ => None,
        }
    }

    /// The (module, 1-based magnet) of the two channels of a
    /// [`Fault::Pair`], in channel order; `None` for other faults.
    pub fn pair_channels(&self) -> Option<[(usize, usize); 2]> {
        match *self {
            Fault::Pair {
                module,
                magnet,
                other_module,
                other_magnet,
                ..
            } => Some([(module, magnet), (other_module, other_magnet)]),
            _ => None,
        }
    }

    /// Every failed channel as (module, 1-based magnet), in channel order:
    /// a mode's failed magnets, the channel, or the pair's two.
    pub fn channels(&self) -> Vec<(usize, usize)> {
        match *self {
            Fault::Mode { module, mode, .. } => mode.failed().map(|j| (module, j)).collect(),
            Fault::Channel { module, magnet, .. } => vec![(module, magnet)],
            Fault::Pair { .. } => self.pair_channels().map_or(Vec::new(), |c| c.to_vec()),
        }
    }

    /// The actuator-failure mode of each module the fault leaves failed, as
    /// the lone-module analyses see them: one for a mode, a channel or a
    /// pair within one module, two for a pair across modules; none for
    /// kinds they do not model.
    pub fn modes(&self) -> Vec<(usize, FaultMode)> {
        match self.pair_channels() {
            Some(channels @ [(m, _), (n, _)]) if m != n && self.kind().disables_actuator() => {
                channels
                    .iter()
                    .filter_map(|&(m, k)| FaultMode::from_failed(&[k]).map(|mode| (m, mode)))
                    .collect()
            }
            _ => self.mode().into_iter().collect(),
        }
    }
}
