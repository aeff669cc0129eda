//! Zero-copy values.
//!
//! [`Value`] is the small set of value kinds scenes need. Arrays are `Arc<[T]>`, so cloning a
//! value (and handing it from a data source to a consumer) never copies its payload; matrices
//! are `glam::DMat4` (f64, USD's `GfMatrix4d` numbers in the same order, see the crate docs) or
//! `glam::Mat4` for consumers that asked for single precision.
//!
//! [`ValueType`] maps each Rust type to its variant: `value.get::<DMat4>()` returns `None` for
//! any other kind, never converts (an `Int` is not a `Double`).

use std::fmt;

use glam::{DMat4, DQuat, DVec2, DVec3, DVec4, IVec2, IVec3, IVec4, Mat4, Quat, Vec2, Vec3, Vec4};

use crate::locator::Locator;
use crate::path::Path;
use crate::sync::Arc;
use crate::token::Token;

/// A Rust type that one [`Value`] variant holds.
pub trait ValueType: Clone + Send + Sync + 'static {
    /// The kind of the variant holding this type.
    const KIND: ValueKind;
    /// The payload if `value` is of this type (an `Arc` clone for arrays, never a copy).
    fn from_value(value: &Value) -> Option<Self>;
    /// The payload if `value` is of this type, moved out (no reference count for arrays).
    fn take(value: Value) -> Option<Self>;
    /// [`take`](Self::take), or the kind `value` has when it is not of this type: for a reader
    /// that reports the kind it found, without holding the 144-byte `Value` in a local to ask
    /// it (moving it on from there is a call to `memcpy`).
    fn take_or_kind(value: Value) -> Result<Self, ValueKind>;
    /// [`take`](Self::take) of an optional value (what a locator read returns), matched where
    /// it lies: unwrapping the `Option` first would move the whole 144-byte `Value` (a call to
    /// `memcpy`) only to keep its payload.
    fn take_some(value: Option<Value>) -> Option<Self> {
        value.and_then(Self::take)
    }
    /// Wraps the payload.
    fn into_value(self) -> Value;
}

