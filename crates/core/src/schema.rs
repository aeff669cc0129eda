//! Schemas: small typed views over untyped containers.
//!
//! A schema wraps a [`ContainerHandle`] and gives each field a typed getter. A getter returns
//! `None` when the field is missing **or has the wrong type** (a field declared as a matrix
//! that holds a double is treated as absent, never converted). Each top-level schema knows its
//! default locator on a prim (`XformSchema::default_locator()` is `xform`) and has a builder
//! that makes a retained container. Such a schema also has a [`Reader`] (`XformSchema::read`):
//! its sampled fields read straight from the prim container by locator, with no counted
//! handle per level, the read to use for a value at an offset; the view is for what only a
//! handle gives (sample times, a data source to keep, nested containers).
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
//!
//! let prim = hydra_core::data_source::retained::RetainedContainer::handle([(
//!     hydra_core::tokens::tokens().xform,
//!     hydra_core::data_source::DataSource::Container(schema.container().clone()),
//! )]);
//! assert_eq!(XformSchema::read(&prim).matrix(0.0), Some(matrix));
//! assert_eq!(XformSchema::read(&prim).reset_xform_stack(0.0), Some(false));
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

use std::marker::PhantomData;

use crate::data_source::retained::RetainedSampled;
use crate::data_source::{ContainerHandle, DataSource, SampledHandle, TypedSampled, VectorHandle};
use crate::value::ValueType;

/// The value of type `T` at `locator` on `prim` at `shutter_offset`, through the prim's
/// locator-addressed read ([`crate::data_source::ContainerDataSource::sample_at`]); `None`
/// when the field is missing or holds another kind (never converted), as a schema getter.
pub fn value_at<T: ValueType>(
    prim: &ContainerHandle,
    locator: &[crate::token::Token],
    shutter_offset: f32,
) -> Option<T> {
    T::take_some(prim.sample_at(locator, shutter_offset))
}

/// A schema's fields on one prim container, each read by its whole locator (the schema's
/// place on the prim and the field's name) through
/// [`ContainerDataSource::sample_at`](crate::data_source::ContainerDataSource::sample_at): no
/// handle is taken per level, where the view ([`XformSchema::from_prim`] then
/// [`XformSchema::matrix`]) takes one for the schema's container and one for the field. A
/// container that can answer a field itself (a legacy prim's matrix is one delegate call, a
/// flattened prim's its resolver's) does so. Made by each located schema's `read`; its getters
/// are the view's sampled fields, typed the same, taking the shutter offset.
///
/// ```
/// use glam::DMat4;
/// use hydra_core::data_source::{DataSource, retained::RetainedContainer};
/// use hydra_core::schema::XformSchema;
/// use hydra_core::tokens::tokens;
///
/// let xform = XformSchema::builder().matrix(DMat4::from_scale(glam::DVec3::splat(2.0))).build();
/// let prim = RetainedContainer::handle([(tokens().xform, DataSource::Container(xform))]);
/// let read = XformSchema::read(&prim);
/// assert_eq!(read.matrix(0.0).unwrap().x_axis.x, 2.0);
/// assert_eq!(read.reset_xform_stack(0.0), None);
/// ```
pub struct Reader<'a, S> {
    prim: &'a ContainerHandle,
    schema: PhantomData<fn() -> S>,
}

// By hand: a derive would ask `S: Copy`, and the reader holds no `S`.
impl<S> Clone for Reader<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S> Copy for Reader<'_, S> {}

impl<'a, S> Reader<'a, S> {
    #[inline]
    fn new(prim: &'a ContainerHandle) -> Self {
        Self {
            prim,
            schema: PhantomData,
        }
    }

    /// The prim container read.
    pub fn prim(&self) -> &'a ContainerHandle {
        self.prim
    }
}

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

impl IntoDataSource for crate::value::Value {
    fn into_data_source(self) -> DataSource {
        RetainedSampled::data_source(self)
    }
}

