//! One-allocation data sources for the small legacy containers: `xform`, `visibility`,
//! `purpose`, `mesh` and non-indexed primvars.
//!
//! Each is a container that is also the sampled data source of one of its value fields (it
//! hands out itself), so reading that field allocates nothing beyond the container: `matrix`,
//! `visibility`, `purpose`, `primvarValue`, and for the mesh `subdivisionScheme` (the `mesh`
//! container) and `orientation` (the `topology` container). Values are read from the delegate
//! on every call (not cached), except the mesh topology, fetched once per `mesh` container and
//! shared by all its fields.

use hydra_core::data_source::retained::RetainedSampled;
use hydra_core::data_source::{
    ContainerDataSource, ContainerHandle, DataSource, Names, SampleTimes, SampledDataSource,
    contributing_sample_times,
};
use hydra_core::legacy::{MeshTopology, PrimvarDescriptor};
use hydra_core::path::Path;
use hydra_core::sync::{Arc, LazyLock, OnceLock, Weak};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::{Value, ValueKind};

use super::legacy_prim::PrimHandle;
use super::sampled::nearest;

static TRUE: LazyLock<DataSource> = LazyLock::new(|| RetainedSampled::data_source(true));

/// Which single-value container a [`Leaf`] is.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum LeafKind {
    /// `xform`: `matrix` from `transform` / `sample_transform`, `resetXformStack` true.
    Xform,
    /// `visibility/visibility` from `visible`.
    Visibility,
    /// `purpose/purpose` from `render_tag`.
    Purpose,
}

/// A legacy container with one value field; see the module docs.
pub(crate) struct Leaf {
    kind: LeafKind,
    prim: PrimHandle,
    me: Weak<Leaf>,
}

impl Leaf {
    pub(crate) fn data_source(kind: LeafKind, prim: PrimHandle) -> DataSource {
        let leaf: Arc<Leaf> = Arc::new_cyclic(|me| Leaf {
            kind,
            prim,
            me: me.clone(),
        });
        DataSource::Container(leaf)
    }

    fn value_field(&self) -> Token {
        match self.kind {
            LeafKind::Xform => tokens().matrix,
            LeafKind::Visibility => tokens().visibility,
            LeafKind::Purpose => tokens().purpose,
        }
    }

    fn me(&self) -> Option<DataSource> {
        let me: Arc<Leaf> = self.me.upgrade()?;
        Some(DataSource::Sampled(me))
    }
}

impl ContainerDataSource for Leaf {
    fn names(&self) -> Names {
        let mut names = Names::new();
        names.push(self.value_field());
        if self.kind == LeafKind::Xform {
            names.push(tokens().reset_xform_stack);
        }
        names
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        if name == self.value_field() {
            self.me()
        } else if self.kind == LeafKind::Xform && name == tokens().reset_xform_stack {
            Some(TRUE.clone())
        } else {
            None
        }
    }
}

impl SampledDataSource for Leaf {
    fn value(&self, shutter_offset: f32) -> Value {
        let (delegate, id) = (self.prim.delegate(), self.prim.id());
        match self.kind {
            LeafKind::Xform if shutter_offset == 0.0 => Value::Matrix4d(delegate.transform(id)),
            LeafKind::Xform => {
                let samples = delegate.sample_transform(id);
                Value::Matrix4d(
                    nearest(&samples, shutter_offset).unwrap_or_else(|| delegate.transform(id)),
                )
            }
            LeafKind::Visibility => Value::Bool(delegate.visible(id)),
            LeafKind::Purpose => Value::Token(delegate.render_tag(id)),
        }
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(match self.kind {
            LeafKind::Xform => ValueKind::Matrix4d,
            LeafKind::Visibility => ValueKind::Bool,
            LeafKind::Purpose => ValueKind::Token,
        })
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        if self.kind != LeafKind::Xform {
            return None;
        }
        let times: Vec<f32> = self
            .prim
            .delegate()
            .sample_transform(self.prim.id())
            .into_iter()
            .map(|(t, _)| t)
            .collect();
        contributing_sample_times(&times, start, end)
    }
}

