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
use hydra_core::legacy::{PrimClass, SceneDelegate, scene_delegate};
use hydra_core::locator::Locator;
use hydra_core::locator_set::LocatorSet;
use hydra_core::path::Path;
use hydra_core::schema::{
    ExtentSchema, InstancedBySchema, InstancerTopologySchema, MaterialConnectionSchema,
    MaterialNetworkSchema, MaterialNodeSchema, MaterialSchema, PrimvarSchema,
};
use hydra_core::sync::{Arc, OnceLock, RwLock, Weak, read, write};
use hydra_core::token::Token;
use hydra_core::tokens::{Tokens, tokens};
use hydra_core::value::{Value, ValueKind};

use super::mesh::Mesh;
use super::sampled::DelegateValue;
use super::view::{Bindings, Leaf, PURPOSE, Primvars, VISIBILITY, XFORM, container};

/// The data of one prim inserted through the legacy render index; see the module docs.
pub struct LegacyPrimDataSource {
    id: Path,
    ty: Token,
    class: PrimClass,
    delegate: Arc<dyn SceneDelegate>,
    primvars: RwLock<Option<Box<[scene_delegate::PrimvarDescriptor]>>>,
    /// The data sources handed out hold the prim rather than clones of its id and delegate: the
    /// delegate is shared by every prim, so counting references to it from parallel syncs
    /// would make every thread write one cache line.
    me: Weak<LegacyPrimDataSource>,
}

/// How the data sources of a legacy prim reach its id and delegate.
pub(crate) type PrimHandle = Arc<LegacyPrimDataSource>;

impl LegacyPrimDataSource {
    /// The data source of prim `id` of type `ty`, served by `delegate`.
    pub fn new(
        id: Path,
        ty: Token,
        class: PrimClass,
        delegate: Arc<dyn SceneDelegate>,
    ) -> Arc<LegacyPrimDataSource> {
        Arc::new_cyclic(|me| LegacyPrimDataSource {
            id,
            ty,
            class,
            delegate,
            primvars: RwLock::new(None),
            me: me.clone(),
        })
    }

    /// The prim's id.
    pub(crate) fn id(&self) -> &Path {
        &self.id
    }

    /// The delegate serving this prim.
    pub fn delegate(&self) -> &Arc<dyn SceneDelegate> {
        &self.delegate
    }

    /// Drops the caches `locators` cover (only `primvars` is cached); true if one was dropped.
    pub fn invalidate(&self, locators: &LocatorSet) -> bool {
        if locators.intersects(&Locator::from_token(tokens().primvars)) {
            return write(&self.primvars).take().is_some();
        }
        false
    }

    fn listed(&self) -> &'static [Name] {
        let t = tokens();
        match self.class {
            PrimClass::Rprim if self.ty == t.mesh => &MESH,
            PrimClass::Rprim if self.ty == t.basis_curves => &BASIS_CURVES,
            PrimClass::Rprim => &GPRIM,
            PrimClass::Sprim if self.ty == t.camera => &[Name::Camera, Name::Xform],
            PrimClass::Sprim if light_types().contains(&self.ty) => {
                &[Name::Light, Name::Xform, Name::Material]
            }
            PrimClass::Sprim if self.ty == t.material => &[Name::Material],
            PrimClass::Instancer => &[
                Name::Xform,
                Name::Primvars,
                Name::InstancerTopology,
                Name::InstancedBy,
            ],
            PrimClass::Sprim | PrimClass::Bprim => &[],
        }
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
            Name::Material => lazy(move || material(prim.delegate.material_resource(&prim.id))),
            Name::InstancerTopology => {
                lazy(move || instancer_topology(&prim.id, prim.delegate.as_ref()))
            }
        })
    }

    /// Calls `f` with the primvar descriptors of every interpolation, fetched from the
    /// delegate on the first call after construction or [`LegacyPrimDataSource::invalidate`],
    /// then cached. `f` runs under the cache's lock: it must not read this prim's primvars.
    pub(crate) fn with_primvar_descriptors<R>(
        &self,
        f: impl FnOnce(&[scene_delegate::PrimvarDescriptor]) -> R,
    ) -> R {
        if let Some(cached) = read(&self.primvars).as_deref() {
            return f(cached);
        }
        // One exact-size slice (no header, no spare capacity), allocated once: the answers are
        // copied into it, or the answer holding every descriptor is kept as it came.
        let mut answers = scene_delegate::interpolations()
            .map(|interpolation| self.delegate.primvar_descriptors(&self.id, interpolation));
        let total: usize = answers.iter().map(Vec::len).sum();
        let gathered = match answers.iter_mut().find(|answer| answer.len() == total) {
            Some(all) => std::mem::take(all),
            None => {
                let mut all = Vec::with_capacity(total);
                for answer in &answers {
                    all.extend_from_slice(answer);
                }
                all
            }
        };
        let mut cache = write(&self.primvars);
        f(cache.get_or_insert(gathered.into_boxed_slice()))
    }

    /// This prim's handle; `None` only while the prim is being dropped.
    pub(crate) fn handle(&self) -> Option<PrimHandle> {
        self.me.upgrade()
    }
}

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

