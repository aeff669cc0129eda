//! Tests of the flattening scene index.

use glam::{DMat4, DVec3, Vec3};

use super::*;
use crate::data_source::retained::{RetainedMultiSampled, RetainedSampled};
use crate::scene_index::recording::RecordingObserver;
use crate::scene_index::{PrimEntry, RetainedSceneIndex};
use crate::schema::{
    MaterialBindingSchema, MaterialBindingsSchema, PrimvarSchema, PrimvarsSchema, PurposeSchema,
    VisibilitySchema,
};
use crate::testing::{p, t};

fn translate(x: f64) -> DMat4 {
    DMat4::from_translation(DVec3::new(x, 0.0, 0.0))
}

fn xform(matrix: DMat4, reset: bool) -> (Token, DataSource) {
    (
        tokens().xform,
        DataSource::Container(
            XformSchema::builder()
                .matrix(matrix)
                .reset_xform_stack(reset)
                .build(),
        ),
    )
}

fn visibility(visible: bool) -> (Token, DataSource) {
    (
        tokens().visibility,
        DataSource::Container(VisibilitySchema::builder().visibility(visible).build()),
    )
}

fn purpose(purpose: Token) -> (Token, DataSource) {
    (
        tokens().purpose,
        DataSource::Container(PurposeSchema::builder().purpose(purpose).build()),
    )
}

fn bindings(list: &[(&str, &str, bool)]) -> (Token, DataSource) {
    let mut builder = MaterialBindingsSchema::builder();
    for (purpose, target, strong) in list {
        let mut binding = MaterialBindingSchema::builder().path(p(target));
        if *strong {
            binding = binding.binding_strength(tokens().stronger_than_descendants);
        }
        builder = builder.binding(t(purpose), binding.build());
    }
    (
        tokens().material_bindings,
        DataSource::Container(builder.build()),
    )
}

fn primvars(list: &[(&str, &str, f32)]) -> (Token, DataSource) {
    let mut builder = PrimvarsSchema::builder();
    for (name, interpolation, value) in list {
        builder = builder.primvar(
            t(name),
            PrimvarSchema::builder()
                .primvar_value(*value)
                .interpolation(t(interpolation))
                .build(),
        );
    }
    (tokens().primvars, DataSource::Container(builder.build()))
}

fn add(scene: &RetainedSceneIndex, path: &str, data: Vec<(Token, DataSource)>) {
    scene.add_prims(vec![PrimEntry::new(
        p(path),
        t("xform"),
        Some(RetainedContainer::handle(data)),
    )]);
}

fn world(scene: &FlatteningSceneIndex, path: &str) -> DMat4 {
    let data = scene.prim(&p(path)).data.unwrap();
    let schema = XformSchema::from_prim(&data).unwrap();
    assert_eq!(
        schema.reset_xform_stack().unwrap().value(0.0),
        Ok(true),
        "flattened xforms are marked reset"
    );
    schema.matrix().unwrap().value(0.0).unwrap()
}

fn visible(scene: &FlatteningSceneIndex, path: &str) -> bool {
    let data = scene.prim(&p(path)).data.unwrap();
    VisibilitySchema::from_prim(&data)
        .unwrap()
        .visibility()
        .unwrap()
        .value(0.0)
        .unwrap()
}

fn purpose_of(scene: &FlatteningSceneIndex, path: &str) -> Token {
    let data = scene.prim(&p(path)).data.unwrap();
    PurposeSchema::from_prim(&data)
        .unwrap()
        .purpose()
        .unwrap()
        .value(0.0)
        .unwrap()
}

fn bound(scene: &FlatteningSceneIndex, path: &str, purpose: Token) -> Option<String> {
    let data = scene.prim(&p(path)).data.unwrap();
    let binding = MaterialBindingsSchema::from_prim(&data)?.resolved_binding(purpose)?;
    Some(binding.path()?.value(0.0).ok()?.to_string())
}

fn flattened(input: &Arc<RetainedSceneIndex>) -> Arc<FlatteningSceneIndex> {
    let handle: SceneIndexHandle = input.clone();
    FlatteningSceneIndex::new(handle)
}

#[test]
fn xform_composes_parent_times_local_and_honours_reset() {
    let input = RetainedSceneIndex::new();
    add(&input, "/A", vec![xform(translate(1.0), false)]);
    add(
        &input,
        "/A/B",
        vec![xform(DMat4::from_scale(DVec3::splat(2.0)), false)],
    );
    add(&input, "/A/B/C", vec![xform(translate(3.0), false)]);
    add(&input, "/A/B/NoXform", vec![]);
    add(&input, "/A/B/Reset", vec![xform(translate(5.0), true)]);
    let scene = flattened(&input);
    assert_eq!(
        world(&scene, "/A/B/C"),
        translate(1.0) * DMat4::from_scale(DVec3::splat(2.0)) * translate(3.0)
    );
    assert_eq!(world(&scene, "/A/B/NoXform"), world(&scene, "/A/B"));
    assert_eq!(world(&scene, "/A/B/Reset"), translate(5.0));
    assert_eq!(world(&scene, "/"), DMat4::IDENTITY);
}

#[test]
fn a_local_matrix_under_no_transform_is_not_multiplied() {
    // inf * 0 would turn other entries into NaN if the root's identity were multiplied in.
    let input = RetainedSceneIndex::new();
    let scale = DMat4::from_scale(DVec3::new(f64::INFINITY, 1.0, 1.0));
    add(&input, "/Inf", vec![xform(scale, false)]);
    let scene = flattened(&input);
    let m = world(&scene, "/Inf");
    assert_eq!(m.x_axis.x, f64::INFINITY);
    assert_eq!(m.y_axis.y, 1.0);
    assert_eq!(m.w_axis.x, 0.0);
}

#[test]
fn visibility_is_usd_hierarchical_and_purpose_inherits() {
    let input = RetainedSceneIndex::new();
    add(
        &input,
        "/Hidden",
        vec![visibility(false), purpose(tokens().proxy)],
    );
    add(&input, "/Hidden/Child", vec![]);
    add(
        &input,
        "/Hidden/SaysVisible",
        vec![visibility(true), purpose(tokens().render)],
    );
    add(&input, "/Shown", vec![]);
    add(&input, "/Shown/SelfHidden", vec![visibility(false)]);
    let scene = flattened(&input);
    assert!(!visible(&scene, "/Hidden/Child"));
    assert!(
        !visible(&scene, "/Hidden/SaysVisible"),
        "USD: no visible child under an invisible parent"
    );
    assert!(visible(&scene, "/Shown"));
    assert!(!visible(&scene, "/Shown/SelfHidden"));
    assert_eq!(purpose_of(&scene, "/Hidden/Child"), tokens().proxy);
    assert_eq!(purpose_of(&scene, "/Hidden/SaysVisible"), tokens().render);
    assert_eq!(purpose_of(&scene, "/Shown/SelfHidden"), tokens().geometry);
}

