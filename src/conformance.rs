//! The emulation fidelity law, as a tool a porter runs on their own delegate.
//!
//! For every `SceneDelegate` method a render delegate calls and every prim:
//! `adapter(frontend(d)).m(id) == d.m(id)`. The delegate's prims are inserted into a
//! [`FrontRenderIndex`] (scene index emulation), the backend's
//! [`SceneIndexAdapterSceneDelegate`] answers the same calls from the resulting scene index,
//! and [`check`] reports every answer that differs, with both values.
//!
//! # What is compared, per prim class and type
//!
//! | prims | methods |
//! |---|---|
//! | every rprim | `transform`, `sample_transform`, `extent`, `visible`, `render_tag`, `material_id`, `instancer_id`, `primvar_descriptors` (each interpolation), and for each described primvar `get`, `sample_primvar`, `indexed_primvar` |
//! | `mesh` / `basisCurves` | also `mesh_topology` and `double_sided` / `basis_curves_topology` |
//! | `camera` | `transform`, `sample_transform`, `camera_param` for each name of [`camera_param_names`] |
//! | lights | `transform`, `sample_transform`, `light_param` for each name of [`light_param_names`] |
//! | `material` | `material_resource` |
//! | `instancer` | `transform`, `sample_transform`, `instancer_prototypes`, `instance_indices` per prototype, the primvars |
//! | other sprims and bprims | nothing: the legacy API gives their data no schema, so only the delegate answers |
//!
//! Values are compared exactly, by their debug form (so `NaN` equals `NaN` and `-0.0` differs
//! from `0.0`). The documented expansions, not findings: a mesh topology's empty scheme and
//! orientation are `none` and `rightHanded` (as [`MeshTopology`] documents), a material
//! network is compared as a map (nodes, parameters and connections in name order), and
//! `double_sided` is compared for meshes only: only the mesh schema has the field, and for
//! other rprims the adapter answers as Hydra's does (`true` for curves, `false` otherwise).
//!
//! # The descriptor rule
//!
//! A primvar the delegate does not list in `primvar_descriptors` does not exist downstream, as
//! in Hydra: emulation cannot ask for names it was not told. The checker probes the well-known
//! primvar names ([`WELL_KNOWN_PRIMVARS`]) and reports each one the delegate answers but does
//! not describe as [`FindingKind::Undescribed`], rather than leaving a silently empty value.

use std::fmt::Debug;

use hydra_core::legacy::scene_delegate::interpolations;
use hydra_core::legacy::translator::light_types;
use hydra_core::legacy::{
    DirtyBitsTranslator, MaterialNetwork, MeshTopology, PrimClass, SceneDelegate,
};
use hydra_core::path::Path;
use hydra_core::sync::Arc;
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;
use hydra_legacy_backend::SceneIndexAdapterSceneDelegate;
use hydra_legacy_frontend::data_source::{camera_param_names, light_param_names};
use hydra_legacy_frontend::{FrontRenderIndex, RenderIndexError};

/// Primvar names probed for the descriptor rule.
pub const WELL_KNOWN_PRIMVARS: [&str; 6] = [
    "points",
    "normals",
    "displayColor",
    "displayOpacity",
    "widths",
    "st",
];

/// One prim to check: its class, type and id, as the delegate would insert it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PrimToCheck {
    /// The class it is inserted as.
    pub class: PrimClass,
    /// Its type (`mesh`, `camera`, ...).
    pub ty: Token,
    /// Its id.
    pub id: Path,
}

impl PrimToCheck {
    /// A prim of `class` and `ty` at `id`.
    pub fn new(class: PrimClass, ty: Token, id: Path) -> PrimToCheck {
        PrimToCheck { class, ty, id }
    }
}

/// What a finding is about.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FindingKind {
    /// The emulated answer differs from the delegate's.
    Differs {
        /// The delegate's own answer.
        direct: String,
        /// The answer through emulation.
        emulated: String,
    },
    /// The delegate answers the primvar but does not list it in `primvar_descriptors`, so it
    /// does not exist downstream.
    Undescribed {
        /// The primvar.
        primvar: Token,
    },
}

/// One method whose emulated answer is not the delegate's.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Finding {
    /// The prim.
    pub id: Path,
    /// The method and its arguments beyond the id (`get(points)`).
    pub method: String,
    /// What differs.
    pub kind: FindingKind,
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.kind {
            FindingKind::Differs { direct, emulated } => write!(
                f,
                "{} {}: the delegate answers {direct}, emulation answers {emulated}",
                self.id, self.method
            ),
            FindingKind::Undescribed { primvar } => write!(
                f,
                "{} {}: the delegate serves primvar {primvar} but does not describe it in \
                 primvar_descriptors, so it does not exist downstream",
                self.id, self.method
            ),
        }
    }
}

/// What [`check`] found.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Report {
    /// Every difference, in prim order, then method order.
    pub findings: Vec<Finding>,
    /// How many method calls were compared.
    pub compared: usize,
}

impl Report {
    /// True when emulation answered every call as the delegate did.
    pub fn is_faithful(&self) -> bool {
        self.findings.is_empty()
    }
}

/// Why [`check`] could not run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ConformanceError {
    /// The prims could not be inserted (an id given twice, say).
    #[error("inserting the prims to check: {0}")]
    Insert(#[from] RenderIndexError),
}

