//! What the file commands share: loading a scene file and offering it through either way in
//! (the native stage scene index, or the legacy delegate in a front render index).

use std::path::Path as FilePath;

use std::time::Duration;

use clap::ValueEnum;
use hydra::core::legacy::DirtyBitsTranslator;
use hydra::core::scene_index::SceneIndexHandle;
use hydra::core::sync::Arc;
use hydra::frontend::FrontRenderIndex;
use hydra::scene_io::{Scene, SceneFileDelegate, StageSceneIndex};
use indicatif::ProgressBar;

use crate::error::CliError;

/// How the scene enters the pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Via {
    /// The native stage scene index (every prim).
    Native,
    /// A legacy `SceneDelegate` in a front render index (the prims Hydra draws or uses).
    Legacy,
}

/// A loaded scene offered one way: the input scene index, and what keeps it alive.
pub struct Input {
    /// The scene.
    pub scene: Arc<Scene>,
    /// The input scene index (the stage, or the front render index's).
    pub input: SceneIndexHandle,
    /// The front render index, for the legacy way (it owns the legacy scene index).
    pub front: Option<FrontRenderIndex>,
}

/// A spinner on stderr for a long step; indicatif hides it when stderr is not a terminal.
pub fn progress(message: String) -> ProgressBar {
    let bar = ProgressBar::new_spinner();
    bar.set_message(message);
    bar.enable_steady_tick(Duration::from_millis(120));
    bar
}

/// Loads `file` and offers it `via` one way, at `time`.
pub fn load(file: &FilePath, via: Via, time: f64) -> Result<Input, CliError> {
    let bar = progress(format!("loading {}", file.display()));
    let loaded = hydra::scene_io::load(file);
    bar.finish_and_clear();
    let scene = Arc::new(loaded?);
    // Warnings go to stderr, one a line, whatever the subcommand: a load never drops them.
    for warning in &scene.warnings {
        eprintln!("hydra-emu: warning: {}: {}", warning.path, warning.message);
    }
    Ok(match via {
        Via::Native => Input {
            input: StageSceneIndex::new(scene.clone(), time),
            scene,
            front: None,
        },
        Via::Legacy => {
            let front = FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()));
            let delegate = SceneFileDelegate::new(scene.clone(), time);
            front.begin_batch();
            for (class, ty, id) in delegate.prims() {
                let d = delegate.clone();
                if let Err(error) = front.insert_prim(class, ty, d, id) {
                    front.end_batch();
                    return Err(error.into());
                }
            }
            front.end_batch();
            Input {
                input: front.scene_index(),
                scene,
                front: Some(front),
            }
        }
    })
}
