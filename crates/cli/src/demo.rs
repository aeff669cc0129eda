//! `hydra-emu demo`: a built-in scene through the whole mixed pipeline, edited step by step.
//!
//! A legacy `SceneDelegate` serves `/Geom/MyMesh` (bound to `/Materials/Metal`, with three
//! `__dependencies` in its ported data), the two materials, a camera, a light, an xform
//! hierarchy the legacy application composes itself (`/World/Arm/Hand/...`) and an animated
//! prim; a native scene index adds procedural prims (implicit surfaces, tessellated by a filter
//! from the registry). Everything is merged, flattened, dependency-forwarded and synced into the
//! reference render delegate, with a native observer beside it. Each scripted edit prints the
//! bits that went in, the notices at each stage, the bits that reached the render delegate and
//! what was re-synced; a summary follows, and the last line counts the updates that were lost
//! (prims whose synced state differs from a fresh sync of the final scene).

use std::fmt::Write as _;
use std::io::Write;

use hydra::backend::{BackRenderIndex, ReferenceRenderDelegate, ReferenceScene};
use hydra::core::data_source::retained::RetainedContainer;
use hydra::core::data_source::{ContainerHandle, DataSource};
use hydra::core::legacy::{
    DirtyBitsTranslator, MaterialDirtyBits, MaterialNetwork, MaterialNode, MeshTopology, PrimClass,
    PrimvarDescriptor, RprimDirtyBits, SceneDelegate,
};
use hydra::core::locator::Locator;
use hydra::core::locator_set::LocatorSet;
use hydra::core::path::Path;
use hydra::core::scene_index::recording::RecordingObserver;
use hydra::core::scene_index::{PrimEntry, RetainedSceneIndex, SceneIndexObserver};
use hydra::core::schema::{DependenciesSchema, DependencySchema, XformSchema};
use hydra::core::sync::{Arc, Mutex, lock};
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::core::value::Value;
use hydra::pipeline::Pipeline;
use hydra::prelude::{DMat4, DVec3, Vec3};

use crate::error::CliError;

/// What the legacy application knows; edits change it, then announce it with dirty bits.
#[derive(Clone, Debug)]
struct State {
    arm_x: f64,
    points_scale: f32,
    hand_hidden: bool,
    bound: &'static str,
    plastic_roughness: f32,
    time: f64,
}

impl Default for State {
    fn default() -> State {
        State {
            arm_x: 0.0,
            points_scale: 1.0,
            hand_hidden: false,
            bound: "/Materials/Metal",
            plastic_roughness: 0.6,
            time: 0.0,
        }
    }
}

/// The legacy delegate of the demo scene.
struct Demo {
    state: Mutex<State>,
}

fn path(text: &str) -> Path {
    Path::parse(text).unwrap_or_else(|_| Path::root())
}

fn translate(x: f64, y: f64, z: f64) -> DMat4 {
    DMat4::from_translation(DVec3::new(x, y, z))
}

impl SceneDelegate for Demo {
    fn transform(&self, id: &Path) -> DMat4 {
        let state = lock(&self.state).clone();
        // The legacy application composes its own hierarchy: delegate transforms are world.
        let arm = translate(state.arm_x, 0.0, 0.0) * translate(0.0, 1.0, 0.0);
        match id.to_string().as_str() {
            "/Geom/MyMesh" => translate(0.0, 0.0, -5.0),
            "/World/Arm/Hand/Cube" => arm * translate(0.5, 0.0, 0.0),
            "/World/Arm/Hand/Finger" => arm * translate(0.0, 0.5, 0.0),
            "/Anim/Spinner" => DMat4::from_rotation_z((state.time * 90.0).to_radians()),
            "/Camera" => translate(0.0, 0.0, 10.0),
            "/Light" => translate(0.0, 5.0, 0.0),
            _ => DMat4::IDENTITY,
        }
    }

    fn mesh_topology(&self, _id: &Path) -> MeshTopology {
        MeshTopology {
            face_vertex_counts: Arc::from(vec![4]),
            face_vertex_indices: Arc::from(vec![0, 1, 2, 3]),
            ..MeshTopology::default()
        }
    }

