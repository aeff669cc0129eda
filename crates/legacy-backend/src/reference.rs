//! A reference render delegate that keeps what it is given, for tests and the command line.
//!
//! It supports every built-in rprim type, cameras, every light type, materials, instancers and
//! render buffers. Each sync pulls exactly what its bits name and stores it in a shared
//! [`ReferenceScene`] (a prim's entry goes when the prim is destroyed), and appends `(prim, bits)`
//! to the sync log, so a test can compare what a
//! renderer holds with a fresh full sync and see which prims were re-synced with which bits.

use std::collections::BTreeMap;

use glam::DMat4;
use hydra_core::legacy::translator::light_types;
use hydra_core::legacy::{
    CameraDirtyBits, LightDirtyBits, MaterialDirtyBits, RprimDirtyBits, SceneDelegate,
};
use hydra_core::path::Path;
use hydra_core::sync::{Arc, Mutex, lock};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;

use crate::render_delegate::{Bprim, RenderDelegate, Rprim, Sprim};

/// What the reference delegate holds for one rprim.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GeometryState {
    /// The prim type.
    pub ty: Token,
    /// Vertices per face (or per curve).
    pub counts: Vec<i32>,
    /// Face-vertex (or curve) indices.
    pub indices: Vec<i32>,
    /// The `points` primvar.
    pub points: Value,
    /// World transform.
    pub transform: DMat4,
    /// Visibility.
    pub visible: bool,
    /// Render tag.
    pub render_tag: Token,
    /// Bound material.
    pub material: Option<Path>,
}

/// What the reference delegate holds for one sprim.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateState {
    /// The prim type.
    pub ty: Token,
    /// World transform (cameras, lights).
    pub transform: DMat4,
    /// The main parameter: focal length for cameras, intensity for lights, terminal count for
    /// materials.
    pub parameter: Value,
}

/// Everything the reference delegate holds, plus the sync log.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReferenceScene {
    /// Rprims by id.
    pub geometry: BTreeMap<Path, GeometryState>,
    /// Sprims by id.
    pub states: BTreeMap<Path, StateState>,
    /// `(prim, bits)` of every sync, in order.
    pub log: Vec<(Path, u32)>,
}

/// The reference render delegate; see the module docs.
#[derive(Clone, Default)]
pub struct ReferenceRenderDelegate {
    scene: Arc<Mutex<ReferenceScene>>,
}

impl ReferenceRenderDelegate {
    /// A delegate holding nothing yet.
    pub fn new() -> ReferenceRenderDelegate {
        ReferenceRenderDelegate::default()
    }

    /// A copy of what it holds now.
    pub fn snapshot(&self) -> ReferenceScene {
        lock(&self.scene).clone()
    }

    /// Takes the sync log, leaving it empty.
    pub fn take_log(&self) -> Vec<(Path, u32)> {
        std::mem::take(&mut lock(&self.scene).log)
    }
}

struct Geometry {
    ty: Token,
    id: Path,
    scene: Arc<Mutex<ReferenceScene>>,
}

impl Drop for Geometry {
    fn drop(&mut self) {
        lock(&self.scene).geometry.remove(&self.id);
    }
}

impl Rprim for Geometry {
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut RprimDirtyBits) {
        use RprimDirtyBits as B;
        let t = tokens();
        let mut state = lock(&self.scene)
            .geometry
            .get(id)
            .cloned()
            .unwrap_or_else(|| GeometryState {
                ty: self.ty,
                visible: true,
                ..Default::default()
            });
        if bits.intersects(B::TOPOLOGY) {
            if self.ty == t.basis_curves {
                let topology = delegate.basis_curves_topology(id);
                state.counts = topology.curve_vertex_counts.to_vec();
                state.indices = topology.curve_indices.to_vec();
            } else {
                let topology = delegate.mesh_topology(id);
                state.counts = topology.face_vertex_counts.to_vec();
                state.indices = topology.face_vertex_indices.to_vec();
            }
        }
        if bits.intersects(B::POINTS | B::PRIMVAR) {
            state.points = delegate.get(id, t.points);
        }
        if bits.intersects(B::TRANSFORM) {
            state.transform = delegate.transform(id);
        }
        if bits.intersects(B::VISIBILITY) {
            state.visible = delegate.visible(id);
        }
        if bits.intersects(B::RENDER_TAG) {
            state.render_tag = delegate.render_tag(id);
        }
        if bits.intersects(B::MATERIAL_ID) {
            state.material = delegate.material_id(id);
        }
        let mut scene = lock(&self.scene);
        scene.geometry.insert(id.clone(), state);
        scene.log.push((id.clone(), bits.bits()));
    }
}

