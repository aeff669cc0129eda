//! The flat scene JSON format (`hydra-oracle-scene/1`): prims in pre-order, each with its path,
//! type, parent index, USD's own local matrix (`local`, or `local_at[k]` at `queries[k].time`
//! for a time-sampled scene), visibility (or `visibility_samples`), purpose, material bindings
//! (direct, per purpose, and collection bindings, resolved onto the collection's members at
//! load) and mesh data. Matrices are USD's 16 row-major numbers, kept in glam's order (no
//! transpose); `"nan"`, `"inf"`, `"-inf"` stand for non-finite numbers. Numbers are parsed
//! correctly rounded (`serde_json` with `float_roundtrip`).

use std::path::Path as FilePath;

use glam::{DMat4, DVec3, Vec3};
use hydra_core::path::Path;
use hydra_core::sync::Arc;
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use serde_json::Value as Json;

use crate::error::LoadError;
use crate::scene::{Binding, Local, MeshData, Sampled, Scene, ScenePrim, Warning};

/// The format this module reads.
pub const FORMAT: &str = "hydra-oracle-scene/1";

/// Parses a flat scene JSON document; `file` names it in errors.
pub fn parse(text: &str, file: &FilePath) -> Result<Scene, LoadError> {
    let json: Json = serde_json::from_str(text).map_err(|error| LoadError::json(file, &error))?;
    Reader { file, json: &json }.scene()
}

struct Reader<'a> {
    file: &'a FilePath,
    json: &'a Json,
}

