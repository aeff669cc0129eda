//! The scene index registry: each renderer names the filters it wants.
//!
//! A registration is a factory (input → filtered scene index), the renderer it is for (or all
//! renderers), an insertion **phase** and a position within the phase. [`SceneIndexRegistry::append_filters`]
//! builds a fresh chain for one renderer: phases in ascending order; within a phase, the entries
//! for all renderers come before the renderer's own, each group in registration order, except
//! that an entry registered [`InsertionPosition::AtStart`] goes to the front of its group (so a
//! later `AtStart` runs earlier), as in Hydra's `HdSceneIndexPluginRegistry`. Every call builds
//! new instances, so two renderers never share a filter.

use super::dependency_forwarding::DependencyForwardingSceneIndex;
use super::flattening::FlatteningSceneIndex;
use crate::scene_index::SceneIndexHandle;
use crate::sync::{Arc, RwLock, read, write};

/// Where an entry goes within its phase and group.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InsertionPosition {
    /// In front of the entries registered before it.
    AtStart,
    /// After the entries registered before it.
    AtEnd,
}

/// Builds one filter on top of an input.
pub type FilterFactory = Arc<dyn Fn(SceneIndexHandle) -> SceneIndexHandle + Send + Sync>;

struct Registration {
    name: String,
    renderer: Option<String>,
    phase: i32,
    factory: FilterFactory,
}

/// The registry of filters per renderer; see the module docs.
#[derive(Default)]
pub struct SceneIndexRegistry {
    /// In registration order, except that `AtStart` entries sit before their group.
    entries: RwLock<Vec<Registration>>,
}

impl SceneIndexRegistry {
    /// An empty registry.
    pub fn new() -> SceneIndexRegistry {
        SceneIndexRegistry::default()
    }

    /// The standard chain for every renderer: flattening (phase 0), then dependency
    /// forwarding (phase 1), so a renderer reads world transforms and inherited attributes and
    /// hears about the prims that depend on an edited one.
    pub fn standard() -> SceneIndexRegistry {
        let registry = SceneIndexRegistry::new();
        registry.register(
            "flattening",
            None,
            0,
            InsertionPosition::AtEnd,
            Arc::new(|input| FlatteningSceneIndex::new(input)),
        );
        registry.register(
            "dependencyForwarding",
            None,
            1,
            InsertionPosition::AtEnd,
            Arc::new(|input| DependencyForwardingSceneIndex::new(input)),
        );
        registry
    }

    /// Registers `factory` under `name` for `renderer` (`None` = every renderer) in `phase`.
    pub fn register(
        &self,
        name: &str,
        renderer: Option<&str>,
        phase: i32,
        position: InsertionPosition,
        factory: FilterFactory,
    ) {
        let registration = Registration {
            name: name.to_owned(),
            renderer: renderer.map(str::to_owned),
            phase,
            factory,
        };
        let mut entries = write(&self.entries);
        let same_group = |r: &Registration| r.phase == phase && r.renderer.as_deref() == renderer;
        match position {
            InsertionPosition::AtEnd => entries.push(registration),
            InsertionPosition::AtStart => {
                let at = entries.iter().position(same_group).unwrap_or(entries.len());
                entries.insert(at, registration);
            }
        }
    }

    /// The names of the filters `renderer` gets, in application order.
    pub fn filter_names(&self, renderer: &str) -> Vec<String> {
        self.ordered(renderer)
            .into_iter()
            .map(|(name, _)| name)
            .collect()
    }

    /// Builds `renderer`'s chain on top of `input` and returns its last scene index.
    pub fn append_filters(&self, renderer: &str, input: SceneIndexHandle) -> SceneIndexHandle {
        self.ordered(renderer)
            .into_iter()
            .fold(input, |scene, (_, factory)| factory(scene))
    }

    /// Builds `renderer`'s chain on top of `input` and returns every stage, named, in
    /// application order (the last is the chain's output; empty when no filter applies).
    pub fn append_filter_stages(
        &self,
        renderer: &str,
        input: SceneIndexHandle,
    ) -> Vec<(String, SceneIndexHandle)> {
        let mut stages: Vec<(String, SceneIndexHandle)> = Vec::new();
        for (name, factory) in self.ordered(renderer) {
            let below = stages
                .last()
                .map_or_else(|| input.clone(), |(_, s)| s.clone());
            stages.push((name, factory(below)));
        }
        stages
    }

