//! Data sources: the lazy, shareable tree of a prim's data.
//!
//! A prim's data is a [`ContainerDataSource`] whose children are other containers,
//! [`VectorDataSource`]s, [`SampledDataSource`]s (values over shutter time) or a block (an
//! overlay marker meaning "no value here, and do not look further"). Handles are `Arc`s inside
//! the [`DataSource`] enum, so callers `match` instead of downcasting.
//!
//! # Contracts
//!
//! - **Thread safety.** Every data source is `Send + Sync`; every method may be called from any
//!   thread at any time, concurrently. Implementations that cache must do so behind the crate's
//!   [`crate::sync`] primitives.
//! - **Laziness.** Getting a child hands out a handle; it must not compute values. Values are
//!   computed when [`SampledDataSource::value`] is called. What an implementation caches, and
//!   what invalidates it, is written on the implementation.
//! - **Stable kind.** A sampled data source holds one value kind at every shutter offset, and
//!   says which through [`SampledDataSource::value_kind`] (or `None` when it cannot know before
//!   reading, as for a legacy delegate's untyped `get`).
//! - **Shutter offsets** are `f32` and relative to the current frame, as in Hydra; absolute time
//!   stays with whoever owns the frame, in `f64`.
//! - **`names()` and `get()` agree.** Every listed name gives `Some` from `get`, and `get` gives
//!   `None` for a name that is not listed.
//! - **Reading edits nothing.** A read never edits a scene index or sends a notice: a filter
//!   may read its input while holding its cache's read lock (the flattening finds a prim's
//!   constant primvars so, when a child first asks), and a notice takes the write lock.

pub mod editor;
pub mod lazy;
pub mod leaf;
pub mod overlay;
pub mod retained;

use std::marker::PhantomData;

use glam::DMat4;
use smallvec::SmallVec;

use crate::legacy::MeshTopology;
use crate::locator::Locator;
use crate::sync::Arc;
use crate::token::Token;
use crate::tokens::tokens;
use crate::value::{Value, ValueKind, ValueType};

/// The names of a container's children; inline up to 8.
pub type Names = SmallVec<[Token; 8]>;

/// Sample times (shutter offsets) returned by [`SampledDataSource::sample_times`].
pub type SampleTimes = SmallVec<[f32; 4]>;