impl Reader<'_> {
    fn error(&self, reason: impl Into<String>) -> LoadError {
        LoadError::Format {
            file: self.file.to_owned(),
            reason: reason.into(),
        }
    }

    fn scene(&self) -> Result<Scene, LoadError> {
        let format = self.json.get("format").and_then(Json::as_str);
        if format != Some(FORMAT) {
            return Err(self.error(format!("format is {format:?}, expected {FORMAT:?}")));
        }
        let query_times: Vec<f64> = match self.json.get("queries") {
            None => Vec::new(),
            Some(queries) => queries
                .as_array()
                .ok_or_else(|| self.error("`queries` is not a list"))?
                .iter()
                .enumerate()
                .map(|(k, q)| {
                    number(&q["time"])
                        .ok_or_else(|| self.error(format!("queries[{k}].time is not a number")))
                })
                .collect::<Result<_, _>>()?,
        };
        let items = self
            .json
            .get("prims")
            .and_then(Json::as_array)
            .ok_or_else(|| self.error("no `prims` list"))?;
        let mut prims: Vec<ScenePrim> = Vec::with_capacity(items.len());
        let mut seen = rustc_hash::FxHashSet::default();
        let mut warnings = Vec::new();
        // (binding prim, collection target `/Owner.collection:name`, material).
        let mut collections: Vec<(Path, String, Path)> = Vec::new();
        for (index, item) in items.iter().enumerate() {
            let at = |what: &str| format!("prims[{index}]: {what}");
            let path_text = item["path"]
                .as_str()
                .ok_or_else(|| self.error(at("no `path` string")))?;
            let path = Path::parse(path_text)
                .map_err(|error| self.error(at(&format!("path {path_text:?}: {error}"))))?;
            if !seen.insert(path.clone()) {
                return Err(self.error(at(&format!("{path} appears twice"))));
            }
            let parent = match item["parent_index"].as_i64() {
                Some(-1) | None if path.element_count() == 1 => None,
                Some(p) if p >= 0 && (p as usize) < index => {
                    let parent = p as usize;
                    if path.parent() != Some(&prims[parent].path) {
                        return Err(self.error(at(&format!(
                            "{path}: parent_index {p} is {}, not its parent",
                            prims[parent].path
                        ))));
                    }
                    Some(parent)
                }
                other => {
                    return Err(self.error(at(&format!(
                        "{path}: parent_index {other:?} does not point back to its parent (prims are in pre-order)"
                    ))));
                }
            };
            let file_type = item["type"].as_str().unwrap_or("").to_owned();
            let xformable = item["xformable"].as_bool().unwrap_or(false);
            let local = if !xformable {
                None
            } else if let Some(m) = item.get("local") {
                Some(Local::Matrix(Sampled::Constant(matrix(m).ok_or_else(
                    || self.error(at(&format!("{path}: `local` is not 16 numbers"))),
                )?)))
            } else if let Some(at_times) = item.get("local_at").and_then(Json::as_array) {
                if at_times.len() != query_times.len() {
                    return Err(self.error(at(&format!(
                        "{path}: {} local_at matrices for {} queries",
                        at_times.len(),
                        query_times.len()
                    ))));
                }
                let mut samples: Vec<(f64, DMat4)> = Vec::with_capacity(at_times.len());
                for (k, m) in at_times.iter().enumerate() {
                    let m = matrix(m).ok_or_else(|| {
                        self.error(at(&format!("{path}: local_at[{k}] is not 16 numbers")))
                    })?;
                    samples.push((query_times[k], m));
                }
                samples.sort_by(|a, b| a.0.total_cmp(&b.0));
                samples.dedup_by(|a, b| a.0 == b.0);
                Some(Local::Matrix(Sampled::Samples(samples)))
            } else {
                None
            };
            let visibility =
                if let Some(samples) = item.get("visibility_samples").and_then(Json::as_array) {
                    let mut out = Vec::new();
                    for sample in samples {
                        let time = number(&sample[0]).ok_or_else(|| {
                            self.error(at(&format!(
                                "{path}: a visibility sample time is not a number"
                            )))
                        })?;
                        out.push((time, sample[1].as_str() != Some("invisible")));
                    }
                    Some(Sampled::Samples(out))
                } else {
                    item["visibility"]
                        .as_str()
                        .map(|v| Sampled::Constant(v != "invisible"))
                };
            let purpose = item["purpose"].as_str().map(|p| {
                if p == "default" {
                    tokens().geometry
                } else {
                    Token::new(p)
                }
            });
            let mut bindings = Vec::new();
            if let Some(authored) = item.get("material_bindings").and_then(Json::as_object) {
                for (relationship, binding) in authored {
                    let targets: Vec<&str> = binding["targets"]
                        .as_array()
                        .into_iter()
                        .flatten()
                        .filter_map(Json::as_str)
                        .collect();
                    let strong = binding["strength"].as_str() == Some("strongerThanDescendants");
                    if relationship.starts_with("material:binding:collection:") {
                        let (Some(collection), Some(material)) = (targets.first(), targets.get(1))
                        else {
                            warnings.push(Warning {
                                path: path.clone(),
                                message: format!(
                                    "{relationship} needs a collection and a material target"
                                ),
                            });
                            continue;
                        };
                        let material = Path::parse(material)
                            .map_err(|e| self.error(at(&format!("{path}: {relationship}: {e}"))))?;
                        collections.push((path.clone(), (*collection).to_owned(), material));
                        continue;
                    }
                    let purpose = match relationship.as_str() {
                        "material:binding" => Token::empty(),
                        "material:binding:preview" => tokens().preview,
                        "material:binding:full" => tokens().full,
                        other => {
                            warnings.push(Warning {
                                path: path.clone(),
                                message: format!("binding {other:?} is not modelled"),
                            });
                            continue;
                        }
                    };
                    let Some(target) = targets.first() else {
                        continue;
                    };
                    let target = Path::parse(target)
                        .map_err(|e| self.error(at(&format!("{path}: {relationship}: {e}"))))?;
                    bindings.push(Binding {
                        purpose,
                        target,
                        stronger_than_descendants: strong,
                    });
                }
            }
            let mesh = match item.get("mesh") {
                None => None,
                Some(mesh) => Some(self.mesh(mesh, &path, &mut warnings)?),
            };
            prims.push(ScenePrim {
                local,
                reset_xform_stack: item["reset_xform_stack"].as_bool().unwrap_or(false),
                visibility,
                purpose,
                bindings,
                extent: item["mesh"].get("extent").and_then(extent),
                mesh,
                ..ScenePrim::new(path, &file_type, parent)
            });
        }
        // Collection bindings resolve onto the members (each included prim and, expanding
        // prims, its descendants) that do not bind that purpose themselves.
        // The collection is named by the binding's first target, not by the binding's name.
        let by_path: rustc_hash::FxHashMap<&str, &Json> = items
            .iter()
            .filter_map(|item| Some((item["path"].as_str()?, item)))
            .collect();
        for (binder, collection, material) in collections {
            let owner = collection
                .rsplit_once(".collection:")
                .and_then(|(owner, name)| Some(&by_path.get(owner)?["collections"][name]));
            let Some(Json::Object(owner)) = owner else {
                warnings.push(Warning {
                    path: binder,
                    message: format!("collection {collection} is not in the scene"),
                });
                continue;
            };
            let includes: Vec<Path> = owner
                .get("includes")
                .and_then(Json::as_array)
                .into_iter()
                .flatten()
                .filter_map(Json::as_str)
                .filter_map(|p| Path::parse(p).ok())
                .collect();
            for prim in prims.iter_mut() {
                let member = includes.iter().any(|root| prim.path.has_prefix(root));
                if member && !prim.bindings.iter().any(|b| b.purpose.is_empty()) {
                    prim.bindings.push(Binding {
                        purpose: Token::empty(),
                        target: material.clone(),
                        stronger_than_descendants: false,
                    });
                }
            }
        }
        Ok(Scene::new(prims, warnings))
    }

    fn mesh(
        &self,
        mesh: &Json,
        path: &Path,
        warnings: &mut Vec<Warning>,
    ) -> Result<MeshData, LoadError> {
        let ints = |key: &str| -> Result<Arc<[i32]>, LoadError> {
            mesh[key]
                .as_array()
                .ok_or_else(|| self.error(format!("{path}: mesh `{key}` is not a list")))?
                .iter()
                .map(|n| {
                    n.as_i64()
                        .and_then(|n| i32::try_from(n).ok())
                        .ok_or_else(|| {
                            self.error(format!("{path}: mesh `{key}` holds a non-integer"))
                        })
                })
                .collect()
        };
        let counts = ints("face_vertex_counts")?;
        let indices = ints("face_vertex_indices")?;
        let points: Arc<[Vec3]> = mesh["points"]
            .as_array()
            .ok_or_else(|| self.error(format!("{path}: mesh `points` is not a list")))?
            .iter()
            .map(|p| {
                let xyz: Option<Vec<f64>> =
                    p.as_array().map(|c| c.iter().filter_map(number).collect());
                match xyz.as_deref() {
                    Some([x, y, z]) => Ok(Vec3::new(*x as f32, *y as f32, *z as f32)),
                    _ => Err(self.error(format!("{path}: a mesh point is not 3 numbers"))),
                }
            })
            .collect::<Result<_, _>>()?;
        let total: i64 = counts.iter().map(|&c| i64::from(c)).sum();
        if total != indices.len() as i64 {
            warnings.push(Warning {
                path: path.clone(),
                message: format!(
                    "face vertex counts sum to {total}, but there are {} face vertex indices",
                    indices.len()
                ),
            });
        }
        if let Some(bad) = indices
            .iter()
            .find(|&&i| i < 0 || i as usize >= points.len())
        {
            warnings.push(Warning {
                path: path.clone(),
                message: format!(
                    "face vertex index {bad} is out of range for {} points",
                    points.len()
                ),
            });
        }
        Ok(MeshData {
            points,
            face_vertex_counts: counts,
            face_vertex_indices: indices,
            // USD's fallbacks where the scene does not say.
            orientation: mesh["orientation"]
                .as_str()
                .map_or(tokens().right_handed, Token::new),
            subdivision_scheme: mesh["subdivision_scheme"]
                .as_str()
                .map_or(tokens().catmull_clark, Token::new),
            double_sided: mesh["double_sided"].as_bool().unwrap_or(false),
        })
    }
}

