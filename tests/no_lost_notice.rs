//! The central property of the project: **no notice is ever lost**.
//!
//! Random sequences of edits on a legacy input (a `SceneDelegate` whose data changes, announced
//! with dirty bits: insert, remove, transform, points, topology, visibility, purpose, material)
//! and a native input (a retained scene index: add, resync with new data, spurious dirt, remove,
//! rename, re-parent to the other of two transformed groups, a group's transform, and an edit
//! of a material that native meshes depend on through `__dependencies`), with and without
//! notice batching, each followed by a sync of the mixed pipeline
//! (`hydra::testing::ReferencePipeline`). After every sync:
//! - what the reference render delegate holds equals what a fresh pipeline, built from the same
//!   final scene and fully synced, holds;
//! - no prim was synced with empty bits;
//! - no prim that the step did not touch was re-synced;
//! - every dependent of an edited material was re-synced (dependency forwarding reached it).

use std::collections::{BTreeMap, BTreeSet};

use glam::{DMat4, DVec3, Vec3};
use hydra::core::data_source::retained::RetainedContainer;
use hydra::core::data_source::{ContainerHandle, DataSource, SampledDataSource, SampledHandle};
use hydra::core::legacy::{MeshTopology, PrimvarDescriptor, RprimDirtyBits, SceneDelegate};
use hydra::core::locator::Locator;
use hydra::core::path::Path;
use hydra::core::scene_index::{DirtiedEntry, PrimEntry};
use hydra::core::schema::{
    DependenciesSchema, DependencySchema, MaterialBindingSchema, MaterialBindingsSchema,
    MeshSchema, MeshTopologySchema, PrimvarSchema, PrimvarsSchema, PurposeSchema, VisibilitySchema,
    XformSchema,
};
use hydra::core::sync::{Arc, Mutex, lock};
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::core::value::{Value, ValueKind};
use hydra::testing::ReferencePipeline;
use proptest::prelude::*;

#[derive(Clone, Debug, PartialEq)]
struct Data {
    x: f64,
    points: f32,
    visible: bool,
    faces: i32,
    material: Option<u8>,
    /// `None`: the default (`geometry`); otherwise an index into [`PURPOSES`].
    purpose: Option<u8>,
}

const PURPOSES: [&str; 2] = ["render", "proxy"];

fn purpose(data: &Data) -> Token {
    data.purpose
        .map_or(tokens().geometry, |p| Token::new(PURPOSES[p as usize]))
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

fn material_path(m: u8) -> Path {
    Path::parse(&format!("/Looks/M{m}")).unwrap()
}

fn material(data: &Data) -> Option<Path> {
    data.material.map(material_path)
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
    fn render_tag(&self, id: &Path) -> Token {
        purpose(&self.data(id))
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
        vec![PrimvarDescriptor::points()]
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
    if data.purpose.is_some() {
        entries.push((
            t.purpose,
            PurposeSchema::builder()
                .purpose(purpose(data))
                .build()
                .into(),
        ));
    }
    if let Some(material) = material(data) {
        entries.push((
            t.material_bindings,
            MaterialBindingsSchema::builder()
                .binding(
                    t.empty,
                    MaterialBindingSchema::builder()
                        .path(material.clone())
                        .build(),
                )
                .build()
                .into(),
        ));
        // The bound material's network feeds this prim's binding, as a renderer resolving
        // materials would declare it.
        let dependency = DependencySchema::builder()
            .depended_on_prim_path(material)
            .depended_on_data_source_locator(Locator::from_token(t.material))
            .affected_data_source_locator(Locator::from_token(t.material_bindings))
            .build();
        entries.push((
            t.dependencies,
            DependenciesSchema::builder()
                .dependency(Token::new("boundMaterial"), dependency)
                .build()
                .into(),
        ));
    }
    RetainedContainer::handle(entries)
}

/// A group's translation along x, read when asked: a group edit changes it in place and
/// announces `xform` dirty, as a native scene index with live data does.
struct GroupMatrix(Mutex<f64>);

impl SampledDataSource for GroupMatrix {
    fn value(&self, _shutter_offset: f32) -> Value {
        Value::Matrix4d(DMat4::from_translation(DVec3::new(
            *lock(&self.0),
            0.0,
            0.0,
        )))
    }
    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::Matrix4d)
    }
}

const GROUPS: [&str; 2] = ["A", "B"];

