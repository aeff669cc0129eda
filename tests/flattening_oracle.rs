//! The flattening scene index against Pixar's USD: the reference scenes of `tests/data/oracle/`
//! (computed by usd-core 26.11, see its README) are loaded from their flat JSON form (USD's own
//! local matrices), flattened, and compared with USD's results.
//!
//! - f64 world matrices must be **bit-identical** to `UsdGeomXformCache` (NaN where USD has NaN);
//! - visibility and purpose must equal USD's (`inherited` = visible, `default` = `geometry`);
//! - bound materials must equal USD's for allPurpose, preview and full wherever the flat scene
//!   expresses the binding directly (collection bindings belong to the scene-file reader); a
//!   binding to a path that is not a prim stays as authored (USD reports none), checked as such;
//! - f32 mode: the largest relative error per scene is printed and bounded.

use std::collections::HashSet;
use std::fs;

use glam::DMat4;
use hydra::core::data_source::retained::{RetainedContainer, RetainedMultiSampled};
use hydra::core::data_source::{DataSource, SampledHandle};
use hydra::core::filters::flattening::{FlatteningSceneIndex, Precision};
use hydra::core::path::Path;
use hydra::core::scene_index::{PrimEntry, RetainedSceneIndex, SceneIndex, SceneIndexHandle};
use hydra::core::schema::{
    MaterialBindingSchema, MaterialBindingsSchema, PurposeSchema, VisibilitySchema, XformSchema,
};
use hydra::core::sync::Arc;
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::core::value::Value;
use serde_json::Value as Json;

fn load(name: &str) -> Json {
    let path = format!("{}/tests/data/oracle/{name}", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&fs::read_to_string(&path).expect("oracle file")).expect("oracle json")
}

fn number(value: &Json) -> f64 {
    match value {
        Json::Number(n) => n.as_f64().expect("finite number"),
        Json::String(s) if s == "nan" => f64::NAN,
        Json::String(s) if s == "inf" => f64::INFINITY,
        Json::String(s) if s == "-inf" => f64::NEG_INFINITY,
        other => panic!("not a number: {other}"),
    }
}

fn matrix(value: &Json) -> DMat4 {
    let numbers: Vec<f64> = value
        .as_array()
        .expect("16 numbers")
        .iter()
        .map(number)
        .collect();
    DMat4::from_cols_array(&numbers.try_into().expect("16 numbers"))
}

fn same_bits(ours: &DMat4, usd: &DMat4) -> bool {
    ours.to_cols_array()
        .iter()
        .zip(usd.to_cols_array())
        .all(|(a, b)| (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits())
}

/// Largest entry difference over the largest reference entry; `None` for non-finite matrices.
fn relative_error(ours: &DMat4, usd: &DMat4) -> Option<f64> {
    let (a, b) = (ours.to_cols_array(), usd.to_cols_array());
    if b.iter().chain(&a).any(|x| !x.is_finite()) {
        return None;
    }
    let scale = b
        .iter()
        .fold(0.0_f64, |m, x| m.max(x.abs()))
        .max(f64::MIN_POSITIVE);
    Some(
        a.iter()
            .zip(b)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
            / scale,
    )
}

fn str_field<'a>(prim: &'a Json, key: &str) -> Option<&'a str> {
    prim.get(key).and_then(Json::as_str)
}

