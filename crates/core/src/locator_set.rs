//! Sets of locators, closed under descendants.
//!
//! A [`LocatorSet`] stands for every locator that has one of its *generators* as a prefix. The
//! generators are kept as a minimal sorted list: sorted by [`Locator`] order and with no
//! generator a prefix of another. Inserting `a` removes `a/...`; inserting `a/b` when `a` is
//! present changes nothing; so `{a, a/b} == {a}`. The set holding only the empty locator is the
//! **universal set**: it contains every locator. The empty set contains nothing.
//!
//! Because a locator's descendants follow it directly in sorted order, every operation is a
//! binary search or a single linear merge:
//!
//! | operation | cost (n, m generators) |
//! |---|---|
//! | [`insert`](LocatorSet::insert), [`contains`](LocatorSet::contains), [`intersects`](LocatorSet::intersects) | O(log n) search (+ removal of descendants) |
//! | [`append`](LocatorSet::append) | O(1) when the locator sorts last |
//! | [`insert_set`](LocatorSet::insert_set), [`union`](LocatorSet::union), [`intersects_set`](LocatorSet::intersects_set), [`intersection_set`](LocatorSet::intersection_set) | O(n + m) merge |
//! | [`replace_prefix`](LocatorSet::replace_prefix) | O(n): the replaced generators form one sorted run, merged back |
//! | [`intersection`](LocatorSet::intersection) with a locator | O(log n + k) |
//!
//! [`intersection`](LocatorSet::intersection) follows Hydra: `{primvars/color} ∩ primvars` is
//! `{primvars/color}` and `{primvars} ∩ primvars/color` is `{primvars/color}`.
//! [`replace_prefix`](LocatorSet::replace_prefix) changes only generators that have the old
//! prefix (an ancestor of it is left alone, as in Hydra) and re-normalizes, so replaced
//! generators can merge with others.

use std::fmt;

use smallvec::SmallVec;

use crate::locator::Locator;

/// A set of locators closed under descendants; see the module docs.
#[derive(PartialEq, Eq, Hash, Default)]
pub struct LocatorSet {
    /// One generator inline, more on the heap: a notice entry is then 56 bytes instead of 176
    /// with four inline, and a root edit over 400k cached prims, whose entries carry one
    /// locator each, costs half as much per entry (`cargo bench --bench filters`); a set of
    /// several locators (a legacy mark of several bits) pays one allocation (ARCHITECTURE.md).
    generators: SmallVec<[Locator; 1]>,
}

impl Clone for LocatorSet {
    /// A one-locator set (most notice entries) is rebuilt around its locator's copy:
    /// `SmallVec`'s own clone extends element by element, which cost a batch that clones one
    /// set per prim (a mark of every rprim) more than the rest of each entry's handling.
    fn clone(&self) -> LocatorSet {
        let generators = match self.generators.as_slice() {
            [one] => SmallVec::from_buf([one.clone()]),
            many => many.iter().cloned().collect(),
        };
        LocatorSet { generators }
    }
}

/// Pushes `candidate` unless the last kept generator already covers it. Fed in sorted order,
/// this keeps the list minimal: a covered locator's nearest covering generator is the last one
/// kept (everything between a generator and its descendants is itself a descendant).
fn push_normalized(out: &mut SmallVec<[Locator; 1]>, candidate: Locator) {
    if out.last().is_some_and(|last| candidate.has_prefix(last)) {
        return;
    }
    out.push(candidate);
}

fn merge_sorted(
    a: impl IntoIterator<Item = Locator>,
    b: impl IntoIterator<Item = Locator>,
    capacity: usize,
) -> SmallVec<[Locator; 1]> {
    let mut out = SmallVec::with_capacity(capacity);
    let mut a = a.into_iter().peekable();
    let mut b = b.into_iter().peekable();
    loop {
        let next = match (a.peek(), b.peek()) {
            (Some(x), Some(y)) => {
                if x <= y {
                    a.next()
                } else {
                    b.next()
                }
            }
            (Some(_), None) => a.next(),
            (None, Some(_)) => b.next(),
            (None, None) => break,
        };
        if let Some(locator) = next {
            push_normalized(&mut out, locator);
        }
    }
    out
}

impl LocatorSet {
    /// The empty set.
    pub fn new() -> LocatorSet {
        LocatorSet::default()
    }