#[test]
fn material_bindings_nearest_wins_unless_an_ancestor_is_stronger() {
    let input = RetainedSceneIndex::new();
    add(&input, "/Set", vec![bindings(&[("", "/Looks/Red", false)])]);
    add(&input, "/Set/Inherits", vec![]);
    add(
        &input,
        "/Set/Direct",
        vec![bindings(&[("", "/Looks/Green", false)])],
    );
    add(
        &input,
        "/Set/Strong",
        vec![bindings(&[("", "/Looks/Blue", true)])],
    );
    add(
        &input,
        "/Set/Strong/Child",
        vec![bindings(&[("", "/Looks/Gold", false)])],
    );
    add(
        &input,
        "/Set/Purposes",
        vec![bindings(&[
            ("preview", "/Looks/Preview", false),
            ("full", "/Looks/Full", false),
        ])],
    );
    let scene = flattened(&input);
    let all = tokens().empty;
    assert_eq!(
        bound(&scene, "/Set/Inherits", all).as_deref(),
        Some("/Looks/Red")
    );
    assert_eq!(
        bound(&scene, "/Set/Direct", all).as_deref(),
        Some("/Looks/Green")
    );
    assert_eq!(
        bound(&scene, "/Set/Strong/Child", all).as_deref(),
        Some("/Looks/Blue")
    );
    assert_eq!(
        bound(&scene, "/Set/Purposes", all).as_deref(),
        Some("/Looks/Red")
    );
    assert_eq!(
        bound(&scene, "/Set/Purposes", tokens().preview).as_deref(),
        Some("/Looks/Preview")
    );
    assert_eq!(
        bound(&scene, "/Set/Purposes", tokens().full).as_deref(),
        Some("/Looks/Full")
    );
    assert_eq!(
        bound(&scene, "/Set/Direct", tokens().preview).as_deref(),
        Some("/Looks/Green")
    );
    assert_eq!(bound(&scene, "/", all), None);
}

/// `/A` with a constant and a vertex primvar, `/A/B` overriding the constant one (as uniform),
/// `/A/C` with none of its own.
fn inheriting_primvars() -> Arc<RetainedSceneIndex> {
    let input = RetainedSceneIndex::new();
    add(
        &input,
        "/A",
        vec![primvars(&[
            ("displayOpacity", "constant", 0.5),
            ("vertexOnly", "vertex", 1.0),
        ])],
    );
    add(
        &input,
        "/A/B",
        vec![primvars(&[("displayOpacity", "uniform", 0.25)])],
    );
    add(&input, "/A/C", vec![]);
    input
}

#[test]
fn constant_primvars_are_inherited_unless_overridden() {
    let input = inheriting_primvars();
    let scene = flattened(&input);
    let value = |path: &str, name: &str| -> Option<Value> {
        let data = scene.prim(&p(path)).data.unwrap();
        Some(
            PrimvarsSchema::from_prim(&data)?
                .primvar(t(name))?
                .value()?
                .value(0.0),
        )
    };
    assert_eq!(value("/A/C", "displayOpacity"), Some(Value::Float(0.5)));
    assert_eq!(
        value("/A/C", "vertexOnly"),
        None,
        "only constant primvars inherit"
    );
    assert_eq!(
        value("/A/B", "displayOpacity"),
        Some(Value::Float(0.25)),
        "own wins"
    );
    // The flattened names are always there (as in Hydra); what a prim inherits nothing of is
    // an empty container, so names and get agree without computing anything to list them.
    let names_of = |path: &str, name: Token| -> Vec<Token> {
        let data = scene.prim(&p(path)).data.unwrap();
        data.get(name)
            .unwrap()
            .as_container()
            .unwrap()
            .names()
            .to_vec()
    };
    assert!(names_of("/", tokens().primvars).is_empty());
    let names = scene.prim(&p("/A/C")).data.unwrap().names();
    assert!(names.contains(&tokens().primvars) && names.contains(&tokens().xform));
    assert!(names_of("/A/C", tokens().material_bindings).is_empty());
}

#[test]
fn shutter_offsets_other_than_zero_walk_the_chain() {
    let input = RetainedSceneIndex::new();
    let animated: SampledHandle = Arc::new(
        RetainedMultiSampled::new(vec![
            (0.0, Value::Matrix4d(translate(0.0))),
            (0.5, Value::Matrix4d(translate(10.0))),
        ])
        .unwrap(),
    );
    input.add_prims(vec![PrimEntry::new(
        p("/Anim"),
        t("xform"),
        Some(RetainedContainer::handle([(
            tokens().xform,
            DataSource::Container(XformSchema::builder().matrix(animated).build()),
        )])),
    )]);
    add(&input, "/Anim/Child", vec![xform(translate(1.0), false)]);
    let scene = flattened(&input);
    let data = scene.prim(&p("/Anim/Child")).data.unwrap();
    let matrix = XformSchema::from_prim(&data).unwrap().matrix().unwrap();
    assert_eq!(matrix.value(0.0), Ok(translate(1.0)));
    assert_eq!(matrix.value(0.5), Ok(translate(10.0) * translate(1.0)));
    assert_eq!(
        matrix.sample_times(0.0, 0.5).unwrap().as_slice(),
        &[0.0, 0.5]
    );
}

#[test]
fn f32_mode_composes_in_single_precision() {
    let input = RetainedSceneIndex::new();
    add(&input, "/A", vec![xform(translate(1.0e8), false)]);
    add(&input, "/A/B", vec![xform(translate(1.0e-3), false)]);
    let f64_scene = flattened(&input);
    let handle: SceneIndexHandle = input.clone();
    let f32_scene = FlatteningSceneIndex::with_precision(handle, Precision::F32);
    assert_eq!(world(&f64_scene, "/A/B").w_axis.x, 1.0e8 + 1.0e-3);
    assert_eq!(
        world(&f32_scene, "/A/B").w_axis.x,
        1.0e8,
        "the offset is lost in single precision"
    );
}

