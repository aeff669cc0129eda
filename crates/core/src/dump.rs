//! Deterministic text dumps of data sources and scene indices, for snapshots and for people.
//!
//! Format: one line per data source, indented two spaces per level; container children sorted
//! by name (token byte order); vector elements as `[i]`; sampled data sources as
//! `name: value-at-0` (the empty name, such as the all-purpose binding, as `""`), followed by `(samples: [...])` when they vary; blocks as `<block>`; a
//! name a container lists but does not return as `<missing>` (a bug worth seeing). Arrays print
//! at most [`DumpOptions::max_array_elements`] elements and their length. A scene dump prints
//! each prim in pre-order as `path (type)` with its data beneath.
//!
//! Both dumps are iterative: depth is limited by [`DumpOptions::max_depth`] (a self-referential
//! lazy container prints `<depth limit>` instead of running forever), never by the stack.

use std::fmt::Write;

use crate::data_source::{ContainerHandle, DataSource};
use crate::path::Path;
use crate::scene_index::{PrimView, SceneIndex};
use crate::token::Token;

/// How much a dump prints.
#[derive(Clone, Copy, Debug)]
pub struct DumpOptions {
    /// Array elements printed before `... N total`.
    pub max_array_elements: usize,
    /// Data source nesting printed before `<depth limit>`.
    pub max_depth: usize,
}

impl Default for DumpOptions {
    fn default() -> DumpOptions {
        DumpOptions {
            max_array_elements: 16,
            max_depth: 64,
        }
    }
}

enum Label {
    Name(Token),
    Index(usize),
}

struct Item {
    depth: usize,
    label: Label,
    data: Option<DataSource>,
}

fn push_children(stack: &mut Vec<Item>, container: &ContainerHandle, depth: usize) {
    let mut names = container.names();
    names.sort();
    for &name in names.iter().rev() {
        stack.push(Item {
            depth,
            label: Label::Name(name),
            data: container.get(name),
        });
    }
}

fn write_items(out: &mut String, mut stack: Vec<Item>, base_indent: usize, options: DumpOptions) {
    while let Some(item) = stack.pop() {
        let indent = "  ".repeat(base_indent + item.depth);
        let label = match item.label {
            Label::Name(name) if name.is_empty() => "\"\"".to_owned(),
            Label::Name(name) => name.as_str().to_owned(),
            Label::Index(index) => format!("[{index}]"),
        };
        let _ = write!(out, "{indent}{label}");
        match item.data {
            None => out.push_str(": <missing>\n"),
            Some(DataSource::Block) => out.push_str(": <block>\n"),
            Some(DataSource::Sampled(sampled)) => {
                let value = sampled.value(0.0);
                let _ = write!(out, ": {}", value.display(options.max_array_elements));
                if let Some(times) = sampled.sample_times(f32::MIN, f32::MAX) {
                    let _ = write!(out, "  (samples: {times:?})");
                }
                out.push('\n');
            }
            Some(_) if item.depth >= options.max_depth => out.push_str(": <depth limit>\n"),
            Some(DataSource::Container(container)) => {
                out.push('\n');
                push_children(&mut stack, &container, item.depth + 1);
            }
            Some(DataSource::Vector(vector)) => {
                out.push('\n');
                for index in (0..vector.len()).rev() {
                    stack.push(Item {
                        depth: item.depth + 1,
                        label: Label::Index(index),
                        data: vector.element(index),
                    });
                }
            }
        }
    }
}

/// Dumps the children of `container`, starting at indentation 0.
pub fn dump_container(container: &ContainerHandle, options: DumpOptions) -> String {
    let mut out = String::new();
    let mut stack = Vec::new();
    push_children(&mut stack, container, 0);
    write_items(&mut out, stack, 0, options);
    out
}