impl<T: ValueType> IntoDataSource for T {
    fn into_data_source(self) -> DataSource {
        RetainedSampled::data_source(self.into_value())
    }
}

/// The part every schema shares: the view struct, `new`, `container`, `builder` and, for
/// schemas with a fixed place on a prim, `default_locator` and `from_prim`.
macro_rules! schema_common {
    ($(#[$doc:meta])* $name:ident, $builder:ident $(, [$($loc:ident),+])?) => {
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

            /// A builder of a retained container for this schema.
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
                    // Walks the locator's tokens directly and moves each level's handle out of
                    // its lookup: this runs on every schema read, and every handle cloned and
                    // dropped is two atomic operations.
                    let mut tokens = [$($crate::tokens::tokens().$loc),+].into_iter();
                    let first = tokens.next()?;
                    let mut container = prim.get(first)?.into_container()?;
                    for token in tokens {
                        container = container.get(token)?.into_container()?;
                    }
                    Some(Self::new(container))
                }
            )?
        }

        #[doc = concat!("Builds a retained container for [`", stringify!($name), "`]; unset fields are absent.")]
        #[derive(Clone, Default)]
        pub struct $builder {
            entries: Vec<($crate::token::Token, $crate::data_source::DataSource)>,
        }

        impl $builder {
            /// The retained container.
            pub fn build(self) -> $crate::data_source::ContainerHandle {
                $crate::data_source::retained::RetainedContainer::handle(self.entries)
            }
        }
    };
}

