//! Absolute prim paths.
//!
//! A [`Path`] is an interned, immutable chain of nodes (`/`, `/World`, `/World/Chair`), each
//! holding its parent, its name and a hash of the whole path computed once (laid out for the
//! tables of [`crate::path_table`], whose buckets follow the order paths were made in).
//! Interning makes equal paths the same node however they were built, so clone, equality and
//! hashing are O(1) at any depth, like `SdfPath`. Each node keeps a table of its live
//! children, so building a child locks only its parent's table (no global lock). Ordering is
//! element-wise by token bytes, a prefix first, so sorting paths gives a pre-order (parents
//! before children).
//!
//! Only prim paths are modelled: property paths (`/A.attr`), variant selections and relative
//! paths are rejected by [`Path::parse`]. A prim name starts with a letter or `_` and continues
//! with letters, digits or `_` (Unicode letters and digits are accepted, as in USD 24.x).
//!
//! Chains of any depth are safe: dropping the last handle to a 100,000-element path unlinks its
//! nodes in a loop, not by recursion.
//!
//! Depth costs a logarithm, never a walk: each node also holds a *jump* ancestor (Myers'
//! skew-binary jump pointers), so [`Path::ancestor_with_element_count`], [`Path::has_prefix`],
//! [`Path::common_prefix`] and the order of two paths take O(log depth) steps. A sorted map
//! keyed by paths 100,000 levels deep then costs what it costs for shallow ones, times a log.

use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::str::FromStr;

use rustc_hash::FxHashMap;
use smallvec::SmallVec;

use crate::sync::leaf::{Mutex, lock};
use crate::sync::{Arc, LazyLock, Weak};
use crate::token::Token;

/// Why a string or a name is not a valid prim path.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PathError {
    /// The text was empty.
    #[error("empty path")]
    Empty,
    /// The text did not start with `/`.
    #[error("path {text:?} is not absolute: a prim path starts with '/'")]
    NotAbsolute {
        /// The offending text.
        text: String,
    },
    /// The text held `//` or ended with `/`.
    #[error("path {text:?} has an empty element ('//' or a trailing '/')")]
    EmptyElement {
        /// The offending text.
        text: String,
    },
    /// An element was not a valid prim name.
    #[error(
        "{name:?} is not a valid prim name (letters, digits and '_', not starting with a digit)"
    )]
    InvalidName {
        /// The offending element.
        name: String,
    },
}

/// An absolute prim path; see the module docs.
#[derive(Clone)]
pub struct Path(Arc<PathNode>);

struct PathNode {
    parent: Option<Path>,
    /// An ancestor for logarithmic level-ancestor queries (`None` only on the root, whose jump
    /// is itself). Its depth depends only on this node's depth, so two nodes of equal depth
    /// jump to equal depths.
    jump: Option<Path>,
    name: Token,
    element_count: u32,
    /// What [`Hash`] writes; see [`table_key`].
    key: u64,
    /// A hash of the whole path (names from the root), the high half of the key.
    hash: u64,
    /// The live children, for interning. Entries of dropped children are removed by the
    /// child's drop; an entry may briefly be dead while that drop runs.
    children: Mutex<FxHashMap<Token, Weak<PathNode>>>,
}

impl PathNode {
    /// Removes this node's entry from its parent's table if the entry is dead (it is ours, or
    /// another dead one; a live entry is a newer node of the same name and stays).
    fn unlink_from_parent(&self) {
        if let Some(parent) = &self.parent {
            let mut siblings = lock(&parent.0.children);
            if siblings
                .get(&self.name)
                .is_some_and(|entry| entry.strong_count() == 0)
            {
                siblings.remove(&self.name);
            }
        }
    }
}

impl Drop for PathNode {
    fn drop(&mut self) {
        self.unlink_from_parent();
        // A jump target is an ancestor, also held through the parent chain still in hand, so
        // releasing it first never starts a nested drop.
        drop(self.jump.take());
        // Unlink ancestors we hold the last reference to one at a time, so that dropping a very
        // deep chain does not recurse once per element.
        let mut next = self.parent.take();
        while let Some(Path(node)) = next {
            next = match Arc::into_inner(node) {
                Some(mut owned) => {
                    owned.unlink_from_parent();
                    drop(owned.jump.take());
                    owned.parent.take()
                }
                None => None,
            };
        }
    }
}

