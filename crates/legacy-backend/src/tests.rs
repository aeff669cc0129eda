//! Backend tests: the round trip of dirty bits through the whole emulated pipeline, type
//! changes, removal, and what the reference delegate holds.

use std::fmt::Write;

use glam::{DMat4, DVec3, Vec3};
use hydra_core::filters::dependency_forwarding::DependencyForwardingSceneIndex;
use hydra_core::filters::flattening::FlatteningSceneIndex;
use hydra_core::legacy::translator::{rprim_round_trip, rprim_types};
use hydra_core::legacy::{
    DirtyBitsTranslator, MeshTopology, PrimClass, RprimDirtyBits, SceneDelegate, dirty_bits,
};
use hydra_core::path::Path;
use hydra_core::scene_index::{PrimEntry, RetainedSceneIndex, SceneIndexHandle};
use hydra_core::sync::Arc;
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;
use hydra_legacy_frontend::FrontRenderIndex as FrontIndex;

use crate::{BackRenderIndex, ReferenceRenderDelegate};

struct Cube;

impl SceneDelegate for Cube {
    fn transform(&self, _id: &Path) -> DMat4 {
        DMat4::from_translation(DVec3::new(0.0, 0.0, 5.0))
    }

    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        MeshTopology {
            face_vertex_counts: Arc::from(vec![4; 6]),
            face_vertex_indices: Arc::from((0..24).map(|i| i % 8).collect::<Vec<i32>>()),
            ..MeshTopology::default()
        }
    }

    fn get(&self, _id: &Path, key: Token) -> Value {
        if key == tokens().points {
            Value::from(vec![Vec3::ONE; 8])
        } else {
            Value::Empty
        }
    }

    fn primvar_descriptors(
        &self,
        _id: &Path,
        interpolation: Token,
    ) -> Vec<hydra_core::legacy::PrimvarDescriptor> {
        if interpolation != tokens().vertex {
            return Vec::new();
        }
        vec![hydra_core::legacy::PrimvarDescriptor::points()]
    }
}

/// Legacy delegate → frontend → flattening → dependency forwarding → backend.
fn pipeline() -> (FrontIndex, BackRenderIndex, ReferenceRenderDelegate) {
    let translator = Arc::new(DirtyBitsTranslator::new());
    let front = FrontIndex::new(translator.clone());
    let flattened: SceneIndexHandle = FlatteningSceneIndex::new(front.scene_index());
    let forwarded: SceneIndexHandle = DependencyForwardingSceneIndex::new(flattened);
    let delegate = ReferenceRenderDelegate::new();
    let back = BackRenderIndex::new(forwarded, Arc::new(delegate.clone()), translator);
    (front, back, delegate)
}

#[test]
fn every_bit_of_every_rprim_type_arrives_at_sync_as_documented() {
    let (front, back, delegate) = pipeline();
    let types = rprim_types();
    for ty in types {
        front
            .insert_rprim(ty, Arc::new(Cube), Path::parse(&format!("/{ty}")).unwrap())
            .unwrap();
    }
    let stats = back.sync_all();
    assert_eq!(stats.rprims, types.len());
    for (_, bits) in delegate.take_log() {
        assert_eq!(
            bits,
            RprimDirtyBits::ALL_DIRTY.bits(),
            "a new prim is synced all-dirty"
        );
    }
    let mut transcript = String::new();
    for ty in types {
        let id = Path::parse(&format!("/{ty}")).unwrap();
        for n in 0..31 {
            let bit = RprimDirtyBits::from_bits_retain(1 << n);
            front.mark_rprim_dirty(&id, bit).unwrap();
            back.sync_all();
            let log = delegate.take_log();
            assert_eq!(log.len(), 1, "{ty} bit {n}: exactly one prim re-synced");
            assert_eq!(log[0].0, id);
            let arrived = RprimDirtyBits::from_bits_retain(log[0].1);
            assert_eq!(arrived, rprim_round_trip(bit), "{ty} bit {n}");
            if ty == tokens().mesh {
                let _ = writeln!(
                    transcript,
                    "{:<28} -> {}",
                    dirty_bits::names(bit).join("|"),
                    dirty_bits::names(arrived).join("|")
                );
            }
        }
    }
    insta::assert_snapshot!("mesh_round_trip", transcript);
}

