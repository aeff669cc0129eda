//! Deterministic transcripts of what a pipeline does: for each step, the notices at every
//! stage (or the chosen ones) and the bits each synced prim received, with Hydra's names. The
//! way to snapshot-test translated notices: a porter's own suite records its delegate's edits
//! with [`Transcript::step`] and snapshots [`Transcript::text`]; `hydra-emu replay` does the
//! same for a scenario file ([`replay`]).
//!
//! ```
//! use hydra::prelude::*;
//! use hydra::transcript::Transcript;
//!
//! struct Quad;
//! impl SceneDelegate for Quad {}
//!
//! let pipeline = Pipeline::builder().build();
//! let mut transcript = Transcript::new(&pipeline, &["terminal"]);
//! let id = Path::parse("/Quad")?;
//! transcript.step("insert", || pipeline.front().insert_rprim(tokens().mesh, Arc::new(Quad), id.clone()).map(|_| ()))?;
//! assert!(transcript.text().contains("added /Quad (mesh)"));
//! assert!(transcript.text().contains("synced /Quad AllDirty"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::BTreeMap;
use std::fmt::Write as _;

use glam::{DMat4, DVec3};
use hydra_core::data_source::retained::RetainedContainer;
use hydra_core::legacy::{
    DirtyBitsTranslator, MeshTopology, PrimClass, PrimvarDescriptor, SceneDelegate,
};
use hydra_core::locator::Locator;
use hydra_core::locator_set::LocatorSet;
use hydra_core::path::Path;
use hydra_core::scene_index::recording::RecordingObserver;
use hydra_core::scene_index::{
    DirtiedEntry, PrimEntry, RetainedSceneIndex, RetainedSceneIndexError, SceneIndexObserver,
};
use hydra_core::schema::XformSchema;
use hydra_core::sync::{Arc, Mutex, lock};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::Value;
use hydra_legacy_backend::ReferenceRenderDelegate;
use hydra_legacy_frontend::RenderIndexError;
use hydra_scene_io::scenario::{Edit, Fields, LegacyPrim, NativePrim, Scenario};

use crate::pipeline::Pipeline;

/// Records a pipeline step by step; see the module docs.
pub struct Transcript<'p> {
    pipeline: &'p Pipeline,
    recorders: Vec<(String, Arc<RecordingObserver>, Arc<dyn SceneIndexObserver>)>,
    translator: DirtyBitsTranslator,
    text: String,
}

impl<'p> Transcript<'p> {
    /// Records the stages of `pipeline` named in `stages` (`input`, `merged`, a filter's
    /// registry name, or `terminal`; empty: every stage).
    pub fn new(pipeline: &'p Pipeline, stages: &[&str]) -> Transcript<'p> {
        let mut all = pipeline.stages();
        // `terminal` names the last stage again, when asked for by that name.
        if stages.contains(&"terminal")
            && let Some((_, terminal)) = all.last()
        {
            let terminal = terminal.clone();
            all.push(("terminal".to_owned(), terminal));
        }
        let recorders = all
            .into_iter()
            .filter(|(name, _)| stages.is_empty() || stages.contains(&name.as_str()))
            .map(|(name, scene)| {
                let recorder = RecordingObserver::new();
                let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
                scene.add_observer(&observer);
                (name, recorder, observer)
            })
            .collect();
        Transcript {
            pipeline,
            recorders,
            translator: DirtyBitsTranslator::new(),
            text: String::new(),
        }
    }

    /// Runs `edit`, syncs, and appends the step: its title, the notices of each recorded
    /// stage, then every synced prim with its bits (`AllDirty` for a new or resynced rprim).
    /// The bits come from the render delegate's own record, so the pipeline must sync the
    /// default [`ReferenceRenderDelegate`] (a builder given none); with another one the step
    /// lists the sync counts only.
    pub fn step<E>(&mut self, title: &str, edit: impl FnOnce() -> Result<(), E>) -> Result<(), E> {
        let result = edit();
        let stats = self.pipeline.sync();
        let _ = writeln!(self.text, "## {title}");
        for (name, recorder, _) in &self.recorders {
            let transcript = recorder.take_transcript();
            let lines: Vec<&str> = transcript
                .lines()
                .filter(|l| !l.is_empty() && *l != "--")
                .collect();
            if lines.is_empty() {
                continue;
            }
            let _ = writeln!(self.text, "{name}:");
            for line in lines {
                let _ = writeln!(self.text, "  {line}");
            }
        }
        // Prims of one pass sync in parallel: the log's order is the threads', the
        // transcript's is the paths'.
        let mut log = self.reference_log();
        log.sort_by(|a, b| a.0.cmp(&b.0));
        for (id, bits) in &log {
            let _ = writeln!(self.text, "synced {id} {}", self.bit_names(id, *bits));
        }
        if log.is_empty() {
            let _ = writeln!(
                self.text,
                "synced {} rprims, {} sprims, {} bprims",
                stats.rprims, stats.sprims, stats.bprims
            );
        }
        for failure in &stats.failed {
            let _ = writeln!(self.text, "failed {} {}", failure.id, failure.message);
        }
        result
    }

    fn reference_log(&self) -> Vec<(Path, u32)> {
        self.pipeline
            .reference()
            .map(ReferenceRenderDelegate::take_log)
            .unwrap_or_default()
    }

    fn bit_names(&self, id: &Path, bits: u32) -> String {
        match self.pipeline.back().prim_type(id) {
            Some((ty, Some(class)))
                if bits.count_ones() > 8
                    && bits
                        == self.translator.locators_to_bits(
                            class,
                            ty,
                            &LocatorSet::universal(),
                        ) =>
            {
                "AllDirty".to_owned()
            }
            Some((ty, Some(class))) => self.translator.bit_names(class, ty, bits).join("|"),
            _ => format!("{bits:#x}"),
        }
    }

    /// The transcript so far.
    pub fn text(&self) -> &str {
        &self.text
    }
}

/// Why a replay stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// A legacy call the front render index refused.
    #[error("edit {step}: {source}")]
    Legacy {
        /// The 1-based edit.
        step: usize,
        /// The refusal.
        source: RenderIndexError,
    },
    /// A native edit the retained scene index refused.
    #[error("edit {step}: {source}")]
    Native {
        /// The 1-based edit.
        step: usize,
        /// The refusal.
        source: RetainedSceneIndexError,
    },
    /// A bit name the prim's class does not have, or a malformed locator.
    #[error("edit {step}: {reason}")]
    Bad {
        /// The 1-based edit.
        step: usize,
        /// What is wrong.
        reason: String,
    },
}