/// Builds the prim data of one flat-scene prim; `local` is the xform data source to use.
fn prim_data(
    prim: &Json,
    local: Option<DataSource>,
    visibility_override: Option<&str>,
) -> Arc<RetainedContainer> {
    let mut entries: Vec<(Token, DataSource)> = Vec::new();
    if let Some(local) = local {
        let reset = prim
            .get("reset_xform_stack")
            .and_then(Json::as_bool)
            .unwrap_or(false);
        let xform = XformSchema::builder()
            .matrix(local)
            .reset_xform_stack(reset)
            .build();
        entries.push((tokens().xform, DataSource::Container(xform)));
    }
    match visibility_override.or_else(|| str_field(prim, "visibility")) {
        Some("invisible") => entries.push((
            tokens().visibility,
            VisibilitySchema::builder().visibility(false).build().into(),
        )),
        Some("inherited") => entries.push((
            tokens().visibility,
            VisibilitySchema::builder().visibility(true).build().into(),
        )),
        _ => {}
    }
    if let Some(purpose) = str_field(prim, "purpose") {
        let token = if purpose == "default" {
            tokens().geometry
        } else {
            Token::new(purpose)
        };
        entries.push((
            tokens().purpose,
            PurposeSchema::builder().purpose(token).build().into(),
        ));
    }
    if let Some(bindings) = prim.get("material_bindings").and_then(Json::as_object) {
        let mut builder = MaterialBindingsSchema::builder();
        for (relationship, binding) in bindings {
            let purpose = match relationship.as_str() {
                "material:binding" => tokens().empty,
                "material:binding:preview" => tokens().preview,
                "material:binding:full" => tokens().full,
                _ => continue, // collection bindings: the scene-file reader's job
            };
            let Some(target) = binding["targets"]
                .as_array()
                .and_then(|t| t.first())
                .and_then(Json::as_str)
            else {
                continue;
            };
            let mut schema =
                MaterialBindingSchema::builder().path(Path::parse(target).expect("target path"));
            if binding.get("strength").and_then(Json::as_str) == Some("strongerThanDescendants") {
                schema = schema.binding_strength(tokens().stronger_than_descendants);
            }
            builder = builder.binding(purpose, schema.build());
        }
        entries.push((
            tokens().material_bindings,
            DataSource::Container(builder.build()),
        ));
    }
    Arc::new(RetainedContainer::from_entries(entries))
}

fn build_scene(
    prims: &[Json],
    local_for: impl Fn(&Json) -> Option<DataSource>,
    visibility_for: impl Fn(&Json) -> Option<&'static str>,
) -> Arc<RetainedSceneIndex> {
    let scene = RetainedSceneIndex::new();
    let entries = prims
        .iter()
        .map(|prim| {
            let path = Path::parse(prim["path"].as_str().unwrap()).expect("prim path");
            let ty = Token::new(prim["type"].as_str().unwrap_or(""));
            let local = if prim["xformable"].as_bool().unwrap_or(false) {
                local_for(prim)
            } else {
                None
            };
            PrimEntry::new(path, ty, Some(prim_data(prim, local, visibility_for(prim))))
        })
        .collect();
    scene.add_prims(entries);
    scene
}

fn flattened_world(scene: &dyn SceneIndex, path: &Path, offset: f32) -> DMat4 {
    let data = scene.prim(path).data.expect("flattened data");
    XformSchema::from_prim(&data)
        .unwrap()
        .matrix()
        .unwrap()
        .value(offset)
        .unwrap()
}

/// Paths whose binding comes from a collection (the included prims and their descendants).
fn collection_members(prims: &[Json]) -> HashSet<String> {
    let mut roots = Vec::new();
    for prim in prims {
        if let Some(collections) = prim.get("collections").and_then(Json::as_object) {
            for collection in collections.values() {
                for include in collection["includes"].as_array().into_iter().flatten() {
                    roots.push(include.as_str().unwrap().to_owned());
                }
            }
        }
    }
    prims
        .iter()
        .filter_map(|p| p["path"].as_str())
        .filter(|path| {
            roots
                .iter()
                .any(|root| path == root || path.starts_with(&format!("{root}/")))
        })
        .map(str::to_owned)
        .collect()
}

struct Outcome {
    matrices: usize,
    f32_max_relative_error: f64,
}

