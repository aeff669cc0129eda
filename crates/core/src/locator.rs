//! Data source locators: addresses below a prim, such as `primvars/points/primvarValue`.
//!
//! A [`Locator`] is a short sequence of tokens (up to four without heap allocation). The
//! semantics are those of Hydra's `HdDataSourceLocator`:
//!
//! - the empty locator addresses the whole prim, is a prefix of every locator and intersects
//!   every locator;
//! - [`Locator::from_token`] with the empty token gives the empty locator (as Hydra's one-token
//!   constructor does), while [`Locator::new`] keeps empty tokens, which the all-purpose
//!   material binding key `""` needs (`materialBindings/""`);
//! - ordering is lexicographic per token by token bytes, a prefix before any longer locator, so
//!   a locator's descendants follow it directly in sorted order ([`crate::locator_set`]
//!   depends on this).

use std::cmp::Ordering;
use std::fmt;

use smallvec::SmallVec;

use crate::token::Token;

/// The inline capacity of a locator: longer ones spill to the heap.
pub const LOCATOR_INLINE_TOKENS: usize = 4;

/// Why a string is not a locator.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LocatorError {
    /// A `/`-separated form had an empty element (`a//b`, `/a`, `a/`).
    #[error("locator {text:?} has an empty element")]
    EmptyElement {
        /// The offending text.
        text: String,
    },
}

/// An address below a prim; see the module docs.
#[derive(PartialEq, Eq, Hash, Default)]
pub struct Locator {
    elements: SmallVec<[Token; LOCATOR_INLINE_TOKENS]>,
}

impl Clone for Locator {
    /// A copy of the tokens' slice: `SmallVec`'s own clone extends element by element, which
    /// was the largest cost of translating dirty bits (a locator cloned from a table per bit).
    fn clone(&self) -> Locator {
        Locator {
            elements: SmallVec::from_slice(&self.elements),
        }
    }
}

impl Locator {
    /// The empty locator: the whole prim.
    pub fn empty() -> Locator {
        Locator::default()
    }

    /// A locator of the given tokens, empty tokens included.
    pub fn new(elements: &[Token]) -> Locator {
        Locator {
            elements: SmallVec::from_slice(elements),
        }
    }

    /// A one-element locator; the empty token gives the empty locator (as in Hydra).
    pub fn from_token(token: Token) -> Locator {
        if token.is_empty() {
            Locator::empty()
        } else {
            Locator::new(&[token])
        }
    }

    /// Parses `a/b/c`; the empty string is the empty locator.
    pub fn parse(text: &str) -> Result<Locator, LocatorError> {
        if text.is_empty() {
            return Ok(Locator::empty());
        }
        let mut elements = SmallVec::new();
        for element in text.split('/') {
            if element.is_empty() {
                return Err(LocatorError::EmptyElement {
                    text: text.to_owned(),
                });
            }
            elements.push(Token::new(element));
        }
        Ok(Locator { elements })
    }

    /// The tokens, first to last.
    pub fn elements(&self) -> &[Token] {
        &self.elements
    }

    /// Number of tokens.
    pub fn len(&self) -> usize {
        self.elements.len()
    }

    /// True for the empty locator.
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }

    /// The token at `index`, or `None` out of range.
    pub fn element(&self, index: usize) -> Option<Token> {
        self.elements.get(index).copied()
    }

    /// The first token; the empty token for the empty locator.
    pub fn first(&self) -> Token {
        self.elements.first().copied().unwrap_or_default()
    }

    /// The last token; the empty token for the empty locator.
    pub fn last(&self) -> Token {
        self.elements.last().copied().unwrap_or_default()
    }

    /// This locator with `token` appended.
    pub fn append(&self, token: Token) -> Locator {
        let mut elements = self.elements.clone();
        elements.push(token);
        Locator { elements }
    }

    /// This locator followed by all of `other`.
    pub fn append_locator(&self, other: &Locator) -> Locator {
        let mut elements = self.elements.clone();
        elements.extend_from_slice(&other.elements);
        Locator { elements }
    }

    /// `other` followed by this locator.
    pub fn prepend_locator(&self, other: &Locator) -> Locator {
        other.append_locator(self)
    }

    /// This locator with its last token replaced; the empty locator is returned unchanged.
    pub fn replace_last(&self, token: Token) -> Locator {
        let mut elements = self.elements.clone();
        if let Some(last) = elements.last_mut() {
            *last = token;
        }
        Locator { elements }
    }

    /// This locator without its last token (empty when it has fewer than two).
    pub fn remove_last(&self) -> Locator {
        match self.elements.split_last() {
            Some((_, rest)) => Locator::new(rest),
            None => Locator::empty(),
        }
    }

    /// This locator without its first token (empty when it has fewer than two).
    pub fn remove_first(&self) -> Locator {
        match self.elements.split_first() {
            Some((_, rest)) => Locator::new(rest),
            None => Locator::empty(),
        }
    }

    /// True if `prefix` is empty, equal to this locator, or a leading part of it.
    pub fn has_prefix(&self, prefix: &Locator) -> bool {
        self.elements.starts_with(&prefix.elements)
    }

    /// The longest common leading part.
    pub fn common_prefix(&self, other: &Locator) -> Locator {
        let count = self
            .elements
            .iter()
            .zip(other.elements.iter())
            .take_while(|(a, b)| a == b)
            .count();
        Locator::new(&self.elements[..count])
    }

    /// Replaces the leading `old` by `new`; unchanged when `old` is not a prefix.
    /// `a/b/c` with `a/b` replaced by the empty locator gives `c`.
    pub fn replace_prefix(&self, old: &Locator, new: &Locator) -> Locator {
        if !self.has_prefix(old) {
            return self.clone();
        }
        let mut elements = new.elements.clone();
        elements.extend_from_slice(&self.elements[old.len()..]);
        Locator { elements }
    }

    /// True if either is a prefix of the other (the empty locator intersects everything).
    pub fn intersects(&self, other: &Locator) -> bool {
        let count = self.len().min(other.len());
        self.elements[..count] == other.elements[..count]
    }
}

