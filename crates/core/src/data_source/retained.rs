//! Retained data sources: values held in memory, answered immediately.
//!
//! They back procedural scenes, tests and every computed result a filter hands out. All are
//! immutable after construction, so they are trivially thread-safe and cache nothing.

use rustc_hash::FxHashMap;
use smallvec::SmallVec;

use super::{
    ContainerDataSource, ContainerHandle, DataSource, DataSourceError, Names, SampleTimes,
    SampledDataSource, SampledHandle, VectorDataSource, VectorHandle, walk_fields,
};
use crate::sync::{Arc, LazyLock};
use crate::token::Token;
use crate::value::{Value, ValueKind};

/// Above this many children, lookups go through a hash index instead of a linear scan.
const LINEAR_LOOKUP_LIMIT: usize = 16;

/// A container of fixed children, in insertion order.
///
/// A name given twice keeps its first position and its last value. Up to three children
/// live in the container's own allocation (those of a transform, a primvar or a visibility
/// container), so reading through one is one memory access less per level.
pub struct RetainedContainer {
    entries: SmallVec<[(Token, DataSource); INLINE]>,
    index: Option<Box<FxHashMap<Token, usize>>>,
}

/// Children kept inline: a primvar's value, interpolation and role.
const INLINE: usize = 3;

static EMPTY_CONTAINER: LazyLock<ContainerHandle> =
    LazyLock::new(|| Arc::new(RetainedContainer::from_entries([])));

impl RetainedContainer {
    /// Builds the container.
    pub fn from_entries(
        entries: impl IntoIterator<Item = (Token, DataSource)>,
    ) -> RetainedContainer {
        let mut list: SmallVec<[(Token, DataSource); INLINE]> = SmallVec::new();
        let mut index: FxHashMap<Token, usize> = FxHashMap::default();
        for (name, data_source) in entries {
            let existing = if index.is_empty() {
                list.iter().position(|(n, _)| *n == name)
            } else {
                index.get(&name).copied()
            };
            if let Some(position) = existing {
                list[position].1 = data_source;
                continue;
            }
            list.push((name, data_source));
            if !index.is_empty() {
                index.insert(name, list.len() - 1);
            } else if list.len() > LINEAR_LOOKUP_LIMIT {
                index = list.iter().enumerate().map(|(i, (n, _))| (*n, i)).collect();
            }
        }
        let index = (!index.is_empty()).then(|| Box::new(index));
        RetainedContainer {
            entries: list,
            index,
        }
    }

    /// Builds the container as a shared handle.
    pub fn handle(entries: impl IntoIterator<Item = (Token, DataSource)>) -> ContainerHandle {
        Arc::new(RetainedContainer::from_entries(entries))
    }

    /// Builds the container as a [`DataSource`].
    pub fn data_source(entries: impl IntoIterator<Item = (Token, DataSource)>) -> DataSource {
        DataSource::Container(RetainedContainer::handle(entries))
    }

    /// One shared empty container.
    pub fn empty() -> ContainerHandle {
        EMPTY_CONTAINER.clone()
    }
}

impl ContainerDataSource for RetainedContainer {
    fn names(&self) -> Names {
        self.entries.iter().map(|(name, _)| *name).collect()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        self.find(name).cloned()
    }

    /// The walk, each level borrowed instead of handed out (no reference count per level); a
    /// nested container answers the rest of the locator its own way.
    fn sample_at(&self, locator: &[Token], shutter_offset: f32) -> Option<Value> {
        let (&first, rest) = locator.split_first()?;
        let found = self.find(first)?;
        if rest.is_empty() {
            Some(found.as_sampled()?.value(shutter_offset))
        } else {
            found.as_container()?.sample_at(rest, shutter_offset)
        }
    }

    /// The walk to `base`, each level borrowed (as [`sample_at`](Self::sample_at)); the
    /// container found answers the fields its own way.
    fn sample_fields(
        &self,
        base: &[Token],
        fields: &[&[Token]],
        shutter_offset: f32,
        each: &mut dyn FnMut(usize, Value),
    ) {
        if let Some((&first, rest)) = base.split_first()
            && let Some(DataSource::Container(found)) = self.find(first)
        {
            return found.sample_fields(rest, fields, shutter_offset, each);
        }
        // No base, a value at it (only an empty field reads it) or nothing: the walk.
        walk_fields(self, base, fields, shutter_offset, each)
    }
}

impl RetainedContainer {
    fn find(&self, name: Token) -> Option<&DataSource> {
        let position = match &self.index {
            Some(index) => *index.get(&name)?,
            None => self.entries.iter().position(|(n, _)| *n == name)?,
        };
        Some(&self.entries[position].1)
    }
}

/// A vector of fixed elements.
pub struct RetainedVector {
    elements: Vec<DataSource>,
}

impl RetainedVector {
    /// Builds the vector as a shared handle.
    pub fn handle(elements: Vec<DataSource>) -> VectorHandle {
        Arc::new(RetainedVector { elements })
    }

