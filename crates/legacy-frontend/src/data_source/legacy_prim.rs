//! The data source of one legacy prim: a container whose children call the `SceneDelegate`
//! lazily.
//!
//! # What each prim type lists, and what each name calls
//!
//! `names()` depends only on the prim type (it never calls the delegate), and `get()` serves
//! exactly the listed names. Hydra's `HdDataSourceLegacyPrim` does not: its `Get` ignores the
//! prim type for most names (a mesh asked for `camera` answers a camera data source) and
//! answers names its `GetNames` leaves out.
//!
//! | prim types | names |
//! |---|---|
//! | `mesh` | `xform`, `visibility`, `purpose`, `extent`, `materialBindings`, `instancedBy`, `primvars`, `mesh` |
//! | `basisCurves` | the same with `basisCurves` instead of `mesh` |
//! | other rprims (`points`, `volume`, shapes, custom) | the gprim names without `mesh` / `basisCurves` |
//! | `camera` | `camera`, `xform` |
//! | every light type, `lightFilter` | `light`, `xform`, `material` |
//! | `material` | `material` |
//! | `instancer` | `xform`, `primvars`, `instancerTopology`, `instancedBy` |
//! | other sprims and bprims | none (their data is reachable only through the delegate) |
//!
//! | name | delegate calls | cached |
//! |---|---|---|
//! | `xform` | `transform` at offset 0, `sample_transform` for other offsets and sample times; `resetXformStack` is true (delegate transforms are world transforms) | no |
//! | `visibility` / `purpose` | `visible` / `render_tag` on each read | no |
//! | `extent`, `instancedBy` | `extent` / `instancer_id` once per container handed out | per handle |
//! | `materialBindings` | `material_id` when its names or binding are read | no |
//! | `mesh`, `basisCurves` | `mesh_topology` / `basis_curves_topology` **once per container handed out**, shared by all its children; `double_sided` on read; several `mesh` fields read at once (`sample_fields`, as the adapter reads a topology) share one `mesh_topology` call and build no container | per handle (or per read) |
//! | `primvars` | `primvar_descriptors` for each interpolation when its names or a primvar are first read (getting the container is free), then `get` / `sample_primvar` / `indexed_primvar` on each value read | **descriptors cached** in the prim (only the descriptors, not built data sources, to keep the per-prim cost small; a handle to a set shared by every prim with the same descriptors) until a `primvars` locator is dirtied ([`LegacyPrimDataSource::invalidate`]) |
//! | `camera` / `light` | `camera_param` / `light_param` per field on each read | no |
//! | `material` | `material_resource` once per container handed out | per handle |
//! | `instancerTopology` | `instancer_prototypes` and `instance_indices` once per container handed out | per handle |
//!
//! `xform`, `visibility`, `purpose`, `materialBindings` and `primvars` are views of the prim
//! itself (the `view` module), and `mesh/topology` and the mesh fields views of the `mesh`
//! container (the `mesh` module): handing them out allocates nothing.
//!
//! Everything is thread-safe; the one shared cache (primvars) sits behind a lock.

use glam::DMat4;
use hydra_core::data_source::lazy::LazyContainer;
use hydra_core::data_source::retained::{RetainedContainer, RetainedSampled, RetainedVector};
use hydra_core::data_source::{ContainerDataSource, ContainerHandle, DataSource, Names};
use hydra_core::legacy::{MeshTopology, SceneDelegate};
use hydra_core::path::Path;
use hydra_core::schema::{
    ExtentSchema, InstancedBySchema, InstancerTopologySchema, MaterialSchema,
};
use hydra_core::sync::{Arc, OnceLock};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::{Value, ValueKind};
use smallvec::SmallVec;

use super::listing::Name;
use super::mesh::Mesh;
use super::params::{camera_param_names, light_param_names, params};
use super::prim::{LegacyPrimDataSource, PrimHandle};
use super::sampled::DelegateValue;
use super::view::{Bindings, Leaf, Primvars, container, primvar_indices, primvar_value};
use hydra_core::data_source::leaf::{self, PURPOSE, VISIBILITY, XFORM};

