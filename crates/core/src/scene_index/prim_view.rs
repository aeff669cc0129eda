//! Pre-order traversal of a scene index.

use super::SceneIndex;
use crate::path::Path;

/// Iterates a subtree depth-first, pre-order, the root first, children in
/// [`SceneIndex::child_prim_names`] order. It keeps an explicit stack (no recursion, so any
/// depth is fine) and never calls [`SceneIndex::prim`], so typeless paths are visited too.
///
/// ```
/// use hydra_core::path::Path;
/// use hydra_core::scene_index::{PrimEntry, PrimView, RetainedSceneIndex};
/// use hydra_core::token::Token;
///
/// let scene = RetainedSceneIndex::new();
/// for path in ["/A/B", "/A/C", "/D"] {
///     scene.add_prims(vec![PrimEntry::new(Path::parse(path).unwrap(), Token::new("xform"), None)]);
/// }
/// let mut view = PrimView::new(scene.as_ref(), Path::root());
/// let mut visited = Vec::new();
/// while let Some(path) = view.next() {
///     if path.to_string() == "/A" {
///         view.skip_descendants();
///     }
///     visited.push(path.to_string());
/// }
/// assert_eq!(visited, ["/", "/A", "/D"]);
/// ```
pub struct PrimView<'a> {
    scene: &'a dyn SceneIndex,
    stack: Vec<Path>,
    last: Option<Path>,
    skip: bool,
}

impl<'a> PrimView<'a> {
    /// A traversal of `root` and its descendants.
    pub fn new(scene: &'a dyn SceneIndex, root: Path) -> PrimView<'a> {
        PrimView {
            scene,
            stack: vec![root],
            last: None,
            skip: false,
        }
    }

    /// Do not descend below the path most recently returned.
    pub fn skip_descendants(&mut self) {
        self.skip = true;
    }
}

impl Iterator for PrimView<'_> {
    type Item = Path;

    fn next(&mut self) -> Option<Path> {
        if let Some(last) = self.last.take()
            && !self.skip
        {
            let names = self.scene.child_prim_names(&last);
            self.stack
                .extend(names.iter().rev().map(|&name| last.child_unchecked(name)));
        }
        self.skip = false;
        let next = self.stack.pop()?;
        self.last = Some(next.clone());
        Some(next)
    }
}