/// A node with named children (a prim, or a group of related fields).
pub trait ContainerDataSource: Send + Sync {
    /// The names of the children, in the implementation's deterministic order.
    fn names(&self) -> Names;
    /// The child called `name`, or `None` if there is none.
    fn get(&self, name: Token) -> Option<DataSource>;
    /// The value at `locator` below this container at `shutter_offset`: exactly what walking
    /// the locator with `get` and reading the sampled data source at its end gives ([`walk`];
    /// `None` when a step is missing or not a container, or the end is not sampled).
    ///
    /// The locator-addressed read path: a container that can answer a nested field itself
    /// overrides it (a legacy prim answers `xform/matrix` with one delegate call, a flattened
    /// prim its world matrix from the cache), skipping a handle, a virtual call and a lookup
    /// per level; an override must agree with the walk. Readers of one field (the backend's
    /// adapter, [`crate::schema::value_at`]) use it.
    fn sample_at(&self, locator: &[Token], shutter_offset: f32) -> Option<Value> {
        walk(self, locator, shutter_offset)
    }
    /// The values at `base` followed by each of `fields`: `each(i, value)` for each field
    /// `i` that has one, in order (what [`sample_at`](Self::sample_at) gives for `base` + the
    /// field; a field without a value is skipped). The value is handed over, not stored, so a
    /// reader keeps only the payload it wants.
    ///
    /// For a reader of several fields of one group (the backend's adapter reads five of
    /// `mesh` for a topology): the default ([`walk_fields`]) gets the container at `base`
    /// once and reads each field from it by locator. A container that fetches one thing for
    /// all the fields overrides it (a legacy prim asks its delegate for the whole mesh
    /// topology once, without the `mesh` container), and must agree with the default.
    fn sample_fields(
        &self,
        base: &[Token],
        fields: &[&[Token]],
        shutter_offset: f32,
        each: &mut dyn FnMut(usize, Value),
    ) {
        walk_fields(self, base, fields, shutter_offset, each);
    }
    /// The mesh topology at `mesh` below this container, as the legacy API hands it out, at
    /// shutter offset 0 (the legacy API has no time-varying topology); `None` when there are no
    /// face-vertex counts or indices there.
    ///
    /// The first of three group reads, one for each thing every legacy rprim sync asks (its
    /// topology, its transform, a primvar's value), each answered in the legacy API's own type
    /// with no [`Value`] per field. Each default reads fields; a container that holds the
    /// answer whole overrides it (a legacy prim with its delegate's one call, a filter that
    /// leaves the group alone with its input's) and must agree with the default. Here the
    /// default reads the five fields through [`sample_fields`](Self::sample_fields)
    /// ([`walk_mesh_topology`]).
    fn sample_mesh_topology(&self) -> Option<MeshTopology> {
        walk_mesh_topology(self)
    }
    /// The matrix at `xform/matrix` at `shutter_offset`; `None` when there is none or it is
    /// not a `Matrix4d`. A group read (see
    /// [`sample_mesh_topology`](Self::sample_mesh_topology)); the default is
    /// [`sample_at`](Self::sample_at) ([`walk_transform`]).
    fn sample_transform(&self, shutter_offset: f32) -> Option<DMat4> {
        walk_transform(self, shutter_offset)
    }
    /// The de-indexed value of the primvar `name` (below `primvars`) at `shutter_offset`, as
    /// the legacy API's `get` answers it; [`Value::Empty`] when there is no such primvar or it
    /// has no value. A group read (see [`sample_mesh_topology`](Self::sample_mesh_topology));
    /// the default reads the primvar's fields together ([`walk_primvar_value`]).
    ///
    /// A `Value`, not an `Option`: the adapter hands it on as `get`'s answer, and turning an
    /// `Option<Value>` into a `Value` is a 144-byte copy (a call to `memcpy`) per read.
    fn sample_primvar_value(&self, name: Token, shutter_offset: f32) -> Value {
        walk_primvar_value(self, name, shutter_offset)
    }
}

/// [`ContainerDataSource::sample_fields`] as the default: the container at `base` got once
/// (`get` per level), then [`ContainerDataSource::sample_at`] for each field of it; nothing
/// when `base` is missing (and, when it is a value, only the empty field reads it).
pub fn walk_fields<C: ContainerDataSource + ?Sized>(
    container: &C,
    base: &[Token],
    fields: &[&[Token]],
    shutter_offset: f32,
    each: &mut dyn FnMut(usize, Value),
) {
    let Some((&first, rest)) = base.split_first() else {
        return sample_each(container, fields, shutter_offset, each);
    };
    let mut current = container.get(first);
    for &name in rest {
        current = current
            .and_then(DataSource::into_container)
            .and_then(|c| c.get(name));
    }
    match current {
        Some(DataSource::Container(found)) => {
            sample_each(found.as_ref(), fields, shutter_offset, each)
        }
        // A value at `base` itself is what an empty field reads.
        Some(DataSource::Sampled(value)) => {
            for (i, _) in fields.iter().enumerate().filter(|(_, f)| f.is_empty()) {
                each(i, value.value(shutter_offset));
            }
        }
        _ => {}
    }
}

/// `each(i, value)` for each of `fields` that `container` has a value at.
fn sample_each<C: ContainerDataSource + ?Sized>(
    container: &C,
    fields: &[&[Token]],
    shutter_offset: f32,
    each: &mut dyn FnMut(usize, Value),
) {
    for (i, field) in fields.iter().enumerate() {
        if let Some(value) = container.sample_at(field, shutter_offset) {
            each(i, value);
        }
    }
}