    /// Builds the vector as a [`DataSource`].
    pub fn data_source(elements: Vec<DataSource>) -> DataSource {
        DataSource::Vector(RetainedVector::handle(elements))
    }
}

impl VectorDataSource for RetainedVector {
    fn len(&self) -> usize {
        self.elements.len()
    }

    fn element(&self, index: usize) -> Option<DataSource> {
        self.elements.get(index).cloned()
    }
}

/// A constant value: the same at every shutter offset, so it reports no sample times.
pub struct RetainedSampled {
    value: Value,
}

impl RetainedSampled {
    /// Holds `value`.
    pub fn new(value: Value) -> RetainedSampled {
        RetainedSampled { value }
    }

    /// Holds `value`, as a shared handle.
    pub fn handle(value: impl Into<Value>) -> SampledHandle {
        Arc::new(RetainedSampled::new(value.into()))
    }

    /// Holds `value`, as a [`DataSource`].
    pub fn data_source(value: impl Into<Value>) -> DataSource {
        DataSource::Sampled(RetainedSampled::handle(value))
    }
}

impl SampledDataSource for RetainedSampled {
    fn value(&self, _shutter_offset: f32) -> Value {
        self.value.clone()
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(self.value.kind())
    }
}

/// Values at fixed shutter offsets.
///
/// As Hydra's retained multi-sampled data source, it does not interpolate: a read returns the
/// nearest sample, the earlier one on a tie. Unlike Hydra's, [`sample_times`] honours the
/// window: it returns the samples inside it plus the nearest one beyond each end.
///
/// [`sample_times`]: SampledDataSource::sample_times
pub struct RetainedMultiSampled {
    times: Vec<f32>,
    values: Vec<Value>,
    kind: ValueKind,
}

impl RetainedMultiSampled {
    /// Holds `samples` (any order). Fails on no samples, a non-finite or repeated time, or
    /// values of different kinds.
    pub fn new(mut samples: Vec<(f32, Value)>) -> Result<RetainedMultiSampled, DataSourceError> {
        let Some(first) = samples.first() else {
            return Err(DataSourceError::InvalidSamples {
                reason: "no samples",
            });
        };
        let kind = first.1.kind();
        if samples.iter().any(|(t, _)| !t.is_finite()) {
            return Err(DataSourceError::InvalidSamples {
                reason: "a sample time is not finite",
            });
        }
        if samples.iter().any(|(_, v)| v.kind() != kind) {
            return Err(DataSourceError::InvalidSamples {
                reason: "samples hold different value kinds",
            });
        }
        samples.sort_by(|a, b| a.0.total_cmp(&b.0));
        if samples.windows(2).any(|pair| pair[0].0 == pair[1].0) {
            return Err(DataSourceError::InvalidSamples {
                reason: "a sample time is repeated",
            });
        }
        let (times, values) = samples.into_iter().unzip();
        Ok(RetainedMultiSampled {
            times,
            values,
            kind,
        })
    }
}