/// A value that tests change in place, as a live scene does before it sends Dirtied.
struct Editable(crate::sync::Mutex<Value>);

impl SampledDataSource for Editable {
    fn value(&self, _shutter_offset: f32) -> Value {
        crate::sync::lock(&self.0).clone()
    }
    fn value_kind(&self) -> Option<ValueKind> {
        Some(crate::sync::lock(&self.0).kind())
    }
}

impl Editable {
    /// An `xform` whose local matrix (first `matrix`) is changed through the handle
    /// returned, without a notice.
    fn xform(matrix: DMat4) -> (Arc<Editable>, (Token, DataSource)) {
        let editable = Arc::new(Editable(crate::sync::Mutex::new(Value::Matrix4d(matrix))));
        let handle: SampledHandle = editable.clone();
        let xform = XformSchema::builder().matrix(handle).build();
        (editable, (tokens().xform, DataSource::Container(xform)))
    }

    fn set(&self, value: Value) {
        *crate::sync::lock(&self.0) = value;
    }
}

/// World matrices the flattening keeps now (its slab's length: the most kept at once).
fn kept_worlds(scene: &FlatteningSceneIndex) -> usize {
    read(&scene.inner.cache).worlds.matrices.len()
}

/// Dirties `path`'s `xform/matrix` on `input`.
fn dirty_matrix(input: &RetainedSceneIndex, path: &str) {
    input
        .dirty_prims(vec![DirtiedEntry {
            path: p(path),
            locators: LocatorSet::from(Locator::parse("xform/matrix").unwrap()),
        }])
        .unwrap();
}

#[test]
fn dirtying_reaches_cached_descendants_only() {
    let input = RetainedSceneIndex::new();
    let matrix = Arc::new(Editable(crate::sync::Mutex::new(Value::Matrix4d(
        translate(1.0),
    ))));
    let shown = Arc::new(Editable(crate::sync::Mutex::new(Value::Bool(true))));
    let matrix_handle: SampledHandle = matrix.clone();
    let shown_handle: SampledHandle = shown.clone();
    add(
        &input,
        "/A",
        vec![
            (
                tokens().xform,
                DataSource::Container(XformSchema::builder().matrix(matrix_handle).build()),
            ),
            (
                tokens().visibility,
                DataSource::Container(VisibilitySchema::builder().visibility(shown_handle).build()),
            ),
        ],
    );
    add(&input, "/A/B", vec![xform(translate(1.0), false)]);
    add(&input, "/A/B/C", vec![]);
    add(&input, "/A/Uncached", vec![]);
    let scene = flattened(&input);
    let recorder = RecordingObserver::new();
    let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
    scene.add_observer(&observer);
    assert_eq!(world(&scene, "/A/B/C").w_axis.x, 2.0);
    assert!(visible(&scene, "/A/B"));
    assert_eq!(scene.cached_prim_count(), 4, "/, /A, /A/B, /A/B/C");

    *crate::sync::lock(&matrix.0) = Value::Matrix4d(translate(5.0));
    *crate::sync::lock(&shown.0) = Value::Bool(false);
    input
        .dirty_prims(vec![DirtiedEntry {
            path: p("/A"),
            locators: LocatorSet::from(Locator::parse("xform/matrix").unwrap()),
        }])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /A { xform/matrix }\ndirtied /A/B { xform }\ndirtied /A/B/C { xform }\n",
        "the uncached sibling is not visited"
    );
    assert_eq!(world(&scene, "/A/B/C").w_axis.x, 6.0);
    assert!(
        visible(&scene, "/A/B"),
        "visibility was not dirtied, so its cached value stands"
    );
    input
        .dirty_prims(vec![DirtiedEntry {
            path: p("/A"),
            locators: LocatorSet::from(Locator::from_token(tokens().visibility)),
        }])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /A { visibility }\ndirtied /A/B { visibility }\n"
    );
    assert!(!visible(&scene, "/A/B"));

    input
        .dirty_prims(vec![DirtiedEntry {
            path: p("/A/B"),
            locators: LocatorSet::from(Locator::parse("primvars/x").unwrap()),
        }])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /A/B { primvars/x }\n",
        "nothing cached for primvars below"
    );
}

#[test]
fn scripted_edits_transcript() {
    let input = RetainedSceneIndex::new();
    add(&input, "/World", vec![xform(translate(1.0), false)]);
    add(&input, "/World/Geom", vec![xform(translate(2.0), false)]);
    add(
        &input,
        "/World/Geom/Cube",
        vec![
            xform(translate(3.0), false),
            bindings(&[("", "/Looks/Red", false)]),
        ],
    );
    let scene = flattened(&input);
    let recorder = RecordingObserver::new();
    let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
    scene.add_observer(&observer);
    let _ = world(&scene, "/World/Geom/Cube");
    let _ = bound(&scene, "/World/Geom/Cube", tokens().empty);
    // Re-add the middle prim with another type: a resync of its cached subtree.
    input.add_prims(vec![PrimEntry::new(p("/World/Geom"), t("scope"), None)]);
    let _ = world(&scene, "/World/Geom/Cube");
    input
        .dirty_prims(vec![DirtiedEntry {
            path: p("/World"),
            locators: [
                Locator::from_token(tokens().xform),
                Locator::from_token(tokens().material_bindings),
            ]
            .into_iter()
            .collect(),
        }])
        .unwrap();
    input
        .rename_prim(&p("/World/Geom"), &p("/World/Moved"))
        .unwrap();
    input.remove_prims(vec![p("/World")]).unwrap();
    insta::assert_snapshot!("flattening_scripted_edits", recorder.take_transcript());
    assert_eq!(
        scene.cached_prim_count(),
        1,
        "only / stays cached after /World is removed"
    );
}