/// [`ContainerDataSource::sample_at`] as the walk: `get` per level, then the sampled data
/// source's value. What the default is, and what an override must agree with.
pub fn walk<C: ContainerDataSource + ?Sized>(
    container: &C,
    locator: &[Token],
    shutter_offset: f32,
) -> Option<Value> {
    let (&first, rest) = locator.split_first()?;
    let mut current = container.get(first)?;
    for &name in rest {
        current = current.into_container()?.get(name)?;
    }
    Some(current.into_sampled()?.value(shutter_offset))
}

/// [`ContainerDataSource::sample_mesh_topology`] as the default, and what an override must
/// agree with: the five fields read together through [`ContainerDataSource::sample_fields`]
/// at shutter offset 0.
///
/// As in Hydra's `HdSceneIndexAdapterSceneDelegate`, a topology needs both its counts and its
/// indices (`None` without either); a missing or empty scheme is `none`, a missing or empty
/// orientation `rightHanded`, missing holes none.
pub fn walk_mesh_topology<C: ContainerDataSource + ?Sized>(prim: &C) -> Option<MeshTopology> {
    let t = tokens();
    let (mut counts, mut indices, mut holes) = (None, None, None);
    let (mut orientation, mut scheme) = (None, None);
    prim.sample_fields(
        &[t.mesh],
        &[
            &[t.topology, t.face_vertex_counts],
            &[t.topology, t.face_vertex_indices],
            &[t.topology, t.hole_indices],
            &[t.topology, t.orientation],
            &[t.subdivision_scheme],
        ],
        0.0,
        &mut |field, value| match field {
            0 => counts = Arc::<[i32]>::take(value),
            1 => indices = Arc::<[i32]>::take(value),
            2 => holes = Arc::<[i32]>::take(value),
            3 => orientation = Token::take(value),
            _ => scheme = Token::take(value),
        },
    );
    let or = |token: Option<Token>, default: Token| match token {
        Some(token) if !token.is_empty() => token,
        _ => default,
    };
    Some(MeshTopology {
        scheme: or(scheme, t.none),
        orientation: or(orientation, t.right_handed),
        face_vertex_counts: counts?,
        face_vertex_indices: indices?,
        hole_indices: holes.unwrap_or_default(),
    })
}

/// [`ContainerDataSource::sample_transform`] as the default, and what an override must agree
/// with: `xform/matrix` through [`ContainerDataSource::sample_at`], `None` when it holds
/// another kind.
pub fn walk_transform<C: ContainerDataSource + ?Sized>(
    prim: &C,
    shutter_offset: f32,
) -> Option<DMat4> {
    let t = tokens();
    DMat4::take_some(prim.sample_at(&[t.xform, t.matrix], shutter_offset))
}

/// [`ContainerDataSource::sample_primvar_value`] as the default, and what an override must
/// agree with: the primvar's `primvarValue` and `indices` read together through
/// [`ContainerDataSource::sample_fields`] (a legacy prim looks its descriptor up once for the
/// two), and `indexedPrimvarValue` only when there are indices.
///
/// A primvar with an indexed value and indices is de-indexed, as `schema::PrimvarSchema::value`
/// reads it (an empty value when the indices are not integers or do not fit the values);
/// any other is its `primvarValue`. [`Value::Empty`] when there is no such primvar, or it has
/// neither.
pub fn walk_primvar_value<C: ContainerDataSource + ?Sized>(
    prim: &C,
    name: Token,
    shutter_offset: f32,
) -> Value {
    let t = tokens();
    let (mut value, mut indices) = (Value::Empty, None);
    prim.sample_fields(
        &[t.primvars, name],
        &[&[t.primvar_value], &[t.indices]],
        shutter_offset,
        &mut |field, found| match field {
            0 => value = found,
            _ => indices = Some(found),
        },
    );
    let Some(indices) = indices else {
        return value;
    };
    let Some(values) = prim.sample_at(&[t.primvars, name, t.indexed_primvar_value], shutter_offset)
    else {
        return value;
    };
    match indices {
        Value::IntArray(indices) => values.gather(&indices).unwrap_or_default(),
        _ => Value::Empty,
    }
}