#[test]
fn the_reference_delegate_holds_the_legacy_scene() {
    let (front, back, delegate) = pipeline();
    let id = Path::parse("/World/Cube").unwrap();
    front
        .insert_rprim(tokens().mesh, Arc::new(Cube), id.clone())
        .unwrap();
    back.sync_all();
    let held = delegate.snapshot().geometry[&id].clone();
    assert_eq!(held.counts, vec![4; 6]);
    assert_eq!(held.indices.len(), 24);
    assert_eq!(held.points, Value::from(vec![Vec3::ONE; 8]));
    assert_eq!(
        held.transform,
        DMat4::from_translation(DVec3::new(0.0, 0.0, 5.0))
    );
    assert!(held.visible);
    assert_eq!(held.render_tag, tokens().geometry);
}

/// A retained scene index observed by a back render index with the reference delegate.
fn retained_backend() -> (
    Arc<RetainedSceneIndex>,
    ReferenceRenderDelegate,
    BackRenderIndex,
) {
    let scene = RetainedSceneIndex::new();
    let delegate = ReferenceRenderDelegate::new();
    let back = BackRenderIndex::new(
        scene.clone(),
        Arc::new(delegate.clone()),
        Arc::new(DirtyBitsTranslator::new()),
    );
    (scene, delegate, back)
}

#[test]
fn type_changes_resyncs_and_removals() {
    let (scene, delegate, back) = retained_backend();
    let p = |t: &str| Path::parse(t).unwrap();
    scene.add_prims(vec![
        PrimEntry::new(p("/A"), tokens().mesh, None),
        PrimEntry::new(p("/A/B"), tokens().camera, None),
        PrimEntry::new(p("/Unsupported"), Token::new("myCustomThing"), None),
    ]);
    assert_eq!(
        back.prim_count(),
        2,
        "an unsupported type is remembered, not inserted"
    );
    assert_eq!(
        back.prim_type(&p("/Unsupported")),
        Some((Token::new("myCustomThing"), None))
    );
    let stats = back.sync_all();
    assert_eq!((stats.sprims, stats.rprims), (1, 1));
    assert_eq!(
        delegate.take_log().first().map(|(id, _)| id.clone()),
        Some(p("/A/B")),
        "sprims sync before rprims"
    );
    scene.add_prims(vec![PrimEntry::new(p("/A"), tokens().mesh, None)]);
    assert_eq!(
        back.dirty_bits(&p("/A")),
        Some(RprimDirtyBits::ALL_DIRTY.bits()),
        "same type: resync, all dirty"
    );
    scene.add_prims(vec![PrimEntry::new(p("/A"), tokens().basis_curves, None)]);
    assert_eq!(
        back.prim_type(&p("/A")).map(|t| t.0),
        Some(tokens().basis_curves),
        "another type: a new prim"
    );
    back.sync_all();
    delegate.take_log();
    scene.remove_prims(vec![p("/A")]).unwrap();
    assert_eq!(back.prim_count(), 0, "the subtree's prims are gone");
    assert_eq!(back.sync_all(), Default::default());
}