    fn get(&self, id: &Path, key: Token) -> Value {
        if key != tokens().points {
            return Value::Empty;
        }
        let scale = if id.to_string() == "/Geom/MyMesh" {
            lock(&self.state).points_scale
        } else {
            1.0
        };
        let quad = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        Value::from(
            quad.iter()
                .map(|(x, y)| Vec3::new(x * scale, y * scale, 0.0))
                .collect::<Vec<_>>(),
        )
    }

    fn primvar_descriptors(&self, _id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        let t = tokens();
        if interpolation != t.vertex {
            return Vec::new();
        }
        vec![PrimvarDescriptor::points()]
    }

    fn visible(&self, id: &Path) -> bool {
        !(id.to_string().starts_with("/World/Arm/Hand/") && lock(&self.state).hand_hidden)
    }

    fn material_id(&self, id: &Path) -> Option<Path> {
        (id.to_string() == "/Geom/MyMesh").then(|| path(lock(&self.state).bound))
    }

    fn camera_param(&self, _id: &Path, name: Token) -> Value {
        if name == tokens().focal_length {
            Value::Float(35.0)
        } else {
            Value::Empty
        }
    }

    fn light_param(&self, _id: &Path, name: Token) -> Value {
        if name == tokens().intensity {
            Value::Float(500.0)
        } else {
            Value::Empty
        }
    }

    fn material_resource(&self, id: &Path) -> Option<MaterialNetwork> {
        let roughness = match id.to_string().as_str() {
            "/Materials/Metal" => 0.2,
            "/Materials/Plastic" => lock(&self.state).plastic_roughness,
            _ => return None,
        };
        let t = Token::new;
        Some(MaterialNetwork {
            nodes: vec![
                MaterialNode {
                    name: t("Surface"),
                    identifier: t("UsdPreviewSurface"),
                    parameters: vec![(t("roughness"), Value::Float(roughness))],
                    connections: vec![(t("diffuseColor"), t("Tint"), t("rgb"))],
                },
                MaterialNode {
                    name: t("Tint"),
                    identifier: t("UsdUVTexture"),
                    parameters: vec![(t("file"), Value::from("tint.png"))],
                    connections: Vec::new(),
                },
            ],
            terminals: vec![(t("surface"), t("Surface"), t("surface"))],
        })
    }
}

/// The legacy prims of the scene: class, type, path.
fn legacy_prims() -> Vec<(PrimClass, Token, Path)> {
    let t = tokens();
    let rprim = |p: &str| (PrimClass::Rprim, t.mesh, path(p));
    vec![
        (PrimClass::Sprim, t.material, path("/Materials/Metal")),
        (PrimClass::Sprim, t.material, path("/Materials/Plastic")),
        (PrimClass::Sprim, t.camera, path("/Camera")),
        (PrimClass::Sprim, t.rect_light, path("/Light")),
        rprim("/Geom/MyMesh"),
        rprim("/World/Arm/Hand/Cube"),
        rprim("/World/Arm/Hand/Finger"),
        rprim("/Anim/Spinner"),
    ]
}

/// MyMesh's ported data: its three `__dependencies` (each material's network dirties its
/// bindings, and a change of its bindings recomputes its dependencies).
fn my_mesh_ported_data() -> ContainerHandle {
    let dependency = |on: &str, locator: &str, affected: &str| {
        let builder = DependencySchema::builder()
            .depended_on_data_source_locator(Locator::parse(locator).unwrap_or_default())
            .affected_data_source_locator(Locator::parse(affected).unwrap_or_default());
        if on.is_empty() {
            builder.build()
        } else {
            builder.depended_on_prim_path(path(on)).build()
        }
    };
    RetainedContainer::handle([(
        tokens().dependencies,
        DataSource::Container(
            DependenciesSchema::builder()
                .dependency(
                    Token::new("metalNetwork"),
                    dependency("/Materials/Metal", "material", "materialBindings"),
                )
                .dependency(
                    Token::new("plasticNetwork"),
                    dependency("/Materials/Plastic", "material", "materialBindings"),
                )
                .dependency(
                    Token::new("bindingsChanged"),
                    dependency("", "materialBindings", "__dependencies"),
                )
                .build(),
        ),
    )])
}

/// A native prim: path, type, translation.
type NativePrim = (Path, Token, DVec3);