const ROOT_HASH: u64 = 0x9e37_79b9_7f4a_7c15;

fn combine_hash(parent: u64, name: Token) -> u64 {
    (parent.rotate_left(5) ^ name.precomputed_hash()).wrapping_mul(0x517c_c1b7_2722_0a95)
}

static ROOT: LazyLock<Path> = LazyLock::new(|| {
    Path(Arc::new(PathNode {
        parent: None,
        jump: None,
        name: Token::empty(),
        element_count: 0,
        key: table_key(ROOT_HASH, crate::sync::next_path_serial()),
        hash: ROOT_HASH,
        children: Mutex::new(FxHashMap::default()),
    }))
});

/// True if `name` can be a prim name: a letter or `_`, then letters, digits or `_`.
pub fn is_valid_prim_name(name: &str) -> bool {
    let mut chars = name.chars();
    match chars.next() {
        Some(first) if first == '_' || first.is_alphabetic() => {
            chars.all(|c| c == '_' || c.is_alphanumeric())
        }
        _ => false,
    }
}

impl Path {
    /// The absolute root, `/`.
    pub fn root() -> Path {
        ROOT.clone()
    }

    /// Parses an absolute prim path such as `/World/Chair`.
    pub fn parse(text: &str) -> Result<Path, PathError> {
        if text.is_empty() {
            return Err(PathError::Empty);
        }
        let Some(rest) = text.strip_prefix('/') else {
            return Err(PathError::NotAbsolute {
                text: text.to_owned(),
            });
        };
        let mut path = Path::root();
        if rest.is_empty() {
            return Ok(path);
        }
        for element in rest.split('/') {
            if element.is_empty() {
                return Err(PathError::EmptyElement {
                    text: text.to_owned(),
                });
            }
            if !is_valid_prim_name(element) {
                return Err(PathError::InvalidName {
                    name: element.to_owned(),
                });
            }
            path = path.child_unchecked(Token::new(element));
        }
        Ok(path)
    }

    /// The child of this path named `name`, checked to be a valid prim name.
    pub fn append_child(&self, name: Token) -> Result<Path, PathError> {
        if is_valid_prim_name(name.as_str()) {
            Ok(self.child_unchecked(name))
        } else {
            Err(PathError::InvalidName {
                name: name.as_str().to_owned(),
            })
        }
    }

    /// Appends elements in order, each checked as by [`Path::append_child`].
    pub fn append_elements(&self, names: &[Token]) -> Result<Path, PathError> {
        names
            .iter()
            .try_fold(self.clone(), |path, &name| path.append_child(name))
    }

    /// The child named `name` without checking the name. Callers pass names that came out of a
    /// path or a scene index (already valid).
    pub(crate) fn child_unchecked(&self, name: Token) -> Path {
        let mut children = lock(&self.0.children);
        if let Some(existing) = children.get(&name).and_then(Weak::upgrade) {
            return Path(existing);
        }
        let hash = combine_hash(self.0.hash, name);
        let child = Arc::new(PathNode {
            parent: Some(self.clone()),
            jump: Some(self.jump_for_child()),
            name,
            element_count: self.0.element_count + 1,
            key: table_key(hash, crate::sync::next_path_serial()),
            hash,
            children: Mutex::new(FxHashMap::default()),
        });
        children.insert(name, Arc::downgrade(&child));
        Path(child)
    }

    /// The jump ancestor of a new child of this path (the skew-binary rule: jump two steps of
    /// equal length as one, else take the parent).
    fn jump_for_child(&self) -> Path {
        let jump = self.jump();
        let jump_of_jump = jump.jump();
        let (depth, jump_depth) = (self.0.element_count, jump.0.element_count);
        if depth - jump_depth == jump_depth - jump_of_jump.0.element_count {
            jump_of_jump.clone()
        } else {
            self.clone()
        }
    }

    /// The jump ancestor; the root's is itself.
    fn jump(&self) -> &Path {
        self.0.jump.as_ref().unwrap_or(self)
    }