fn check_static_scene(name: &str) -> Outcome {
    let scene_json = load(&format!("{name}.scene.json"));
    let reference = load(&format!("{name}.ref.json"));
    let prims = scene_json["prims"].as_array().unwrap();
    let refs = reference["prims"].as_array().unwrap();
    assert_eq!(prims.len(), refs.len());
    let local = |prim: &Json| {
        prim.get("local").map(|m| {
            DataSource::Sampled(hydra::core::data_source::retained::RetainedSampled::handle(
                matrix(m),
            ))
        })
    };
    let input = build_scene(prims, local, |_| None);
    let handle: SceneIndexHandle = input.clone();
    let f64_scene = FlatteningSceneIndex::new(handle.clone());
    let f32_scene = FlatteningSceneIndex::with_precision(handle, Precision::F32);
    let collection_bound = collection_members(prims);
    let existing: HashSet<&str> = prims.iter().filter_map(|p| p["path"].as_str()).collect();

    let mut worst_f32 = 0.0_f64;
    let mut mismatches = Vec::new();
    for expected in refs {
        let path_text = expected["path"].as_str().unwrap();
        let path = Path::parse(path_text).unwrap();
        let usd = matrix(&expected["world"]);
        let ours = flattened_world(f64_scene.as_ref(), &path, 0.0);
        if !same_bits(&ours, &usd) {
            mismatches.push(format!(
                "{path_text}: ours {:?} usd {:?}",
                ours.to_cols_array(),
                usd.to_cols_array()
            ));
        }
        if let Some(error) = relative_error(&flattened_world(f32_scene.as_ref(), &path, 0.0), &usd)
        {
            worst_f32 = worst_f32.max(error);
        }
        let data = f64_scene.prim(&path).data.unwrap();
        if let Some(visibility) = str_field(expected, "visibility") {
            let visible = VisibilitySchema::from_prim(&data)
                .unwrap()
                .visibility()
                .unwrap()
                .value(0.0)
                .unwrap();
            assert_eq!(
                visible,
                visibility == "inherited",
                "{name} {path_text} visibility"
            );
        }
        if let Some(purpose) = str_field(expected, "purpose") {
            let ours = PurposeSchema::from_prim(&data)
                .unwrap()
                .purpose()
                .unwrap()
                .value(0.0)
                .unwrap();
            let usd = if purpose == "default" {
                tokens().geometry
            } else {
                Token::new(purpose)
            };
            assert_eq!(ours, usd, "{name} {path_text} purpose");
        }
        if let Some(bound) = expected
            .get("bound_material")
            .filter(|_| !collection_bound.contains(path_text))
        {
            for (key, purpose) in [
                ("allPurpose", tokens().empty),
                ("preview", tokens().preview),
                ("full", tokens().full),
            ] {
                let ours = MaterialBindingsSchema::from_prim(&data)
                    .and_then(|b| b.resolved_binding(purpose))
                    .and_then(|b| b.path())
                    .and_then(|p| p.value(0.0).ok())
                    .map(|p| p.to_string());
                match (bound[key].as_str(), ours.as_deref()) {
                    (usd, ours) if usd == ours => {}
                    // A dangling target: USD reports no material, we keep the authored path.
                    (None, Some(ours)) if !existing.contains(ours) => {}
                    (usd, ours) => panic!("{name} {path_text} {key}: usd {usd:?}, ours {ours:?}"),
                }
            }
        }
    }
    assert!(
        mismatches.is_empty(),
        "{} of {} world matrices differ from USD:\n{}",
        mismatches.len(),
        refs.len(),
        mismatches[..mismatches.len().min(5)].join("\n")
    );
    Outcome {
        matrices: refs.len(),
        f32_max_relative_error: worst_f32,
    }
}

#[test]
fn chain_of_1000_is_bit_identical_to_usd() {
    let outcome = check_static_scene("a_chain1000");
    println!(
        "a_chain1000: {} worlds bit-identical; f32 max relative error {:.3e}",
        outcome.matrices, outcome.f32_max_relative_error
    );
    assert_eq!(outcome.matrices, 1001);
    assert!(
        outcome.f32_max_relative_error < 1e-4,
        "f32 error {:.3e}",
        outcome.f32_max_relative_error
    );
    assert!(
        outcome.f32_max_relative_error > 0.0,
        "f32 mode really composes in single precision"
    );
}

#[test]
fn extreme_values_match_usd_including_nan_and_inf() {
    let outcome = check_static_scene("c_extreme");
    println!(
        "c_extreme: {} worlds bit-identical; f32 max relative error over finite worlds {:.3e}",
        outcome.matrices, outcome.f32_max_relative_error
    );
    assert_eq!(outcome.matrices, 109);
}