/// An indexed primvar: `indexed_primvar` on each read of its values or its indices.
pub(crate) fn indexed_primvar(
    prim: PrimHandle,
    descriptor: &scene_delegate::PrimvarDescriptor,
) -> ContainerHandle {
    let name = descriptor.name;
    let indices = prim.clone();
    PrimvarSchema::builder()
        .interpolation(descriptor.interpolation)
        .role(descriptor.role)
        .indexed_primvar_value(DelegateValue::uniform(None, move || {
            prim.delegate
                .indexed_primvar(&prim.id, name)
                .map(|(v, _)| v)
                .unwrap_or_default()
        }))
        .indices(DelegateValue::uniform(
            Some(ValueKind::IntArray),
            move || {
                Value::IntArray(
                    indices
                        .delegate
                        .indexed_primvar(&indices.id, name)
                        .map(|(_, i)| i)
                        .unwrap_or_else(|| Arc::from(Vec::new())),
                )
            },
        ))
        .build()
}

type ParamGetter = fn(&dyn SceneDelegate, &Path, Token) -> Value;

/// Named parameters served by one delegate call each, on read. Lists only the parameters the
/// delegate has a value for, so `names` and `get` agree.
struct Params {
    prim: PrimHandle,
    fields: Vec<Token>,
    getter: ParamGetter,
}

impl ContainerDataSource for Params {
    fn names(&self) -> Names {
        let prim = &self.prim;
        self.fields
            .iter()
            .copied()
            .filter(|&f| !(self.getter)(prim.delegate.as_ref(), &prim.id, f).is_empty())
            .collect()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let prim = &self.prim;
        if !self.fields.contains(&name)
            || (self.getter)(prim.delegate.as_ref(), &prim.id, name).is_empty()
        {
            return None;
        }
        let (prim, getter) = (prim.clone(), self.getter);
        Some(DelegateValue::uniform(None, move || {
            getter(prim.delegate.as_ref(), &prim.id, name)
        }))
    }
}

fn params(prim: PrimHandle, fields: Vec<Token>, getter: ParamGetter) -> DataSource {
    DataSource::Container(Arc::new(Params {
        prim,
        fields,
        getter,
    }))
}

/// The camera parameters a legacy camera serves (`camera_param` names); others do not reach a
/// scene index.
pub fn camera_param_names() -> Vec<Token> {
    let t = tokens();
    vec![
        t.projection,
        t.horizontal_aperture,
        t.vertical_aperture,
        t.horizontal_aperture_offset,
        t.vertical_aperture_offset,
        t.focal_length,
        t.clipping_range,
        t.f_stop,
        t.focus_distance,
        t.shutter_open,
        t.shutter_close,
        t.exposure,
    ]
}

/// The light parameters a legacy light serves (`light_param` names); others do not reach a
/// scene index.
pub fn light_param_names() -> Vec<Token> {
    let t = tokens();
    vec![
        t.intensity,
        t.exposure,
        t.color,
        t.radius,
        t.angle,
        t.width,
        t.height,
        t.normalize,
        t.shadow_enable,
        t.texture_file,
    ]
}

fn material(network: Option<scene_delegate::MaterialNetwork>) -> ContainerHandle {
    let Some(network) = network else {
        return RetainedContainer::empty();
    };
    let connection = |node: Token, output: Token| {
        MaterialConnectionSchema::builder()
            .upstream_node_path(node)
            .upstream_node_output_name(output)
            .build()
    };
    let nodes = network.nodes.iter().map(|node| {
        let parameters = node.parameters.iter().map(|(name, value)| {
            (
                *name,
                RetainedContainer::data_source([(
                    tokens().value,
                    RetainedSampled::data_source(value.clone()),
                )]),
            )
        });
        let connections = node.connections.iter().map(|(input, upstream, output)| {
            (
                *input,
                RetainedVector::data_source(vec![DataSource::Container(connection(
                    *upstream, *output,
                ))]),
            )
        });
        let built = MaterialNodeSchema::builder()
            .node_identifier(node.identifier)
            .parameters(RetainedContainer::handle(parameters))
            .input_connections(RetainedContainer::handle(connections))
            .build();
        (node.name, DataSource::Container(built))
    });
    let terminals = network.terminals.iter().map(|(terminal, node, output)| {
        (*terminal, DataSource::Container(connection(*node, *output)))
    });
    let built = MaterialNetworkSchema::builder()
        .nodes(RetainedContainer::handle(nodes))
        .terminals(RetainedContainer::handle(terminals))
        .build();
    MaterialSchema::builder()
        .network(tokens().empty, built)
        .build()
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
