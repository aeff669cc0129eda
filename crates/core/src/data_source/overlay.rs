//! Overlaying containers: the strongest opinion wins.
//!
//! An [`OverlayContainer`] combines inputs ordered strongest first:
//!
//! - for a name, the strongest input that has a child decides; if that child is a block, the
//!   name has no value (and is not listed by `names`);
//! - if that child is a container, the container children of every weaker input are overlaid
//!   beneath it, recursively and lazily; weaker non-containers are then ignored, as in Hydra;
//! - otherwise (vector or sampled) the strongest child wins outright.
//!
//! Unlike Hydra's, `names` is deterministic (first appearance, strongest input first) and leaves
//! out blocked names, so `names` and `get` agree.

use rustc_hash::FxHashSet;
use smallvec::SmallVec;

use super::{ContainerDataSource, ContainerHandle, DataSource, Names};
use crate::sync::Arc;
use crate::token::Token;

/// Overlays containers, strongest first; see the module docs.
pub struct OverlayContainer {
    inputs: SmallVec<[ContainerHandle; 2]>,
}

impl OverlayContainer {
    /// Overlays `inputs` (strongest first). One input is returned as is.
    pub fn handle(inputs: impl IntoIterator<Item = ContainerHandle>) -> ContainerHandle {
        let inputs: SmallVec<[ContainerHandle; 2]> = inputs.into_iter().collect();
        if inputs.len() == 1 {
            return inputs.into_iter().next().expect("one input");
        }
        Arc::new(OverlayContainer { inputs })
    }

    /// Overlays `stronger` on `weaker`, skipping the wrapper when either is missing.
    pub fn overlay(
        stronger: Option<ContainerHandle>,
        weaker: Option<ContainerHandle>,
    ) -> Option<ContainerHandle> {
        match (stronger, weaker) {
            (Some(s), Some(w)) => Some(OverlayContainer::handle([s, w])),
            (s, w) => s.or(w),
        }
    }
}

impl ContainerDataSource for OverlayContainer {
    fn names(&self) -> Names {
        let mut seen: FxHashSet<Token> = FxHashSet::default();
        let mut names = Names::new();
        for input in &self.inputs {
            for name in input.names() {
                if seen.insert(name) && self.get(name).is_some() {
                    names.push(name);
                }
            }
        }
        names
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let mut containers: SmallVec<[ContainerHandle; 2]> = SmallVec::new();
        for input in &self.inputs {
            match input.get(name) {
                None => {}
                Some(DataSource::Container(container)) => containers.push(container),
                Some(other) if containers.is_empty() => {
                    return match other {
                        DataSource::Block => None,
                        value => Some(value),
                    };
                }
                Some(_) => {}
            }
        }
        match containers.len() {
            0 => None,
            _ => Some(DataSource::Container(OverlayContainer::handle(containers))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data_source::locate;
    use crate::data_source::retained::{RetainedContainer, RetainedSampled};
    use crate::locator::Locator;
    use crate::testing::t;
    use crate::value::Value;

    fn value_at(container: &ContainerHandle, locator: &str) -> Option<Value> {
        let found = locate(container, &Locator::parse(locator).unwrap())?;
        Some(found.as_sampled()?.value(0.0))
    }

    #[test]
    fn strongest_wins_blocks_mask_and_containers_merge() {
        let strong = RetainedContainer::handle([
            (t("a"), RetainedSampled::data_source(1)),
            (t("blocked"), DataSource::Block),
            (
                t("group"),
                RetainedContainer::data_source([(t("x"), RetainedSampled::data_source(10))]),
            ),
        ]);
        let weak = RetainedContainer::handle([
            (t("a"), RetainedSampled::data_source(2)),
            (t("b"), RetainedSampled::data_source(3)),
            (t("blocked"), RetainedSampled::data_source(4)),
            (
                t("group"),
                RetainedContainer::data_source([
                    (t("x"), RetainedSampled::data_source(20)),
                    (t("y"), RetainedSampled::data_source(30)),
                ]),
            ),
        ]);
        let overlay = OverlayContainer::handle([strong, weak]);
        assert_eq!(value_at(&overlay, "a"), Some(Value::Int(1)));
        assert_eq!(value_at(&overlay, "b"), Some(Value::Int(3)));
        assert_eq!(value_at(&overlay, "blocked"), None);
        assert_eq!(value_at(&overlay, "group/x"), Some(Value::Int(10)));
        assert_eq!(value_at(&overlay, "group/y"), Some(Value::Int(30)));
        assert_eq!(overlay.names().as_slice(), &[t("a"), t("group"), t("b")]);
    }

    #[test]
    fn a_container_hides_weaker_values_and_a_value_hides_weaker_containers() {
        let strong = RetainedContainer::handle([
            (
                t("c"),
                RetainedContainer::data_source([(t("x"), RetainedSampled::data_source(1))]),
            ),
            (t("v"), RetainedSampled::data_source(5)),
        ]);
        let weak = RetainedContainer::handle([
            (t("c"), RetainedSampled::data_source(2)),
            (
                t("v"),
                RetainedContainer::data_source([(t("x"), RetainedSampled::data_source(1))]),
            ),
        ]);
        let overlay = OverlayContainer::handle([strong, weak]);
        assert!(overlay.get(t("c")).unwrap().as_container().is_some());
        assert_eq!(value_at(&overlay, "v"), Some(Value::Int(5)));
    }

    #[test]
    fn overlay_helper_skips_missing_sides() {
        let a = RetainedContainer::empty();
        assert!(OverlayContainer::overlay(None, None).is_none());
        let only = OverlayContainer::overlay(Some(a.clone()), None).unwrap();
        assert!(Arc::ptr_eq(&only, &a));
    }
}