fn group_path(g: usize) -> Path {
    Path::parse(&format!("/N/{}", GROUPS[g])).unwrap()
}

/// Adds the two transformed native groups and the two materials, as every pipeline of the test
/// starts (the groups' matrices are shared cells, returned for edits).
fn add_fixtures(pipeline: &ReferencePipeline, groups: [f64; 2]) -> [Arc<GroupMatrix>; 2] {
    let t = tokens();
    let cells = groups.map(|x| Arc::new(GroupMatrix(Mutex::new(x))));
    let mut entries: Vec<PrimEntry> = cells
        .iter()
        .enumerate()
        .map(|(g, cell)| {
            let matrix: SampledHandle = cell.clone();
            let xform = RetainedContainer::data_source([(t.matrix, DataSource::Sampled(matrix))]);
            PrimEntry::new(
                group_path(g),
                t.xform,
                Some(RetainedContainer::handle([(t.xform, xform)])),
            )
        })
        .collect();
    for m in 0..2 {
        let data = RetainedContainer::handle([(t.material, RetainedContainer::data_source([]))]);
        entries.push(PrimEntry::new(material_path(m), t.material, Some(data)));
    }
    pipeline.native.add_prims(entries);
    cells
}

#[derive(Clone, Debug)]
enum Field {
    X(f64),
    Points(f32),
    Visible(bool),
    Faces(i32),
    Material(Option<u8>),
    Purpose(Option<u8>),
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
    NativeReparent(u8),
    GroupXform(usize, f64),
    MaterialEdit(u8),
}

fn data_strategy() -> impl Strategy<Value = Data> {
    (
        -3i32..3,
        1i32..4,
        any::<bool>(),
        1i32..3,
        prop::option::of(0u8..2),
        prop::option::of(0u8..2),
    )
        .prop_map(|(x, p, visible, faces, material, purpose)| Data {
            x: f64::from(x),
            points: p as f32,
            visible,
            faces,
            material,
            purpose,
        })
}

fn field_strategy() -> impl Strategy<Value = Field> {
    prop_oneof![
        (-3i32..3).prop_map(|x| Field::X(f64::from(x))),
        (1i32..4).prop_map(|p| Field::Points(p as f32)),
        any::<bool>().prop_map(Field::Visible),
        (1i32..3).prop_map(Field::Faces),
        prop::option::of(0u8..2).prop_map(Field::Material),
        prop::option::of(0u8..2).prop_map(Field::Purpose),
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
        k.clone().prop_map(Op::NativeRename),
        k.prop_map(Op::NativeReparent),
        (0usize..2, -3i32..3).prop_map(|(g, x)| Op::GroupXform(g, f64::from(x) * 10.0)),
        (0u8..2).prop_map(Op::MaterialEdit),
    ]
}

fn legacy_path(k: u8) -> Path {
    Path::parse(&format!("/L/P{k}")).unwrap()
}

/// Native prim `k` lives in group `/N/A` or `/N/B`, as `P{k}` or, once renamed, `R{k}`.
fn native_path(group: usize, renamed: bool, k: u8) -> Path {
    let name = if renamed { "R" } else { "P" };
    group_path(group)
        .append_child(Token::new(&format!("{name}{k}")))
        .unwrap()
}

/// Where native prim `k` is now: group, renamed, path.
fn find_native(model: &Model, k: u8) -> Option<(usize, bool, Path)> {
    (0..2)
        .flat_map(|g| [false, true].map(|renamed| (g, renamed)))
        .map(|(g, renamed)| (g, renamed, native_path(g, renamed, k)))
        .find(|(_, _, path)| model.native.contains_key(path))
}

/// The scene the pipeline should show: legacy prims, native prims by path, the groups'
/// translations.
#[derive(Clone, Default)]
struct Model {
    legacy: BTreeMap<Path, Data>,
    native: BTreeMap<Path, Data>,
    groups: [f64; 2],
}

impl Model {
    fn native_under(&self, group: &Path) -> impl Iterator<Item = &Path> {
        self.native.keys().filter(move |p| p.has_prefix(group))
    }

    /// Native prims bound to material `m`: the dependents of its `material`.
    fn dependents(&self, m: u8) -> impl Iterator<Item = &Path> {
        self.native
            .iter()
            .filter(move |(_, d)| d.material == Some(m))
            .map(|(p, _)| p)
    }
}

