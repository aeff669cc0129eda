//! USD files (`.usda`, `.usdc`, `.usdz`, composed by openusd) into the store. openusd opens
//! and composes the stage; everything it computes differently from USD is done here from the
//! raw data instead (measured against USD 26.11): the local transform is kept as the authored
//! xformOps (evaluated by [`crate::xform_ops`], not openusd's `local_to_parent_transform`),
//! time samples stay raw (interpolated by USD's rules on read), visibility is read per prim
//! and inherited by the store, `bindMaterialAs` is read from the relationship's metadata, and
//! collection bindings are resolved per member at load. Each attribute is read once.
//!
//! Composition errors, ops or values that cannot be used, and unsupported features are
//! warnings carrying the prim path; the load goes on past them.

use std::path::Path as FilePath;

use hydra_core::path::Path;
use hydra_core::path_table::PathSet;
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use openusd::sdf::{Path as UsdPath, Value as UsdValue};
use openusd::usd::Stage;

use crate::error::LoadError;
use crate::scene::{Binding, Local, Sampled, Scene, ScenePrim, StoredOp, Warning};
use crate::xform_ops::{OpKind, OpValue, Precision};

mod bounds;
mod crate_layout;
mod depth;
mod geometry;
mod network;
mod params;
mod source;
mod values;

use source::{LayerSource, PrimRef, Source, StageSource};

/// The deepest prim nesting a USD file may have. openusd's text parser and composition
/// recurse once per level (about 4 KiB of stack per level in a debug build) and it keeps each
/// path as its full text; reading runs on a thread with a 256 MiB stack, enough for this depth
/// with room to spare (a 20,000-deep chain reads in about 20 s and 2.9 GB), and a deeper root
/// layer, text or binary, is refused before openusd reads it (a `.usda` by its braces, a
/// `.usdc` by its path table, a `.usdz` by its root layer). Layers it
/// references are not measured.
pub const MAX_DEPTH: usize = 20_000;

/// Stack of the thread that reads a USD file (reserved, touched only as deep as needed).
const READER_STACK: usize = 256 << 20;

/// Opens and reads the USD file at `file`, on a reader thread with a deep stack.
pub fn read(file: &FilePath) -> Result<Scene, LoadError> {
    let metadata = std::fs::metadata(file).map_err(|source| LoadError::Io {
        file: file.to_owned(),
        source,
    })?;
    let extension = file
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or_default();
    // The root layer's bytes, read once: measured here, then parsed on the reader thread.
    let mut root = None;
    if metadata.is_file() && matches!(extension, "usda" | "usdc" | "usdz" | "usd") {
        let bytes = std::fs::read(file).map_err(|source| LoadError::Io {
            file: file.to_owned(),
            source,
        })?;
        let layer = match extension {
            "usdz" => depth::first_in_package(&bytes).map_or(&bytes[..], |(_, inner)| inner),
            _ => &bytes[..],
        };
        bounds::check(layer).map_err(|message| LoadError::Usd {
            file: file.to_owned(),
            message,
        })?;
        if let Some(depth) = depth::depth_of(extension, &bytes)
            && depth > MAX_DEPTH
        {
            return Err(LoadError::TooDeep {
                file: file.to_owned(),
                depth,
                limit: MAX_DEPTH,
            });
        }
        root = Some(bytes);
    }
    let owned = file.to_owned();
    let extension = extension.to_owned();
    let reader = std::thread::Builder::new()
        .name(READER_THREAD.into())
        .stack_size(READER_STACK)
        .spawn(move || {
            read_on_this_thread(&owned, root.and_then(|b| arc_free_layer(&extension, b)))
        })
        .map_err(|source| LoadError::Io {
            file: file.to_owned(),
            source,
        })?;
    reader.join().unwrap_or_else(|payload| {
        Err(LoadError::Usd {
            file: file.to_owned(),
            message: format!(
                "the USD reader failed: openusd panicked: {}",
                panic_text(&*payload)
            ),
        })
    })
}