/// Defines a schema view, its typed getters and its builder.
///
/// Field kinds: `sampled<T>` (a [`TypedSampled<T>`]), `transform` (`xform/matrix` only: a
/// `sampled<DMat4>` whose reader is the container's transform group read), `untyped` (a sampled data source of any
/// kind), `container<S>` (a nested schema `S`), `vector` and `any`.
macro_rules! schema {
    (
        $(#[$doc:meta])*
        $name:ident, $builder:ident, locator $locator:tt;
        $( $(#[$fdoc:meta])* $field:ident : $kind:ident $(<$ty:ty>)? = $token:ident ),* $(,)?
    ) => {
        $crate::schema::schema!(
            @view $(#[$doc])* $name, $builder, locator $locator;
            $( $(#[$fdoc])* $field : $kind $(<$ty>)? = $token ),*
        );

        impl $name {
            /// This schema's fields on the prim container `prim`, each read by its locator.
            #[inline]
            pub fn read(prim: &$crate::data_source::ContainerHandle) -> $crate::schema::Reader<'_, Self> {
                $crate::schema::Reader::new(prim)
            }
        }

        impl $crate::schema::Reader<'_, $name> {
            $( $crate::schema::schema!(@reader $locator $(#[$fdoc])* $field $kind $(<$ty>)? $token); )*
        }
    };
    (
        $(#[$doc:meta])*
        $name:ident, $builder:ident;
        $( $(#[$fdoc:meta])* $field:ident : $kind:ident $(<$ty:ty>)? = $token:ident ),* $(,)?
    ) => {
        $crate::schema::schema!(
            @view $(#[$doc])* $name, $builder;
            $( $(#[$fdoc])* $field : $kind $(<$ty>)? = $token ),*
        );
    };
    (
        @view $(#[$doc:meta])*
        $name:ident, $builder:ident $(, locator [$($loc:ident),+])?;
        $( $(#[$fdoc:meta])* $field:ident : $kind:ident $(<$ty:ty>)? = $token:ident ),*
    ) => {
        $crate::schema::schema_common!($(#[$doc])* $name, $builder $(, [$($loc),+])?);

        impl $name {
            $( $crate::schema::schema!(@getter $(#[$fdoc])* $field $kind $(<$ty>)? $token); )*
        }

        impl $builder {
            $(
                $(#[$fdoc])*
                pub fn $field(mut self, value: impl $crate::schema::IntoDataSource) -> Self {
                    self.entries.push(($crate::tokens::tokens().$token, value.into_data_source()));
                    self
                }
            )*
        }
    };
    (@reader [$($loc:ident),+] $(#[$fdoc:meta])* $field:ident sampled <$ty:ty> $token:ident) => {
        $(#[$fdoc])*
        ///
        /// Read at `shutter_offset` by the field's locator; `None` when it is missing or holds
        /// another kind.
        #[inline]
        pub fn $field(&self, shutter_offset: f32) -> Option<$ty> {
            let t = $crate::tokens::tokens();
            $crate::schema::value_at(self.prim, &[$(t.$loc),+, t.$token], shutter_offset)
        }
    };
    (@reader [xform] $(#[$fdoc:meta])* $field:ident transform matrix) => {
        $(#[$fdoc])*
        ///
        /// Read at `shutter_offset` with the container's transform group read
        /// ([`sample_transform`](crate::data_source::ContainerDataSource::sample_transform)),
        /// which answers as the field's locator would: a flattened prim hands over its world
        /// matrix as it is, not inside a `Value`.
        #[inline]
        pub fn $field(&self, shutter_offset: f32) -> Option<glam::DMat4> {
            self.prim.sample_transform(shutter_offset)
        }
    };
    // The group read answers `xform/matrix` alone: a `transform` field anywhere else would
    // read the transform's matrix under its name.
    (@reader $locator:tt $(#[$fdoc:meta])* $field:ident transform $token:ident) => {
        compile_error!("a `transform` field is `xform/matrix`; declare any other matrix `sampled<DMat4>`");
    };
    // A container, vector, any-kind or untyped field has no typed value to read: its reader
    // is its own schema's (`MeshTopologySchema::read` for `mesh/topology`), or the view.
    (@reader $locator:tt $(#[$fdoc:meta])* $field:ident $kind:ident $(<$ty:ty>)? $token:ident) => {};
    (@getter $(#[$fdoc:meta])* $field:ident sampled <$ty:ty> $token:ident) => {
        $(#[$fdoc])*
        pub fn $field(&self) -> Option<$crate::data_source::TypedSampled<$ty>> {
            let child = self.container.get($crate::tokens::tokens().$token)?;
            $crate::data_source::TypedSampled::new(child.into_sampled()?)
        }
    };
    (@getter $(#[$fdoc:meta])* $field:ident transform $token:ident) => {
        $crate::schema::schema!(@getter $(#[$fdoc])* $field sampled<glam::DMat4> $token);
    };
    (@getter $(#[$fdoc:meta])* $field:ident untyped $token:ident) => {
        $(#[$fdoc])*
        pub fn $field(&self) -> Option<$crate::data_source::SampledHandle> {
            self.container.get($crate::tokens::tokens().$token)?.into_sampled()
        }
    };
    (@getter $(#[$fdoc:meta])* $field:ident container <$ty:ty> $token:ident) => {
        $(#[$fdoc])*
        pub fn $field(&self) -> Option<$ty> {
            self.container.get($crate::tokens::tokens().$token)?.into_container().map(<$ty>::new)
        }
    };
    (@getter $(#[$fdoc:meta])* $field:ident vector $token:ident) => {
        $(#[$fdoc])*
        pub fn $field(&self) -> Option<$crate::data_source::VectorHandle> {
            self.container.get($crate::tokens::tokens().$token)?.into_vector()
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
        $crate::schema::schema_common!($(#[$doc])* $name, $builder, [$($loc),+]);

        impl $name {
            /// The element names.
            pub fn names(&self) -> $crate::data_source::Names {
                self.container.names()
            }

            /// The element called `name`, if it is a container.
            pub fn $getter(&self, name: $crate::token::Token) -> Option<$element> {
                self.container.get(name)?.into_container().map($element::new)
            }
        }

        impl $builder {
            /// Adds (or replaces) the element called `name`.
            pub fn $getter(mut self, name: $crate::token::Token, element: $crate::data_source::ContainerHandle) -> Self {
                self.entries.push((name, $crate::data_source::DataSource::Container(element)));
                self
            }
        }
    };
}

pub(crate) use {map_schema, schema, schema_common};

#[cfg(test)]
mod tests {
    use glam::{DMat4, DVec3, Vec2, Vec3};

    use super::*;
    use crate::data_source::locate;
    use crate::data_source::retained::{RetainedContainer, RetainedMultiSampled, RetainedVector};
    use crate::locator::Locator;
    use crate::path::Path;
    use crate::sync::Arc;
    use crate::testing::t;
    use crate::token::Token;
    use crate::tokens::tokens;
    use crate::value::Value;

    fn prim(entries: Vec<(Token, ContainerHandle)>) -> ContainerHandle {
        RetainedContainer::handle(
            entries
                .into_iter()
                .map(|(n, c)| (n, DataSource::Container(c))),
        )
    }

    #[test]
    fn default_locators() {
        let printed = [
            XformSchema::default_locator(),
            MeshSchema::default_locator(),
            MeshTopologySchema::default_locator(),
            BasisCurvesTopologySchema::default_locator(),
            PrimvarsSchema::default_locator(),
            MaterialBindingsSchema::default_locator(),
            MaterialSchema::default_locator(),
            VisibilitySchema::default_locator(),
            PurposeSchema::default_locator(),
            ExtentSchema::default_locator(),
            CameraSchema::default_locator(),
            LightSchema::default_locator(),
            InstancedBySchema::default_locator(),
            InstancerTopologySchema::default_locator(),
            DependenciesSchema::default_locator(),
        ]
        .map(|l| l.to_string());
        assert_eq!(
            printed,
            [
                "xform",
                "mesh",
                "mesh/topology",
                "basisCurves/topology",
                "primvars",
                "materialBindings",
                "material",
                "visibility",
                "purpose",
                "extent",
                "camera",
                "light",
                "instancedBy",
                "instancerTopology",
                "__dependencies",
            ]
        );
    }

    #[test]
    fn missing_and_wrong_typed_fields_are_none() {
        let xform = XformSchema::builder().matrix(1.0_f64).build();
        let schema = XformSchema::new(xform);
        assert!(schema.matrix().is_none(), "a double is not a matrix");
        assert!(schema.reset_xform_stack().is_none());
        let prim_with_value =
            RetainedContainer::handle([(tokens().xform, RetainedSampled::data_source(3))]);
        assert!(
            XformSchema::from_prim(&prim_with_value).is_none(),
            "xform must be a container"
        );
        assert!(XformSchema::from_prim(&RetainedContainer::empty()).is_none());
    }

    #[test]
    fn mesh_and_curves_topology() {
        let topology = MeshTopologySchema::builder()
            .face_vertex_counts(Arc::<[i32]>::from(vec![4, 4]))
            .face_vertex_indices(Arc::<[i32]>::from(vec![0, 1, 2, 3, 4, 5, 6, 7]))
            .orientation(tokens().left_handed)
            .build();
        let mesh = MeshSchema::builder()
            .topology(topology)
            .subdivision_scheme(tokens().catmull_clark)
            .double_sided(true)
            .build();
        let data = prim(vec![(tokens().mesh, mesh)]);
        let topology = MeshTopologySchema::from_prim(&data).expect("nested default locator");
        assert_eq!(
            topology
                .face_vertex_counts()
                .unwrap()
                .value(0.0)
                .unwrap()
                .as_ref(),
            &[4, 4]
        );
        assert!(topology.hole_indices().is_none());
        let mesh = MeshSchema::from_prim(&data).unwrap();
        assert_eq!(
            mesh.subdivision_scheme().unwrap().value(0.0),
            Ok(tokens().catmull_clark)
        );
        assert_eq!(mesh.double_sided().unwrap().value(0.0), Ok(true));
        assert_eq!(
            mesh.topology().unwrap().orientation().unwrap().value(0.0),
            Ok(tokens().left_handed)
        );

        let curves = BasisCurvesSchema::builder()
            .topology(
                BasisCurvesTopologySchema::builder()
                    .curve_vertex_counts(Arc::<[i32]>::from(vec![4]))
                    .basis(tokens().bezier)
                    .type_(tokens().cubic)
                    .wrap(tokens().nonperiodic)
                    .build(),
            )
            .build();
        let data = prim(vec![(tokens().basis_curves, curves)]);
        let topology = BasisCurvesTopologySchema::from_prim(&data).unwrap();
        assert_eq!(topology.type_().unwrap().value(0.0), Ok(tokens().cubic));
        assert!(topology.curve_indices().is_none());
    }

    #[test]
    fn primvars_plain_indexed_and_de_indexed() {
        let plain = PrimvarSchema::builder()
            .primvar_value(Arc::<[Vec3]>::from(vec![Vec3::ZERO, Vec3::ONE]))
            .interpolation(tokens().vertex)
            .role(tokens().point)
            .build();
        let indexed = PrimvarSchema::builder()
            .indexed_primvar_value(Arc::<[Vec3]>::from(vec![Vec3::X, Vec3::Y]))
            .indices(Arc::<[i32]>::from(vec![1, 1, 0]))
            .interpolation(tokens().face_varying)
            .build();
        let broken = PrimvarSchema::builder()
            .indexed_primvar_value(Arc::<[Vec3]>::from(vec![Vec3::X]))
            .indices(Arc::<[i32]>::from(vec![0, 5]))
            .build();
        let primvars = PrimvarsSchema::builder()
            .primvar(tokens().points, plain)
            .primvar(tokens().display_color, indexed)
            .primvar(t("broken"), broken)
            .build();
        let data = prim(vec![(tokens().primvars, primvars)]);
        let primvars = PrimvarsSchema::from_prim(&data).unwrap();
        assert_eq!(
            primvars.names().as_slice(),
            &[tokens().points, tokens().display_color, t("broken")]
        );

        let points = primvars.primvar(tokens().points).unwrap();
        assert!(!points.is_indexed());
        assert_eq!(
            points.value().unwrap().value(0.0),
            Value::from(vec![Vec3::ZERO, Vec3::ONE])
        );
        assert_eq!(
            points.indexed_value().unwrap().value(0.0),
            Value::from(vec![Vec3::ZERO, Vec3::ONE])
        );
        assert_eq!(
            points.interpolation().unwrap().value(0.0),
            Ok(tokens().vertex)
        );

        let color = primvars.primvar(tokens().display_color).unwrap();
        assert!(color.is_indexed());
        assert_eq!(
            color.value().unwrap().value(0.0),
            Value::from(vec![Vec3::Y, Vec3::Y, Vec3::X])
        );
        assert_eq!(
            color.indexed_value().unwrap().value(0.0),
            Value::from(vec![Vec3::X, Vec3::Y])
        );
        assert_eq!(
            color.indices().unwrap().value(0.0).unwrap().as_ref(),
            &[1, 1, 0]
        );

        let broken = primvars.primvar(t("broken")).unwrap();
        assert_eq!(broken.value().unwrap().value(0.0), Value::Empty);
        assert_eq!(
            broken.compute_value(0.0).unwrap_err().to_string(),
            "index 5 at position 1 is out of range for 1 values"
        );
        assert!(primvars.primvar(t("absent")).is_none());
    }

    #[test]
    fn de_indexed_sample_times_merge_values_and_indices() {
        let values: SampledHandle = Arc::new(
            RetainedMultiSampled::new(vec![
                (0.0, Value::from(vec![1.0_f32, 2.0])),
                (0.5, Value::from(vec![3.0_f32, 4.0])),
            ])
            .unwrap(),
        );
        let primvar = PrimvarSchema::new(
            PrimvarSchema::builder()
                .indexed_primvar_value(values)
                .indices(Arc::<[i32]>::from(vec![1, 0]))
                .build(),
        );
        let value = primvar.value().unwrap();
        assert_eq!(
            value.sample_times(0.0, 0.5).unwrap().as_slice(),
            &[0.0, 0.5]
        );
        assert_eq!(value.value(0.5), Value::from(vec![4.0_f32, 3.0]));
    }

    #[test]
    fn material_bindings_fall_back_to_all_purpose() {
        let bindings = MaterialBindingsSchema::builder()
            .binding(
                tokens().empty,
                MaterialBindingSchema::builder()
                    .path(Path::parse("/Looks/Red").unwrap())
                    .build(),
            )
            .binding(
                tokens().preview,
                MaterialBindingSchema::builder()
                    .path(Path::parse("/Looks/Preview").unwrap())
                    .binding_strength(tokens().stronger_than_descendants)
                    .build(),
            )
            .build();
        let schema = MaterialBindingsSchema::new(bindings);
        let path_of = |b: MaterialBindingSchema| b.path().unwrap().value(0.0).unwrap().to_string();
        assert_eq!(
            path_of(schema.resolved_binding(tokens().full).unwrap()),
            "/Looks/Red"
        );
        assert_eq!(
            path_of(schema.resolved_binding(tokens().preview).unwrap()),
            "/Looks/Preview"
        );
        assert!(schema.binding(tokens().full).is_none());
        assert!(
            schema
                .binding(tokens().preview)
                .unwrap()
                .is_stronger_than_descendants()
        );
        assert!(
            !schema
                .binding(tokens().empty)
                .unwrap()
                .is_stronger_than_descendants()
        );
        let all_purpose =
            Locator::new(&[tokens().material_bindings, tokens().empty, tokens().path]);
        let data = prim(vec![(
            tokens().material_bindings,
            schema.container().clone(),
        )]);
        assert!(
            locate(&data, &all_purpose).is_some(),
            "the empty token addresses the all-purpose binding"
        );
    }

    #[test]
    fn material_network() {
        let node = MaterialNodeSchema::builder()
            .node_identifier(t("UsdPreviewSurface"))
            .parameters(RetainedContainer::handle([(
                t("diffuseColor"),
                RetainedContainer::data_source([(
                    tokens().value,
                    RetainedSampled::data_source(Vec3::X),
                )]),
            )]))
            .input_connections(RetainedContainer::handle([(
                t("normal"),
                RetainedVector::data_source(vec![]),
            )]))
            .build();
        let network = MaterialNetworkSchema::builder()
            .nodes(RetainedContainer::handle([(
                t("Surface"),
                DataSource::Container(node),
            )]))
            .terminals(RetainedContainer::handle([(
                tokens().surface,
                DataSource::Container(
                    MaterialConnectionSchema::builder()
                        .upstream_node_path(t("Surface"))
                        .upstream_node_output_name(t("surface"))
                        .build(),
                ),
            )]))
            .build();
        let material = MaterialSchema::new(
            MaterialSchema::builder()
                .network(tokens().empty, network)
                .build(),
        );
        let network = material
            .network_for(&[t("ri")])
            .expect("falls back to the universal context");
        let terminal = network.terminal(tokens().surface).unwrap();
        let upstream = terminal.upstream_node_path().unwrap().value(0.0).unwrap();
        let node = network.node(upstream).unwrap();
        assert_eq!(
            node.node_identifier().unwrap().value(0.0),
            Ok(t("UsdPreviewSurface"))
        );
        assert_eq!(
            node.parameter_value(t("diffuseColor")).unwrap().value(0.0),
            Value::Vec3f(Vec3::X)
        );
        assert_eq!(node.input_connection(t("normal")).unwrap().len(), 0);
        assert!(network.node(t("Nope")).is_none());
    }

    #[test]
    fn visibility_purpose_extent_camera_light() {
        let data = prim(vec![
            (
                tokens().visibility,
                VisibilitySchema::builder().visibility(false).build(),
            ),
            (
                tokens().purpose,
                PurposeSchema::builder().purpose(tokens().guide).build(),
            ),
            (
                tokens().extent,
                ExtentSchema::builder()
                    .min(DVec3::splat(-1.0))
                    .max(DVec3::ONE)
                    .build(),
            ),
            (
                tokens().camera,
                CameraSchema::builder()
                    .projection(tokens().perspective)
                    .focal_length(50.0_f32)
                    .clipping_range(Vec2::new(0.1, 1000.0))
                    .shutter_open(-0.25_f64)
                    .build(),
            ),
            (
                tokens().light,
                LightSchema::builder()
                    .intensity(2.0_f32)
                    .color(Vec3::ONE)
                    .build(),
            ),
        ]);
        assert_eq!(
            VisibilitySchema::from_prim(&data)
                .unwrap()
                .visibility()
                .unwrap()
                .value(0.0),
            Ok(false)
        );
        assert_eq!(
            PurposeSchema::from_prim(&data)
                .unwrap()
                .purpose()
                .unwrap()
                .value(0.0),
            Ok(tokens().guide)
        );
        assert_eq!(
            ExtentSchema::from_prim(&data)
                .unwrap()
                .max()
                .unwrap()
                .value(0.0),
            Ok(DVec3::ONE)
        );
        let camera = CameraSchema::from_prim(&data).unwrap();
        assert_eq!(camera.focal_length().unwrap().value(0.0), Ok(50.0));
        assert_eq!(camera.shutter_open().unwrap().value(0.0), Ok(-0.25));
        assert!(camera.f_stop().is_none());
        let light = LightSchema::from_prim(&data).unwrap();
        assert_eq!(light.intensity().unwrap().value(0.0), Ok(2.0));
        assert!(light.param(tokens().color).is_some());
        assert!(light.param(t("shaping:cone:angle")).is_none());
    }

    #[test]
    fn a_reader_reads_what_the_view_reads_and_nothing_of_another_kind() {
        let moving: SampledHandle = Arc::new(
            RetainedMultiSampled::new(vec![
                (0.0, Value::from(DMat4::IDENTITY)),
                (1.0, Value::from(DMat4::from_translation(DVec3::X))),
            ])
            .unwrap(),
        );
        let data = prim(vec![
            (
                tokens().xform,
                XformSchema::builder()
                    .matrix(moving)
                    .reset_xform_stack(1.0_f64)
                    .build(),
            ),
            (
                tokens().mesh,
                MeshSchema::builder()
                    .topology(
                        MeshTopologySchema::builder()
                            .face_vertex_counts(Arc::<[i32]>::from(vec![3]))
                            .orientation(tokens().left_handed)
                            .build(),
                    )
                    .double_sided(true)
                    .build(),
            ),
            (
                tokens().camera,
                CameraSchema::builder().focal_length(35.0_f32).build(),
            ),
        ]);
        let view = XformSchema::from_prim(&data).unwrap();
        let read = XformSchema::read(&data);
        for offset in [0.0, 0.25, 0.75, 1.0] {
            assert_eq!(
                read.matrix(offset),
                view.matrix().unwrap().value(offset).ok(),
                "at {offset}"
            );
        }
        assert_eq!(
            read.matrix(0.75).unwrap().w_axis.x,
            1.0,
            "the nearest sample"
        );
        assert_eq!(read.reset_xform_stack(0.0), None, "a double is not a bool");
        assert!(Arc::ptr_eq(read.prim(), &data));

        let topology = MeshTopologySchema::read(&data);
        assert_eq!(topology.face_vertex_counts(0.0).as_deref(), Some(&[3][..]));
        assert_eq!(topology.orientation(0.0), Some(tokens().left_handed));
        assert_eq!(topology.hole_indices(0.0), None);
        assert_eq!(MeshSchema::read(&data).double_sided(0.0), Some(true));
        assert_eq!(MeshSchema::read(&data).subdivision_scheme(0.0), None);
        assert_eq!(CameraSchema::read(&data).focal_length(0.0), Some(35.0));
        assert_eq!(CameraSchema::read(&data).f_stop(0.0), None);
        assert_eq!(VisibilitySchema::read(&data).visibility(0.0), None);

        let empty = RetainedContainer::empty();
        assert_eq!(XformSchema::read(&empty).matrix(0.0), None);
        let not_a_container =
            RetainedContainer::handle([(tokens().xform, RetainedSampled::data_source(3))]);
        assert_eq!(XformSchema::read(&not_a_container).matrix(0.0), None);
    }

    #[test]
    fn instancing() {
        let prototypes: Arc<[Path]> = Arc::from(vec![
            Path::parse("/Proto/A").unwrap(),
            Path::parse("/Proto/B").unwrap(),
        ]);
        let topology = InstancerTopologySchema::builder()
            .prototypes(prototypes)
            .instance_indices(RetainedVector::handle(vec![
                RetainedSampled::data_source(Arc::<[i32]>::from(vec![0, 2])),
                RetainedSampled::data_source(Arc::<[i32]>::from(vec![1])),
            ]))
            .build();
        let schema = InstancerTopologySchema::new(topology);
        assert_eq!(schema.prototypes().unwrap().value(0.0).unwrap().len(), 2);
        assert_eq!(
            schema
                .instance_indices_for(0)
                .unwrap()
                .value(0.0)
                .unwrap()
                .as_ref(),
            &[0, 2]
        );
        assert!(schema.instance_indices_for(2).is_none());
        assert!(schema.mask().is_none());
        let by = InstancedBySchema::new(
            InstancedBySchema::builder()
                .paths(Arc::<[Path]>::from(vec![
                    Path::parse("/Instancer").unwrap(),
                ]))
                .build(),
        );
        assert_eq!(
            by.paths().unwrap().value(0.0).unwrap()[0].to_string(),
            "/Instancer"
        );
    }

    #[test]
    fn dependencies() {
        let me = Path::parse("/Geom/MyMesh").unwrap();
        let on_material = DependencySchema::builder()
            .depended_on_prim_path(Path::parse("/Materials/Metal").unwrap())
            .depended_on_data_source_locator(Locator::from_token(tokens().material))
            .affected_data_source_locator(Locator::from_token(t("resolvedMaterial")))
            .build();
        let on_self = DependencySchema::builder()
            .depended_on_data_source_locator(Locator::from_token(t("materialBinding")))
            .affected_data_source_locator(Locator::from_token(t("resolvedMaterial")))
            .build();
        let schema = DependenciesSchema::new(
            DependenciesSchema::builder()
                .dependency(t("material"), on_material)
                .dependency(t("binding"), on_self)
                .build(),
        );
        let material = schema.dependency(t("material")).unwrap();
        assert_eq!(
            material.depended_on_prim_path_or(&me).unwrap().to_string(),
            "/Materials/Metal"
        );
        assert_eq!(
            material.affected_data_source_locator().unwrap().value(0.0),
            Ok(Locator::from_token(t("resolvedMaterial")))
        );
        assert_eq!(
            schema
                .dependency(t("binding"))
                .unwrap()
                .depended_on_prim_path_or(&me),
            Some(me)
        );
    }

    #[test]
    fn builders_accept_any_data_source_kind() {
        let lazy_matrix: SampledHandle =
            RetainedSampled::handle(DMat4::from_scale(DVec3::splat(2.0)));
        let xform = XformSchema::new(XformSchema::builder().matrix(lazy_matrix.clone()).build());
        assert!(Arc::ptr_eq(xform.matrix().unwrap().source(), &lazy_matrix));
        let typed = xform.matrix().unwrap();
        let again = XformSchema::new(XformSchema::builder().matrix(typed).build());
        assert!(again.matrix().is_some());
    }
}