fn native_prims() -> Vec<NativePrim> {
    vec![
        (
            path("/Procedural/Sphere"),
            tokens().sphere,
            DVec3::new(-3.0, 0.0, 0.0),
        ),
        (
            path("/Procedural/Capsule"),
            tokens().capsule,
            DVec3::new(3.0, 0.0, 0.0),
        ),
    ]
}

fn native_entry((path, ty, at): &NativePrim) -> PrimEntry {
    PrimEntry::new(
        path.clone(),
        *ty,
        Some(RetainedContainer::handle([(
            tokens().xform,
            XformSchema::builder()
                .matrix(DMat4::from_translation(*at))
                .build()
                .into(),
        )])),
    )
}

/// The demo pipeline over `state`, with the legacy prims and native prims given.
struct Built {
    pipeline: Pipeline,
    native: Arc<RetainedSceneIndex>,
    reference: ReferenceRenderDelegate,
    delegate: Arc<Demo>,
    observer: Arc<RecordingObserver>,
}

fn build(
    state: State,
    legacy: &[(PrimClass, Token, Path)],
    natives: &[NativePrim],
) -> Result<Built, CliError> {
    let reference = ReferenceRenderDelegate::new();
    let native = RetainedSceneIndex::new();
    let observer = RecordingObserver::new();
    let pipeline = Pipeline::builder()
        .render_delegate(Arc::new(reference.clone()))
        .native(native.clone())
        .filters(
            Arc::new(ReferenceRenderDelegate::filter_registry()),
            ReferenceRenderDelegate::RENDERER,
        )
        .observer(observer.clone())
        .build();
    let delegate = Arc::new(Demo {
        state: Mutex::new(state),
    });
    let front = pipeline.front();
    front.begin_batch();
    for (class, ty, id) in legacy {
        let d: Arc<dyn SceneDelegate> = delegate.clone();
        let inserted = match class {
            PrimClass::Rprim if id.to_string() == "/Geom/MyMesh" => {
                front.insert_rprim_with_data(*ty, d, id.clone(), my_mesh_ported_data())
            }
            _ => front.insert_prim(*class, *ty, d, id.clone()),
        };
        if let Err(error) = inserted {
            front.end_batch();
            return Err(error.into());
        }
    }
    front.end_batch();
    native.add_prims(natives.iter().map(native_entry).collect());
    Ok(Built {
        pipeline,
        native,
        reference,
        delegate,
        observer,
    })
}

/// One scripted edit: what it is, what it does to the pipeline (returning the bits it
/// announced, as text lines), and what an exact renderer update needs: the prims to re-sync
/// and their bits (`None`: every bit, a prim new to the renderer).
struct Edit {
    kind: &'static str,
    apply: fn(&mut Script) -> Result<Vec<String>, CliError>,
    needed: fn() -> Vec<(Path, Option<u32>)>,
}

/// How much an edit's sync went beyond what it needed: prims re-synced that needed nothing
/// plus bits delivered beyond the needed ones (`extra`), against the prims and bits needed (a
/// prim new to the renderer counts once: it needs a full sync, whatever its bits).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Invalidation {
    /// The edit.
    pub kind: &'static str,
    /// Prims and bits beyond what was needed.
    pub extra: usize,
    /// Prims and bits needed.
    pub needed: usize,
    /// Needed bits that were not delivered (a lost update if not caught later).
    pub missing: usize,
}

/// Compares what one edit's sync delivered (`log`) with what it `needed`.
fn invalidation(
    kind: &'static str,
    needed: &[(Path, Option<u32>)],
    log: &[(Path, u32)],
) -> Invalidation {
    let delivered = |id: &Path| {
        log.iter()
            .filter(|(p, _)| p == id)
            .fold(0u32, |b, (_, bits)| b | bits)
    };
    let mut result = Invalidation {
        kind,
        extra: 0,
        needed: 0,
        missing: 0,
    };
    for (id, bits) in needed {
        let got = delivered(id);
        let want = bits.unwrap_or(got);
        // A prim new to the renderer needs one full sync, counted as one.
        result.needed += 1 + bits.map_or(0, |b| b.count_ones() as usize);
        result.missing += (want & !got).count_ones() as usize;
        result.extra += (got & !want).count_ones() as usize;
    }
    let mut others: Vec<&Path> = log
        .iter()
        .map(|(id, _)| id)
        .filter(|id| !needed.iter().any(|(n, _)| n == *id))
        .collect();
    others.dedup();
    for id in others {
        result.extra += 1 + delivered(id).count_ones() as usize;
    }
    result
}

