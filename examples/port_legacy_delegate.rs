//! Porting a legacy delegate to the scene-index world one piece at a time, with the same old
//! render delegate consuming the result at every step.
//!
//! - Step 0: everything is legacy. The delegate's two meshes and its material are inserted
//!   into the front render index; the fidelity law is checked first (`hydra::conformance`).
//! - Step 1: transforms are ported: each mesh is inserted with its `xform` as native data,
//!   which wins over the delegate's `transform`; editing it later re-syncs only the transform.
//! - Step 2: meshes are ported: they live in a native scene index; the legacy delegate keeps
//!   only the material.
//!
//! Each step syncs the same state into the same render delegate; the example asserts it.
//! Run: `cargo run --example port_legacy_delegate`.

use hydra::conformance::{self, PrimToCheck};
use hydra::core::data_source::ContainerHandle;
use hydra::core::data_source::retained::RetainedContainer;
use hydra::core::schema::{
    MaterialBindingSchema, MaterialBindingsSchema, MeshSchema, MeshTopologySchema, PrimvarSchema,
    PrimvarsSchema, XformSchema,
};
use hydra::prelude::*;

/// The legacy application's delegate: two meshes bound to one material.
struct Shapes {
    /// Whether the meshes are still served by this delegate (step 2 ports them away).
    serves_meshes: bool,
}

const MESHES: [(&str, f64); 2] = [("/World/Ground", 0.0), ("/World/Box", 2.5)];

fn material() -> Path {
    Path::parse("/Looks/Clay").expect("path")
}

fn offset(id: &Path) -> f64 {
    MESHES
        .iter()
        .find(|(path, _)| id.to_string() == *path)
        .map_or(0.0, |(_, x)| *x)
}

fn quad() -> MeshTopology {
    MeshTopology {
        face_vertex_counts: Arc::from(vec![4]),
        face_vertex_indices: Arc::from(vec![0, 1, 2, 3]),
        ..MeshTopology::default()
    }
}

fn corners(id: &Path) -> Vec<Vec3> {
    let x = offset(id) as f32;
    vec![
        Vec3::new(x, 0.0, 0.0),
        Vec3::new(x + 1.0, 0.0, 0.0),
        Vec3::new(x + 1.0, 1.0, 0.0),
        Vec3::new(x, 1.0, 0.0),
    ]
}

fn transform_of(id: &Path) -> DMat4 {
    DMat4::from_translation(DVec3::new(0.0, offset(id), 0.0))
}

impl SceneDelegate for Shapes {
    fn transform(&self, id: &Path) -> DMat4 {
        transform_of(id)
    }
    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        quad()
    }
    fn material_id(&self, _id: &Path) -> Option<Path> {
        self.serves_meshes.then(material)
    }
    fn get(&self, id: &Path, key: Token) -> Value {
        if key == tokens().points {
            Value::from(corners(id))
        } else {
            Value::Empty
        }
    }
    fn primvar_descriptors(&self, _id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        let t = tokens();
        if interpolation != t.vertex {
            return Vec::new();
        }
        vec![PrimvarDescriptor::points()]
    }
    fn material_resource(&self, _id: &Path) -> Option<MaterialNetwork> {
        Some(MaterialNetwork {
            nodes: vec![MaterialNode {
                name: Token::new("Surface"),
                identifier: Token::new("UsdPreviewSurface"),
                parameters: vec![(Token::new("roughness"), Value::Float(0.8))],
                connections: Vec::new(),
            }],
            terminals: vec![(
                Token::new("surface"),
                Token::new("Surface"),
                Token::new("surface"),
            )],
        })
    }
}

fn ported_xform(matrix: DMat4) -> ContainerHandle {
    RetainedContainer::handle([(
        tokens().xform,
        XformSchema::builder()
            .matrix(matrix)
            .reset_xform_stack(true)
            .build()
            .into(),
    )])
}

/// A mesh as native data: what the ported code hands the scene index directly.
fn native_mesh(id: &Path) -> ContainerHandle {
    let t = tokens();
    let topology = quad();
    RetainedContainer::handle([
        (
            t.xform,
            XformSchema::builder()
                .matrix(transform_of(id))
                .build()
                .into(),
        ),
        (
            t.mesh,
            MeshSchema::builder()
                .topology(
                    MeshTopologySchema::builder()
                        .face_vertex_counts(topology.face_vertex_counts)
                        .face_vertex_indices(topology.face_vertex_indices)
                        .build(),
                )
                .build()
                .into(),
        ),
        (
            t.primvars,
            PrimvarsSchema::builder()
                .primvar(
                    t.points,
                    PrimvarSchema::builder()
                        .primvar_value(Value::from(corners(id)))
                        .interpolation(t.vertex)
                        .role(t.point)
                        .build(),
                )
                .build()
                .into(),
        ),
        (
            t.material_bindings,
            MaterialBindingsSchema::builder()
                .binding(
                    t.empty,
                    MaterialBindingSchema::builder().path(material()).build(),
                )
                .build()
                .into(),
        ),
    ])
}

