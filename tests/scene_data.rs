//! The scenes of `tests/data/scenes/` (shading networks, cameras, lights, primvars; a
//! composition of a sublayer, a reference, a payload, a variant, an inherit and an inactive
//! prim) against Pixar's USD (`*.ref.json`, written by `make_refs.py` with usd-core 26.11):
//! each is read from its `.usda`, `.usdc` and `.usdz` copies, which must load into the same
//! store, and served both ways (the stage scene index, and the file delegate through a front
//! render index); what the renderer side reads through the schemas equals USD's, flattened.

use std::fs;
use std::path::PathBuf;

use hydra::core::data_source::{ContainerHandle, DataSource};
use hydra::core::filters::flattening::FlatteningSceneIndex;
use hydra::core::legacy::DirtyBitsTranslator;
use hydra::core::path::Path;
use hydra::core::scene_index::{SceneIndex, SceneIndexHandle};
use hydra::core::schema::{
    ExtentSchema, MaterialBindingsSchema, MaterialConnectionSchema, MaterialSchema, MeshSchema,
    PrimvarsSchema, PurposeSchema, VisibilitySchema,
};
use hydra::core::sync::Arc;
use hydra::core::token::Token;
use hydra::core::tokens::tokens;
use hydra::core::value::Value;
use hydra::frontend::FrontRenderIndex;
use hydra::prelude::DMat4;
use hydra::scene_io::stage::read_matrix;
use hydra::scene_io::{Scene, SceneFileDelegate, StageSceneIndex};
use serde_json::{Map, Value as Json, json};

const SCENES: [&str; 2] = ["shading", "composition/root"];

fn scene_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/scenes")
        .join(name)
}

/// A value as the reference writes it: numbers, vectors flattened into lists, text.
fn value_json(value: &Value) -> Json {
    let floats = |v: &[f32]| Json::from(v.iter().map(|&x| f64::from(x)).collect::<Vec<_>>());
    match value {
        Value::Empty => Json::Null,
        Value::Bool(b) => json!(b),
        Value::Int(i) => json!(i),
        Value::Int64(i) => json!(i),
        Value::Float(f) => json!(f64::from(*f)),
        Value::Double(d) => json!(d),
        Value::Token(t) => json!(t.as_str()),
        Value::String(s) => json!(s.as_ref()),
        Value::Vec2f(v) => floats(&v.to_array()),
        Value::Vec3f(v) => floats(&v.to_array()),
        Value::Vec4f(v) => floats(&v.to_array()),
        Value::IntArray(v) => json!(v.as_ref()),
        Value::FloatArray(v) => floats(v),
        Value::Vec2fArray(v) => floats(&v.iter().flat_map(|p| p.to_array()).collect::<Vec<_>>()),
        Value::Vec3fArray(v) => floats(&v.iter().flat_map(|p| p.to_array()).collect::<Vec<_>>()),
        other => panic!("no reference form for {other:?}"),
    }
}

fn child(container: &ContainerHandle, name: Token) -> Option<DataSource> {
    container.get(name)
}

fn sampled_json(source: Option<DataSource>) -> Json {
    source
        .and_then(|s| s.as_sampled().map(|s| s.value(0.0)))
        .map_or(Json::Null, |v| value_json(&v))
}

/// Every field of a `camera` or `light` container the reference names.
fn params_json(data: &ContainerHandle, container: Token, expected: &Map<String, Json>) -> Json {
    let Some(params) = child(data, container).and_then(|c| c.as_container().cloned()) else {
        return Json::Null;
    };
    expected
        .keys()
        .map(|name| (name.clone(), sampled_json(params.get(Token::new(name)))))
        .collect::<Map<_, _>>()
        .into()
}

fn connection_json(container: Option<DataSource>) -> Json {
    let Some(connection) = container.and_then(|c| c.as_container().cloned()) else {
        return Json::Null;
    };
    let connection = MaterialConnectionSchema::new(connection);
    let token = |s: Option<hydra::core::data_source::TypedSampled<Token>>| {
        s.and_then(|s| s.value(0.0).ok())
            .map(|t| t.as_str().to_owned())
    };
    json!([
        token(connection.upstream_node_path()),
        token(connection.upstream_node_output_name())
    ])
}