#[test]
fn a_chain_100000_deep_flattens_without_recursion() {
    let input = RetainedSceneIndex::new();
    let mut path = Path::root();
    let name = t("n");
    let data = RetainedContainer::handle([xform(translate(1.0), false)]);
    let mut entries = Vec::new();
    for _ in 0..100_000 {
        path = path.child_unchecked(name);
        entries.push(PrimEntry::new(path.clone(), t("xform"), Some(data.clone())));
    }
    input.add_prims(entries);
    let scene = flattened(&input);
    let data = scene.prim(&path).data.unwrap();
    let matrix = XformSchema::from_prim(&data).unwrap().matrix().unwrap();
    assert_eq!(matrix.value(0.0).unwrap().w_axis.x, 100_000.0);
    assert_eq!(
        matrix.value(0.25).unwrap().w_axis.x,
        100_000.0,
        "other offsets walk the chain in a loop"
    );
    input
        .dirty_prims(vec![DirtiedEntry {
            path: p("/n"),
            locators: LocatorSet::universal(),
        }])
        .unwrap();
    assert_eq!(world(&scene, "/n/n").w_axis.x, 2.0);
    drop(scene);
}

#[test]
fn input_data_passes_through_and_names_agree() {
    let input = RetainedSceneIndex::new();
    add(
        &input,
        "/A",
        vec![(t("custom"), RetainedSampled::data_source(Vec3::ONE))],
    );
    let scene = flattened(&input);
    let data = scene.prim(&p("/A")).data.unwrap();
    for name in data.names() {
        assert!(
            data.get(name).is_some(),
            "{name} is listed and must be served"
        );
    }
    assert_eq!(
        data.get(t("custom"))
            .unwrap()
            .as_sampled()
            .unwrap()
            .value(0.0),
        Value::Vec3f(Vec3::ONE)
    );
    assert_eq!(scene.prim(&p("/A")).ty, t("xform"));
    assert_eq!(scene.child_prim_names(&Path::root()).as_slice(), &[t("A")]);
}

#[test]
fn a_late_read_through_an_old_handle_caches_nothing_stale() {
    let input = RetainedSceneIndex::new();
    let opinions = |x: f64, visible: bool, bound: &str, constant: f32| {
        vec![
            xform(translate(x), false),
            visibility(visible),
            purpose(t(if visible { "render" } else { "proxy" })),
            bindings(&[("", bound, false)]),
            primvars(&[("displayOpacity", "constant", constant)]),
        ]
    };
    add(&input, "/A", opinions(1.0, true, "/M1", 0.1));
    add(&input, "/A/B", vec![]);
    let scene = flattened(&input);
    let early = scene.prim(&p("/A")).data.unwrap();
    // A resync of /A, then a late read of every flattened name through the handle got before it.
    add(&input, "/A", opinions(2.0, false, "/M2", 0.2));
    let matrix = XformSchema::from_prim(&early).unwrap().matrix().unwrap();
    assert_eq!(
        matrix.value(0.0).unwrap().w_axis.x,
        1.0,
        "the old handle's value"
    );
    VisibilitySchema::from_prim(&early)
        .unwrap()
        .visibility()
        .unwrap()
        .value(0.0)
        .unwrap();
    PurposeSchema::from_prim(&early)
        .unwrap()
        .purpose()
        .unwrap()
        .value(0.0)
        .unwrap();
    MaterialBindingsSchema::from_prim(&early).unwrap().names();
    PrimvarsSchema::from_prim(&early).unwrap().names();
    // None of it was cached: fresh reads, of the prim and of its child, see the new opinions.
    assert_eq!(world(&scene, "/A").w_axis.x, 2.0);
    assert_eq!(world(&scene, "/A/B").w_axis.x, 2.0);
    assert!(!visible(&scene, "/A") && !visible(&scene, "/A/B"));
    assert_eq!(purpose_of(&scene, "/A/B"), t("proxy"));
    let child = scene.prim(&p("/A/B")).data.unwrap();
    let binding = MaterialBindingsSchema::from_prim(&child)
        .unwrap()
        .resolved_binding(tokens().empty)
        .and_then(|b| b.path()?.value(0.0).ok());
    assert_eq!(binding, Some(p("/M2")));
    let opacity = PrimvarsSchema::from_prim(&child)
        .unwrap()
        .primvar(t("displayOpacity"))
        .unwrap()
        .primvar_value()
        .unwrap()
        .value(0.0);
    assert_eq!(opacity, Value::Float(0.2));
}

/// Records the address of every Dirtied slice it receives.
#[derive(Default)]
struct SliceAddresses(crate::sync::Mutex<Vec<usize>>);

impl SceneIndexObserver for SliceAddresses {
    fn prims_added(&self, _: &dyn SceneIndex, _: &[AddedEntry]) {}
    fn prims_removed(&self, _: &dyn SceneIndex, _: &[RemovedEntry]) {}
    fn prims_dirtied(&self, _: &dyn SceneIndex, entries: &[DirtiedEntry]) {
        crate::sync::lock(&self.0).push(entries.as_ptr() as usize);
    }
}

#[test]
fn a_batch_that_dirties_no_cached_descendant_is_forwarded_as_the_same_slice() {
    let input = RetainedSceneIndex::new();
    add(&input, "/A", vec![xform(translate(1.0), false)]);
    add(&input, "/A/B", vec![xform(translate(1.0), false)]);
    let scene = flattened(&input);
    let upstream = Arc::new(SliceAddresses::default());
    let downstream = Arc::new(SliceAddresses::default());
    let up: Arc<dyn SceneIndexObserver> = upstream.clone();
    let down: Arc<dyn SceneIndexObserver> = downstream.clone();
    input.add_observer(&up);
    scene.add_observer(&down);
    let dirty = || {
        vec![DirtiedEntry {
            path: p("/A"),
            locators: LocatorSet::from(XformSchema::default_locator()),
        }]
    };
    // Nothing cached below /A: the same slice goes through.
    input.dirty_prims(dirty()).unwrap();
    // /A/B cached: the batch grows, so it is a new one.
    world(&scene, "/A/B");
    input.dirty_prims(dirty()).unwrap();
    let (up, down) = (
        crate::sync::lock(&upstream.0).clone(),
        crate::sync::lock(&downstream.0).clone(),
    );
    assert_eq!(up.len(), 2);
    assert_eq!(down.len(), 2);
    assert_eq!(down[0], up[0], "forwarded without a copy");
    assert_ne!(down[1], up[1], "a batch with added entries is a new slice");
}

