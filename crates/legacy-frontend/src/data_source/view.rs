//! Views: the legacy prim seen as one of its small containers (`xform`, `visibility`,
//! `purpose`, `materialBindings`, `primvars`), and the non-indexed primvar.
//!
//! A view is the prim's own allocation under another type (`#[repr(transparent)]`, converted
//! with bytemuck's `TransparentWrapper`), so handing one out is one reference count on the prim
//! and no allocation. Rust's `Arc` cannot point into an object, so without views every such
//! container would be a separate allocation made and freed on each read; a sync reads half a
//! dozen per prim.
//!
//! The single-value views are also the sampled data source of their value (`matrix`,
//! `visibility`, `purpose`): getting the field hands out the same object again. Values are read
//! from the delegate on every call; only the primvar descriptors are cached, in the prim.

use bytemuck::{TransparentWrapper, TransparentWrapperAlloc};
use hydra_core::data_source::leaf::{self, VISIBILITY, XFORM};
use hydra_core::data_source::retained::{RetainedContainer, RetainedSampled};
use hydra_core::data_source::{
    ContainerDataSource, ContainerHandle, DataSource, Names, SampleTimes, SampledDataSource,
    contributing_sample_times,
};
use hydra_core::legacy::PrimvarDescriptor;
use hydra_core::path::Path;
use hydra_core::schema::PrimvarSchema;
use hydra_core::sync::{Arc, Weak};
use hydra_core::token::Token;
use hydra_core::tokens::tokens;
use hydra_core::value::{Value, ValueKind};

use super::prim::{LegacyPrimDataSource, PrimHandle};
use super::sampled::{DelegateValue, nearest};

/// A container with one value field, which it serves itself; `KIND` is one of [`leaf`]'s
/// kinds.
#[derive(TransparentWrapper)]
#[repr(transparent)]
pub(crate) struct Leaf<const KIND: u8>(LegacyPrimDataSource);

/// `prim` handed out as the container view `V`.
pub(crate) fn container<V>(prim: PrimHandle) -> DataSource
where
    V: TransparentWrapper<LegacyPrimDataSource> + ContainerDataSource + 'static,
{
    DataSource::Container(V::wrap_arc(prim))
}

impl<const KIND: u8> ContainerDataSource for Leaf<KIND> {
    fn names(&self) -> Names {
        leaf::names(KIND)
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        leaf::get(KIND, name, || {
            let me: Arc<Leaf<KIND>> = Leaf::<KIND>::wrap_arc(self.0.handle()?);
            Some(me)
        })
    }
}

impl<const KIND: u8> SampledDataSource for Leaf<KIND> {
    fn value(&self, shutter_offset: f32) -> Value {
        let (delegate, id) = (self.0.delegate(), self.0.id());
        match KIND {
            XFORM if shutter_offset == 0.0 => Value::Matrix4d(delegate.transform(id)),
            XFORM => {
                let samples = delegate.sample_transform(id);
                Value::Matrix4d(
                    nearest(&samples, shutter_offset).unwrap_or_else(|| delegate.transform(id)),
                )
            }
            VISIBILITY => Value::Bool(delegate.visible(id)),
            _ => Value::Token(delegate.render_tag(id)),
        }
    }

    fn value_kind(&self) -> Option<ValueKind> {
        Some(leaf::value_kind(KIND))
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        if KIND != XFORM {
            return None;
        }
        let times: Vec<f32> = self
            .0
            .delegate()
            .sample_transform(self.0.id())
            .into_iter()
            .map(|(t, _)| t)
            .collect();
        contributing_sample_times(&times, start, end)
    }
}

/// `materialBindings`: `material_id` asked when the container is read; the all-purpose
/// binding (`""`) when there is a material, nothing otherwise.
#[derive(TransparentWrapper)]
#[repr(transparent)]
pub(crate) struct Bindings(LegacyPrimDataSource);

impl Bindings {
    fn material(&self) -> Option<Path> {
        self.0.delegate().material_id(self.0.id())
    }
}

impl ContainerDataSource for Bindings {
    fn names(&self) -> Names {
        let mut names = Names::new();
        if self.material().is_some() {
            names.push(tokens().empty);
        }
        names
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        if name != tokens().empty {
            return None;
        }
        let material = self.material()?;
        Some(RetainedContainer::data_source([(
            tokens().path,
            RetainedSampled::data_source(material),
        )]))
    }
}

