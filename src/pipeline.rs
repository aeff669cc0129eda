//! Pipelines: legacy and native inputs feeding one legacy render delegate, built with
//! [`Pipeline::builder`].
//!
//! ```text
//!  SceneDelegate ─► FrontRenderIndex ─┐  (emulation on)
//!                                     ├─► Merging ─► filter chain ─┬─► BackRenderIndex ─► RenderDelegate
//!  native scene indices ──────────────┘  (registry)                └─► native observers
//!
//!  SceneDelegate ─► FrontRenderIndex ──────────────────────────────►  (emulation off: straight in)
//! ```
//!
//! - **Inputs and precedence.** Inputs are listed strongest first; where two provide a prim,
//!   the stronger one's type wins and its data is laid over the weaker one's. The legacy input
//!   is the strongest unless [`legacy`](PipelineBuilder::legacy) places it: call it after a
//!   [`native`](PipelineBuilder::native) input to let that input's fields win over the
//!   delegate's answers (a field ported to native code). Per prim, ported data given to the
//!   front render index ([`FrontRenderIndex::insert_rprim_with_data`],
//!   [`FrontRenderIndex::set_ported_data`]) always wins over the delegate.
//! - **Filters** come from a [`SceneIndexRegistry`] for one renderer name; the default is
//!   [`SceneIndexRegistry::standard`] (flattening, then dependency forwarding).
//! - **The emulation switch** ([`emulation`](PipelineBuilder::emulation), C++ Hydra's
//!   `HD_ENABLE_SCENE_INDEX_EMULATION`): off, the front render index hands its prims and bits
//!   straight to the back render index, and each legacy prim syncs from its own delegate; the
//!   same legacy calls drive the same render delegate either way, which is how a porter A/B
//!   tests the two paths. Native inputs still go through the filters.
//! - **Observers** registered with [`observer`](PipelineBuilder::observer) (or later with
//!   [`Pipeline::observe`]) see exactly the notices the backend sees.
//! - One translator is shared by the front and back render indices.
//!
//! ```
//! use hydra::backend::ReferenceRenderDelegate;
//! use hydra::core::legacy::SceneDelegate;
//! use hydra::core::path::Path;
//! use hydra::core::sync::Arc;
//! use hydra::core::tokens::tokens;
//! use hydra::pipeline::Pipeline;
//!
//! struct Cube;
//! impl SceneDelegate for Cube {}
//!
//! let renderer = ReferenceRenderDelegate::new();
//! let pipeline = Pipeline::builder().render_delegate(Arc::new(renderer.clone())).build();
//! let cube = Path::parse("/World/Cube")?;
//! pipeline.front().insert_rprim(tokens().mesh, Arc::new(Cube), cube.clone())?;
//! assert_eq!(pipeline.sync().rprims, 1);
//! assert!(renderer.snapshot().geometry.contains_key(&cube));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use hydra_core::filters::merging::MergingSceneIndex;
use hydra_core::filters::registry::SceneIndexRegistry;
use hydra_core::legacy::DirtyBitsTranslator;
use hydra_core::path::Path;
use hydra_core::scene_index::{SceneIndexHandle, SceneIndexObserver};
use hydra_core::sync::Arc;
use hydra_legacy_backend::{BackRenderIndex, ReferenceRenderDelegate, RenderDelegate, SyncStats};
use hydra_legacy_frontend::FrontRenderIndex;

/// One input of the merge, in precedence order.
enum Input {
    /// The front render index's prims (with emulation on).
    Legacy,
    /// A native scene index contributing the prims at and below `root`.
    Native(SceneIndexHandle, Path),
}

/// Builds a [`Pipeline`]; see the module docs.
pub struct PipelineBuilder {
    render_delegate: Option<Arc<dyn RenderDelegate>>,
    inputs: Vec<Input>,
    emulation: bool,
    registry: Option<(Arc<SceneIndexRegistry>, String)>,
    observers: Vec<Arc<dyn SceneIndexObserver>>,
}

impl PipelineBuilder {
    /// The render delegate to sync (default: a new [`ReferenceRenderDelegate`]).
    pub fn render_delegate(mut self, delegate: Arc<dyn RenderDelegate>) -> PipelineBuilder {
        self.render_delegate = Some(delegate);
        self
    }

    /// Places the legacy input here in the precedence order (default: first, the strongest).
    pub fn legacy(mut self) -> PipelineBuilder {
        self.inputs.retain(|input| !matches!(input, Input::Legacy));
        self.inputs.push(Input::Legacy);
        self
    }

    /// Adds a native scene index, weaker than the inputs listed before it.
    pub fn native(self, scene: SceneIndexHandle) -> PipelineBuilder {
        self.native_at(scene, Path::root())
    }

    /// Adds a native scene index contributing only the prims at and below `root`.
    pub fn native_at(mut self, scene: SceneIndexHandle, root: Path) -> PipelineBuilder {
        self.inputs.push(Input::Native(scene, root));
        self
    }

    /// Scene index emulation on (the default) or off; see the module docs.
    pub fn emulation(mut self, on: bool) -> PipelineBuilder {
        self.emulation = on;
        self
    }

    /// The filter chain: `renderer`'s filters in `registry` (default: the standard chain).
    pub fn filters(mut self, registry: Arc<SceneIndexRegistry>, renderer: &str) -> PipelineBuilder {
        self.registry = Some((registry, renderer.to_owned()));
        self
    }

    /// A native observer of the terminal scene index, beside the backend.
    pub fn observer(mut self, observer: Arc<dyn SceneIndexObserver>) -> PipelineBuilder {
        self.observers.push(observer);
        self
    }

