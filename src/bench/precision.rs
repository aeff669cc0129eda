//! What f32 world matrices cost in accuracy: a 1000-deep chain of small rotations, scales and
//! translations, and a small offset far from the origin, flattened in f32 and in f64 (the f64
//! result is USD's, bit for bit). Far from the origin, the fix is a camera-relative cast:
//! compose in f64, subtract the camera's position, then narrow to f32.

use glam::{DMat4, DQuat, DVec3};
use hydra_core::data_source::DataSource;
use hydra_core::data_source::retained::RetainedContainer;
use hydra_core::filters::flattening::{FlatteningSceneIndex, Precision};
use hydra_core::path::Path;
use hydra_core::scene_index::{PrimEntry, RetainedSceneIndex, SceneIndex, SceneIndexHandle};
use hydra_core::schema::XformSchema;
use hydra_core::token::Token;
use hydra_core::tokens::tokens;

fn prim(path: Path, local: DMat4) -> PrimEntry {
    let xform = XformSchema::builder().matrix(local).build();
    let data = RetainedContainer::handle([(tokens().xform, DataSource::Container(xform))]);
    PrimEntry::new(path, tokens().xform, Some(data))
}

/// The worlds of every prim of `entries`, flattened at `precision`.
fn worlds(entries: Vec<PrimEntry>, precision: Precision) -> Vec<DMat4> {
    let paths: Vec<Path> = entries.iter().map(|e| e.path.clone()).collect();
    let input = RetainedSceneIndex::new();
    input.add_prims(entries);
    let handle: SceneIndexHandle = input;
    let flat = FlatteningSceneIndex::with_precision(handle, precision);
    paths
        .iter()
        .map(|path| {
            flat.prim(path)
                .data
                .and_then(|data| XformSchema::from_prim(&data)?.matrix()?.value(0.0).ok())
                .unwrap_or(DMat4::NAN)
        })
        .collect()
}

/// The largest entry difference of `a` and `b`, relative to max(1, largest entry of `b`).
pub fn relative_error(a: &DMat4, b: &DMat4) -> f64 {
    let scale = b.to_cols_array().iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let diff = a
        .to_cols_array()
        .iter()
        .zip(b.to_cols_array())
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / scale
}

/// A chain `depth` deep, each level rotated 0.3 degrees about a tilted axis, scaled by
/// 1.0005 and moved by a few hundredths.
pub fn chain(depth: usize) -> Vec<PrimEntry> {
    let local = DMat4::from_scale_rotation_translation(
        DVec3::splat(1.0005),
        DQuat::from_axis_angle(DVec3::new(0.3, 0.2, 1.0).normalize(), 0.3f64.to_radians()),
        DVec3::new(0.01, 0.02, 0.005),
    );
    let name = Token::new("L");
    let mut path = Path::root();
    (0..depth)
        .map(|_| {
            path = path.append_child(name).expect("a prim name");
            prim(path.clone(), local)
        })
        .collect()
}

/// The f32 flatten's largest relative error over every prim of `entries`.
pub fn max_relative_error(entries: Vec<PrimEntry>) -> f64 {
    let exact = worlds(entries.clone(), Precision::F64);
    let single = worlds(entries, Precision::F32);
    single
        .iter()
        .zip(&exact)
        .map(|(s, e)| relative_error(s, e))
        .fold(0.0, f64::max)
}

/// Errors of a prim 1 mm off a parent `distance` from the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FarErrors {
    /// The f32 flatten's error, relative to max(1, largest entry).
    pub relative: f64,
    /// The f32 flatten's absolute error of the prim's position, in scene units.
    pub absolute: f64,
    /// The camera-relative cast's absolute error (camera at the parent).
    pub camera_relative: f64,
}

/// The errors of a prim 1 mm off a parent `distance` from the origin; see [`FarErrors`].
pub fn far_errors(distance: f64) -> FarErrors {
    let parent = Path::parse("/Far").expect("a prim path");
    let child = parent
        .append_child(Token::new("Offset"))
        .expect("a prim name");
    let origin = DVec3::new(distance, -distance, distance);
    let entries = vec![
        prim(parent, DMat4::from_translation(origin)),
        prim(child, DMat4::from_translation(DVec3::new(0.001, 0.0, 0.0))),
    ];
    let exact = worlds(entries.clone(), Precision::F64)[1];
    let single = worlds(entries, Precision::F32)[1];
    let position = exact.w_axis.truncate();
    let f32_error = (single.w_axis.truncate() - position).abs().max_element();
    // Camera-relative: the f64 position minus the camera's, narrowed to f32, compared with
    // the same difference in f64.
    let relative = position - origin;
    let narrowed = relative.as_vec3();
    FarErrors {
        relative: relative_error(&single, &exact),
        absolute: f32_error,
        camera_relative: (narrowed.as_dvec3() - relative).abs().max_element(),
    }
}

/// The distances of the error curve, 1 to 1e7 by decades.
pub fn distances() -> Vec<f64> {
    (0..8).map(|k| 10f64.powi(k)).collect()
}
