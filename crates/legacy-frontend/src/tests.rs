//! Tests of the frontend: laziness (a counting delegate), caching, notices per bit, errors.

use std::fmt::Write;

use glam::{DMat4, DVec3, Vec3};
use hydra_core::data_source::DataSource;
use hydra_core::legacy::{
    CameraDirtyBits, CoordSysDirtyBits, DirtyBitsTranslator, InstancerDirtyBits, LightDirtyBits,
    MaterialDirtyBits, MeshTopology, PrimClass, PrimvarDescriptor, RenderBufferDirtyBits,
    RprimDirtyBits, SceneDelegate, dirty_bits,
};
use hydra_core::locator_set::LocatorSet;
use hydra_core::path::Path;
use hydra_core::scene_index::SceneIndexObserver;
use hydra_core::scene_index::recording::{Notice, RecordingObserver};
use hydra_core::schema::{MeshSchema, MeshTopologySchema, PrimvarsSchema, XformSchema};
use hydra_core::sync::Arc;
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;
use rustc_hash::FxHashMap;

use crate::{FrontRenderIndex, RenderIndexError};
use hydra_core::testing::{RecordingSceneDelegate, p};

/// A small mesh's answers; the tests wrap it in a [`RecordingSceneDelegate`] to see the calls.
struct Answers;

/// A recording delegate over [`Answers`].
fn counting() -> Arc<RecordingSceneDelegate> {
    RecordingSceneDelegate::new(Arc::new(Answers))
}

/// The calls recorded so far, counted by method name, sorted.
fn calls_of(recording: &RecordingSceneDelegate) -> Vec<(&'static str, usize)> {
    let mut counted: FxHashMap<&'static str, usize> = FxHashMap::default();
    for (method, _) in recording.take_calls() {
        *counted.entry(method).or_default() += 1;
    }
    let mut calls: Vec<_> = counted.into_iter().collect();
    calls.sort();
    calls
}

impl SceneDelegate for Answers {
    fn transform(&self, _id: &Path) -> DMat4 {
        DMat4::from_translation(DVec3::X)
    }

    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        MeshTopology {
            face_vertex_counts: Arc::from(vec![4]),
            face_vertex_indices: Arc::from(vec![0, 1, 2, 3]),
            ..MeshTopology::default()
        }
    }

    fn visible(&self, _id: &Path) -> bool {
        true
    }

    fn get(&self, _id: &Path, key: Token) -> Value {
        if key == tokens().points {
            Value::from(vec![Vec3::ZERO; 4])
        } else {
            Value::Empty
        }
    }

    fn primvar_descriptors(&self, _id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        PrimvarDescriptor::points_only(interpolation)
    }
}

fn index() -> FrontRenderIndex {
    FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()))
}

fn observe(index: &FrontRenderIndex) -> (Arc<RecordingObserver>, Arc<dyn SceneIndexObserver>) {
    let recorder = RecordingObserver::new();
    let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
    index.scene_index().add_observer(&observer);
    (recorder, observer)
}

#[test]
fn inserting_10k_meshes_asks_the_delegate_nothing_and_reads_ask_only_what_they_read() {
    let index = index();
    let delegate = counting();
    for i in 0..10_000 {
        index
            .insert_rprim(tokens().mesh, delegate.clone(), p(&format!("/World/M{i}")))
            .unwrap();
    }
    assert_eq!(index.len(), 10_000);
    assert!(
        calls_of(&delegate).is_empty(),
        "inserting calls the delegate zero times"
    );

    let scene = index.scene_index();
    let data = scene.prim(&p("/World/M7")).data.unwrap();
    assert!(calls_of(&delegate).is_empty(), "getting the prim is free");
    let matrix = XformSchema::from_prim(&data).unwrap().matrix().unwrap();
    assert!(
        calls_of(&delegate).is_empty(),
        "getting the matrix data source is free"
    );
    assert_eq!(
        matrix.value(0.0).unwrap(),
        DMat4::from_translation(DVec3::X)
    );
    assert_eq!(
        calls_of(&delegate),
        [("transform", 1)],
        "reading xform calls transform once and nothing else"
    );
    let _ = matrix.value(0.0);
    assert_eq!(
        calls_of(&delegate),
        [("transform", 1)],
        "transforms are not cached: the delegate owns them"
    );

    // One mesh container shares one topology call between its children.
    let topology = MeshTopologySchema::from_prim(&data).unwrap();
    let counts = topology.face_vertex_counts().unwrap().value(0.0).unwrap();
    let indices = topology.face_vertex_indices().unwrap().value(0.0).unwrap();
    assert_eq!((counts.len(), indices.len()), (1, 4));
    assert_eq!(calls_of(&delegate), [("mesh_topology", 1)]);

    // Getting the scheme and orientation is free; reading them gives Hydra's defaults for a
    // delegate that names none, from one topology call per mesh container.
    let mesh = MeshSchema::from_prim(&data).unwrap();
    let scheme = mesh.subdivision_scheme().unwrap();
    let orientation = mesh.topology().unwrap().orientation().unwrap();
    assert!(calls_of(&delegate).is_empty(), "getting them is free");
    assert_eq!(scheme.value(0.0).unwrap(), tokens().none);
    assert_eq!(orientation.value(0.0).unwrap(), tokens().right_handed);
    assert_eq!(calls_of(&delegate), [("mesh_topology", 1)]);

    // Getting `primvars` is free; its names fetch the descriptors, cached until primvars are
    // dirtied.
    let primvars =
        || PrimvarsSchema::from_prim(&scene.prim(&p("/World/M7")).data.unwrap()).unwrap();
    let _ = primvars();
    assert!(calls_of(&delegate).is_empty(), "getting primvars is free");
    assert_eq!(primvars().names().as_slice(), &[tokens().points]);
    assert_eq!(calls_of(&delegate), [("primvar_descriptors", 6)]);
    let value = primvars()
        .primvar(tokens().points)
        .unwrap()
        .value()
        .unwrap()
        .value(0.0);
    assert_eq!(value.array_len(), Some(4));
    assert_eq!(
        calls_of(&delegate),
        [("get", 1)],
        "descriptors came from the cache"
    );
    index
        .mark_rprim_dirty(&p("/World/M7"), RprimDirtyBits::POINTS)
        .unwrap();
    let _ = primvars().names();
    assert_eq!(
        calls_of(&delegate),
        [("primvar_descriptors", 6)],
        "a primvars locator drops the cache"
    );
    index
        .mark_rprim_dirty(&p("/World/M7"), RprimDirtyBits::TRANSFORM)
        .unwrap();
    let _ = primvars().names();
    assert!(calls_of(&delegate).is_empty(), "other locators keep it");
}

