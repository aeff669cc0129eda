//! The standard filtering scene indices, one module each, and the registry that chains them
//! per renderer. Each takes an input scene index, observes it through a
//! [`FilterInput`](crate::scene_index::filter_input::FilterInput) and presents a transformed
//! scene with the notices that transformation implies.
//!
//! | module | what it does |
//! |---|---|
//! | [`flattening`] | world transforms (f64 or f32), inherited visibility, purpose, constant primvars and material bindings |
//! | [`dependency_forwarding`] | `__dependencies`: dirtying a prim dirties the prims that depend on it |
//! | [`merging`] | several inputs as one scene, strongest first |
//! | [`prefixing`] | an input moved under a path prefix |
//! | [`notice_batching`] | notices held during bulk edits, sent consolidated |
//! | [`implicit_surface`] | cubes, spheres, cylinders, cones and capsules tessellated to meshes |
//! | [`registry`] | per-renderer filter chains |

pub mod dependency_forwarding;
pub mod flattening;
pub mod implicit_surface;
pub mod merging;
pub mod notice_batching;
pub mod prefixing;
pub mod registry;