/// A scripted legacy delegate: it serves the fields a scenario gives its prims.
#[derive(Default)]
struct Scripted {
    prims: Mutex<BTreeMap<Path, Fields>>,
}

impl Scripted {
    fn fields(&self, id: &Path) -> Fields {
        lock(&self.prims).get(id).cloned().unwrap_or_default()
    }
}

impl SceneDelegate for Scripted {
    fn transform(&self, id: &Path) -> DMat4 {
        self.fields(id)
            .translate
            .map_or(DMat4::IDENTITY, |t| DMat4::from_translation(DVec3::from(t)))
    }
    fn visible(&self, id: &Path) -> bool {
        self.fields(id).visible.unwrap_or(true)
    }
    fn material_id(&self, id: &Path) -> Option<Path> {
        self.fields(id).material
    }
    fn mesh_topology(&self, id: &Path) -> MeshTopology {
        let fields = self.fields(id);
        MeshTopology {
            face_vertex_counts: fields
                .face_vertex_counts
                .unwrap_or_else(|| Arc::from(vec![])),
            face_vertex_indices: fields
                .face_vertex_indices
                .unwrap_or_else(|| Arc::from(vec![])),
            ..MeshTopology::default()
        }
    }
    fn get(&self, id: &Path, key: Token) -> Value {
        if key != tokens().points {
            return Value::Empty;
        }
        self.fields(id)
            .points
            .map_or(Value::Empty, Value::Vec3fArray)
    }
    fn primvar_descriptors(&self, id: &Path, interpolation: Token) -> Vec<PrimvarDescriptor> {
        let t = tokens();
        if interpolation != t.vertex || self.fields(id).points.is_none() {
            return Vec::new();
        }
        vec![PrimvarDescriptor::points()]
    }
}

fn native_entry(prim: &NativePrim) -> PrimEntry {
    let data = prim.translate.map(|t| {
        RetainedContainer::handle([(
            tokens().xform,
            XformSchema::builder()
                .matrix(DMat4::from_translation(DVec3::from(t)))
                .build()
                .into(),
        )])
    });
    PrimEntry::new(prim.path.clone(), prim.ty, data)
}

fn insert(
    pipeline: &Pipeline,
    delegate: &Arc<Scripted>,
    prim: &LegacyPrim,
) -> Result<(), RenderIndexError> {
    lock(&delegate.prims).insert(prim.id.clone(), prim.fields.clone());
    let d: Arc<dyn SceneDelegate> = delegate.clone();
    let front = pipeline.front();
    front.insert_prim(prim.class, prim.ty, d, prim.id.clone())
}

