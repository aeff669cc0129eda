//! Tests of the dependency forwarding scene index, including the material-binding example of
//! the design document ("Dependency Example: Material Bindings").

use super::*;
use crate::data_source::retained::{RetainedContainer, RetainedSampled};
use crate::data_source::{ContainerDataSource, ContainerHandle, DataSource, Names};
use crate::scene_index::recording::RecordingObserver;
use crate::scene_index::{PrimEntry, RetainedSceneIndex};
use crate::schema::DependencySchema;
use crate::testing::{p, t};
use crate::token::Token;

fn l(text: &str) -> Locator {
    Locator::parse(text).unwrap()
}

fn dirty(path: &str, locators: &[&str]) -> DirtiedEntry {
    DirtiedEntry {
        path: p(path),
        locators: locators.iter().map(|x| l(x)).collect(),
    }
}

fn dependency(on: Option<&str>, on_locator: &str, affected: &str) -> ContainerHandle {
    let mut builder = DependencySchema::builder()
        .depended_on_data_source_locator(l(on_locator))
        .affected_data_source_locator(l(affected));
    if let Some(on) = on {
        builder = builder.depended_on_prim_path(p(on));
    }
    builder.build()
}

/// `/Geom/MyMesh` as in the design document: its `materialBinding` names a material, and its
/// `__dependencies` are derived from that binding each time they are read.
struct MyMesh {
    binding: Mutex<Path>,
}

impl ContainerDataSource for MyMesh {
    fn names(&self) -> Names {
        [t("materialBinding"), tokens().dependencies]
            .into_iter()
            .collect()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let bound = lock(&self.binding).clone();
        if name == t("materialBinding") {
            return Some(RetainedSampled::data_source(bound));
        }
        if name != tokens().dependencies {
            return None;
        }
        Some(
            DependenciesSchema::builder()
                .dependency(
                    t("material"),
                    dependency(Some(&bound.to_string()), "material", "resolvedMaterial"),
                )
                .dependency(
                    t("binding"),
                    dependency(None, "materialBinding", "resolvedMaterial"),
                )
                .dependency(
                    t("dependencies"),
                    dependency(None, "materialBinding", "__dependencies"),
                )
                .build()
                .into(),
        )
    }
}

fn observed(scene: &Arc<DependencyForwardingSceneIndex>) -> Arc<RecordingObserver> {
    let recorder = RecordingObserver::new();
    let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
    scene.add_observer(&observer);
    recorder
}

#[test]
fn the_material_binding_example_of_the_design_document() {
    let input = RetainedSceneIndex::new();
    let mesh = Arc::new(MyMesh {
        binding: Mutex::new(p("/Materials/Metal")),
    });
    let mesh_data: ContainerHandle = mesh.clone();
    input.add_prims(vec![
        PrimEntry::new(p("/Materials/Metal"), tokens().material, None),
        PrimEntry::new(p("/Materials/Plastic"), tokens().material, None),
    ]);
    let handle: SceneIndexHandle = input.clone();
    let scene = DependencyForwardingSceneIndex::new(handle);
    let recorder = observed(&scene);
    // Learned on add: nobody has pulled the mesh.
    input.add_prims(vec![PrimEntry::new(
        p("/Geom/MyMesh"),
        tokens().mesh,
        Some(mesh_data),
    )]);
    assert_eq!(scene.dependency_count(), 3);
    recorder.take();

    input
        .dirty_prims(vec![dirty("/Materials/Metal", &["material"])])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /Materials/Metal { material }\ndirtied /Geom/MyMesh { resolvedMaterial }\n"
    );

    *lock(&mesh.binding) = p("/Materials/Plastic");
    input
        .dirty_prims(vec![dirty("/Geom/MyMesh", &["materialBinding"])])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /Geom/MyMesh { __dependencies, materialBinding, resolvedMaterial }\n"
    );

    input
        .dirty_prims(vec![dirty("/Materials/Metal", &["material"])])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /Materials/Metal { material }\n",
        "Metal no longer reaches MyMesh"
    );
    input
        .dirty_prims(vec![dirty("/Materials/Plastic", &["material/surface"])])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /Materials/Plastic { material/surface }\ndirtied /Geom/MyMesh { resolvedMaterial }\n"
    );
    input
        .dirty_prims(vec![dirty("/Materials/Plastic", &["xform"])])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /Materials/Plastic { xform }\n",
        "locators must intersect"
    );
}

fn prim_depending_on(on: &str, on_locator: &str, affected: &str) -> ContainerHandle {
    RetainedContainer::handle([(
        tokens().dependencies,
        DataSource::Container(
            DependenciesSchema::builder()
                .dependency(t("d"), dependency(Some(on), on_locator, affected))
                .build(),
        ),
    )])
}

#[test]
fn a_three_prim_cycle_terminates_with_one_entry_per_prim() {
    let input = RetainedSceneIndex::new();
    input.add_prims(vec![
        PrimEntry::new(p("/A"), t("x"), Some(prim_depending_on("/B", "v", "v"))),
        PrimEntry::new(p("/B"), t("x"), Some(prim_depending_on("/C", "v", "v"))),
        PrimEntry::new(p("/C"), t("x"), Some(prim_depending_on("/A", "v", "v"))),
    ]);
    let handle: SceneIndexHandle = input.clone();
    let scene = DependencyForwardingSceneIndex::new(handle);
    let recorder = observed(&scene);
    input
        .dirty_prims(vec![dirty("/A", &["v"]), dirty("/B", &["w"])])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /A { v }\ndirtied /B { v, w }\ndirtied /C { v }\n"
    );
}