/// The `mesh` container (`topology`, `subdivisionScheme`, `doubleSided`), and the topology its
/// fields share: fetched once, when the first topology field (or the scheme) is read.
/// A topology array field holds the mesh and clones its array only when its value is read:
/// delegates commonly share one topology between many prims, so every clone or drop of an
/// array handle is a reference count that parallel syncs of different prims all write (a
/// field that held its own copy would count twice more per read).
pub(crate) struct Mesh {
    prim: PrimHandle,
    topology: OnceLock<MeshTopology>,
    me: Weak<Mesh>,
}

impl Mesh {
    pub(crate) fn data_source(prim: PrimHandle) -> DataSource {
        DataSource::Container(Arc::new_cyclic(|me| Mesh {
            prim,
            topology: OnceLock::new(),
            me: me.clone(),
        }))
    }

    fn topology(&self) -> &MeshTopology {
        self.topology
            .get_or_init(|| self.prim.delegate().mesh_topology(self.prim.id()))
    }
}

/// `mesh/topology`, and the sampled data source of its `orientation`.
struct TopologyContainer {
    mesh: Arc<Mesh>,
    me: Weak<TopologyContainer>,
}

/// `mesh/doubleSided`: `double_sided` on each read.
struct DoubleSided(PrimHandle);

impl ContainerDataSource for Mesh {
    fn names(&self) -> Names {
        let t = tokens();
        [t.topology, t.subdivision_scheme, t.double_sided]
            .into_iter()
            .collect()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let t = tokens();
        if name == t.topology {
            let mesh = self.me.upgrade()?;
            Some(DataSource::Container(Arc::new_cyclic(|me| {
                TopologyContainer {
                    mesh,
                    me: me.clone(),
                }
            })))
        } else if name == t.subdivision_scheme {
            let me: Arc<Mesh> = self.me.upgrade()?;
            Some(DataSource::Sampled(me))
        } else if name == t.double_sided {
            Some(DataSource::Sampled(Arc::new(DoubleSided(
                self.prim.clone(),
            ))))
        } else {
            None
        }
    }
}

impl ContainerDataSource for TopologyContainer {
    fn names(&self) -> Names {
        let t = tokens();
        [
            t.face_vertex_counts,
            t.face_vertex_indices,
            t.hole_indices,
            t.orientation,
        ]
        .into_iter()
        .collect()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let t = tokens();
        let ints = |pick: fn(&MeshTopology) -> &Arc<[i32]>| {
            Some(DataSource::Sampled(Arc::new(TopologyArray {
                mesh: self.mesh.clone(),
                pick,
            })))
        };
        match name {
            _ if name == t.face_vertex_counts => ints(|m| &m.face_vertex_counts),
            _ if name == t.face_vertex_indices => ints(|m| &m.face_vertex_indices),
            _ if name == t.hole_indices => ints(|m| &m.hole_indices),
            _ if name == t.orientation => {
                let me: Arc<TopologyContainer> = self.me.upgrade()?;
                Some(DataSource::Sampled(me))
            }
            _ => None,
        }
    }
}

/// `mesh/subdivisionScheme` (`none` when the delegate gives none).
impl SampledDataSource for Mesh {
    fn value(&self, _shutter_offset: f32) -> Value {
        let scheme = self.topology().scheme;
        Value::Token(if scheme.is_empty() {
            tokens().none
        } else {
            scheme
        })
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::Token)
    }

    fn sample_times(&self, _start: f32, _end: f32) -> Option<SampleTimes> {
        None
    }
}

/// `mesh/topology/orientation` (`rightHanded` when the delegate gives none).
impl SampledDataSource for TopologyContainer {
    fn value(&self, _shutter_offset: f32) -> Value {
        let orientation = self.mesh.topology().orientation;
        Value::Token(if orientation.is_empty() {
            tokens().right_handed
        } else {
            orientation
        })
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::Token)
    }

    fn sample_times(&self, _start: f32, _end: f32) -> Option<SampleTimes> {
        None
    }
}

