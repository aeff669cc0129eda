//! The `__dependencies` schema: declared invalidation dependencies.
//!
//! Each entry says: when `dependedOnDataSourceLocator` on prim `dependedOnPrimPath` is dirtied,
//! `affectedDataSourceLocator` on this prim is dirty too. An absent `dependedOnPrimPath` means
//! the prim itself (Hydra spells that with the empty `SdfPath`, which our [`Path`] does not
//! have).

use crate::locator::Locator;
use crate::path::Path;

crate::schema::map_schema! {
    /// `__dependencies`: entry name → [`DependencySchema`].
    DependenciesSchema, DependenciesSchemaBuilder, locator [dependencies], element DependencySchema, get dependency;
}

crate::schema::schema! {
    /// One declared dependency.
    DependencySchema, DependencySchemaBuilder;
    /// The prim depended on; absent for the prim itself.
    depended_on_prim_path: sampled<Path> = depended_on_prim_path,
    /// The data depended on.
    depended_on_data_source_locator: sampled<Locator> = depended_on_data_source_locator,
    /// The data of this prim it affects.
    affected_data_source_locator: sampled<Locator> = affected_data_source_locator,
}

impl DependencySchema {
    /// The depended-on prim, `own_path` when the entry names none.
    pub fn depended_on_prim_path_or(&self, own_path: &Path) -> Option<Path> {
        match self.depended_on_prim_path() {
            Some(path) => path.value(0.0).ok(),
            None => Some(own_path.clone()),
        }
    }
}
