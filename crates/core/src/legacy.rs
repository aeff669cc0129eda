//! The legacy vocabulary both emulation shims share: dirty bits with Hydra's names and
//! positions, and the translator between dirty bits and locators.

pub mod dirty_bits;
pub mod translator;

pub use dirty_bits::{
    CameraDirtyBits, CoordSysDirtyBits, InstancerDirtyBits, LightDirtyBits, MaterialDirtyBits,
    RenderBufferDirtyBits, RenderSettingsDirtyBits, RprimDirtyBits,
};
pub use translator::{CustomTranslator, DirtyBitsTranslator, PrimClass};