    /// The ancestor with `count` elements, for `count` at most this path's count: O(log depth).
    fn ancestor_at(&self, count: u32) -> &Path {
        let mut node = self;
        while node.0.element_count > count {
            let jump = node.jump();
            node = if jump.0.element_count >= count {
                jump
            } else {
                node.0.parent.as_ref().unwrap_or(node)
            };
        }
        node
    }

    /// True for `/`.
    pub fn is_root(&self) -> bool {
        self.0.element_count == 0
    }

    /// The parent path, or `None` for the root. Borrowed: a counted handle taken per read would
    /// make every reader of siblings write their shared parent's count.
    pub fn parent(&self) -> Option<&Path> {
        self.0.parent.as_ref()
    }

    /// The last element; the empty token for the root.
    pub fn name(&self) -> Token {
        self.0.name
    }

    /// Number of elements: 0 for `/`, 2 for `/A/B`.
    pub fn element_count(&self) -> usize {
        self.0.element_count as usize
    }

    /// The elements from the root down: `/A/B` gives `[A, B]`.
    pub fn elements(&self) -> SmallVec<[Token; 8]> {
        let mut elements: SmallVec<[Token; 8]> = self
            .ancestors()
            .take(self.element_count())
            .map(|p| p.name())
            .collect();
        elements.reverse();
        elements
    }

    /// This path, then each ancestor up to and including `/`.
    pub fn ancestors(&self) -> Ancestors {
        Ancestors {
            next: Some(self.clone()),
        }
    }

    /// The ancestor with `count` elements (this path itself when `count` is its own count), or
    /// `None` when `count` is larger.
    pub fn ancestor_with_element_count(&self, count: usize) -> Option<Path> {
        let count = u32::try_from(count).ok()?;
        (count <= self.0.element_count).then(|| self.ancestor_at(count).clone())
    }

    /// True if `prefix` is this path or one of its ancestors. Every path has the prefix `/`.
    pub fn has_prefix(&self, prefix: &Path) -> bool {
        prefix.0.element_count <= self.0.element_count
            && self.ancestor_at(prefix.0.element_count) == prefix
    }

    /// The longest path that is a prefix of both.
    pub fn common_prefix(&self, other: &Path) -> Path {
        let count = self.0.element_count.min(other.0.element_count);
        let (a, b) = (self.ancestor_at(count), other.ancestor_at(count));
        if a == b {
            a.clone()
        } else {
            below_common_ancestor(a, b)
                .0
                .parent()
                .cloned()
                .unwrap_or_else(Path::root)
        }
    }

    /// Replaces the prefix `old` by `new`; returns this path unchanged when `old` is not a
    /// prefix of it.
    pub fn replace_prefix(&self, old: &Path, new: &Path) -> Path {
        if !self.has_prefix(old) {
            return self.clone();
        }
        let below = self.element_count() - old.element_count();
        let mut suffix: SmallVec<[Token; 8]> =
            self.ancestors().take(below).map(|p| p.name()).collect();
        suffix.reverse();
        suffix
            .iter()
            .fold(new.clone(), |path, &name| path.child_unchecked(name))
    }

    fn ptr_eq(&self, other: &Path) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// Iterator over a path and its ancestors, nearest first; see [`Path::ancestors`].
pub struct Ancestors {
    next: Option<Path>,
}

impl Iterator for Ancestors {
    type Item = Path;