#[test]
fn the_locator_addressed_read_agrees_with_the_walk() {
    let input = RetainedSceneIndex::new();
    add(
        &input,
        "/A",
        vec![
            xform(translate(1.0), false),
            visibility(false),
            purpose(t("render")),
        ],
    );
    add(&input, "/A/B", vec![xform(translate(2.0), false)]);
    add(&input, "/A/B/C", vec![purpose(t("proxy"))]);
    add(&input, "/R", vec![xform(translate(5.0), true)]);
    let handle: SceneIndexHandle = input.clone();
    let tk = tokens();
    let locators: [&[Token]; 5] = [
        &[tk.xform, tk.matrix],
        &[tk.visibility, tk.visibility],
        &[tk.purpose, tk.purpose],
        &[tk.xform, tk.reset_xform_stack],
        &[tk.purpose],
    ];
    // A fresh flattening each way, so that neither read finds the other's cache.
    for path in ["/A", "/A/B", "/A/B/C", "/R"] {
        for locator in locators {
            for offset in [0.0, 0.25] {
                let (one, other) = (
                    FlatteningSceneIndex::new(handle.clone()),
                    FlatteningSceneIndex::new(handle.clone()),
                );
                let addressed = one.prim(&p(path)).data.unwrap().sample_at(locator, offset);
                let walked = walk(other.prim(&p(path)).data.unwrap().as_ref(), locator, offset);
                assert_eq!(addressed, walked, "{path} {locator:?} at {offset}");
            }
        }
    }
    let flat = FlatteningSceneIndex::new(handle);
    let data = flat.prim(&p("/A/B/C")).data.unwrap();
    assert_eq!(
        data.sample_at(&[tk.xform, tk.matrix], 0.0),
        Some(Value::Matrix4d(translate(3.0)))
    );
    assert_eq!(
        data.sample_at(&[tk.visibility, tk.visibility], 0.0),
        Some(Value::Bool(false))
    );
    // The read cached what it computed, as the walk would.
    assert_eq!(world(&flat, "/A/B/C"), translate(3.0));
}

/// A matrix that counts its reads, at offsets other than 0 only.
struct Counted {
    reads: crate::sync::AtomicU64,
}

impl SampledDataSource for Counted {
    fn value(&self, shutter_offset: f32) -> Value {
        if shutter_offset != 0.0 {
            self.reads.fetch_add(1, Ordering::SeqCst);
        }
        Value::Matrix4d(translate(f64::from(shutter_offset)))
    }
    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::Matrix4d)
    }
}

#[test]
fn other_shutter_offsets_are_cached_like_offset_zero() {
    let input = RetainedSceneIndex::new();
    let counted = Arc::new(Counted {
        reads: crate::sync::AtomicU64::new(0),
    });
    let handle: SampledHandle = counted.clone();
    input.add_prims(vec![PrimEntry::new(
        p("/Anim"),
        t("xform"),
        Some(RetainedContainer::handle([(
            tokens().xform,
            DataSource::Container(XformSchema::builder().matrix(handle).build()),
        )])),
    )]);
    add(&input, "/Anim/Child", vec![xform(translate(1.0), false)]);
    let scene = flattened(&input);
    let matrix = |path: &str| {
        let data = scene.prim(&p(path)).data.unwrap();
        XformSchema::from_prim(&data).unwrap().matrix().unwrap()
    };
    for _ in 0..3 {
        assert_eq!(
            matrix("/Anim/Child").value(0.5),
            Ok(translate(0.5) * translate(1.0))
        );
        assert_eq!(
            matrix("/Anim/Child").value(-0.25),
            Ok(translate(-0.25) * translate(1.0))
        );
    }
    assert_eq!(
        counted.reads.load(Ordering::SeqCst),
        2,
        "one walk per offset"
    );
    // A notice makes the next read walk again.
    input
        .dirty_prims(vec![DirtiedEntry {
            path: p("/Anim"),
            locators: LocatorSet::from(XformSchema::default_locator()),
        }])
        .unwrap();
    assert_eq!(
        matrix("/Anim/Child").value(0.5),
        Ok(translate(0.5) * translate(1.0))
    );
    assert_eq!(counted.reads.load(Ordering::SeqCst), 3);
}

#[test]
fn world_slots_are_reused_across_chunks() {
    let mut worlds = Worlds::default();
    let slots: Vec<World> = (0..600)
        .map(|i| worlds.set(World::UNCACHED, Some(translate(i as f64))))
        .collect();
    assert_eq!(slots[599], World(599), "three chunks, filled in order");
    for (i, slot) in slots.iter().enumerate() {
        assert_eq!(worlds.get(*slot), Some(Some(translate(i as f64))));
    }
    // Overwriting keeps the slot; an unauthored world gives it back; a new one takes it.
    assert_eq!(worlds.set(slots[3], Some(translate(-3.0))), slots[3]);
    assert_eq!(worlds.get(slots[3]), Some(Some(translate(-3.0))));
    assert_eq!(worlds.set(slots[300], None), World::UNAUTHORED);
    worlds.release(slots[10]);
    let reused = [
        worlds.set(World::UNCACHED, Some(translate(0.5))),
        worlds.set(World::UNCACHED, Some(translate(0.25))),
    ];
    assert_eq!(reused, [World(10), World(300)]);
    assert_eq!(worlds.get(World(300)), Some(Some(translate(0.25))));
    assert_eq!(
        worlds.set(World::UNCACHED, Some(translate(7.0))),
        World(600),
        "the free list is empty: a new slot"
    );
    assert_eq!(worlds.get(World::UNAUTHORED), Some(None));
    assert_eq!(worlds.get(World::UNCACHED), None);
}

/// An interpolation that counts its reads.
struct CountedInterpolation {
    reads: crate::sync::AtomicU64,
}

impl SampledDataSource for CountedInterpolation {
    fn value(&self, _: f32) -> Value {
        self.reads.fetch_add(1, Ordering::SeqCst);
        Value::Token(tokens().constant)
    }
    fn value_kind(&self) -> Option<ValueKind> {
        Some(ValueKind::Token)
    }
}