#[test]
fn each_entry_of_a_dirtied_batch_gets_the_bits_of_its_own_type_and_locators() {
    use hydra_core::locator::Locator;
    use hydra_core::locator_set::LocatorSet;
    use hydra_core::scene_index::DirtiedEntry;
    use hydra_core::testing::p;
    let (scene, _delegate, back) = retained_backend();
    let types = [
        ("/M1", tokens().mesh),
        ("/M2", tokens().mesh),
        ("/C1", tokens().basis_curves),
        ("/M3", tokens().mesh),
        ("/M4", tokens().mesh),
        ("/M5", tokens().mesh),
    ];
    scene.add_prims(
        types
            .iter()
            .map(|(path, ty)| PrimEntry::new(p(path), *ty, None))
            .collect(),
    );
    back.sync_all();
    let double_sided = LocatorSet::from(Locator::parse("mesh/doubleSided").unwrap());
    let xform = LocatorSet::from(Locator::parse("xform").unwrap());
    // Runs of equal locators on one type, broken by another type and by other locators.
    let dirt = [
        &double_sided,
        &double_sided,
        &double_sided,
        &double_sided,
        &xform,
        &double_sided,
    ];
    scene
        .dirty_prims(
            types
                .iter()
                .zip(dirt)
                .map(|((path, _), locators)| DirtiedEntry {
                    path: p(path),
                    locators: locators.clone(),
                })
                .collect(),
        )
        .unwrap();
    let translator = DirtyBitsTranslator::new();
    for ((path, ty), locators) in types.iter().zip(dirt) {
        let expected = translator.locators_to_bits(PrimClass::Rprim, *ty, locators);
        assert_eq!(back.dirty_bits(&p(path)), Some(expected), "{path}");
    }
    assert_ne!(
        translator.locators_to_bits(PrimClass::Rprim, tokens().mesh, &double_sided),
        translator.locators_to_bits(PrimClass::Rprim, tokens().basis_curves, &double_sided),
        "the test needs locators whose bits differ by type"
    );
}

#[test]
fn a_path_removed_or_retyped_while_queued_syncs_only_what_is_there_once() {
    let (scene, delegate, back) = retained_backend();
    let p = |t: &str| Path::parse(t).unwrap();
    // /A is queued dirty and removed before the sync; /B is added: one sync, of /B.
    scene.add_prims(vec![PrimEntry::new(p("/A"), tokens().mesh, None)]);
    scene.remove_prims(vec![p("/A")]).unwrap();
    scene.add_prims(vec![PrimEntry::new(p("/B"), tokens().mesh, None)]);
    // /C is queued as a mesh, then becomes a camera in place: one sync, in the sprim pass.
    scene.add_prims(vec![PrimEntry::new(p("/C"), tokens().mesh, None)]);
    scene.add_prims(vec![PrimEntry::new(p("/C"), tokens().camera, None)]);
    let stats = back.sync_all();
    assert_eq!((stats.sprims, stats.rprims), (1, 1));
    let synced: Vec<Path> = delegate.take_log().into_iter().map(|(id, _)| id).collect();
    assert_eq!(synced, [p("/C"), p("/B")]);
    assert_eq!(back.prim_type(&p("/A")), None);
    assert_eq!(back.prim_count(), 2);
    assert_eq!(back.sync_all(), Default::default(), "nothing left dirty");
}

#[test]
fn parallel_sync_of_many_prims_equals_a_sequential_sync() {
    let scene = RetainedSceneIndex::new();
    let entries: Vec<PrimEntry> = (0..2000)
        .map(|i| {
            PrimEntry::new(
                Path::parse(&format!("/G{}/M{i}", i % 10)).unwrap(),
                tokens().mesh,
                None,
            )
        })
        .collect();
    scene.add_prims(entries);
    let parallel = ReferenceRenderDelegate::new();
    let sequential = ReferenceRenderDelegate::new();
    let translator = Arc::new(DirtyBitsTranslator::new());
    let a = BackRenderIndex::new(
        scene.clone(),
        Arc::new(parallel.clone()),
        translator.clone(),
    );
    let b = BackRenderIndex::new(scene.clone(), Arc::new(sequential.clone()), translator);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(8)
        .build()
        .unwrap();
    pool.install(|| a.sync_all());
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| b.sync_all());
    assert_eq!(parallel.snapshot().geometry, sequential.snapshot().geometry);
    assert_eq!(parallel.snapshot().log.len(), 2000);
}

