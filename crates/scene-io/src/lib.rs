//! Scene files for hydra-emu, the only crate that reads them: a file is loaded into a
//! [`Scene`] store (plain data, `Send + Sync`), then offered two ways, both complete: as a
//! native scene index ([`StageSceneIndex`], with a current time) and as a legacy
//! `SceneDelegate` ([`SceneFileDelegate`]) for a front render index, the way a legacy
//! application runs through emulation. Both give the same flattened results.
//!
//! Read: USD files (`.usda`, `.usdc`, `.usdz`, opened and composed by openusd; transforms,
//! interpolation, visibility and bindings evaluated here by USD's rules, [`usd`]) and flat scene
//! JSON (`hydra-oracle-scene/1`, [`flat_json`]). Any other file is a typed error.
//!
//! ```
//! use hydra_core::sync::Arc;
//! use hydra_core::scene_index::SceneIndex;
//! use hydra_core::testing::p;
//! use hydra_scene_io::{StageSceneIndex, flat_json};
//!
//! let text = r#"{"format": "hydra-oracle-scene/1", "prims": [
//!   {"path": "/World", "type": "Xform", "parent_index": -1, "xformable": true,
//!    "local": [1,0,0,0, 0,1,0,0, 0,0,1,0, 2,0,0,1]}]}"#;
//! let scene = Arc::new(flat_json::parse(text, std::path::Path::new("inline.json"))?);
//! let stage = StageSceneIndex::new(scene, 0.0);
//! assert!(stage.prim(&p("/World")).data.is_some());
//! # Ok::<(), hydra_scene_io::LoadError>(())
//! ```
//!
//! | module | what |
//! |---|---|
//! | [`scene`] | the store: prims, sampled values, bindings, meshes, warnings; world / visibility / purpose / material resolution by USD's rules |
//! | [`usd`] | the USD file reader |
//! | [`flat_json`] | the flat scene JSON reader |
//! | [`stage`] | the native scene index over a store, at a current time |
//! | [`delegate`] | the legacy `SceneDelegate` over a store |
//! | [`scenario`] | scenario files (a scene's prims and their edits) for replays and snapshot tests |
//! | [`xform_ops`] | xformOps to local matrices by USD's rules |
//! | [`error`] | load errors |

pub mod delegate;
pub mod error;
pub mod flat_json;
pub mod scenario;
pub mod scene;
pub mod stage;
pub mod usd;
pub mod xform_ops;

use std::path::Path as FilePath;

pub use delegate::SceneFileDelegate;
pub use error::LoadError;
pub use scene::{Scene, ScenePrim, Warning};
pub use stage::StageSceneIndex;

/// Loads the scene file at `file`, by its extension.
pub fn load(file: &FilePath) -> Result<Scene, LoadError> {
    let extension = file.extension().and_then(|e| e.to_str()).unwrap_or("");
    if matches!(extension, "usda" | "usdc" | "usdz" | "usd") {
        return usd::read(file);
    }
    if extension != "json" {
        return Err(LoadError::UnsupportedFormat {
            file: file.to_owned(),
        });
    }
    let text = std::fs::read_to_string(file).map_err(|source| LoadError::Io {
        file: file.to_owned(),
        source,
    })?;
    flat_json::parse(&text, file)
}

const _: () = {
    const fn send_sync<T: Send + Sync + ?Sized>() {}
    send_sync::<Scene>();
    send_sync::<StageSceneIndex>();
    send_sync::<SceneFileDelegate>();
    send_sync::<LoadError>();
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_and_unsupported_files_are_typed_errors() {
        let missing = load(FilePath::new("/no/such/scene.json"))
            .err()
            .map(|e| e.to_string());
        assert!(missing.is_some_and(|m| m.starts_with("/no/such/scene.json: cannot read")));
        let obj = load(FilePath::new("scene.obj"))
            .err()
            .map(|e| e.to_string());
        assert!(obj.is_some_and(|m| m.contains("unsupported scene file")));
        let usd = load(FilePath::new("/no/such/scene.usda"))
            .err()
            .map(|e| e.to_string());
        assert!(usd.is_some_and(|m| m.starts_with("/no/such/scene.usda: cannot read")));
    }
}
