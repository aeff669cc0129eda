//! `SceneIndexAdapterSceneDelegate`: any scene index answering the old pull API.
//!
//! Every method reads the prim's data sources through the schemas (a single field through the
//! schema's reader, `VisibilitySchema::read(&prim).visibility(0.0)`, the prim's
//! locator-addressed read `ContainerDataSource::sample_at`; a mesh topology, a
//! transform and a primvar's value through the container's group reads,
//! `ContainerDataSource::sample_mesh_topology`, `sample_transform` and
//! `sample_primvar_value`), with the
//! defaults of Hydra's `HdSceneIndexAdapterSceneDelegate`: identity transform, `none` scheme and
//! `rightHanded` orientation, visible, `geometry` render tag, no material, single-sided meshes
//! (basis curves are always double-sided). Transforms are read as given: the input must be
//! flattened (the backend pipelines put a flattening scene index in front). Nothing is cached
//! beyond one prim: the adapter a prim's sync uses holds that prim (looked up once, not once per
//! call); the scene index's data sources decide what else is cheap.

use std::borrow::Cow;

use glam::{DMat4, DVec3};
use hydra_core::data_source::{ContainerHandle, locate};
use hydra_core::legacy::{
    BasisCurvesTopology, MaterialNetwork, MaterialNode, MeshTopology, PrimvarDescriptor,
    SceneDelegate,
};
use hydra_core::locator::Locator;
use hydra_core::path::Path;
use hydra_core::scene_index::{Prim, SceneIndex};
use hydra_core::schema::{
    BasisCurvesTopologySchema, ExtentSchema, InstancedBySchema, InstancerTopologySchema,
    MaterialBindingsSchema, MaterialConnectionSchema, MaterialNodeSchema, MaterialSchema,
    MeshSchema, PrimvarsSchema, PurposeSchema, VisibilitySchema, XformSchema,
};
use hydra_core::sync::Arc;
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;

/// Serves the `SceneDelegate` API from a scene index; see the module docs.
///
/// It borrows the scene index. [`SceneIndexAdapterSceneDelegate::for_prim`] makes the one a
/// prim's sync uses: that prim is looked up once and its data container answers every call
/// about it (a sync asks a dozen questions of its own prim); calls about other prims (a bound
/// material, an instancer) look those up.
pub struct SceneIndexAdapterSceneDelegate<'a> {
    scene: &'a dyn SceneIndex,
    current: Option<(&'a Path, Prim)>,
}

impl<'a> SceneIndexAdapterSceneDelegate<'a> {
    /// Reads from `scene`, looking each prim up on each call.
    pub fn new(scene: &'a dyn SceneIndex) -> SceneIndexAdapterSceneDelegate<'a> {
        SceneIndexAdapterSceneDelegate {
            scene,
            current: None,
        }
    }

    /// Reads from `scene` for the sync of prim `id`, whose prim is looked up now, once.
    pub fn for_prim(scene: &'a dyn SceneIndex, id: &'a Path) -> SceneIndexAdapterSceneDelegate<'a> {
        SceneIndexAdapterSceneDelegate {
            scene,
            current: Some((id, scene.prim(id))),
        }
    }

    /// The scene index read.
    pub fn scene(&self) -> &'a dyn SceneIndex {
        self.scene
    }

    /// The type and data of `id`: the prim being synced is borrowed (a handle cloned and
    /// dropped per call is two atomic operations), others are looked up.
    fn prim(&self, id: &Path) -> (Token, Option<Cow<'_, ContainerHandle>>) {
        match &self.current {
            Some((current, prim)) if *current == id => {
                (prim.ty, prim.data.as_ref().map(Cow::Borrowed))
            }
            _ => {
                let prim = self.scene.prim(id);
                (prim.ty, prim.data.map(Cow::Owned))
            }
        }
    }

    fn data(&self, id: &Path) -> Option<Cow<'_, ContainerHandle>> {
        self.prim(id).1
    }

    fn value_at(&self, id: &Path, locator: &[Token]) -> Value {
        self.data(id)
            .and_then(|data| locate(&data, &Locator::new(locator)))
            .and_then(|found| found.as_sampled().map(|s| s.value(0.0)))
            .unwrap_or_default()
    }
}

fn ints(value: Option<Result<Arc<[i32]>, hydra_core::data_source::DataSourceError>>) -> Arc<[i32]> {
    value
        .and_then(Result::ok)
        .unwrap_or_else(|| Arc::from(Vec::new()))
}

