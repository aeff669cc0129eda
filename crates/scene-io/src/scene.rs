//! The scene store: everything a scene file says that the pipeline uses, extracted once into
//! plain data that is `Send + Sync` (a file reader's own stage need not be), prims in
//! pre-order. Only what the scene has is stored.

use glam::{DMat4, DVec3, Vec3};
use hydra_core::legacy::MaterialNetwork;
use hydra_core::path::Path;
use hydra_core::path_table::PathMap;
use hydra_core::sync::Arc;
use hydra_core::token::Token;
use hydra_core::value::Value;

use crate::xform_ops::{Op, OpKind, OpValue, Precision, local_matrix, sample, to_glam};

/// A value that is constant or sampled at absolute times (sorted).
#[derive(Clone, Debug, PartialEq)]
pub enum Sampled<T> {
    /// The same at every time.
    Constant(T),
    /// Samples at absolute times, sorted by time; between samples the lower one holds (the
    /// store keeps values, not the rules that made them).
    Samples(Vec<(f64, T)>),
}

impl<T: Clone> Sampled<T> {
    /// The value at absolute `time`: the sample at or before it (the first before the first).
    pub fn at(&self, time: f64) -> Option<T> {
        match self {
            Sampled::Constant(value) => Some(value.clone()),
            Sampled::Samples(samples) => {
                let after = samples.partition_point(|(t, _)| *t <= time);
                samples
                    .get(after.saturating_sub(1))
                    .map(|(_, value)| value.clone())
            }
        }
    }

    /// True if the value can change with time.
    pub fn is_varying(&self) -> bool {
        matches!(self, Sampled::Samples(samples) if samples.len() > 1)
    }

    /// The sample times (none for a constant).
    pub fn times(&self) -> Vec<f64> {
        match self {
            Sampled::Constant(_) => Vec::new(),
            Sampled::Samples(samples) => samples.iter().map(|(t, _)| *t).collect(),
        }
    }
}

/// A prim's local transform: matrices (as a flat scene stores USD's results), or the xformOps
/// themselves (as a USD file authors them), evaluated at a time by USD's rules.
#[derive(Clone, Debug, PartialEq)]
pub enum Local {
    /// Local matrices.
    Matrix(Sampled<DMat4>),
    /// The ops, in `xformOpOrder`.
    Ops(Vec<StoredOp>),
}

/// One authored xformOp.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredOp {
    /// The attribute (`xformOp:translate:pivot`), without `!invert!`.
    pub attribute: Arc<str>,
    /// The op's kind.
    pub kind: OpKind,
    /// `!invert!`.
    pub inverse: bool,
    /// The precision it is authored in.
    pub precision: Precision,
    /// Its value, constant or time-sampled.
    pub value: Sampled<OpValue>,
}

impl Local {
    /// The local matrix at absolute `time` (`None` if a sampled op has no sample).
    pub fn at(&self, time: f64) -> Option<DMat4> {
        match self {
            Local::Matrix(matrices) => matrices.at(time),
            Local::Ops(ops) => Some(to_glam(&local_matrix(&Local::ops_at(ops, time)?).0)),
        }
    }

    fn ops_at(ops: &[StoredOp], time: f64) -> Option<Vec<Op>> {
        ops.iter()
            .map(|op| {
                let value = match &op.value {
                    Sampled::Constant(value) => *value,
                    Sampled::Samples(samples) => sample(samples, op.precision, time)?,
                };
                Some(Op {
                    attribute: op.attribute.clone(),
                    kind: op.kind,
                    inverse: op.inverse,
                    value,
                })
            })
            .collect()
    }

    /// Why the ops cannot be applied as authored at `time`, if they cannot.
    pub fn warnings(&self, time: f64) -> Vec<String> {
        match self {
            Local::Matrix(_) => Vec::new(),
            Local::Ops(ops) => Local::ops_at(ops, time)
                .map(|ops| local_matrix(&ops).1)
                .unwrap_or_default(),
        }
    }

    /// True if the local matrix can change with time.
    pub fn is_varying(&self) -> bool {
        match self {
            Local::Matrix(matrices) => matrices.is_varying(),
            Local::Ops(ops) => ops.iter().any(|op| op.value.is_varying()),
        }
    }