/// An ordered list of data sources.
pub trait VectorDataSource: Send + Sync {
    /// Number of elements.
    fn len(&self) -> usize;
    /// The element at `index`; `None` out of range.
    fn element(&self, index: usize) -> Option<DataSource>;
    /// True when there are no elements.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A value that may vary over shutter time.
pub trait SampledDataSource: Send + Sync {
    /// The value at `shutter_offset` (relative to the current frame).
    fn value(&self, shutter_offset: f32) -> Value;
    /// The kind every value has, or `None` if it is only known once read.
    fn value_kind(&self) -> Option<ValueKind>;
    /// The sample times that contribute to values in `[start, end]`, sorted; `None` (the
    /// default: a uniform source) means the value is uniform over the interval (call
    /// `value(0.0)`). Returned times may lie outside the interval (the samples that bracket
    /// its ends).
    fn sample_times(&self, _start: f32, _end: f32) -> Option<SampleTimes> {
        None
    }
}

/// Shared handle to a container.
pub type ContainerHandle = Arc<dyn ContainerDataSource>;
/// Shared handle to a vector.
pub type VectorHandle = Arc<dyn VectorDataSource>;
/// Shared handle to a sampled data source.
pub type SampledHandle = Arc<dyn SampledDataSource>;

/// A data source of any kind.
#[derive(Clone)]
pub enum DataSource {
    /// A container of named children.
    Container(ContainerHandle),
    /// A vector of elements.
    Vector(VectorHandle),
    /// A (possibly time-varying) value.
    Sampled(SampledHandle),
    /// Masks weaker opinions in an overlay; has no data.
    Block,
}

impl DataSource {
    /// The container, if this is one.
    pub fn as_container(&self) -> Option<&ContainerHandle> {
        match self {
            DataSource::Container(c) => Some(c),
            _ => None,
        }
    }

    /// The vector, if this is one.
    pub fn as_vector(&self) -> Option<&VectorHandle> {
        match self {
            DataSource::Vector(v) => Some(v),
            _ => None,
        }
    }

    /// The sampled data source, if this is one.
    pub fn as_sampled(&self) -> Option<&SampledHandle> {
        match self {
            DataSource::Sampled(s) => Some(s),
            _ => None,
        }
    }

    /// The container, if this is one, taken out of the data source (no reference count touched:
    /// the common case when a lookup's result is only passed on).
    pub fn into_container(self) -> Option<ContainerHandle> {
        match self {
            DataSource::Container(c) => Some(c),
            _ => None,
        }
    }

    /// The vector, if this is one, taken out of the data source.
    pub fn into_vector(self) -> Option<VectorHandle> {
        match self {
            DataSource::Vector(v) => Some(v),
            _ => None,
        }
    }

    /// The sampled data source, if this is one, taken out of the data source.
    pub fn into_sampled(self) -> Option<SampledHandle> {
        match self {
            DataSource::Sampled(s) => Some(s),
            _ => None,
        }
    }

    /// True for [`DataSource::Block`].
    pub fn is_block(&self) -> bool {
        matches!(self, DataSource::Block)
    }

    /// The kind's name, for messages: `container`, `vector`, `sampled` or `block`.
    pub fn kind_name(&self) -> &'static str {
        match self {
            DataSource::Container(_) => "container",
            DataSource::Vector(_) => "vector",
            DataSource::Sampled(_) => "sampled",
            DataSource::Block => "block",
        }
    }

