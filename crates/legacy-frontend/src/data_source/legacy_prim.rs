//! The data source of one legacy prim: a container whose children call the `SceneDelegate`
//! lazily.
//!
//! # What each prim type lists, and what each name calls
//!
//! `names()` depends only on the prim type (it never calls the delegate), and `get()` serves
//! exactly the listed names (Hydra's legacy prim does not: hydra-facts section 4).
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
//! | `mesh`, `basisCurves` | `mesh_topology` / `basis_curves_topology` **once per container handed out**, shared by all its children; `double_sided` on read | per handle |
//! | `primvars` | `primvar_descriptors` for each interpolation when its names or a primvar are first read (getting the container is free), then `get` / `sample_primvar` / `indexed_primvar` on each value read | **descriptors cached** in the prim (only the descriptors, not built data sources, to keep the per-prim cost small) until a `primvars` locator is dirtied ([`LegacyPrimDataSource::invalidate`]) |
//! | `camera` / `light` | `camera_param` / `light_param` per field on each read | no |
//! | `material` | `material_resource` once per container handed out | per handle |
//! | `instancerTopology` | `instancer_prototypes` and `instance_indices` once per container handed out | per handle |
//!
//! `xform`, `visibility`, `purpose`, `materialBindings` and `primvars` are views of the prim
//! itself (the `view` module), and `mesh/topology` and the mesh fields views of the `mesh`
//! container (the `mesh` module): handing them out allocates nothing.
//!
//! Everything is thread-safe; the one shared cache (primvars) sits behind a lock.

use hydra_core::data_source::lazy::LazyContainer;
use hydra_core::data_source::retained::{RetainedContainer, RetainedSampled, RetainedVector};
use hydra_core::data_source::{ContainerDataSource, ContainerHandle, DataSource, Names};
use hydra_core::legacy::translator::light_types;
use hydra_core::legacy::{PrimClass, SceneDelegate};
use hydra_core::path::Path;
use hydra_core::schema::{
    ExtentSchema, InstancedBySchema, InstancerTopologySchema, MaterialSchema,
};
use hydra_core::sync::{Arc, OnceLock};
use hydra_core::token::Token;
use hydra_core::tokens::{Tokens, tokens};
use hydra_core::value::{Value, ValueKind};

use super::mesh::Mesh;
use super::params::{camera_param_names, light_param_names, params};
use super::prim::{LegacyPrimDataSource, PrimHandle};
use super::sampled::DelegateValue;
use super::view::{Bindings, Leaf, Primvars, container, primvar_indices, primvar_value};
use hydra_core::data_source::leaf::{PURPOSE, VISIBILITY, XFORM};

/// What every rprim lists; meshes and basis curves add their own container.
const GPRIM: [Name; 7] = [
    Name::Xform,
    Name::Visibility,
    Name::Purpose,
    Name::Extent,
    Name::MaterialBindings,
    Name::InstancedBy,
    Name::Primvars,
];
const MESH: [Name; 8] = gprim_and(Name::Mesh);
const BASIS_CURVES: [Name; 8] = gprim_and(Name::BasisCurves);

const fn gprim_and(last: Name) -> [Name; 8] {
    let mut names = [last; 8];
    let mut i = 0;
    while i < GPRIM.len() {
        names[i] = GPRIM[i];
        i += 1;
    }
    names
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Name {
    Xform,
    Visibility,
    Purpose,
    Extent,
    MaterialBindings,
    InstancedBy,
    Primvars,
    Mesh,
    BasisCurves,
    Camera,
    Light,
    Material,
    InstancerTopology,
}

impl Name {
    /// The name's token in `t` (taken as an argument: `get` compares against several names,
    /// and each `tokens()` call is a check of the lazily built table).
    fn token(self, t: &Tokens) -> Token {
        match self {
            Name::Xform => t.xform,
            Name::Visibility => t.visibility,
            Name::Purpose => t.purpose,
            Name::Extent => t.extent,
            Name::MaterialBindings => t.material_bindings,
            Name::InstancedBy => t.instanced_by,
            Name::Primvars => t.primvars,
            Name::Mesh => t.mesh,
            Name::BasisCurves => t.basis_curves,
            Name::Camera => t.camera,
            Name::Light => t.light,
            Name::Material => t.material,
            Name::InstancerTopology => t.instancer_topology,
        }
    }
}

const CAMERA: [Name; 2] = [Name::Camera, Name::Xform];
const LIGHT: [Name; 3] = [Name::Light, Name::Xform, Name::Material];
const MATERIAL: [Name; 1] = [Name::Material];
const INSTANCER: [Name; 4] = [
    Name::Xform,
    Name::Primvars,
    Name::InstancerTopology,
    Name::InstancedBy,
];

/// What a prim lists, decided by its class and type once, when it is inserted (every `get`
/// and locator-addressed read consults it).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Listing {
    Mesh,
    BasisCurves,
    Gprim,
    Camera,
    Light,
    Material,
    Instancer,
    Nothing,
}

impl Listing {
    /// The listing of a prim of `class` and type `ty`.
    pub(crate) fn of(class: PrimClass, ty: Token) -> Listing {
        let t = tokens();
        match class {
            PrimClass::Rprim if ty == t.mesh => Listing::Mesh,
            PrimClass::Rprim if ty == t.basis_curves => Listing::BasisCurves,
            PrimClass::Rprim => Listing::Gprim,
            PrimClass::Sprim if ty == t.camera => Listing::Camera,
            PrimClass::Sprim if light_types().contains(&ty) => Listing::Light,
            PrimClass::Sprim if ty == t.material => Listing::Material,
            PrimClass::Instancer => Listing::Instancer,
            PrimClass::Sprim | PrimClass::Bprim => Listing::Nothing,
        }
    }

    fn names(self) -> &'static [Name] {
        match self {
            Listing::Mesh => &MESH,
            Listing::BasisCurves => &BASIS_CURVES,
            Listing::Gprim => &GPRIM,
            Listing::Camera => &CAMERA,
            Listing::Light => &LIGHT,
            Listing::Material => &MATERIAL,
            Listing::Instancer => &INSTANCER,
            Listing::Nothing => &[],
        }
    }

    fn has(self, name: Name) -> bool {
        self.names().contains(&name)
    }
}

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
    /// delegate call each, as their views would make; `primvars/NAME/primvarValue` and
    /// `primvars/NAME/indices` look the descriptor up and make the value's delegate call,
    /// without the `primvars` view and the primvar container the walk would build; anything
    /// else is the walk.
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
                let indexed = self.with_primvar_descriptors(|descriptors| {
                    descriptors
                        .iter()
                        .find(|d| d.name == *name)
                        .map(|d| d.indexed)
                })?;
                match (indexed, *field == t.indices) {
                    (false, false) => Some(primvar_value(self, *name, shutter_offset)),
                    (true, true) => Some(primvar_indices(self, *name)),
                    _ => None,
                }
            }
            _ => hydra_core::data_source::walk(self, locator, shutter_offset),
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