/// The running demo: its pipeline and the scene lists a fresh build replays.
struct Script {
    built: Built,
    legacy: Vec<(PrimClass, Token, Path)>,
    natives: Vec<NativePrim>,
    translator: DirtyBitsTranslator,
}

impl Script {
    fn mark_rprim(&self, id: &str, bits: RprimDirtyBits) -> Result<String, CliError> {
        let id = path(id);
        self.built.pipeline.front().mark_rprim_dirty(&id, bits)?;
        let names = self
            .translator
            .bit_names(PrimClass::Rprim, tokens().mesh, bits.bits());
        Ok(format!("{id} {}", names.join("|")))
    }

    fn state(&self) -> hydra::core::sync::MutexGuard<'_, State> {
        lock(&self.built.delegate.state)
    }
}

fn edits() -> Vec<Edit> {
    vec![
        Edit {
            kind: "move a parent",
            needed: || {
                let t = RprimDirtyBits::TRANSFORM.bits();
                vec![
                    (path("/World/Arm/Hand/Cube"), Some(t)),
                    (path("/World/Arm/Hand/Finger"), Some(t)),
                ]
            },
            apply: |s| {
                s.state().arm_x += 2.0;
                s.built.pipeline.front().begin_batch();
                let bits = [
                    s.mark_rprim("/World/Arm/Hand/Cube", RprimDirtyBits::TRANSFORM),
                    s.mark_rprim("/World/Arm/Hand/Finger", RprimDirtyBits::TRANSFORM),
                ];
                s.built.pipeline.front().end_batch();
                bits.into_iter().collect()
            },
        },
        Edit {
            kind: "change points",
            needed: || vec![(path("/Geom/MyMesh"), Some(RprimDirtyBits::POINTS.bits()))],
            apply: |s| {
                s.state().points_scale = 2.0;
                Ok(vec![s.mark_rprim("/Geom/MyMesh", RprimDirtyBits::POINTS)?])
            },
        },
        Edit {
            kind: "hide a prim",
            needed: || {
                let v = RprimDirtyBits::VISIBILITY.bits();
                vec![
                    (path("/World/Arm/Hand/Cube"), Some(v)),
                    (path("/World/Arm/Hand/Finger"), Some(v)),
                ]
            },
            apply: |s| {
                s.state().hand_hidden = true;
                s.built.pipeline.front().begin_batch();
                let bits = [
                    s.mark_rprim("/World/Arm/Hand/Cube", RprimDirtyBits::VISIBILITY),
                    s.mark_rprim("/World/Arm/Hand/Finger", RprimDirtyBits::VISIBILITY),
                ];
                s.built.pipeline.front().end_batch();
                bits.into_iter().collect()
            },
        },
        Edit {
            kind: "rebind the material",
            needed: || {
                vec![(
                    path("/Geom/MyMesh"),
                    Some(RprimDirtyBits::MATERIAL_ID.bits()),
                )]
            },
            apply: |s| {
                s.state().bound = "/Materials/Plastic";
                Ok(vec![
                    s.mark_rprim("/Geom/MyMesh", RprimDirtyBits::MATERIAL_ID)?,
                ])
            },
        },
        Edit {
            kind: "edit the material",
            // A legacy renderer needs the material's parameters only; its meshes keep their
            // binding.
            needed: || {
                vec![(
                    path("/Materials/Plastic"),
                    Some(MaterialDirtyBits::PARAMS.bits()),
                )]
            },
            apply: |s| {
                s.state().plastic_roughness = 0.9;
                let id = path("/Materials/Plastic");
                let bits = MaterialDirtyBits::PARAMS.bits();
                s.built.pipeline.front().mark_sprim_dirty(&id, bits)?;
                let names = s
                    .translator
                    .bit_names(PrimClass::Sprim, tokens().material, bits);
                Ok(vec![format!("{id} {}", names.join("|"))])
            },
        },
        Edit {
            kind: "remove a subtree",
            needed: Vec::new,
            apply: |s| {
                let front = s.built.pipeline.front();
                front.begin_batch();
                let mut lines = Vec::new();
                for id in ["/World/Arm/Hand/Cube", "/World/Arm/Hand/Finger"] {
                    let removed = front.remove_rprim(&path(id));
                    if let Err(error) = removed {
                        front.end_batch();
                        return Err(error.into());
                    }
                    lines.push(format!("remove rprim {id}"));
                }
                front.end_batch();
                s.legacy
                    .retain(|(_, _, p)| !p.has_prefix(&path("/World/Arm/Hand")));
                Ok(lines)
            },
        },
        Edit {
            kind: "rename a prim",
            // The renderer meets the new name as a new prim.
            needed: || vec![(path("/Procedural/Pill"), None)],
            apply: |s| {
                let (old, new) = (path("/Procedural/Capsule"), path("/Procedural/Pill"));
                s.built.native.rename_prim(&old, &new)?;
                for prim in &mut s.natives {
                    if prim.0 == old {
                        prim.0 = new.clone();
                    }
                }
                Ok(vec![format!("native rename {old} -> {new}")])
            },
        },
        Edit {
            kind: "advance time",
            needed: || {
                vec![(
                    path("/Anim/Spinner"),
                    Some(RprimDirtyBits::TRANSFORM.bits()),
                )]
            },
            apply: |s| {
                s.state().time = 0.5;
                Ok(vec![
                    s.mark_rprim("/Anim/Spinner", RprimDirtyBits::TRANSFORM)?,
                ])
            },
        },
    ]
}