    fn next(&mut self) -> Option<Path> {
        let current = self.next.take()?;
        self.next = current.parent().cloned();
        Some(current)
    }
}

impl PartialEq for Path {
    /// Interning makes equal paths the same node: a pointer compare.
    fn eq(&self, other: &Path) -> bool {
        self.ptr_eq(other)
    }
}

impl Eq for Path {}

impl Hash for Path {
    /// One `u64` per path, laid out for [`PathMap`](crate::path_table::PathMap): its low half
    /// follows the order paths were made in, its high half is a hash of the names. Any other
    /// hasher mixes it like any other integer.
    fn hash<H: Hasher>(&self, state: &mut H) {
        state.write_u64(self.0.key);
    }
}

/// The key a node hashes as, from the path's hash and the node's creation serial.
///
/// A hash table keyed by paths is read in the order its paths were made far more often than
/// in any other (a scene is populated, synced and flattened in the order it was read), and at
/// scale every read of a randomly hashed table is a cache and TLB miss. So the low half, which
/// picks the bucket, follows the serial: paths made one after another land in neighbouring
/// buckets. Within each run of 65,536 serials the low sixteen bits are XORed with a mix of the
/// run's number. That keeps a run within its own 65,536 buckets, but a table holding every
/// 2^k-th path made (the roots of a scene of identical assets) does not pile onto a few
/// buckets, as the serial alone would put it on one bucket in 2^k. The high half is the
/// path's hash of its names, which hashbrown's seven-bit tags are taken from.
pub(crate) fn table_key(hash: u64, serial: u32) -> u64 {
    let run = u64::from(serial >> 16);
    let scatter = (run.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 48) as u32;
    (hash & !0xffff_ffff) | u64::from(serial ^ scatter)
}

impl Ord for Path {
    /// Element-wise by token bytes, a prefix first. Finds the nearest common ancestor by jump
    /// pointers (interned nodes meet by pointer) and compares the two names just below it: no
    /// allocation, O(log depth).
    fn cmp(&self, other: &Path) -> Ordering {
        if self == other {
            return Ordering::Equal;
        }
        let count = self.0.element_count.min(other.0.element_count);
        let (a, b) = (self.ancestor_at(count), other.ancestor_at(count));
        if a == b {
            // One is an ancestor of the other: the shorter sorts first.
            return self.0.element_count.cmp(&other.0.element_count);
        }
        let (a, b) = below_common_ancestor(a, b);
        a.0.name.cmp(&b.0.name)
    }
}

/// For two distinct paths of equal depth, their ancestors just below the nearest common one
/// (siblings): O(log depth), since equal depths jump to equal depths.
fn below_common_ancestor<'p>(mut a: &'p Path, mut b: &'p Path) -> (&'p Path, &'p Path) {
    loop {
        let (pa, pb) = match (&a.0.parent, &b.0.parent) {
            (Some(pa), Some(pb)) => (pa, pb),
            // Distinct paths of equal depth are never the root; stop rather than panic.
            _ => return (a, b),
        };
        if pa == pb {
            return (a, b);
        }
        let (ja, jb) = (a.jump(), b.jump());
        if ja != jb {
            (a, b) = (ja, jb);
        } else {
            (a, b) = (pa, pb);
        }
    }
}

impl PartialOrd for Path {
    fn partial_cmp(&self, other: &Path) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Display for Path {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_root() {
            return f.write_str("/");
        }
        for name in self.elements() {
            write!(f, "/{name}")?;
        }
        Ok(())
    }
}

impl fmt::Debug for Path {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Path({self})")
    }
}

impl FromStr for Path {
    type Err = PathError;

    fn from_str(text: &str) -> Result<Path, PathError> {
        Path::parse(text)
    }
}

