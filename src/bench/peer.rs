//! The C++ peer's `pull` render delegate: each mesh keeps its topology, points and transform,
//! pulled when their bits are dirty, and nothing else, so that the bench pulls per prim what
//! the peer pulls (the reference render delegate pulls more: visibility, render tag,
//! material, display colour, sidedness). [`PullRenderDelegate::asking_descriptors`] also asks
//! each mesh's primvar descriptors before its points: the calls an emulation must make of its
//! legacy delegate to serve a primvar at all, so that the direct way with it is the emulated
//! way's floor.

use std::collections::BTreeMap;
use std::hint::black_box;

use glam::DMat4;
use hydra_core::legacy::scene_delegate::interpolations;
use hydra_core::legacy::{MeshTopology, RprimDirtyBits, SceneDelegate};
use hydra_core::path::Path;
use hydra_core::sync::{Arc, Mutex, lock};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;
use hydra_legacy_backend::{RenderDelegate, Rprim};

/// What one mesh keeps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pulled {
    /// Its topology.
    pub topology: MeshTopology,
    /// Its points.
    pub points: Value,
    /// Its world transform.
    pub transform: DMat4,
}

/// Each mesh's own state, registered by id: a sync touches only its own.
type Registered = Vec<(Path, Arc<Mutex<Pulled>>)>;

/// The peer's render delegate; see the module docs.
#[derive(Clone, Default)]
pub struct PullRenderDelegate {
    prims: Arc<Mutex<Registered>>,
    asks_descriptors: bool,
}

impl PullRenderDelegate {
    /// A delegate holding nothing yet.
    pub fn new() -> PullRenderDelegate {
        PullRenderDelegate::default()
    }

    /// A delegate that, before a mesh's points, asks its primvar descriptors of every
    /// interpolation (and drops them): see the module docs.
    pub fn asking_descriptors() -> PullRenderDelegate {
        PullRenderDelegate {
            asks_descriptors: true,
            ..PullRenderDelegate::default()
        }
    }

    /// What every mesh holds now, by id.
    pub fn snapshot(&self) -> BTreeMap<Path, Pulled> {
        lock(&self.prims)
            .iter()
            .map(|(id, state)| (id.clone(), lock(state).clone()))
            .collect()
    }
}

struct Mesh {
    state: Arc<Mutex<Pulled>>,
    asks_descriptors: bool,
}

impl Rprim for Mesh {
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut RprimDirtyBits) {
        let mut state = lock(&self.state);
        if bits.intersects(RprimDirtyBits::TOPOLOGY) {
            state.topology = delegate.mesh_topology(id);
        }
        if bits.intersects(RprimDirtyBits::POINTS) {
            if self.asks_descriptors {
                for interpolation in interpolations() {
                    black_box(delegate.primvar_descriptors(id, interpolation));
                }
            }
            state.points = delegate.get(id, tokens().points);
        }
        if bits.intersects(RprimDirtyBits::TRANSFORM) {
            state.transform = delegate.transform(id);
        }
    }
}

impl RenderDelegate for PullRenderDelegate {
    fn supported_rprim_types(&self) -> Vec<Token> {
        vec![tokens().mesh]
    }

    fn create_rprim(&self, _ty: Token, id: &Path) -> Box<dyn Rprim> {
        let state = Arc::new(Mutex::new(Pulled::default()));
        lock(&self.prims).push((id.clone(), state.clone()));
        Box::new(Mesh {
            state,
            asks_descriptors: self.asks_descriptors,
        })
    }
}