/// The material network as the reference writes it.
fn network_json(data: &ContainerHandle) -> Json {
    let Some(network) = MaterialSchema::from_prim(data).and_then(|m| m.network_for(&[])) else {
        return Json::Null;
    };
    let names = |source: Option<DataSource>| -> Vec<(Token, Option<DataSource>)> {
        source
            .and_then(|s| s.as_container().cloned())
            .map(|c| c.names().into_iter().map(|n| (n, c.get(n))).collect())
            .unwrap_or_default()
    };
    let terminals: Map<String, Json> = names(network.terminals())
        .into_iter()
        .map(|(name, source)| (name.as_str().to_owned(), connection_json(source)))
        .collect();
    let mut nodes = Map::new();
    for (name, _) in names(network.nodes()) {
        let node = network.node(name).expect("a node");
        let identifier = node
            .node_identifier()
            .and_then(|i| i.value(0.0).ok())
            .map_or(String::new(), |t| t.as_str().to_owned());
        let parameters: Map<String, Json> = names(node.parameters())
            .into_iter()
            .map(|(name, _)| {
                let value = node.parameter_value(name).map(|v| v.value(0.0));
                (
                    name.as_str().to_owned(),
                    value.map_or(Json::Null, |v| value_json(&v)),
                )
            })
            .collect();
        let connections: Map<String, Json> = names(node.input_connections())
            .into_iter()
            .map(|(input, _)| {
                let first = node.input_connection(input).and_then(|v| v.element(0));
                (input.as_str().to_owned(), connection_json(first))
            })
            .collect();
        nodes.insert(
            name.as_str().to_owned(),
            json!({"identifier": identifier, "parameters": parameters, "connections": connections}),
        );
    }
    json!({"terminals": terminals, "nodes": nodes})
}

fn mesh_json(data: &ContainerHandle) -> Json {
    let Some(mesh) = MeshSchema::from_prim(data) else {
        return Json::Null;
    };
    let topology = mesh.topology().expect("topology");
    // An `extent` container with neither corner (the legacy prim's, when the delegate has
    // no extent) is no extent.
    let extent = ExtentSchema::from_prim(data)
        .filter(|e| e.min().is_some() || e.max().is_some())
        .map(|e| {
            let corner =
                |c: Option<hydra::core::data_source::TypedSampled<hydra::prelude::DVec3>>| {
                    c.map(|c| {
                        c.value(0.0)
                            .map(|v| v.to_array())
                            .map_err(|e| e.to_string())
                    })
                };
            match (corner(e.min()), corner(e.max())) {
                (Some(Ok(min)), Some(Ok(max))) => {
                    json!([min[0], min[1], min[2], max[0], max[1], max[2]])
                }
                other => json!(format!("{other:?}")),
            }
        });
    let points = PrimvarsSchema::from_prim(data)
        .and_then(|p| p.primvar(tokens().points))
        .and_then(|p| p.value())
        .map(|v| value_json(&v.value(0.0)));
    let token = |s: Option<hydra::core::data_source::TypedSampled<Token>>| {
        s.and_then(|s| s.value(0.0).ok())
            .map(|t| t.as_str().to_owned())
    };
    json!({
        "points": points,
        "counts": topology.face_vertex_counts().map(|c| json!(c.value(0.0).expect("counts").as_ref())),
        "indices": topology.face_vertex_indices().map(|c| json!(c.value(0.0).expect("indices").as_ref())),
        "orientation": token(topology.orientation()),
        "subdivision_scheme": token(mesh.subdivision_scheme()),
        "double_sided": mesh.double_sided().and_then(|d| d.value(0.0).ok()),
        "extent": extent,
    })
}

/// The primvars other than points, sorted by name, as the reference writes them.
fn primvars_json(data: &ContainerHandle) -> Json {
    let Some(primvars) = PrimvarsSchema::from_prim(data) else {
        return json!([]);
    };
    let mut names: Vec<Token> = primvars
        .names()
        .into_iter()
        .filter(|n| *n != tokens().points)
        .collect();
    names.sort_by(|a, b| a.as_str().cmp(b.as_str()));
    let token = |s: Option<hydra::core::data_source::TypedSampled<Token>>| {
        s.and_then(|s| s.value(0.0).ok())
            .map_or(String::new(), |t| t.as_str().to_owned())
    };
    names
        .into_iter()
        .map(|name| {
            let primvar = primvars.primvar(name).expect("primvar");
            let (value, indices) = if primvar.is_indexed() {
                (
                    primvar.indexed_value().map(|v| value_json(&v.value(0.0))),
                    primvar
                        .indices()
                        .map(|i| json!(i.value(0.0).expect("indices").as_ref())),
                )
            } else {
                (primvar.value().map(|v| value_json(&v.value(0.0))), None)
            };
            json!({
                "name": name.as_str(),
                "interpolation": token(primvar.interpolation()),
                "role": token(primvar.role()),
                "value": value,
                "indices": indices,
            })
        })
        .collect::<Vec<_>>()
        .into()
}

