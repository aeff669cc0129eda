//! Scene files through both ways in, against Pixar's USD: each flat scene JSON of
//! `tests/data/oracle/` is loaded once, then served natively (the stage scene index) and
//! through a legacy delegate in a front render index; both are flattened and compared with
//! USD's results in `*.ref.json`: world matrices **bit-identical** (NaN where USD has NaN; at
//! every query time of the time-sampled scene, shutter offsets included), visibility, purpose
//! and bound materials (allPurpose, preview, full; collection bindings included) equal to
//! USD's (visibility at the current frame: queries with a shutter offset compare transforms). Moving the stage's time dirties exactly the animated prims' locators.

use std::collections::BTreeMap;
use std::fs;
use std::path::PathBuf;

use hydra::core::data_source::ContainerHandle;
use hydra::core::filters::flattening::FlatteningSceneIndex;
use hydra::core::legacy::{DirtyBitsTranslator, SceneDelegate};
use hydra::core::path::Path;
use hydra::core::scene_index::recording::RecordingObserver;
use hydra::core::scene_index::{SceneIndex, SceneIndexHandle, SceneIndexObserver};
use hydra::core::schema::{MaterialBindingsSchema, PurposeSchema, VisibilitySchema};
use hydra::core::sync::Arc;
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::frontend::FrontRenderIndex;
use hydra::prelude::DMat4;
use hydra::scene_io::stage::read_matrix;
use hydra::scene_io::{Scene, SceneFileDelegate, StageSceneIndex};
use serde_json::Value as Json;

const SCENES: [&str; 4] = [
    "a_chain1000",
    "c_extreme",
    "d_timesampled",
    "e_shading_vis_purpose",
];

fn oracle(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/oracle")
        .join(file)
}

fn reference(name: &str) -> Json {
    let text = fs::read_to_string(oracle(&format!("{name}.ref.json"))).expect("reference");
    serde_json::from_str(&text).expect("reference json")
}

fn number(value: &Json) -> f64 {
    match value {
        Json::Number(n) => n.as_f64().expect("number"),
        Json::String(s) if s == "nan" => f64::NAN,
        Json::String(s) if s == "inf" => f64::INFINITY,
        Json::String(s) if s == "-inf" => f64::NEG_INFINITY,
        other => panic!("not a number: {other}"),
    }
}

fn matrix(value: &Json) -> DMat4 {
    let numbers: Vec<f64> = value.as_array().expect("16").iter().map(number).collect();
    DMat4::from_cols_array(&numbers.try_into().expect("16 numbers"))
}

fn same_bits(a: &DMat4, b: &DMat4) -> bool {
    a.to_cols_array()
        .iter()
        .zip(b.to_cols_array())
        .all(|(x, y)| (x.is_nan() && y.is_nan()) || x.to_bits() == y.to_bits())
}

/// The two flattened ways: native (every prim) and legacy (the prims Hydra draws or uses).
struct Ways {
    native: Arc<FlatteningSceneIndex>,
    stage: Arc<StageSceneIndex>,
    legacy: Arc<FlatteningSceneIndex>,
    delegate: Arc<SceneFileDelegate>,
    front: FrontRenderIndex,
}

fn both_ways(scene: Arc<Scene>, time: f64) -> Ways {
    let stage = StageSceneIndex::new(scene.clone(), time);
    let handle: SceneIndexHandle = stage.clone();
    let native = FlatteningSceneIndex::new(handle);
    let front = FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()));
    let delegate = SceneFileDelegate::new(scene, time);
    for (class, ty, id) in delegate.prims() {
        let d = delegate.clone();
        front.insert_prim(class, ty, d, id).expect("distinct ids");
    }
    let legacy = FlatteningSceneIndex::new(front.scene_index());
    Ways {
        native,
        stage,
        legacy,
        delegate,
        front,
    }
}

fn data(scene: &dyn SceneIndex, path: &Path) -> ContainerHandle {
    scene.prim(path).data.expect("flattened data")
}

fn visible(data: &ContainerHandle) -> bool {
    VisibilitySchema::from_prim(data)
        .and_then(|v| v.visibility())
        .and_then(|v| v.value(0.0).ok())
        .unwrap_or(true)
}

fn purpose(data: &ContainerHandle) -> Token {
    PurposeSchema::from_prim(data)
        .and_then(|p| p.purpose())
        .and_then(|p| p.value(0.0).ok())
        .unwrap_or(tokens().geometry)
}

/// The material bound for `purpose`, if it is a material of the scene (USD: a dangling target
/// binds nothing).
fn bound(data: &ContainerHandle, purpose: Token, scene: &Scene) -> Option<String> {
    let target = MaterialBindingsSchema::from_prim(data)?
        .resolved_binding(purpose)?
        .path()?
        .value(0.0)
        .ok()?;
    let index = scene.index_of(&target)?;
    (scene.prims()[index].file_type == "Material").then(|| target.to_string())
}

#[test]
fn every_flat_scene_file_matches_usd_both_ways() {
    matches_usd_both_ways("scene.json");
}

#[test]
fn every_usd_file_matches_usd_both_ways() {
    matches_usd_both_ways("usda");
}