#[test]
fn every_bit_of_every_sprim_bprim_and_instancer_type_arrives_as_documented() {
    use hydra_core::legacy::{CameraDirtyBits, LightDirtyBits, MaterialDirtyBits, PrimClass};
    let (front, back, delegate) = pipeline();
    let t = tokens();
    let translator = DirtyBitsTranslator::new();
    let prims: Vec<(PrimClass, Token, &str)> = vec![
        (PrimClass::Sprim, t.camera, "/Camera"),
        (PrimClass::Sprim, t.rect_light, "/Rect"),
        (PrimClass::Sprim, t.dome_light, "/Dome"),
        (PrimClass::Sprim, t.material, "/Looks/M"),
        (PrimClass::Sprim, t.coord_sys, "/Coords"),
        (PrimClass::Instancer, t.instancer, "/Instancer"),
        (PrimClass::Bprim, t.render_buffer, "/Buffer"),
        (PrimClass::Bprim, t.render_settings, "/Settings"),
    ];
    let scene_delegate: Arc<dyn SceneDelegate> = Arc::new(Cube);
    for (class, ty, path) in &prims {
        let id = Path::parse(path).unwrap();
        match class {
            PrimClass::Sprim => front.insert_sprim(*ty, scene_delegate.clone(), id),
            PrimClass::Bprim => front.insert_bprim(*ty, scene_delegate.clone(), id),
            PrimClass::Instancer => front.insert_instancer(scene_delegate.clone(), id),
            PrimClass::Rprim => unreachable!("no rprims here"),
        }
        .unwrap();
    }
    back.sync_all();
    delegate.take_log();
    let camera_params =
        (CameraDirtyBits::PARAMS | CameraDirtyBits::CLIP_PLANES | CameraDirtyBits::WINDOW_POLICY)
            .bits();
    let light_four = (LightDirtyBits::PARAMS
        | LightDirtyBits::SHADOW_PARAMS
        | LightDirtyBits::COLLECTION
        | LightDirtyBits::RESOURCE)
        .bits();
    for (class, ty, path) in &prims {
        let id = Path::parse(path).unwrap();
        for n in 0..32 {
            let bit = 1u32 << n;
            let expected = match *ty {
                ty if ty == t.camera && bit & camera_params != 0 => camera_params,
                ty if (ty == t.rect_light || ty == t.dome_light)
                    && bit & light_four != 0
                    && bit != LightDirtyBits::RESOURCE.bits() =>
                {
                    light_four
                }
                ty if ty == t.material && bit & MaterialDirtyBits::ALL_DIRTY.bits() != 0 => {
                    MaterialDirtyBits::ALL_DIRTY.bits()
                }
                _ => bit,
            };
            let all = translator.locators_to_bits(
                *class,
                *ty,
                &hydra_core::locator_set::LocatorSet::universal(),
            );
            let expected = if bit & all == all { all } else { expected };
            match class {
                PrimClass::Sprim => front.mark_sprim_dirty(&id, bit),
                PrimClass::Bprim => front.mark_bprim_dirty(&id, bit),
                PrimClass::Instancer => front.mark_instancer_dirty(&id, bit),
                PrimClass::Rprim => unreachable!("no rprims here"),
            }
            .unwrap();
            back.sync_all();
            let log = delegate.take_log();
            assert_eq!(log, vec![(id.clone(), expected)], "{ty} bit {n}");
        }
    }
}

/// Fails the sync of `/Bad` while `fail` is set, like a render delegate with a bug.
struct Flaky {
    inner: ReferenceRenderDelegate,
    fail: Arc<hydra_core::sync::AtomicBool>,
}

struct FlakyRprim {
    inner: Box<dyn crate::Rprim>,
    fail: Option<Arc<hydra_core::sync::AtomicBool>>,
}

impl crate::Rprim for FlakyRprim {
    fn sync(&mut self, delegate: &dyn SceneDelegate, id: &Path, bits: &mut RprimDirtyBits) {
        if self
            .fail
            .as_ref()
            .is_some_and(|f| f.load(hydra_core::sync::Ordering::SeqCst))
        {
            panic!("the render delegate failed to sync {id}");
        }
        self.inner.sync(delegate, id, bits);
    }
}

