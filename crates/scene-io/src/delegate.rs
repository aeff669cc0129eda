//! The legacy way in: a [`SceneFileDelegate`] answers the `SceneDelegate` pull API from a
//! [`Scene`] at a current time, as a legacy application's delegate over a USD stage does:
//! transforms are world transforms (composed up the hierarchy by USD's rules), visibility and
//! purpose are resolved, `material_id` is the bound material (all purposes); topology, primvars
//! (flattened by `get`, raw with their indices by `indexed_primvar`), camera and light
//! parameters and material networks come from the store as loaded. The prims it
//! serves are the ones Hydra draws or uses ([`SceneFileDelegate::prims`]); grouping prims
//! (Xform, Scope) are not prims of a legacy render index. Moving the time
//! ([`SceneFileDelegate::set_time`]) returns the prims to mark dirty and their bits.

use glam::{DMat4, DVec3};
use hydra_core::legacy::{
    CameraDirtyBits, DirtyBitsTranslator, LightDirtyBits, MaterialNetwork, MeshTopology, PrimClass,
    PrimvarDescriptor, RprimDirtyBits, SceneDelegate,
};
use hydra_core::path::Path;
use hydra_core::sync::{Arc, RwLock, read, write};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;

use crate::scene::{Local, Sampled, Scene, ScenePrim, StoredPrimvar};

/// A legacy delegate over a scene; see the module docs.
pub struct SceneFileDelegate {
    scene: Arc<Scene>,
    time: RwLock<f64>,
}

impl SceneFileDelegate {
    /// Answers for `scene` at `time`.
    pub fn new(scene: Arc<Scene>, time: f64) -> Arc<SceneFileDelegate> {
        Arc::new(SceneFileDelegate {
            scene,
            time: RwLock::new(time),
        })
    }

    /// The prims to insert into a legacy render index: class, type, id.
    pub fn prims(&self) -> Vec<(PrimClass, Token, Path)> {
        self.scene
            .prims()
            .iter()
            .filter(|prim| !prim.ty.is_empty())
            .map(|prim| (class_of(prim.ty), prim.ty, prim.path.clone()))
            .collect()
    }

    /// Moves to `time`; returns, for each served prim whose world transform or visibility
    /// may change with time (its own or an ancestor's samples), the bits to mark dirty.
    pub fn set_time(&self, time: f64) -> Vec<(PrimClass, Path, u32)> {
        *write(&self.time) = time;
        // Parents come first in the store, so one pass carries an ancestor's samples down.
        let prims = self.scene.prims();
        let mut varying: Vec<(bool, bool)> = Vec::with_capacity(prims.len());
        let mut marks = Vec::new();
        for prim in prims {
            let (above_xform, above_visibility) =
                prim.parent.map_or((false, false), |p| varying[p]);
            let xform = above_xform || prim.local.as_ref().is_some_and(Local::is_varying);
            let visibility =
                above_visibility || prim.visibility.as_ref().is_some_and(Sampled::is_varying);
            varying.push((xform, visibility));
            if prim.ty.is_empty() {
                continue;
            }
            let class = class_of(prim.ty);
            let bits = match class {
                PrimClass::Rprim => {
                    let mut bits = RprimDirtyBits::empty();
                    if xform {
                        bits |= RprimDirtyBits::TRANSFORM;
                    }
                    if visibility {
                        bits |= RprimDirtyBits::VISIBILITY;
                    }
                    bits.bits()
                }
                _ => {
                    // Camera and light transforms share bit 0.
                    let transform =
                        CameraDirtyBits::TRANSFORM.bits() | LightDirtyBits::TRANSFORM.bits();
                    if xform { transform } else { 0 }
                }
            };
            if bits != 0 {
                marks.push((class, prim.path.clone(), bits));
            }
        }
        marks
    }

    fn now(&self) -> f64 {
        *read(&self.time)
    }

    fn prim(&self, id: &Path) -> Option<&ScenePrim> {
        self.scene.index_of(id).map(|i| &self.scene.prims()[i])
    }

    fn param(&self, id: &Path, name: Token) -> Value {
        self.prim(id)
            .and_then(|prim| prim.param(name))
            .cloned()
            .unwrap_or_default()
    }
}

/// How a legacy render index holds a prim of Hydra type `ty`: as its built-in class, and as
/// an rprim when the type is not built in (the translator marks all its bits).
fn class_of(ty: Token) -> PrimClass {
    DirtyBitsTranslator::built_in_class_of(ty).unwrap_or(PrimClass::Rprim)
}

