//! The C++ peer's scenario: N cubes of 8 points and 6 quads (catmullClark) under groups of
//! 1,000, each with its own transform and two constant primvars beside the points, served by
//! a legacy [`Cubes`] delegate or as native prims ([`native_prims`]) with the same values.

use glam::{DMat4, DVec3, Vec3};
use hydra_core::data_source::DataSource;
use hydra_core::data_source::retained::{RetainedContainer, RetainedSampled};
use hydra_core::legacy::{MeshTopology, PrimvarDescriptor, SceneDelegate};
use hydra_core::path::Path;
use hydra_core::path_table::PathMap;
use hydra_core::scene_index::PrimEntry;
use hydra_core::schema::{
    MeshSchema, MeshTopologySchema, PrimvarSchema, PrimvarsSchema, XformSchema,
};
use hydra_core::sync::{Arc, RwLock, read};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;

/// The ids of `n` cubes: `/World/G{i / 1000}/Cube{i}`.
pub fn paths(n: usize) -> Vec<Path> {
    let world = Path::parse("/World").expect("a prim path");
    (0..n)
        .map(|i| {
            world
                .append_child(Token::new(&format!("G{}", i / 1000)))
                .and_then(|group| group.append_child(Token::new(&format!("Cube{i}"))))
                .expect("prim names")
        })
        .collect()
}

/// The transform of cube `i`: a translation along X.
fn transform(i: usize) -> DMat4 {
    DMat4::from_translation(DVec3::new(i as f64, 0.0, 0.0))
}

/// The legacy delegate of the scenario: shared topology and points, a transform per prim.
pub struct Cubes {
    transforms: RwLock<PathMap<DMat4>>,
    topology: MeshTopology,
    points: Value,
    color: Value,
    opacity: Value,
}

impl Cubes {
    /// The delegate of the cubes `paths` (cube `i` translated by `i` along X).
    pub fn new(paths: &[Path]) -> Cubes {
        let transforms = paths
            .iter()
            .enumerate()
            .map(|(i, p)| (p.clone(), transform(i)))
            .collect();
        Cubes {
            transforms: RwLock::new(transforms),
            topology: topology(),
            points: Value::from(points()),
            color: Value::Vec3f(Vec3::new(0.8, 0.2, 0.2)),
            opacity: Value::Float(1.0),
        }
    }
}

fn points() -> Vec<Vec3> {
    (0..8)
        .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
        .collect()
}

fn topology() -> MeshTopology {
    MeshTopology {
        scheme: tokens().catmull_clark,
        orientation: tokens().right_handed,
        face_vertex_counts: Arc::from(vec![4; 6]),
        face_vertex_indices: Arc::from(vec![
            0, 1, 3, 2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6, 0, 2, 6, 4, 1, 5, 7, 3,
        ]),
        hole_indices: Arc::from(Vec::new()),
    }
}

impl SceneDelegate for Cubes {
    fn transform(&self, id: &Path) -> DMat4 {
        read(&self.transforms)
            .get(id)
            .copied()
            .unwrap_or(DMat4::IDENTITY)
    }

    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        self.topology.clone()
    }

    fn get(&self, _id: &Path, key: Token) -> Value {
        let t = tokens();
        if key == t.points {
            self.points.clone()
        } else if key == t.display_color {
            self.color.clone()
        } else if key == t.display_opacity {
            self.opacity.clone()
        } else {
            Value::Empty
        }
    }

    fn primvar_descriptors(&self, _id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        let t = tokens();
        if interpolation == t.vertex {
            vec![PrimvarDescriptor::points()]
        } else if interpolation == t.constant {
            vec![
                PrimvarDescriptor {
                    name: t.display_color,
                    interpolation,
                    role: t.color,
                    indexed: false,
                },
                PrimvarDescriptor {
                    name: t.display_opacity,
                    interpolation,
                    role: Token::empty(),
                    indexed: false,
                },
            ]
        } else {
            Vec::new()
        }
    }
}

/// The same cubes as native prims (data built here, before anything is timed).
pub fn native_prims(paths: &[Path]) -> Vec<PrimEntry> {
    let t = tokens();
    let topology = topology();
    let mesh: DataSource = MeshSchema::builder()
        .topology(
            MeshTopologySchema::builder()
                .face_vertex_counts(topology.face_vertex_counts.clone())
                .face_vertex_indices(topology.face_vertex_indices.clone())
                .orientation(topology.orientation)
                .build(),
        )
        .subdivision_scheme(topology.scheme)
        .build()
        .into();
    let constant = |value: Value, role: Token| {
        PrimvarSchema::builder()
            .primvar_value(RetainedSampled::handle(value))
            .interpolation(t.constant)
            .role(role)
            .build()
    };
    let primvars: DataSource = PrimvarsSchema::builder()
        .primvar(
            t.points,
            PrimvarSchema::builder()
                .primvar_value(RetainedSampled::handle(Value::from(points())))
                .interpolation(t.vertex)
                .role(t.point)
                .build(),
        )
        .primvar(
            t.display_color,
            constant(Value::Vec3f(Vec3::new(0.8, 0.2, 0.2)), t.color),
        )
        .primvar(
            t.display_opacity,
            constant(Value::Float(1.0), Token::empty()),
        )
        .build()
        .into();
    paths
        .iter()
        .enumerate()
        .map(|(i, path)| {
            let xform = XformSchema::builder()
                .matrix(RetainedSampled::handle(Value::Matrix4d(transform(i))))
                .build();
            let data = RetainedContainer::handle([
                (t.xform, DataSource::Container(xform)),
                (t.mesh, mesh.clone()),
                (t.primvars, primvars.clone()),
            ]);
            PrimEntry::new(path.clone(), t.mesh, Some(data))
        })
        .collect()
}
