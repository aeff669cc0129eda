//! Render delegates for tests (feature `test-util`): one that accepts prims and ignores their
//! syncs, and one that records every sync (prim, class, bits) without keeping any state.
//!
//! ```
//! use hydra_core::sync::Arc;
//! use hydra_core::legacy::DirtyBitsTranslator;
//! use hydra_core::scene_index::{PrimEntry, RetainedSceneIndex};
//! use hydra_core::testing::p;
//! use hydra_core::tokens::tokens;
//! use hydra_legacy_backend::BackRenderIndex;
//! use hydra_legacy_backend::testing::RecordingRenderDelegate;
//!
//! let scene = RetainedSceneIndex::new();
//! let renderer = RecordingRenderDelegate::new();
//! let back = BackRenderIndex::new(scene.clone(), Arc::new(renderer.clone()), Arc::new(DirtyBitsTranslator::new()));
//! scene.add_prims(vec![PrimEntry::new(p("/Cube"), tokens().mesh, None)]);
//! back.sync_all();
//! assert_eq!(renderer.take_syncs().len(), 1);
//! ```

use hydra_core::legacy::translator::{light_types, rprim_types};
use hydra_core::legacy::{
    BprimDirtyBits, PrimClass, RprimDirtyBits, SceneDelegate, SprimDirtyBits,
};
use hydra_core::path::Path;
use hydra_core::sync::{Arc, Mutex, lock};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;

use crate::render_delegate::{Bprim, IgnoredPrim, RenderDelegate, Rprim, Sprim};

/// The built-in sprim and bprim types.
fn state_types() -> (Vec<Token>, Vec<Token>) {
    let t = tokens();
    let mut sprims = vec![t.camera, t.material, t.coord_sys, t.instancer];
    sprims.extend(light_types());
    (sprims, vec![t.render_buffer, t.render_settings])
}

/// Supports the types it is given and ignores every sync.
#[derive(Clone, Debug, Default)]
pub struct NoopRenderDelegate {
    rprims: Vec<Token>,
    sprims: Vec<Token>,
    bprims: Vec<Token>,
}

impl NoopRenderDelegate {
    /// Supports every built-in type.
    pub fn new() -> NoopRenderDelegate {
        let (sprims, bprims) = state_types();
        NoopRenderDelegate {
            rprims: rprim_types().to_vec(),
            sprims,
            bprims,
        }
    }

    /// Supports exactly these types.
    pub fn with_types(
        rprims: Vec<Token>,
        sprims: Vec<Token>,
        bprims: Vec<Token>,
    ) -> NoopRenderDelegate {
        NoopRenderDelegate {
            rprims,
            sprims,
            bprims,
        }
    }
}

impl RenderDelegate for NoopRenderDelegate {
    fn supported_rprim_types(&self) -> Vec<Token> {
        self.rprims.clone()
    }
    fn supported_sprim_types(&self) -> Vec<Token> {
        self.sprims.clone()
    }
    fn supported_bprim_types(&self) -> Vec<Token> {
        self.bprims.clone()
    }
    fn create_rprim(&self, _ty: Token, _id: &Path) -> Box<dyn Rprim> {
        Box::new(IgnoredPrim)
    }
}

/// One recorded sync.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecordedSync {
    /// The prim.
    pub id: Path,
    /// Its class (sprims include instancers).
    pub class: PrimClass,
    /// The bits it was synced with.
    pub bits: u32,
}

/// Supports every built-in type and records each sync, in order; keeps nothing else.
#[derive(Clone, Default)]
pub struct RecordingRenderDelegate {
    syncs: Arc<Mutex<Vec<RecordedSync>>>,
}

impl RecordingRenderDelegate {
    /// A delegate with an empty record.
    pub fn new() -> RecordingRenderDelegate {
        RecordingRenderDelegate::default()
    }

    /// The syncs so far, emptying the record.
    pub fn take_syncs(&self) -> Vec<RecordedSync> {
        std::mem::take(&mut *lock(&self.syncs))
    }
}

struct Recorder {
    syncs: Arc<Mutex<Vec<RecordedSync>>>,
}

impl Recorder {
    fn push(&self, id: &Path, class: PrimClass, bits: u32) {
        lock(&self.syncs).push(RecordedSync {
            id: id.clone(),
            class,
            bits,
        });
    }
}

impl Rprim for Recorder {
    fn sync(&mut self, _: &dyn SceneDelegate, id: &Path, bits: &mut RprimDirtyBits) {
        self.push(id, PrimClass::Rprim, bits.bits());
    }
}

impl Sprim for Recorder {
    fn sync(&mut self, _: &dyn SceneDelegate, id: &Path, bits: &mut SprimDirtyBits) {
        self.push(id, PrimClass::Sprim, bits.bits());
    }
}

impl Bprim for Recorder {
    fn sync(&mut self, _: &dyn SceneDelegate, id: &Path, bits: &mut BprimDirtyBits) {
        self.push(id, PrimClass::Bprim, bits.bits());
    }
}

impl RenderDelegate for RecordingRenderDelegate {
    fn supported_rprim_types(&self) -> Vec<Token> {
        rprim_types().to_vec()
    }
    fn supported_sprim_types(&self) -> Vec<Token> {
        state_types().0
    }
    fn supported_bprim_types(&self) -> Vec<Token> {
        state_types().1
    }
    fn create_rprim(&self, _ty: Token, _id: &Path) -> Box<dyn Rprim> {
        Box::new(Recorder {
            syncs: self.syncs.clone(),
        })
    }
    fn create_sprim(&self, _ty: Token, _id: &Path) -> Box<dyn Sprim> {
        Box::new(Recorder {
            syncs: self.syncs.clone(),
        })
    }
    fn create_bprim(&self, _ty: Token, _id: &Path) -> Box<dyn Bprim> {
        Box::new(Recorder {
            syncs: self.syncs.clone(),
        })
    }
}