    /// The times a sample stands at.
    pub fn times(&self) -> Vec<f64> {
        match self {
            Local::Matrix(matrices) => matrices.times(),
            Local::Ops(ops) => {
                let mut times: Vec<f64> = ops.iter().flat_map(|op| op.value.times()).collect();
                times.sort_by(f64::total_cmp);
                times.dedup();
                times
            }
        }
    }
}

/// A material binding as authored on a prim (or resolved onto it from a collection).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Binding {
    /// `""` (all purposes), `preview` or `full`.
    pub purpose: Token,
    /// The material's path.
    pub target: Path,
    /// `bindMaterialAs = strongerThanDescendants`.
    pub stronger_than_descendants: bool,
}

/// A mesh's geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshData {
    /// Points.
    pub points: Arc<[Vec3]>,
    /// Vertices per face.
    pub face_vertex_counts: Arc<[i32]>,
    /// Point index per face vertex.
    pub face_vertex_indices: Arc<[i32]>,
    /// `rightHanded` or `leftHanded`: which winding faces front.
    pub orientation: Token,
    /// `catmullClark` (USD's fallback), `loop`, `bilinear` or `none`.
    pub subdivision_scheme: Token,
    /// True if both sides of a face are drawn.
    pub double_sided: bool,
}

/// A primvar as authored (other than a mesh's points, which [`MeshData`] holds).
#[derive(Clone, Debug, PartialEq)]
pub struct StoredPrimvar {
    /// Its name without the `primvars:` namespace (`displayColor`, `st`, `normals`).
    pub name: Token,
    /// `constant`, `uniform`, `varying`, `vertex` or `faceVarying`.
    pub interpolation: Token,
    /// `color`, `normal`, `point`, `vector`, `textureCoordinate` or empty.
    pub role: Token,
    /// The value; for an indexed primvar, the values the indices pick from.
    pub value: Value,
    /// The indices of an indexed primvar.
    pub indices: Option<Arc<[i32]>>,
}

impl StoredPrimvar {
    /// The value with its indices applied (an index out of range gives `None`).
    pub fn flattened(&self) -> Option<Value> {
        match &self.indices {
            None => Some(self.value.clone()),
            Some(indices) => self.value.gather(indices).ok(),
        }
    }
}

/// One prim of the store.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenePrim {
    /// Its path.
    pub path: Path,
    /// The Hydra prim type (`mesh`, `material`, `camera`, ...; empty for Xform, Scope and
    /// typeless prims, which Hydra does not draw).
    pub ty: Token,
    /// The type as the file names it (`Xform`, `Mesh`, ...).
    pub file_type: String,
    /// Index of the parent prim in the store (`None`: a child of the pseudo-root).
    pub parent: Option<usize>,
    /// Its local transform, for xformable prims.
    pub local: Option<Local>,
    /// `!resetXformStack!`.
    pub reset_xform_stack: bool,
    /// The authored visibility (`true`: inherited, `false`: invisible).
    pub visibility: Option<Sampled<bool>>,
    /// The authored purpose (`geometry` for USD's `default`).
    pub purpose: Option<Token>,
    /// Material bindings, direct and resolved from collections.
    pub bindings: Vec<Binding>,
    /// Mesh data, for meshes.
    pub mesh: Option<MeshData>,
    /// The authored local bounding box (`extent`), min and max.
    pub extent: Option<(DVec3, DVec3)>,
    /// Primvars other than points, sorted by name.
    pub primvars: Vec<StoredPrimvar>,
    /// Camera or light parameters by their Hydra names (`focalLength`, `intensity`), with
    /// USD's fallbacks for the ones not authored.
    pub params: Vec<(Token, Value)>,
    /// A material's network (universal render context), shaders keyed by prim path.
    pub network: Option<MaterialNetwork>,
}

impl ScenePrim {
    /// A prim of type `file_type` at `path` with nothing authored.
    pub fn new(path: Path, file_type: &str, parent: Option<usize>) -> ScenePrim {
        ScenePrim {
            path,
            ty: crate::flat_json::hydra_type(file_type),
            file_type: file_type.to_owned(),
            parent,
            local: None,
            reset_xform_stack: false,
            visibility: None,
            purpose: None,
            bindings: Vec::new(),
            mesh: None,
            extent: None,
            primvars: Vec::new(),
            params: Vec::new(),
            network: None,
        }
    }

    /// The primvar called `name`.
    pub fn primvar(&self, name: Token) -> Option<&StoredPrimvar> {
        self.primvars.iter().find(|p| p.name == name)
    }