    /// The universal set `{""}`: every locator.
    pub fn universal() -> LocatorSet {
        LocatorSet::from(Locator::empty())
    }

    /// True for the universal set.
    pub fn is_universal(&self) -> bool {
        self.generators.len() == 1 && self.generators[0].is_empty()
    }

    /// True for the empty set.
    pub fn is_empty(&self) -> bool {
        self.generators.is_empty()
    }

    /// Number of generators.
    pub fn len(&self) -> usize {
        self.generators.len()
    }

    /// The generators, sorted and minimal.
    pub fn iter(&self) -> std::slice::Iter<'_, Locator> {
        self.generators.iter()
    }

    /// The generators as a slice.
    pub fn as_slice(&self) -> &[Locator] {
        &self.generators
    }

    fn lower_bound(&self, locator: &Locator) -> usize {
        self.generators.partition_point(|g| g < locator)
    }

    /// A set from generators the caller guarantees are sorted and minimal (checked in debug
    /// builds): for precomputed tables on hot paths.
    pub(crate) fn from_sorted_minimal(generators: SmallVec<[Locator; 1]>) -> LocatorSet {
        debug_assert!(
            generators
                .windows(2)
                .all(|w| w[0] < w[1] && !w[1].has_prefix(&w[0]))
        );
        LocatorSet { generators }
    }

    /// Adds `locator` (and so all its descendants).
    pub fn insert(&mut self, locator: Locator) {
        let position = self.lower_bound(&locator);
        if self.generators.get(position) == Some(&locator) {
            return;
        }
        if position > 0 && locator.has_prefix(&self.generators[position - 1]) {
            return;
        }
        let end = position
            + self.generators[position..]
                .iter()
                .take_while(|g| g.has_prefix(&locator))
                .count();
        self.generators.drain(position..end);
        self.generators.insert(position, locator);
    }

    /// Adds `locator`; O(1) when it sorts after every generator (translators emit locators in
    /// sorted order for this reason), otherwise the same as [`LocatorSet::insert`].
    pub fn append(&mut self, locator: Locator) {
        match self.generators.last() {
            Some(last) if &locator > last => {
                if !locator.has_prefix(last) {
                    self.generators.push(locator);
                }
            }
            None => self.generators.push(locator),
            Some(_) => self.insert(locator),
        }
    }

    /// Adds every locator of `other` in one merge pass.
    pub fn insert_set(&mut self, other: &LocatorSet) {
        if other.is_empty() {
            return;
        }
        if self.is_empty() {
            self.generators = other.generators.clone();
            return;
        }
        let capacity = self.len() + other.len();
        let mine = std::mem::take(&mut self.generators);
        self.generators = merge_sorted(mine, other.generators.iter().cloned(), capacity);
    }

    /// The union of both sets.
    pub fn union(&self, other: &LocatorSet) -> LocatorSet {
        let mut result = self.clone();
        result.insert_set(other);
        result
    }

    /// True if `locator` is in the set: some generator is a prefix of it.
    pub fn contains(&self, locator: &Locator) -> bool {
        let at_or_before = self.generators.partition_point(|g| g <= locator);
        at_or_before > 0 && locator.has_prefix(&self.generators[at_or_before - 1])
    }

    /// True if `locator` and the set share a locator: a generator is a prefix of `locator`,
    /// or `locator` is a prefix of a generator. The empty locator intersects any non-empty set.
    pub fn intersects(&self, locator: &Locator) -> bool {
        if self.contains(locator) {
            return true;
        }
        let position = self.lower_bound(locator);
        self.generators
            .get(position)
            .is_some_and(|g| g.has_prefix(locator))
    }

    /// True if the two sets share a locator (one merge pass). The empty set intersects
    /// nothing; the universal set intersects every non-empty set.
    pub fn intersects_set(&self, other: &LocatorSet) -> bool {
        let (a, b) = (&self.generators, &other.generators);
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            if a[i].intersects(&b[j]) {
                return true;
            }
            // Neither is a prefix of the other, so the smaller one cannot intersect anything
            // later in the other list.
            if a[i] < b[j] {
                i += 1;
            } else {
                j += 1;
            }
        }
        false
    }

    /// The part of the set under `locator`: `{locator}` if the set contains it, otherwise the
    /// generators that have `locator` as a prefix.
    pub fn intersection(&self, locator: &Locator) -> LocatorSet {
        if self.contains(locator) {
            return LocatorSet::from(locator.clone());
        }
        let position = self.lower_bound(locator);
        LocatorSet {
            generators: self.generators[position..]
                .iter()
                .take_while(|g| g.has_prefix(locator))
                .cloned()
                .collect(),
        }
    }

    /// The generators that have `locator` as a prefix (itself included), as a slice: O(log n).
    pub fn under(&self, locator: &Locator) -> &[Locator] {
        let start = self.lower_bound(locator);
        let count = self.generators[start..]
            .iter()
            .take_while(|g| g.has_prefix(locator))
            .count();
        &self.generators[start..start + count]
    }

    /// The locators in both sets (one merge pass).
    pub fn intersection_set(&self, other: &LocatorSet) -> LocatorSet {
        let (a, b) = (&self.generators, &other.generators);
        let (mut i, mut j) = (0, 0);
        let mut out = SmallVec::new();
        while i < a.len() && j < b.len() {
            if b[j].has_prefix(&a[i]) {
                push_normalized(&mut out, b[j].clone());
                j += 1;
            } else if a[i].has_prefix(&b[j]) {
                push_normalized(&mut out, a[i].clone());
                i += 1;
            } else if a[i] < b[j] {
                i += 1;
            } else {
                j += 1;
            }
        }
        LocatorSet { generators: out }
    }

    /// Replaces the prefix `old` by `new` in every generator that has it, then re-normalizes.
    pub fn replace_prefix(&self, old: &Locator, new: &Locator) -> LocatorSet {
        if self.is_empty() || old == new {
            return self.clone();
        }
        let start = self.lower_bound(old);
        let end = start
            + self.generators[start..]
                .iter()
                .take_while(|g| g.has_prefix(old))
                .count();
        if start == end {
            return self.clone();
        }
        // Replacing a shared prefix keeps the run sorted, and the rest is still sorted: one merge.
        let replaced = self.generators[start..end]
            .iter()
            .map(|g| g.replace_prefix(old, new));
        let kept = self.generators[..start]
            .iter()
            .chain(&self.generators[end..])
            .cloned();
        LocatorSet {
            generators: merge_sorted(kept, replaced, self.len()),
        }
    }
}

