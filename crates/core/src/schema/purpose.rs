//! The `purpose` schema.

use crate::token::Token;

crate::schema::schema! {
    /// `purpose/purpose`: `geometry` (USD's `default`), `render`, `proxy` or `guide`.
    PurposeSchema, PurposeSchemaBuilder, locator [purpose];
    /// The purpose token.
    purpose: sampled<Token> = purpose,
}