/// The name of the thread a USD file is read on. openusd runs on it alone, so a panic of
/// openusd's own on a malformed file ends that thread and the load returns
/// [`LoadError::Usd`] with the panic's message.
const READER_THREAD: &str = "usd-reader";

/// Keeps panics on the USD reader's thread out of the panic hook, which would otherwise print
/// each as it happens (the load reports it as [`LoadError::Usd`] with the panic's message);
/// every other panic goes to the hook installed before. For a program that reports load
/// errors itself (`hydra-emu` calls it first thing, and so does the fuzz target, in front of
/// libFuzzer's hook that aborts on any panic). It replaces the process's panic hook: call it
/// once, from `main`.
pub fn quiet_reader_panics() {
    let earlier = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().name() != Some(READER_THREAD) {
            earlier(info);
        }
    }));
}

/// A panic's message, when it is text (`panic!` with a literal or a format).
fn panic_text(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("no message")
}

/// Reads `file` from `layer` when its root layer composes nothing, else through a stage.
fn read_on_this_thread(file: &FilePath, layer: Option<LayerSource>) -> Result<Scene, LoadError> {
    let usd_error = |message: String| LoadError::Usd {
        file: file.to_owned(),
        message,
    };
    let source: Box<dyn Source> = match layer {
        Some(layer) => Box::new(layer),
        None => {
            let text = file.to_string_lossy().into_owned();
            let stage = Stage::open(&text).map_err(|error| usd_error(format!("{error:#}")))?;
            Box::new(StageSource::new(stage))
        }
    };
    extract(source.as_ref()).map_err(usd_error)
}

/// A file's single layer (its `bytes`, of format `extension`), read directly, when it
/// composes with nothing (see [`source`]); `None` sends the file through openusd's stage,
/// which also reports the errors of a file that does not read.
fn arc_free_layer(extension: &str, bytes: Vec<u8>) -> Option<LayerSource> {
    let data: Box<dyn openusd::sdf::AbstractData> = match extension {
        "usda" => Box::new(openusd::usda::parse(std::str::from_utf8(&bytes).ok()?).ok()?),
        "usdc" => Box::new(openusd::usdc::CrateData::open(std::io::Cursor::new(bytes), true).ok()?),
        "usdz" => openusd::usdz::Archive::from_reader(std::io::Cursor::new(bytes))
            .ok()?
            .read_first_layer()
            .ok()?,
        _ => return None,
    };
    LayerSource::arc_free(data)
}