fn paths() -> Vec<Path> {
    MESHES
        .iter()
        .map(|(path, _)| Path::parse(path).expect("path"))
        .collect()
}

/// Runs one step: builds the pipeline the step describes, syncs, returns what the render
/// delegate holds.
fn step(step: u8) -> (ReferenceRenderDelegate, hydra::backend::ReferenceScene) {
    let renderer = ReferenceRenderDelegate::new();
    let native = RetainedSceneIndex::new();
    let pipeline = Pipeline::builder()
        .render_delegate(Arc::new(renderer.clone()))
        .native(native.clone())
        .build();
    let delegate = Arc::new(Shapes {
        serves_meshes: step < 2,
    });
    let front = pipeline.front();
    front
        .insert_sprim(tokens().material, delegate.clone(), material())
        .expect("new id");
    for id in paths() {
        match step {
            0 => front.insert_rprim(tokens().mesh, delegate.clone(), id),
            1 => front.insert_rprim_with_data(
                tokens().mesh,
                delegate.clone(),
                id.clone(),
                ported_xform(transform_of(&id)),
            ),
            _ => {
                native.add_prims(vec![PrimEntry::new(
                    id.clone(),
                    tokens().mesh,
                    Some(native_mesh(&id)),
                )]);
                Ok(())
            }
        }
        .expect("new id");
    }
    let stats = pipeline.sync();
    assert!(stats.failed.is_empty(), "{:?}", stats.failed);
    assert_eq!(stats.rprims, 2);
    (renderer.clone(), renderer.snapshot())
}

fn main() {
    // Before porting: emulation loses nothing this delegate answers.
    let mut prims: Vec<PrimToCheck> = paths()
        .into_iter()
        .map(|id| PrimToCheck::new(PrimClass::Rprim, tokens().mesh, id))
        .collect();
    prims.push(PrimToCheck::new(
        PrimClass::Sprim,
        tokens().material,
        material(),
    ));
    let report = conformance::check(
        Arc::new(Shapes {
            serves_meshes: true,
        }),
        &prims,
    )
    .expect("distinct ids");
    assert!(report.is_faithful(), "{:?}", report.findings);
    println!(
        "step 0: the fidelity law holds ({} calls compared)",
        report.compared
    );

    let (_, legacy) = step(0);
    for n in 1..=2 {
        let (_, ported) = step(n);
        assert_eq!(
            ported.geometry, legacy.geometry,
            "step {n} syncs what step 0 synced"
        );
        assert_eq!(ported.states, legacy.states, "step {n} keeps the material");
        println!(
            "step {n}: the render delegate holds the same {} meshes",
            ported.geometry.len()
        );
    }

    // Editing a ported field re-syncs that field only.
    let renderer = ReferenceRenderDelegate::new();
    let pipeline = Pipeline::builder()
        .render_delegate(Arc::new(renderer.clone()))
        .build();
    let delegate = Arc::new(Shapes {
        serves_meshes: true,
    });
    let ground = paths()[0].clone();
    pipeline
        .front()
        .insert_rprim_with_data(
            tokens().mesh,
            delegate,
            ground.clone(),
            ported_xform(transform_of(&ground)),
        )
        .expect("new id");
    pipeline.sync();
    renderer.take_log();
    let moved = DMat4::from_translation(DVec3::new(0.0, 0.0, 4.0));
    pipeline
        .front()
        .set_ported_data(
            &ground,
            Some(ported_xform(moved)),
            LocatorSet::from(XformSchema::default_locator()),
        )
        .expect("inserted");
    pipeline.sync();
    assert_eq!(
        renderer.take_log(),
        [(ground.clone(), RprimDirtyBits::TRANSFORM.bits())]
    );
    assert_eq!(renderer.snapshot().geometry[&ground].transform, moved);
    println!("editing the ported transform re-synced {ground} with DirtyTransform only");
}

#[test]
fn example_runs() {
    main();
}
