//! `hydra-emu inspect`: a scene file's scene index at one stage of the pipeline, as a tree of
//! prims with their data sources (text, or JSON with `--json`).

use std::io::Write;
use std::path::PathBuf;

use clap::{Args as ClapArgs, ValueEnum};
use hydra::core::data_source::{ContainerHandle, DataSource};
use hydra::core::dump::{DumpOptions, dump_container};
use hydra::core::path::Path;
use hydra::core::scene_index::{PrimView, SceneIndexHandle};
use hydra::pipeline::Pipeline;
use serde_json::{Map, Value as Json, json};

use crate::error::CliError;
use crate::scene::{Via, load};

/// A stage of the pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Stage {
    /// The scene as it enters (the stage scene index, or the front render index's).
    Input,
    /// After merging.
    Merged,
    /// After flattening.
    Flattened,
    /// What renderers consume (after dependency forwarding).
    Terminal,
}

/// The arguments of `inspect`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    /// The scene file (`.usda`, `.usdc`, `.usdz` or flat scene JSON).
    file: PathBuf,
    /// The stage to show.
    #[arg(long, value_enum, default_value_t = Stage::Input)]
    stage: Stage,
    /// Show the subtree at this path only.
    #[arg(long)]
    prim: Option<String>,
    /// Show prims at most this many levels below `--prim`.
    #[arg(long)]
    depth: Option<usize>,
    /// The way the scene enters the pipeline.
    #[arg(long, value_enum, default_value_t = Via::Native)]
    via: Via,
    /// One JSON document instead of text.
    #[arg(long)]
    json: bool,
}

/// A data source as JSON: containers as objects, vectors as arrays, values as their debug text.
fn to_json(data: &DataSource, depth: usize) -> Json {
    if depth > 32 {
        return json!("<depth limit>");
    }
    match data {
        DataSource::Container(container) => container_json(container, depth),
        DataSource::Vector(vector) => Json::Array(
            (0..vector.len())
                .filter_map(|i| vector.element(i))
                .map(|e| to_json(&e, depth + 1))
                .collect(),
        ),
        DataSource::Sampled(sampled) => json!(format!("{:?}", sampled.value(0.0))),
        DataSource::Block => json!("<block>"),
    }
}

fn container_json(container: &ContainerHandle, depth: usize) -> Json {
    let mut object = Map::new();
    let mut names = container.names().to_vec();
    names.sort();
    for name in names {
        let value = container
            .get(name)
            .map_or(json!("<missing>"), |child| to_json(&child, depth + 1));
        object.insert(name.as_str().to_owned(), value);
    }
    Json::Object(object)
}

/// Prints the chosen stage of `args.file`'s pipeline.
pub fn run(args: &Args, out: &mut impl Write) -> Result<(), CliError> {
    let root = match &args.prim {
        Some(text) => Path::parse(text).map_err(|error| CliError::BadPath {
            text: text.clone(),
            reason: error.to_string(),
        })?,
        None => Path::root(),
    };
    let loaded = load(&args.file, args.via, 0.0)?;
    let pipeline = Pipeline::builder().native(loaded.input.clone()).build();
    let stages = pipeline.stages();
    let find = |name: &str| -> Option<SceneIndexHandle> {
        stages
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, s)| s.clone())
    };
    let scene: SceneIndexHandle = match args.stage {
        Stage::Input => loaded.input.clone(),
        Stage::Merged => find("merged").unwrap_or_else(|| loaded.input.clone()),
        Stage::Flattened => find("flattening").unwrap_or_else(|| pipeline.terminal().clone()),
        Stage::Terminal => pipeline.terminal().clone(),
    };
    if !root.is_root()
        && !scene.prim(&root).is_defined()
        && scene.child_prim_names(&root).is_empty()
    {
        return Err(CliError::NoSuchPrim {
            path: root.to_string(),
        });
    }
    let deepest = args.depth.map(|d| root.element_count() + d);
    let paths: Vec<Path> = PrimView::new(scene.as_ref(), root)
        .filter(|p| deepest.is_none_or(|d| p.element_count() <= d))
        .collect();
    let mut text = String::new();
    if args.json {
        let prims: Vec<Json> = paths
            .iter()
            .map(|path| {
                let prim = scene.prim(path);
                json!({
                    "path": path.to_string(),
                    "type": prim.ty.as_str(),
                    "data": prim.data.as_ref().map_or(Json::Null, |d| container_json(d, 0)),
                })
            })
            .collect();
        let document = json!({ "format": "hydra-emu-inspect/1", "prims": prims });
        text = serde_json::to_string_pretty(&document)
            .map_err(|e| CliError::Output(std::io::Error::other(e)))?;
        text.push('\n');
    } else {
        for path in &paths {
            let prim = scene.prim(path);
            text.push_str(&format!("{path} ({})\n", prim.ty));
            if let Some(data) = &prim.data {
                for line in dump_container(data, DumpOptions::default()).lines() {
                    text.push_str("  ");
                    text.push_str(line);
                    text.push('\n');
                }
            }
        }
    }
    out.write_all(text.as_bytes())?;
    drop(loaded.front);
    Ok(())
}
