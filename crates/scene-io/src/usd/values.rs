//! openusd's values as the pipeline's: vectors and arrays of single and double precision,
//! half precision widened to single, asset paths as their authored text (the store does not
//! resolve assets), integer literals kept as authored. A kind the pipeline has no value for
//! gives `None`, and the caller warns.

use glam::{DVec2, DVec3, DVec4, Vec2, Vec3, Vec4};
use hydra_core::sync::Arc;
use hydra_core::token::Token;
use hydra_core::value::Value;
use openusd::sdf::Value as UsdValue;

/// `value` as a [`Value`], or `None` for a kind the pipeline does not model.
pub(super) fn convert(value: &UsdValue) -> Option<Value> {
    let h = |x: &openusd::gf::f16| x.to_f32();
    Some(match value {
        UsdValue::Bool(x) => Value::Bool(*x),
        UsdValue::Int(x) => Value::Int(*x),
        UsdValue::Int64(x) => Value::Int64(*x),
        UsdValue::Uint(x) => Value::Int64(i64::from(*x)),
        UsdValue::Uchar(x) => Value::Int(i32::from(*x)),
        UsdValue::Half(x) => Value::Float(h(x)),
        UsdValue::Float(x) => Value::Float(*x),
        UsdValue::Double(x) => Value::Double(*x),
        UsdValue::Token(t) => Value::Token(Token::new(t.as_str())),
        UsdValue::String(s) => Value::String(Arc::from(s.as_str())),
        UsdValue::AssetPath(a) => Value::String(Arc::from(a.authored_path.as_str())),
        UsdValue::Vec2f(v) => Value::Vec2f(Vec2::new(v.x, v.y)),
        UsdValue::Vec3f(v) => Value::Vec3f(Vec3::new(v.x, v.y, v.z)),
        UsdValue::Vec4f(v) => Value::Vec4f(Vec4::new(v.x, v.y, v.z, v.w)),
        UsdValue::Vec2h(v) => Value::Vec2f(Vec2::new(h(&v.x), h(&v.y))),
        UsdValue::Vec3h(v) => Value::Vec3f(Vec3::new(h(&v.x), h(&v.y), h(&v.z))),
        UsdValue::Vec2d(v) => Value::Vec2d(DVec2::new(v.x, v.y)),
        UsdValue::Vec3d(v) => Value::Vec3d(DVec3::new(v.x, v.y, v.z)),
        UsdValue::Vec4d(v) => Value::Vec4d(DVec4::new(v.x, v.y, v.z, v.w)),
        UsdValue::BoolVec(v) => Value::BoolArray(v.as_slice().into()),
        UsdValue::IntVec(v) => Value::IntArray(v.as_slice().into()),
        UsdValue::Int64Vec(v) => Value::Int64Array(v.as_slice().into()),
        UsdValue::FloatVec(v) => Value::FloatArray(v.as_slice().into()),
        UsdValue::HalfVec(v) => Value::FloatArray(v.iter().map(h).collect()),
        UsdValue::DoubleVec(v) => Value::DoubleArray(v.as_slice().into()),
        UsdValue::TokenVec(v) => {
            Value::TokenArray(v.iter().map(|t| Token::new(t.as_str())).collect())
        }
        UsdValue::StringVec(v) => {
            Value::StringArray(v.iter().map(|s| Arc::from(s.as_str())).collect())
        }
        UsdValue::Vec2fVec(v) => Value::Vec2fArray(v.iter().map(|v| Vec2::new(v.x, v.y)).collect()),
        UsdValue::Vec3fVec(v) => {
            Value::Vec3fArray(v.iter().map(|v| Vec3::new(v.x, v.y, v.z)).collect())
        }
        UsdValue::Vec4fVec(v) => {
            Value::Vec4fArray(v.iter().map(|v| Vec4::new(v.x, v.y, v.z, v.w)).collect())
        }
        UsdValue::Vec3hVec(v) => Value::Vec3fArray(
            v.iter()
                .map(|v| Vec3::new(h(&v.x), h(&v.y), h(&v.z)))
                .collect(),
        ),
        UsdValue::Vec2dVec(v) => {
            Value::Vec2dArray(v.iter().map(|v| DVec2::new(v.x, v.y)).collect())
        }
        UsdValue::Vec3dVec(v) => {
            Value::Vec3dArray(v.iter().map(|v| DVec3::new(v.x, v.y, v.z)).collect())
        }
        _ => return None,
    })
}

/// The text of a token or string value.
pub(super) fn text(value: &UsdValue) -> Option<&str> {
    match value {
        UsdValue::Token(t) => Some(t.as_str()),
        UsdValue::String(s) => Some(s),
        _ => None,
    }
}

/// `value` converted to `kind`'s numeric type where USD would read it so: integer literals
/// authored for a float or double attribute (openusd keeps them as integers).
pub(super) fn as_declared(value: Value, declared: &Value) -> Value {
    match (&value, declared) {
        (Value::Int64(x), Value::Float(_)) => Value::Float(*x as f32),
        (Value::Int64(x), Value::Double(_)) => Value::Double(*x as f64),
        (Value::Int(x), Value::Float(_)) => Value::Float(*x as f32),
        (Value::Int(x), Value::Double(_)) => Value::Double(f64::from(*x)),
        (Value::Int64(x), Value::Bool(_)) => Value::Bool(*x != 0),
        (Value::Int(x), Value::Bool(_)) => Value::Bool(*x != 0),
        _ => value,
    }
}