impl crate::RenderDelegate for Flaky {
    fn supported_rprim_types(&self) -> Vec<Token> {
        self.inner.supported_rprim_types()
    }
    fn supported_sprim_types(&self) -> Vec<Token> {
        self.inner.supported_sprim_types()
    }
    fn supported_bprim_types(&self) -> Vec<Token> {
        self.inner.supported_bprim_types()
    }
    fn create_rprim(&self, ty: Token, id: &Path) -> Box<dyn crate::Rprim> {
        let bad = *id == Path::parse("/Bad").unwrap();
        Box::new(FlakyRprim {
            inner: self.inner.create_rprim(ty, id),
            fail: bad.then(|| self.fail.clone()),
        })
    }
    fn create_sprim(&self, ty: Token, id: &Path) -> Box<dyn crate::Sprim> {
        self.inner.create_sprim(ty, id)
    }
    fn create_bprim(&self, ty: Token, id: &Path) -> Box<dyn crate::Bprim> {
        self.inner.create_bprim(ty, id)
    }
}

#[test]
fn a_prim_whose_sync_panics_blocks_no_other_and_loses_no_bit() {
    let scene = RetainedSceneIndex::new();
    let mut paths: Vec<Path> = (0..200)
        .map(|i| Path::parse(&format!("/G/M{i}")).unwrap())
        .collect();
    paths.push(Path::parse("/Bad").unwrap());
    scene.add_prims(
        paths
            .iter()
            .map(|p| PrimEntry::new(p.clone(), tokens().mesh, None))
            .collect(),
    );
    let reference = ReferenceRenderDelegate::new();
    let fail = Arc::new(hydra_core::sync::AtomicBool::new(true));
    let back = BackRenderIndex::new(
        scene.clone(),
        Arc::new(Flaky {
            inner: reference.clone(),
            fail: fail.clone(),
        }),
        Arc::new(DirtyBitsTranslator::new()),
    );
    // A prim whose sync always panics blocks nobody: the healthy prims sync every time, the
    // failing one is reported and stays dirty, sync after sync.
    let first_stats = back.sync_all();
    assert_eq!(first_stats.rprims, 200);
    let all = RprimDirtyBits::ALL_DIRTY.bits();
    assert_eq!(
        first_stats
            .failed
            .iter()
            .map(|f| (f.id.clone(), f.bits, f.message.as_str()))
            .collect::<Vec<_>>(),
        [(
            paths[200].clone(),
            all,
            "the render delegate failed to sync /Bad"
        )]
    );
    let first = reference.take_log();
    assert!(first.iter().all(|(id, _)| *id != paths[200]));
    for _ in 0..4 {
        let stats = back.sync_all();
        assert_eq!((stats.rprims, stats.failed.len()), (0, 1));
        assert_eq!(back.dirty_bits(&paths[200]), Some(all));
    }
    assert!(reference.take_log().is_empty());
    fail.store(false, hydra_core::sync::Ordering::SeqCst);
    let second = back.sync_all();
    let again = reference.take_log();
    assert_eq!(
        first.len() + again.len(),
        paths.len(),
        "every prim synced exactly once over the two syncs"
    );
    assert_eq!(second.rprims, again.len());
    assert!(again.iter().any(|(id, _)| *id == paths[200]));
    assert!(second.failed.is_empty());
    assert!(first.iter().chain(&again).all(|(_, bits)| *bits == all));
    for path in &paths {
        assert_eq!(back.dirty_bits(path), Some(0), "{path} is clean");
    }
}

#[test]
fn an_adapter_made_for_one_prim_answers_for_others_too() {
    let scene = RetainedSceneIndex::new();
    let p = |t: &str| Path::parse(t).unwrap();
    let xform = |x: f64| {
        hydra_core::data_source::retained::RetainedContainer::handle([(
            tokens().xform,
            hydra_core::schema::XformSchema::builder()
                .matrix(DMat4::from_translation(DVec3::new(x, 0.0, 0.0)))
                .build()
                .into(),
        )])
    };
    scene.add_prims(vec![
        PrimEntry::new(p("/A"), tokens().mesh, Some(xform(1.0))),
        PrimEntry::new(p("/B"), tokens().basis_curves, Some(xform(2.0))),
    ]);
    let a = p("/A");
    let scoped = crate::SceneIndexAdapterSceneDelegate::for_prim(scene.as_ref(), &a);
    let plain = crate::SceneIndexAdapterSceneDelegate::new(scene.as_ref());
    for id in [p("/A"), p("/B"), p("/Missing")] {
        assert_eq!(scoped.transform(&id), plain.transform(&id), "{id}");
        assert_eq!(scoped.double_sided(&id), plain.double_sided(&id), "{id}");
    }
    assert_eq!(scoped.transform(&p("/B")).w_axis.x, 2.0);
    assert!(
        scoped.double_sided(&p("/B")),
        "basis curves are double-sided"
    );
    assert_eq!(scoped.transform(&p("/Missing")), DMat4::IDENTITY);
}

