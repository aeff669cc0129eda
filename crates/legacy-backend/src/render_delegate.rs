//! The old render-delegate API: a delegate names the prim types it supports and creates prims;
//! each prim pulls what its dirty bits name from a [`SceneDelegate`] in `sync`.
//!
//! Prims are synced from worker threads (one prim by one thread at a time), so prims are `Send`
//! and the delegate passed to `sync` is `Sync`.

use hydra_core::legacy::{RprimDirtyBits, SceneDelegate};
use hydra_core::path::Path;
use hydra_core::token::Token;

/// Geometry: meshes, curves, points, ...
pub trait Rprim: Send {
    /// Pulls what `bits` name; the index clears the bits afterwards.
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut RprimDirtyBits);
}

/// State prims: cameras, lights, materials, instancers, ... (bits of the prim's class).
pub trait Sprim: Send {
    /// Pulls what `bits` name; the index clears the bits afterwards.
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut u32);
}

/// Buffer prims: render buffers, render settings.
pub trait Bprim: Send {
    /// Pulls what `bits` name; the index clears the bits afterwards.
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut u32);
}

/// Creates the prims a renderer supports.
pub trait RenderDelegate: Send + Sync {
    /// Rprim types it draws.
    fn supported_rprim_types(&self) -> Vec<Token>;
    /// Sprim types it uses (cameras, lights, materials, `instancer`, ...).
    fn supported_sprim_types(&self) -> Vec<Token>;
    /// Bprim types it uses.
    fn supported_bprim_types(&self) -> Vec<Token>;
    /// A new rprim of a supported type.
    fn create_rprim(&self, ty: Token, id: &Path) -> Box<dyn Rprim>;
    /// A new sprim of a supported type.
    fn create_sprim(&self, ty: Token, id: &Path) -> Box<dyn Sprim>;
    /// A new bprim of a supported type.
    fn create_bprim(&self, ty: Token, id: &Path) -> Box<dyn Bprim>;
}
