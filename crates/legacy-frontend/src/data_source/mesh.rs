//! `mesh` of a legacy prim: one allocation holding the topology its fields share, and views of
//! it for `mesh/topology`, the topology arrays and `mesh/doubleSided`.
//!
//! The topology is fetched once per `mesh` container handed out, when the first field that
//! needs it (an array, `orientation` or `subdivisionScheme`) is read; getting a field fetches
//! nothing. The views are the mesh's allocation under another type (see the `view` module), so
//! reading every field of a mesh allocates only the `mesh` container. An array field clones its
//! array from the shared topology only when read: delegates commonly share one topology
//! between many prims, so every clone or drop of an array handle is a reference count that
//! parallel syncs of different prims all write.

use bytemuck::{TransparentWrapper, TransparentWrapperAlloc};
use hydra_core::data_source::{ContainerDataSource, DataSource, Names, SampledDataSource};
use hydra_core::legacy::MeshTopology;
use hydra_core::sync::{Arc, OnceLock, Weak};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::{Value, ValueKind};

use super::prim::PrimHandle;

/// The `mesh` container (`topology`, `subdivisionScheme`, `doubleSided`), and the sampled data
/// source of `subdivisionScheme` (`none` when the delegate gives none).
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

    fn scheme(&self) -> Value {
        token_or(self.topology().scheme, tokens().none)
    }

    fn orientation(&self) -> Value {
        token_or(self.topology().orientation, tokens().right_handed)
    }

    /// The topology's integer array `field` (one of the `*_INDICES` / `*_COUNTS` constants).
    fn array(&self, field: u8) -> Value {
        let topology = self.topology();
        Value::IntArray(
            match field {
                FACE_VERTEX_COUNTS => &topology.face_vertex_counts,
                FACE_VERTEX_INDICES => &topology.face_vertex_indices,
                _ => &topology.hole_indices,
            }
            .clone(),
        )
    }

    fn double_sided(&self) -> Value {
        Value::Bool(self.prim.delegate().double_sided(self.prim.id()))
    }

    /// This mesh as the view `V`; `None` only while the mesh is being dropped.
    fn view<V: TransparentWrapper<Mesh>>(&self) -> Option<Arc<V>> {
        Some(V::wrap_arc(self.me.upgrade()?))
    }
}

/// `token`, or Hydra's default when the delegate gave none.
fn token_or(token: Token, default: Token) -> Value {
    Value::Token(if token.is_empty() { default } else { token })
}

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
            Some(DataSource::Container(self.view::<Topology>()?))
        } else if name == t.subdivision_scheme {
            Some(DataSource::Sampled(self.me.upgrade()?))
        } else if name == t.double_sided {
            Some(DataSource::Sampled(self.view::<DoubleSided>()?))
        } else {
            None
        }
    }

    /// `subdivisionScheme`, `doubleSided` and `topology/FIELD` are read from the shared
    /// topology (or the one delegate call) without handing out a view per level.
    fn sample_at(&self, locator: &[Token], shutter_offset: f32) -> Option<Value> {
        let t = tokens();
        match locator {
            [scheme] if *scheme == t.subdivision_scheme => Some(self.scheme()),
            [double_sided] if *double_sided == t.double_sided => Some(self.double_sided()),
            [topology, field] if *topology == t.topology => match array_field(*field) {
                Some(array) => Some(self.array(array)),
                None if *field == t.orientation => Some(self.orientation()),
                None => None,
            },
            _ => hydra_core::data_source::walk(self, locator, shutter_offset),
        }
    }
}

impl SampledDataSource for Mesh {
    fn value(&self, _shutter_offset: f32) -> Value {
        self.scheme()
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::Token)
    }
}

/// `mesh/topology`, and the sampled data source of its `orientation` (`rightHanded` when the
/// delegate gives none).
#[derive(TransparentWrapper)]
#[repr(transparent)]
struct Topology(Mesh);

impl ContainerDataSource for Topology {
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
        let field: Arc<dyn SampledDataSource> = match array_field(name) {
            Some(FACE_VERTEX_COUNTS) => self.0.view::<TopologyArray<FACE_VERTEX_COUNTS>>()?,
            Some(FACE_VERTEX_INDICES) => self.0.view::<TopologyArray<FACE_VERTEX_INDICES>>()?,
            Some(_) => self.0.view::<TopologyArray<HOLE_INDICES>>()?,
            None if name == tokens().orientation => self.0.view::<Topology>()?,
            None => return None,
        };
        Some(DataSource::Sampled(field))
    }
}

impl SampledDataSource for Topology {
    fn value(&self, _shutter_offset: f32) -> Value {
        self.0.orientation()
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::Token)
    }
}

const FACE_VERTEX_COUNTS: u8 = 0;
const FACE_VERTEX_INDICES: u8 = 1;
const HOLE_INDICES: u8 = 2;

/// Which integer array of `mesh/topology` `name` is, if it is one.
fn array_field(name: Token) -> Option<u8> {
    let t = tokens();
    [
        (t.face_vertex_counts, FACE_VERTEX_COUNTS),
        (t.face_vertex_indices, FACE_VERTEX_INDICES),
        (t.hole_indices, HOLE_INDICES),
    ]
    .into_iter()
    .find_map(|(token, field)| (token == name).then_some(field))
}

/// An integer array of `mesh/topology` (`FIELD` names which), cloned from the mesh's topology
/// on each read.
#[derive(TransparentWrapper)]
#[repr(transparent)]
struct TopologyArray<const FIELD: u8>(Mesh);

impl<const FIELD: u8> SampledDataSource for TopologyArray<FIELD> {
    fn value(&self, _shutter_offset: f32) -> Value {
        self.0.array(FIELD)
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::IntArray)
    }
}

/// `mesh/doubleSided`: `double_sided` on each read.
#[derive(TransparentWrapper)]
#[repr(transparent)]
struct DoubleSided(Mesh);

impl SampledDataSource for DoubleSided {
    fn value(&self, _shutter_offset: f32) -> Value {
        self.0.double_sided()
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::Bool)
    }
}