impl LegacyPrimDataSource {
    fn listed(&self) -> &'static [Name] {
        self.listing.names()
    }

    fn build(&self, name: Name) -> Option<DataSource> {
        let prim = self.me.upgrade()?;
        Some(match name {
            Name::Xform => container::<Leaf<XFORM>>(prim),
            Name::Visibility => container::<Leaf<VISIBILITY>>(prim),
            Name::Purpose => container::<Leaf<PURPOSE>>(prim),
            Name::Extent => lazy(move || match prim.delegate.extent(&prim.id) {
                Some((min, max)) => ExtentSchema::builder().min(min).max(max).build(),
                None => RetainedContainer::empty(),
            }),
            Name::MaterialBindings => container::<Bindings>(prim),
            Name::InstancedBy => lazy(move || match prim.delegate.instancer_id(&prim.id) {
                Some(instancer) => InstancedBySchema::builder()
                    .paths(Arc::<[Path]>::from(vec![instancer]))
                    .build(),
                None => RetainedContainer::empty(),
            }),
            Name::Primvars => container::<Primvars>(prim),
            Name::Mesh => Mesh::data_source(prim),
            Name::BasisCurves => basis_curves(prim),
            Name::Camera => params(prim, camera_param_names(), |d, id, name| {
                d.camera_param(id, name)
            }),
            Name::Light => params(prim, light_param_names(), |d, id, name| {
                d.light_param(id, name)
            }),
            Name::Material => lazy(move || {
                MaterialSchema::from_network(prim.delegate.material_resource(&prim.id).as_ref())
            }),
            Name::InstancerTopology => {
                lazy(move || instancer_topology(&prim.id, prim.delegate.as_ref()))
            }
        })
    }
}

impl ContainerDataSource for LegacyPrimDataSource {
    fn names(&self) -> Names {
        let t = tokens();
        self.listed().iter().map(|name| name.token(t)).collect()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let t = tokens();
        let found = self
            .listed()
            .iter()
            .find(|listed| listed.token(t) == name)?;
        self.build(*found)
    }

    /// `xform/matrix` (at offset 0), `visibility/visibility` and `purpose/purpose` are one
    /// delegate call each, as their views would make, and `xform/resetXformStack` is
    /// [`leaf::constant`] (no count on the shared data source the view hands out);
    /// `primvars/NAME/primvarValue` and `primvars/NAME/indices` look the descriptor up and make
    /// the value's delegate call, without the `primvars` view and the primvar container the
    /// walk would build; anything else is the walk.
    fn sample_at(&self, locator: &[Token], shutter_offset: f32) -> Option<Value> {
        let t = tokens();
        let (delegate, id) = (&self.delegate, &self.id);
        let has = |name: Name| self.listing.has(name);
        match locator {
            [xform, matrix]
                if *xform == t.xform
                    && *matrix == t.matrix
                    && shutter_offset == 0.0
                    && has(Name::Xform) =>
            {
                Some(Value::Matrix4d(delegate.transform(id)))
            }
            [xform, field] if *xform == t.xform && *field != t.matrix && has(Name::Xform) => {
                leaf::constant(XFORM, *field)
            }
            [visibility, field]
                if *visibility == t.visibility
                    && *field == t.visibility
                    && has(Name::Visibility) =>
            {
                Some(Value::Bool(delegate.visible(id)))
            }
            [purpose, field]
                if *purpose == t.purpose && *field == t.purpose && has(Name::Purpose) =>
            {
                Some(Value::Token(delegate.render_tag(id)))
            }
            [primvars, name, field]
                if *primvars == t.primvars
                    && (*field == t.primvar_value || *field == t.indices)
                    && has(Name::Primvars) =>
            {
                let indexed = self.primvar_indexed(*name)?;
                self.value_or_indices(*name, indexed, *field == t.indices, shutter_offset)
            }
            _ => hydra_core::data_source::walk(self, locator, shutter_offset),
        }
    }

    /// At offset 0, the delegate's `transform`, as `xform/matrix` reads; at others, the walk.
    fn sample_transform(&self, shutter_offset: f32) -> Option<DMat4> {
        if shutter_offset == 0.0 && self.listing.has(Name::Xform) {
            return Some(self.delegate.transform(&self.id));
        }
        hydra_core::data_source::walk_transform(self, shutter_offset)
    }

    /// A plain primvar's value is the value's delegate call after one look at the cached
    /// descriptors (what `primvars/NAME/primvarValue` reads); an indexed one is de-indexed
    /// through the fields, as by default.
    fn sample_primvar_value(&self, name: Token, shutter_offset: f32) -> Value {
        if !self.listing.has(Name::Primvars) {
            return Value::Empty;
        }
        match self.primvar_indexed(name) {
            None => Value::Empty,
            Some(true) => hydra_core::data_source::walk_primvar_value(self, name, shutter_offset),
            Some(false) => primvar_value(self, name, shutter_offset),
        }
    }

    /// The delegate's topology, from one call, with Hydra's defaults for an empty scheme or
    /// orientation (what the `mesh` container's fields read); `None` for a prim without a
    /// `mesh`.
    fn sample_mesh_topology(&self) -> Option<MeshTopology> {
        self.listing
            .has(Name::Mesh)
            .then(|| super::mesh::whole_topology(self))
    }

