//! Sampled data sources that call the delegate when read.

use hydra_core::data_source::{
    DataSource, SampleTimes, SampledDataSource, contributing_sample_times,
};
use hydra_core::sync::Arc;
use hydra_core::value::{Value, ValueKind};

type ValueAt = Box<dyn Fn(f32) -> Value + Send + Sync>;
type Times = Box<dyn Fn() -> Vec<f32> + Send + Sync>;

/// Calls `value` on every read (nothing is cached: the delegate owns the data); `times`, when
/// given, reports the delegate's sample times (two or more make the value time-varying).
pub(crate) struct DelegateValue {
    kind: Option<ValueKind>,
    value: ValueAt,
    times: Option<Times>,
}

impl DelegateValue {
    pub(crate) fn data_source(
        kind: Option<ValueKind>,
        value: impl Fn(f32) -> Value + Send + Sync + 'static,
        times: Option<Times>,
    ) -> DataSource {
        DataSource::Sampled(Arc::new(DelegateValue {
            kind,
            value: Box::new(value),
            times,
        }))
    }

    /// A value with no sample times.
    pub(crate) fn uniform(
        kind: Option<ValueKind>,
        value: impl Fn() -> Value + Send + Sync + 'static,
    ) -> DataSource {
        DelegateValue::data_source(kind, move |_| value(), None)
    }
}

/// The sample nearest `offset` (earlier on a tie), as a held multi-sample.
pub(crate) fn nearest<T: Clone>(samples: &[(f32, T)], offset: f32) -> Option<T> {
    samples
        .iter()
        .min_by(|a, b| (a.0 - offset).abs().total_cmp(&(b.0 - offset).abs()))
        .map(|(_, value)| value.clone())
}

impl SampledDataSource for DelegateValue {
    fn value(&self, shutter_offset: f32) -> Value {
        (self.value)(shutter_offset)
    }

    fn value_kind(&self) -> Option<ValueKind> {
        self.kind
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        contributing_sample_times(&(self.times.as_ref()?)(), start, end)
    }
}