    /// The camera or light parameter called `name`.
    pub fn param(&self, name: Token) -> Option<&Value> {
        self.params.iter().find(|(n, _)| *n == name).map(|(_, v)| v)
    }
}

/// Something a load noticed and went on past: a value USD would reject, a feature not
/// modelled. Always carries the prim it concerns.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    /// The prim.
    pub path: Path,
    /// What was noticed.
    pub message: String,
}

/// A loaded scene: prims in pre-order and what the load warned about.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    prims: Vec<ScenePrim>,
    by_path: PathMap<usize>,
    /// The warnings, in prim order.
    pub warnings: Vec<Warning>,
}

impl Scene {
    /// A scene of `prims` (parents before children, each parent index pointing back).
    pub fn new(prims: Vec<ScenePrim>, warnings: Vec<Warning>) -> Scene {
        let by_path = prims
            .iter()
            .enumerate()
            .map(|(i, prim)| (prim.path.clone(), i))
            .collect();
        Scene {
            prims,
            by_path,
            warnings,
        }
    }

    /// The prims, parents first.
    pub fn prims(&self) -> &[ScenePrim] {
        &self.prims
    }

    /// The index of the prim at `path`.
    pub fn index_of(&self, path: &Path) -> Option<usize> {
        self.by_path.get(path).copied()
    }

    /// The world matrix of prim `index` at absolute `time`, by USD's rules: a prim that is not
    /// xformable takes its parent's world; `!resetXformStack!` uses the local matrix alone; a
    /// prim with no xformable ancestor keeps its local matrix unmultiplied; otherwise
    /// `parent * local` (glam order; USD's `local * parent`). `None` when nothing up the chain
    /// has a matrix. Walks up in a loop.
    pub fn world(&self, index: usize, time: f64) -> Option<DMat4> {
        let mut chain = Vec::new();
        let mut at = Some(index);
        while let Some(i) = at {
            let prim = &self.prims[i];
            chain.push(i);
            if prim.reset_xform_stack && prim.local.is_some() {
                break;
            }
            at = prim.parent;
        }
        chain.into_iter().rev().fold(None, |world, i| {
            let prim = &self.prims[i];
            let Some(local) = prim.local.as_ref().and_then(|l| l.at(time)) else {
                return world;
            };
            match world {
                Some(parent) if !prim.reset_xform_stack => Some(parent * local),
                _ => Some(local),
            }
        })
    }

    /// True if prim `index` is visible at `time`: invisible if it or an ancestor says so.
    pub fn visible(&self, index: usize, time: f64) -> bool {
        let mut at = Some(index);
        while let Some(i) = at {
            let prim = &self.prims[i];
            if prim.visibility.as_ref().and_then(|v| v.at(time)) == Some(false) {
                return false;
            }
            at = prim.parent;
        }
        true
    }

    /// The purpose of prim `index`: its own, else the nearest ancestor's, else `geometry`.
    pub fn purpose(&self, index: usize) -> Option<Token> {
        let mut at = Some(index);
        while let Some(i) = at {
            if let Some(purpose) = self.prims[i].purpose {
                return Some(purpose);
            }
            at = self.prims[i].parent;
        }
        None
    }

    /// The material bound to prim `index` for `purpose` (`""`, `preview`, `full`), by USD's
    /// rules: per purpose, the nearest binding up the hierarchy unless an ancestor's is
    /// `strongerThanDescendants` (the topmost such wins); a purpose without a binding falls
    /// back to the all-purpose one; a target that is not a material of the scene binds nothing.
    pub fn bound_material(&self, index: usize, purpose: Token) -> Option<Path> {
        let resolve = |wanted: Token| -> Option<&Binding> {
            let mut found: Option<&Binding> = None;
            let mut at = Some(index);
            while let Some(i) = at {
                if let Some(binding) = self.prims[i].bindings.iter().find(|b| b.purpose == wanted)
                    && (found.is_none() || binding.stronger_than_descendants)
                {
                    found = Some(binding);
                }
                at = self.prims[i].parent;
            }
            found
        };
        let binding = resolve(purpose).or_else(|| {
            (!purpose.is_empty())
                .then(|| resolve(Token::empty()))
                .flatten()
        })?;
        let is_material = self
            .index_of(&binding.target)
            .is_some_and(|i| self.prims[i].file_type == "Material");
        is_material.then(|| binding.target.clone())
    }
}