    /// Fields of `mesh` are answered with one `mesh_topology` call for all of them, without
    /// the `mesh` container (which would fetch the topology once per container handed out);
    /// fields of `primvars/NAME` look the descriptor up once for all of them (the adapter
    /// reads a primvar's value and indices together); anything else is the default.
    fn sample_fields(
        &self,
        base: &[Token],
        fields: &[&[Token]],
        shutter_offset: f32,
        each: &mut dyn FnMut(usize, Value),
    ) {
        let t = tokens();
        match base {
            [mesh] if *mesh == t.mesh && self.listing.has(Name::Mesh) => {
                super::mesh::sample_fields(self, fields, each)
            }
            [primvars, name] if *primvars == t.primvars && self.listing.has(Name::Primvars) => {
                self.primvar_fields(*name, fields, shutter_offset, each)
            }
            _ => hydra_core::data_source::walk_fields(self, base, fields, shutter_offset, each),
        }
    }
}

impl LegacyPrimDataSource {
    /// Whether the primvar `name` is indexed; `None` if the prim has no such primvar (the
    /// descriptors, fetched and cached on the first read, say).
    fn primvar_indexed(&self, name: Token) -> Option<bool> {
        self.with_primvar_descriptors(|descriptors| {
            descriptors
                .iter()
                .find(|d| d.name == name)
                .map(|d| d.indexed)
        })
    }

    /// `primvars/NAME/primvarValue`, or `primvars/NAME/indices` if `is_indices`: a plain
    /// primvar has a value and no indices, an indexed one indices and no flat value.
    fn value_or_indices(
        &self,
        name: Token,
        indexed: bool,
        is_indices: bool,
        shutter_offset: f32,
    ) -> Option<Value> {
        match (indexed, is_indices) {
            (false, false) => Some(primvar_value(self, name, shutter_offset)),
            (true, true) => Some(primvar_indices(self, name)),
            _ => None,
        }
    }

    /// [`ContainerDataSource::sample_fields`] below `primvars/NAME`: the value and the indices
    /// as `sample_at` answers them, from one descriptor lookup; other fields by `sample_at`.
    fn primvar_fields(
        &self,
        name: Token,
        fields: &[&[Token]],
        shutter_offset: f32,
        each: &mut dyn FnMut(usize, Value),
    ) {
        let t = tokens();
        let Some(indexed) = self.primvar_indexed(name) else {
            return;
        };
        for (i, field) in fields.iter().enumerate() {
            // Each value handed straight to `each`, not through an `Option` first: a `Value`
            // is 144 bytes, and each move of one a call to `memcpy`.
            match field {
                [one] if *one == t.primvar_value && !indexed => {
                    each(i, primvar_value(self, name, shutter_offset))
                }
                [one] if *one == t.indices && indexed => each(i, primvar_indices(self, name)),
                [one] if *one == t.primvar_value || *one == t.indices => {}
                _ => {
                    let locator: SmallVec<[Token; 8]> = [t.primvars, name]
                        .into_iter()
                        .chain(field.iter().copied())
                        .collect();
                    if let Some(value) = self.sample_at(&locator, shutter_offset) {
                        each(i, value);
                    }
                }
            }
        }
    }
}

fn lazy(build: impl FnOnce() -> ContainerHandle + Send + 'static) -> DataSource {
    DataSource::Container(LazyContainer::handle(build))
}

fn basis_curves(prim: PrimHandle) -> DataSource {
    use hydra_core::legacy::BasisCurvesTopology;
    use hydra_core::schema::{BasisCurvesSchema, BasisCurvesTopologySchema};
    let topology: Arc<OnceLock<BasisCurvesTopology>> = Arc::new(OnceLock::new());
    let field = |pick: fn(&BasisCurvesTopology) -> Value, kind: ValueKind| {
        let (topology, prim) = (topology.clone(), prim.clone());
        DelegateValue::uniform(Some(kind), move || {
            pick(topology.get_or_init(|| prim.delegate.basis_curves_topology(&prim.id)))
        })
    };
    let topology_container = BasisCurvesTopologySchema::builder()
        .curve_vertex_counts(field(
            |t| Value::IntArray(t.curve_vertex_counts.clone()),
            ValueKind::IntArray,
        ))
        .curve_indices(field(
            |t| Value::IntArray(t.curve_indices.clone()),
            ValueKind::IntArray,
        ))
        .basis(field(|t| Value::Token(t.basis), ValueKind::Token))
        .type_(field(|t| Value::Token(t.curve_type), ValueKind::Token))
        .wrap(field(|t| Value::Token(t.wrap), ValueKind::Token))
        .build();
    DataSource::Container(
        BasisCurvesSchema::builder()
            .topology(topology_container)
            .build(),
    )
}

fn instancer_topology(id: &Path, delegate: &dyn SceneDelegate) -> ContainerHandle {
    let prototypes = delegate.instancer_prototypes(id);
    let indices: Vec<DataSource> = prototypes
        .iter()
        .map(|proto| RetainedSampled::data_source(delegate.instance_indices(id, proto)))
        .collect();
    InstancerTopologySchema::builder()
        .prototypes(Arc::<[Path]>::from(prototypes))
        .instance_indices(RetainedVector::handle(indices))
        .build()
}