    /// Builds the pipeline: the front render index, the merge of the inputs, the filters, the
    /// back render index and the observers.
    pub fn build(self) -> Pipeline {
        let translator = Arc::new(DirtyBitsTranslator::new());
        let reference = self
            .render_delegate
            .is_none()
            .then(ReferenceRenderDelegate::new);
        let render_delegate: Arc<dyn RenderDelegate> = match (&self.render_delegate, &reference) {
            (Some(delegate), _) => delegate.clone(),
            (None, Some(reference)) => Arc::new(reference.clone()),
            (None, None) => Arc::new(ReferenceRenderDelegate::new()),
        };
        let mut inputs = self.inputs;
        if !inputs.iter().any(|input| matches!(input, Input::Legacy)) {
            inputs.insert(0, Input::Legacy);
        }
        let merging = MergingSceneIndex::new();
        // With emulation off the front render index has no scene index to merge; it is built
        // once the back render index exists, below.
        let emulated = self
            .emulation
            .then(|| FrontRenderIndex::new(translator.clone()));
        for input in inputs {
            match (input, &emulated) {
                (Input::Legacy, Some(front)) => {
                    merging.add_input(front.scene_index(), Path::root())
                }
                (Input::Legacy, None) => {}
                (Input::Native(scene, root), _) => merging.add_input(scene, root),
            }
        }
        let (registry, renderer) = self
            .registry
            .unwrap_or_else(|| (Arc::new(SceneIndexRegistry::standard()), String::new()));
        let filters = registry.append_filter_stages(&renderer, merging.clone());
        let merged: SceneIndexHandle = merging.clone();
        let terminal = filters
            .last()
            .map_or_else(|| merged.clone(), |(_, scene)| scene.clone());
        let back = BackRenderIndex::new(
            terminal.clone(),
            render_delegate.clone(),
            translator.clone(),
        );
        let front = emulated.unwrap_or_else(|| {
            FrontRenderIndex::without_emulation(translator.clone(), back.direct_sink())
        });
        for observer in &self.observers {
            terminal.add_observer(observer);
        }
        Pipeline {
            front,
            merging,
            filters,
            terminal,
            back,
            render_delegate,
            reference,
            observers: self.observers,
        }
    }
}

/// Legacy and native inputs feeding one legacy render delegate; see the module docs.
pub struct Pipeline {
    front: FrontRenderIndex,
    merging: Arc<MergingSceneIndex>,
    /// Each filter of the chain, named, in application order.
    filters: Vec<(String, SceneIndexHandle)>,
    terminal: SceneIndexHandle,
    back: BackRenderIndex,
    render_delegate: Arc<dyn RenderDelegate>,
    /// The default render delegate, when the builder was given none.
    reference: Option<ReferenceRenderDelegate>,
    /// Held here: the terminal scene index holds its observers weakly.
    observers: Vec<Arc<dyn SceneIndexObserver>>,
}

impl Pipeline {
    /// A builder with the defaults: reference render delegate, legacy input only, emulation
    /// on, the standard filters.
    pub fn builder() -> PipelineBuilder {
        PipelineBuilder {
            render_delegate: None,
            inputs: Vec::new(),
            emulation: true,
            registry: None,
            observers: Vec::new(),
        }
    }

    /// Where legacy code inserts prims and marks them dirty (emulated or not).
    pub fn front(&self) -> &FrontRenderIndex {
        &self.front
    }

    /// The merge of the inputs, before the filters.
    pub fn merged(&self) -> SceneIndexHandle {
        self.merging.clone()
    }

    /// Every stage of the pipeline, named, in order: `input` (the front render index's scene
    /// index, with emulation on), `merged`, then each filter of the chain by its registry name;
    /// the last is [`terminal`](Self::terminal).
    pub fn stages(&self) -> Vec<(String, SceneIndexHandle)> {
        let mut stages = Vec::new();
        if self.front.is_emulated() {
            stages.push(("input".to_owned(), self.front.scene_index()));
        }
        stages.push(("merged".to_owned(), self.merged()));
        stages.extend(self.filters.iter().cloned());
        stages
    }

    /// The last scene index of the chain: what renderers consume.
    pub fn terminal(&self) -> &SceneIndexHandle {
        &self.terminal
    }

    /// The back render index syncing the render delegate.
    pub fn back(&self) -> &BackRenderIndex {
        &self.back
    }

    /// The render delegate being synced.
    pub fn render_delegate(&self) -> &Arc<dyn RenderDelegate> {
        &self.render_delegate
    }

    /// The reference render delegate the builder made when it was given none (what it holds
    /// and its sync log); `None` when the pipeline syncs a render delegate of the caller's.
    pub fn reference(&self) -> Option<&ReferenceRenderDelegate> {
        self.reference.as_ref()
    }

    /// True if legacy prims go through scene index emulation.
    pub fn is_emulated(&self) -> bool {
        self.front.is_emulated()
    }

    /// Syncs the render delegate.
    #[doc(alias = "SyncAll")]
    pub fn sync(&self) -> SyncStats {
        self.back.sync_all()
    }

    /// Registers a native observer on the terminal scene index, beside the backend; the
    /// pipeline keeps it alive.
    pub fn observe(&mut self, observer: Arc<dyn SceneIndexObserver>) {
        self.terminal.add_observer(&observer);
        self.observers.push(observer);
    }
}

impl Default for Pipeline {
    fn default() -> Pipeline {
        Pipeline::builder().build()
    }
}
