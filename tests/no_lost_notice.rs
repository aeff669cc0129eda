//! The central property of the project: **no notice is ever lost**.
//!
//! Random sequences of edits on a legacy input (a `SceneDelegate` whose data changes, announced
//! with dirty bits) and a native input (a retained scene index: add, resync with new data,
//! spurious dirt, remove, rename), with and without notice batching, each followed by a sync of
//! the mixed pipeline (`hydra::pipeline::MixedPipeline`). After every sync:
//! - what the reference render delegate holds equals what a fresh pipeline, built from the same
//!   final scene and fully synced, holds;
//! - no prim was synced with empty bits;
//! - no prim that the step did not touch was re-synced.

use std::collections::{BTreeMap, BTreeSet};

use glam::{DMat4, DVec3, Vec3};
use hydra::core::data_source::retained::RetainedContainer;
use hydra::core::data_source::{ContainerHandle, DataSource};
use hydra::core::legacy::{MeshTopology, PrimvarDescriptor, RprimDirtyBits, SceneDelegate};
use hydra::core::locator::Locator;
use hydra::core::path::Path;
use hydra::core::scene_index::{DirtiedEntry, PrimEntry};
use hydra::core::schema::{
    MaterialBindingSchema, MaterialBindingsSchema, MeshSchema, MeshTopologySchema, PrimvarSchema,
    PrimvarsSchema, VisibilitySchema, XformSchema,
};
use hydra::core::sync::{Arc, Mutex, lock};
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::core::value::Value;
use hydra::pipeline::MixedPipeline;
use proptest::prelude::*;

#[derive(Clone, Debug, PartialEq)]
struct Data {
    x: f64,
    points: f32,
    visible: bool,
    faces: i32,
    material: Option<u8>,
}

fn points(data: &Data) -> Value {
    Value::from(vec![Vec3::splat(data.points); 4])
}

fn topology(data: &Data) -> (Arc<[i32]>, Arc<[i32]>) {
    (
        Arc::from(vec![4; data.faces as usize]),
        Arc::from((0..4 * data.faces).map(|i| i % 4).collect::<Vec<_>>()),
    )
}

fn material(data: &Data) -> Option<Path> {
    data.material
        .map(|m| Path::parse(&format!("/Looks/M{m}")).unwrap())
}

/// A legacy delegate whose answers the test changes, then announces with dirty bits.
#[derive(Default)]
struct Scripted {
    prims: Mutex<BTreeMap<Path, Data>>,
}

impl Scripted {
    fn data(&self, id: &Path) -> Data {
        lock(&self.prims)
            .get(id)
            .cloned()
            .expect("a prim the delegate serves")
    }
}

impl SceneDelegate for Scripted {
    fn transform(&self, id: &Path) -> DMat4 {
        DMat4::from_translation(DVec3::new(self.data(id).x, 0.0, 0.0))
    }
    fn mesh_topology(&self, id: &Path) -> MeshTopology {
        let (face_vertex_counts, face_vertex_indices) = topology(&self.data(id));
        MeshTopology {
            face_vertex_counts,
            face_vertex_indices,
            ..MeshTopology::default()
        }
    }
    fn visible(&self, id: &Path) -> bool {
        self.data(id).visible
    }
    fn material_id(&self, id: &Path) -> Option<Path> {
        material(&self.data(id))
    }
    fn get(&self, id: &Path, key: Token) -> Value {
        if key == tokens().points {
            points(&self.data(id))
        } else {
            Value::Empty
        }
    }
    fn primvar_descriptors(&self, _id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        if interpolation != tokens().vertex {
            return Vec::new();
        }
        vec![PrimvarDescriptor {
            name: tokens().points,
            interpolation,
            role: tokens().point,
            indexed: false,
        }]
    }
}