#[test]
fn adding_and_removing_a_depended_on_prim_or_its_ancestor_dirties_dependents() {
    let input = RetainedSceneIndex::new();
    input.add_prims(vec![PrimEntry::new(
        p("/Mesh"),
        tokens().mesh,
        Some(prim_depending_on(
            "/Looks/Metal",
            "material",
            "resolvedMaterial",
        )),
    )]);
    let handle: SceneIndexHandle = input.clone();
    let scene = DependencyForwardingSceneIndex::new(handle);
    let recorder = observed(&scene);
    input.add_prims(vec![PrimEntry::new(
        p("/Looks/Metal"),
        tokens().material,
        None,
    )]);
    assert_eq!(
        recorder.take_transcript(),
        "added /Looks ()\nadded /Looks/Metal (material)\n--\ndirtied /Mesh { resolvedMaterial }\n"
    );
    input.add_prims(vec![PrimEntry::new(p("/Looks"), t("scope"), None)]);
    assert_eq!(
        recorder.take_transcript(),
        "added /Looks (scope)\n--\ndirtied /Mesh { resolvedMaterial }\n"
    );
    input.remove_prims(vec![p("/Looks")]).unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "removed /Looks\n--\ndirtied /Mesh { resolvedMaterial }\n"
    );
    // The declaration survives the removal: re-adding the material reaches the mesh again.
    input.add_prims(vec![PrimEntry::new(
        p("/Looks/Metal"),
        tokens().material,
        None,
    )]);
    assert!(
        recorder
            .take_transcript()
            .ends_with("dirtied /Mesh { resolvedMaterial }\n")
    );
    // Removing the dependent forgets its dependencies.
    input.remove_prims(vec![p("/Mesh")]).unwrap();
    assert_eq!(scene.dependency_count(), 0);
    recorder.take();
    input
        .dirty_prims(vec![dirty("/Looks/Metal", &["material"])])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /Looks/Metal { material }\n"
    );
}

#[test]
fn batches_that_reach_nothing_are_forwarded_unchanged() {
    let input = RetainedSceneIndex::new();
    input.add_prims(vec![
        PrimEntry::new(p("/A"), t("x"), None),
        PrimEntry::new(p("/B"), t("x"), None),
    ]);
    let handle: SceneIndexHandle = input.clone();
    let scene = DependencyForwardingSceneIndex::new(handle);
    let recorder = observed(&scene);
    input
        .dirty_prims(vec![
            dirty("/A", &["xform"]),
            dirty("/B", &["primvars/points"]),
        ])
        .unwrap();
    assert_eq!(
        recorder.take_transcript(),
        "dirtied /A { xform }\ndirtied /B { primvars/points }\n"
    );
    assert_eq!(scene.prim(&p("/A")).ty, t("x"), "prims pass through");
    assert_eq!(
        scene.child_prim_names(&Path::root()).as_slice(),
        &[t("A"), t("B")]
    );
}

#[test]
fn removing_many_dependents_costs_what_is_removed() {
    let input = RetainedSceneIndex::new();
    let entries: Vec<PrimEntry> = (0..2000)
        .map(|i| {
            PrimEntry::new(
                p(&format!("/Group/M{i}")),
                tokens().mesh,
                Some(prim_depending_on(
                    "/Looks/Shared",
                    "material",
                    "resolvedMaterial",
                )),
            )
        })
        .collect();
    input.add_prims(entries);
    let handle: SceneIndexHandle = input.clone();
    let scene = DependencyForwardingSceneIndex::new(handle);
    assert_eq!(scene.dependency_count(), 2000);
    input
        .remove_prims((0..1000).map(|i| p(&format!("/Group/M{i}"))).collect())
        .unwrap();
    assert_eq!(scene.dependency_count(), 1000);
    input.remove_prims(vec![p("/Group")]).unwrap();
    assert_eq!(scene.dependency_count(), 0);
    assert!(
        lock(&scene.table).nodes.len() <= 1,
        "the table is pruned back to the root"
    );
}

#[test]
fn scripted_edits_transcript() {
    let input = RetainedSceneIndex::new();
    input.add_prims(vec![PrimEntry::new(
        p("/Looks/Metal"),
        tokens().material,
        None,
    )]);
    let handle: SceneIndexHandle = input.clone();
    let scene = DependencyForwardingSceneIndex::new(handle);
    let recorder = observed(&scene);
    input.add_prims(vec![PrimEntry::new(
        p("/World/Mesh"),
        tokens().mesh,
        Some(prim_depending_on(
            "/Looks/Metal",
            "material",
            "resolvedMaterial",
        )),
    )]);
    input.add_prims(vec![PrimEntry::new(p("/Looks/Metal"), t("scope"), None)]);
    input
        .dirty_prims(vec![dirty("/Looks/Metal", &["material", "xform"])])
        .unwrap();
    input.rename_prim(&p("/Looks"), &p("/Materials")).unwrap();
    input.remove_prims(vec![p("/World")]).unwrap();
    insta::assert_snapshot!(
        "dependency_forwarding_scripted_edits",
        recorder.take_transcript()
    );
}