#[test]
fn shading_visibility_and_purpose_match_usd() {
    let outcome = check_static_scene("e_shading_vis_purpose");
    println!(
        "e_shading_vis_purpose: {} worlds bit-identical; f32 max relative error {:.3e}",
        outcome.matrices, outcome.f32_max_relative_error
    );
    assert_eq!(outcome.matrices, 41);
}

/// USD holds a token-valued sample until the next one (and the first before it).
fn held_visibility(samples: &Json, time: f64) -> &'static str {
    let samples = samples.as_array().unwrap();
    let mut value = samples[0][1].as_str().unwrap();
    for sample in samples {
        if sample[0].as_f64().unwrap() <= time {
            value = sample[1].as_str().unwrap();
        }
    }
    if value == "invisible" {
        "invisible"
    } else {
        "inherited"
    }
}

#[test]
fn time_samples_match_usd_at_every_query() {
    let scene_json = load("d_timesampled.scene.json");
    let reference = load("d_timesampled.ref.json");
    let prims = scene_json["prims"].as_array().unwrap();
    let refs = reference["prims"].as_array().unwrap();
    let queries = scene_json["queries"].as_array().unwrap();
    // One scene per current time; its local matrices are sampled at that frame's shutter
    // offsets, and the flattened matrix is read at each offset.
    let mut frames: Vec<(f64, Vec<usize>)> = Vec::new();
    for (k, query) in queries.iter().enumerate() {
        let current = query["current_time"].as_f64().unwrap();
        match frames.iter_mut().find(|(time, _)| *time == current) {
            Some((_, ks)) => ks.push(k),
            None => frames.push((current, vec![k])),
        }
    }
    let mut checked = 0;
    let mut worst_f32 = 0.0_f64;
    for (current, ks) in &frames {
        let local = |prim: &Json| -> Option<DataSource> {
            let samples: Vec<(f32, Value)> = ks
                .iter()
                .map(|&k| {
                    (
                        queries[k]["shutter_offset_f32"].as_f64().unwrap() as f32,
                        Value::Matrix4d(matrix(&prim["local_at"][k])),
                    )
                })
                .collect();
            let source: SampledHandle =
                Arc::new(RetainedMultiSampled::new(samples).expect("distinct offsets"));
            Some(DataSource::Sampled(source))
        };
        let frame_time = *current;
        let visibility = move |prim: &Json| {
            prim.get("visibility_samples")
                .map(|s| held_visibility(s, frame_time))
        };
        let input = build_scene(prims, local, visibility);
        let handle: SceneIndexHandle = input.clone();
        let f64_scene = FlatteningSceneIndex::new(handle.clone());
        let f32_scene = FlatteningSceneIndex::with_precision(handle, Precision::F32);
        for expected in refs {
            let path = Path::parse(expected["path"].as_str().unwrap()).unwrap();
            for &k in ks {
                let offset = queries[k]["shutter_offset_f32"].as_f64().unwrap() as f32;
                let usd = matrix(&expected["world_at"][k]);
                let ours = flattened_world(f64_scene.as_ref(), &path, offset);
                assert!(
                    same_bits(&ours, &usd),
                    "{path} query {k}: ours {:?} usd {:?}",
                    ours.to_cols_array(),
                    usd.to_cols_array()
                );
                if let Some(error) =
                    relative_error(&flattened_world(f32_scene.as_ref(), &path, offset), &usd)
                {
                    worst_f32 = worst_f32.max(error);
                }
                checked += 1;
                if offset == 0.0 {
                    let data = f64_scene.prim(&path).data.unwrap();
                    let visible = VisibilitySchema::from_prim(&data)
                        .unwrap()
                        .visibility()
                        .unwrap()
                        .value(0.0)
                        .unwrap();
                    assert_eq!(
                        visible,
                        expected["visibility_at"][k] == "inherited",
                        "{path} visibility at query {k}"
                    );
                }
            }
        }
    }
    println!(
        "d_timesampled: {checked} worlds bit-identical over {} queries; f32 max relative error {worst_f32:.3e}",
        queries.len()
    );
    assert_eq!(checked, 13 * 35);
    assert!(worst_f32 < 1e-4);
}