fn native_data(data: &Data) -> ContainerHandle {
    let t = tokens();
    let (counts, indices) = topology(data);
    let mut entries: Vec<(Token, DataSource)> = vec![
        (
            t.xform,
            XformSchema::builder()
                .matrix(DMat4::from_translation(DVec3::new(data.x, 0.0, 0.0)))
                .build()
                .into(),
        ),
        (
            t.mesh,
            MeshSchema::builder()
                .topology(
                    MeshTopologySchema::builder()
                        .face_vertex_counts(counts)
                        .face_vertex_indices(indices)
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
                        .primvar_value(points(data))
                        .interpolation(t.vertex)
                        .role(t.point)
                        .build(),
                )
                .build()
                .into(),
        ),
        (
            t.visibility,
            VisibilitySchema::builder()
                .visibility(data.visible)
                .build()
                .into(),
        ),
    ];
    if let Some(material) = material(data) {
        entries.push((
            t.material_bindings,
            MaterialBindingsSchema::builder()
                .binding(
                    t.empty,
                    MaterialBindingSchema::builder().path(material).build(),
                )
                .build()
                .into(),
        ));
    }
    RetainedContainer::handle(entries)
}

#[derive(Clone, Debug)]
enum Field {
    X(f64),
    Points(f32),
    Visible(bool),
    Faces(i32),
    Material(Option<u8>),
}

#[derive(Clone, Debug)]
enum Op {
    LegacyInsert(u8, Data),
    LegacyRemove(u8),
    LegacyEdit(u8, Field),
    NativeAdd(u8, Data),
    NativeRemove(u8),
    NativeSpuriousDirty(u8),
    NativeRename(u8),
}

fn data_strategy() -> impl Strategy<Value = Data> {
    (
        -3i32..3,
        1i32..4,
        any::<bool>(),
        1i32..3,
        prop::option::of(0u8..2),
    )
        .prop_map(|(x, p, visible, faces, material)| Data {
            x: f64::from(x),
            points: p as f32,
            visible,
            faces,
            material,
        })
}

fn field_strategy() -> impl Strategy<Value = Field> {
    prop_oneof![
        (-3i32..3).prop_map(|x| Field::X(f64::from(x))),
        (1i32..4).prop_map(|p| Field::Points(p as f32)),
        any::<bool>().prop_map(Field::Visible),
        (1i32..3).prop_map(Field::Faces),
        prop::option::of(0u8..2).prop_map(Field::Material),
    ]
}

fn op_strategy() -> impl Strategy<Value = Op> {
    let k = 0u8..4;
    prop_oneof![
        (k.clone(), data_strategy()).prop_map(|(k, d)| Op::LegacyInsert(k, d)),
        k.clone().prop_map(Op::LegacyRemove),
        (k.clone(), field_strategy()).prop_map(|(k, f)| Op::LegacyEdit(k, f)),
        (k.clone(), data_strategy()).prop_map(|(k, d)| Op::NativeAdd(k, d)),
        k.clone().prop_map(Op::NativeRemove),
        k.clone().prop_map(Op::NativeSpuriousDirty),
        k.prop_map(Op::NativeRename),
    ]
}

fn legacy_path(k: u8) -> Path {
    Path::parse(&format!("/L/P{k}")).unwrap()
}

/// Native prim `k` lives at `/N/P{k}` or, once renamed, `/N/R{k}` (and back).
fn native_paths(k: u8) -> (Path, Path) {
    (
        Path::parse(&format!("/N/P{k}")).unwrap(),
        Path::parse(&format!("/N/R{k}")).unwrap(),
    )
}