fn same_bits(a: &DMat4, b: &[f64]) -> bool {
    a.to_cols_array()
        .iter()
        .zip(b)
        .all(|(x, y)| (x.is_nan() && y.is_nan()) || x.to_bits() == y.to_bits())
}

/// The scene served both ways, flattened.
fn both_ways(
    scene: &Arc<Scene>,
) -> (
    Arc<FlatteningSceneIndex>,
    Arc<FlatteningSceneIndex>,
    FrontRenderIndex,
) {
    let stage: SceneIndexHandle = StageSceneIndex::new(scene.clone(), 0.0);
    let front = FrontRenderIndex::new(Arc::new(DirtyBitsTranslator::new()));
    let delegate = SceneFileDelegate::new(scene.clone(), 0.0);
    for (class, ty, id) in delegate.prims() {
        front
            .insert_prim(class, ty, delegate.clone(), id)
            .expect("distinct ids");
    }
    let legacy = FlatteningSceneIndex::new(front.scene_index());
    (FlatteningSceneIndex::new(stage), legacy, front)
}

#[test]
fn the_scenes_load_identically_from_usda_usdc_and_usdz() {
    for name in SCENES {
        let load = |extension: &str| {
            let file = scene_file(&format!("{name}.{extension}"));
            hydra::scene_io::load(&file).unwrap_or_else(|e| panic!("{} loads: {e}", file.display()))
        };
        let text = load("usda");
        assert!(
            text.prims().len() >= 9,
            "{name}: {} prims",
            text.prims().len()
        );
        for extension in ["usdc", "usdz"] {
            let binary = load(extension);
            assert_eq!(
                binary.prims(),
                text.prims(),
                "{name}.{extension} against {name}.usda"
            );
        }
    }
}