#[test]
fn a_prims_constant_primvars_are_found_when_a_child_first_asks() {
    let input = RetainedSceneIndex::new();
    let counted = Arc::new(CountedInterpolation {
        reads: crate::sync::AtomicU64::new(0),
    });
    let interpolation: SampledHandle = counted.clone();
    let opacity = PrimvarSchema::builder()
        .primvar_value(0.5f32)
        .interpolation(interpolation)
        .build();
    let own = PrimvarsSchema::builder()
        .primvar(t("displayOpacity"), opacity)
        .build();
    add(
        &input,
        "/A",
        vec![(tokens().primvars, DataSource::Container(own))],
    );
    add(&input, "/A/B", vec![]);
    add(&input, "/A/C", vec![]);
    let scene = flattened(&input);
    let opacity_of = |path: &str| -> Option<Value> {
        let data = scene.prim(&p(path)).data.unwrap();
        let primvars = PrimvarsSchema::from_prim(&data)?;
        assert_eq!(primvars.names().to_vec(), vec![t("displayOpacity")]);
        Some(primvars.primvar(t("displayOpacity"))?.value()?.value(0.0))
    };
    let reads = || counted.reads.load(Ordering::SeqCst);
    assert_eq!(opacity_of("/A"), Some(Value::Float(0.5)));
    assert_eq!(reads(), 0, "the prim's own primvars need no scan");
    assert_eq!(opacity_of("/A/B"), Some(Value::Float(0.5)));
    assert_eq!(reads(), 1, "the first child finds the parent's constants");
    assert_eq!(opacity_of("/A/C"), Some(Value::Float(0.5)));
    assert_eq!(reads(), 1, "found once, on the parent's cache entry");
}

#[test]
fn a_world_read_once_is_handed_out_and_kept_from_its_second_read() {
    let input = RetainedSceneIndex::new();
    let (leaf, leaf_xform) = Editable::xform(translate(2.0));
    add(&input, "/A", vec![xform(translate(1.0), false)]);
    add(&input, "/A/B", vec![leaf_xform]);
    let scene = flattened(&input);
    let recorder = RecordingObserver::new();
    let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
    scene.add_observer(&observer);

    assert_eq!(world(&scene, "/A/B").w_axis.x, 3.0);
    assert_eq!(
        kept_worlds(&scene),
        1,
        "the parent the walk needed, not the leaf read once"
    );
    // Changed without a notice: what a read returns now shows whether it was kept.
    leaf.set(Value::Matrix4d(translate(4.0)));
    assert_eq!(world(&scene, "/A/B").w_axis.x, 5.0, "computed again");
    assert_eq!(kept_worlds(&scene), 2, "kept from the second read on");
    leaf.set(Value::Matrix4d(translate(6.0)));
    assert_eq!(world(&scene, "/A/B").w_axis.x, 5.0, "the kept world");

    dirty_matrix(&input, "/A");
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /A { xform/matrix }\ndirtied /A/B { xform }\n"
    );
    assert_eq!(world(&scene, "/A/B").w_axis.x, 7.0);
    assert_eq!(
        kept_worlds(&scene),
        2,
        "no slot added: the parent's world takes one the edit freed"
    );
    dirty_matrix(&input, "/A");
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /A { xform/matrix }\ndirtied /A/B { xform }\n",
        "a leaf read once since the last edit is dirtied as a kept one is"
    );
}

#[test]
fn a_top_down_traversal_keeps_each_parent_when_its_first_child_is_read() {
    let input = RetainedSceneIndex::new();
    let (middle, middle_xform) = Editable::xform(translate(1.0));
    add(&input, "/G", vec![xform(translate(10.0), false)]);
    add(&input, "/G/A", vec![middle_xform]);
    add(&input, "/G/A/B", vec![xform(translate(2.0), false)]);
    add(&input, "/G/A/B/C", vec![xform(translate(3.0), false)]);
    let scene = flattened(&input);
    let recorder = RecordingObserver::new();
    let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
    scene.add_observer(&observer);

    assert_eq!(world(&scene, "/G").w_axis.x, 10.0);
    assert_eq!(world(&scene, "/G/A").w_axis.x, 11.0);
    assert_eq!(kept_worlds(&scene), 1, "/G, for its child; /G/A read once");
    // Changed without a notice: the next read computes /G/A again, from its input.
    middle.set(Value::Matrix4d(translate(4.0)));
    assert_eq!(
        world(&scene, "/G/A/B").w_axis.x,
        16.0,
        "the grandparent's kept world, the parent's again"
    );
    assert_eq!(world(&scene, "/G/A/B/C").w_axis.x, 19.0);
    assert_eq!(
        kept_worlds(&scene),
        3,
        "/G, /G/A, /G/A/B; the leaf read once"
    );
    middle.set(Value::Matrix4d(translate(5.0)));
    assert_eq!(world(&scene, "/G/A").w_axis.x, 14.0, "kept for its child");

    dirty_matrix(&input, "/G");
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /G { xform/matrix }\ndirtied /G/A { xform }\ndirtied /G/A/B { xform }\n\
         dirtied /G/A/B/C { xform }\n"
    );
    assert_eq!(world(&scene, "/G/A/B/C").w_axis.x, 20.0);
}

#[test]
fn a_deciding_opinion_is_read_not_cached_until_a_child_needs_it() {
    let input = RetainedSceneIndex::new();
    let matrix = Arc::new(Editable(crate::sync::Mutex::new(Value::Matrix4d(
        translate(1.0),
    ))));
    let matrix_handle: SampledHandle = matrix.clone();
    let reset_xform = XformSchema::builder()
        .matrix(matrix_handle)
        .reset_xform_stack(true)
        .build();
    add(
        &input,
        "/Legacy",
        vec![(tokens().xform, DataSource::Container(reset_xform))],
    );
    add(&input, "/Legacy/Child", vec![xform(translate(2.0), false)]);
    let scene = flattened(&input);
    let recorder = RecordingObserver::new();
    let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
    scene.add_observer(&observer);
    assert_eq!(world(&scene, "/Legacy").w_axis.x, 1.0);
    assert_eq!(
        scene.cached_prim_count(),
        0,
        "a reset prim's world is its local matrix: read again, not stored"
    );
    *crate::sync::lock(&matrix.0) = Value::Matrix4d(translate(4.0));
    assert_eq!(
        world(&scene, "/Legacy").w_axis.x,
        4.0,
        "nothing cached, nothing stale (the input's own value drifted without a notice)"
    );
    assert_eq!(world(&scene, "/Legacy/Child").w_axis.x, 6.0);
    assert_eq!(
        scene.cached_prim_count(),
        2,
        "the child's walk cached the parent it needed"
    );
    input
        .dirty_prims(vec![DirtiedEntry {
            path: p("/Legacy"),
            locators: LocatorSet::from(XformSchema::default_locator()),
        }])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /Legacy { xform }\ndirtied /Legacy/Child { xform }\n"
    );
}