/// Applies `op` to the pipeline and the model; returns the paths it touched.
fn apply(
    pipeline: &MixedPipeline,
    delegate: &Arc<Scripted>,
    legacy: &mut BTreeMap<Path, Data>,
    native: &mut BTreeMap<Path, Data>,
    op: &Op,
) -> Vec<Path> {
    match op {
        Op::LegacyInsert(k, data) => {
            let id = legacy_path(*k);
            if legacy.contains_key(&id) {
                return Vec::new();
            }
            lock(&delegate.prims).insert(id.clone(), data.clone());
            legacy.insert(id.clone(), data.clone());
            pipeline
                .front
                .insert_rprim(tokens().mesh, delegate.clone(), id.clone())
                .unwrap();
            vec![id]
        }
        Op::LegacyRemove(k) => {
            let id = legacy_path(*k);
            if legacy.remove(&id).is_none() {
                return Vec::new();
            }
            pipeline.front.remove_rprim(&id).unwrap();
            lock(&delegate.prims).remove(&id);
            vec![id]
        }
        Op::LegacyEdit(k, field) => {
            let id = legacy_path(*k);
            let Some(data) = legacy.get_mut(&id) else {
                return Vec::new();
            };
            let bits = match field {
                Field::X(x) => {
                    data.x = *x;
                    RprimDirtyBits::TRANSFORM
                }
                Field::Points(p) => {
                    data.points = *p;
                    RprimDirtyBits::POINTS
                }
                Field::Visible(v) => {
                    data.visible = *v;
                    RprimDirtyBits::VISIBILITY
                }
                Field::Faces(f) => {
                    data.faces = *f;
                    RprimDirtyBits::TOPOLOGY
                }
                Field::Material(m) => {
                    data.material = *m;
                    RprimDirtyBits::MATERIAL_ID
                }
            };
            lock(&delegate.prims).insert(id.clone(), data.clone());
            pipeline.front.mark_rprim_dirty(&id, bits).unwrap();
            vec![id]
        }
        Op::NativeAdd(k, data) => {
            let (p, r) = native_paths(*k);
            let id = if native.contains_key(&r) { r } else { p };
            native.insert(id.clone(), data.clone());
            pipeline.native.add_prims(vec![PrimEntry::new(
                id.clone(),
                tokens().mesh,
                Some(native_data(data)),
            )]);
            vec![id]
        }
        Op::NativeRemove(k) => {
            let (p, r) = native_paths(*k);
            let Some(id) = [p, r].into_iter().find(|id| native.contains_key(id)) else {
                return Vec::new();
            };
            native.remove(&id);
            pipeline.native.remove_prims(vec![id.clone()]).unwrap();
            vec![id]
        }
        Op::NativeSpuriousDirty(k) => {
            let (p, r) = native_paths(*k);
            let Some(id) = [p, r].into_iter().find(|id| native.contains_key(id)) else {
                return Vec::new();
            };
            let locators = [
                Locator::from_token(tokens().xform),
                Locator::parse("primvars/points").unwrap(),
            ]
            .into_iter()
            .collect();
            pipeline
                .native
                .dirty_prims(vec![DirtiedEntry {
                    path: id.clone(),
                    locators,
                }])
                .unwrap();
            vec![id]
        }
        Op::NativeRename(k) => {
            let (p, r) = native_paths(*k);
            let (from, to) = if native.contains_key(&p) {
                (p, r)
            } else if native.contains_key(&r) {
                (r, p)
            } else {
                return Vec::new();
            };
            let data = native.remove(&from).expect("present");
            native.insert(to.clone(), data);
            pipeline.native.rename_prim(&from, &to).unwrap();
            vec![from, to]
        }
    }
}

fn fresh(legacy: &BTreeMap<Path, Data>, native: &BTreeMap<Path, Data>) -> MixedPipeline {
    let pipeline = MixedPipeline::new();
    let delegate = Arc::new(Scripted::default());
    for (id, data) in legacy {
        lock(&delegate.prims).insert(id.clone(), data.clone());
        pipeline
            .front
            .insert_rprim(tokens().mesh, delegate.clone(), id.clone())
            .unwrap();
    }
    pipeline.native.add_prims(
        native
            .iter()
            .map(|(id, data)| PrimEntry::new(id.clone(), tokens().mesh, Some(native_data(data))))
            .collect(),
    );
    pipeline.sync();
    pipeline
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn no_notice_is_lost(steps in prop::collection::vec((prop::collection::vec(op_strategy(), 1..4), any::<bool>()), 1..12)) {
        let pipeline = MixedPipeline::new();
        let delegate = Arc::new(Scripted::default());
        let mut legacy = BTreeMap::new();
        let mut native = BTreeMap::new();
        for (ops, batched) in &steps {
            if *batched {
                pipeline.front.begin_batch();
            }
            let mut touched: BTreeSet<Path> = BTreeSet::new();
            for op in ops {
                touched.extend(apply(&pipeline, &delegate, &mut legacy, &mut native, op));
            }
            if *batched {
                pipeline.front.end_batch();
            }
            pipeline.sync();
            let log = pipeline.delegate.take_log();
            for (id, bits) in &log {
                prop_assert!(*bits != 0, "{id} synced with empty bits");
                prop_assert!(touched.contains(id), "{id} re-synced though nothing touched it (touched: {touched:?})");
            }
            let expected = fresh(&legacy, &native).delegate.snapshot().geometry;
            let held = pipeline.delegate.snapshot().geometry;
            prop_assert_eq!(held, expected, "after {:?}", ops);
        }
    }
}
