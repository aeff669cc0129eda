//! The `mesh` schema and its topology.

use crate::sync::Arc;
use crate::token::Token;

crate::schema::schema! {
    /// `mesh`: topology, subdivision scheme and tags, double-sidedness.
    MeshSchema, MeshSchemaBuilder, locator [mesh];
    /// The face topology.
    topology: container<MeshTopologySchema> = topology,
    /// `catmullClark`, `loop`, `bilinear` or `none`.
    subdivision_scheme: sampled<Token> = subdivision_scheme,
    /// Creases, corners and interpolation rules (kept as an opaque container).
    subdivision_tags: any = subdivision_tags,
    /// Whether both sides of each face render.
    double_sided: sampled<bool> = double_sided,
}

crate::schema::schema! {
    /// `mesh/topology`: face vertex counts and indices, holes, orientation.
    MeshTopologySchema, MeshTopologySchemaBuilder, locator [mesh, topology];
    /// Vertices per face.
    face_vertex_counts: sampled<Arc<[i32]>> = face_vertex_counts,
    /// Point index of each face vertex.
    face_vertex_indices: sampled<Arc<[i32]>> = face_vertex_indices,
    /// Faces that are holes.
    hole_indices: sampled<Arc<[i32]>> = hole_indices,
    /// `rightHanded` (the default when absent) or `leftHanded`.
    orientation: sampled<Token> = orientation,
}