/// Reads every prim of the default traversal into the store.
fn extract(source: &dyn Source) -> Result<Scene, String> {
    let mut warnings: Vec<Warning> = Vec::new();
    let paths = source.traverse()?;
    let mut prims: Vec<ScenePrim> = Vec::with_capacity(paths.len());
    // (binding prim, collection prim, collection name, material) per collection binding.
    let mut collections: Vec<(Path, UsdPath, String, Path)> = Vec::new();
    // The USD path of each prim of `prims`, for membership queries.
    let mut usd_paths: Vec<UsdPath> = Vec::with_capacity(paths.len());
    // The traversal is pre-order: the prims on the way down from the root to the current one,
    // as (length of their path text, store index), each a prefix of `previous`, so that a
    // prim's path is its parent's plus one name (parsing each full path would cost its depth
    // in name lookups).
    let mut way_down: Vec<(usize, usize)> = Vec::new();
    let mut seen = PathSet::default();
    let mut previous = String::new();
    for usd_path in paths {
        let text = usd_path.to_string();
        while way_down.last().is_some_and(|&(len, _)| {
            !(text.len() > len
                && text.as_bytes()[..len] == previous.as_bytes()[..len]
                && text.as_bytes()[len] == b'/')
        }) {
            way_down.pop();
        }
        let from_parent = way_down.last().and_then(|&(len, i)| {
            let name = &text[len + 1..];
            let child = (!name.contains('/'))
                .then(|| prims[i].path.append_child(Token::new(name)).ok())??;
            Some((child, i))
        });
        // Without a parent in the store, the prim is a child of the pseudo-root (or its
        // parent was left out, and so is it: its path does not parse either).
        let found = from_parent
            .map(|(path, parent)| (path, Some(parent)))
            .or_else(|| Some((Path::parse(&text).ok()?, None)));
        let Some((path, parent)) = found else {
            warnings.push(Warning {
                path: Path::root(),
                message: format!("prim path {text:?} is not modelled (only prim paths are)"),
            });
            continue;
        };
        if !seen.insert(path.clone()) {
            // USD's parser refuses such a layer ("Duplicate prim"); openusd lists the prim
            // twice.
            return Err(format!("prim {path} is defined twice"));
        }
        way_down.push((text.len(), prims.len()));
        previous.clone_from(&text);
        let prim = PrimRef::new(source, usd_path.clone());
        let file_type = prim.type_name();
        let mut warn = |message: String| {
            warnings.push(Warning {
                path: path.clone(),
                message,
            })
        };
        let (local, reset) = local_of(&prim, &file_type, &mut warn);
        let visibility =
            token_attribute(&prim, "visibility", &mut warn).map(|sampled| match sampled {
                Sampled::Constant(t) => Sampled::Constant(t != "invisible"),
                Sampled::Samples(s) => {
                    Sampled::Samples(s.into_iter().map(|(t, v)| (t, v != "invisible")).collect())
                }
            });
        let purpose = token_attribute(&prim, "purpose", &mut warn)
            .and_then(|p| p.at(0.0))
            .map(|p| {
                if p == "default" {
                    tokens().geometry
                } else {
                    Token::new(&p)
                }
            });
        let mut bindings = Vec::new();
        for (name, purpose) in [
            ("material:binding", Token::empty()),
            ("material:binding:preview", tokens().preview),
            ("material:binding:full", tokens().full),
        ] {
            let Some(target) = prim.targets(name).into_iter().next() else {
                continue;
            };
            let Ok(target) = Path::parse(&target.to_string()) else {
                warn(format!("{name} targets {target}, not a prim"));
                continue;
            };
            let strength = prim.metadata(name, "bindMaterialAs");
            let strong =
                strength.as_ref().and_then(values::text) == Some("strongerThanDescendants");
            bindings.push(Binding {
                purpose,
                target,
                stronger_than_descendants: strong,
            });
        }
        for name in prim.properties() {
            let Some(binding) = name.strip_prefix("material:binding:collection:") else {
                continue;
            };
            // Targets: the collection (`</Prim.collection:name>`), then the material.
            let targets = prim.targets(name);
            let collection = targets.first().and_then(|c| {
                let text = c.to_string();
                let (owner, name) = text.rsplit_once(".collection:")?;
                Some((UsdPath::new(owner).ok()?, name.to_owned()))
            });
            match (
                collection,
                targets.get(1).map(|t| Path::parse(&t.to_string())),
            ) {
                (Some((owner, name)), Some(Ok(material))) => {
                    collections.push((path.clone(), owner, name, material))
                }
                _ => warn(format!(
                    "collection binding {binding} needs a collection and a material"
                )),
            }
        }
        let mesh = (file_type == "Mesh")
            .then(|| geometry::mesh_of(&prim, &mut warn))
            .flatten();
        let primvars = if geometry::is_gprim(&file_type) {
            geometry::primvars_of(&prim, &mut warn)
        } else {
            Vec::new()
        };
        if let Some(mesh) = &mesh {
            geometry::check_primvars(mesh, &primvars, &mut warn);
        }
        let params = params::params_of(&prim, &file_type, &mut warn);
        let network = (file_type == "Material")
            .then(|| network::network_of(source, &usd_path, &mut warn))
            .flatten();
        usd_paths.push(usd_path);
        prims.push(ScenePrim {
            local,
            reset_xform_stack: reset,
            visibility,
            purpose,
            bindings,
            extent: geometry::extent_of(&prim),
            mesh,
            primvars,
            params,
            network,
            ..ScenePrim::new(path, &file_type, parent)
        });
    }
    // Collection bindings: a member that binds no all-purpose material itself takes the
    // collection's.
    for (binder, owner, name, material) in collections {
        let members = match source.members(&owner, &name, &usd_paths) {
            Ok(members) => members,
            Err(reason) => {
                warnings.push(Warning {
                    path: binder,
                    message: format!("collection {name} cannot be resolved: {reason}"),
                });
                continue;
            }
        };
        for (prim, member) in prims.iter_mut().zip(members) {
            if member && !prim.bindings.iter().any(|b| b.purpose.is_empty()) {
                prim.bindings.push(Binding {
                    purpose: Token::empty(),
                    target: material.clone(),
                    stronger_than_descendants: false,
                });
            }
        }
    }
    // Opening is lazy: arcs are composed as the traversal reaches them, so their errors are
    // known only now. They go first, as the load met them before the prims' own warnings.
    warnings.splice(0..0, source.composition_warnings());
    for prim in &prims {
        if let Some(local) = &prim.local {
            for message in local.warnings(0.0) {
                warnings.push(Warning {
                    path: prim.path.clone(),
                    message,
                });
            }
        }
    }
    Ok(Scene::new(prims, warnings))
}