/// An `extent` of two points, `[[x, y, z], [x, y, z]]`.
fn extent(json: &Json) -> Option<(DVec3, DVec3)> {
    let corner = |json: &Json| -> Option<DVec3> {
        let xyz: Vec<f64> = json.as_array()?.iter().filter_map(number).collect();
        (xyz.len() == 3).then(|| DVec3::new(xyz[0], xyz[1], xyz[2]))
    };
    Some((corner(&json[0])?, corner(&json[1])?))
}

/// The Hydra prim type of a file type: what Hydra draws or uses; empty for grouping prims.
pub fn hydra_type(file_type: &str) -> Token {
    let t = tokens();
    match file_type {
        "Mesh" => t.mesh,
        "BasisCurves" => t.basis_curves,
        "Points" => t.points,
        "Cube" => t.cube,
        "Sphere" => t.sphere,
        "Cylinder" => t.cylinder,
        "Cone" => t.cone,
        "Capsule" => t.capsule,
        "Camera" => t.camera,
        "Material" => t.material,
        "DistantLight" => t.distant_light,
        "SphereLight" => t.sphere_light,
        "RectLight" => t.rect_light,
        "DiskLight" => t.disk_light,
        "CylinderLight" => t.cylinder_light,
        "DomeLight" => t.dome_light,
        _ => Token::empty(),
    }
}

