//! A reference render delegate that keeps what it is given, for tests and the command line.
//!
//! It supports every built-in rprim type, cameras, every light type, materials, instancers and
//! render buffers. Each sync pulls exactly what its bits name and stores it in a shared
//! [`ReferenceScene`] (a prim's entry goes when the prim is destroyed), and appends `(prim, bits)`
//! to the sync log, so a test can compare what a
//! renderer holds with a fresh full sync and see which prims were re-synced with which bits.

use std::collections::BTreeMap;

use glam::DMat4;
use hydra_core::filters::implicit_surface::ImplicitSurfaceSceneIndex;
use hydra_core::filters::registry::{InsertionPosition, SceneIndexRegistry};
use hydra_core::legacy::scene_delegate::interpolations;
use hydra_core::legacy::translator::{light_types, rprim_types};
use hydra_core::legacy::{
    BprimDirtyBits, CameraDirtyBits, LightDirtyBits, MaterialDirtyBits, MaterialNetwork,
    RprimDirtyBits, SceneDelegate, SprimDirtyBits,
};
use hydra_core::path::Path;
use hydra_core::path_table::PathMap;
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
    /// The `displayColor` primvar, flattened (empty when the prim has none).
    pub display_color: Value,
    /// Its interpolation (`constant`, `uniform`, `vertex`, `varying`, `faceVarying`).
    pub display_color_interpolation: Token,
    /// Whether back faces are drawn.
    pub double_sided: bool,
    /// Which winding faces front: `rightHanded` (counter-clockwise) or `leftHanded`.
    pub orientation: Token,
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
    /// A camera's vertical aperture (in the focal length's unit).
    pub vertical_aperture: Value,
    /// A material's network.
    pub network: Option<MaterialNetwork>,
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

/// Live state: each prim owns its state (a sync touches only its own), registered by id for
/// snapshots (hashed: a prim's registration must not cost more for a deep path; snapshots
/// sort); the log is shared.
#[derive(Default)]
struct Registry {
    geometry: Mutex<Table<GeometryState>>,
    states: Mutex<Table<StateState>>,
    log: Mutex<Vec<(Path, u32)>>,
}

/// The reference render delegate; see the module docs.
#[derive(Clone, Default)]
pub struct ReferenceRenderDelegate {
    registry: Arc<Registry>,
}

impl ReferenceRenderDelegate {
    /// The renderer name its filters are registered under.
    pub const RENDERER: &'static str = "reference";

    /// The filters it runs behind: the standard chain, with implicit surfaces tessellated to
    /// meshes first (phase -1, registered for [`RENDERER`](Self::RENDERER) only), since it draws
    /// meshes and not spheres.
    pub fn filter_registry() -> SceneIndexRegistry {
        let registry = SceneIndexRegistry::standard();
        registry.register(
            "implicitSurfaces",
            Some(Self::RENDERER),
            -1,
            InsertionPosition::AtEnd,
            Arc::new(|input| ImplicitSurfaceSceneIndex::new(input)),
        );
        registry
    }

    /// A delegate holding nothing yet.
    pub fn new() -> ReferenceRenderDelegate {
        ReferenceRenderDelegate::default()
    }

    /// A copy of what it holds now.
    pub fn snapshot(&self) -> ReferenceScene {
        let geometry = lock(&self.registry.geometry)
            .iter()
            .map(|(id, state)| (id.clone(), lock(state).clone()))
            .collect();
        let states = lock(&self.registry.states)
            .iter()
            .map(|(id, state)| (id.clone(), lock(state).clone()))
            .collect();
        ReferenceScene {
            geometry,
            states,
            log: lock(&self.registry.log).clone(),
        }
    }

    /// Takes the sync log, leaving it empty.
    pub fn take_log(&self) -> Vec<(Path, u32)> {
        std::mem::take(&mut *lock(&self.registry.log))
    }
}

/// The registered prims of one state type.
type Table<S> = PathMap<Arc<Mutex<S>>>;

/// How a prim's state type finds its table in the registry.
trait Kept: Sized + Send + 'static {
    fn table(registry: &Registry) -> &Mutex<Table<Self>>;
}

impl Kept for GeometryState {
    fn table(registry: &Registry) -> &Mutex<Table<Self>> {
        &registry.geometry
    }
}

impl Kept for StateState {
    fn table(registry: &Registry) -> &Mutex<Table<Self>> {
        &registry.states
    }
}

/// A prim of the reference delegate: its own state, registered by id while the prim lives.
struct Registered<S: Kept> {
    ty: Token,
    id: Path,
    state: Arc<Mutex<S>>,
    registry: Arc<Registry>,
}

