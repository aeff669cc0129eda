//! The `basisCurves` schema and its topology.

use crate::sync::Arc;
use crate::token::Token;

crate::schema::schema! {
    /// `basisCurves`: curves of a basis.
    BasisCurvesSchema, BasisCurvesSchemaBuilder, locator [basis_curves];
    /// The curve topology.
    topology: container<BasisCurvesTopologySchema> = topology,
}

crate::schema::schema! {
    /// `basisCurves/topology`: counts, indices, basis, type and wrap.
    BasisCurvesTopologySchema, BasisCurvesTopologySchemaBuilder, locator [basis_curves, topology];
    /// Vertices per curve.
    curve_vertex_counts: sampled<Arc<[i32]>> = curve_vertex_counts,
    /// Optional point indices.
    curve_indices: sampled<Arc<[i32]>> = curve_indices,
    /// `bezier`, `bspline` or `catmullRom`.
    basis: sampled<Token> = basis,
    /// `linear` or `cubic`.
    type_: sampled<Token> = type_,
    /// `nonperiodic`, `periodic` or `pinned`.
    wrap: sampled<Token> = wrap,
}
