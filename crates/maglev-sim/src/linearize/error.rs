//! Why a vehicle cannot be linearised.

/// Why a vehicle cannot be linearised.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearizeError {
    #[error("the vehicle's law: {0}")]
    Law(String),
    #[error("module {carrier} has no magnet {}", magnet + 1)]
    NoSuchMagnet { carrier: usize, magnet: usize },
    #[error("{0}")]
    Body(String),
    #[error("no levitated equilibrium: {0}")]
    NoEquilibrium(String),
}