impl<S: Kept> Registered<S> {
    fn new(registry: &Arc<Registry>, ty: Token, id: &Path, state: S) -> Registered<S> {
        let state = Arc::new(Mutex::new(state));
        lock(S::table(registry)).insert(id.clone(), state.clone());
        Registered {
            ty,
            id: id.clone(),
            state,
            registry: registry.clone(),
        }
    }
}

impl<S: Kept> Drop for Registered<S> {
    fn drop(&mut self) {
        // A prim of the same id created before this one dropped has replaced the entry.
        let mut table = lock(S::table(&self.registry));
        if table
            .get(&self.id)
            .is_some_and(|state| Arc::ptr_eq(state, &self.state))
        {
            table.remove(&self.id);
        }
    }
}

impl Rprim for Registered<GeometryState> {
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut RprimDirtyBits) {
        use RprimDirtyBits as B;
        let t = tokens();
        let mut state = lock(&self.state);
        state.ty = self.ty;
        if bits.intersects(B::TOPOLOGY) {
            if self.ty == t.basis_curves {
                let topology = delegate.basis_curves_topology(id);
                state.counts = topology.curve_vertex_counts.to_vec();
                state.indices = topology.curve_indices.to_vec();
            } else {
                let topology = delegate.mesh_topology(id);
                state.counts = topology.face_vertex_counts.to_vec();
                state.indices = topology.face_vertex_indices.to_vec();
                // The legacy API's empty orientation means right-handed.
                state.orientation = if topology.orientation.is_empty() {
                    t.right_handed
                } else {
                    topology.orientation
                };
            }
        }
        if bits.intersects(B::POINTS | B::PRIMVAR) {
            state.points = delegate.get(id, t.points);
        }
        if bits.intersects(B::PRIMVAR) {
            // As a legacy renderer finds a primvar: by its descriptor, per interpolation.
            let interpolation = interpolations().into_iter().find(|&i| {
                delegate
                    .primvar_descriptors(id, i)
                    .iter()
                    .any(|d| d.name == t.display_color)
            });
            state.display_color_interpolation = interpolation.unwrap_or_default();
            state.display_color = match interpolation {
                Some(_) => delegate.get(id, t.display_color),
                None => Value::Empty,
            };
        }
        if bits.intersects(B::DOUBLE_SIDED) {
            state.double_sided = delegate.double_sided(id);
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
        drop(state);
        lock(&self.registry.log).push((id.clone(), bits.bits()));
    }
}

impl Sprim for Registered<StateState> {
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut SprimDirtyBits) {
        let t = tokens();
        let mut state = lock(&self.state);
        state.ty = self.ty;
        if self.ty == t.camera {
            if bits.camera().intersects(CameraDirtyBits::TRANSFORM) {
                state.transform = delegate.transform(id);
            }
            if bits.camera().intersects(CameraDirtyBits::PARAMS) {
                state.parameter = delegate.camera_param(id, t.focal_length);
                state.vertical_aperture = delegate.camera_param(id, t.vertical_aperture);
            }
        } else if light_types().contains(&self.ty) {
            if bits.light().intersects(LightDirtyBits::TRANSFORM) {
                state.transform = delegate.transform(id);
            }
            if bits.light().intersects(LightDirtyBits::PARAMS) {
                state.parameter = delegate.light_param(id, t.intensity);
            }
        } else if self.ty == t.material && bits.material().intersects(MaterialDirtyBits::RESOURCE) {
            state.network = delegate.material_resource(id);
            let terminals = state.network.as_ref().map_or(0, |n| n.terminals.len());
            state.parameter = Value::Int64(terminals as i64);
        }
        drop(state);
        lock(&self.registry.log).push((id.clone(), bits.bits()));
    }
}

struct Buffer {
    registry: Arc<Registry>,
}

impl Bprim for Buffer {
    fn sync(&mut self, _delegate: &dyn SceneDelegate, id: &Path, bits: &mut BprimDirtyBits) {
        lock(&self.registry.log).push((id.clone(), bits.bits()));
    }
}

impl RenderDelegate for ReferenceRenderDelegate {
    fn supported_rprim_types(&self) -> Vec<Token> {
        rprim_types().to_vec()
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
        let state = GeometryState {
            ty,
            visible: true,
            ..GeometryState::default()
        };
        Box::new(Registered::new(&self.registry, ty, id, state))
    }

    fn create_sprim(&self, ty: Token, id: &Path) -> Box<dyn Sprim> {
        let state = StateState {
            ty,
            ..StateState::default()
        };
        Box::new(Registered::new(&self.registry, ty, id, state))
    }

    fn create_bprim(&self, _ty: Token, _id: &Path) -> Box<dyn Bprim> {
        Box::new(Buffer {
            registry: self.registry.clone(),
        })
    }
}