/// A JSON number, or one of the strings `"nan"`, `"inf"`, `"-inf"`.
fn number(value: &Json) -> Option<f64> {
    match value {
        Json::Number(n) => n.as_f64(),
        Json::String(s) if s == "nan" => Some(f64::NAN),
        Json::String(s) if s == "inf" => Some(f64::INFINITY),
        Json::String(s) if s == "-inf" => Some(f64::NEG_INFINITY),
        _ => None,
    }
}

/// USD's 16 row-major numbers, in glam's order (the same numbers, no transpose).
fn matrix(value: &Json) -> Option<DMat4> {
    let numbers: Vec<f64> = value
        .as_array()?
        .iter()
        .map(number)
        .collect::<Option<_>>()?;
    let array: [f64; 16] = numbers.try_into().ok()?;
    Some(DMat4::from_cols_array(&array))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_text(text: &str) -> Result<Scene, LoadError> {
        parse(text, FilePath::new("test.json"))
    }

    fn message(result: Result<Scene, LoadError>) -> String {
        result.err().map(|e| e.to_string()).unwrap_or_default()
    }

    const HEADER: &str = r#"{"format": "hydra-oracle-scene/1", "prims": ["#;

    #[test]
    fn bad_files_are_typed_errors_naming_the_problem() {
        let truncated = message(parse_text(
            r#"{"format": "hydra-oracle-scene/1", "prims": [{"#,
        ));
        assert!(truncated.starts_with("test.json:1:"), "{truncated}");
        assert!(
            message(parse_text(r#"{"format": "other/2", "prims": []}"#))
                .contains("expected \"hydra-oracle-scene/1\"")
        );
        assert!(
            message(parse_text(r#"{"format": "hydra-oracle-scene/1"}"#))
                .contains("no `prims` list")
        );
        let duplicate = format!(
            r#"{HEADER}{{"path": "/A", "parent_index": -1}}, {{"path": "/A", "parent_index": -1}}]}}"#
        );
        assert!(message(parse_text(&duplicate)).contains("/A appears twice"));
        let forward = format!(
            r#"{HEADER}{{"path": "/A/B", "parent_index": 1}}, {{"path": "/A", "parent_index": -1}}]}}"#
        );
        assert!(message(parse_text(&forward)).contains("does not point back"));
        let wrong_parent = format!(
            r#"{HEADER}{{"path": "/A", "parent_index": -1}}, {{"path": "/B", "parent_index": -1}}, {{"path": "/A/C", "parent_index": 1}}]}}"#
        );
        assert!(message(parse_text(&wrong_parent)).contains("is /B, not its parent"));
        let bad_path = format!(r#"{HEADER}{{"path": "A/B", "parent_index": -1}}]}}"#);
        assert!(message(parse_text(&bad_path)).contains("prims[0]: path \"A/B\""));
        let bad_matrix = format!(
            r#"{HEADER}{{"path": "/A", "parent_index": -1, "xformable": true, "local": [1, 2]}}]}}"#
        );
        assert!(message(parse_text(&bad_matrix)).contains("`local` is not 16 numbers"));
    }

    #[test]
    fn non_finite_numbers_and_inconsistent_meshes_load_with_warnings() {
        let text = format!(
            r#"{HEADER}{{"path": "/M", "type": "Mesh", "parent_index": -1, "xformable": true,
               "local": ["nan",0,0,0, 0,"inf",0,0, 0,0,"-inf",0, 0,0,0,1],
               "mesh": {{"points": [[0,0,0],[1,0,0],[1,1,0]], "face_vertex_counts": [4],
                         "face_vertex_indices": [0, 1, 7]}}}}]}}"#
        );
        let scene = parse_text(&text).expect("loads");
        let local = scene.prims()[0]
            .local
            .as_ref()
            .and_then(|l| l.at(0.0))
            .expect("local");
        assert!(local.x_axis.x.is_nan() && local.y_axis.y == f64::INFINITY);
        let warnings: Vec<&str> = scene.warnings.iter().map(|w| w.message.as_str()).collect();
        assert_eq!(
            warnings,
            [
                "face vertex counts sum to 4, but there are 3 face vertex indices",
                "face vertex index 7 is out of range for 3 points"
            ]
        );
        assert_eq!(scene.warnings[0].path.to_string(), "/M");
    }
}
