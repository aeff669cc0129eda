//! Scenario files (`hydra-emu-scenario/1`): a scene plus a list of edits, legacy or native, for
//! `hydra-emu replay` and for porters' snapshot tests. JSON:
//!
//! ```text
//! {
//!   "format": "hydra-emu-scenario/1",
//!   "legacy": [                       // prims a scripted legacy delegate serves
//!     {"id": "/World/Mesh", "class": "rprim", "type": "mesh",
//!      "translate": [0, 0, 0], "visible": true, "material": "/Looks/Red",
//!      "points": [[0,0,0], [1,0,0], [1,1,0]], "face_vertex_counts": [3],
//!      "face_vertex_indices": [0, 1, 2]}
//!   ],
//!   "native": [                       // prims of a native retained scene index
//!     {"path": "/Procedural/Ball", "type": "sphere", "translate": [3, 0, 0]}
//!   ],
//!   "edits": [                        // applied in order, each followed by a sync
//!     {"legacy": "edit", "id": "/World/Mesh", "translate": [1, 0, 0], "bits": ["DirtyTransform"]},
//!     {"legacy": "insert", "prim": {...}}, {"legacy": "remove", "id": "/World/Mesh"},
//!     {"native": "add", "prim": {...}}, {"native": "remove", "path": "/Procedural/Ball"},
//!     {"native": "rename", "from": "/Procedural/Ball", "to": "/Procedural/Pill"},
//!     {"native": "dirty", "path": "/Procedural/Ball", "locators": ["xform"]}
//!   ]
//! }
//! ```
//!
//! Every field of a prim but its id (path) and type is optional. `class` is `rprim`, `sprim` or
//! `bprim` (default `rprim`). A legacy edit sets the fields it lists, then marks the bits it
//! lists (Hydra's names); the delegate does not guess what changed.

use std::path::Path as FilePath;

use glam::Vec3;
use hydra_core::legacy::PrimClass;
use hydra_core::path::Path;
use hydra_core::sync::Arc;
use hydra_core::token::Token;
use serde_json::Value as Json;

use crate::error::LoadError;

/// The format this module reads.
pub const FORMAT: &str = "hydra-emu-scenario/1";

/// A prim of the scenario's legacy delegate.
#[derive(Clone, Debug, PartialEq)]
pub struct LegacyPrim {
    /// Its id.
    pub id: Path,
    /// Its class.
    pub class: PrimClass,
    /// Its type.
    pub ty: Token,
    /// Its fields.
    pub fields: Fields,
}

/// The values a scripted prim serves; an edit sets some of them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fields {
    /// World translation.
    pub translate: Option<[f64; 3]>,
    /// Visibility.
    pub visible: Option<bool>,
    /// Bound material.
    pub material: Option<Path>,
    /// Points.
    pub points: Option<Arc<[Vec3]>>,
    /// Vertices per face.
    pub face_vertex_counts: Option<Arc<[i32]>>,
    /// Point index per face vertex.
    pub face_vertex_indices: Option<Arc<[i32]>>,
}

impl Fields {
    /// Takes the fields `other` sets.
    pub fn apply(&mut self, other: &Fields) {
        macro_rules! take {
            ($($field:ident),*) => { $( if other.$field.is_some() { self.$field = other.$field.clone(); } )* };
        }
        take!(
            translate,
            visible,
            material,
            points,
            face_vertex_counts,
            face_vertex_indices
        );
    }
}

/// A native prim.
#[derive(Clone, Debug, PartialEq)]
pub struct NativePrim {
    /// Its path.
    pub path: Path,
    /// Its type.
    pub ty: Token,
    /// Its translation.
    pub translate: Option<[f64; 3]>,
}

/// One edit.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// Set fields of a legacy prim, then mark bits.
    LegacyEdit {
        /// The prim.
        id: Path,
        /// The fields to set.
        fields: Fields,
        /// Bit names to mark.
        bits: Vec<String>,
    },
    /// Insert a legacy prim.
    LegacyInsert(LegacyPrim),
    /// Remove a legacy prim.
    LegacyRemove(Path),
    /// Add (or resync) a native prim.
    NativeAdd(NativePrim),
    /// Remove a native subtree.
    NativeRemove(Path),
    /// Rename a native subtree.
    NativeRename {
        /// From.
        from: Path,
        /// To.
        to: Path,
    },
    /// Dirty native locators.
    NativeDirty {
        /// The prim.
        path: Path,
        /// The locators.
        locators: Vec<String>,
    },
}

/// A parsed scenario.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scenario {
    /// The legacy delegate's prims.
    pub legacy: Vec<LegacyPrim>,
    /// The native prims.
    pub native: Vec<NativePrim>,
    /// The edits, in order.
    pub edits: Vec<Edit>,
}

/// Loads a scenario file.
pub fn load(file: &FilePath) -> Result<Scenario, LoadError> {
    let text = std::fs::read_to_string(file).map_err(|source| LoadError::Io {
        file: file.to_owned(),
        source,
    })?;
    parse(&text, file)
}