macro_rules! values {
    ($( $(#[$doc:meta])* $variant:ident($ty:ty) ),* $(,)?) => {
        /// A value held by a sampled data source; see the module docs.
        #[derive(Clone, Debug, PartialEq, Default)]
        #[non_exhaustive]
        pub enum Value {
            /// No value (a delegate that has nothing for a key).
            #[default]
            Empty,
            $( $(#[$doc])* $variant($ty), )*
        }

        /// The kind of a [`Value`], without its payload.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[non_exhaustive]
        pub enum ValueKind {
            /// [`Value::Empty`].
            Empty,
            $( #[doc = concat!("[`Value::", stringify!($variant), "`].")] $variant, )*
        }

        impl Value {
            /// The kind of this value.
            pub fn kind(&self) -> ValueKind {
                match self {
                    Value::Empty => ValueKind::Empty,
                    $( Value::$variant(_) => ValueKind::$variant, )*
                }
            }
        }

        impl ValueKind {
            /// The variant name, for messages and dumps.
            pub fn name(self) -> &'static str {
                match self {
                    ValueKind::Empty => "Empty",
                    $( ValueKind::$variant => stringify!($variant), )*
                }
            }
        }

        $(
            impl ValueType for $ty {
                const KIND: ValueKind = ValueKind::$variant;
                fn from_value(value: &Value) -> Option<Self> {
                    match value {
                        Value::$variant(payload) => Some(payload.clone()),
                        _ => None,
                    }
                }
                fn take(value: Value) -> Option<Self> {
                    match value {
                        Value::$variant(payload) => Some(payload),
                        _ => None,
                    }
                }
                #[inline]
                fn take_or_kind(value: Value) -> Result<Self, ValueKind> {
                    match value {
                        Value::$variant(payload) => Ok(payload),
                        other => Err(other.kind()),
                    }
                }
                fn take_some(value: Option<Value>) -> Option<Self> {
                    match value {
                        Some(Value::$variant(payload)) => Some(payload),
                        _ => None,
                    }
                }
                fn into_value(self) -> Value {
                    Value::$variant(self)
                }
            }

            impl From<$ty> for Value {
                fn from(payload: $ty) -> Value {
                    Value::$variant(payload)
                }
            }
        )*
    };
}

values! {
    /// `bool`.
    Bool(bool),
    /// `int`.
    Int(i32),
    /// `int64`.
    Int64(i64),
    /// `float`.
    Float(f32),
    /// `double`.
    Double(f64),
    /// `token`.
    Token(Token),
    /// A prim path (relationship target).
    Path(Path),
    /// `string`.
    String(Arc<str>),
    /// A data source locator (used by `__dependencies`).
    Locator(Locator),
    /// `float2`.
    Vec2f(Vec2),
    /// `float3`.
    Vec3f(Vec3),
    /// `float4`.
    Vec4f(Vec4),
    /// `double2`.
    Vec2d(DVec2),
    /// `double3`.
    Vec3d(DVec3),
    /// `double4`.
    Vec4d(DVec4),
    /// `int2`.
    Vec2i(IVec2),
    /// `int3`.
    Vec3i(IVec3),
    /// `int4`.
    Vec4i(IVec4),
    /// `quatf`.
    Quatf(Quat),
    /// `quatd`.
    Quatd(DQuat),
    /// `matrix4d`, USD's 16 numbers in glam's column order (see the crate docs).
    Matrix4d(DMat4),
    /// A single-precision matrix, for consumers that asked for f32.
    Matrix4f(Mat4),
    /// `bool[]`.
    BoolArray(Arc<[bool]>),
    /// `int[]`.
    IntArray(Arc<[i32]>),
    /// `int64[]`.
    Int64Array(Arc<[i64]>),
    /// `float[]`.
    FloatArray(Arc<[f32]>),
    /// `double[]`.
    DoubleArray(Arc<[f64]>),
    /// `token[]`.
    TokenArray(Arc<[Token]>),
    /// An array of prim paths.
    PathArray(Arc<[Path]>),
    /// `string[]`.
    StringArray(Arc<[Arc<str>]>),
    /// `float2[]`.
    Vec2fArray(Arc<[Vec2]>),
    /// `float3[]` (points, normals, colors).
    Vec3fArray(Arc<[Vec3]>),
    /// `float4[]`.
    Vec4fArray(Arc<[Vec4]>),
    /// `double2[]`.
    Vec2dArray(Arc<[DVec2]>),
    /// `double3[]`.
    Vec3dArray(Arc<[DVec3]>),
    /// `double4[]`.
    Vec4dArray(Arc<[DVec4]>),
    /// `int2[]`.
    Vec2iArray(Arc<[IVec2]>),
    /// `int3[]`.
    Vec3iArray(Arc<[IVec3]>),
    /// `quatf[]`.
    QuatfArray(Arc<[Quat]>),
    /// `quatd[]`.
    QuatdArray(Arc<[DQuat]>),
    /// `matrix4d[]`.
    Matrix4dArray(Arc<[DMat4]>),
}

/// Why [`Value::gather`] failed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum GatherError {
    /// The value is not an array.
    #[error("cannot index a {kind} value: it is not an array")]
    NotAnArray {
        /// The value's kind.
        kind: &'static str,
    },
    /// The indices are not an `int[]`.
    #[error("indices must be an int array, found {found}")]
    IndicesNotInts {
        /// The kind found.
        found: &'static str,
    },
    /// An index is negative or past the end.
    #[error("index {index} at position {position} is out of range for {len} values")]
    IndexOutOfRange {
        /// Where in the index list.
        position: usize,
        /// The offending index.
        index: i32,
        /// How many values there are.
        len: usize,
    },
}

fn gather_slice<T: Clone>(values: &[T], indices: &[i32]) -> Result<Arc<[T]>, GatherError> {
    indices
        .iter()
        .enumerate()
        .map(|(position, &index)| {
            usize::try_from(index)
                .ok()
                .and_then(|i| values.get(i).cloned())
                .ok_or(GatherError::IndexOutOfRange {
                    position,
                    index,
                    len: values.len(),
                })
        })
        .collect()
}

impl Value {
    /// The payload as `T`, or `None` if this value is of another kind.
    pub fn get<T: ValueType>(&self) -> Option<T> {
        T::from_value(self)
    }

    /// True for [`Value::Empty`].
    pub fn is_empty(&self) -> bool {
        matches!(self, Value::Empty)
    }

    /// The element count of an array value, `None` for scalars.
    pub fn array_len(&self) -> Option<usize> {
        Some(match self {
            Value::BoolArray(a) => a.len(),
            Value::IntArray(a) => a.len(),
            Value::Int64Array(a) => a.len(),
            Value::FloatArray(a) => a.len(),
            Value::DoubleArray(a) => a.len(),
            Value::TokenArray(a) => a.len(),
            Value::PathArray(a) => a.len(),
            Value::StringArray(a) => a.len(),
            Value::Vec2fArray(a) => a.len(),
            Value::Vec3fArray(a) => a.len(),
            Value::Vec4fArray(a) => a.len(),
            Value::Vec2dArray(a) => a.len(),
            Value::Vec3dArray(a) => a.len(),
            Value::Vec4dArray(a) => a.len(),
            Value::Vec2iArray(a) => a.len(),
            Value::Vec3iArray(a) => a.len(),
            Value::QuatfArray(a) => a.len(),
            Value::QuatdArray(a) => a.len(),
            Value::Matrix4dArray(a) => a.len(),
            _ => return None,
        })
    }

    /// The array `[self[indices[0]], self[indices[1]], ...]`: expands an indexed primvar.
    pub fn gather(&self, indices: &[i32]) -> Result<Value, GatherError> {
        Ok(match self {
            Value::BoolArray(a) => Value::BoolArray(gather_slice(a, indices)?),
            Value::IntArray(a) => Value::IntArray(gather_slice(a, indices)?),
            Value::Int64Array(a) => Value::Int64Array(gather_slice(a, indices)?),
            Value::FloatArray(a) => Value::FloatArray(gather_slice(a, indices)?),
            Value::DoubleArray(a) => Value::DoubleArray(gather_slice(a, indices)?),
            Value::TokenArray(a) => Value::TokenArray(gather_slice(a, indices)?),
            Value::PathArray(a) => Value::PathArray(gather_slice(a, indices)?),
            Value::StringArray(a) => Value::StringArray(gather_slice(a, indices)?),
            Value::Vec2fArray(a) => Value::Vec2fArray(gather_slice(a, indices)?),
            Value::Vec3fArray(a) => Value::Vec3fArray(gather_slice(a, indices)?),
            Value::Vec4fArray(a) => Value::Vec4fArray(gather_slice(a, indices)?),
            Value::Vec2dArray(a) => Value::Vec2dArray(gather_slice(a, indices)?),
            Value::Vec3dArray(a) => Value::Vec3dArray(gather_slice(a, indices)?),
            Value::Vec4dArray(a) => Value::Vec4dArray(gather_slice(a, indices)?),
            Value::Vec2iArray(a) => Value::Vec2iArray(gather_slice(a, indices)?),
            Value::Vec3iArray(a) => Value::Vec3iArray(gather_slice(a, indices)?),
            Value::QuatfArray(a) => Value::QuatfArray(gather_slice(a, indices)?),
            Value::QuatdArray(a) => Value::QuatdArray(gather_slice(a, indices)?),
            Value::Matrix4dArray(a) => Value::Matrix4dArray(gather_slice(a, indices)?),
            other => {
                return Err(GatherError::NotAnArray {
                    kind: other.kind().name(),
                });
            }
        })
    }

    /// A deterministic text form, printing at most `max_elements` array elements followed by
    /// the total count. Floats print as Rust's shortest round-trip form (`0.1`, `1e300`, `NaN`).
    pub fn display(&self, max_elements: usize) -> ValueDisplay<'_> {
        ValueDisplay {
            value: self,
            max_elements,
        }
    }
}

/// Formatter returned by [`Value::display`].
pub struct ValueDisplay<'a> {
    value: &'a Value,
    max_elements: usize,
}

fn write_list<T>(
    f: &mut fmt::Formatter<'_>,
    items: &[T],
    max: usize,
    mut item: impl FnMut(&mut fmt::Formatter<'_>, &T) -> fmt::Result,
) -> fmt::Result {
    f.write_str("[")?;
    for (i, element) in items.iter().take(max).enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        item(f, element)?;
    }
    if items.len() > max {
        write!(f, ", ... {} total", items.len())?;
    }
    f.write_str("]")
}

fn write_floats<T: fmt::Debug>(f: &mut fmt::Formatter<'_>, items: &[T]) -> fmt::Result {
    write_list(f, items, usize::MAX, |f, x| write!(f, "{x:?}"))
}

fn write_matrix(f: &mut fmt::Formatter<'_>, m: &DMat4) -> fmt::Result {
    write_floats(f, &m.to_cols_array())
}

impl fmt::Display for ValueDisplay<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let max = self.max_elements;
        match self.value {
            Value::Empty => f.write_str("<empty>"),
            Value::Bool(v) => write!(f, "{v}"),
            Value::Int(v) => write!(f, "{v}"),
            Value::Int64(v) => write!(f, "{v}"),
            Value::Float(v) => write!(f, "{v:?}"),
            Value::Double(v) => write!(f, "{v:?}"),
            Value::Token(v) => write!(f, "{v:?}"),
            Value::Path(v) => write!(f, "{v}"),
            Value::String(v) => write!(f, "{v:?}"),
            Value::Locator(v) => write!(f, "{v}"),
            Value::Vec2f(v) => write_floats(f, &v.to_array()),
            Value::Vec3f(v) => write_floats(f, &v.to_array()),
            Value::Vec4f(v) => write_floats(f, &v.to_array()),
            Value::Vec2d(v) => write_floats(f, &v.to_array()),
            Value::Vec3d(v) => write_floats(f, &v.to_array()),
            Value::Vec4d(v) => write_floats(f, &v.to_array()),
            Value::Vec2i(v) => write_floats(f, &v.to_array()),
            Value::Vec3i(v) => write_floats(f, &v.to_array()),
            Value::Vec4i(v) => write_floats(f, &v.to_array()),
            Value::Quatf(v) => write_floats(f, &v.to_array()),
            Value::Quatd(v) => write_floats(f, &v.to_array()),
            Value::Matrix4d(m) => write_matrix(f, m),
            Value::Matrix4f(m) => write_floats(f, &m.to_cols_array()),
            Value::BoolArray(a) => write_list(f, a, max, |f, x| write!(f, "{x}")),
            Value::IntArray(a) => write_list(f, a, max, |f, x| write!(f, "{x}")),
            Value::Int64Array(a) => write_list(f, a, max, |f, x| write!(f, "{x}")),
            Value::FloatArray(a) => write_list(f, a, max, |f, x| write!(f, "{x:?}")),
            Value::DoubleArray(a) => write_list(f, a, max, |f, x| write!(f, "{x:?}")),
            Value::TokenArray(a) => write_list(f, a, max, |f, x| write!(f, "{x:?}")),
            Value::PathArray(a) => write_list(f, a, max, |f, x| write!(f, "{x}")),
            Value::StringArray(a) => write_list(f, a, max, |f, x| write!(f, "{x:?}")),
            Value::Vec2fArray(a) => write_list(f, a, max, |f, x| write_floats(f, &x.to_array())),
            Value::Vec3fArray(a) => write_list(f, a, max, |f, x| write_floats(f, &x.to_array())),
            Value::Vec4fArray(a) => write_list(f, a, max, |f, x| write_floats(f, &x.to_array())),
            Value::Vec2dArray(a) => write_list(f, a, max, |f, x| write_floats(f, &x.to_array())),
            Value::Vec3dArray(a) => write_list(f, a, max, |f, x| write_floats(f, &x.to_array())),
            Value::Vec4dArray(a) => write_list(f, a, max, |f, x| write_floats(f, &x.to_array())),
            Value::Vec2iArray(a) => write_list(f, a, max, |f, x| write_floats(f, &x.to_array())),
            Value::Vec3iArray(a) => write_list(f, a, max, |f, x| write_floats(f, &x.to_array())),
            Value::QuatfArray(a) => write_list(f, a, max, |f, x| write_floats(f, &x.to_array())),
            Value::QuatdArray(a) => write_list(f, a, max, |f, x| write_floats(f, &x.to_array())),
            Value::Matrix4dArray(a) => write_list(f, a, max, write_matrix),
        }
    }
}