impl Ord for Locator {
    fn cmp(&self, other: &Locator) -> Ordering {
        self.elements.as_slice().cmp(other.elements.as_slice())
    }
}

impl PartialOrd for Locator {
    fn partial_cmp(&self, other: &Locator) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Display for Locator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, element) in self.elements.iter().enumerate() {
            if i > 0 {
                f.write_str("/")?;
            }
            f.write_str(element.as_str())?;
        }
        Ok(())
    }
}

impl fmt::Debug for Locator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Locator({self})")
    }
}

impl From<&[Token]> for Locator {
    fn from(elements: &[Token]) -> Locator {
        Locator::new(elements)
    }
}

impl<const N: usize> From<[Token; N]> for Locator {
    fn from(elements: [Token; N]) -> Locator {
        Locator::new(&elements)
    }
}

impl FromIterator<Token> for Locator {
    fn from_iter<I: IntoIterator<Item = Token>>(iter: I) -> Locator {
        Locator {
            elements: iter.into_iter().collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn l(text: &str) -> Locator {
        Locator::parse(text).expect("valid test locator")
    }

    #[test]
    fn construction_and_parsing() {
        assert!(l("").is_empty());
        assert_eq!(l("a/b").len(), 2);
        assert_eq!(l("a/b").to_string(), "a/b");
        assert!(Locator::parse("a//b").is_err());
        assert!(Locator::parse("/a").is_err());
        assert!(Locator::parse("a/").is_err());
        // The one-token constructor drops an empty token; the general one keeps it.
        assert!(Locator::from_token(Token::empty()).is_empty());
        let all_purpose = Locator::new(&[Token::new("materialBindings"), Token::empty()]);
        assert_eq!(all_purpose.len(), 2);
        assert_eq!(all_purpose.last(), Token::empty());
    }

    #[test]
    fn first_last_and_removal_edges() {
        assert_eq!(l("").first(), Token::empty());
        assert_eq!(l("").last(), Token::empty());
        assert_eq!(l("a/b").first(), Token::new("a"));
        assert_eq!(l("a/b").last(), Token::new("b"));
        assert_eq!(l("a").remove_last(), l(""));
        assert_eq!(l("a").remove_first(), l(""));
        assert_eq!(l("").remove_last(), l(""));
        assert_eq!(l("a/b/c").remove_first(), l("b/c"));
        assert_eq!(l("a/b/c").remove_last(), l("a/b"));
        assert_eq!(l("").replace_last(Token::new("x")), l(""));
        assert_eq!(l("a/b").replace_last(Token::new("x")), l("a/x"));
        assert_eq!(l("a/b").element(1), Some(Token::new("b")));
        assert_eq!(l("a/b").element(2), None);
    }

    #[test]
    fn append_prefix_and_intersection() {
        assert_eq!(l("a").append(Token::new("b")), l("a/b"));
        assert_eq!(l("a/b").append_locator(&l("c/d/e")), l("a/b/c/d/e"));
        assert_eq!(l("c").prepend_locator(&l("a/b")), l("a/b/c"));
        assert!(l("a/b").has_prefix(&l("")));
        assert!(l("a/b").has_prefix(&l("a/b")));
        assert!(!l("a/b").has_prefix(&l("a/b/c")));
        assert!(!l("ab").has_prefix(&l("a")));
        assert_eq!(l("a/b/c").common_prefix(&l("a/b/d")), l("a/b"));
        assert_eq!(l("a/b/c").replace_prefix(&l("a/b"), &l("")), l("c"));
        assert_eq!(l("a/b/c").replace_prefix(&l("a"), &l("x/y")), l("x/y/b/c"));
        assert_eq!(l("q/b").replace_prefix(&l("a"), &l("x")), l("q/b"));
        assert!(l("").intersects(&l("a/b")));
        assert!(l("a/b").intersects(&l("")));
        assert!(l("a").intersects(&l("a/b")));
        assert!(l("a/b").intersects(&l("a")));
        assert!(!l("a/b").intersects(&l("a/c")));
    }

    #[test]
    fn order_puts_prefix_first_and_compares_bytes() {
        assert!(l("") < l("a"));
        assert!(l("a") < l("a/b"));
        assert!(l("a/b") < l("b"));
        assert!(l("a/z") < l("b"));
        assert!(l("extComputationPrimvars") < l("extent"));
        assert!(l("Z") < l("a"));
    }

    #[test]
    fn long_locators_spill_without_changing_meaning() {
        let long = l("a/b/c/d/e/f/g");
        assert_eq!(long.len(), 7);
        assert!(long.has_prefix(&l("a/b/c/d/e")));
        assert_eq!(long.to_string(), "a/b/c/d/e/f/g");
    }
}