struct State {
    ty: Token,
    id: Path,
    scene: Arc<Mutex<ReferenceScene>>,
}

impl Drop for State {
    fn drop(&mut self) {
        lock(&self.scene).states.remove(&self.id);
    }
}

impl Sprim for State {
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut u32) {
        let t = tokens();
        let mut state = lock(&self.scene)
            .states
            .get(id)
            .cloned()
            .unwrap_or_else(|| StateState {
                ty: self.ty,
                ..Default::default()
            });
        if self.ty == t.camera {
            if *bits & CameraDirtyBits::TRANSFORM.bits() != 0 {
                state.transform = delegate.transform(id);
            }
            if *bits & CameraDirtyBits::PARAMS.bits() != 0 {
                state.parameter = delegate.camera_param(id, t.focal_length);
            }
        } else if light_types().contains(&self.ty) {
            if *bits & LightDirtyBits::TRANSFORM.bits() != 0 {
                state.transform = delegate.transform(id);
            }
            if *bits & LightDirtyBits::PARAMS.bits() != 0 {
                state.parameter = delegate.light_param(id, t.intensity);
            }
        } else if self.ty == t.material && *bits & MaterialDirtyBits::RESOURCE.bits() != 0 {
            let terminals = delegate
                .material_resource(id)
                .map_or(0, |network| network.terminals.len());
            state.parameter = Value::Int64(terminals as i64);
        }
        let mut scene = lock(&self.scene);
        scene.states.insert(id.clone(), state);
        scene.log.push((id.clone(), *bits));
    }
}

struct Buffer {
    scene: Arc<Mutex<ReferenceScene>>,
}

impl Bprim for Buffer {
    fn sync(&mut self, _delegate: &dyn SceneDelegate, id: &Path, bits: &mut u32) {
        lock(&self.scene).log.push((id.clone(), *bits));
    }
}

impl RenderDelegate for ReferenceRenderDelegate {
    fn supported_rprim_types(&self) -> Vec<Token> {
        let t = tokens();
        vec![
            t.mesh,
            t.basis_curves,
            t.points,
            t.volume,
            t.cube,
            t.sphere,
            t.cylinder,
            t.cone,
            t.capsule,
        ]
    }

    fn supported_sprim_types(&self) -> Vec<Token> {
        let t = tokens();
        let mut types = vec![t.camera, t.material, t.coord_sys, t.instancer];
        types.extend(light_types());
        types
    }

    fn supported_bprim_types(&self) -> Vec<Token> {
        vec![tokens().render_buffer, tokens().render_settings]
    }

    fn create_rprim(&self, ty: Token, id: &Path) -> Box<dyn Rprim> {
        Box::new(Geometry {
            ty,
            id: id.clone(),
            scene: self.scene.clone(),
        })
    }

    fn create_sprim(&self, ty: Token, id: &Path) -> Box<dyn Sprim> {
        Box::new(State {
            ty,
            id: id.clone(),
            scene: self.scene.clone(),
        })
    }

    fn create_bprim(&self, _ty: Token, _id: &Path) -> Box<dyn Bprim> {
        Box::new(Buffer {
            scene: self.scene.clone(),
        })
    }
}