fn token_attribute(
    prim: &PrimRef,
    name: &str,
    warn: &mut impl FnMut(String),
) -> Option<Sampled<String>> {
    let samples = prim.time_samples(name);
    if !samples.is_empty() {
        let mut out = Vec::new();
        for (time, value) in &samples {
            match values::text(value) {
                Some(t) => out.push((*time, t.to_owned())),
                None => warn(format!("{name} sample at {time} is not a token")),
            }
        }
        return Some(Sampled::Samples(out));
    }
    let default = prim.default(name)?;
    values::text(&default).map(|t| Sampled::Constant(t.to_owned()))
}

/// The ops of `xformOpOrder`, and `!resetXformStack!`.
fn local_of(
    prim: &PrimRef,
    file_type: &str,
    warn: &mut impl FnMut(String),
) -> (Option<Local>, bool) {
    let order: Vec<String> = match prim.default("xformOpOrder") {
        Some(UsdValue::TokenVec(tokens)) => tokens.iter().map(|t| t.to_string()).collect(),
        Some(UsdValue::StringVec(strings)) => strings,
        _ => Vec::new(),
    };
    let reset = order.iter().any(|op| op == "!resetXformStack!");
    let mut ops = Vec::new();
    for entry in order.iter().filter(|op| *op != "!resetXformStack!") {
        let inverse = entry.starts_with("!invert!");
        let attribute = entry.trim_start_matches("!invert!").to_owned();
        let Some(kind) = attribute
            .strip_prefix("xformOp:")
            .and_then(|rest| OpKind::parse(rest.split(':').next().unwrap_or("")))
        else {
            warn(format!(
                "xformOpOrder entry {entry:?} is not an op: skipped"
            ));
            continue;
        };
        let type_name = prim.value_type(&attribute);
        let precision = if type_name.contains('h') {
            Precision::Half
        } else if type_name.contains('f') {
            Precision::Float
        } else {
            Precision::Double
        };
        let samples = prim.time_samples(&attribute);
        let value = if samples.is_empty() {
            match prim
                .default(&attribute)
                .as_ref()
                .and_then(|v| op_value(kind, v))
            {
                Some(value) => Sampled::Constant(value),
                None => {
                    warn(format!("{attribute} has no usable value: skipped"));
                    continue;
                }
            }
        } else {
            let converted: Vec<(f64, OpValue)> = samples
                .iter()
                .filter_map(|(t, v)| op_value(kind, v).map(|v| (*t, v)))
                .collect();
            if converted.len() != samples.len() {
                warn(format!(
                    "{attribute}: some time samples have no usable value"
                ));
            }
            Sampled::Samples(converted)
        };
        ops.push(StoredOp {
            attribute: attribute.into(),
            kind,
            inverse,
            precision,
            value,
        });
    }
    let local = (!order.is_empty() || is_xformable(file_type)).then_some(Local::Ops(ops));
    (local, reset)
}