/// The small containers are views of the prim's (or the mesh's) own allocation: each is still
/// its own data source, told apart by identity, and getting one twice gives the same one.
#[test]
fn views_of_one_prim_are_distinct_data_sources() {
    let index = index();
    let delegate = counting();
    index
        .insert_rprim(tokens().mesh, delegate.clone(), p("/M"))
        .unwrap();
    let data = index.scene_index().prim(&p("/M")).data.unwrap();
    let t = tokens();
    let locate = |path: &str| {
        hydra_core::data_source::locate(&data, &hydra_core::locator::Locator::parse(path).unwrap())
            .unwrap()
    };
    let containers = [
        DataSource::Container(data.clone()),
        locate("xform"),
        locate("visibility"),
        locate("purpose"),
        locate("materialBindings"),
        locate("primvars"),
    ];
    let sampled = [
        locate("xform/matrix"),
        locate("visibility/visibility"),
        locate("purpose/purpose"),
    ];
    let mesh = locate("mesh");
    let topology = mesh.as_container().unwrap().get(t.topology).unwrap();
    let of_topology = |name: Token| topology.as_container().unwrap().get(name).unwrap();
    let mesh_sampled = [
        mesh.as_container()
            .unwrap()
            .get(t.subdivision_scheme)
            .unwrap(),
        mesh.as_container().unwrap().get(t.double_sided).unwrap(),
        of_topology(t.face_vertex_counts),
        of_topology(t.face_vertex_indices),
        of_topology(t.hole_indices),
        of_topology(t.orientation),
    ];
    for group in [
        &containers[..],
        &sampled[..],
        &[mesh.clone(), topology.clone()][..],
        &mesh_sampled[..],
    ] {
        for (i, a) in group.iter().enumerate() {
            for (j, b) in group.iter().enumerate() {
                assert_eq!(a.ptr_eq(b), i == j, "data sources {i} and {j}");
            }
        }
    }
    assert!(
        locate("xform").ptr_eq(&containers[1]),
        "the same view again"
    );
    assert!(of_topology(t.hole_indices).ptr_eq(&mesh_sampled[4]));
    assert!(calls_of(&delegate).is_empty(), "getting views is free");
}

