//! The `extent` schema.

use glam::DVec3;

crate::schema::schema! {
    /// `extent`: the local-space bounding box.
    ExtentSchema, ExtentSchemaBuilder, locator [extent];
    /// The minimum corner.
    min: sampled<DVec3> = min,
    /// The maximum corner.
    max: sampled<DVec3> = max,
}
