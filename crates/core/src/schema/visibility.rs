//! The `visibility` schema.

crate::schema::schema! {
    /// `visibility/visibility`: false hides the prim (and, once flattened, its descendants).
    VisibilitySchema, VisibilitySchemaBuilder, locator [visibility];
    /// Whether the prim is visible.
    visibility: sampled<bool> = visibility,
}
