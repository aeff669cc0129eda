//! The old render-delegate API: a delegate names the prim types it supports and creates prims;
//! each prim pulls what its dirty bits name from a [`SceneDelegate`] in `sync`.
//!
//! Prims are synced from worker threads (one prim by one thread at a time), so prims are `Send`
//! and the delegate passed to `sync` is `Sync`. A renderer implements only what it draws: a
//! mesh-only renderer names its rprim types and creates rprims; sprim and bprim support
//! default to none.

use hydra_core::legacy::{BprimDirtyBits, RprimDirtyBits, SceneDelegate, SprimDirtyBits};
use hydra_core::path::Path;
use hydra_core::token::Token;

/// Geometry: meshes, curves, points, ...
#[doc(alias = "HdRprim")]
pub trait Rprim: Send {
    /// Pulls what `bits` name; the index clears the bits afterwards.
    #[doc(alias = "Sync")]
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut RprimDirtyBits);
}

/// State prims: cameras, lights, materials, coordinate systems, instancers (bits of the
/// prim's class, through the typed views of [`SprimDirtyBits`]).
#[doc(alias = "HdSprim")]
pub trait Sprim: Send {
    /// Pulls what `bits` name; the index clears the bits afterwards.
    #[doc(alias = "Sync")]
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut SprimDirtyBits);
}

/// Buffer prims: render buffers, render settings.
#[doc(alias = "HdBprim")]
pub trait Bprim: Send {
    /// Pulls what `bits` name; the index clears the bits afterwards.
    #[doc(alias = "Sync")]
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut BprimDirtyBits);
}

/// A prim that ignores its syncs: what the defaults of [`RenderDelegate`] create, for a type a
/// renderer lists but does not draw.
#[derive(Clone, Copy, Debug, Default)]
pub struct IgnoredPrim;

impl Rprim for IgnoredPrim {
    fn sync(&mut self, _: &dyn SceneDelegate, _: &Path, _: &mut RprimDirtyBits) {}
}

impl Sprim for IgnoredPrim {
    fn sync(&mut self, _: &dyn SceneDelegate, _: &Path, _: &mut SprimDirtyBits) {}
}

impl Bprim for IgnoredPrim {
    fn sync(&mut self, _: &dyn SceneDelegate, _: &Path, _: &mut BprimDirtyBits) {}
}

/// Creates the prims a renderer supports. Only the types it lists are ever created.
#[doc(alias = "HdRenderDelegate")]
pub trait RenderDelegate: Send + Sync {
    /// Rprim types it draws.
    #[doc(alias = "GetSupportedRprimTypes")]
    fn supported_rprim_types(&self) -> Vec<Token>;
    /// Sprim types it uses (cameras, lights, materials, `instancer`, ...); none by default.
    #[doc(alias = "GetSupportedSprimTypes")]
    fn supported_sprim_types(&self) -> Vec<Token> {
        Vec::new()
    }
    /// Bprim types it uses; none by default.
    #[doc(alias = "GetSupportedBprimTypes")]
    fn supported_bprim_types(&self) -> Vec<Token> {
        Vec::new()
    }
    /// A new rprim of a supported type.
    #[doc(alias = "CreateRprim")]
    fn create_rprim(&self, ty: Token, id: &Path) -> Box<dyn Rprim>;
    /// A new sprim of a supported type; by default one that ignores its syncs.
    #[doc(alias = "CreateSprim")]
    fn create_sprim(&self, _ty: Token, _id: &Path) -> Box<dyn Sprim> {
        Box::new(IgnoredPrim)
    }
    /// A new bprim of a supported type; by default one that ignores its syncs.
    #[doc(alias = "CreateBprim")]
    fn create_bprim(&self, _ty: Token, _id: &Path) -> Box<dyn Bprim> {
        Box::new(IgnoredPrim)
    }
}