/// `primvars`: names from the prim's cached descriptors (fetched from the delegate by the first
/// `names` or `get`, not when the container is handed out), and a primvar built when one is
/// asked for, so a prim keeps only its descriptors between syncs.
#[derive(TransparentWrapper)]
#[repr(transparent)]
pub(crate) struct Primvars(LegacyPrimDataSource);

impl ContainerDataSource for Primvars {
    fn names(&self) -> Names {
        self.0
            .with_primvar_descriptors(|descriptors| descriptors.iter().map(|d| d.name).collect())
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let descriptor = self.0.with_primvar_descriptors(|descriptors| {
            descriptors.iter().find(|d| d.name == name).cloned()
        })?;
        let prim = self.0.handle()?;
        Some(DataSource::Container(if descriptor.indexed {
            indexed_primvar(prim, &descriptor)
        } else {
            Primvar::handle(prim, descriptor)
        }))
    }
}

/// A non-indexed primvar: a container (`primvarValue`, `interpolation`, `role`) that is also the
/// sampled data source of its value (`get` at offset 0, else the nearest `sample_primvar`).
/// An allocation of its own: it carries the descriptor.
pub(crate) struct Primvar {
    prim: PrimHandle,
    descriptor: PrimvarDescriptor,
    me: Weak<Primvar>,
}

impl Primvar {
    fn handle(prim: PrimHandle, descriptor: PrimvarDescriptor) -> ContainerHandle {
        Arc::new_cyclic(|me| Primvar {
            prim,
            descriptor,
            me: me.clone(),
        })
    }
}

impl ContainerDataSource for Primvar {
    fn names(&self) -> Names {
        let t = tokens();
        [t.primvar_value, t.interpolation, t.role]
            .into_iter()
            .collect()
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let t = tokens();
        if name == t.primvar_value {
            let me: Arc<Primvar> = self.me.upgrade()?;
            Some(DataSource::Sampled(me))
        } else if name == t.interpolation {
            Some(RetainedSampled::data_source(self.descriptor.interpolation))
        } else if name == t.role {
            Some(RetainedSampled::data_source(self.descriptor.role))
        } else {
            None
        }
    }
}

/// The value of the non-indexed primvar `name` of `prim`: `get` at offset 0, else (or when
/// `get` has nothing) the nearest `sample_primvar`.
pub(crate) fn primvar_value(
    prim: &LegacyPrimDataSource,
    name: Token,
    shutter_offset: f32,
) -> Value {
    let (delegate, id) = (prim.delegate(), prim.id());
    if shutter_offset == 0.0 {
        let value = delegate.get(id, name);
        if !value.is_empty() {
            return value;
        }
    }
    nearest(&delegate.sample_primvar(id, name), shutter_offset).unwrap_or_default()
}

/// The indices of the indexed primvar `name` of `prim` (`indexed_primvar`; empty when the
/// delegate has none).
pub(crate) fn primvar_indices(prim: &LegacyPrimDataSource, name: Token) -> Value {
    Value::IntArray(
        prim.delegate()
            .indexed_primvar(prim.id(), name)
            .map(|(_, i)| i)
            .unwrap_or_else(|| Arc::from(Vec::new())),
    )
}

impl SampledDataSource for Primvar {
    fn value(&self, shutter_offset: f32) -> Value {
        primvar_value(&self.prim, self.descriptor.name, shutter_offset)
    }

    fn value_kind(&self) -> Option<ValueKind> {
        None
    }

    fn sample_times(&self, start: f32, end: f32) -> Option<SampleTimes> {
        let times: Vec<f32> = self
            .prim
            .delegate()
            .sample_primvar(self.prim.id(), self.descriptor.name)
            .into_iter()
            .map(|(t, _)| t)
            .collect();
        contributing_sample_times(&times, start, end)
    }
}

/// An indexed primvar: `indexed_primvar` on each read of its values or its indices.
fn indexed_primvar(prim: PrimHandle, descriptor: &PrimvarDescriptor) -> ContainerHandle {
    let name = descriptor.name;
    let indices = prim.clone();
    PrimvarSchema::builder()
        .interpolation(descriptor.interpolation)
        .role(descriptor.role)
        .indexed_primvar_value(DelegateValue::uniform(None, move || {
            prim.delegate
                .indexed_primvar(&prim.id, name)
                .map(|(v, _)| v)
                .unwrap_or_default()
        }))
        .indices(DelegateValue::uniform(
            Some(ValueKind::IntArray),
            move || primvar_indices(&indices, name),
        ))
        .build()
}