/// The pipeline under test, its legacy delegate and the groups' matrices.
struct Subject {
    pipeline: ReferencePipeline,
    delegate: Arc<Scripted>,
    groups: [Arc<GroupMatrix>; 2],
}

/// Applies `op` to the pipeline and the model; returns the paths it touched.
fn apply(subject: &Subject, model: &mut Model, op: &Op) -> Vec<Path> {
    let (pipeline, delegate) = (&subject.pipeline, &subject.delegate);
    match op {
        Op::LegacyInsert(k, data) => {
            let id = legacy_path(*k);
            if model.legacy.contains_key(&id) {
                return Vec::new();
            }
            lock(&delegate.prims).insert(id.clone(), data.clone());
            model.legacy.insert(id.clone(), data.clone());
            pipeline
                .front()
                .insert_rprim(tokens().mesh, delegate.clone(), id.clone())
                .unwrap();
            vec![id]
        }
        Op::LegacyRemove(k) => {
            let id = legacy_path(*k);
            if model.legacy.remove(&id).is_none() {
                return Vec::new();
            }
            pipeline.front().remove_rprim(&id).unwrap();
            lock(&delegate.prims).remove(&id);
            vec![id]
        }
        Op::LegacyEdit(k, field) => {
            let id = legacy_path(*k);
            let Some(data) = model.legacy.get_mut(&id) else {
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
                Field::Purpose(p) => {
                    data.purpose = *p;
                    RprimDirtyBits::RENDER_TAG
                }
            };
            lock(&delegate.prims).insert(id.clone(), data.clone());
            pipeline.front().mark_rprim_dirty(&id, bits).unwrap();
            vec![id]
        }
        Op::NativeAdd(k, data) => {
            let id = find_native(model, *k).map_or_else(|| native_path(0, false, *k), |f| f.2);
            model.native.insert(id.clone(), data.clone());
            pipeline.native.add_prims(vec![PrimEntry::new(
                id.clone(),
                tokens().mesh,
                Some(native_data(data)),
            )]);
            vec![id]
        }
        Op::NativeRemove(k) => {
            let Some((_, _, id)) = find_native(model, *k) else {
                return Vec::new();
            };
            model.native.remove(&id);
            pipeline.native.remove_prims(vec![id.clone()]).unwrap();
            vec![id]
        }
        Op::NativeSpuriousDirty(k) => {
            let Some((_, _, id)) = find_native(model, *k) else {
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
        Op::NativeRename(k) | Op::NativeReparent(k) => {
            let Some((group, renamed, from)) = find_native(model, *k) else {
                return Vec::new();
            };
            let to = match op {
                Op::NativeRename(_) => native_path(group, !renamed, *k),
                _ => native_path(1 - group, renamed, *k),
            };
            let data = model.native.remove(&from).expect("present");
            model.native.insert(to.clone(), data);
            pipeline.native.rename_prim(&from, &to).unwrap();
            vec![from, to]
        }
        Op::GroupXform(g, x) => {
            model.groups[*g] = *x;
            *lock(&subject.groups[*g].0) = *x;
            let group = group_path(*g);
            pipeline
                .native
                .dirty_prims(vec![DirtiedEntry {
                    path: group.clone(),
                    locators: Locator::from_token(tokens().xform).into(),
                }])
                .unwrap();
            let mut touched: Vec<Path> = model.native_under(&group).cloned().collect();
            touched.push(group);
            touched
        }
        Op::MaterialEdit(m) => {
            let path = material_path(*m);
            pipeline
                .native
                .dirty_prims(vec![DirtiedEntry {
                    path: path.clone(),
                    locators: Locator::from_token(tokens().material).into(),
                }])
                .unwrap();
            let mut touched: Vec<Path> = model.dependents(*m).cloned().collect();
            touched.push(path);
            touched
        }
    }
}

fn build(model: &Model) -> Subject {
    build_with_emulation(model, true)
}

fn build_with_emulation(model: &Model, emulation: bool) -> Subject {
    let pipeline = ReferencePipeline::with_emulation(emulation);
    let groups = add_fixtures(&pipeline, model.groups);
    let delegate = Arc::new(Scripted::default());
    for (id, data) in &model.legacy {
        lock(&delegate.prims).insert(id.clone(), data.clone());
        pipeline
            .front()
            .insert_rprim(tokens().mesh, delegate.clone(), id.clone())
            .unwrap();
    }
    pipeline.native.add_prims(
        model
            .native
            .iter()
            .map(|(id, data)| PrimEntry::new(id.clone(), tokens().mesh, Some(native_data(data))))
            .collect(),
    );
    Subject {
        pipeline,
        delegate,
        groups,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn no_notice_is_lost(steps in prop::collection::vec((prop::collection::vec(op_strategy(), 1..4), any::<bool>()), 1..12)) {
        let mut model = Model::default();
        let subject = build(&model);
        subject.pipeline.sync();
        subject.pipeline.reference.take_log();
        for (ops, batched) in &steps {
            if *batched {
                subject.pipeline.front().begin_batch();
            }
            let mut touched: BTreeSet<Path> = BTreeSet::new();
            let mut edited_materials = BTreeSet::new();
            for op in ops {
                touched.extend(apply(&subject, &mut model, op));
                if let Op::MaterialEdit(m) = op {
                    edited_materials.insert(*m);
                }
            }
            if *batched {
                subject.pipeline.front().end_batch();
            }
            subject.pipeline.sync();
            let log = subject.pipeline.reference.take_log();
            for (id, bits) in &log {
                prop_assert!(*bits != 0, "{id} synced with empty bits");
                prop_assert!(touched.contains(id), "{id} re-synced though nothing touched it (touched: {touched:?})");
            }
            let synced: BTreeSet<&Path> = log.iter().map(|(id, _)| id).collect();
            for m in &edited_materials {
                for dependent in model.dependents(*m) {
                    prop_assert!(synced.contains(dependent), "{dependent} depends on material {m}, edited, but was not re-synced");
                }
            }
            let fresh = build(&model);
            fresh.pipeline.sync();
            let expected = fresh.pipeline.reference.snapshot().geometry;
            let held = subject.pipeline.reference.snapshot().geometry;
            prop_assert_eq!(held, expected, "after {:?}", ops);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// The emulation switch: the same legacy calls (and the same native edits), once through
    /// scene index emulation and once with it off, sync the same state into the same kind of
    /// render delegate after every step, and neither re-syncs a prim nothing touched.
    #[test]
    fn emulation_on_and_off_sync_the_same_state(steps in prop::collection::vec((prop::collection::vec(op_strategy(), 1..4), any::<bool>()), 1..12)) {
        let mut on_model = Model::default();
        let mut off_model = Model::default();
        let on = build_with_emulation(&on_model, true);
        let off = build_with_emulation(&off_model, false);
        prop_assert!(on.pipeline.is_emulated() && !off.pipeline.is_emulated());
        for subject in [&on, &off] {
            subject.pipeline.sync();
            subject.pipeline.reference.take_log();
        }
        for (ops, batched) in &steps {
            for (subject, model) in [(&on, &mut on_model), (&off, &mut off_model)] {
                if *batched {
                    subject.pipeline.front().begin_batch();
                }
                let mut touched: BTreeSet<Path> = BTreeSet::new();
                for op in ops {
                    touched.extend(apply(subject, model, op));
                }
                if *batched {
                    subject.pipeline.front().end_batch();
                }
                subject.pipeline.sync();
                for (id, bits) in subject.pipeline.reference.take_log() {
                    prop_assert!(bits != 0, "{id} synced with empty bits");
                    prop_assert!(touched.contains(&id), "{id} re-synced though nothing touched it");
                }
            }
            prop_assert_eq!(
                off.pipeline.reference.snapshot().geometry,
                on.pipeline.reference.snapshot().geometry,
                "after {:?}", ops
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// The scripted delegate this suite edits obeys the fidelity law: emulation answers every
    /// call a render delegate makes as the delegate does.
    #[test]
    fn the_scripted_delegate_obeys_the_fidelity_law(prims in prop::collection::vec(data_strategy(), 1..5)) {
        use hydra::conformance::{PrimToCheck, check};
        use hydra::core::legacy::PrimClass;
        let delegate = Arc::new(Scripted::default());
        let mut ids = Vec::new();
        for (k, data) in prims.into_iter().enumerate() {
            let id = legacy_path(k as u8);
            lock(&delegate.prims).insert(id.clone(), data);
            ids.push(PrimToCheck::new(PrimClass::Rprim, tokens().mesh, id));
        }
        let report = check(delegate, &ids).unwrap();
        prop_assert!(report.is_faithful(), "{:?}", report.findings);
    }
}
