//! The `mesh` schema and its topology, and the legacy API's view of that topology.

use crate::data_source::ContainerDataSource;
use crate::legacy::MeshTopology;
use crate::sync::Arc;
use crate::token::Token;
use crate::tokens::tokens;
use crate::value::ValueType;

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

/// The mesh topology at `mesh` below `prim`, as the legacy API hands it out, read field by
/// field: [`ContainerDataSource::sample_mesh_topology`]'s default, and what an override must
/// agree with.
///
/// The five fields are read together through [`ContainerDataSource::sample_fields`] at
/// shutter offset 0. As in Hydra's `HdSceneIndexAdapterSceneDelegate`, a topology needs both
/// its counts and its indices (`None` without either); a missing or empty scheme is `none`, a
/// missing or empty orientation `rightHanded`, missing holes none.
pub fn topology_from_fields<C: ContainerDataSource + ?Sized>(prim: &C) -> Option<MeshTopology> {
    let t = tokens();
    let (mut counts, mut indices, mut holes) = (None, None, None);
    let (mut orientation, mut scheme) = (None, None);
    prim.sample_fields(
        &[t.mesh],
        &[
            &[t.topology, t.face_vertex_counts],
            &[t.topology, t.face_vertex_indices],
            &[t.topology, t.hole_indices],
            &[t.topology, t.orientation],
            &[t.subdivision_scheme],
        ],
        0.0,
        &mut |field, value| match field {
            0 => counts = Arc::<[i32]>::take(value),
            1 => indices = Arc::<[i32]>::take(value),
            2 => holes = Arc::<[i32]>::take(value),
            3 => orientation = Token::take(value),
            _ => scheme = Token::take(value),
        },
    );
    let or = |token: Option<Token>, default: Token| match token {
        Some(token) if !token.is_empty() => token,
        _ => default,
    };
    Some(MeshTopology {
        scheme: or(scheme, t.none),
        orientation: or(orientation, t.right_handed),
        face_vertex_counts: counts?,
        face_vertex_indices: indices?,
        hole_indices: holes.unwrap_or_default(),
    })
}