/// What the demo found: the number of lost updates decides the exit code.
pub struct Outcome {
    /// Prims whose synced state differs from a fresh sync of the final scene.
    pub lost: usize,
    /// Per edit, how far its sync went beyond what it needed.
    pub invalidation: Vec<Invalidation>,
}

/// The prims whose state differs between two render delegates' holdings.
fn differences(a: &ReferenceScene, b: &ReferenceScene) -> usize {
    let geometry = a
        .geometry
        .keys()
        .chain(b.geometry.keys())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .filter(|id| a.geometry.get(*id) != b.geometry.get(*id))
        .count();
    let states = a
        .states
        .keys()
        .chain(b.states.keys())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .filter(|id| a.states.get(*id) != b.states.get(*id))
        .count();
    geometry + states
}

fn bits_out(
    back: &BackRenderIndex,
    translator: &DirtyBitsTranslator,
    log: &[(Path, u32)],
) -> Vec<String> {
    log.iter()
        .map(|(id, bits)| {
            let names = match back.prim_type(id) {
                // A new or resynced rprim is dirty in every bit: one word, not thirty names.
                Some((ty, Some(class)))
                    if bits.count_ones() > 8
                        && *bits
                            == translator.locators_to_bits(class, ty, &LocatorSet::universal()) =>
                {
                    "AllDirty (a new or resynced prim)".to_owned()
                }
                Some((ty, Some(class))) => translator.bit_names(class, ty, *bits).join("|"),
                _ => format!("{bits:#x}"),
            };
            format!("{id} {names}")
        })
        .collect()
}