    /// True if both handles point at the same data source (identity, not equality): the same
    /// object under the same implementation. The address alone is not enough, because one
    /// object may serve as several data sources (a `#[repr(transparent)]` view of it, or a
    /// container that is also the sampled data source of one of its fields). Comparing the
    /// implementation's vtable may give a false negative when the compiler duplicates a vtable,
    /// and a false positive only between implementations whose vtables are identical (which the
    /// compiler may merge), which then behave alike on the same object.
    pub fn ptr_eq(&self, other: &DataSource) -> bool {
        match (self, other) {
            (DataSource::Container(a), DataSource::Container(b)) => {
                std::ptr::eq(Arc::as_ptr(a), Arc::as_ptr(b))
            }
            (DataSource::Vector(a), DataSource::Vector(b)) => {
                std::ptr::eq(Arc::as_ptr(a), Arc::as_ptr(b))
            }
            (DataSource::Sampled(a), DataSource::Sampled(b)) => {
                std::ptr::eq(Arc::as_ptr(a), Arc::as_ptr(b))
            }
            (DataSource::Block, DataSource::Block) => true,
            _ => false,
        }
    }
}

impl std::fmt::Debug for DataSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "DataSource::{}", self.kind_name())
    }
}

impl From<ContainerHandle> for DataSource {
    fn from(container: ContainerHandle) -> DataSource {
        DataSource::Container(container)
    }
}

impl From<VectorHandle> for DataSource {
    fn from(vector: VectorHandle) -> DataSource {
        DataSource::Vector(vector)
    }
}

impl From<SampledHandle> for DataSource {
    fn from(sampled: SampledHandle) -> DataSource {
        DataSource::Sampled(sampled)
    }
}

/// Walks `locator` down from `container`: the empty locator gives the container itself; a
/// missing child, or a non-container in the middle, gives `None`.
pub fn locate(container: &ContainerHandle, locator: &Locator) -> Option<DataSource> {
    let Some((&first, rest)) = locator.elements().split_first() else {
        return Some(DataSource::Container(container.clone()));
    };
    let mut current = container.get(first)?;
    for &name in rest {
        current = current.as_container()?.get(name)?;
    }
    Some(current)
}

/// Why a typed read failed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum DataSourceError {
    /// A sampled data source returned a value of another kind than the reader expects.
    #[error("expected a {expected} value, the data source returned {found}")]
    WrongKind {
        /// The kind the reader asked for.
        expected: &'static str,
        /// The kind that came back.
        found: &'static str,
    },
    /// Samples given to a multi-sampled data source were unusable.
    #[error("invalid samples: {reason}")]
    InvalidSamples {
        /// What was wrong.
        reason: &'static str,
    },
}

/// A sampled data source known to hold `T`: what schema getters return.
///
/// Construction checks the declared [`SampledDataSource::value_kind`]; a data source that
/// cannot declare its kind is accepted and checked on every read instead.
pub struct TypedSampled<T> {
    source: SampledHandle,
    marker: PhantomData<fn() -> T>,
}

impl<T> Clone for TypedSampled<T> {
    fn clone(&self) -> Self {
        TypedSampled {
            source: self.source.clone(),
            marker: PhantomData,
        }
    }
}

impl<T: ValueType> TypedSampled<T> {
    /// Wraps `source` unless it declares a kind other than `T`'s.
    pub fn new(source: SampledHandle) -> Option<TypedSampled<T>> {
        match source.value_kind() {
            Some(kind) if kind != T::KIND => None,
            _ => Some(TypedSampled {
                source,
                marker: PhantomData,
            }),
        }
    }

    /// Wraps `data_source` if it is a sampled data source of kind `T`.
    pub fn from_data_source(data_source: &DataSource) -> Option<TypedSampled<T>> {
        TypedSampled::new(data_source.as_sampled()?.clone())
    }

    /// The value at `shutter_offset`.
    pub fn value(&self, shutter_offset: f32) -> Result<T, DataSourceError> {
        // The read handed straight to the match: asking a local `Value` its kind first, then
        // moving it on, was a 144-byte copy (a call to `memcpy`) per typed read.
        T::take_or_kind(self.source.value(shutter_offset)).map_err(|found| {
            DataSourceError::WrongKind {
                expected: T::KIND.name(),
                found: found.name(),
            }
        })
    }

