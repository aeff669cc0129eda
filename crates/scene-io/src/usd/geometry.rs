//! Geometry: a mesh's points, topology, orientation, subdivision scheme and sidedness, any
//! boundable's `extent`, and every gprim's primvars (the `primvars:` namespace with its
//! `interpolation` metadata and `:indices`, and a point-based prim's `normals`). Time-sampled
//! geometry is not modelled: its earliest sample is used, with a warning.

use glam::{DVec3, Vec3};
use hydra_core::sync::Arc;
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use openusd::sdf::Value as UsdValue;

use super::source::PrimRef;
use super::values::{convert, text};
use crate::scene::{MeshData, StoredPrimvar};

/// The value of attribute `name`: its default, else (with a warning) its earliest time sample.
fn value_of(prim: &PrimRef, name: &str, warn: &mut impl FnMut(String)) -> Option<UsdValue> {
    if let Some((time, first)) = prim.time_samples(name).into_iter().next() {
        warn(format!(
            "{name} is time-sampled; animated geometry is not modelled: the sample at {time} is used"
        ));
        return Some(first);
    }
    prim.default(name)
}

fn token_or(prim: &PrimRef, name: &str, fallback: Token) -> Token {
    prim.default(name)
        .and_then(|v| text(&v).map(Token::new))
        .unwrap_or(fallback)
}

/// A mesh's data, or `None` (with a warning) if it has no points.
pub(super) fn mesh_of(prim: &PrimRef, warn: &mut impl FnMut(String)) -> Option<MeshData> {
    let t = tokens();
    let mut ints = |name: &str| -> Arc<[i32]> {
        match value_of(prim, name, warn) {
            Some(UsdValue::IntVec(v)) => Arc::from(v),
            _ => Arc::from(Vec::new()),
        }
    };
    let counts = ints("faceVertexCounts");
    let indices = ints("faceVertexIndices");
    let points: Arc<[Vec3]> = match value_of(prim, "points", warn) {
        Some(UsdValue::Vec3fVec(points)) => {
            points.iter().map(|p| Vec3::new(p.x, p.y, p.z)).collect()
        }
        _ => {
            warn("mesh has no points".to_owned());
            return None;
        }
    };
    let total: i64 = counts.iter().map(|&c| i64::from(c)).sum();
    if total != indices.len() as i64 {
        warn(format!(
            "face vertex counts sum to {total}, but there are {} face vertex indices",
            indices.len()
        ));
    }
    if let Some(bad) = indices
        .iter()
        .find(|&&i| i < 0 || i as usize >= points.len())
    {
        warn(format!(
            "face vertex index {bad} is out of range for {} points",
            points.len()
        ));
    }
    let double_sided = matches!(prim.default("doubleSided"), Some(UsdValue::Bool(true)));
    Some(MeshData {
        points,
        face_vertex_counts: counts,
        face_vertex_indices: indices,
        orientation: token_or(prim, "orientation", t.right_handed),
        subdivision_scheme: token_or(prim, "subdivisionScheme", t.catmull_clark),
        double_sided,
    })
}

/// The authored `extent` (two corners).
pub(super) fn extent_of(prim: &PrimRef) -> Option<(DVec3, DVec3)> {
    match prim.default("extent")? {
        UsdValue::Vec3fVec(corners) if corners.len() == 2 => {
            let corner = |c: &openusd::gf::Vec3f| Vec3::new(c.x, c.y, c.z).as_dvec3();
            Some((corner(&corners[0]), corner(&corners[1])))
        }
        _ => None,
    }
}

/// The role of a value type (`color3f[]` → `color`), as Hydra names it.
fn role_of(type_name: &str) -> Token {
    let t = tokens();
    let base = type_name.trim_end_matches("[]");
    if base.starts_with("point") {
        t.point
    } else if base.starts_with("normal") {
        t.normal
    } else if base.starts_with("vector") {
        t.vector
    } else if base.starts_with("color") {
        t.color
    } else if base.starts_with("texCoord") {
        t.texture_coordinate
    } else {
        Token::empty()
    }
}

/// The primvars of a gprim, sorted by name.
pub(super) fn primvars_of(prim: &PrimRef, warn: &mut impl FnMut(String)) -> Vec<StoredPrimvar> {
    let mut primvars = Vec::new();
    let mut normals = None;
    for property in prim.properties() {
        let property = property.as_str();
        let (name, fallback_interpolation) = match property.strip_prefix("primvars:") {
            Some(name) if !name.ends_with(":indices") => (name, tokens().constant),
            Some(_) => continue,
            None if property == "normals" => ("normals", tokens().vertex),
            None => continue,
        };
        let Some(value) = value_of(prim, property, warn) else {
            continue;
        };
        let Some(value) = convert(&value) else {
            warn(format!(
                "{property} has a value of a kind not modelled: skipped"
            ));
            continue;
        };
        let interpolation = prim
            .metadata(property, "interpolation")
            .and_then(|v| text(&v).map(Token::new))
            .unwrap_or(fallback_interpolation);
        let indices = match prim.default(&format!("{property}:indices")) {
            Some(UsdValue::IntVec(indices)) if property != "normals" => Some(Arc::from(indices)),
            _ => None,
        };
        let type_name = prim.value_type(property);
        let primvar = StoredPrimvar {
            name: Token::new(name),
            interpolation,
            role: role_of(&type_name),
            value,
            indices,
        };
        if property == "normals" {
            normals = Some(primvar);
        } else {
            primvars.push(primvar);
        }
    }
    // `primvars:normals` wins over the `normals` attribute, as in UsdGeomPointBased.
    if let Some(normals) = normals
        && !primvars.iter().any(|p| p.name == normals.name)
    {
        primvars.push(normals);
    }
    primvars.sort_by(|a, b| a.name.as_str().cmp(b.name.as_str()));
    primvars
}

/// True for the gprim types whose primvars are read.
pub(super) fn is_gprim(file_type: &str) -> bool {
    matches!(
        file_type,
        "Mesh"
            | "BasisCurves"
            | "Points"
            | "Cube"
            | "Sphere"
            | "Cylinder"
            | "Cone"
            | "Capsule"
            | "Plane"
    )
}

/// Warns about each primvar of `mesh` whose element count disagrees with its interpolation
/// (one for `constant`, one per face for `uniform`, per point for `vertex` and `varying`, per
/// face vertex for `faceVarying`), and about indices out of range; the values are kept as
/// authored, as USD keeps them (a renderer decides what to draw).
pub(super) fn check_primvars(
    mesh: &MeshData,
    primvars: &[StoredPrimvar],
    warn: &mut impl FnMut(String),
) {
    let t = tokens();
    for primvar in primvars {
        let Some(len) = primvar.value.array_len() else {
            continue;
        };
        if let Some(indices) = &primvar.indices
            && let Some(bad) = indices.iter().find(|&&i| i < 0 || i as usize >= len)
        {
            warn(format!(
                "primvar {}: index {bad} is out of range for {len} values",
                primvar.name
            ));
            continue;
        }
        let count = primvar
            .indices
            .as_ref()
            .map_or(len, |indices| indices.len());
        let expected = match primvar.interpolation {
            i if i == t.constant => 1,
            i if i == t.uniform => mesh.face_vertex_counts.len(),
            i if i == t.vertex || i == t.varying => mesh.points.len(),
            i if i == t.face_varying => mesh.face_vertex_indices.len(),
            _ => continue,
        };
        if count != expected {
            warn(format!(
                "primvar {} has {count} {} values, the mesh needs {expected}",
                primvar.name, primvar.interpolation
            ));
        }
    }
}