/// Replays `scenario` through the standard pipeline over the reference render delegate and
/// returns its transcript, recording `stages` (empty: every stage). The first step loads the
/// scenario's prims; each edit is one step after it.
pub fn replay(scenario: &Scenario, stages: &[&str]) -> Result<String, ReplayError> {
    let native = RetainedSceneIndex::new();
    let pipeline = Pipeline::builder().native(native.clone()).build();
    let delegate = Arc::new(Scripted::default());
    let translator = DirtyBitsTranslator::new();
    let mut transcript = Transcript::new(&pipeline, stages);
    transcript.step("load", || -> Result<(), ReplayError> {
        pipeline.front().begin_batch();
        let mut inserted = Ok(());
        for prim in &scenario.legacy {
            inserted = inserted.and_then(|()| insert(&pipeline, &delegate, prim));
        }
        pipeline.front().end_batch();
        inserted.map_err(|source| ReplayError::Legacy { step: 0, source })?;
        native.add_prims(scenario.native.iter().map(native_entry).collect());
        Ok(())
    })?;
    for (n, edit) in scenario.edits.iter().enumerate() {
        let step = n + 1;
        let legacy = |source| ReplayError::Legacy { step, source };
        let native_error = |source| ReplayError::Native { step, source };
        let title = format!("edit {step}: {}", describe(edit));
        transcript.step(&title, || -> Result<(), ReplayError> {
            match edit {
                Edit::LegacyEdit { id, fields, bits } => {
                    let (class, ty) = pipeline
                        .front()
                        .prim_type(id)
                        .ok_or_else(|| legacy(RenderIndexError::NotInserted { id: id.clone() }))?;
                    let mut mask = 0;
                    for name in bits {
                        mask |= translator.bit_from_name(class, ty, name).ok_or_else(|| {
                            ReplayError::Bad {
                                step,
                                reason: format!("unknown bit {name:?} for {ty} ({class:?})"),
                            }
                        })?;
                    }
                    if let Some(current) = lock(&delegate.prims).get_mut(id) {
                        current.apply(fields);
                    }
                    let front = pipeline.front();
                    match class {
                        PrimClass::Rprim => front.mark_rprim_dirty(
                            id,
                            hydra_core::legacy::RprimDirtyBits::from_bits_retain(mask),
                        ),
                        PrimClass::Sprim => front.mark_sprim_dirty(id, mask),
                        PrimClass::Bprim => front.mark_bprim_dirty(id, mask),
                        PrimClass::Instancer => front.mark_instancer_dirty(id, mask),
                    }
                    .map_err(legacy)
                }
                Edit::LegacyInsert(prim) => insert(&pipeline, &delegate, prim).map_err(legacy),
                Edit::LegacyRemove(id) => {
                    let front = pipeline.front();
                    let removed = match front.prim_type(id).map(|(class, _)| class) {
                        Some(PrimClass::Sprim) => front.remove_sprim(id),
                        Some(PrimClass::Bprim) => front.remove_bprim(id),
                        Some(PrimClass::Instancer) => front.remove_instancer(id),
                        _ => front.remove_rprim(id),
                    };
                    removed.map_err(legacy)?;
                    lock(&delegate.prims).remove(id);
                    Ok(())
                }
                Edit::NativeAdd(prim) => {
                    native.add_prims(vec![native_entry(prim)]);
                    Ok(())
                }
                Edit::NativeRemove(path) => native
                    .remove_prims(vec![path.clone()])
                    .map_err(native_error),
                Edit::NativeRename { from, to } => {
                    native.rename_prim(from, to).map_err(native_error)
                }
                Edit::NativeDirty { path, locators } => {
                    let mut set = LocatorSet::new();
                    for text in locators {
                        set.insert(Locator::parse(text).map_err(|e| ReplayError::Bad {
                            step,
                            reason: format!("bad locator {text:?}: {e}"),
                        })?);
                    }
                    native
                        .dirty_prims(vec![DirtiedEntry {
                            path: path.clone(),
                            locators: set,
                        }])
                        .map_err(native_error)
                }
            }
        })?;
    }
    Ok(transcript.text().to_owned())
}

fn describe(edit: &Edit) -> String {
    match edit {
        Edit::LegacyEdit { id, bits, .. } => format!("legacy edit {id} {}", bits.join("|")),
        Edit::LegacyInsert(prim) => format!("legacy insert {} ({})", prim.id, prim.ty),
        Edit::LegacyRemove(id) => format!("legacy remove {id}"),
        Edit::NativeAdd(prim) => format!("native add {} ({})", prim.path, prim.ty),
        Edit::NativeRemove(path) => format!("native remove {path}"),
        Edit::NativeRename { from, to } => format!("native rename {from} -> {to}"),
        Edit::NativeDirty { path, locators } => {
            format!("native dirty {path} {}", locators.join(","))
        }
    }
}
