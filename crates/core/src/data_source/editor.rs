//! Editing a container without copying it.
//!
//! A [`ContainerEditor`] records edits at locators on top of an optional initial container and
//! [`finish`](ContainerEditor::finish)es into a container that applies them lazily; the initial
//! container is never copied or read until the result is.
//!
//! - [`set`](ContainerEditor::set) replaces what is at a locator (a container set there hides
//!   the initial container's children at that locator); earlier edits below it are discarded.
//! - [`delete`](ContainerEditor::delete) removes it. A deleted or missing parent that has edits
//!   below it shows up as a container holding just those edits.
//! - [`overlay`](ContainerEditor::overlay) lays a container over what is there, so the initial
//!   children still show through where the overlay has nothing.
//! - Editing below a non-container value replaces that value by a container.
//!
//! At the empty locator, `set` with a container replaces the whole result, and `delete` (or a
//! non-container) leaves an empty container.

use super::overlay::OverlayContainer;
use super::retained::RetainedContainer;
use super::{ContainerDataSource, ContainerHandle, DataSource, Names};
use crate::locator::Locator;
use crate::sync::Arc;
use crate::token::Token;

#[derive(Clone, Default)]
enum Replacement {
    #[default]
    Keep,
    Set(DataSource),
    Deleted,
}

#[derive(Clone, Default)]
struct EditNode {
    replacement: Replacement,
    /// Weakest first: a later overlay is stronger.
    overlays: Vec<ContainerHandle>,
    children: Vec<(Token, Arc<EditNode>)>,
}

impl EditNode {
    fn child(&self, name: Token) -> Option<&Arc<EditNode>> {
        self.children
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, node)| node)
    }

    fn child_mut(&mut self, name: Token) -> &mut EditNode {
        let position = match self.children.iter().position(|(n, _)| *n == name) {
            Some(position) => position,
            None => {
                self.children.push((name, Arc::new(EditNode::default())));
                self.children.len() - 1
            }
        };
        Arc::make_mut(&mut self.children[position].1)
    }

    /// Applies this node's edits to `base`, the unedited data source at its locator.
    fn resolve(node: &Arc<EditNode>, base: Option<DataSource>) -> Option<DataSource> {
        let current = match &node.replacement {
            Replacement::Keep => base,
            Replacement::Set(data_source) => Some(data_source.clone()),
            Replacement::Deleted => None,
        };
        if node.children.is_empty() && node.overlays.is_empty() {
            return current;
        }
        let base_container = match current {
            Some(DataSource::Container(container)) => Some(container),
            _ => None,
        };
        let overlaid = if node.overlays.is_empty() {
            base_container
        } else {
            let layers = node.overlays.iter().rev().cloned().chain(base_container);
            Some(OverlayContainer::handle(layers))
        };
        if node.children.is_empty() {
            return overlaid.map(DataSource::Container);
        }
        Some(DataSource::Container(Arc::new(EditedContainer {
            base: overlaid,
            node: node.clone(),
        })))
    }
}

/// Records edits on a container; see the module docs.
#[derive(Clone, Default)]
pub struct ContainerEditor {
    initial: Option<ContainerHandle>,
    root: EditNode,
}

impl ContainerEditor {
    /// An editor over `initial` (or over nothing).
    pub fn new(initial: Option<ContainerHandle>) -> ContainerEditor {
        ContainerEditor {
            initial,
            root: EditNode::default(),
        }
    }

    fn node_mut(&mut self, locator: &Locator) -> &mut EditNode {
        locator
            .elements()
            .iter()
            .fold(&mut self.root, |node, &name| node.child_mut(name))
    }

    /// Replaces what is at `locator` by `data_source`.
    pub fn set(&mut self, locator: &Locator, data_source: DataSource) -> &mut ContainerEditor {
        let node = self.node_mut(locator);
        *node = EditNode {
            replacement: Replacement::Set(data_source),
            ..EditNode::default()
        };
        self
    }

    /// Removes what is at `locator`.
    pub fn delete(&mut self, locator: &Locator) -> &mut ContainerEditor {
        let node = self.node_mut(locator);
        *node = EditNode {
            replacement: Replacement::Deleted,
            ..EditNode::default()
        };
        self
    }

    /// Lays `container` over what is at `locator` (stronger than earlier overlays).
    pub fn overlay(
        &mut self,
        locator: &Locator,
        container: ContainerHandle,
    ) -> &mut ContainerEditor {
        self.node_mut(locator).overlays.push(container);
        self
    }

    /// The edited container.
    pub fn finish(&self) -> ContainerHandle {
        let root = Arc::new(self.root.clone());
        let base = self.initial.clone().map(DataSource::Container);
        match EditNode::resolve(&root, base) {
            Some(DataSource::Container(container)) => container,
            _ => RetainedContainer::empty(),
        }
    }
}