fn is_xformable(file_type: &str) -> bool {
    const XFORMABLE: [&str; 16] = [
        "Xform",
        "Mesh",
        "Camera",
        "Cube",
        "Sphere",
        "Cylinder",
        "Cone",
        "Capsule",
        "Points",
        "BasisCurves",
        "DistantLight",
        "SphereLight",
        "RectLight",
        "DiskLight",
        "CylinderLight",
        "DomeLight",
    ];
    XFORMABLE.contains(&file_type)
}

/// An op's value widened to double; integers (openusd stores integer literals of a float
/// attribute as `Int64`) are converted to the op's value.
fn op_value(kind: OpKind, value: &UsdValue) -> Option<OpValue> {
    let scalar = |v: &UsdValue| -> Option<f64> {
        Some(match v {
            UsdValue::Double(x) => *x,
            UsdValue::Float(x) => f64::from(*x),
            UsdValue::Half(x) => f64::from(x.to_f32()),
            UsdValue::Int(x) => f64::from(*x),
            UsdValue::Int64(x) => *x as f64,
            _ => return None,
        })
    };
    Some(match (kind, value) {
        (OpKind::Transform, UsdValue::Matrix4d(m)) => OpValue::Matrix(m.0),
        (OpKind::Orient, UsdValue::Quatd(q)) => OpValue::Quat(q.w, [q.x, q.y, q.z]),
        (OpKind::Orient, UsdValue::Quatf(q)) => OpValue::Quat(
            f64::from(q.w),
            [f64::from(q.x), f64::from(q.y), f64::from(q.z)],
        ),
        (OpKind::Orient, UsdValue::Quath(q)) => OpValue::Quat(
            f64::from(q.w.to_f32()),
            [
                f64::from(q.x.to_f32()),
                f64::from(q.y.to_f32()),
                f64::from(q.z.to_f32()),
            ],
        ),
        (_, UsdValue::Vec3d(v)) => OpValue::Vec3([v.x, v.y, v.z]),
        (_, UsdValue::Vec3f(v)) => OpValue::Vec3([f64::from(v.x), f64::from(v.y), f64::from(v.z)]),
        (_, UsdValue::Vec3h(v)) => OpValue::Vec3([
            f64::from(v.x.to_f32()),
            f64::from(v.y.to_f32()),
            f64::from(v.z.to_f32()),
        ]),
        (OpKind::RotateX | OpKind::RotateY | OpKind::RotateZ, v) => OpValue::Scalar(scalar(v)?),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
        let file =
            std::env::temp_dir().join(format!("hydra-scene-io-{}-{name}", std::process::id()));
        std::fs::write(&file, text).expect("temp file");
        file
    }

    #[test]
    fn a_hierarchy_too_deep_to_parse_is_refused_before_parsing() {
        let depth = MAX_DEPTH + 1;
        let mut text = String::from("#usda 1.0\n");
        for level in 0..depth {
            text.push_str(&format!("def Xform \"P{level}\" {{\n"));
        }
        text.push_str(&"}\n".repeat(depth));
        let file = temp_file("deep.usda", &text);
        let error = read(&file).err().map(|e| e.to_string());
        std::fs::remove_file(&file).ok();
        assert!(
            error
                .as_deref()
                .is_some_and(|m| m.contains("20001 levels deep")),
            "{error:?}"
        );
    }

    #[test]
    fn a_binary_file_too_deep_to_read_is_refused_before_reading() {
        let file =
            std::env::temp_dir().join(format!("hydra-scene-io-{}-deep.usdc", std::process::id()));
        std::fs::write(&file, depth::deep_crate(100_000)).expect("temp file");
        let error = read(&file).err().map(|e| e.to_string());
        std::fs::remove_file(&file).ok();
        assert!(
            error
                .as_deref()
                .is_some_and(|m| m.contains("deep.usdc") && m.contains("100000 levels deep")),
            "{error:?}"
        );
    }

    #[test]
    fn a_malformed_file_is_a_typed_error_naming_it() {
        let file = temp_file(
            "broken.usda",
            "#usda 1.0\ndef Xform \"A\" {\n float x = (1,\n",
        );
        let error = read(&file).err().map(|e| e.to_string());
        std::fs::remove_file(&file).ok();
        assert!(
            error.as_deref().is_some_and(|m| m.contains("broken.usda")),
            "{error:?}"
        );
    }

    #[test]
    fn composition_and_ops_come_through_a_reference() {
        let dir = std::env::temp_dir().join(format!("hydra-scene-io-ref-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        std::fs::write(
            dir.join("asset.usda"),
            "#usda 1.0\n(defaultPrim = \"Asset\")\ndef Xform \"Asset\" {\n double3 xformOp:translate = (1, 2, 3)\n uniform token[] xformOpOrder = [\"xformOp:translate\"]\n def Mesh \"Body\" {\n point3f[] points = [(0,0,0), (1,0,0), (0,1,0)]\n int[] faceVertexCounts = [3]\n int[] faceVertexIndices = [0, 1, 2]\n }\n}\n",
        )
        .expect("asset");
        let shot = dir.join("shot.usda");
        std::fs::write(
            &shot,
            "#usda 1.0\ndef Xform \"World\" {\n double3 xformOp:translate = (10, 0, 0)\n uniform token[] xformOpOrder = [\"xformOp:translate\"]\n def \"Chair\" (references = @./asset.usda@) {\n }\n}\n",
        )
        .expect("shot");
        let scene = read(&shot);
        std::fs::remove_dir_all(&dir).ok();
        let scene = scene.expect("the shot loads");
        let body = scene
            .index_of(&Path::parse("/World/Chair/Body").expect("path"))
            .expect("the referenced mesh is composed in");
        assert_eq!(scene.prims()[body].file_type, "Mesh");
        let world = scene.world(body, 0.0).expect("a world matrix");
        assert_eq!(world.w_axis.truncate(), glam::DVec3::new(11.0, 2.0, 3.0));
        assert_eq!(
            scene.prims()[body]
                .mesh
                .as_ref()
                .map(|m| m.face_vertex_indices.len()),
            Some(3)
        );
    }

    #[test]
    fn a_collection_binding_names_its_collection_by_target() {
        // The binding's name (`b`) is not the collection's (`/Sets.collection:chairs`).
        let file = temp_file(
            "collection.usda",
            "#usda 1.0\ndef \"Sets\" (prepend apiSchemas = [\"CollectionAPI:chairs\"]) {\n rel collection:chairs:includes = [</World/Chair>]\n}\ndef Material \"Wood\" {\n}\ndef Xform \"World\" (prepend apiSchemas = [\"MaterialBindingAPI\"]) {\n rel material:binding:collection:b = [</Sets.collection:chairs>, </Wood>]\n def Xform \"Chair\" {\n }\n def Xform \"Table\" {\n }\n}\n",
        );
        let scene = read(&file);
        std::fs::remove_file(&file).ok();
        let scene = scene.expect("loads");
        let bound = |path: &str| {
            let index = scene
                .index_of(&Path::parse(path).expect("path"))
                .expect("prim");
            scene.bound_material(index, Token::empty())
        };
        assert_eq!(
            bound("/World/Chair"),
            Some(Path::parse("/Wood").expect("path"))
        );
        assert_eq!(bound("/World/Table"), None);
    }

    #[test]
    fn unsupported_features_and_bad_values_are_warnings_naming_the_prim() {
        let dir = std::env::temp_dir().join(format!("hydra-scene-io-warn-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let file = dir.join("warn.usda");
        std::fs::write(
            &file,
            "#usda 1.0\ndef Material \"Mx\" (references = @./looks.mtlx@) {\n}\ndef Material \"M\" {\n token outputs:surface.connect = </M/S.outputs:surface>\n def Shader \"S\" {\n token outputs:surface\n }\n}\ndef Mesh \"Bad\" {\n point3f[] points = [(0,0,0), (1,0,0), (0,1,0)]\n int[] faceVertexCounts = [3]\n int[] faceVertexIndices = [0, 1, 7]\n color3f[] primvars:displayColor = [(1,0,0), (0,1,0)] (interpolation = \"vertex\")\n float[] primvars:w = [1, 2] (interpolation = \"uniform\")\n int[] primvars:w:indices = [5]\n}\n",
        )
        .expect("scene");
        let scene = read(&file);
        std::fs::remove_dir_all(&dir).ok();
        let scene = scene.expect("a load goes on past warnings");
        let warned = |path: &str, needle: &str| {
            scene.warnings.iter().any(|w| {
                (path.is_empty() || w.path.to_string() == path) && w.message.contains(needle)
            })
        };
        assert!(warned("/Mx", "looks.mtlx"), "{:?}", scene.warnings);
        assert!(warned("/M", "has no info:id"), "{:?}", scene.warnings);
        assert!(
            warned("/Bad", "index 7 is out of range"),
            "{:?}",
            scene.warnings
        );
        assert!(
            warned("/Bad", "displayColor has 2 vertex values, the mesh needs 3"),
            "{:?}",
            scene.warnings
        );
        assert!(
            warned("/Bad", "primvar w: index 5 is out of range"),
            "{:?}",
            scene.warnings
        );
        let bad = scene
            .index_of(&Path::parse("/Bad").expect("path"))
            .expect("kept");
        assert_eq!(
            scene.prims()[bad].primvars.len(),
            2,
            "values are kept as authored"
        );
    }

    #[test]
    fn an_arc_free_layer_reads_the_same_directly_as_through_the_stage() {
        let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
        let mut compared = 0;
        for file in [
            "oracle/a_chain1000.usda",
            "oracle/c_extreme.usda",
            "oracle/d_timesampled.usda",
            "oracle/e_shading_vis_purpose.usda",
            "scenes/shading.usda",
            "scenes/shading.usdc",
            "scenes/shading.usdz",
            "scenes/composition/root.usda",
        ] {
            let file = data.join(file);
            let stage = Stage::open(file.to_str().expect("utf-8")).expect("opens");
            let through_stage = extract(&StageSource::new(stage)).expect("extracts");
            let extension = file
                .extension()
                .and_then(|e| e.to_str())
                .unwrap_or_default();
            let bytes = std::fs::read(&file).expect("the scene file");
            match arc_free_layer(extension, bytes) {
                Some(layer) => {
                    let direct = extract(&layer).expect("extracts");
                    assert_eq!(direct.prims().len(), through_stage.prims().len());
                    // Compared as text: NaN values are equal there.
                    for (a, b) in direct.prims().iter().zip(through_stage.prims()) {
                        assert_eq!(format!("{a:?}"), format!("{b:?}"), "{}", file.display());
                    }
                    assert_eq!(
                        direct.warnings,
                        through_stage.warnings,
                        "{}",
                        file.display()
                    );
                    compared += 1;
                }
                None => assert!(
                    file.ends_with("root.usda"),
                    "{} composes nothing, so it reads directly",
                    file.display()
                ),
            }
        }
        assert_eq!(compared, 7);
    }
}