#[test]
fn the_scenes_match_usd_both_ways() {
    let mut checked = 0;
    for name in SCENES {
        let text = fs::read_to_string(scene_file(&format!("{name}.ref.json"))).expect("reference");
        let reference: Json = serde_json::from_str(&text).expect("reference json");
        let scene =
            Arc::new(hydra::scene_io::load(&scene_file(&format!("{name}.usda"))).expect("loads"));
        let expected_prims = reference["prims"].as_array().expect("prims");
        let ours: Vec<(String, String)> = scene
            .prims()
            .iter()
            .map(|p| (p.path.to_string(), p.file_type.clone()))
            .collect();
        let usd: Vec<(String, String)> = expected_prims
            .iter()
            .map(|p| {
                (
                    p["path"].as_str().expect("path").to_owned(),
                    p["type"].as_str().expect("type").to_owned(),
                )
            })
            .collect();
        assert_eq!(ours, usd, "{name}: the prims, their types and order");
        let (native, legacy, _front) = both_ways(&scene);
        let served: Vec<Path> = SceneFileDelegate::new(scene.clone(), 0.0)
            .prims()
            .into_iter()
            .map(|(_, _, p)| p)
            .collect();
        for expected in expected_prims {
            let path = Path::parse(expected["path"].as_str().expect("path")).expect("path");
            let mut ways: Vec<(&str, &dyn SceneIndex)> = vec![("native", native.as_ref())];
            if served.contains(&path) {
                ways.push(("legacy", legacy.as_ref()));
            }
            for (way, flat) in ways {
                let at = format!("{name} {way} {path}");
                let data = flat.prim(&path).data.expect("data");
                if let Some(world) = expected.get("world") {
                    let usd: Vec<f64> = world
                        .as_array()
                        .expect("16")
                        .iter()
                        .map(|x| x.as_f64().expect("finite"))
                        .collect();
                    let ours = read_matrix(&data, 0.0).expect("a world matrix");
                    assert!(
                        same_bits(&ours, &usd),
                        "{at}: world {:?}, USD {usd:?}",
                        ours.to_cols_array()
                    );
                }
                if let Some(visible) = expected["visible"].as_bool() {
                    let ours = VisibilitySchema::from_prim(&data)
                        .and_then(|v| v.visibility())
                        .and_then(|v| v.value(0.0).ok())
                        .unwrap_or(true);
                    assert_eq!(ours, visible, "{at}: visibility");
                }
                if let Some(purpose) = expected["purpose"].as_str() {
                    let ours = PurposeSchema::from_prim(&data)
                        .and_then(|p| p.purpose())
                        .and_then(|p| p.value(0.0).ok())
                        .unwrap_or(tokens().geometry);
                    let usd = if purpose == "default" {
                        tokens().geometry
                    } else {
                        Token::new(purpose)
                    };
                    assert_eq!(ours, usd, "{at}: purpose");
                }
                for (key, purpose) in [
                    ("all", tokens().empty),
                    ("preview", tokens().preview),
                    ("full", tokens().full),
                ] {
                    if way == "legacy" && key != "all" {
                        continue;
                    }
                    let ours = MaterialBindingsSchema::from_prim(&data)
                        .and_then(|b| b.resolved_binding(purpose))
                        .and_then(|b| b.path())
                        .and_then(|p| p.value(0.0).ok())
                        .map(|p| p.to_string());
                    assert_eq!(
                        ours.as_deref(),
                        expected["material"][key].as_str(),
                        "{at}: {key} material"
                    );
                }
                if let Some(mesh) = expected.get("mesh") {
                    assert_eq!(&mesh_json(&data), mesh, "{at}: mesh");
                }
                if let Some(primvars) = expected.get("primvars") {
                    assert_eq!(&primvars_json(&data), primvars, "{at}: primvars");
                }
                for key in ["camera", "light"] {
                    if let Some(params) = expected.get(key) {
                        let names = params.as_object().expect("params");
                        assert_eq!(
                            &params_json(&data, Token::new(key), names),
                            params,
                            "{at}: {key}"
                        );
                    }
                }
                if let Some(network) = expected.get("network") {
                    assert_eq!(&network_json(&data), network, "{at}: material network");
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 40, "{checked} prims checked");
}

/// The meshes of the reference scenes of `tests/data/oracle/` (points, topology, orientation,
/// subdivision scheme, extent), from their `.usda` files, both ways.
#[test]
fn the_reference_scenes_meshes_match_usd_both_ways() {
    let oracle = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/oracle");
    let flat = |json: &Json| -> Json {
        json.as_array()
            .map(|items| {
                items
                    .iter()
                    .flat_map(|item| item.as_array().cloned().unwrap_or_default())
                    .collect::<Vec<_>>()
                    .into()
            })
            .unwrap_or(Json::Null)
    };
    let mut meshes = 0;
    for name in [
        "a_chain1000",
        "c_extreme",
        "d_timesampled",
        "e_shading_vis_purpose",
    ] {
        let text = fs::read_to_string(oracle.join(format!("{name}.ref.json"))).expect("reference");
        let reference: Json = serde_json::from_str(&text).expect("json");
        let scene =
            Arc::new(hydra::scene_io::load(&oracle.join(format!("{name}.usda"))).expect("loads"));
        let (native, legacy, _front) = both_ways(&scene);
        for expected in reference["prims"].as_array().expect("prims") {
            let Some(mesh) = expected.get("mesh").filter(|m| m.is_object()) else {
                continue;
            };
            let path = Path::parse(expected["path"].as_str().expect("path")).expect("path");
            let usd = json!({
                "points": flat(&mesh["points"]),
                "counts": mesh["face_vertex_counts"],
                "indices": mesh["face_vertex_indices"],
                "orientation": mesh["orientation"],
                "subdivision_scheme": mesh["subdivision_scheme"],
                // The reference does not record it: none of these meshes authors it, and
                // USD's fallback is single-sided.
                "double_sided": false,
                "extent": flat(&mesh["extent"]),
            });
            for (way, flat_index) in [("native", native.as_ref()), ("legacy", legacy.as_ref())] {
                let data = flat_index.prim(&path).data.expect("data");
                assert_eq!(mesh_json(&data), usd, "{name} {way} {path}");
            }
            meshes += 1;
        }
    }
    assert!(meshes >= 20, "{meshes} meshes compared");
}
