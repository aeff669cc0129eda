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
use hydra_core::tokens::{Tokens, tokens};
use hydra_core::value::{Value, ValueKind};

use super::prim::{LegacyPrimDataSource, PrimHandle};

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

    /// `field` of this mesh's shared topology.
    fn topology_field(&self, field: TopologyField) -> Value {
        topology_value(self.topology(), field)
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
fn or_default(token: Token, default: Token) -> Token {
    if token.is_empty() { default } else { token }
}

/// [`or_default`] as a field's value.
fn token_or(token: Token, default: Token) -> Value {
    Value::Token(or_default(token, default))
}

/// The delegate's topology of `prim` from one call, with the defaults its `subdivisionScheme`
/// and `topology/orientation` fields read: the legacy prim's whole-topology read.
pub(crate) fn whole_topology(prim: &LegacyPrimDataSource) -> MeshTopology {
    let t = tokens();
    let topology = prim.delegate().mesh_topology(prim.id());
    MeshTopology {
        scheme: or_default(topology.scheme, t.none),
        orientation: or_default(topology.orientation, t.right_handed),
        ..topology
    }
}

/// A sampled field below `mesh`: the one place that maps locators to what a legacy mesh
/// answers, for its views, its read by locator and the prim's [`sample_fields`].
#[derive(Clone, Copy)]
enum Field {
    /// Read from the topology.
    Topology(TopologyField),
    /// A delegate call of its own.
    DoubleSided,
}

/// A field read from the delegate's mesh topology.
#[derive(Clone, Copy)]
enum TopologyField {
    Scheme,
    Orientation,
    /// One of the `*_INDICES` / `*_COUNTS` constants.
    Array(u8),
}

impl Field {
    /// The field at `locator` below `mesh`; `None` where the mesh has no sampled field.
    fn at(t: &Tokens, locator: &[Token]) -> Option<Field> {
        match locator {
            [scheme] if *scheme == t.subdivision_scheme => {
                Some(Field::Topology(TopologyField::Scheme))
            }
            [double_sided] if *double_sided == t.double_sided => Some(Field::DoubleSided),
            [topology, field] if *topology == t.topology => match array_field(*field) {
                Some(array) => Some(Field::Topology(TopologyField::Array(array))),
                None if *field == t.orientation => {
                    Some(Field::Topology(TopologyField::Orientation))
                }
                None => None,
            },
            _ => None,
        }
    }
}

/// The value of `field` of `topology`, with Hydra's defaults.
fn topology_value(topology: &MeshTopology, field: TopologyField) -> Value {
    let t = tokens();
    match field {
        TopologyField::Scheme => token_or(topology.scheme, t.none),
        TopologyField::Orientation => token_or(topology.orientation, t.right_handed),
        TopologyField::Array(array) => Value::IntArray(
            match array {
                FACE_VERTEX_COUNTS => &topology.face_vertex_counts,
                FACE_VERTEX_INDICES => &topology.face_vertex_indices,
                _ => &topology.hole_indices,
            }
            .clone(),
        ),
    }
}

/// `mesh` + each of `fields` of `prim`, as the `mesh` container would answer them, with one
/// `mesh_topology` call (made only if a topology field is asked) and no container. The arrays
/// are moved out of the topology fetched, not cloned: a delegate commonly shares one topology
/// between its prims, and a clone and a drop are two writes to a count every sync thread
/// shares (as is putting an empty array in an array's place: every empty `Arc` slice is one
/// shared allocation). A field asked twice fetches the topology again.
pub(crate) fn sample_fields(
    prim: &LegacyPrimDataSource,
    fields: &[&[Token]],
    each: &mut dyn FnMut(usize, Value),
) {
    let t = tokens();
    let mut fetched: Option<Fetched> = None;
    for (i, locator) in fields.iter().enumerate() {
        match Field::at(t, locator) {
            Some(Field::DoubleSided) => {
                each(i, Value::Bool(prim.delegate().double_sided(prim.id())))
            }
            Some(Field::Topology(field)) => {
                if !fetched.as_mut().is_some_and(|topology| topology.has(field)) {
                    fetched = Some(Fetched::of(prim.delegate().mesh_topology(prim.id())));
                }
                if let Some(topology) = &mut fetched {
                    each(i, topology.take(t, field));
                }
            }
            None => {}
        }
    }
}

/// A topology fetched for one read of several fields, its arrays taken as they are read.
struct Fetched {
    scheme: Token,
    orientation: Token,
    counts: Option<Arc<[i32]>>,
    indices: Option<Arc<[i32]>>,
    holes: Option<Arc<[i32]>>,
}

impl Fetched {
    fn of(topology: MeshTopology) -> Fetched {
        Fetched {
            scheme: topology.scheme,
            orientation: topology.orientation,
            counts: Some(topology.face_vertex_counts),
            indices: Some(topology.face_vertex_indices),
            holes: Some(topology.hole_indices),
        }
    }

    /// Where the array `array` (one of the `*_INDICES` / `*_COUNTS` constants) is, until taken.
    fn slot(&mut self, array: u8) -> &mut Option<Arc<[i32]>> {
        match array {
            FACE_VERTEX_COUNTS => &mut self.counts,
            FACE_VERTEX_INDICES => &mut self.indices,
            _ => &mut self.holes,
        }
    }

    /// False for an array taken already.
    fn has(&mut self, field: TopologyField) -> bool {
        match field {
            TopologyField::Array(array) => self.slot(array).is_some(),
            _ => true,
        }
    }

    /// `field`'s value, with Hydra's defaults (an array taken already reads empty: ask
    /// [`has`](Self::has) first).
    fn take(&mut self, t: &Tokens, field: TopologyField) -> Value {
        match field {
            TopologyField::Scheme => token_or(self.scheme, t.none),
            TopologyField::Orientation => token_or(self.orientation, t.right_handed),
            TopologyField::Array(array) => {
                Value::IntArray(self.slot(array).take().unwrap_or_default())
            }
        }
    }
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
    /// topology (or the one delegate call) without handing out a view per level; nothing else
    /// below `mesh` is sampled.
    fn sample_at(&self, locator: &[Token], _shutter_offset: f32) -> Option<Value> {
        Field::at(tokens(), locator).map(|field| match field {
            Field::DoubleSided => self.double_sided(),
            Field::Topology(field) => self.topology_field(field),
        })
    }
}

impl SampledDataSource for Mesh {
    fn value(&self, _shutter_offset: f32) -> Value {
        self.topology_field(TopologyField::Scheme)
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
        self.0.topology_field(TopologyField::Orientation)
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
    // Compared in turn, not found in an array of pairs: a topology read asks this of every
    // field, and the iterator over the pairs cost more than the three compares.
    let t = tokens();
    if name == t.face_vertex_counts {
        Some(FACE_VERTEX_COUNTS)
    } else if name == t.face_vertex_indices {
        Some(FACE_VERTEX_INDICES)
    } else if name == t.hole_indices {
        Some(HOLE_INDICES)
    } else {
        None
    }
}

/// An integer array of `mesh/topology` (`FIELD` names which), cloned from the mesh's topology
/// on each read.
#[derive(TransparentWrapper)]
#[repr(transparent)]
struct TopologyArray<const FIELD: u8>(Mesh);

impl<const FIELD: u8> SampledDataSource for TopologyArray<FIELD> {
    fn value(&self, _shutter_offset: f32) -> Value {
        self.0.topology_field(TopologyField::Array(FIELD))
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