#[test]
fn the_test_render_delegates_take_every_built_in_type() {
    use crate::testing::{NoopRenderDelegate, RecordingRenderDelegate};
    use hydra_core::legacy::PrimClass;
    use hydra_core::testing::p;
    let scene = RetainedSceneIndex::new();
    let t = tokens();
    scene.add_prims(vec![
        PrimEntry::new(p("/Mesh"), t.mesh, None),
        PrimEntry::new(p("/Camera"), t.camera, None),
        PrimEntry::new(p("/Settings"), t.render_settings, None),
    ]);
    let recording = RecordingRenderDelegate::new();
    let translator = Arc::new(DirtyBitsTranslator::new());
    let back = BackRenderIndex::new(
        scene.clone(),
        Arc::new(recording.clone()),
        translator.clone(),
    );
    let stats = back.sync_all();
    assert_eq!((stats.rprims, stats.sprims, stats.bprims), (1, 1, 1));
    let classes: Vec<(Path, PrimClass)> = recording
        .take_syncs()
        .into_iter()
        .map(|s| (s.id, s.class))
        .collect();
    // Sprims, then bprims, then rprims.
    assert_eq!(
        classes,
        [
            (p("/Camera"), PrimClass::Sprim),
            (p("/Settings"), PrimClass::Bprim),
            (p("/Mesh"), PrimClass::Rprim)
        ]
    );
    let noop = BackRenderIndex::new(scene, Arc::new(NoopRenderDelegate::new()), translator);
    assert_eq!(noop.sync_all().rprims, 1);
    assert_eq!(noop.prim_count(), 3);
}

#[test]
fn the_adapter_de_indexes_a_primvar_that_has_indices_and_reads_a_plain_one_directly() {
    use crate::SceneIndexAdapterSceneDelegate;
    use hydra_core::schema::{PrimvarSchema, PrimvarsSchema};
    let t = tokens();
    let plain = PrimvarSchema::builder()
        .primvar_value(Value::Float(2.0))
        .build();
    let indexed = PrimvarSchema::builder()
        .indexed_primvar_value(Value::FloatArray(Arc::from(vec![1.0, 3.0])))
        .indices(Arc::<[i32]>::from(vec![1, 0, 1]))
        .build();
    // Both a value and indices: the indices win, as in Hydra's schema.
    let both = PrimvarSchema::builder()
        .primvar_value(Value::FloatArray(Arc::from(vec![9.0])))
        .indexed_primvar_value(Value::FloatArray(Arc::from(vec![1.0, 3.0])))
        .indices(Arc::<[i32]>::from(vec![0, 0]))
        .build();
    // Indices that do not fit the values: an empty value, as the schema reads it.
    let ill = PrimvarSchema::builder()
        .indexed_primvar_value(Value::FloatArray(Arc::from(vec![1.0])))
        .indices(Arc::<[i32]>::from(vec![3]))
        .build();
    // Indices without indexed values: not indexed, the plain value.
    let indices_only = PrimvarSchema::builder()
        .primvar_value(Value::Float(4.0))
        .indices(Arc::<[i32]>::from(vec![0]))
        .build();
    let primvars = PrimvarsSchema::builder()
        .primvar(Token::new("plain"), plain)
        .primvar(Token::new("indexed"), indexed)
        .primvar(Token::new("both"), both)
        .primvar(Token::new("ill"), ill)
        .primvar(Token::new("indicesOnly"), indices_only)
        .build();
    let scene = RetainedSceneIndex::new();
    scene.add_prims(vec![PrimEntry::new(
        Path::parse("/M").unwrap(),
        t.mesh,
        Some(
            hydra_core::data_source::retained::RetainedContainer::handle([(
                t.primvars,
                hydra_core::data_source::DataSource::Container(primvars),
            )]),
        ),
    )]);
    let adapter = SceneIndexAdapterSceneDelegate::new(scene.as_ref());
    let id = Path::parse("/M").unwrap();
    let get = |name: &str| adapter.get(&id, Token::new(name));
    assert_eq!(get("plain"), Value::Float(2.0));
    assert_eq!(
        get("indexed"),
        Value::FloatArray(Arc::from(vec![3.0, 1.0, 3.0]))
    );
    assert_eq!(get("both"), Value::FloatArray(Arc::from(vec![1.0, 1.0])));
    assert_eq!(get("ill"), Value::Empty);
    assert_eq!(get("indicesOnly"), Value::Float(4.0));
    assert_eq!(get("missing"), Value::Empty);
    // The group read's default is the schema's de-indexed value.
    let data = hydra_core::scene_index::SceneIndex::prim(scene.as_ref(), &id)
        .data
        .unwrap();
    let schema = PrimvarsSchema::from_prim(&data).unwrap();
    for name in ["plain", "indexed", "both", "ill", "indicesOnly"] {
        let name = Token::new(name);
        assert_eq!(
            data.sample_primvar_value(name, 0.0),
            schema
                .primvar(name)
                .and_then(|p| p.value())
                .map(|v| v.value(0.0))
                .unwrap_or_default(),
            "{name}"
        );
    }
}