#[test]
fn names_and_get_agree_for_every_type() {
    let index = index();
    let delegate: Arc<dyn SceneDelegate> = counting();
    let t = tokens();
    let cases: [(PrimClass, Token, &str); 8] = [
        (PrimClass::Rprim, t.mesh, "/Mesh"),
        (PrimClass::Rprim, t.basis_curves, "/Curves"),
        (PrimClass::Rprim, t.points, "/Points"),
        (PrimClass::Sprim, t.camera, "/Camera"),
        (PrimClass::Sprim, t.sphere_light, "/Light"),
        (PrimClass::Sprim, t.material, "/Material"),
        (PrimClass::Instancer, t.instancer, "/Instancer"),
        (PrimClass::Bprim, t.render_buffer, "/Buffer"),
    ];
    for (class, ty, path) in cases {
        match class {
            PrimClass::Rprim => index.insert_rprim(ty, delegate.clone(), p(path)),
            PrimClass::Sprim => index.insert_sprim(ty, delegate.clone(), p(path)),
            PrimClass::Bprim => index.insert_bprim(ty, delegate.clone(), p(path)),
            PrimClass::Instancer => index.insert_instancer(delegate.clone(), p(path)),
        }
        .unwrap();
    }
    let scene = index.scene_index();
    let mut listing = String::new();
    for (_, ty, path) in cases {
        let prim = scene.prim(&p(path));
        assert_eq!(prim.ty, ty);
        let data = prim.data.unwrap();
        let names = data.names();
        for name in &names {
            assert!(
                data.get(*name).is_some(),
                "{path} lists {name} and must serve it"
            );
        }
        assert!(data.get(Token::new("notListed")).is_none());
        let _ = writeln!(
            listing,
            "{ty}: {}",
            names
                .iter()
                .map(|n| n.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    insta::assert_snapshot!("names_per_type", listing);
    // Inserting by class gives the same prims as the per-class calls.
    let by_class = self::index();
    for (class, ty, path) in cases {
        by_class
            .insert_prim(class, ty, delegate.clone(), p(path))
            .unwrap();
    }
    let by_class = by_class.scene_index();
    for (_, ty, path) in cases {
        let (ours, theirs) = (by_class.prim(&p(path)), scene.prim(&p(path)));
        assert_eq!(ours.ty, ty);
        assert_eq!(
            ours.data.map(|d| d.names()),
            theirs.data.map(|d| d.names()),
            "{path}"
        );
    }
}

#[test]
fn the_locator_addressed_read_agrees_with_the_walk_in_one_call() {
    let index = index();
    let recording = counting();
    let delegate: Arc<dyn SceneDelegate> = recording.clone();
    let t = tokens();
    index
        .insert_rprim(t.mesh, delegate.clone(), p("/Mesh"))
        .unwrap();
    index
        .insert_sprim(t.camera, delegate.clone(), p("/Camera"))
        .unwrap();
    index
        .insert_sprim(t.material, delegate, p("/Material"))
        .unwrap();
    let locators: [&[Token]; 6] = [
        &[t.xform, t.matrix],
        &[t.visibility, t.visibility],
        &[t.purpose, t.purpose],
        &[t.xform, t.reset_xform_stack],
        &[t.mesh, t.topology, t.face_vertex_counts],
        &[t.xform],
    ];
    let scene = index.scene_index();
    for path in ["/Mesh", "/Camera", "/Material"] {
        let data = scene.prim(&p(path)).data.unwrap();
        for locator in locators {
            for offset in [0.0, 0.5] {
                assert_eq!(
                    data.sample_at(locator, offset),
                    hydra_core::data_source::walk(data.as_ref(), locator, offset),
                    "{path} {locator:?} at {offset}"
                );
            }
        }
    }
    recording.take_calls();
    let data = scene.prim(&p("/Mesh")).data.unwrap();
    assert_eq!(
        data.sample_at(&[t.xform, t.matrix], 0.0),
        Some(Value::Matrix4d(DMat4::from_translation(DVec3::X)))
    );
    assert_eq!(calls_of(&recording), vec![("transform", 1)]);
    recording.take_calls();
    let read = XformSchema::read(&data);
    assert_eq!(read.matrix(0.0), Some(DMat4::from_translation(DVec3::X)));
    assert_eq!(read.reset_xform_stack(0.0), Some(true));
    let counts = MeshTopologySchema::read(&data).face_vertex_counts(0.0);
    assert_eq!(
        calls_of(&recording),
        vec![("mesh_topology", 1), ("transform", 1)],
        "the schema's reader is one delegate call a field"
    );
    assert_eq!(
        counts,
        MeshTopologySchema::from_prim(&data)
            .and_then(|t| t.face_vertex_counts())
            .and_then(|c| c.value(0.0).ok())
    );
}

#[test]
fn notices_of_each_rprim_bit_on_a_mesh() {
    let index = index();
    let id = p("/World/Mesh");
    index
        .insert_rprim(tokens().mesh, counting(), id.clone())
        .unwrap();
    let (recorder, _keep) = observe(&index);
    let mut transcript = String::new();
    for (bit, name) in dirty_bits::RPRIM_BIT_NAMES {
        index.mark_rprim_dirty(&id, bit).unwrap();
        let _ = write!(transcript, "{name:<28} {}", recorder.take_transcript());
        if !transcript.ends_with('\n') {
            transcript.push_str("(no notice)\n");
        }
    }
    index
        .mark_rprim_dirty(&id, RprimDirtyBits::ALL_DIRTY)
        .unwrap();
    let _ = write!(
        transcript,
        "{:<28} {}",
        "AllDirty",
        recorder.take_transcript()
    );
    insta::assert_snapshot!("mesh_bits_notices", transcript);
}

#[test]
fn notices_of_each_sprim_bprim_and_instancer_bit() {
    let index = index();
    let delegate: Arc<dyn SceneDelegate> = counting();
    let t = tokens();
    index
        .insert_sprim(t.camera, delegate.clone(), p("/Camera"))
        .unwrap();
    index
        .insert_sprim(t.distant_light, delegate.clone(), p("/Sun"))
        .unwrap();
    index
        .insert_sprim(t.material, delegate.clone(), p("/Looks/Metal"))
        .unwrap();
    index
        .insert_sprim(t.coord_sys, delegate.clone(), p("/Coords"))
        .unwrap();
    index
        .insert_instancer(delegate.clone(), p("/Instancer"))
        .unwrap();
    index
        .insert_bprim(t.render_buffer, delegate.clone(), p("/Buffer"))
        .unwrap();
    let (recorder, _keep) = observe(&index);
    let cases: Vec<(&str, &str, u32)> = vec![
        ("/Camera", "Transform", CameraDirtyBits::TRANSFORM.bits()),
        ("/Camera", "Params", CameraDirtyBits::PARAMS.bits()),
        ("/Camera", "ClipPlanes", CameraDirtyBits::CLIP_PLANES.bits()),
        (
            "/Camera",
            "WindowPolicy",
            CameraDirtyBits::WINDOW_POLICY.bits(),
        ),
        ("/Sun", "Transform", LightDirtyBits::TRANSFORM.bits()),
        ("/Sun", "Params", LightDirtyBits::PARAMS.bits()),
        ("/Sun", "ShadowParams", LightDirtyBits::SHADOW_PARAMS.bits()),
        ("/Sun", "Collection", LightDirtyBits::COLLECTION.bits()),
        ("/Sun", "Resource", LightDirtyBits::RESOURCE.bits()),
        ("/Sun", "Instancer", LightDirtyBits::INSTANCER.bits()),
        ("/Looks/Metal", "Params", MaterialDirtyBits::PARAMS.bits()),
        (
            "/Looks/Metal",
            "Resource",
            MaterialDirtyBits::RESOURCE.bits(),
        ),
        ("/Coords", "Name", CoordSysDirtyBits::NAME.bits()),
        ("/Coords", "Transform", CoordSysDirtyBits::TRANSFORM.bits()),
        ("/Instancer", "Primvar", InstancerDirtyBits::PRIMVAR.bits()),
        (
            "/Instancer",
            "Transform",
            InstancerDirtyBits::TRANSFORM.bits(),
        ),
        (
            "/Instancer",
            "InstanceIndex",
            InstancerDirtyBits::INSTANCE_INDEX.bits(),
        ),
        (
            "/Buffer",
            "Description",
            RenderBufferDirtyBits::DESCRIPTION.bits(),
        ),
    ];
    let mut transcript = String::new();
    for (path, name, bits) in cases {
        let id = p(path);
        let result = match index.prim_type(&id).unwrap().0 {
            PrimClass::Sprim => index.mark_sprim_dirty(&id, bits),
            PrimClass::Bprim => index.mark_bprim_dirty(&id, bits),
            PrimClass::Instancer => index.mark_instancer_dirty(&id, bits),
            PrimClass::Rprim => index.mark_rprim_dirty(&id, RprimDirtyBits::from_bits_retain(bits)),
        };
        result.unwrap();
        let _ = write!(
            transcript,
            "{path} {name:<14} {}",
            recorder.take_transcript()
        );
    }
    insta::assert_snapshot!("sprim_bits_notices", transcript);
}

#[test]
fn bad_ids_are_typed_errors() {
    let index = index();
    let delegate: Arc<dyn SceneDelegate> = counting();
    let id = p("/A");
    assert_eq!(
        index.mark_rprim_dirty(&id, RprimDirtyBits::POINTS),
        Err(RenderIndexError::NotInserted { id: id.clone() })
    );
    assert_eq!(
        index.remove_rprim(&id),
        Err(RenderIndexError::NotInserted { id: id.clone() })
    );
    index
        .insert_sprim(tokens().camera, delegate.clone(), id.clone())
        .unwrap();
    assert_eq!(
        index.insert_rprim(tokens().mesh, delegate.clone(), id.clone()),
        Err(RenderIndexError::AlreadyInserted { id: id.clone() })
    );
    assert_eq!(
        index.mark_rprim_dirty(&id, RprimDirtyBits::POINTS),
        Err(RenderIndexError::WrongClass {
            id: id.clone(),
            expected: PrimClass::Rprim,
            found: PrimClass::Sprim
        })
    );
    assert_eq!(
        index
            .mark_rprim_dirty(&id, RprimDirtyBits::POINTS)
            .unwrap_err()
            .to_string(),
        "/A is a Sprim, not a Rprim"
    );
    index
        .insert_rprim(tokens().mesh, delegate, p("/B"))
        .unwrap();
    let (recorder, _keep) = observe(&index);
    index
        .mark_rprim_dirty(
            &p("/B"),
            RprimDirtyBits::VARYING | RprimDirtyBits::from_bits_retain(1 << 26),
        )
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /B { __dirtyBits/bit1, __dirtyBits/bit26 }\n",
        "internal and custom bits travel under __dirtyBits"
    );
    index
        .mark_rprim_dirty(&p("/B"), RprimDirtyBits::empty())
        .unwrap();
    assert!(recorder.take().is_empty(), "no bits, no notice");
}

#[test]
fn one_dirtied_batch_drops_the_descriptors_of_exactly_the_prims_its_primvar_locators_name() {
    use hydra_core::locator::Locator;
    use hydra_core::scene_index::DirtiedEntry;
    let index = index();
    let delegate = counting();
    let as_delegate: Arc<dyn SceneDelegate> = delegate.clone();
    let names = ["/A", "/B", "/C", "/D", "/E"];
    for name in names {
        index
            .insert_rprim(tokens().mesh, as_delegate.clone(), p(name))
            .unwrap();
    }
    let scene = index.scene_index();
    let read_all = || {
        for name in names {
            let data = scene.prim(&p(name)).data.unwrap();
            let _ = PrimvarsSchema::from_prim(&data).unwrap().names();
        }
    };
    read_all();
    assert_eq!(
        calls_of(&delegate),
        [("primvar_descriptors", 6 * names.len())]
    );
    let set = |text: &str| LocatorSet::from(Locator::parse(text).unwrap());
    // Runs of equal locators, broken by others: only B, C and E hold primvar locators.
    let dirt = [
        "xform",
        "primvars/points",
        "primvars/points",
        "xform",
        "primvars",
    ];
    index
        .legacy_scene_index()
        .dirty_legacy_prims(
            names
                .iter()
                .zip(dirt)
                .map(|(name, locators)| DirtiedEntry {
                    path: p(name),
                    locators: set(locators),
                })
                .collect(),
        )
        .unwrap();
    let mut refetched = Vec::new();
    for name in names {
        let data = scene.prim(&p(name)).data.unwrap();
        let _ = PrimvarsSchema::from_prim(&data).unwrap().names();
        if !calls_of(&delegate).is_empty() {
            refetched.push(name);
        }
    }
    assert_eq!(refetched, ["/B", "/C", "/E"]);
}

#[test]
fn marking_every_rprim_translates_the_bits_for_each_prims_type_in_one_notice() {
    let index = index();
    let delegate: Arc<dyn SceneDelegate> = counting();
    let prims = [
        ("/M1", tokens().mesh),
        ("/M2", tokens().mesh),
        ("/C", tokens().basis_curves),
        ("/M3", tokens().mesh),
        ("/P", tokens().points),
    ];
    for (path, ty) in prims {
        index.insert_rprim(ty, delegate.clone(), p(path)).unwrap();
    }
    let (recorder, _keep) = observe(&index);
    let bits = RprimDirtyBits::DOUBLE_SIDED | RprimDirtyBits::TRANSFORM;
    index.mark_all_rprims_dirty(bits).unwrap();
    let notices = recorder.take();
    assert_eq!(notices.len(), 1, "one notice: {notices:?}");
    let Notice::Dirtied(entries) = &notices[0] else {
        panic!("a Dirtied notice, got {:?}", notices[0]);
    };
    let translator = DirtyBitsTranslator::new();
    let mut got: Vec<(String, LocatorSet)> = entries
        .iter()
        .map(|entry| (entry.path.to_string(), entry.locators.clone()))
        .collect();
    got.sort_by(|a, b| a.0.cmp(&b.0));
    let mut expected: Vec<(String, LocatorSet)> = prims
        .iter()
        .map(|(path, ty)| {
            (
                path.to_string(),
                translator.rprim_bits_to_locators(*ty, bits),
            )
        })
        .collect();
    expected.sort_by(|a, b| a.0.cmp(&b.0));
    assert_eq!(got, expected);
    assert_ne!(expected[0].1, expected[1].1, "the types' locators differ");
}

#[test]
fn removal_is_sparse_and_batches_consolidate() {
    let index = index();
    let delegate: Arc<dyn SceneDelegate> = counting();
    index
        .insert_rprim(tokens().mesh, delegate.clone(), p("/Group"))
        .unwrap();
    index
        .insert_rprim(tokens().mesh, delegate.clone(), p("/Group/Child"))
        .unwrap();
    index
        .insert_rprim(tokens().mesh, delegate, p("/Other"))
        .unwrap();
    let (recorder, _keep) = observe(&index);
    index.begin_batch();
    index
        .mark_rprim_dirty(&p("/Group/Child"), RprimDirtyBits::TRANSFORM)
        .unwrap();
    index.begin_batch();
    index
        .mark_rprim_dirty(&p("/Group/Child"), RprimDirtyBits::POINTS)
        .unwrap();
    index
        .mark_all_rprims_dirty(RprimDirtyBits::VISIBILITY)
        .unwrap();
    index.end_batch();
    index.remove_rprim(&p("/Group")).unwrap();
    index.remove_rprim(&p("/Other")).unwrap();
    index.end_batch();
    insta::assert_snapshot!("sparse_removal_in_a_batch", recorder.take_transcript());
    let scene = index.scene_index();
    assert_eq!(
        scene.prim(&p("/Group")).ty,
        Token::empty(),
        "the parent stays as a typeless placeholder"
    );
    assert_eq!(scene.prim(&p("/Group/Child")).ty, tokens().mesh);
    assert!(!scene.prim(&p("/Other")).is_defined());
    assert_eq!(index.len(), 1);
}

#[test]
fn ported_fields_and_legacy_bits_dirty_side_by_side() {
    use hydra_core::data_source::retained::RetainedContainer;
    use hydra_core::locator::Locator;
    use hydra_core::locator_set::LocatorSet;
    use hydra_core::scene_index::DirtiedEntry;
    let index = index();
    let delegate = counting();
    let ported = XformSchema::builder()
        .matrix(DMat4::from_scale(DVec3::splat(3.0)))
        .reset_xform_stack(true)
        .build();
    let native = RetainedContainer::handle([(tokens().xform, ported.into())]);
    let id = p("/Half/Ported");
    index
        .insert_rprim_with_data(tokens().mesh, delegate.clone(), id.clone(), native)
        .unwrap();
    let (recorder, _keep) = observe(&index);
    let data = index.scene_index().prim(&id).data.unwrap();
    let matrix = XformSchema::from_prim(&data)
        .unwrap()
        .matrix()
        .unwrap()
        .value(0.0)
        .unwrap();
    assert_eq!(matrix.x_axis.x, 3.0);
    assert!(
        calls_of(&delegate).is_empty(),
        "the ported xform never reaches the delegate"
    );
    let topology = MeshTopologySchema::from_prim(&data)
        .unwrap()
        .face_vertex_counts()
        .unwrap()
        .value(0.0)
        .unwrap();
    assert_eq!(topology.len(), 1);
    assert_eq!(
        calls_of(&delegate),
        [("mesh_topology", 1)],
        "the rest still comes from the delegate"
    );
    // The ported field is dirtied the new way, the legacy ones with bits, in one batch.
    index.begin_batch();
    index
        .legacy_scene_index()
        .dirty_legacy_prims(vec![DirtiedEntry {
            path: id.clone(),
            locators: LocatorSet::from(Locator::parse("xform/matrix").unwrap()),
        }])
        .unwrap();
    index
        .mark_rprim_dirty(&id, RprimDirtyBits::TOPOLOGY)
        .unwrap();
    index.end_batch();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /Half/Ported { mesh/subdivisionScheme, mesh/topology, xform/matrix }\n"
    );
}

/// Primvars of three interpolations, one of them indexed: the descriptors of the six
/// interpolation queries are gathered in interpolation order, each primvar keeps its own
/// interpolation and role, and the indexed one serves values and indices.
struct SeveralPrimvars;

impl SceneDelegate for SeveralPrimvars {
    fn transform(&self, _id: &Path) -> DMat4 {
        DMat4::IDENTITY
    }

    /// Moving along x through the shutter: a read at another offset is not `transform`'s.
    fn sample_transform(&self, _id: &Path) -> Vec<(f32, DMat4)> {
        [-0.5, 0.0, 0.5]
            .into_iter()
            .map(|t| (t, DMat4::from_translation(DVec3::X * f64::from(t))))
            .collect()
    }

    fn primvar_descriptors(&self, _id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        let t = tokens();
        let descriptor = |name, role, indexed| PrimvarDescriptor {
            name,
            interpolation,
            role,
            indexed,
        };
        if interpolation == t.constant {
            vec![
                descriptor(t.display_color, t.color, false),
                descriptor(t.display_opacity, Token::empty(), false),
            ]
        } else if interpolation == t.vertex {
            vec![descriptor(t.points, t.point, false)]
        } else if interpolation == t.face_varying {
            vec![descriptor(
                Token::new("st"),
                Token::new("textureCoordinate"),
                true,
            )]
        } else {
            Vec::new()
        }
    }

    fn get(&self, _id: &Path, key: Token) -> Value {
        if key == tokens().display_opacity {
            Value::Float(0.5)
        } else {
            Value::Empty
        }
    }

    fn indexed_primvar(&self, _id: &Path, key: Token) -> Option<(Value, Arc<[i32]>)> {
        (key == Token::new("st")).then(|| {
            (
                Value::FloatArray(Arc::from(vec![1.0, 2.0])),
                Arc::from(vec![0, 1, 1]),
            )
        })
    }
}

#[test]
fn primvars_of_several_interpolations_are_gathered_in_order() {
    let index = index();
    index
        .insert_rprim(tokens().mesh, Arc::new(SeveralPrimvars), p("/M"))
        .unwrap();
    let data = index.scene_index().prim(&p("/M")).data.unwrap();
    let primvars = PrimvarsSchema::from_prim(&data).unwrap();
    let t = tokens();
    let st = Token::new("st");
    assert_eq!(
        primvars.names().as_slice(),
        &[t.display_color, t.display_opacity, t.points, st]
    );
    let interpolation = |name| {
        primvars
            .primvar(name)
            .unwrap()
            .interpolation()
            .unwrap()
            .value(0.0)
            .unwrap()
    };
    assert_eq!(interpolation(t.display_opacity), t.constant);
    assert_eq!(interpolation(t.points), t.vertex);
    assert_eq!(interpolation(st), t.face_varying);
    let opacity = primvars.primvar(t.display_opacity).unwrap();
    assert_eq!(opacity.value().unwrap().value(0.0), Value::Float(0.5));
    let st = primvars.primvar(st).unwrap();
    assert!(st.is_indexed());
    assert_eq!(
        st.indices().unwrap().value(0.0).unwrap().as_ref(),
        &[0, 1, 1]
    );
    assert!(primvars.primvar(Token::new("missing")).is_none());
}

/// Every sampled field of a legacy `mesh`, one it does not have, and a container.
fn mesh_fields() -> Vec<Vec<Token>> {
    let t = tokens();
    vec![
        vec![t.subdivision_scheme],
        vec![t.double_sided],
        vec![t.topology, t.face_vertex_counts],
        vec![t.topology, t.face_vertex_indices],
        vec![t.topology, t.hole_indices],
        vec![t.topology, t.orientation],
        vec![t.topology, Token::new("missing")],
        vec![t.topology],
    ]
}

#[test]
fn primvar_and_mesh_field_reads_agree_with_the_walk() {
    let index = index();
    index
        .insert_rprim(tokens().mesh, Arc::new(SeveralPrimvars), p("/M"))
        .unwrap();
    index
        .insert_rprim(tokens().mesh, counting(), p("/Counted"))
        .unwrap();
    let t = tokens();
    let st = Token::new("st");
    let missing = Token::new("missing");
    let scene = index.scene_index();
    for path in ["/M", "/Counted"] {
        let data = scene.prim(&p(path)).data.unwrap();
        for name in [t.display_opacity, t.points, st, missing] {
            // A primvar's fields read together (one descriptor lookup) are each one's read,
            // and the walk's.
            let fields: [&[Token]; 5] = [
                &[t.primvar_value],
                &[t.indices],
                &[t.interpolation],
                &[t.role],
                &[t.primvar_value, missing],
            ];
            for offset in [0.0, 0.5] {
                let base = [t.primvars, name];
                let (together, alone) = hydra_core::testing::fields_together_and_alone(
                    data.as_ref(),
                    &base,
                    &fields,
                    offset,
                );
                assert_eq!(together, alone, "{path} {base:?} at {offset}");
                let mut walked = vec![None; fields.len()];
                hydra_core::data_source::walk_fields(
                    data.as_ref(),
                    &base,
                    &fields,
                    offset,
                    &mut |i, v| walked[i] = Some(v),
                );
                assert_eq!(together, walked, "{path} {base:?} at {offset}");
            }
            for offset in [0.0, 0.5] {
                assert_eq!(
                    data.sample_primvar_value(name, offset),
                    hydra_core::data_source::walk_primvar_value(data.as_ref(), name, offset),
                    "{path} primvar {name} read whole at {offset}"
                );
            }
            for field in [t.primvar_value, t.indices, t.interpolation] {
                for offset in [0.0, 0.5] {
                    let locator = [t.primvars, name, field];
                    assert_eq!(
                        data.sample_at(&locator, offset),
                        hydra_core::data_source::walk(data.as_ref(), &locator, offset),
                        "{path} {locator:?} at {offset}"
                    );
                }
            }
        }
        for offset in [0.0, 0.5] {
            assert_eq!(
                data.sample_transform(offset),
                hydra_core::data_source::walk_transform(data.as_ref(), offset),
                "{path} transform read whole at {offset}"
            );
        }
        let mesh = data.get(t.mesh).and_then(|m| m.into_container()).unwrap();
        for locator in mesh_fields().iter().map(Vec::as_slice) {
            assert_eq!(
                mesh.sample_at(locator, 0.0),
                hydra_core::data_source::walk(mesh.as_ref(), locator, 0.0),
                "{path} mesh {locator:?}"
            );
        }
    }
    // The fast path answers what it found: the plain value, the indexed primvar's indices.
    let data = scene.prim(&p("/M")).data.unwrap();
    assert_eq!(
        data.sample_at(&[t.primvars, t.display_opacity, t.primvar_value], 0.0),
        Some(Value::Float(0.5))
    );
    assert_eq!(
        data.sample_at(&[t.primvars, st, t.indices], 0.0),
        Some(Value::IntArray(Arc::from(vec![0, 1, 1])))
    );
    assert_eq!(
        data.sample_at(&[t.primvars, st, t.primvar_value], 0.0),
        None
    );
    // Read whole, a plain primvar is its value, an indexed one de-indexed, a missing one none.
    assert_eq!(
        data.sample_primvar_value(t.display_opacity, 0.0),
        Value::Float(0.5)
    );
    assert_eq!(
        data.sample_primvar_value(st, 0.0),
        Value::FloatArray(Arc::from(vec![1.0, 2.0, 2.0]))
    );
    assert_eq!(data.sample_primvar_value(missing, 0.0), Value::Empty);
    // A plain primvar and the transform read whole are one delegate call each, after the
    // descriptors.
    let recording = counting();
    index
        .insert_rprim(tokens().mesh, recording.clone(), p("/Calls"))
        .unwrap();
    let data = scene.prim(&p("/Calls")).data.unwrap();
    data.sample_primvar_value(t.points, 0.0);
    assert_eq!(
        calls_of(&recording),
        [("get", 1), ("primvar_descriptors", 6)]
    );
    data.sample_primvar_value(t.points, 0.0);
    assert_eq!(calls_of(&recording), [("get", 1)], "the descriptors cached");
    assert_eq!(
        data.sample_transform(0.0),
        Some(DMat4::from_translation(DVec3::X))
    );
    assert_eq!(calls_of(&recording), [("transform", 1)]);
}

#[test]
fn mesh_fields_read_together_agree_with_the_walk_and_fetch_the_topology_once() {
    let index = index();
    let recording = counting();
    index
        .insert_rprim(tokens().mesh, recording.clone(), p("/Counted"))
        .unwrap();
    index
        .insert_sprim(tokens().camera, counting(), p("/Camera"))
        .unwrap();
    let t = tokens();
    let missing = Token::new("missing");
    let owned = mesh_fields();
    let fields: Vec<&[Token]> = owned.iter().map(Vec::as_slice).collect();
    let scene = index.scene_index();
    for path in ["/Counted", "/Camera"] {
        let data = scene.prim(&p(path)).data.unwrap();
        for base in [&[t.mesh][..], &[t.xform], &[missing], &[]] {
            let (together, alone) =
                hydra_core::testing::fields_together_and_alone(data.as_ref(), base, &fields, 0.0);
            assert_eq!(together, alone, "{path} {base:?}");
            let mut walked = vec![None; fields.len()];
            hydra_core::data_source::walk_fields(data.as_ref(), base, &fields, 0.0, &mut |i, v| {
                walked[i] = Some(v)
            });
            assert_eq!(together, walked, "{path} {base:?}");
        }
    }
    let data = scene.prim(&p("/Counted")).data.unwrap();
    recording.take_calls();
    let mut read = 0;
    data.sample_fields(&[t.mesh], &fields[2..6], 0.0, &mut |_, _| read += 1);
    assert_eq!(read, 4, "the counts, indices, holes and orientation");
    assert_eq!(calls_of(&recording), [("mesh_topology", 1)]);
    data.sample_fields(&[t.mesh], &[&[t.double_sided]], 0.0, &mut |_, _| {});
    assert_eq!(
        calls_of(&recording),
        [("double_sided", 1)],
        "no topology fetched for a field that does not need it"
    );
    // An array asked twice is whole both times (the first was moved out of the topology).
    let counts: &[Token] = &[t.topology, t.face_vertex_counts];
    let mut twice = Vec::new();
    data.sample_fields(&[t.mesh], &[counts, counts], 0.0, &mut |_, v| twice.push(v));
    let expected = Value::IntArray(Arc::from(vec![4]));
    assert_eq!(twice, [expected.clone(), expected]);
    assert_eq!(calls_of(&recording), [("mesh_topology", 2)]);
}

/// A mesh whose topology sets every field the legacy API has.
struct FullTopology;

impl SceneDelegate for FullTopology {
    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        let t = tokens();
        MeshTopology {
            scheme: t.catmull_clark,
            orientation: t.left_handed,
            face_vertex_counts: Arc::from(vec![3, 3]),
            face_vertex_indices: Arc::from(vec![0, 1, 2, 2, 1, 3]),
            hole_indices: Arc::from(vec![1]),
        }
    }
}

