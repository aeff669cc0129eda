//! Schemas: small typed views over untyped containers.
//!
//! A schema wraps a [`ContainerHandle`] and gives each field a typed getter. A getter returns
//! `None` when the field is missing **or has the wrong type** (a field declared as a matrix
//! that holds a double is treated as absent, never converted). Each top-level schema knows its
//! default locator on a prim (`XformSchema::default_locator()` is `xform`) and has a builder
//! that makes a retained container.
//!
//! ```
//! use glam::DMat4;
//! use hydra_core::schema::XformSchema;
//!
//! let xform = XformSchema::builder()
//!     .matrix(DMat4::from_translation(glam::DVec3::new(1.0, 2.0, 3.0)))
//!     .reset_xform_stack(false)
//!     .build();
//! let schema = XformSchema::new(xform);
//! let matrix = schema.matrix().unwrap().value(0.0).unwrap();
//! assert_eq!(matrix.w_axis.x, 1.0);
//! assert_eq!(XformSchema::default_locator().to_string(), "xform");
//! ```

pub mod basis_curves;
pub mod camera;
pub mod dependencies;
pub mod extent;
pub mod instancing;
pub mod light;
pub mod material;
pub mod material_bindings;
pub mod mesh;
pub mod primvars;
pub mod purpose;
pub mod visibility;
pub mod xform;

pub use basis_curves::{BasisCurvesSchema, BasisCurvesTopologySchema};
pub use camera::CameraSchema;
pub use dependencies::{DependenciesSchema, DependencySchema};
pub use extent::ExtentSchema;
pub use instancing::{InstancedBySchema, InstancerTopologySchema};
pub use light::LightSchema;
pub use material::{
    MaterialConnectionSchema, MaterialNetworkSchema, MaterialNodeSchema, MaterialSchema,
};
pub use material_bindings::{MaterialBindingSchema, MaterialBindingsSchema};
pub use mesh::{MeshSchema, MeshTopologySchema};
pub use primvars::{PrimvarSchema, PrimvarsSchema};
pub use purpose::PurposeSchema;
pub use visibility::VisibilitySchema;
pub use xform::XformSchema;

use crate::data_source::retained::RetainedSampled;
use crate::data_source::{ContainerHandle, DataSource, SampledHandle, TypedSampled, VectorHandle};
use crate::value::ValueType;

/// Anything a schema builder accepts for a field: a data source of any kind, or a plain value
/// (stored as a constant retained data source).
pub trait IntoDataSource {
    /// The data source to store.
    fn into_data_source(self) -> DataSource;
}

impl IntoDataSource for DataSource {
    fn into_data_source(self) -> DataSource {
        self
    }
}

impl IntoDataSource for ContainerHandle {
    fn into_data_source(self) -> DataSource {
        DataSource::Container(self)
    }
}

impl IntoDataSource for VectorHandle {
    fn into_data_source(self) -> DataSource {
        DataSource::Vector(self)
    }
}

impl IntoDataSource for SampledHandle {
    fn into_data_source(self) -> DataSource {
        DataSource::Sampled(self)
    }
}

impl<T: ValueType> IntoDataSource for TypedSampled<T> {
    fn into_data_source(self) -> DataSource {
        DataSource::Sampled(self.source().clone())
    }
}

impl<T: ValueType> IntoDataSource for T {
    fn into_data_source(self) -> DataSource {
        RetainedSampled::data_source(self.into_value())
    }
}

