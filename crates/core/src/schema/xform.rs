//! The `xform` schema: a prim's transform.

crate::schema::schema! {
    /// `xform`: `matrix` (local to parent, or to world once flattened) and `resetXformStack`
    /// (true when the matrix does not compose with the parent's).
    XformSchema, XformSchemaBuilder, locator [xform];
    /// The matrix, USD's numbers in glam order (see the crate docs).
    matrix: transform = matrix,
    /// True when the matrix ignores the parent transform.
    reset_xform_stack: sampled<bool> = reset_xform_stack,
}