/// Loads each reference scene from its `.{extension}` file and compares both ways with USD.
fn matches_usd_both_ways(extension: &str) {
    let mut compared = 0;
    for name in SCENES {
        let file = oracle(&format!("{name}.{extension}"));
        let scene = Arc::new(
            hydra::scene_io::load(&file)
                .unwrap_or_else(|e| panic!("{} loads: {e}", file.display())),
        );
        let reference = reference(name);
        let queries: Vec<(f64, f32)> = reference_queries(name);
        let served: std::collections::HashSet<Path> = SceneFileDelegate::new(scene.clone(), 0.0)
            .prims()
            .into_iter()
            .map(|(_, _, p)| p)
            .collect();
        for (k, &(current, offset)) in queries.iter().enumerate() {
            let ways = both_ways(scene.clone(), current);
            for expected in reference["prims"].as_array().expect("prims") {
                let path = Path::parse(expected["path"].as_str().expect("path")).expect("valid");
                let usd = match expected.get("world_at") {
                    Some(at) => matrix(&at[k]),
                    None => matrix(&expected["world"]),
                };
                let mut ways_to_check = vec![("native", ways.native.clone())];
                // The legacy API carries samples without a shutter interval: the delegate samples
                // at authored times and a renderer interpolates between them (as in Hydra), so
                // a shutter offset is compared where the delegate has a sample.
                if served.contains(&path)
                    && (offset == 0.0
                        || ways
                            .delegate
                            .sample_transform(&path)
                            .iter()
                            .any(|(at, _)| *at == offset))
                {
                    ways_to_check.push(("legacy", ways.legacy.clone()));
                }
                for (way, flat) in ways_to_check {
                    let prim = data(flat.as_ref(), &path);
                    let ours = read_matrix(&prim, offset).expect("a world matrix");
                    assert!(
                        same_bits(&ours, &usd),
                        "{name} {way} {path} query {k}: ours {:?}, USD {:?}",
                        ours.to_cols_array(),
                        usd.to_cols_array()
                    );
                    compared += 1;
                    // USD gives no visibility for prims that are not imageable (typeless).
                    let usd_visible = match expected.get("visibility_at") {
                        Some(at) => at[k].as_str().map(|v| v == "inherited"),
                        None => expected["visibility"].as_str().map(|v| v == "inherited"),
                    };
                    // Visibility is the current frame's (Hydra samples only transforms and
                    // primvars over the shutter): compared where the query has no offset.
                    if let Some(usd_visible) = usd_visible
                        && offset == 0.0
                    {
                        assert_eq!(
                            visible(&prim),
                            usd_visible,
                            "{name} {way} {path} visibility"
                        );
                    }
                    if let Some(usd_purpose) = expected["purpose"].as_str() {
                        let usd_purpose = if usd_purpose == "default" {
                            tokens().geometry
                        } else {
                            Token::new(usd_purpose)
                        };
                        assert_eq!(purpose(&prim), usd_purpose, "{name} {way} {path} purpose");
                    }
                    if let Some(materials) = expected.get("bound_material") {
                        for (key, purpose) in [
                            ("allPurpose", tokens().empty),
                            ("preview", tokens().preview),
                            ("full", tokens().full),
                        ] {
                            // The legacy API carries one (all-purpose) material per prim.
                            if way == "legacy" && key != "allPurpose" {
                                continue;
                            }
                            assert_eq!(
                                bound(&prim, purpose, &scene).as_deref(),
                                materials[key].as_str(),
                                "{name} {way} {path} {key} material"
                            );
                        }
                    }
                }
            }
            drop(ways);
        }
    }
    assert!(compared >= 1_700, "{compared} world matrices compared");
}

/// `(current time, shutter offset)` per query; one query at time 0 for static scenes.
fn reference_queries(name: &str) -> Vec<(f64, f32)> {
    let text = fs::read_to_string(oracle(&format!("{name}.scene.json"))).expect("scene");
    let json: Json = serde_json::from_str(&text).expect("scene json");
    match json.get("queries").and_then(Json::as_array) {
        Some(queries) => queries
            .iter()
            .map(|q| {
                (
                    number(&q["current_time"]),
                    number(&q["shutter_offset_f32"]) as f32,
                )
            })
            .collect(),
        None => vec![(0.0, 0.0)],
    }
}

#[test]
fn moving_the_time_dirties_exactly_the_animated_prims() {
    let scene =
        Arc::new(hydra::scene_io::load(&oracle("d_timesampled.scene.json")).expect("loads"));
    let ways = both_ways(scene.clone(), 1.0);
    let recorder = RecordingObserver::new();
    let observer: Arc<dyn SceneIndexObserver> = recorder.clone();
    ways.stage.add_observer(&observer);
    ways.stage.set_time(2.0);
    let mut dirtied: BTreeMap<String, String> = BTreeMap::new();
    for line in recorder
        .take_transcript()
        .lines()
        .filter(|l| l.starts_with("dirtied "))
    {
        let (path, locators) = line["dirtied ".len()..]
            .split_once(' ')
            .expect("path and locators");
        dirtied.insert(path.to_owned(), locators.to_owned());
    }
    let mut expected = BTreeMap::new();
    for prim in scene.prims() {
        let mut locators = Vec::new();
        if prim.visibility.as_ref().is_some_and(|v| v.is_varying()) {
            locators.push("visibility");
        }
        if prim.local.as_ref().is_some_and(|l| l.is_varying()) {
            locators.push("xform");
        }
        if !locators.is_empty() {
            expected.insert(
                prim.path.to_string(),
                format!("{{ {} }}", locators.join(", ")),
            );
        }
    }
    assert!(!expected.is_empty());
    assert_eq!(
        dirtied, expected,
        "the notices name exactly the animated prims and locators"
    );
    // The same time again sends nothing.
    ways.stage.set_time(2.0);
    assert!(recorder.take().is_empty());
    // The legacy way marks the same prims it serves.
    let marks = ways.delegate.set_time(2.0);
    for (_, id, _) in &marks {
        assert!(
            expected
                .keys()
                .any(|animated| id.to_string().starts_with(animated.as_str())),
            "{id} is animated or under an animated prim"
        );
    }
    drop(ways.front);
}