/// Defines a schema view, its typed getters and its builder.
///
/// Field kinds: `sampled<T>` (a [`TypedSampled<T>`]), `untyped` (a sampled data source of any
/// kind), `container<S>` (a nested schema `S`), `vector` and `any`.
macro_rules! schema {
    (
        $(#[$doc:meta])*
        $name:ident, $builder:ident $(, locator [$($loc:ident),+])?;
        $( $(#[$fdoc:meta])* $field:ident : $kind:ident $(<$ty:ty>)? = $token:ident ),* $(,)?
    ) => {
        $(#[$doc])*
        #[derive(Clone)]
        pub struct $name {
            container: $crate::data_source::ContainerHandle,
        }

        impl $name {
            /// Views `container` through this schema.
            pub fn new(container: $crate::data_source::ContainerHandle) -> Self {
                Self { container }
            }

            /// The viewed container.
            pub fn container(&self) -> &$crate::data_source::ContainerHandle {
                &self.container
            }

            /// A builder of a retained container with this schema's fields.
            pub fn builder() -> $builder {
                $builder::default()
            }

            $(
                /// Where this schema lives on a prim.
                pub fn default_locator() -> $crate::locator::Locator {
                    $crate::locator::Locator::new(&[$($crate::tokens::tokens().$loc),+])
                }

                /// The schema on the prim container `prim`, if a container is at the default
                /// locator.
                pub fn from_prim(prim: &$crate::data_source::ContainerHandle) -> Option<Self> {
                    let found = $crate::data_source::locate(prim, &Self::default_locator())?;
                    found.as_container().cloned().map(Self::new)
                }
            )?

            $( $crate::schema::schema!(@getter $(#[$fdoc])* $field $kind $(<$ty>)? $token); )*
        }

        #[doc = concat!("Builds a retained container for [`", stringify!($name), "`]; unset fields are absent.")]
        #[derive(Clone, Default)]
        pub struct $builder {
            entries: Vec<($crate::token::Token, $crate::data_source::DataSource)>,
        }

        impl $builder {
            $(
                $(#[$fdoc])*
                pub fn $field(mut self, value: impl $crate::schema::IntoDataSource) -> Self {
                    self.entries.push(($crate::tokens::tokens().$token, value.into_data_source()));
                    self
                }
            )*

            /// The retained container.
            pub fn build(self) -> $crate::data_source::ContainerHandle {
                $crate::data_source::retained::RetainedContainer::handle(self.entries)
            }
        }
    };
    (@getter $(#[$fdoc:meta])* $field:ident sampled <$ty:ty> $token:ident) => {
        $(#[$fdoc])*
        pub fn $field(&self) -> Option<$crate::data_source::TypedSampled<$ty>> {
            let child = self.container.get($crate::tokens::tokens().$token)?;
            $crate::data_source::TypedSampled::from_data_source(&child)
        }
    };
    (@getter $(#[$fdoc:meta])* $field:ident untyped $token:ident) => {
        $(#[$fdoc])*
        pub fn $field(&self) -> Option<$crate::data_source::SampledHandle> {
            self.container.get($crate::tokens::tokens().$token)?.as_sampled().cloned()
        }
    };
    (@getter $(#[$fdoc:meta])* $field:ident container <$ty:ty> $token:ident) => {
        $(#[$fdoc])*
        pub fn $field(&self) -> Option<$ty> {
            self.container.get($crate::tokens::tokens().$token)?.as_container().cloned().map(<$ty>::new)
        }
    };
    (@getter $(#[$fdoc:meta])* $field:ident vector $token:ident) => {
        $(#[$fdoc])*
        pub fn $field(&self) -> Option<$crate::data_source::VectorHandle> {
            self.container.get($crate::tokens::tokens().$token)?.as_vector().cloned()
        }
    };
    (@getter $(#[$fdoc:meta])* $field:ident any $token:ident) => {
        $(#[$fdoc])*
        pub fn $field(&self) -> Option<$crate::data_source::DataSource> {
            self.container.get($crate::tokens::tokens().$token)
        }
    };
}

/// Defines a schema over a container whose children are all of one element schema, keyed by
/// name (`primvars`, `materialBindings`, `__dependencies`, `material`).
macro_rules! map_schema {
    (
        $(#[$doc:meta])*
        $name:ident, $builder:ident, locator [$($loc:ident),+], element $element:ident, get $getter:ident;
    ) => {
        $(#[$doc])*
        #[derive(Clone)]
        pub struct $name {
            container: $crate::data_source::ContainerHandle,
        }

        impl $name {
            /// Views `container` through this schema.
            pub fn new(container: $crate::data_source::ContainerHandle) -> Self {
                Self { container }
            }

            /// The viewed container.
            pub fn container(&self) -> &$crate::data_source::ContainerHandle {
                &self.container
            }

            /// Where this schema lives on a prim.
            pub fn default_locator() -> $crate::locator::Locator {
                $crate::locator::Locator::new(&[$($crate::tokens::tokens().$loc),+])
            }

            /// The schema on the prim container `prim`, if a container is at the default locator.
            pub fn from_prim(prim: &$crate::data_source::ContainerHandle) -> Option<Self> {
                let found = $crate::data_source::locate(prim, &Self::default_locator())?;
                found.as_container().cloned().map(Self::new)
            }

            /// The element names.
            pub fn names(&self) -> $crate::data_source::Names {
                self.container.names()
            }

            #[doc = concat!("The element called `name`, if it is a container.")]
            pub fn $getter(&self, name: $crate::token::Token) -> Option<$element> {
                self.container.get(name)?.as_container().cloned().map($element::new)
            }

            /// A builder of a retained container of elements.
            pub fn builder() -> $builder {
                $builder::default()
            }
        }

        #[doc = concat!("Builds a retained container for [`", stringify!($name), "`].")]
        #[derive(Clone, Default)]
        pub struct $builder {
            entries: Vec<($crate::token::Token, $crate::data_source::DataSource)>,
        }

        impl $builder {
            /// Adds (or replaces) the element called `name`.
            pub fn $getter(mut self, name: $crate::token::Token, element: $crate::data_source::ContainerHandle) -> Self {
                self.entries.push((name, $crate::data_source::DataSource::Container(element)));
                self
            }

            /// The retained container.
            pub fn build(self) -> $crate::data_source::ContainerHandle {
                $crate::data_source::retained::RetainedContainer::handle(self.entries)
            }
        }
    };
}

pub(crate) use {map_schema, schema};
