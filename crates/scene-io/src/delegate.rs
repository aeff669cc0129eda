//! The legacy way in: a [`SceneFileDelegate`] answers the `SceneDelegate` pull API from a
//! [`Scene`] at a current time, as a legacy application's delegate over a USD stage does:
//! transforms are world transforms (composed up the hierarchy by USD's rules), visibility and
//! purpose are resolved, `material_id` is the bound material (all purposes). The prims it
//! serves are the ones Hydra draws or uses ([`SceneFileDelegate::prims`]); grouping prims
//! (Xform, Scope) are not prims of a legacy render index. Moving the time
//! ([`SceneFileDelegate::set_time`]) returns the prims to mark dirty and their bits.

use glam::DMat4;
use hydra_core::legacy::{
    CameraDirtyBits, DirtyBitsTranslator, LightDirtyBits, MeshTopology, PrimClass,
    PrimvarDescriptor, RprimDirtyBits, SceneDelegate,
};
use hydra_core::path::Path;
use hydra_core::sync::{Arc, RwLock, read, write};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;

use crate::scene::{Local, Sampled, Scene};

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
        let mesh = self
            .scene
            .index_of(id)
            .and_then(|i| self.scene.prims()[i].mesh.clone());
        mesh.map(|mesh| MeshTopology {
            face_vertex_counts: mesh.face_vertex_counts,
            face_vertex_indices: mesh.face_vertex_indices,
            ..MeshTopology::default()
        })
        .unwrap_or_default()
    }

    fn get(&self, id: &Path, key: Token) -> Value {
        if key != tokens().points {
            return Value::Empty;
        }
        self.scene
            .index_of(id)
            .and_then(|i| self.scene.prims()[i].mesh.as_ref())
            .map_or(Value::Empty, |mesh| Value::Vec3fArray(mesh.points.clone()))
    }

    fn primvar_descriptors(&self, id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        let t = tokens();
        let has_mesh = self
            .scene
            .index_of(id)
            .is_some_and(|i| self.scene.prims()[i].mesh.is_some());
        if interpolation != t.vertex || !has_mesh {
            return Vec::new();
        }
        vec![PrimvarDescriptor::points()]
    }
}