impl SampledDataSource for RetainedMultiSampled {
    fn value(&self, shutter_offset: f32) -> Value {
        let after = self.times.partition_point(|&t| t < shutter_offset);
        let nearest = if after == 0 {
            0
        } else if after == self.times.len() {
            after - 1
        } else {
            let before_gap = shutter_offset - self.times[after - 1];
            let after_gap = self.times[after] - shutter_offset;
            if after_gap < before_gap {
                after
            } else {
                after - 1
            }
        };
        self.values[nearest].clone()
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(self.kind)
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        super::contributing_sample_times(&self.times, start, end)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::t;

    #[test]
    fn a_read_by_locator_agrees_with_the_walk() {
        let inner = RetainedContainer::handle([
            (t("value"), RetainedSampled::data_source(2.5f32)),
            (
                t("deeper"),
                RetainedContainer::data_source([(t("leaf"), RetainedSampled::data_source(7))]),
            ),
        ]);
        // Enough names to be indexed, and a few: both lookups.
        let many: Vec<(Token, DataSource)> = (0..40)
            .map(|i| (t(&format!("n{i}")), RetainedSampled::data_source(i)))
            .chain([(t("inner"), DataSource::Container(inner.clone()))])
            .collect();
        for outer in [
            RetainedContainer::handle(many),
            RetainedContainer::handle([(t("inner"), DataSource::Container(inner))]),
        ] {
            let locators: [&[&str]; 8] = [
                &["inner", "value"],
                &["inner", "deeper", "leaf"],
                &["inner", "deeper"],
                &["inner"],
                &["inner", "missing"],
                &["inner", "value", "below"],
                &["n3"],
                &[],
            ];
            for locator in locators {
                let tokens: Vec<Token> = locator.iter().map(|n| t(n)).collect();
                assert_eq!(
                    outer.sample_at(&tokens, 0.0),
                    crate::data_source::walk(outer.as_ref(), &tokens, 0.0),
                    "{locator:?}"
                );
            }
            assert_eq!(
                outer.sample_at(&[t("inner"), t("deeper"), t("leaf")], 0.0),
                Some(Value::Int(7))
            );
            // Fields read together under a base: each one's read, and the default's.
            let fields: [&[Token]; 5] = [
                &[t("value")],
                &[t("deeper"), t("leaf")],
                &[t("deeper")],
                &[t("missing")],
                &[],
            ];
            let bases: [&[&str]; 5] = [&["inner"], &[], &["inner", "value"], &["missing"], &["n3"]];
            for base in bases {
                let base: Vec<Token> = base.iter().map(|n| t(n)).collect();
                let (together, alone) =
                    crate::testing::fields_together_and_alone(outer.as_ref(), &base, &fields, 0.0);
                let mut walked = vec![None; fields.len()];
                crate::data_source::walk_fields(
                    outer.as_ref(),
                    &base,
                    &fields,
                    0.0,
                    &mut |i, v| walked[i] = Some(v),
                );
                assert_eq!(together, walked, "{base:?}");
                assert_eq!(together, alone, "{base:?}");
            }
        }
    }

    #[test]
    fn container_keeps_insertion_order_and_last_value() {
        let c = RetainedContainer::from_entries([
            (t("b"), RetainedSampled::data_source(1)),
            (t("a"), RetainedSampled::data_source(2)),
            (t("b"), RetainedSampled::data_source(3)),
        ]);
        assert_eq!(c.names().as_slice(), &[t("b"), t("a")]);
        let b = c.get(t("b")).unwrap();
        assert_eq!(b.as_sampled().unwrap().value(0.0), Value::Int(3));
        assert!(c.get(t("zzz")).is_none());
        assert!(RetainedContainer::empty().names().is_empty());
    }

    #[test]
    fn large_containers_use_the_index() {
        let entries: Vec<(Token, DataSource)> = (0..100)
            .map(|i| (t(&format!("n{i}")), RetainedSampled::data_source(i)))
            .collect();
        let mut doubled = entries.clone();
        doubled.push((t("n7"), RetainedSampled::data_source(-7)));
        let c = RetainedContainer::from_entries(doubled);
        assert_eq!(c.names().len(), 100);
        assert_eq!(
            c.get(t("n99")).unwrap().as_sampled().unwrap().value(0.0),
            Value::Int(99)
        );
        assert_eq!(
            c.get(t("n7")).unwrap().as_sampled().unwrap().value(0.0),
            Value::Int(-7)
        );
        assert!(c.get(t("n100")).is_none());
    }

    #[test]
    fn vector_bounds() {
        let v = RetainedVector::handle(vec![RetainedSampled::data_source(1.0_f32)]);
        assert_eq!(v.len(), 1);
        assert!(!v.is_empty());
        assert!(v.element(0).is_some());
        assert!(v.element(1).is_none());
    }

    #[test]
    fn constant_is_uniform() {
        let s = RetainedSampled::new(Value::Bool(true));
        assert_eq!(s.sample_times(-1.0, 1.0), None);
        assert_eq!(s.value(0.7), Value::Bool(true));
        assert_eq!(s.value_kind(), Some(ValueKind::Bool));
    }

    #[test]
    fn multi_sampled_holds_the_nearest_and_reports_the_window() {
        let s = RetainedMultiSampled::new(vec![
            (1.0, Value::Int(10)),
            (-1.0, Value::Int(-10)),
            (0.0, Value::Int(0)),
        ])
        .unwrap();
        assert_eq!(s.value(-5.0), Value::Int(-10));
        assert_eq!(s.value(0.4), Value::Int(0));
        assert_eq!(
            s.value(0.5),
            Value::Int(0),
            "a tie goes to the earlier sample"
        );
        assert_eq!(s.value(0.6), Value::Int(10));
        assert_eq!(s.value(9.0), Value::Int(10));
        assert_eq!(
            s.sample_times(-0.5, 0.5).unwrap().as_slice(),
            &[-1.0, 0.0, 1.0]
        );
        assert_eq!(s.sample_times(0.0, 0.0).unwrap().as_slice(), &[0.0]);
        assert_eq!(s.sample_times(2.0, 3.0).unwrap().as_slice(), &[1.0]);
        assert_eq!(s.sample_times(-3.0, -2.0).unwrap().as_slice(), &[-1.0]);
    }

    #[test]
    fn multi_sampled_rejects_bad_samples() {
        assert!(RetainedMultiSampled::new(vec![]).is_err());
        assert!(RetainedMultiSampled::new(vec![(f32::NAN, Value::Int(1))]).is_err());
        assert!(
            RetainedMultiSampled::new(vec![(0.0, Value::Int(1)), (0.0, Value::Int(2))]).is_err()
        );
        assert!(
            RetainedMultiSampled::new(vec![(0.0, Value::Int(1)), (1.0, Value::Float(2.0))])
                .is_err()
        );
        let single = RetainedMultiSampled::new(vec![(0.0, Value::Int(1))]).unwrap();
        assert_eq!(single.sample_times(-1.0, 1.0), None);
    }
}