    /// See [`SampledDataSource::sample_times`].
    pub fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        self.source.sample_times(start, end)
    }

    /// The untyped handle.
    pub fn source(&self) -> &SampledHandle {
        &self.source
    }
}

/// The samples of sorted `times` that contribute to `[start, end]`: those inside it plus the
/// nearest one beyond each end; `None` (uniform) with fewer than two samples. What every
/// multi-sampled data source reports from [`SampledDataSource::sample_times`].
pub fn contributing_sample_times(times: &[f32], start: f32, end: f32) -> Option<SampleTimes> {
    if times.len() < 2 {
        return None;
    }
    let first = times.partition_point(|&t| t <= start).saturating_sub(1);
    let last = times.partition_point(|&t| t < end).min(times.len() - 1);
    Some(times[first..=last.max(first)].iter().copied().collect())
}

/// The sorted union of the sample times of `sources` over `[start, end]`; `None` when every
/// source is uniform there (as Hydra's `HdGetMergedContributingSampleTimesForInterval`).
pub fn merged_sample_times<'a>(
    sources: impl IntoIterator<Item = &'a SampledHandle>,
    start: f32,
    end: f32,
) -> Option<SampleTimes> {
    let mut merged: Option<SampleTimes> = None;
    for source in sources {
        if let Some(times) = source.sample_times(start, end) {
            merged.get_or_insert_with(SampleTimes::new).extend(times);
        }
    }
    let mut merged = merged?;
    merged.sort_by(f32::total_cmp);
    merged.dedup();
    Some(merged)
}

#[cfg(test)]
mod tests {
    use super::retained::{RetainedContainer, RetainedMultiSampled, RetainedSampled};
    use super::*;
    use crate::testing::t;
    use glam::DMat4;

    #[test]
    fn locate_walks_containers_only() {
        let leaf = RetainedSampled::data_source(1.5_f64);
        let inner = RetainedContainer::data_source([(t("leaf"), leaf)]);
        let root = RetainedContainer::handle([(t("inner"), inner)]);
        assert!(
            locate(&root, &Locator::empty())
                .unwrap()
                .as_container()
                .is_some()
        );
        let found = locate(&root, &Locator::parse("inner/leaf").unwrap()).unwrap();
        assert_eq!(found.as_sampled().unwrap().value(0.0), Value::Double(1.5));
        assert!(locate(&root, &Locator::parse("inner/leaf/below").unwrap()).is_none());
        assert!(locate(&root, &Locator::parse("missing").unwrap()).is_none());
    }

    #[test]
    fn into_handles_move_the_handle_out() {
        let container = RetainedContainer::handle([]);
        let sampled = RetainedSampled::handle(1.5_f64);
        let vector = retained::RetainedVector::handle(Vec::new());
        let moved = DataSource::Container(container.clone())
            .into_container()
            .unwrap();
        assert!(Arc::ptr_eq(&moved, &container));
        let moved = DataSource::Sampled(sampled.clone()).into_sampled().unwrap();
        assert!(Arc::ptr_eq(&moved, &sampled));
        let moved = DataSource::Vector(vector.clone()).into_vector().unwrap();
        assert!(Arc::ptr_eq(&moved, &vector));
        assert!(DataSource::Sampled(sampled).into_container().is_none());
        assert!(DataSource::Container(container).into_vector().is_none());
        assert!(DataSource::Block.into_sampled().is_none());
    }