/// An integer array of `mesh/topology`, cloned from the mesh's topology on each read.
struct TopologyArray {
    mesh: Arc<Mesh>,
    pick: fn(&MeshTopology) -> &Arc<[i32]>,
}

impl SampledDataSource for TopologyArray {
    fn value(&self, _shutter_offset: f32) -> Value {
        Value::IntArray((self.pick)(self.mesh.topology()).clone())
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::IntArray)
    }

    fn sample_times(&self, _start: f32, _end: f32) -> Option<SampleTimes> {
        None
    }
}

impl SampledDataSource for DoubleSided {
    fn value(&self, _shutter_offset: f32) -> Value {
        Value::Bool(self.0.delegate().double_sided(self.0.id()))
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::Bool)
    }

    fn sample_times(&self, _start: f32, _end: f32) -> Option<SampleTimes> {
        None
    }
}

/// A non-indexed primvar: a container (`primvarValue`, `interpolation`, `role`) that is also the
/// sampled data source of its value (`get` at offset 0, else the nearest `sample_primvar`).
pub(crate) struct Primvar {
    prim: PrimHandle,
    descriptor: PrimvarDescriptor,
    me: Weak<Primvar>,
}

impl Primvar {
    pub(crate) fn handle(prim: PrimHandle, descriptor: PrimvarDescriptor) -> ContainerHandle {
        Arc::new_cyclic(|me| Primvar {
            prim,
            descriptor,
            me: me.clone(),
        })
    }
}

impl ContainerDataSource for Primvar {
    fn names(&self) -> Names {
        let t = tokens();
        [t.primvar_value, t.interpolation, t.role]
            .into_iter()
            .collect()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let t = tokens();
        if name == t.primvar_value {
            let me: Arc<Primvar> = self.me.upgrade()?;
            Some(DataSource::Sampled(me))
        } else if name == t.interpolation {
            Some(RetainedSampled::data_source(self.descriptor.interpolation))
        } else if name == t.role {
            Some(RetainedSampled::data_source(self.descriptor.role))
        } else {
            None
        }
    }
}

impl SampledDataSource for Primvar {
    fn value(&self, shutter_offset: f32) -> Value {
        let (name, delegate, id) = (self.descriptor.name, self.prim.delegate(), self.prim.id());
        if shutter_offset == 0.0 {
            let value = delegate.get(id, name);
            if !value.is_empty() {
                return value;
            }
        }
        nearest(&delegate.sample_primvar(id, name), shutter_offset).unwrap_or_default()
    }

    fn value_kind(&self) -> Option<ValueKind> {
        None
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        let times: Vec<f32> = self
            .prim
            .delegate()
            .sample_primvar(self.prim.id(), self.descriptor.name)
            .into_iter()
            .map(|(t, _)| t)
            .collect();
        contributing_sample_times(&times, start, end)
    }
}

/// `materialBindings` of a legacy prim: `material_id` asked when the container is read; the
/// all-purpose binding (`""`) when there is a material, nothing otherwise.
pub(crate) struct Bindings {
    prim: PrimHandle,
}

impl Bindings {
    pub(crate) fn data_source(prim: PrimHandle) -> DataSource {
        DataSource::Container(Arc::new(Bindings { prim }))
    }

    fn material(&self) -> Option<Path> {
        self.prim.delegate().material_id(self.prim.id())
    }
}

impl ContainerDataSource for Bindings {
    fn names(&self) -> Names {
        let mut names = Names::new();
        if self.material().is_some() {
            names.push(tokens().empty);
        }
        names
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        if name != tokens().empty {
            return None;
        }
        let material = self.material()?;
        Some(
            hydra_core::data_source::retained::RetainedContainer::data_source([(
                tokens().path,
                RetainedSampled::data_source(material),
            )]),
        )
    }
}