impl Default for Path {
    fn default() -> Path {
        Path::root()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::p;

    #[test]
    fn parse_and_print() {
        for text in ["/", "/A", "/A/B", "/World/_private/x1", "/Ünïcödé"] {
            assert_eq!(p(text).to_string(), text);
        }
        assert_eq!(p("/A/B").element_count(), 2);
        assert_eq!(p("/").element_count(), 0);
    }

    #[test]
    fn malformed_paths_are_typed_errors() {
        assert_eq!(Path::parse(""), Err(PathError::Empty));
        assert!(matches!(
            Path::parse("A/B"),
            Err(PathError::NotAbsolute { .. })
        ));
        assert!(matches!(
            Path::parse("//A"),
            Err(PathError::EmptyElement { .. })
        ));
        assert!(matches!(
            Path::parse("/A//B"),
            Err(PathError::EmptyElement { .. })
        ));
        assert!(matches!(
            Path::parse("/A/"),
            Err(PathError::EmptyElement { .. })
        ));
        assert!(matches!(
            Path::parse("/A.attr"),
            Err(PathError::InvalidName { .. })
        ));
        assert!(matches!(
            Path::parse("/1abc"),
            Err(PathError::InvalidName { .. })
        ));
        assert!(matches!(
            Path::parse("/A/.."),
            Err(PathError::InvalidName { .. })
        ));
        assert!(matches!(
            Path::parse("/A B"),
            Err(PathError::InvalidName { .. })
        ));
        let error = Path::parse("/A/b-c").unwrap_err();
        assert_eq!(
            error.to_string(),
            "\"b-c\" is not a valid prim name (letters, digits and '_', not starting with a digit)"
        );
    }

    #[test]
    fn parent_child_and_name() {
        let b = p("/A/B");
        assert_eq!(b.parent(), Some(&p("/A")));
        assert_eq!(b.name(), Token::new("B"));
        assert_eq!(Path::root().parent(), None);
        assert!(Path::root().name().is_empty());
        assert_eq!(p("/A").append_child(Token::new("B")), Ok(b.clone()));
        assert!(p("/A").append_child(Token::new("no/slash")).is_err());
        assert!(p("/A").append_child(Token::empty()).is_err());
        assert_eq!(
            Path::root().append_elements(&[Token::new("A"), Token::new("B")]),
            Ok(b)
        );
    }

    #[test]
    fn equality_and_hash_do_not_depend_on_construction() {
        use std::collections::hash_map::DefaultHasher;
        let built = Path::root()
            .append_child(Token::new("A"))
            .unwrap()
            .append_child(Token::new("B"))
            .unwrap();
        let parsed = p("/A/B");
        assert!(built.ptr_eq(&parsed), "equal paths are one interned node");
        assert_eq!(built, parsed);
        let hash = |path: &Path| {
            let mut h = DefaultHasher::new();
            path.hash(&mut h);
            h.finish()
        };
        assert_eq!(hash(&built), hash(&parsed));
        assert_ne!(p("/A/B"), p("/A/C"));
        assert_ne!(p("/A/B"), p("/B/B"));
        assert_ne!(p("/A"), p("/A/A"));
    }

    #[test]
    fn paths_made_in_a_row_hash_to_neighbouring_buckets() {
        use crate::path_table::PathHasher;
        use std::hash::{BuildHasher, BuildHasherDefault};
        let parent = p("/HashedInARow");
        let children: Vec<Path> = (0..64)
            .map(|i| parent.child_unchecked(Token::new(&format!("C{i}"))))
            .collect();
        let hasher = BuildHasherDefault::<PathHasher>::default();
        for child in &children {
            let key = hasher.hash_one(child);
            assert_eq!(
                key, child.0.key,
                "a path table sees the node's key as it is"
            );
            assert_eq!(
                key >> 32,
                child.0.hash >> 32,
                "the high half is the names' hash"
            );
        }
        // Other tests' threads may make paths between two of ours, rarely between most.
        let mut steps: Vec<u32> = children
            .windows(2)
            .map(|pair| {
                (hasher.hash_one(&pair[0]) as u32).abs_diff(hasher.hash_one(&pair[1]) as u32)
            })
            .collect();
        steps.sort_unstable();
        assert!(
            steps[steps.len() / 2] < 16,
            "bucket steps between neighbours: {steps:?}"
        );
    }

    #[test]
    fn prefix_operations() {
        assert!(p("/A/B/C").has_prefix(&p("/A/B")));
        assert!(p("/A/B").has_prefix(&p("/A/B")));
        assert!(p("/A/B").has_prefix(&Path::root()));
        assert!(!p("/A/B").has_prefix(&p("/A/B/C")));
        assert!(!p("/A/BC").has_prefix(&p("/A/B")));
        assert_eq!(
            p("/A/B/C").replace_prefix(&p("/A"), &p("/X/Y")),
            p("/X/Y/B/C")
        );
        assert_eq!(
            p("/A/B").replace_prefix(&p("/A/B"), &Path::root()),
            Path::root()
        );
        assert_eq!(p("/Q/B").replace_prefix(&p("/A"), &p("/X")), p("/Q/B"));
        assert_eq!(p("/A/B/C").common_prefix(&p("/A/B/D/E")), p("/A/B"));
        assert_eq!(p("/A").common_prefix(&p("/B")), Path::root());
        let ancestors: Vec<String> = p("/A/B").ancestors().map(|a| a.to_string()).collect();
        assert_eq!(ancestors, ["/A/B", "/A", "/"]);
    }

    #[test]
    fn order_is_pre_order_by_bytes() {
        let mut paths = [
            p("/b"),
            p("/A/B"),
            p("/A"),
            p("/"),
            p("/a"),
            p("/A/A/Z"),
            p("/A/B/A"),
        ];
        paths.sort();
        let printed: Vec<String> = paths.iter().map(|a| a.to_string()).collect();
        assert_eq!(printed, ["/", "/A", "/A/A/Z", "/A/B", "/A/B/A", "/a", "/b"]);
    }

    proptest::proptest! {
        #[test]
        fn order_agrees_with_element_wise_comparison(
            a in proptest::collection::vec(proptest::sample::select(vec!["a", "B", "c", "ab"]), 0..5),
            b in proptest::collection::vec(proptest::sample::select(vec!["a", "B", "c", "ab"]), 0..5),
        ) {
            let build = |names: &[&str]| names.iter().fold(Path::root(), |p, n| p.child_unchecked(Token::new(n)));
            let (pa, pb) = (build(&a), build(&b));
            proptest::prop_assert_eq!(pa.cmp(&pb), pa.elements().cmp(&pb.elements()));
        }
    }

    #[test]
    fn a_path_100000_levels_deep_builds_traverses_and_drops() {
        let mut path = Path::root();
        let name = Token::new("level");
        for _ in 0..100_000 {
            path = path.append_child(name).unwrap();
        }
        assert_eq!(path.element_count(), 100_000);
        assert_eq!(path.ancestors().count(), 100_001);
        let copy = Path::parse(&path.to_string()).unwrap();
        assert_eq!(copy, path);
        assert!(copy.has_prefix(&p("/level/level")));
        drop(copy);
        drop(path);
    }

    #[test]
    fn jump_pointers_agree_with_walking_up() {
        let name = Token::new("j");
        let mut chain = vec![Path::root()];
        for _ in 0..1500 {
            let next = chain.last().unwrap().append_child(name).unwrap();
            chain.push(next);
        }
        let leaf = chain.last().unwrap();
        for (count, expected) in chain.iter().enumerate() {
            assert_eq!(
                leaf.ancestor_with_element_count(count).as_ref(),
                Some(expected)
            );
            assert!(leaf.has_prefix(expected));
        }
        assert_eq!(leaf.ancestor_with_element_count(1501), None);
        // Two branches that part at every depth: the order is decided by the names just
        // below the fork, however deep the rest goes.
        for fork in [0, 1, 2, 3, 7, 64, 999, 1499] {
            let a = chain[fork]
                .append_elements(&[Token::new("a"), name, name])
                .unwrap();
            let b = chain[fork]
                .append_elements(&[Token::new("b"), name])
                .unwrap();
            assert_eq!(a.cmp(&b), Ordering::Less);
            assert_eq!(b.cmp(&a), Ordering::Greater);
            assert_eq!(a.common_prefix(&b), chain[fork]);
            assert!(chain[fork] < a && !b.has_prefix(&a));
        }
    }

    #[test]
    fn interned_nodes_are_released_and_rebuilt() {
        let parent = p("/Interning/Parent");
        let child = parent.append_child(Token::new("Child")).unwrap();
        assert_eq!(crate::sync::leaf::lock(&parent.0.children).len(), 1);
        drop(child);
        assert!(
            crate::sync::leaf::lock(&parent.0.children).is_empty(),
            "a dropped child leaves no entry"
        );
        let again = p("/Interning/Parent/Child");
        assert_eq!(again.parent(), Some(&parent));
    }

    #[test]
    fn interning_is_consistent_across_threads() {
        let built: Vec<Vec<Path>> = std::thread::scope(|scope| {
            let workers: Vec<_> = (0..4)
                .map(|_| {
                    scope.spawn(|| {
                        (0..500)
                            .map(|i| p(&format!("/Threads/P{}/Q", i % 50)))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            workers.into_iter().map(|w| w.join().unwrap()).collect()
        });
        for paths in &built[1..] {
            for (a, b) in paths.iter().zip(&built[0]) {
                assert!(a.ptr_eq(b));
            }
        }
    }
}
