//! The `SceneDelegate` pull API that old-style code implements and old-style render delegates
//! call.
//!
//! Every method has a default (identity transform, empty topology, visible, no material, ...),
//! so a delegate implements only what its scene has. Ids are prim paths. Time-sampled variants
//! return `(shutter offset, value)` pairs, sorted by offset; the defaults sample once at 0.
//!
//! **Thread safety:** delegates are `Send + Sync` and may be called from several threads at once
//! (the backend syncs prims in parallel, the frontend's data sources are read from any thread).

use glam::{DMat4, DVec3};

use crate::path::Path;
use crate::sync::Arc;
use crate::token::Token;
use crate::tokens::tokens;
use crate::value::Value;

/// Mesh topology as the old API hands it out.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct MeshTopology {
    /// `catmullClark`, `loop`, `bilinear` or `none` (empty means `none`).
    pub scheme: Token,
    /// `rightHanded` or `leftHanded` (empty means `rightHanded`).
    pub orientation: Token,
    /// Vertices per face.
    pub face_vertex_counts: Arc<[i32]>,
    /// Point index of each face vertex.
    pub face_vertex_indices: Arc<[i32]>,
    /// Faces that are holes.
    pub hole_indices: Arc<[i32]>,
}

/// Curve topology as the old API hands it out.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct BasisCurvesTopology {
    /// `linear` or `cubic`.
    pub curve_type: Token,
    /// `bezier`, `bspline` or `catmullRom`.
    pub basis: Token,
    /// `nonperiodic`, `periodic` or `pinned`.
    pub wrap: Token,
    /// Vertices per curve.
    pub curve_vertex_counts: Arc<[i32]>,
    /// Optional point indices.
    pub curve_indices: Arc<[i32]>,
}

/// One primvar a prim has, as `GetPrimvarDescriptors` reports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PrimvarDescriptor {
    /// The primvar name (`points`, `displayColor`, ...).
    pub name: Token,
    /// `constant`, `uniform`, `varying`, `vertex`, `faceVarying` or `instance`.
    pub interpolation: Token,
    /// `point`, `normal`, `color`, ... or empty.
    pub role: Token,
    /// True if [`SceneDelegate::indexed_primvar`] serves it.
    pub indexed: bool,
}

impl PrimvarDescriptor {
    /// The `points` primvar every mesh has: vertex interpolation, role `point`, not indexed.
    pub fn points() -> Self {
        let t = tokens();
        Self {
            name: t.points,
            interpolation: t.vertex,
            role: t.point,
            indexed: false,
        }
    }

    /// What [`SceneDelegate::primvar_descriptors`] answers for a mesh whose only primvar is
    /// `points`: [`PrimvarDescriptor::points`] for `vertex`, nothing for the others.
    pub fn points_only(interpolation: Token) -> Vec<PrimvarDescriptor> {
        if interpolation == tokens().vertex {
            vec![PrimvarDescriptor::points()]
        } else {
            Vec::new()
        }
    }
}

/// A shading node of a material network.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialNode {
    /// The node's name within the network.
    pub name: Token,
    /// The shader identifier (`UsdPreviewSurface`).
    pub identifier: Token,
    /// Parameter values.
    pub parameters: Vec<(Token, Value)>,
    /// Input name → (upstream node name, upstream output name).
    pub connections: Vec<(Token, Token, Token)>,
}

/// A material network: nodes and terminals (`surface` → (node, output)).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct MaterialNetwork {
    /// The nodes.
    pub nodes: Vec<MaterialNode>,
    /// Terminal name → (node name, output name).
    pub terminals: Vec<(Token, Token, Token)>,
}

/// The old pull API; see the module docs.
#[doc(alias = "HdSceneDelegate")]
pub trait SceneDelegate: Send + Sync {
    /// World transform of `id` at the current time.
    #[doc(alias = "GetTransform")]
    fn transform(&self, _id: &Path) -> DMat4 {
        DMat4::IDENTITY
    }

    /// Transform samples over the shutter; defaults to one sample of [`transform`](Self::transform).
    #[doc(alias = "SampleTransform")]
    fn sample_transform(&self, id: &Path) -> Vec<(f32, DMat4)> {
        vec![(0.0, self.transform(id))]
    }