impl From<Locator> for LocatorSet {
    fn from(locator: Locator) -> LocatorSet {
        let mut generators = SmallVec::new();
        generators.push(locator);
        LocatorSet { generators }
    }
}

impl FromIterator<Locator> for LocatorSet {
    fn from_iter<I: IntoIterator<Item = Locator>>(iter: I) -> LocatorSet {
        let mut sorted: SmallVec<[Locator; 1]> = iter.into_iter().collect();
        sorted.sort_unstable();
        let mut generators = SmallVec::with_capacity(sorted.len());
        for locator in sorted {
            push_normalized(&mut generators, locator);
        }
        LocatorSet { generators }
    }
}

impl<'a> IntoIterator for &'a LocatorSet {
    type Item = &'a Locator;
    type IntoIter = std::slice::Iter<'a, Locator>;

    fn into_iter(self) -> Self::IntoIter {
        self.generators.iter()
    }
}

impl fmt::Display for LocatorSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            return f.write_str("{ }");
        }
        f.write_str("{ ")?;
        for (i, locator) in self.generators.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            if locator.is_empty() {
                f.write_str("<universal>")?;
            } else {
                write!(f, "{locator}")?;
            }
        }
        f.write_str(" }")
    }
}

impl fmt::Debug for LocatorSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "LocatorSet{self}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::token::Token;
    use proptest::prelude::*;

    fn l(text: &str) -> Locator {
        Locator::parse(text).expect("valid test locator")
    }

    fn set(items: &[&str]) -> LocatorSet {
        items.iter().map(|t| l(t)).collect()
    }

    #[test]
    fn a_clone_is_the_same_set_inline_or_spilled() {
        for items in [
            &[][..],
            &[""][..],
            &["xform"][..],
            &["primvars/points", "xform"][..],
            &[
                "a/b/c/d/e/f/g/h/i",
                "mesh",
                "primvars/normals",
                "visibility",
            ][..],
        ] {
            let original = set(items);
            let clone = original.clone();
            assert_eq!(clone, original, "{items:?}");
            assert_eq!(clone.iter().count(), original.iter().count());
        }
    }

    #[test]
    fn normal_form() {
        assert_eq!(set(&["a/b", "a"]), set(&["a"]));
        assert_eq!(
            set(&["b", "a/c", "a/b"]).as_slice(),
            &[l("a/b"), l("a/c"), l("b")]
        );
        assert_eq!(set(&["a", "", "b"]), LocatorSet::universal());
        assert!(LocatorSet::universal().is_universal());
        assert!(!set(&["a"]).is_universal());
        assert_eq!(set(&["a", "a"]).len(), 1);
    }

    #[test]
    fn insert_and_append() {
        let mut s = set(&["a/b", "a/c", "b"]);
        s.insert(l("a/b/x"));
        assert_eq!(s, set(&["a/b", "a/c", "b"]));
        s.insert(l("a"));
        assert_eq!(s, set(&["a", "b"]));
        s.append(l("c"));
        s.append(l("c/d"));
        s.append(l("a/q"));
        assert_eq!(s, set(&["a", "b", "c"]));
        s.insert(l(""));
        assert!(s.is_universal());
    }

    #[test]
    fn contains_and_intersects() {
        let s = set(&["primvars/points", "xform"]);
        assert!(s.contains(&l("xform/matrix")));
        assert!(s.contains(&l("primvars/points")));
        assert!(!s.contains(&l("primvars")));
        assert!(s.intersects(&l("primvars")));
        assert!(!s.intersects(&l("primvars/normals")));
        assert!(s.intersects(&l("")));
        assert!(!LocatorSet::new().intersects(&l("")));
        assert!(!LocatorSet::new().contains(&l("")));
        assert!(LocatorSet::universal().contains(&l("anything/at/all")));
        assert!(LocatorSet::universal().intersects_set(&s));
        assert!(!LocatorSet::universal().intersects_set(&LocatorSet::new()));
        assert!(!LocatorSet::new().intersects_set(&LocatorSet::new()));
        assert!(s.intersects_set(&set(&["primvars"])));
        assert!(!s.intersects_set(&set(&["mesh", "primvars/normals"])));
    }

    #[test]
    fn intersection_with_a_locator_follows_hydra() {
        assert_eq!(
            set(&["primvars/color"]).intersection(&l("primvars")),
            set(&["primvars/color"])
        );
        assert_eq!(
            set(&["primvars"]).intersection(&l("primvars/color")),
            set(&["primvars/color"])
        );
        assert_eq!(
            set(&["a", "primvars/color", "primvars/points", "z"]).intersection(&l("primvars")),
            set(&["primvars/color", "primvars/points"])
        );
        assert!(set(&["xform"]).intersection(&l("primvars")).is_empty());
        assert_eq!(
            set(&["a", "primvars/color", "primvars/points", "z"]).under(&l("primvars")),
            &[l("primvars/color"), l("primvars/points")]
        );
        assert!(set(&["primvars"]).under(&l("primvars/color")).is_empty());
        assert_eq!(
            LocatorSet::universal().intersection(&l("mesh")),
            set(&["mesh"])
        );
        assert_eq!(set(&["mesh"]).intersection(&l("")), set(&["mesh"]));
    }

    #[test]
    fn replace_prefix_merges_elements() {
        let s = set(&["a/x", "b", "c"]);
        assert_eq!(s.replace_prefix(&l("a"), &l("b")), set(&["b", "c"]));
        assert_eq!(s.replace_prefix(&l("a/x"), &l("")), LocatorSet::universal());
        assert_eq!(s.replace_prefix(&l("q"), &l("z")), s);
        assert_eq!(s.replace_prefix(&l("a"), &l("a")), s);
        // An ancestor of the old prefix is left alone, as in Hydra.
        assert_eq!(set(&["a"]).replace_prefix(&l("a/b"), &l("c")), set(&["a"]));
        assert_eq!(
            LocatorSet::new().replace_prefix(&l(""), &l("a")),
            LocatorSet::new()
        );
        assert_eq!(
            LocatorSet::universal().replace_prefix(&l(""), &l("a")),
            set(&["a"])
        );
    }

    #[test]
    fn display() {
        assert_eq!(set(&["b", "a/c"]).to_string(), "{ a/c, b }");
        assert_eq!(LocatorSet::new().to_string(), "{ }");
        assert_eq!(LocatorSet::universal().to_string(), "{ <universal> }");
    }

    // --- laws against a naive model: a set is any list of generators ---

    fn naive_contains(model: &[Locator], locator: &Locator) -> bool {
        model.iter().any(|g| locator.has_prefix(g))
    }

    fn naive_normal_form(model: &[Locator]) -> Vec<Locator> {
        let mut out: Vec<Locator> = model
            .iter()
            .filter(|x| !model.iter().any(|g| g != *x && x.has_prefix(g)))
            .cloned()
            .collect();
        out.sort();
        out.dedup();
        out
    }

    fn locator_strategy() -> impl Strategy<Value = Locator> {
        let token = prop_oneof![Just("a"), Just("b"), Just("B"), Just("c"), Just("")];
        prop::collection::vec(token, 0..4)
            .prop_map(|names| names.into_iter().map(Token::new).collect())
    }

    fn model_strategy() -> impl Strategy<Value = Vec<Locator>> {
        prop::collection::vec(locator_strategy(), 0..7)
    }

    fn of(model: &[Locator]) -> LocatorSet {
        model.iter().cloned().collect()
    }

    proptest! {
        #[test]
        fn construction_gives_the_naive_normal_form(model in model_strategy()) {
            let s = of(&model);
            let expected = naive_normal_form(&model);
            prop_assert_eq!(s.as_slice(), expected.as_slice());
            for pair in s.as_slice().windows(2) {
                prop_assert!(pair[0] < pair[1]);
                prop_assert!(!pair[1].has_prefix(&pair[0]));
            }
        }

        #[test]
        fn insert_and_append_agree_with_the_model(model in model_strategy(), extra in locator_strategy()) {
            let mut inserted = of(&model);
            inserted.insert(extra.clone());
            let mut appended = of(&model);
            appended.append(extra.clone());
            let mut bigger = model.clone();
            bigger.push(extra);
            prop_assert_eq!(&inserted, &of(&bigger));
            prop_assert_eq!(&appended, &of(&bigger));
        }

        #[test]
        fn union_is_commutative_associative_idempotent(
            a in model_strategy(), b in model_strategy(), c in model_strategy()
        ) {
            let (sa, sb, sc) = (of(&a), of(&b), of(&c));
            prop_assert_eq!(sa.union(&sb), sb.union(&sa));
            prop_assert_eq!(sa.union(&sb).union(&sc), sa.union(&sb.union(&sc)));
            prop_assert_eq!(sa.union(&sa), sa.clone());
            let concatenated: Vec<Locator> = a.iter().chain(&b).cloned().collect();
            prop_assert_eq!(sa.union(&sb), of(&concatenated));
        }

        #[test]
        fn queries_agree_with_the_model(model in model_strategy(), probe in locator_strategy()) {
            let s = of(&model);
            prop_assert_eq!(s.contains(&probe), naive_contains(&model, &probe));
            prop_assert_eq!(s.intersects(&probe), model.iter().any(|g| g.intersects(&probe)));
            let naive: Vec<Locator> = model
                .iter()
                .filter(|g| g.intersects(&probe))
                .map(|g| if probe.has_prefix(g) { probe.clone() } else { g.clone() })
                .collect();
            prop_assert_eq!(s.intersection(&probe), of(&naive));
        }

        #[test]
        fn set_queries_agree_with_the_model(a in model_strategy(), b in model_strategy()) {
            let (sa, sb) = (of(&a), of(&b));
            let naive_intersects = a.iter().any(|x| b.iter().any(|y| x.intersects(y)));
            prop_assert_eq!(sa.intersects_set(&sb), naive_intersects);
            prop_assert_eq!(sb.intersects_set(&sa), naive_intersects);
            let naive_meet: Vec<Locator> = a
                .iter()
                .flat_map(|x| b.iter().filter(|y| x.intersects(y)).map(move |y| {
                    if y.has_prefix(x) { y.clone() } else { x.clone() }
                }))
                .collect();
            prop_assert_eq!(sa.intersection_set(&sb), of(&naive_meet));
        }

        #[test]
        fn replace_prefix_agrees_with_the_model(
            model in model_strategy(), old in locator_strategy(), new in locator_strategy()
        ) {
            let naive: Vec<Locator> = naive_normal_form(&model)
                .iter()
                .map(|g| g.replace_prefix(&old, &new))
                .collect();
            prop_assert_eq!(of(&model).replace_prefix(&old, &new), of(&naive));
        }
    }
}