/// Checks the fidelity law for `delegate` and `prims`; see the module docs.
pub fn check(
    delegate: Arc<dyn SceneDelegate>,
    prims: &[PrimToCheck],
) -> Result<Report, ConformanceError> {
    let front = FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()));
    for prim in prims {
        let (d, id) = (delegate.clone(), prim.id.clone());
        front.insert_prim(prim.class, prim.ty, d, id)?;
    }
    let scene = front.scene_index();
    let emulated = SceneIndexAdapterSceneDelegate::new(scene.as_ref());
    let mut report = Report::default();
    for prim in prims {
        Checker {
            direct: delegate.as_ref(),
            emulated: &emulated,
            id: &prim.id,
            report: &mut report,
        }
        .prim(prim);
    }
    Ok(report)
}

struct Checker<'a> {
    direct: &'a dyn SceneDelegate,
    emulated: &'a dyn SceneDelegate,
    id: &'a Path,
    report: &'a mut Report,
}

impl Checker<'_> {
    /// Compares one method's answers.
    fn same<T: Debug>(&mut self, method: impl Into<String>, ask: impl Fn(&dyn SceneDelegate) -> T) {
        let direct = format!("{:?}", ask(self.direct));
        let emulated = format!("{:?}", ask(self.emulated));
        self.report.compared += 1;
        if direct != emulated {
            self.report.findings.push(Finding {
                id: self.id.clone(),
                method: method.into(),
                kind: FindingKind::Differs { direct, emulated },
            });
        }
    }

    fn prim(&mut self, prim: &PrimToCheck) {
        let t = tokens();
        let id = self.id;
        match prim.class {
            PrimClass::Rprim => {
                self.transforms();
                self.same("extent", |d| d.extent(id));
                self.same("visible", |d| d.visible(id));
                if prim.ty == t.mesh {
                    self.same("double_sided", |d| d.double_sided(id));
                }
                self.same("render_tag", |d| d.render_tag(id));
                self.same("material_id", |d| d.material_id(id));
                self.same("instancer_id", |d| d.instancer_id(id));
                if prim.ty == t.mesh {
                    self.same("mesh_topology", |d| canonical(d.mesh_topology(id)));
                } else if prim.ty == t.basis_curves {
                    self.same("basis_curves_topology", |d| d.basis_curves_topology(id));
                }
                self.primvars();
            }
            PrimClass::Sprim if prim.ty == t.camera => {
                self.transforms();
                for name in camera_param_names() {
                    self.same(format!("camera_param({name})"), |d| {
                        d.camera_param(id, name)
                    });
                }
            }
            PrimClass::Sprim if light_types().contains(&prim.ty) => {
                self.transforms();
                for name in light_param_names() {
                    self.same(format!("light_param({name})"), |d| d.light_param(id, name));
                }
            }
            PrimClass::Sprim if prim.ty == t.material => {
                self.same("material_resource", |d| d.material_resource(id).map(as_map));
            }
            PrimClass::Instancer => {
                self.transforms();
                self.same("instancer_prototypes", |d| d.instancer_prototypes(id));
                for prototype in self.direct.instancer_prototypes(id) {
                    self.same(format!("instance_indices({prototype})"), |d| {
                        d.instance_indices(id, &prototype)
                    });
                }
                self.primvars();
            }
            PrimClass::Sprim | PrimClass::Bprim => {}
        }
    }

    fn transforms(&mut self) {
        let id = self.id;
        self.same("transform", |d| d.transform(id));
        self.same("sample_transform", |d| d.sample_transform(id));
    }

    fn primvars(&mut self) {
        let id = self.id;
        let mut described: Vec<Token> = Vec::new();
        for interpolation in interpolations() {
            self.same(format!("primvar_descriptors({interpolation})"), |d| {
                d.primvar_descriptors(id, interpolation)
            });
            described.extend(
                self.direct
                    .primvar_descriptors(id, interpolation)
                    .into_iter()
                    .map(|descriptor| descriptor.name),
            );
        }
        for &name in &described {
            self.same(format!("get({name})"), |d| d.get(id, name));
            self.same(format!("sample_primvar({name})"), |d| {
                d.sample_primvar(id, name)
            });
            self.same(format!("indexed_primvar({name})"), |d| {
                d.indexed_primvar(id, name)
            });
        }
        for name in WELL_KNOWN_PRIMVARS.map(Token::new) {
            let served = !matches!(self.direct.get(id, name), Value::Empty)
                || self.direct.indexed_primvar(id, name).is_some();
            if served && !described.contains(&name) {
                self.report.findings.push(Finding {
                    id: id.clone(),
                    method: format!("primvar_descriptors (for {name})"),
                    kind: FindingKind::Undescribed { primvar: name },
                });
            }
        }
    }
}

/// A topology with its documented defaults spelled out (an empty scheme is `none`, an empty
/// orientation `rightHanded`).
fn canonical(mut topology: MeshTopology) -> MeshTopology {
    let t = tokens();
    if topology.scheme.is_empty() {
        topology.scheme = t.none;
    }
    if topology.orientation.is_empty() {
        topology.orientation = t.right_handed;
    }
    topology
}

/// A network in name order: nodes, and each node's parameters and connections.
fn as_map(mut network: MaterialNetwork) -> MaterialNetwork {
    network.nodes.sort_by_key(|node| node.name);
    for node in &mut network.nodes {
        node.parameters.sort_by_key(|p| p.0);
        node.connections.sort_by_key(|c| c.0);
    }
    network.terminals.sort_by_key(|t| t.0);
    network
}