/// Parses a scenario; `file` names it in errors.
pub fn parse(text: &str, file: &FilePath) -> Result<Scenario, LoadError> {
    let json: Json = serde_json::from_str(text).map_err(|error| LoadError::json(file, &error))?;
    let fail = |reason: String| LoadError::Format {
        file: file.to_owned(),
        reason,
    };
    if json["format"].as_str() != Some(FORMAT) {
        return Err(fail(format!(
            "format is {:?}, expected {FORMAT:?}",
            json["format"].as_str()
        )));
    }
    let list = |key: &str| json[key].as_array().cloned().unwrap_or_default();
    let legacy = list("legacy")
        .iter()
        .enumerate()
        .map(|(i, p)| legacy_prim(p).map_err(|e| fail(format!("legacy[{i}]: {e}"))))
        .collect::<Result<_, _>>()?;
    let native = list("native")
        .iter()
        .enumerate()
        .map(|(i, p)| native_prim(p).map_err(|e| fail(format!("native[{i}]: {e}"))))
        .collect::<Result<_, _>>()?;
    let edits = list("edits")
        .iter()
        .enumerate()
        .map(|(i, e)| edit(e).map_err(|e| fail(format!("edits[{i}]: {e}"))))
        .collect::<Result<_, _>>()?;
    Ok(Scenario {
        legacy,
        native,
        edits,
    })
}

fn path(value: &Json, key: &str) -> Result<Path, String> {
    let text = value[key]
        .as_str()
        .ok_or_else(|| format!("no `{key}` string"))?;
    Path::parse(text).map_err(|error| format!("`{key}` {text:?}: {error}"))
}

fn vec3(value: &Json) -> Option<[f64; 3]> {
    match value.as_array()?.as_slice() {
        [x, y, z] => Some([x.as_f64()?, y.as_f64()?, z.as_f64()?]),
        _ => None,
    }
}

fn ints(value: &Json, key: &str) -> Result<Option<Arc<[i32]>>, String> {
    let Some(list) = value.get(key) else {
        return Ok(None);
    };
    list.as_array()
        .ok_or_else(|| format!("`{key}` is not a list"))?
        .iter()
        .map(|n| {
            n.as_i64()
                .and_then(|n| i32::try_from(n).ok())
                .ok_or_else(|| format!("`{key}` holds a non-integer"))
        })
        .collect::<Result<Arc<[i32]>, _>>()
        .map(Some)
}

fn fields(value: &Json) -> Result<Fields, String> {
    let translate = match value.get("translate") {
        Some(t) => Some(vec3(t).ok_or("`translate` is not 3 numbers")?),
        None => None,
    };
    let material = match value.get("material") {
        Some(_) => Some(path(value, "material")?),
        None => None,
    };
    let points = match value.get("points") {
        Some(list) => Some(
            list.as_array()
                .ok_or("`points` is not a list")?
                .iter()
                .map(|p| {
                    vec3(p)
                        .map(|[x, y, z]| Vec3::new(x as f32, y as f32, z as f32))
                        .ok_or_else(|| "a point is not 3 numbers".to_owned())
                })
                .collect::<Result<Arc<[Vec3]>, _>>()?,
        ),
        None => None,
    };
    Ok(Fields {
        translate,
        visible: value.get("visible").map(|v| v.as_bool().unwrap_or(true)),
        material,
        points,
        face_vertex_counts: ints(value, "face_vertex_counts")?,
        face_vertex_indices: ints(value, "face_vertex_indices")?,
    })
}

fn legacy_prim(value: &Json) -> Result<LegacyPrim, String> {
    let class = match value["class"].as_str().unwrap_or("rprim") {
        "rprim" => PrimClass::Rprim,
        "sprim" => PrimClass::Sprim,
        "bprim" => PrimClass::Bprim,
        other => return Err(format!("class {other:?} is not rprim, sprim or bprim")),
    };
    Ok(LegacyPrim {
        id: path(value, "id")?,
        class,
        ty: Token::new(value["type"].as_str().ok_or("no `type` string")?),
        fields: fields(value)?,
    })
}

fn native_prim(value: &Json) -> Result<NativePrim, String> {
    let translate = match value.get("translate") {
        Some(t) => Some(vec3(t).ok_or("`translate` is not 3 numbers")?),
        None => None,
    };
    Ok(NativePrim {
        path: path(value, "path")?,
        ty: Token::new(value["type"].as_str().unwrap_or("")),
        translate,
    })
}

fn edit(value: &Json) -> Result<Edit, String> {
    let strings = |key: &str| -> Vec<String> {
        value[key]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|s| s.as_str().map(str::to_owned))
            .collect()
    };
    match (value["legacy"].as_str(), value["native"].as_str()) {
        (Some("edit"), None) => Ok(Edit::LegacyEdit {
            id: path(value, "id")?,
            fields: fields(value)?,
            bits: strings("bits"),
        }),
        (Some("insert"), None) => Ok(Edit::LegacyInsert(legacy_prim(&value["prim"])?)),
        (Some("remove"), None) => Ok(Edit::LegacyRemove(path(value, "id")?)),
        (None, Some("add")) => Ok(Edit::NativeAdd(native_prim(&value["prim"])?)),
        (None, Some("remove")) => Ok(Edit::NativeRemove(path(value, "path")?)),
        (None, Some("rename")) => Ok(Edit::NativeRename {
            from: path(value, "from")?,
            to: path(value, "to")?,
        }),
        (None, Some("dirty")) => Ok(Edit::NativeDirty {
            path: path(value, "path")?,
            locators: strings("locators"),
        }),
        _ => Err(format!(
            "not an edit: give \"legacy\": edit | insert | remove, or \"native\": add | remove | rename | dirty ({value})"
        )),
    }
}