    #[test]
    fn typed_sampled_checks_the_declared_kind() {
        let matrix = RetainedSampled::data_source(DMat4::IDENTITY);
        assert!(TypedSampled::<DMat4>::from_data_source(&matrix).is_some());
        assert!(TypedSampled::<f64>::from_data_source(&matrix).is_none());
        let typed = TypedSampled::<DMat4>::from_data_source(&matrix).unwrap();
        assert_eq!(typed.value(0.0), Ok(DMat4::IDENTITY));
        assert!(TypedSampled::<f64>::from_data_source(&DataSource::Block).is_none());
    }

    /// A source that cannot declare its kind: accepted by every typed wrapper, checked on
    /// each read.
    struct Undeclared(Value);

    impl SampledDataSource for Undeclared {
        fn value(&self, _: f32) -> Value {
            self.0.clone()
        }
        fn value_kind(&self) -> Option<ValueKind> {
            None
        }
    }

    #[test]
    fn a_typed_read_of_another_kind_is_an_error_naming_both() {
        let source: SampledHandle = Arc::new(Undeclared(Value::Float(1.5)));
        let matrix = TypedSampled::<DMat4>::new(source.clone()).expect("accepted unchecked");
        assert_eq!(
            matrix.value(0.0),
            Err(DataSourceError::WrongKind {
                expected: "Matrix4d",
                found: "Float",
            })
        );
        let float = TypedSampled::<f32>::new(source).expect("accepted unchecked");
        assert_eq!(float.value(0.0), Ok(1.5));
        assert_eq!(
            f32::take_or_kind(Value::Matrix4d(DMat4::IDENTITY)),
            Err(ValueKind::Matrix4d)
        );
    }

    #[test]
    fn fields_are_read_from_the_base_container_as_each_would_be() {
        let inner = RetainedContainer::data_source([
            (t("a"), RetainedSampled::data_source(1)),
            (
                t("deeper"),
                RetainedContainer::data_source([(t("b"), RetainedSampled::data_source(2))]),
            ),
        ]);
        let root = RetainedContainer::handle([
            (t("inner"), inner),
            (t("value"), RetainedSampled::data_source(3)),
        ]);
        let fields: [&[Token]; 5] = [
            &[t("a")],
            &[t("deeper"), t("b")],
            &[t("deeper")],
            &[t("missing")],
            &[],
        ];
        for base in [
            &["inner"][..],
            &[],
            &["value"],
            &["missing"],
            &["inner", "deeper"],
        ] {
            let base: Vec<Token> = base.iter().map(|n| t(n)).collect();
            let mut read = Vec::new();
            walk_fields(root.as_ref(), &base, &fields, 0.0, &mut |i, v| {
                read.push((i, v))
            });
            let each: Vec<(usize, Value)> = fields
                .iter()
                .enumerate()
                .filter_map(|(i, field)| {
                    let locator: Vec<Token> = base.iter().chain(field.iter()).copied().collect();
                    Some((i, root.sample_at(&locator, 0.0)?))
                })
                .collect();
            assert_eq!(read, each, "{base:?}");
        }
        let mut read = Vec::new();
        root.sample_fields(&[t("inner")], &fields, 0.0, &mut |i, v| read.push((i, v)));
        assert_eq!(read, [(0, Value::Int(1)), (1, Value::Int(2))]);
    }

    #[test]
    fn merged_sample_times_is_a_sorted_union() {
        let a: SampledHandle = Arc::new(
            RetainedMultiSampled::new(vec![(0.0, Value::Double(0.0)), (0.5, Value::Double(1.0))])
                .unwrap(),
        );
        let b: SampledHandle = Arc::new(
            RetainedMultiSampled::new(vec![(-0.25, Value::Double(0.0)), (0.5, Value::Double(1.0))])
                .unwrap(),
        );
        let constant: SampledHandle = Arc::new(RetainedSampled::new(Value::Double(2.0)));
        assert_eq!(
            merged_sample_times([&a, &b, &constant], -1.0, 1.0)
                .unwrap()
                .as_slice(),
            &[-0.25, 0.0, 0.5]
        );
        assert_eq!(merged_sample_times([&constant], -1.0, 1.0), None);
    }
}
