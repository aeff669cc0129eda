//! Interned strings.
//!
//! A [`Token`] is a handle to a string stored once per process. Copying, comparing for equality
//! and hashing are O(1) (pointer compare, precomputed hash). Ordering is by the bytes of the
//! string, as USD's `TfToken` orders, so upper case sorts before lower case (`"C" < "e"`): every
//! sorted structure of the crate (locator sets, dumps) relies on this.
//!
//! Interning takes a global lock; do it at the edges (parsing, schema construction), never per
//! prim on a hot path. Well-known names are pre-interned in [`crate::tokens`].

use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};

use ustr::Ustr;

use crate::sync::LazyLock;

static EMPTY: LazyLock<Token> = LazyLock::new(|| Token::new(""));

/// An interned string: `Copy`, compared by pointer, ordered by bytes.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Token(Ustr);

impl Token {
    /// Interns `text` (takes a global lock the first time a string is seen).
    pub fn new(text: &str) -> Token {
        Token(Ustr::from(text))
    }

    /// The empty token, `""`: a load from a static, no interning (`Default` and many prim
    /// states use it per prim, so it must not take the interner's lock).
    pub fn empty() -> Token {
        *EMPTY
    }

    /// The interned text.
    pub fn as_str(&self) -> &'static str {
        self.0.as_str()
    }

    /// True for the empty token.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The hash computed once at interning; stable for the life of the process.
    pub fn precomputed_hash(&self) -> u64 {
        self.0.precomputed_hash()
    }
}

impl Default for Token {
    fn default() -> Self {
        Token::empty()
    }
}

impl Hash for Token {
    fn hash<H: Hasher>(&self, state: &mut H) {
        state.write_u64(self.0.precomputed_hash());
    }
}

impl Ord for Token {
    fn cmp(&self, other: &Self) -> Ordering {
        if self.0 == other.0 {
            Ordering::Equal
        } else {
            self.as_str().as_bytes().cmp(other.as_str().as_bytes())
        }
    }
}

impl PartialOrd for Token {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Debug for Token {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.as_str())
    }
}

impl fmt::Display for Token {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl From<&str> for Token {
    fn from(text: &str) -> Self {
        Token::new(text)
    }
}

impl PartialEq<str> for Token {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}

impl PartialEq<&str> for Token {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interning_gives_equal_handles() {
        let a = Token::new("points");
        let b = Token::new(&String::from("points"));
        assert_eq!(a, b);
        assert_eq!(a.precomputed_hash(), b.precomputed_hash());
        assert_ne!(a, Token::new("normals"));
    }

    #[test]
    fn order_is_byte_order_like_usd() {
        // 'C' (0x43) sorts before 'e' (0x65): extComputationPrimvars < extent.
        assert!(Token::new("extComputationPrimvars") < Token::new("extent"));
        assert!(Token::new("Zebra") < Token::new("apple"));
        assert!(Token::empty() < Token::new("a"));
        assert_eq!(Token::new("a").cmp(&Token::new("a")), Ordering::Equal);
    }

    #[test]
    fn empty_and_default() {
        assert!(Token::empty().is_empty());
        assert_eq!(Token::default(), Token::new(""));
        assert_eq!(Token::new("x").to_string(), "x");
        assert_eq!(format!("{:?}", Token::new("x")), "\"x\"");
    }
}