#[test]
fn a_mesh_topology_read_whole_agrees_with_its_fields_and_is_one_delegate_call() {
    let index = index();
    let (defaults, full) = (
        counting(),
        RecordingSceneDelegate::new(Arc::new(FullTopology)),
    );
    index
        .insert_rprim(tokens().mesh, defaults.clone(), p("/Defaults"))
        .unwrap();
    index
        .insert_rprim(tokens().mesh, full.clone(), p("/Full"))
        .unwrap();
    index
        .insert_sprim(tokens().camera, counting(), p("/Camera"))
        .unwrap();
    let t = tokens();
    let scene = index.scene_index();
    for path in ["/Defaults", "/Full", "/Camera"] {
        let data = scene.prim(&p(path)).data.unwrap();
        assert_eq!(
            data.sample_mesh_topology(),
            hydra_core::data_source::walk_mesh_topology(data.as_ref()),
            "{path}"
        );
    }
    defaults.take_calls();
    full.take_calls();
    let whole = |path: &str| scene.prim(&p(path)).data.unwrap().sample_mesh_topology();
    assert_eq!(
        whole("/Defaults"),
        Some(MeshTopology {
            scheme: t.none,
            orientation: t.right_handed,
            face_vertex_counts: Arc::from(vec![4]),
            face_vertex_indices: Arc::from(vec![0, 1, 2, 3]),
            hole_indices: Arc::from(Vec::new()),
        }),
        "Hydra's defaults for what the delegate left empty"
    );
    assert_eq!(calls_of(&defaults), [("mesh_topology", 1)]);
    assert_eq!(
        whole("/Full"),
        Some(FullTopology.mesh_topology(&p("/Full")))
    );
    assert_eq!(calls_of(&full), [("mesh_topology", 1)]);
    assert_eq!(whole("/Camera"), None, "a camera has no mesh");
}

