//! Umbrella.
pub use hydra_core as core;