#[test]
fn the_adapter_reads_a_mesh_topology_with_hydras_defaults_and_needs_counts_and_indices() {
    use crate::SceneIndexAdapterSceneDelegate;
    use hydra_core::data_source::DataSource;
    use hydra_core::data_source::retained::RetainedContainer;
    use hydra_core::schema::{MeshSchema, MeshTopologySchema};
    let t = tokens();
    let ints = |v: &[i32]| Arc::<[i32]>::from(v.to_vec());
    let scene = RetainedSceneIndex::new();
    let mesh = |name: &str, mesh| {
        PrimEntry::new(
            Path::parse(name).unwrap(),
            t.mesh,
            Some(RetainedContainer::handle([(
                t.mesh,
                DataSource::Container(mesh),
            )])),
        )
    };
    let full = MeshSchema::builder()
        .subdivision_scheme(t.catmull_clark)
        .topology(
            MeshTopologySchema::builder()
                .face_vertex_counts(ints(&[3, 3]))
                .face_vertex_indices(ints(&[0, 1, 2, 2, 1, 3]))
                .hole_indices(ints(&[1]))
                .orientation(t.left_handed)
                .build(),
        )
        .build();
    let defaults = MeshSchema::builder()
        .topology(
            MeshTopologySchema::builder()
                .face_vertex_counts(ints(&[3]))
                .face_vertex_indices(ints(&[0, 1, 2]))
                .build(),
        )
        .build();
    let no_indices = MeshSchema::builder()
        .subdivision_scheme(t.catmull_clark)
        .topology(
            MeshTopologySchema::builder()
                .face_vertex_counts(ints(&[3]))
                .build(),
        )
        .build();
    scene.add_prims(vec![
        mesh("/Full", full),
        mesh("/Defaults", defaults),
        mesh("/NoIndices", no_indices),
    ]);
    let adapter = SceneIndexAdapterSceneDelegate::new(scene.as_ref());
    let topology = |name: &str| adapter.mesh_topology(&Path::parse(name).unwrap());
    assert_eq!(
        topology("/Full"),
        MeshTopology {
            scheme: t.catmull_clark,
            orientation: t.left_handed,
            face_vertex_counts: ints(&[3, 3]),
            face_vertex_indices: ints(&[0, 1, 2, 2, 1, 3]),
            hole_indices: ints(&[1]),
        }
    );
    assert_eq!(
        topology("/Defaults"),
        MeshTopology {
            scheme: t.none,
            orientation: t.right_handed,
            face_vertex_counts: ints(&[3]),
            face_vertex_indices: ints(&[0, 1, 2]),
            hole_indices: ints(&[]),
        }
    );
    assert_eq!(topology("/NoIndices"), MeshTopology::default());
    assert_eq!(topology("/Missing"), MeshTopology::default());
}
