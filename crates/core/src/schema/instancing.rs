//! The instancing schemas: `instancedBy` on instanced prims, `instancerTopology` on instancers.

use crate::data_source::TypedSampled;
use crate::path::Path;
use crate::sync::Arc;

crate::schema::schema! {
    /// `instancedBy`: the instancers that instance this prim.
    InstancedBySchema, InstancedBySchemaBuilder, locator [instanced_by];
    /// Instancer paths.
    paths: sampled<Arc<[Path]>> = paths,
    /// The prototype roots this prim belongs to.
    prototype_roots: sampled<Arc<[Path]>> = prototype_roots,
}

crate::schema::schema! {
    /// `instancerTopology`: prototypes and, per prototype, the instance indices.
    InstancerTopologySchema, InstancerTopologySchemaBuilder, locator [instancer_topology];
    /// Prototype paths.
    prototypes: sampled<Arc<[Path]>> = prototypes,
    /// One `int[]` per prototype: the instances that use it.
    instance_indices: vector = instance_indices,
    /// Per-instance visibility mask (empty = all visible).
    mask: sampled<Arc<[bool]>> = mask,
    /// Instance paths, for picking.
    instance_locations: sampled<Arc<[Path]>> = instance_locations,
}

impl InstancerTopologySchema {
    /// The instance indices of prototype number `prototype`.
    pub fn instance_indices_for(&self, prototype: usize) -> Option<TypedSampled<Arc<[i32]>>> {
        let element = self.instance_indices()?.element(prototype)?;
        TypedSampled::from_data_source(&element)
    }
}