    fn ordered(&self, renderer: &str) -> Vec<(String, FilterFactory)> {
        let entries = read(&self.entries);
        let mut chosen: Vec<(i32, bool, usize, &Registration)> = entries
            .iter()
            .enumerate()
            .filter(|(_, r)| r.renderer.as_deref().is_none_or(|name| name == renderer))
            .map(|(order, r)| (r.phase, r.renderer.is_some(), order, r))
            .collect();
        chosen.sort_by_key(|(phase, specific, order, _)| (*phase, *specific, *order));
        chosen
            .into_iter()
            .map(|(_, _, _, r)| (r.name.clone(), r.factory.clone()))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filters::flattening::FlatteningSceneIndex;
    use crate::filters::prefixing::PrefixingSceneIndex;
    use crate::path::Path;
    use crate::scene_index::RetainedSceneIndex;
    use crate::sync::Arc;

    fn pass_through() -> FilterFactory {
        Arc::new(|input| input)
    }

    #[test]
    fn order_follows_phase_group_and_position() {
        let registry = SceneIndexRegistry::new();
        registry.register(
            "storm-late",
            Some("Storm"),
            10,
            InsertionPosition::AtEnd,
            pass_through(),
        );
        registry.register("all-1", None, 0, InsertionPosition::AtEnd, pass_through());
        registry.register(
            "storm-early",
            Some("Storm"),
            0,
            InsertionPosition::AtEnd,
            pass_through(),
        );
        registry.register("all-2", None, 0, InsertionPosition::AtEnd, pass_through());
        registry.register(
            "all-first",
            None,
            0,
            InsertionPosition::AtStart,
            pass_through(),
        );
        registry.register(
            "all-very-first",
            None,
            0,
            InsertionPosition::AtStart,
            pass_through(),
        );
        registry.register(
            "prman-only",
            Some("Prman"),
            0,
            InsertionPosition::AtEnd,
            pass_through(),
        );
        assert_eq!(
            registry.filter_names("Storm"),
            [
                "all-very-first",
                "all-first",
                "all-1",
                "all-2",
                "storm-early",
                "storm-late"
            ]
        );
        assert_eq!(
            registry.filter_names("Prman"),
            [
                "all-very-first",
                "all-first",
                "all-1",
                "all-2",
                "prman-only"
            ]
        );
        assert_eq!(
            registry.filter_names("Other"),
            ["all-very-first", "all-first", "all-1", "all-2"]
        );
    }

    #[test]
    fn a_mesh_only_renderer_adds_implicit_surface_tessellation() {
        use crate::filters::implicit_surface::ImplicitSurfaceSceneIndex;
        use crate::scene_index::PrimEntry;
        use crate::tokens::tokens;
        let registry = SceneIndexRegistry::new();
        registry.register(
            "tessellate",
            Some("MeshOnly"),
            0,
            InsertionPosition::AtEnd,
            Arc::new(|input| ImplicitSurfaceSceneIndex::new(input)),
        );
        let source = RetainedSceneIndex::new();
        source.add_prims(vec![PrimEntry::new(
            Path::parse("/Ball").unwrap(),
            tokens().sphere,
            None,
        )]);
        let handle: SceneIndexHandle = source;
        let mesh_only = registry.append_filters("MeshOnly", handle.clone());
        let full = registry.append_filters("Full", handle);
        let ball = Path::parse("/Ball").unwrap();
        assert_eq!(mesh_only.prim(&ball).ty, tokens().mesh);
        assert_eq!(full.prim(&ball).ty, tokens().sphere);
    }

    #[test]
    fn each_renderer_gets_its_own_chain() {
        let registry = SceneIndexRegistry::new();
        registry.register(
            "flatten",
            None,
            0,
            InsertionPosition::AtEnd,
            Arc::new(|input| FlatteningSceneIndex::new(input)),
        );
        registry.register(
            "prefix",
            Some("Prefixed"),
            1,
            InsertionPosition::AtEnd,
            Arc::new(|input| PrefixingSceneIndex::new(input, Path::parse("/Renderer").unwrap())),
        );
        let source: SceneIndexHandle = RetainedSceneIndex::new();
        let plain = registry.append_filters("Plain", source.clone());
        let prefixed = registry.append_filters("Prefixed", source.clone());
        let other_plain = registry.append_filters("Plain", source);
        assert!(
            !Arc::ptr_eq(&plain, &other_plain),
            "fresh instances per chain"
        );
        assert_eq!(plain.child_prim_names(&Path::root()).len(), 0);
        assert_eq!(
            prefixed
                .child_prim_names(&Path::root())
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>(),
            ["Renderer"]
        );
    }
}
