//! What the file commands share: loading a scene file and offering it through either way in
//! (the native stage scene index, or the legacy delegate in a front render index).

use std::path::Path as FilePath;

use clap::ValueEnum;
use hydra::core::legacy::{DirtyBitsTranslator, PrimClass};
use hydra::core::scene_index::SceneIndexHandle;
use hydra::core::sync::Arc;
use hydra::frontend::FrontRenderIndex;
use hydra::scene_io::{Scene, SceneFileDelegate, StageSceneIndex};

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

/// Loads `file` and offers it `via` one way, at `time`.
pub fn load(file: &FilePath, via: Via, time: f64) -> Result<Input, CliError> {
    let scene = Arc::new(hydra::scene_io::load(file)?);
    for warning in &scene.warnings {
        tracing::warn!(path = %warning.path, "{}", warning.message);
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
                let inserted = match class {
                    PrimClass::Rprim => front.insert_rprim(ty, d, id),
                    _ => front.insert_sprim(ty, d, id),
                };
                if let Err(error) = inserted {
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