impl From<&str> for Value {
    fn from(text: &str) -> Value {
        Value::String(Arc::from(text))
    }
}

impl<T: Copy> From<Vec<T>> for Value
where
    Arc<[T]>: ValueType,
{
    fn from(items: Vec<T>) -> Value {
        Arc::<[T]>::from(items).into_value()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taking_from_an_optional_value_is_taking_from_the_value() {
        let values = [
            None,
            Some(Value::Empty),
            Some(Value::Int(3)),
            Some(Value::Float(3.0)),
            Some(Value::Matrix4d(DMat4::from_cols_array(&[2.0; 16]))),
            Some(Value::IntArray(Arc::from(vec![1, 2]))),
        ];
        for value in values {
            assert_eq!(
                DMat4::take_some(value.clone()),
                value.clone().and_then(DMat4::take)
            );
            assert_eq!(
                i32::take_some(value.clone()),
                value.clone().and_then(i32::take)
            );
            assert_eq!(
                <Arc<[i32]>>::take_some(value.clone()),
                value.and_then(<Arc<[i32]>>::take)
            );
        }
        assert_eq!(i32::take_some(Some(Value::Int(3))), Some(3));
        assert_eq!(
            i32::take_some(Some(Value::Float(3.0))),
            None,
            "never converted"
        );
    }

    #[test]
    fn cloning_an_array_shares_the_payload() {
        let points: Arc<[Vec3]> = Arc::from(vec![Vec3::ZERO; 1000]);
        let value = Value::Vec3fArray(points.clone());
        let copy = value.clone();
        let Value::Vec3fArray(shared) = copy else {
            panic!("kind changed on clone")
        };
        assert!(Arc::ptr_eq(&shared, &points));
        let fetched: Arc<[Vec3]> = value.get().expect("right kind");
        assert!(Arc::ptr_eq(&fetched, &points));
    }

    #[test]
    fn typed_access_never_converts() {
        let value = Value::Int(3);
        assert_eq!(value.get::<i32>(), Some(3));
        assert_eq!(value.get::<f64>(), None);
        assert_eq!(value.kind(), ValueKind::Int);
        assert_eq!(<DMat4 as ValueType>::KIND, ValueKind::Matrix4d);
        assert_eq!(
            Value::from(DMat4::IDENTITY).get::<DMat4>(),
            Some(DMat4::IDENTITY)
        );
        assert!(Value::default().is_empty());
    }

    #[test]
    fn gather_expands_indices_and_rejects_bad_ones() {
        let colors = Value::from(vec![Vec3::X, Vec3::Y]);
        let expanded = colors.gather(&[1, 0, 1]).unwrap();
        assert_eq!(expanded, Value::from(vec![Vec3::Y, Vec3::X, Vec3::Y]));
        assert_eq!(
            colors.gather(&[0, 2]),
            Err(GatherError::IndexOutOfRange {
                position: 1,
                index: 2,
                len: 2
            })
        );
        assert!(matches!(
            colors.gather(&[-1]),
            Err(GatherError::IndexOutOfRange { index: -1, .. })
        ));
        assert_eq!(
            Value::Int(1).gather(&[0]),
            Err(GatherError::NotAnArray { kind: "Int" })
        );
    }

    #[test]
    fn display_is_deterministic_and_truncates() {
        let ints = Value::from(vec![1, 2, 3, 4, 5]);
        assert_eq!(ints.display(3).to_string(), "[1, 2, 3, ... 5 total]");
        assert_eq!(ints.array_len(), Some(5));
        assert_eq!(Value::Double(0.1).display(8).to_string(), "0.1");
        assert_eq!(Value::Double(f64::NAN).display(8).to_string(), "NaN");
        assert_eq!(Value::Double(1e300).display(8).to_string(), "1e300");
        assert_eq!(
            Value::Token(Token::new("a")).display(8).to_string(),
            "\"a\""
        );
        assert_eq!(
            Value::Vec3f(Vec3::new(1.0, 2.5, -0.0))
                .display(8)
                .to_string(),
            "[1.0, 2.5, -0.0]"
        );
    }
}
