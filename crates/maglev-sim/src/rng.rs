//! Re-export of [`maglev_model::rng`], where the seeded generator lives.
pub use maglev_model::rng::*;