/// The lazily edited view of one container level.
struct EditedContainer {
    base: Option<ContainerHandle>,
    node: Arc<EditNode>,
}

impl ContainerDataSource for EditedContainer {
    fn names(&self) -> Names {
        let mut names = Names::new();
        if let Some(base) = &self.base {
            for name in base.names() {
                if self.node.child(name).is_none() || self.get(name).is_some() {
                    names.push(name);
                }
            }
        }
        for (name, _) in &self.node.children {
            if !names.contains(name) && self.get(*name).is_some() {
                names.push(*name);
            }
        }
        names
    }

    fn get(&self, name: Token) -> Option<DataSource> {
        let base = self.base.as_ref().and_then(|base| base.get(name));
        match self.node.child(name) {
            Some(child) => EditNode::resolve(child, base),
            None => base,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data_source::locate;
    use crate::data_source::retained::RetainedSampled;
    use crate::testing::t;
    use crate::value::Value;

    fn l(text: &str) -> Locator {
        Locator::parse(text).unwrap()
    }

    fn value_at(container: &ContainerHandle, locator: &str) -> Option<Value> {
        Some(locate(container, &l(locator))?.as_sampled()?.value(0.0))
    }

    fn initial() -> ContainerHandle {
        RetainedContainer::handle([
            (
                t("a"),
                RetainedContainer::data_source([
                    (t("x"), RetainedSampled::data_source(1)),
                    (t("y"), RetainedSampled::data_source(2)),
                ]),
            ),
            (t("b"), RetainedSampled::data_source(3)),
        ])
    }

    #[test]
    fn set_replaces_and_masks() {
        let mut editor = ContainerEditor::new(Some(initial()));
        editor.set(&l("a/x"), RetainedSampled::data_source(10));
        let edited = editor.finish();
        assert_eq!(value_at(&edited, "a/x"), Some(Value::Int(10)));
        assert_eq!(value_at(&edited, "a/y"), Some(Value::Int(2)));

        editor.set(
            &l("a"),
            RetainedContainer::data_source([(t("z"), RetainedSampled::data_source(9))]),
        );
        let edited = editor.finish();
        assert_eq!(
            value_at(&edited, "a/x"),
            None,
            "a container set at a masks the initial children"
        );
        assert_eq!(value_at(&edited, "a/z"), Some(Value::Int(9)));
        assert_eq!(edited.names().as_slice(), &[t("a"), t("b")]);
    }

    #[test]
    fn delete_removes_and_parents_of_edits_appear_as_containers() {
        let mut editor = ContainerEditor::new(Some(initial()));
        editor.delete(&l("b")).delete(&l("q/r"));
        let edited = editor.finish();
        assert_eq!(value_at(&edited, "b"), None);
        assert!(
            edited
                .get(t("q"))
                .unwrap()
                .as_container()
                .unwrap()
                .names()
                .is_empty()
        );
        assert_eq!(edited.names().as_slice(), &[t("a"), t("q")]);

        let mut editor = ContainerEditor::new(Some(initial()));
        editor
            .delete(&l("a"))
            .set(&l("a/n"), RetainedSampled::data_source(5));
        let edited = editor.finish();
        let a = edited.get(t("a")).unwrap();
        assert_eq!(a.as_container().unwrap().names().as_slice(), &[t("n")]);
    }

    #[test]
    fn overlay_lets_initial_children_through() {
        let mut editor = ContainerEditor::new(Some(initial()));
        editor.overlay(
            &l("a"),
            RetainedContainer::handle([(t("x"), RetainedSampled::data_source(100))]),
        );
        editor.overlay(
            &l("a"),
            RetainedContainer::handle([(t("x"), RetainedSampled::data_source(200))]),
        );
        let edited = editor.finish();
        assert_eq!(
            value_at(&edited, "a/x"),
            Some(Value::Int(200)),
            "later overlays are stronger"
        );
        assert_eq!(value_at(&edited, "a/y"), Some(Value::Int(2)));
    }

    #[test]
    fn editing_below_a_value_replaces_it_and_the_root_edge_cases() {
        let mut editor = ContainerEditor::new(Some(initial()));
        editor.set(&l("b/deeper"), RetainedSampled::data_source(7));
        let edited = editor.finish();
        assert_eq!(value_at(&edited, "b/deeper"), Some(Value::Int(7)));

        let mut editor = ContainerEditor::new(Some(initial()));
        editor.delete(&Locator::empty());
        assert!(editor.finish().names().is_empty());

        let editor = ContainerEditor::new(None);
        assert!(editor.finish().names().is_empty());
    }
}
