//! One-value containers: the shape Hydra's schemas give a prim's transform (`xform/matrix`,
//! beside `resetXformStack`), visibility (`visibility/visibility`) and purpose
//! (`purpose/purpose`).
//!
//! A data source that answers such a field itself (the frontend's legacy prim asks its
//! delegate, the flattening asks its cache) is both the container and the field's sampled data
//! source, usually a `#[repr(transparent)]` view of the prim parameterised by a `const KIND:
//! u8`. This module is the container half, shared so that every such view lists and hands out
//! the same names. A served `xform` always says `resetXformStack = true`: its matrix is a world
//! matrix (a legacy delegate's, or a flattened one), never to be composed again.
//!
//! ```
//! use hydra_core::data_source::leaf::{self, XFORM};
//! use hydra_core::tokens::tokens;
//! assert_eq!(leaf::value_field(XFORM), tokens().matrix);
//! assert_eq!(leaf::names(XFORM).len(), 2);
//! ```

use crate::data_source::retained::RetainedSampled;
use crate::data_source::{DataSource, Names, SampledHandle};
use crate::sync::LazyLock;
use crate::token::Token;
use crate::tokens::tokens;
use crate::value::{Value, ValueKind};

/// The `xform` container: `matrix` (a `Matrix4d`) and `resetXformStack` (true).
pub const XFORM: u8 = 0;
/// The `visibility` container: `visibility` (a `Bool`).
pub const VISIBILITY: u8 = 1;
/// The `purpose` container: `purpose` (a `Token`); any other kind is read as this one.
pub const PURPOSE: u8 = 2;

static TRUE: LazyLock<DataSource> = LazyLock::new(|| RetainedSampled::data_source(true));

/// The value field of the container `kind`.
pub fn value_field(kind: u8) -> Token {
    match kind {
        XFORM => tokens().matrix,
        VISIBILITY => tokens().visibility,
        _ => tokens().purpose,
    }
}

/// The names of the container `kind`: its value field, and `resetXformStack` for `xform`.
pub fn names(kind: u8) -> Names {
    let mut names = Names::new();
    names.push(value_field(kind));
    if kind == XFORM {
        names.push(tokens().reset_xform_stack);
    }
    names
}

/// The child `name` of the container `kind`: the value field is `field()` (the view itself as
/// a sampled data source; called only for that name), `resetXformStack` of `xform` is true,
/// any other name is absent.
pub fn get(
    kind: u8,
    name: Token,
    field: impl FnOnce() -> Option<SampledHandle>,
) -> Option<DataSource> {
    if name == value_field(kind) {
        field().map(DataSource::Sampled)
    } else if constant(kind, name).is_some() {
        Some(TRUE.clone())
    } else {
        None
    }
}

/// The value of `name` if it is the container's constant field (`resetXformStack` of `xform`:
/// true), as [`get`] hands it out, without touching the one shared data source behind it (a
/// read by locator of every prim would count references to it from every sync thread).
pub fn constant(kind: u8, name: Token) -> Option<Value> {
    // Built where it is returned: `then_some(Value::Bool(true))` builds the 144-byte value
    // first and copies it out (a call to `memcpy` on every reset flag read).
    if kind == XFORM && name == tokens().reset_xform_stack {
        Some(Value::Bool(true))
    } else {
        None
    }
}

/// The kind of value the field of the container `kind` holds.
pub fn value_kind(kind: u8) -> ValueKind {
    match kind {
        XFORM => ValueKind::Matrix4d,
        VISIBILITY => ValueKind::Bool,
        _ => ValueKind::Token,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_get_agree_for_every_kind() {
        let field: SampledHandle = RetainedSampled::handle(1.0f32);
        for kind in [XFORM, VISIBILITY, PURPOSE] {
            for name in names(kind) {
                assert!(get(kind, name, || Some(field.clone())).is_some(), "{name}");
            }
            assert!(get(kind, tokens().primvars, || Some(field.clone())).is_none());
        }
        let reset = get(XFORM, tokens().reset_xform_stack, || None).unwrap();
        assert_eq!(
            reset.as_sampled().unwrap().value(0.0),
            crate::value::Value::Bool(true)
        );
        assert!(get(VISIBILITY, tokens().reset_xform_stack, || None).is_none());
    }

    #[test]
    fn a_constant_is_what_get_hands_out_for_every_field_but_the_value() {
        for kind in [XFORM, VISIBILITY, PURPOSE] {
            for name in names(kind).into_iter().chain([tokens().primvars]) {
                if name == value_field(kind) {
                    assert_eq!(constant(kind, name), None, "{name}");
                    continue;
                }
                let handed_out =
                    get(kind, name, || None).and_then(|d| d.as_sampled().map(|s| s.value(0.0)));
                assert_eq!(constant(kind, name), handed_out, "{kind} {name}");
            }
        }
        assert_eq!(
            constant(XFORM, tokens().reset_xform_stack),
            Some(Value::Bool(true))
        );
    }
}