#[test]
fn in_a_batch_the_legacy_scene_index_announces_its_inserts_together_and_in_order() {
    let index = index();
    let recorder = RecordingObserver::new();
    let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
    hydra_core::scene_index::SceneIndex::add_observer(
        index.legacy_scene_index().as_ref(),
        &observer,
    );
    let delegate: Arc<dyn SceneDelegate> = counting();
    index.begin_batch();
    for name in ["/G/A", "/G/B", "/H"] {
        index
            .insert_rprim(tokens().mesh, delegate.clone(), p(name))
            .unwrap();
    }
    assert!(
        index.scene_index().prim(&p("/G/B")).is_defined(),
        "queries see an insert at once"
    );
    assert!(recorder.take().is_empty(), "the Added notice is held");
    // A removal sends what is held first, so the order of changes is kept.
    index.remove_rprim(&p("/G/A")).unwrap();
    index.begin_batch();
    index
        .insert_rprim(tokens().mesh, delegate.clone(), p("/G/C"))
        .unwrap();
    index.end_batch();
    assert!(
        index.scene_index().prim(&p("/G/C")).is_defined(),
        "an inner batch's end sends nothing yet"
    );
    index.end_batch();
    index
        .insert_rprim(tokens().mesh, delegate, p("/Later"))
        .unwrap();
    insta::assert_snapshot!("legacy_index_held_inserts", recorder.take_transcript());
}