impl SceneDelegate for SceneFileDelegate {
    fn transform(&self, id: &Path) -> DMat4 {
        self.scene
            .index_of(id)
            .and_then(|i| self.scene.world(i, self.now()))
            .unwrap_or(DMat4::IDENTITY)
    }

    fn sample_transform(&self, id: &Path) -> Vec<(f32, DMat4)> {
        let Some(index) = self.scene.index_of(id) else {
            return vec![(0.0, DMat4::IDENTITY)];
        };
        let now = self.now();
        // Every time a sample of the prim or an ancestor stands at, as a shutter offset.
        let mut times: Vec<f64> = vec![now];
        let mut at = Some(index);
        while let Some(i) = at {
            let prim = &self.scene.prims()[i];
            if let Some(local) = &prim.local {
                times.extend(local.times());
            }
            at = prim.parent;
        }
        let mut samples: Vec<(f32, DMat4)> = times
            .into_iter()
            .map(|time| {
                let world = self.scene.world(index, time).unwrap_or(DMat4::IDENTITY);
                ((time - now) as f32, world)
            })
            .collect();
        samples.sort_by(|a, b| a.0.total_cmp(&b.0));
        samples.dedup_by(|a, b| a.0 == b.0);
        samples
    }

    fn visible(&self, id: &Path) -> bool {
        self.scene
            .index_of(id)
            .is_none_or(|i| self.scene.visible(i, self.now()))
    }

    fn render_tag(&self, id: &Path) -> Token {
        self.scene
            .index_of(id)
            .and_then(|i| self.scene.purpose(i))
            .unwrap_or(tokens().geometry)
    }

    fn material_id(&self, id: &Path) -> Option<Path> {
        let index = self.scene.index_of(id)?;
        self.scene.bound_material(index, Token::empty())
    }

    fn mesh_topology(&self, id: &Path) -> MeshTopology {
        self.prim(id)
            .and_then(|prim| prim.mesh.as_ref())
            .map(|mesh| MeshTopology {
                scheme: mesh.subdivision_scheme,
                orientation: mesh.orientation,
                face_vertex_counts: mesh.face_vertex_counts.clone(),
                face_vertex_indices: mesh.face_vertex_indices.clone(),
                ..MeshTopology::default()
            })
            .unwrap_or_default()
    }

    fn double_sided(&self, id: &Path) -> bool {
        self.prim(id)
            .and_then(|prim| prim.mesh.as_ref())
            .is_some_and(|mesh| mesh.double_sided)
    }

    fn extent(&self, id: &Path) -> Option<(DVec3, DVec3)> {
        self.prim(id)?.extent
    }

    fn get(&self, id: &Path, key: Token) -> Value {
        let Some(prim) = self.prim(id) else {
            return Value::Empty;
        };
        if key == tokens().points
            && let Some(mesh) = &prim.mesh
        {
            return Value::Vec3fArray(mesh.points.clone());
        }
        prim.primvar(key)
            .and_then(StoredPrimvar::flattened)
            .unwrap_or_default()
    }

    fn indexed_primvar(&self, id: &Path, key: Token) -> Option<(Value, Arc<[i32]>)> {
        let primvar = self.prim(id)?.primvar(key)?;
        Some((primvar.value.clone(), primvar.indices.clone()?))
    }

    fn primvar_descriptors(&self, id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        let Some(prim) = self.prim(id) else {
            return Vec::new();
        };
        let mut descriptors = Vec::new();
        if interpolation == tokens().vertex && prim.mesh.is_some() {
            descriptors.push(PrimvarDescriptor::points());
        }
        descriptors.extend(
            prim.primvars
                .iter()
                .filter(|primvar| primvar.interpolation == interpolation)
                .map(|primvar| PrimvarDescriptor {
                    name: primvar.name,
                    interpolation: primvar.interpolation,
                    role: primvar.role,
                    indexed: primvar.indices.is_some(),
                }),
        );
        descriptors
    }

    fn camera_param(&self, id: &Path, name: Token) -> Value {
        self.param(id, name)
    }

    fn light_param(&self, id: &Path, name: Token) -> Value {
        self.param(id, name)
    }

    fn material_resource(&self, id: &Path) -> Option<MaterialNetwork> {
        self.prim(id)?.network.clone()
    }
}