#[test]
fn a_primvar_read_by_locator_agrees_with_the_walk_whatever_is_inherited() {
    // Own primvars over inherited ones (/A/B), inherited only (/A/C), own only (/A, /D), and
    // none at all (/E).
    let input = inheriting_primvars();
    add(&input, "/D", vec![primvars(&[("width", "vertex", 2.0)])]);
    add(&input, "/E", vec![]);
    let handle: SceneIndexHandle = input.clone();
    let tk = tokens();
    let names = ["displayOpacity", "vertexOnly", "width", "missing"];
    let fields = [tk.primvar_value, tk.interpolation, tk.indices];
    for path in ["/A", "/A/B", "/A/C", "/D", "/E"] {
        for name in names {
            for field in fields {
                let locator = [tk.primvars, t(name), field];
                let (one, other) = (
                    FlatteningSceneIndex::new(handle.clone()),
                    FlatteningSceneIndex::new(handle.clone()),
                );
                let addressed = one.prim(&p(path)).data.unwrap().sample_at(&locator, 0.0);
                let walked = walk(other.prim(&p(path)).data.unwrap().as_ref(), &locator, 0.0);
                assert_eq!(addressed, walked, "{path} {locator:?}");
            }
        }
    }
    let flat = FlatteningSceneIndex::new(handle);
    let value = |path: &str, name: &str| {
        flat.prim(&p(path))
            .data
            .unwrap()
            .sample_at(&[tk.primvars, t(name), tk.primvar_value], 0.0)
    };
    assert_eq!(value("/A/C", "displayOpacity"), Some(Value::Float(0.5)));
    assert_eq!(value("/A/B", "displayOpacity"), Some(Value::Float(0.25)));
    assert_eq!(value("/D", "width"), Some(Value::Float(2.0)));
    assert_eq!(value("/E", "width"), None);
    // Read again after the first reads (some cached, some not stored): the same answers.
    assert_eq!(value("/A/C", "displayOpacity"), Some(Value::Float(0.5)));
    assert_eq!(value("/D", "width"), Some(Value::Float(2.0)));
}

#[test]
fn a_primvar_read_with_the_parent_cached_agrees_with_the_walk() {
    // With each parent cached, a fresh handle may answer from the input without resolving its
    // primvars: under a parent passing nothing (/G/L, /G/Bare, and the root's children) but not
    // under one passing a constant primvar (/A/B, /A/C).
    let input = inheriting_primvars();
    add(&input, "/G", vec![]);
    add(&input, "/G/L", vec![primvars(&[("width", "vertex", 2.0)])]);
    add(&input, "/G/Bare", vec![]);
    let handle: SceneIndexHandle = input.clone();
    let tk = tokens();
    let paths = ["/A", "/A/B", "/A/C", "/G", "/G/L", "/G/Bare"];
    let names = ["displayOpacity", "vertexOnly", "width", "missing"];
    let warm = FlatteningSceneIndex::new(handle.clone());
    for path in paths {
        walk(
            warm.prim(&p(path)).data.unwrap().as_ref(),
            &[tk.primvars, t("displayOpacity"), tk.primvar_value],
            0.0,
        );
    }
    for path in paths {
        for name in names {
            let base = [tk.primvars, t(name)];
            let fields: [&[Token]; 3] = [&[tk.primvar_value], &[tk.interpolation], &[tk.indices]];
            let walked: Vec<Option<Value>> = fields
                .iter()
                .map(|field| {
                    let cold = FlatteningSceneIndex::new(handle.clone());
                    let locator = [base[0], base[1], field[0]];
                    walk(cold.prim(&p(path)).data.unwrap().as_ref(), &locator, 0.0)
                })
                .collect();
            let addressed: Vec<Option<Value>> = fields
                .iter()
                .map(|field| {
                    let locator = [base[0], base[1], field[0]];
                    warm.prim(&p(path)).data.unwrap().sample_at(&locator, 0.0)
                })
                .collect();
            let mut together = vec![None; fields.len()];
            warm.prim(&p(path)).data.unwrap().sample_fields(
                &base,
                &fields,
                0.0,
                &mut |i, value| together[i] = Some(value),
            );
            assert_eq!(addressed, walked, "{path} {name} by locator");
            assert_eq!(together, walked, "{path} {name} together");
        }
    }
    let value = |path: &str, name: &str| {
        warm.prim(&p(path))
            .data
            .unwrap()
            .sample_at(&[tk.primvars, t(name), tk.primvar_value], 0.0)
    };
    assert_eq!(value("/A/C", "displayOpacity"), Some(Value::Float(0.5)));
    assert_eq!(value("/G/L", "width"), Some(Value::Float(2.0)));
    assert_eq!(value("/G/L", "displayOpacity"), None);
}