impl SceneDelegate for SceneIndexAdapterSceneDelegate<'_> {
    fn transform(&self, id: &Path) -> DMat4 {
        self.data(id)
            .and_then(|data| data.sample_transform(0.0))
            .unwrap_or(DMat4::IDENTITY)
    }

    fn sample_transform(&self, id: &Path) -> Vec<(f32, DMat4)> {
        let Some(matrix) = self
            .data(id)
            .and_then(|data| XformSchema::from_prim(&data))
            .and_then(|x| x.matrix())
        else {
            return vec![(0.0, DMat4::IDENTITY)];
        };
        let times = matrix
            .sample_times(f32::MIN, f32::MAX)
            .map(|t| t.to_vec())
            .unwrap_or_else(|| vec![0.0]);
        times
            .into_iter()
            .filter_map(|t| matrix.value(t).ok().map(|m| (t, m)))
            .collect()
    }

    fn mesh_topology(&self, id: &Path) -> MeshTopology {
        // One group read: a container holding the topology whole (a legacy prim) answers it
        // with no `Value` per field.
        self.data(id)
            .and_then(|data| data.sample_mesh_topology())
            .unwrap_or_default()
    }

    fn basis_curves_topology(&self, id: &Path) -> BasisCurvesTopology {
        let Some(topology) = self
            .data(id)
            .and_then(|data| BasisCurvesTopologySchema::from_prim(&data))
        else {
            return BasisCurvesTopology::default();
        };
        let token = |t: Option<hydra_core::data_source::TypedSampled<Token>>, default: Token| {
            t.and_then(|t| t.value(0.0).ok()).unwrap_or(default)
        };
        BasisCurvesTopology {
            curve_type: token(topology.type_(), tokens().linear),
            basis: token(topology.basis(), tokens().bezier),
            wrap: token(topology.wrap(), tokens().nonperiodic),
            curve_vertex_counts: ints(topology.curve_vertex_counts().map(|v| v.value(0.0))),
            curve_indices: ints(topology.curve_indices().map(|v| v.value(0.0))),
        }
    }

    fn extent(&self, id: &Path) -> Option<(DVec3, DVec3)> {
        let data = self.data(id)?;
        let extent = ExtentSchema::read(&data);
        Some((extent.min(0.0)?, extent.max(0.0)?))
    }

    fn visible(&self, id: &Path) -> bool {
        self.data(id)
            .and_then(|data| VisibilitySchema::read(&data).visibility(0.0))
            .unwrap_or(true)
    }

    fn double_sided(&self, id: &Path) -> bool {
        let (ty, data) = self.prim(id);
        if ty == tokens().basis_curves {
            return true;
        }
        data.and_then(|data| MeshSchema::read(&data).double_sided(0.0))
            .unwrap_or(false)
    }

    fn render_tag(&self, id: &Path) -> Token {
        self.data(id)
            .and_then(|data| PurposeSchema::read(&data).purpose(0.0))
            .unwrap_or(tokens().geometry)
    }

    fn material_id(&self, id: &Path) -> Option<Path> {
        let bindings = MaterialBindingsSchema::from_prim(&*self.data(id)?)?;
        bindings.binding(tokens().empty)?.path()?.value(0.0).ok()
    }

    fn instancer_id(&self, id: &Path) -> Option<Path> {
        let paths = InstancedBySchema::read(&*self.data(id)?).paths(0.0)?;
        paths.first().cloned()
    }

    fn instancer_prototypes(&self, id: &Path) -> Vec<Path> {
        self.data(id)
            .and_then(|data| InstancerTopologySchema::read(&data).prototypes(0.0))
            .map(|p| p.to_vec())
            .unwrap_or_default()
    }

    fn instance_indices(&self, id: &Path, prototype: &Path) -> Arc<[i32]> {
        let Some(topology) = self
            .data(id)
            .and_then(|data| InstancerTopologySchema::from_prim(&data))
        else {
            return Arc::from(Vec::new());
        };
        let prototypes = topology
            .prototypes()
            .and_then(|p| p.value(0.0).ok())
            .unwrap_or_else(|| Arc::from(Vec::new()));
        prototypes
            .iter()
            .position(|p| p == prototype)
            .and_then(|i| topology.instance_indices_for(i))
            .and_then(|v| v.value(0.0).ok())
            .unwrap_or_else(|| Arc::from(Vec::new()))
    }

    fn get(&self, id: &Path, key: Token) -> Value {
        // A group read: a primvar's value de-indexed (a legacy prim's plain one is its
        // delegate's `get`, no field read).
        match self.data(id) {
            Some(data) => data.sample_primvar_value(key, 0.0),
            None => Value::Empty,
        }
    }

    fn sample_primvar(&self, id: &Path, key: Token) -> Vec<(f32, Value)> {
        let Some(value) = self
            .data(id)
            .and_then(|data| PrimvarsSchema::from_prim(&data))
            .and_then(|p| p.primvar(key))
            .and_then(|p| p.value())
        else {
            return vec![(0.0, Value::Empty)];
        };
        let times = value
            .sample_times(f32::MIN, f32::MAX)
            .map(|t| t.to_vec())
            .unwrap_or_else(|| vec![0.0]);
        times.into_iter().map(|t| (t, value.value(t))).collect()
    }

    fn indexed_primvar(&self, id: &Path, key: Token) -> Option<(Value, Arc<[i32]>)> {
        let primvar = PrimvarsSchema::from_prim(&*self.data(id)?)?.primvar(key)?;
        if !primvar.is_indexed() {
            return None;
        }
        Some((
            primvar.indexed_value()?.value(0.0),
            primvar.indices()?.value(0.0).ok()?,
        ))
    }

    fn primvar_descriptors(&self, id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        let Some(primvars) = self
            .data(id)
            .and_then(|data| PrimvarsSchema::from_prim(&data))
        else {
            return Vec::new();
        };
        primvars
            .names()
            .into_iter()
            .filter_map(|name| {
                let primvar = primvars.primvar(name)?;
                let own = primvar.interpolation().and_then(|i| i.value(0.0).ok())?;
                (own == interpolation).then(|| PrimvarDescriptor {
                    name,
                    interpolation,
                    role: primvar
                        .role()
                        .and_then(|r| r.value(0.0).ok())
                        .unwrap_or_default(),
                    indexed: primvar.is_indexed(),
                })
            })
            .collect()
    }

    fn camera_param(&self, id: &Path, name: Token) -> Value {
        self.value_at(id, &[tokens().camera, name])
    }

    fn light_param(&self, id: &Path, name: Token) -> Value {
        self.value_at(id, &[tokens().light, name])
    }

    fn material_resource(&self, id: &Path) -> Option<MaterialNetwork> {
        let network = MaterialSchema::from_prim(&*self.data(id)?)?.network_for(&[])?;
        let nodes_container = network.nodes()?.as_container()?.clone();
        let mut nodes = Vec::new();
        for name in nodes_container.names() {
            let Some(node) = network.node(name) else {
                continue;
            };
            let parameters = node
                .parameters()
                .and_then(|p| p.as_container().cloned())
                .map(|p| {
                    p.names()
                        .into_iter()
                        .filter_map(|param| Some((param, node.parameter_value(param)?.value(0.0))))
                        .collect()
                })
                .unwrap_or_default();
            nodes.push(MaterialNode {
                name,
                identifier: node
                    .node_identifier()
                    .and_then(|i| i.value(0.0).ok())
                    .unwrap_or_default(),
                parameters,
                connections: input_connections(&node),
            });
        }
        let terminals = network
            .terminals()
            .and_then(|t| t.as_container().cloned())
            .map(|t| {
                t.names()
                    .into_iter()
                    .filter_map(|terminal| {
                        let connection = network.terminal(terminal)?;
                        let node = connection.upstream_node_path()?.value(0.0).ok()?;
                        let output = connection
                            .upstream_node_output_name()
                            .and_then(|o| o.value(0.0).ok())
                            .unwrap_or_default();
                        Some((terminal, node, output))
                    })
                    .collect()
            })
            .unwrap_or_default();
        Some(MaterialNetwork { nodes, terminals })
    }
}

/// A node's input connections as the old API lists them: `(input, upstream node, output)`, in
/// the inputs' order, each input's connections in their order.
fn input_connections(node: &MaterialNodeSchema) -> Vec<(Token, Token, Token)> {
    let Some(inputs) = node
        .input_connections()
        .and_then(|c| c.as_container().cloned())
    else {
        return Vec::new();
    };
    let mut connections = Vec::new();
    for input in inputs.names() {
        let Some(vector) = node.input_connection(input) else {
            continue;
        };
        for index in 0..vector.len() {
            let Some(connection) = vector
                .element(index)
                .and_then(|e| e.as_container().cloned())
                .map(MaterialConnectionSchema::new)
            else {
                continue;
            };
            let Some(upstream) = connection
                .upstream_node_path()
                .and_then(|n| n.value(0.0).ok())
            else {
                continue;
            };
            let output = connection
                .upstream_node_output_name()
                .and_then(|o| o.value(0.0).ok())
                .unwrap_or_default();
            connections.push((input, upstream, output));
        }
    }
    connections
}
