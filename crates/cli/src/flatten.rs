//! `hydra-emu flatten`: a scene file's flattened results as JSON (`hydra-emu-flatten/1`):
//! every prim in pre-order with its world matrix (USD's 16 row-major numbers, shortest
//! round-trip decimals, `"nan"` / `"inf"` / `"-inf"` for non-finite ones), visibility, purpose
//! and bound materials (allPurpose, preview, full; `null` where USD binds none, a dangling
//! target included). Through the legacy way only the prims Hydra draws or uses exist, and a
//! legacy prim carries one (all-purpose) material.

use std::io::Write;
use std::path::PathBuf;

use clap::{Args as ClapArgs, ValueEnum};
use hydra::core::filters::flattening::{FlatteningSceneIndex, Precision as FlatPrecision};
use hydra::core::path::Path;
use hydra::core::scene_index::{PrimView, SceneIndex};
use hydra::core::schema::{MaterialBindingsSchema, PurposeSchema, VisibilitySchema, XformSchema};
use hydra::core::tokens::tokens;
use serde_json::{Value as Json, json};

use crate::error::CliError;
use crate::scene::{Via, load};

/// Matrix composition precision.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Precision {
    /// Double precision (bit-identical to USD).
    F64,
    /// Single precision, widened on output.
    F32,
}

/// The arguments of `flatten`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The scene file (`.usda`, `.usdc`, `.usdz` or flat scene JSON).
    file: PathBuf,
    /// The current time.
    #[arg(long, default_value_t = 0.0)]
    time: f64,
    /// The shutter offset the matrices are read at (f32, as Hydra's).
    #[arg(long, default_value_t = 0.0)]
    shutter_offset: f32,
    /// Matrix composition precision.
    #[arg(long, value_enum, default_value_t = Precision::F64)]
    precision: Precision,
    /// The way the scene enters the pipeline.
    #[arg(long, value_enum, default_value_t = Via::Native)]
    via: Via,
}

fn number(x: f64) -> Json {
    if x.is_nan() {
        json!("nan")
    } else if x.is_infinite() {
        json!(if x > 0.0 { "inf" } else { "-inf" })
    } else {
        json!(x)
    }
}

/// Prints the flattened scene of `args.file` as one JSON document (nothing on failure).
pub fn run(args: &Args, out: &mut impl Write) -> Result<(), CliError> {
    let loaded = load(&args.file, args.via, args.time)?;
    let precision = match args.precision {
        Precision::F64 => FlatPrecision::F64,
        Precision::F32 => FlatPrecision::F32,
    };
    let flat = FlatteningSceneIndex::with_precision(loaded.input.clone(), precision);
    let mut prims = Vec::new();
    // Only prims the input holds: through the legacy way, the ancestors of legacy prims are
    // implicit (no type, no data) and are not prims of the scene.
    let held = |path: &Path| !path.is_root() && loaded.input.prim(path).is_defined();
    for path in PrimView::new(flat.as_ref(), Path::root()).filter(held) {
        let prim = flat.prim(&path);
        let Some(data) = prim.data else {
            continue;
        };
        let world = XformSchema::read(&data)
            .matrix(args.shutter_offset)
            .unwrap_or_default();
        let visible = VisibilitySchema::read(&data)
            .visibility(0.0)
            .unwrap_or(true);
        let purpose = PurposeSchema::read(&data)
            .purpose(0.0)
            .unwrap_or(tokens().geometry);
        let bound = |purpose| -> Json {
            let target = MaterialBindingsSchema::from_prim(&data)
                .and_then(|b| b.resolved_binding(purpose))
                .and_then(|b| b.path())
                .and_then(|p| p.value(0.0).ok())
                .filter(|target| {
                    loaded
                        .scene
                        .index_of(target)
                        .is_some_and(|i| loaded.scene.prims()[i].file_type == "Material")
                });
            target.map_or(Json::Null, |t| json!(t.to_string()))
        };
        let file_type = loaded
            .scene
            .index_of(&path)
            .map_or("", |i| loaded.scene.prims()[i].file_type.as_str());
        prims.push(json!({
            "path": path.to_string(),
            "type": file_type,
            "world": world.to_cols_array().iter().map(|&x| number(x)).collect::<Vec<_>>(),
            "visible": visible,
            "purpose": purpose.as_str(),
            "bound_material": {
                "allPurpose": bound(tokens().empty),
                "preview": bound(tokens().preview),
                "full": bound(tokens().full),
            },
        }));
    }
    let document = json!({
        "format": "hydra-emu-flatten/1",
        "time": args.time,
        "shutter_offset": args.shutter_offset,
        "precision": match args.precision { Precision::F64 => "f64", Precision::F32 => "f32" },
        "via": match args.via { Via::Native => "native", Via::Legacy => "legacy" },
        "prims": prims,
    });
    let mut text =
        serde_json::to_string(&document).map_err(|e| CliError::Output(std::io::Error::other(e)))?;
    text.push('\n');
    out.write_all(text.as_bytes())?;
    drop(loaded.front);
    Ok(())
}