/// Dumps the subtree of `scene` at `root`, pre-order.
pub fn dump_scene_index(scene: &dyn SceneIndex, root: &Path, options: DumpOptions) -> String {
    let mut out = String::new();
    for path in PrimView::new(scene, root.clone()) {
        let prim = scene.prim(&path);
        let _ = writeln!(out, "{path} ({})", prim.ty);
        if let Some(data) = prim.data {
            let mut stack = Vec::new();
            push_children(&mut stack, &data, 0);
            write_items(&mut out, stack, 1, options);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data_source::lazy::LazyContainer;
    use crate::data_source::retained::{
        RetainedContainer, RetainedMultiSampled, RetainedSampled, RetainedVector,
    };
    use crate::sync::{Arc, OnceLock};

    use crate::value::Value;

    #[test]
    fn a_self_referential_container_stops_at_the_depth_limit() {
        // A lazy container whose child is itself: the dump must terminate.
        let cell: Arc<OnceLock<ContainerHandle>> = Arc::new(OnceLock::new());
        let inner = cell.clone();
        let looped: ContainerHandle = LazyContainer::handle(move || {
            let me = inner
                .get()
                .cloned()
                .unwrap_or_else(RetainedContainer::empty);
            RetainedContainer::handle([(Token::new("again"), DataSource::Container(me))])
        });
        let _ = cell.set(looped.clone());
        let text = dump_container(
            &looped,
            DumpOptions {
                max_array_elements: 4,
                max_depth: 5,
            },
        );
        assert_eq!(text.lines().count(), 6);
        assert!(text.ends_with("again: <depth limit>\n"));
    }

    #[test]
    fn kinds_print_as_documented() {
        let container = RetainedContainer::handle([
            (Token::new("z"), RetainedSampled::data_source(1.5_f32)),
            (Token::new("a"), DataSource::Block),
            (
                Token::new("v"),
                RetainedVector::data_source(vec![RetainedSampled::data_source(true)]),
            ),
            (
                Token::new("m"),
                DataSource::Sampled(Arc::new(
                    RetainedMultiSampled::new(vec![(0.0, Value::Int(0)), (1.0, Value::Int(1))])
                        .unwrap(),
                )),
            ),
        ]);
        let text = dump_container(&container, DumpOptions::default());
        assert_eq!(
            text,
            "a: <block>\nm: 0  (samples: [0.0, 1.0])\nv\n  [0]: true\nz: 1.5\n"
        );
    }
}

#[cfg(test)]
mod snapshots {
    use glam::{DMat4, DVec3, Vec3};

    use super::*;
    use crate::data_source::SampledHandle;
    use crate::data_source::retained::{RetainedContainer, RetainedMultiSampled};
    use crate::scene_index::{PrimEntry, RetainedSceneIndex};
    use crate::schema::*;
    use crate::sync::Arc;
    use crate::testing::p;
    use crate::tokens::tokens;
    use crate::value::Value;

    fn prim(entries: Vec<(Token, ContainerHandle)>) -> ContainerHandle {
        RetainedContainer::handle(
            entries
                .into_iter()
                .map(|(n, c)| (n, DataSource::Container(c))),
        )
    }

    /// The material-binding scene of the design document, plus a camera, a light and an
    /// animated transform.
    fn scene() -> Arc<RetainedSceneIndex> {
        let scene = RetainedSceneIndex::new();
        let cube_points: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
            .collect();
        let mesh = prim(vec![
            (
                tokens().mesh,
                MeshSchema::builder()
                    .topology(
                        MeshTopologySchema::builder()
                            .face_vertex_counts(Arc::<[i32]>::from(vec![4; 6]))
                            .face_vertex_indices(Arc::<[i32]>::from(vec![
                                0, 1, 3, 2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6, 0, 2, 6, 4, 1, 5,
                                7, 3,
                            ]))
                            .build(),
                    )
                    .subdivision_scheme(tokens().none)
                    .double_sided(false)
                    .build(),
            ),
            (
                tokens().primvars,
                PrimvarsSchema::builder()
                    .primvar(
                        tokens().points,
                        PrimvarSchema::builder()
                            .primvar_value(Arc::<[Vec3]>::from(cube_points))
                            .interpolation(tokens().vertex)
                            .role(tokens().point)
                            .build(),
                    )
                    .primvar(
                        tokens().display_color,
                        PrimvarSchema::builder()
                            .indexed_primvar_value(Arc::<[Vec3]>::from(vec![Vec3::new(
                                0.8, 0.1, 0.1,
                            )]))
                            .indices(Arc::<[i32]>::from(vec![0; 6]))
                            .interpolation(tokens().uniform)
                            .role(tokens().color)
                            .build(),
                    )
                    .build(),
            ),
            (
                tokens().material_bindings,
                MaterialBindingsSchema::builder()
                    .binding(
                        tokens().empty,
                        MaterialBindingSchema::builder()
                            .path(p("/Materials/Metal"))
                            .build(),
                    )
                    .build(),
            ),
            (
                tokens().dependencies,
                DependenciesSchema::builder()
                    .dependency(
                        Token::new("resolvedMaterial_on_material"),
                        DependencySchema::builder()
                            .depended_on_prim_path(p("/Materials/Metal"))
                            .depended_on_data_source_locator(crate::locator::Locator::from_token(
                                tokens().material,
                            ))
                            .affected_data_source_locator(crate::locator::Locator::from_token(
                                Token::new("resolvedMaterial"),
                            ))
                            .build(),
                    )
                    .build(),
            ),
        ]);
        let animated: SampledHandle = Arc::new(
            RetainedMultiSampled::new(vec![
                (0.0, Value::Matrix4d(DMat4::IDENTITY)),
                (
                    0.5,
                    Value::Matrix4d(DMat4::from_translation(DVec3::new(0.0, 1.0, 0.0))),
                ),
            ])
            .unwrap(),
        );
        let world = prim(vec![(
            tokens().xform,
            XformSchema::builder()
                .matrix(animated)
                .reset_xform_stack(false)
                .build(),
        )]);
        let camera = prim(vec![(
            tokens().camera,
            CameraSchema::builder()
                .projection(tokens().perspective)
                .focal_length(35.0_f32)
                .build(),
        )]);
        let light = prim(vec![(
            tokens().light,
            LightSchema::builder().intensity(1000.0_f32).build(),
        )]);
        let metal = prim(vec![(tokens().material, MaterialSchema::builder().build())]);
        scene.add_prims(vec![
            PrimEntry::new(p("/World"), Token::new("xform"), Some(world)),
            PrimEntry::new(p("/World/Geom/MyMesh"), tokens().mesh, Some(mesh)),
            PrimEntry::new(p("/World/Camera"), tokens().camera, Some(camera)),
            PrimEntry::new(p("/World/Sun"), Token::new("distantLight"), Some(light)),
            PrimEntry::new(p("/Materials/Metal"), tokens().material, Some(metal)),
        ]);
        scene
    }

    #[test]
    fn scene_dump() {
        let scene = scene();
        insta::assert_snapshot!(
            "scene_dump",
            dump_scene_index(scene.as_ref(), &Path::root(), DumpOptions::default())
        );
    }

    #[test]
    fn truncated_arrays_in_a_prim_dump() {
        let scene = scene();
        let data = scene.prim(&p("/World/Geom/MyMesh")).data.unwrap();
        let options = DumpOptions {
            max_array_elements: 3,
            max_depth: 64,
        };
        insta::assert_snapshot!("mesh_prim_dump", dump_container(&data, options));
    }
}