#[test]
fn fields_read_together_agree_with_reading_each() {
    // Flattened groups (xform, visibility, primvars) and one passed through from the input
    // (mesh), on a prim that inherits constant primvars (/A/C), on ones that do not, and on
    // one whose world transform is not its local one (/T/M).
    let input = inheriting_primvars();
    let tk = tokens();
    let mesh = (
        tk.mesh,
        DataSource::Container(
            crate::schema::MeshSchema::builder()
                .subdivision_scheme(t("catmullClark"))
                .topology(
                    crate::schema::MeshTopologySchema::builder()
                        .face_vertex_counts(Arc::<[i32]>::from(vec![3]))
                        .face_vertex_indices(Arc::<[i32]>::from(vec![0, 1, 2]))
                        .build(),
                )
                .build(),
        ),
    );
    add(&input, "/T", vec![xform(translate(1.0), false)]);
    add(&input, "/T/M", vec![mesh, xform(translate(2.0), false)]);
    let flat = FlatteningSceneIndex::new(input);
    let groups: [(Vec<Token>, Vec<Vec<Token>>); 5] = [
        (
            vec![tk.mesh],
            vec![
                vec![tk.subdivision_scheme],
                vec![tk.topology, tk.face_vertex_counts],
                vec![tk.topology, tk.face_vertex_indices],
                vec![tk.topology, tk.hole_indices],
                vec![tk.topology],
            ],
        ),
        (
            vec![tk.xform],
            vec![vec![tk.matrix], vec![tk.reset_xform_stack]],
        ),
        (vec![tk.visibility], vec![vec![tk.visibility]]),
        (
            vec![tk.primvars, t("displayOpacity")],
            vec![
                vec![tk.primvar_value],
                vec![tk.interpolation],
                vec![tk.indices],
            ],
        ),
        (
            vec![],
            vec![
                vec![tk.xform, tk.matrix],
                vec![tk.mesh, tk.subdivision_scheme],
            ],
        ),
    ];
    for path in ["/A", "/A/C", "/T/M", "/Nowhere"] {
        let Some(data) = flat.prim(&p(path)).data else {
            continue;
        };
        for (base, fields) in &groups {
            let fields: Vec<&[Token]> = fields.iter().map(Vec::as_slice).collect();
            let mut together = vec![None; fields.len()];
            data.sample_fields(base, &fields, 0.0, &mut |i, value| {
                together[i] = Some(value)
            });
            let each: Vec<Option<Value>> = fields
                .iter()
                .map(|field| {
                    let locator: Vec<Token> = base.iter().chain(field.iter()).copied().collect();
                    data.sample_at(&locator, 0.0)
                })
                .collect();
            assert_eq!(together, each, "{path} {base:?}");
        }
        assert_eq!(
            data.sample_mesh_topology(),
            crate::data_source::walk_mesh_topology(data.as_ref()),
            "{path}: the topology whole"
        );
        for offset in [0.0, 0.25] {
            assert_eq!(
                data.sample_transform(offset),
                crate::data_source::walk_transform(data.as_ref(), offset),
                "{path}: the transform whole at {offset}"
            );
            for name in [t("displayOpacity"), t("vertexOnly"), t("missing")] {
                assert_eq!(
                    data.sample_primvar_value(name, offset),
                    crate::data_source::walk_primvar_value(data.as_ref(), name, offset),
                    "{path}: primvar {name} whole at {offset}"
                );
            }
        }
    }
    assert_eq!(
        flat.prim(&p("/T/M")).data.unwrap().sample_mesh_topology(),
        Some(crate::legacy::MeshTopology {
            scheme: t("catmullClark"),
            orientation: tk.right_handed,
            face_vertex_counts: Arc::from(vec![3]),
            face_vertex_indices: Arc::from(vec![0, 1, 2]),
            hole_indices: Arc::from(Vec::new()),
        }),
        "the input's topology, whole"
    );
    assert_eq!(
        flat.prim(&p("/A")).data.unwrap().sample_mesh_topology(),
        None
    );
    let whole = |path: &str, name: &str| {
        flat.prim(&p(path))
            .data
            .unwrap()
            .sample_primvar_value(t(name), 0.0)
    };
    assert_eq!(whole("/A", "vertexOnly"), Value::Float(1.0), "its own");
    assert_eq!(
        whole("/A/C", "displayOpacity"),
        Value::Float(0.5),
        "inherited"
    );
    assert_eq!(
        whole("/A/C", "vertexOnly"),
        Value::Empty,
        "only constant primvars inherit"
    );
    assert_eq!(
        flat.prim(&p("/T/M")).data.unwrap().sample_transform(0.0),
        Some(translate(3.0)),
        "the world matrix"
    );
    let mut read = Vec::new();
    flat.prim(&p("/T/M")).data.unwrap().sample_fields(
        &[],
        &[&[tk.mesh, tk.subdivision_scheme], &[tk.xform, tk.matrix]],
        0.0,
        &mut |i, value| read.push((i, value)),
    );
    assert_eq!(
        read,
        [
            (0, Value::Token(t("catmullClark"))),
            (1, Value::Matrix4d(translate(3.0)))
        ],
        "the input's mesh, the flattened transform"
    );
}

#[test]
fn binding_sets_no_prim_holds_are_pruned() {
    let input = RetainedSceneIndex::new();
    let scene = flattened(&input);
    let read_bindings = |path: &str| {
        let data = scene.prim(&p(path)).data.expect("a prim");
        assert_eq!(
            MaterialBindingsSchema::from_prim(&data)
                .expect("bindings")
                .names()
                .len(),
            1
        );
    };
    add(
        &input,
        "/Kept",
        vec![bindings(&[("", "/Looks/Kept", false)])],
    );
    read_bindings("/Kept");
    for round in 0..8 {
        let paths: Vec<String> = (0..MIN_PRUNE).map(|i| format!("/R{round}x{i}")).collect();
        for (i, path) in paths.iter().enumerate() {
            let look = format!("/Looks/L{round}x{i}");
            add(&input, path, vec![bindings(&[("", &look, false)])]);
            read_bindings(path);
        }
        // Removed prims leave the cache: their sets are held by nothing but the map.
        input
            .remove_prims(paths.iter().map(|path| p(path)).collect())
            .expect("known prims");
    }
    let shared = read(&scene.inner.bindings);
    assert!(
        shared.sets.len() <= 2 * MIN_PRUNE,
        "{} sets kept after {} were seen",
        shared.sets.len(),
        8 * MIN_PRUNE + 1
    );
    let kept: Arc<[Binding]> = Arc::from([(tokens().empty, p("/Looks/Kept"), false)]);
    assert!(
        shared.sets.contains_key(&kept),
        "a set a cached prim holds stays"
    );
}

#[test]
fn a_parent_found_passing_no_primvars_is_not_remembered_past_a_notice() {
    // /G passes nothing down to its children, each with a vertex primvar of its own.
    let input = RetainedSceneIndex::new();
    add(&input, "/G", vec![]);
    for leaf in ["/G/L", "/G/M", "/G/N"] {
        add(&input, leaf, vec![primvars(&[("width", "vertex", 2.0)])]);
    }
    let scene = flattened(&input);
    let tk = tokens();
    let read = |path: &str, name: &str| {
        scene
            .prim(&p(path))
            .data
            .unwrap()
            .sample_at(&[tk.primvars, t(name), tk.primvar_value], 0.0)
    };
    // /G/L resolves its primvars, which caches /G; /G/M finds /G cached passing nothing, and
    // this thread remembers it for /G's next children.
    assert_eq!(read("/G/L", "displayOpacity"), None);
    assert_eq!(read("/G/M", "displayOpacity"), None);
    assert_eq!(read("/G/M", "width"), Some(Value::Float(2.0)));
    add(
        &input,
        "/G",
        vec![primvars(&[("displayOpacity", "constant", 0.5)])],
    );
    assert_eq!(
        read("/G/N", "displayOpacity"),
        Some(Value::Float(0.5)),
        "what /G passed before the notice is not what it passes after"
    );
    assert_eq!(read("/G/N", "width"), Some(Value::Float(2.0)));
}
