//! Core of hydra-emu.
pub mod data_source;
pub mod locator;
pub mod locator_set;
pub mod path;
pub mod sync;
pub mod token;
pub mod tokens;
pub mod value;
