//! The legacy vocabulary both emulation shims share: dirty bits with Hydra's names and
//! positions, the translator between dirty bits and locators, the `SceneDelegate` pull API, and
//! the seam of the emulation switch ([`DirectSink`]).

pub mod direct;
pub mod dirty_bits;
pub mod scene_delegate;
pub mod translator;

pub use direct::DirectSink;
pub use dirty_bits::{
    BprimDirtyBits, CameraDirtyBits, CoordSysDirtyBits, InstancerDirtyBits, LightDirtyBits,
    MaterialDirtyBits, RenderBufferDirtyBits, RenderSettingsDirtyBits, RprimDirtyBits,
    SprimDirtyBits,
};
pub use scene_delegate::{
    BasisCurvesTopology, MaterialNetwork, MaterialNode, MeshTopology, PrimvarDescriptor,
    SceneDelegate,
};
pub use translator::{CustomTranslator, DirtyBitsTranslator, PrimClass, pass_through_locator};
