//! Actuator-failure modes of a 4-magnet module and the seed's switch matrix.

use nalgebra::{Matrix4, Vector4};
use std::fmt;
use std::str::FromStr;

/// One of the 16 actuator-failure modes of a module (docs/conventions.md).
///
/// Bit `k` set means actuator `k + 1` (magnet and chopper) has failed: mode 0
/// is healthy, mode 15 has lost all four. The seed's switch matrix is
/// `L = diag(l1..l4)` with `l_k = 1 − bit k`.
///
/// ```
/// use maglev_control::FaultMode;
/// let l3 = FaultMode::new(9).unwrap();
/// assert_eq!(l3.failed().collect::<Vec<_>>(), vec![1, 4]);
/// assert_eq!(l3.switch_matrix().diagonal().as_slice(), &[0.0, 1.0, 1.0, 0.0]);
/// assert_eq!(l3.seed_name(), Some("L3"));
/// ```
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(try_from = "u8", into = "u8")]
pub struct FaultMode(u8);

impl FaultMode {
    pub const HEALTHY: FaultMode = FaultMode(0);

    /// The mode with index `m`, or `None` when `m ≥ 16`.
    pub fn new(m: u8) -> Option<Self> {
        (m < 16).then_some(Self(m))
    }

    /// The mode in which exactly the magnets `failed` (1-based) have failed.
    pub fn from_failed(failed: &[usize]) -> Option<Self> {
        failed
            .iter()
            .try_fold(0u8, |bits, &k| {
                (1..=4).contains(&k).then(|| bits | 1 << (k - 1))
            })
            .map(Self)
    }

    /// All 16 modes in index order.
    pub fn all() -> impl Iterator<Item = FaultMode> {
        (0..16).map(FaultMode)
    }

    pub fn index(self) -> u8 {
        self.0
    }

    /// Whether magnet `k` (1-based) has failed.
    pub fn is_failed(self, k: usize) -> bool {
        (1..=4).contains(&k) && self.0 & (1 << (k - 1)) != 0
    }

    /// The failed magnets, 1-based, ascending.
    pub fn failed(self) -> impl Iterator<Item = usize> {
        (1..=4).filter(move |&k| self.is_failed(k))
    }

    pub fn failed_count(self) -> u32 {
        self.0.count_ones()
    }

    /// `diag(l1..l4)`, `l_k = 1` for a working actuator. Inline: for a
    /// mode known where it is called, the diagonal is a constant.
    #[inline]
    pub fn switch_diagonal(self) -> Vector4<f64> {
        Vector4::from_fn(|k, _| if self.is_failed(k + 1) { 0.0 } else { 1.0 })
    }

    pub fn switch_matrix(self) -> Matrix4<f64> {
        Matrix4::from_diagonal(&self.switch_diagonal())
    }

    /// The name seed 001 gives the mode, if it names it (L1..L5).
    pub fn seed_name(self) -> Option<&'static str> {
        match self.0 {
            1 => Some("L1"),
            2 => Some("L2"),
            9 => Some("L3"),
            6 => Some("L4"),
            10 => Some("L5"),
            _ => None,
        }
    }

    /// Both magnets of one end lost (1 and 2, or 3 and 4): that end has no
    /// lift at all, so no feedback can hold it up.
    pub fn loses_an_end(self) -> bool {
        self.0 & 0b0011 == 0b0011 || self.0 & 0b1100 == 0b1100
    }

    /// The mode's mirror image: the module seen from its other end, magnet
    /// `k` ↔ `5 − k` (1 ↔ 4, 2 ↔ 3).
    pub fn mirror(self) -> FaultMode {
        let failed: Vec<usize> = self.failed().map(|k| 5 - k).collect();
        FaultMode::from_failed(&failed).expect("magnets stay in 1..=4")
    }
}

impl From<FaultMode> for u8 {
    fn from(m: FaultMode) -> u8 {
        m.0
    }
}

impl TryFrom<u8> for FaultMode {
    type Error = String;
    fn try_from(m: u8) -> Result<Self, String> {
        FaultMode::new(m).ok_or_else(|| format!("fault mode must be 0..=15, got {m}"))
    }
}

impl fmt::Display for FaultMode {
    /// `mode 9 {1,4}`; `mode 0 {}` is healthy.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let failed: Vec<String> = self.failed().map(|k| k.to_string()).collect();
        write!(f, "mode {} {{{}}}", self.0, failed.join(","))
    }
}

impl FromStr for FaultMode {
    type Err = String;
    /// Accepts an index (`9`) or a failed-magnet set (`{1,4}` or `1+4`).
    fn from_str(s: &str) -> Result<Self, String> {
        let s = s.trim();
        if let Ok(m) = s.parse::<u8>() {
            return FaultMode::try_from(m);
        }
        let inner = s.trim_start_matches('{').trim_end_matches('}');
        let failed: Result<Vec<usize>, _> = inner
            .split([',', '+'])
            .filter(|p| !p.trim().is_empty())
            .map(|p| p.trim().parse::<usize>())
            .collect();
        failed
            .ok()
            .and_then(|f| FaultMode::from_failed(&f))
            .ok_or_else(|| {
                format!("`{s}` is not a fault mode (0..=15, or failed magnets like {{1,4}})")
            })
    }
}
