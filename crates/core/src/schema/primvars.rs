//! The `primvars` schema: named, interpolated values such as `points` and `displayColor`.
//!
//! A primvar holds either `primvarValue`, or `indexedPrimvarValue` plus `indices`.
//! [`PrimvarSchema::value`] always gives the **de-indexed** value (computed lazily when read);
//! [`PrimvarSchema::indexed_value`] and [`PrimvarSchema::indices`] give the raw pair.

use crate::data_source::{SampleTimes, SampledDataSource, SampledHandle, merged_sample_times};
use crate::sync::Arc;
use crate::token::Token;
use crate::value::{GatherError, Value, ValueKind};

crate::schema::map_schema! {
    /// `primvars`: primvar name → [`PrimvarSchema`].
    PrimvarsSchema, PrimvarsSchemaBuilder, locator [primvars], element PrimvarSchema, get primvar;
}

crate::schema::schema! {
    /// One primvar: value (plain or indexed), interpolation and role.
    PrimvarSchema, PrimvarSchemaBuilder;
    /// The value of a non-indexed primvar.
    primvar_value: untyped = primvar_value,
    /// The unique values of an indexed primvar.
    indexed_primvar_value: untyped = indexed_primvar_value,
    /// For an indexed primvar, the index into `indexedPrimvarValue` of each element.
    indices: sampled<Arc<[i32]>> = indices,
    /// `constant`, `uniform`, `varying`, `vertex`, `faceVarying` or `instance`.
    interpolation: sampled<Token> = interpolation,
    /// `point`, `normal`, `vector`, `color`, `textureCoordinate` or empty.
    role: sampled<Token> = role,
}

/// Why a primvar's value could not be computed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PrimvarError {
    /// Neither a value nor an indexed value is present.
    #[error("the primvar has no value")]
    Missing,
    /// The indices do not fit the values.
    #[error(transparent)]
    Gather(#[from] GatherError),
}

impl PrimvarSchema {
    /// True if both `indexedPrimvarValue` and `indices` are present.
    pub fn is_indexed(&self) -> bool {
        self.indexed_primvar_value_and_indices().is_some()
    }

    fn indexed_primvar_value_and_indices(&self) -> Option<(SampledHandle, SampledHandle)> {
        let values = self.indexed_primvar_value()?;
        let indices = self.indices()?;
        Some((values, indices.source().clone()))
    }

    /// The de-indexed value: `primvarValue`, or for an indexed primvar a data source that
    /// expands `indexedPrimvarValue[indices[i]]` when read. A read whose indices do not fit
    /// gives [`Value::Empty`]; [`PrimvarSchema::compute_value`] says why.
    pub fn value(&self) -> Option<SampledHandle> {
        match self.indexed_primvar_value_and_indices() {
            Some((values, indices)) => Some(Arc::new(DeindexedValue { values, indices })),
            None => self.primvar_value(),
        }
    }

    /// The raw value: `indexedPrimvarValue` when indexed, `primvarValue` otherwise.
    pub fn indexed_value(&self) -> Option<SampledHandle> {
        match self.indexed_primvar_value_and_indices() {
            Some((values, _)) => Some(values),
            None => self.primvar_value(),
        }
    }

    /// The de-indexed value at `shutter_offset`, with the reason when it cannot be computed.
    pub fn compute_value(&self, shutter_offset: f32) -> Result<Value, PrimvarError> {
        match self.indexed_primvar_value_and_indices() {
            Some((values, indices)) => deindex(&values, &indices, shutter_offset),
            None => Ok(self
                .primvar_value()
                .ok_or(PrimvarError::Missing)?
                .value(shutter_offset)),
        }
    }
}

fn deindex(
    values: &SampledHandle,
    indices: &SampledHandle,
    shutter_offset: f32,
) -> Result<Value, PrimvarError> {
    let indices = indices.value(shutter_offset);
    let Value::IntArray(indices) = indices else {
        return Err(GatherError::IndicesNotInts {
            found: indices.kind().name(),
        }
        .into());
    };
    Ok(values.value(shutter_offset).gather(&indices)?)
}

struct DeindexedValue {
    values: SampledHandle,
    indices: SampledHandle,
}

impl SampledDataSource for DeindexedValue {
    fn value(&self, shutter_offset: f32) -> Value {
        deindex(&self.values, &self.indices, shutter_offset).unwrap_or_default()
    }

    fn value_kind(&self) -> Option<ValueKind> {
        self.values.value_kind()
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        merged_sample_times([&self.values, &self.indices], start, end)
    }
}