/// Runs the demo, writing its report to `out`.
pub fn run(out: &mut impl Write) -> Result<Outcome, CliError> {
    let mut text = String::new();
    let built = build(State::default(), &legacy_prims(), &native_prims())?;
    let stages = built.pipeline.stages();
    let recorders: Vec<(String, Arc<RecordingObserver>, Arc<dyn SceneIndexObserver>)> = stages
        .iter()
        .map(|(name, scene)| {
            let recorder = RecordingObserver::new();
            let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
            scene.add_observer(&observer);
            (name.clone(), recorder, observer)
        })
        .collect();
    let first = built.pipeline.sync();
    built.observer.take();
    let _ = writeln!(
        text,
        "hydra-emu demo: a legacy delegate ({} prims) and a native scene index ({} procedural prims)",
        legacy_prims().len(),
        native_prims().len()
    );
    let _ = writeln!(
        text,
        "pipeline: {}",
        stages
            .iter()
            .map(|(name, _)| name.as_str())
            .collect::<Vec<_>>()
            .join(" -> ")
    );
    let _ = writeln!(
        text,
        "first sync: {} rprims, {} sprims, {} bprims\n",
        first.rprims, first.sprims, first.bprims
    );
    built.reference.take_log();
    let mut script = Script {
        built,
        legacy: legacy_prims(),
        natives: native_prims(),
        translator: DirtyBitsTranslator::new(),
    };
    let mut summary: Vec<(&str, usize, usize, usize)> = Vec::new();
    let mut invalidations = Vec::new();
    let edits = edits();
    for (n, edit) in edits.iter().enumerate() {
        let bits_in = (edit.apply)(&mut script)?;
        let stats = script.built.pipeline.sync();
        // Prims of one pass sync in parallel: print them in path order, not the threads'.
        let mut log = script.built.reference.take_log();
        log.sort_by(|a, b| a.0.cmp(&b.0));
        let _ = writeln!(text, "edit {}: {}", n + 1, edit.kind);
        let _ = writeln!(text, "  in:");
        for line in &bits_in {
            let _ = writeln!(text, "    {line}");
        }
        let mut terminal_entries = 0;
        for (name, recorder, _) in &recorders {
            let transcript = recorder.take_transcript();
            let entries = transcript
                .lines()
                .filter(|l| !l.is_empty() && *l != "--")
                .count();
            terminal_entries = entries;
            let _ = writeln!(text, "  {name}: {entries} entries");
            for line in transcript.lines().filter(|l| !l.is_empty() && *l != "--") {
                let _ = writeln!(text, "    {line}");
            }
        }
        let observed = script.built.observer.take().len();
        let _ = writeln!(text, "  native observer: {observed} batches");
        let _ = writeln!(text, "  out (synced):");
        for line in bits_out(script.built.pipeline.back(), &script.translator, &log) {
            let _ = writeln!(text, "    {line}");
        }
        if !stats.failed.is_empty() {
            let _ = writeln!(text, "  failed: {:?}", stats.failed);
        }
        let _ = writeln!(text);
        summary.push((edit.kind, bits_in.len(), terminal_entries, log.len()));
        invalidations.push(invalidation(edit.kind, &(edit.needed)(), &log));
    }
    let final_state = script.state().clone();
    let fresh = build(final_state, &script.legacy, &script.natives)?;
    fresh.pipeline.sync();
    let lost = differences(
        &script.built.reference.snapshot(),
        &fresh.reference.snapshot(),
    );
    let _ = writeln!(text, "summary");
    let _ = writeln!(
        text,
        "  {:<22} {:>8} {:>16} {:>10} {:>20}",
        "edit", "in", "terminal entries", "re-synced", "beyond need / need"
    );
    let mut resynced = 0;
    for ((kind, bits, entries, synced), over) in summary.iter().zip(&invalidations) {
        resynced += synced;
        let ratio = format!("{} / {}", over.extra, over.needed);
        let _ = writeln!(
            text,
            "  {kind:<22} {bits:>8} {entries:>16} {synced:>10} {ratio:>20}"
        );
    }
    let _ = writeln!(
        text,
        "  (beyond need: prims re-synced that needed nothing, and bits beyond the needed ones)"
    );
    let _ = writeln!(
        text,
        "demo: {} edits, {resynced} prims re-synced, {lost} lost updates",
        edits.len()
    );
    out.write_all(text.as_bytes())?;
    Ok(Outcome {
        lost,
        invalidation: invalidations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalidation_counts_what_went_beyond_the_need_and_what_fell_short() {
        let (a, b) = (path("/A"), path("/B"));
        let t = RprimDirtyBits::TRANSFORM.bits();
        let v = RprimDirtyBits::VISIBILITY.bits();
        let exact = invalidation("exact", &[(a.clone(), Some(t))], &[(a.clone(), t)]);
        assert_eq!((exact.extra, exact.needed, exact.missing), (0, 2, 0));
        let over = invalidation(
            "over",
            &[(a.clone(), Some(t))],
            &[(a.clone(), t | v), (b.clone(), v)],
        );
        assert_eq!((over.extra, over.needed, over.missing), (3, 2, 0));
        let short = invalidation("short", &[(a.clone(), Some(t | v))], &[(a.clone(), t)]);
        assert_eq!((short.extra, short.needed, short.missing), (0, 3, 1));
        let new = invalidation("new", &[(b.clone(), None)], &[(b, t | v)]);
        assert_eq!((new.extra, new.needed, new.missing), (0, 1, 0));
    }
}