    /// Mesh topology.
    #[doc(alias = "GetMeshTopology")]
    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        MeshTopology::default()
    }

    /// Curve topology.
    #[doc(alias = "GetBasisCurvesTopology")]
    fn basis_curves_topology(&self, _id: &Path) -> BasisCurvesTopology {
        BasisCurvesTopology::default()
    }

    /// Local bounds, if known.
    #[doc(alias = "GetExtent")]
    fn extent(&self, _id: &Path) -> Option<(DVec3, DVec3)> {
        None
    }

    /// Visibility.
    #[doc(alias = "GetVisible")]
    fn visible(&self, _id: &Path) -> bool {
        true
    }

    /// Double-sidedness.
    #[doc(alias = "GetDoubleSided")]
    fn double_sided(&self, _id: &Path) -> bool {
        false
    }

    /// Render tag (purpose): `geometry`, `render`, `proxy`, `guide`.
    #[doc(alias = "GetRenderTag")]
    fn render_tag(&self, _id: &Path) -> Token {
        tokens().geometry
    }

    /// The bound material.
    #[doc(alias = "GetMaterialId")]
    fn material_id(&self, _id: &Path) -> Option<Path> {
        None
    }

    /// The instancer instancing `id`.
    #[doc(alias = "GetInstancerId")]
    fn instancer_id(&self, _id: &Path) -> Option<Path> {
        None
    }

    /// The prototypes of instancer `id`.
    #[doc(alias = "GetInstancerPrototypes")]
    fn instancer_prototypes(&self, _id: &Path) -> Vec<Path> {
        Vec::new()
    }

    /// The instances of `prototype` drawn by instancer `id`.
    #[doc(alias = "GetInstanceIndices")]
    fn instance_indices(&self, _id: &Path, _prototype: &Path) -> Arc<[i32]> {
        Arc::from(Vec::new())
    }

    /// A named value: primvars, or anything else the delegate serves. For an indexed primvar,
    /// its flattened values (as UsdImaging's delegate answers), with the indices applied.
    ///
    /// **Primvars go through the descriptors:** emulation serves (and a scene index shows)
    /// only the primvars [`primvar_descriptors`](Self::primvar_descriptors) lists, as in
    /// Hydra; one the delegate answers here but does not describe does not exist downstream.
    /// `hydra::conformance::check` reports such a primvar.
    #[doc(alias = "Get")]
    fn get(&self, _id: &Path, _key: Token) -> Value {
        Value::Empty
    }

    /// Samples of a primvar over the shutter; defaults to one sample of [`get`](Self::get).
    #[doc(alias = "SamplePrimvar")]
    fn sample_primvar(&self, id: &Path, key: Token) -> Vec<(f32, Value)> {
        vec![(0.0, self.get(id, key))]
    }

    /// An indexed primvar's unique values and indices.
    #[doc(alias = "GetIndexedPrimvar")]
    fn indexed_primvar(&self, _id: &Path, _key: Token) -> Option<(Value, Arc<[i32]>)> {
        None
    }

    /// The primvars of `id` with the given interpolation.
    #[doc(alias = "GetPrimvarDescriptors")]
    fn primvar_descriptors(&self, _id: &Path, _interpolation: Token) -> Vec<PrimvarDescriptor> {
        Vec::new()
    }

    /// A camera parameter (`focalLength`, `projection`, `clippingRange`, ...).
    #[doc(alias = "GetCameraParamValue")]
    fn camera_param(&self, _id: &Path, _name: Token) -> Value {
        Value::Empty
    }

    /// A light parameter (`intensity`, `color`, ...).
    #[doc(alias = "GetLightParamValue")]
    fn light_param(&self, _id: &Path, _name: Token) -> Value {
        Value::Empty
    }

    /// The material network of material `id`.
    #[doc(alias = "GetMaterialResource")]
    fn material_resource(&self, _id: &Path) -> Option<MaterialNetwork> {
        None
    }
}

/// Interpolations in the order primvar descriptors are gathered.
pub fn interpolations() -> [Token; 6] {
    let t = tokens();
    [
        t.constant,
        t.uniform,
        t.varying,
        t.vertex,
        t.face_varying,
        t.instance,
    ]
}
