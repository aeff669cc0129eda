//! The `materialBindings` schema: binding purpose → bound material.
//!
//! The all-purpose binding has the empty token as its purpose. Purposes such as `preview` and
//! `full` fall back to it ([`MaterialBindingsSchema::resolved_binding`]).

use crate::path::Path;
use crate::token::Token;
use crate::tokens::tokens;

crate::schema::map_schema! {
    /// `materialBindings`: purpose (`""` = all purposes) → [`MaterialBindingSchema`].
    MaterialBindingsSchema, MaterialBindingsSchemaBuilder, locator [material_bindings], element MaterialBindingSchema, get binding;
}

crate::schema::schema! {
    /// One binding: the material's path and the binding strength.
    MaterialBindingSchema, MaterialBindingSchemaBuilder;
    /// The bound material prim.
    path: sampled<Path> = path,
    /// `strongerThanDescendants` or `weakerThanDescendants` (the default when absent).
    binding_strength: sampled<Token> = binding_strength,
}

impl MaterialBindingsSchema {
    /// The binding for `purpose`, else the all-purpose binding (as Hydra's
    /// `GetMaterialBinding(purpose)`).
    pub fn resolved_binding(&self, purpose: Token) -> Option<MaterialBindingSchema> {
        self.binding(purpose)
            .or_else(|| self.binding(tokens().empty))
    }
}

impl MaterialBindingSchema {
    /// True if the binding is marked `strongerThanDescendants`.
    pub fn is_stronger_than_descendants(&self) -> bool {
        self.binding_strength()
            .and_then(|strength| strength.value(0.0).ok())
            .is_some_and(|strength| strength == tokens().stronger_than_descendants)
    }
}
