//! What a legacy prim lists: the names of its data, decided by its class and type once, when
//! the prim is inserted (the table is in [`legacy_prim`](super::legacy_prim)'s docs).

use hydra_core::legacy::PrimClass;
use hydra_core::legacy::translator::light_types;
use hydra_core::token::Token;
use hydra_core::tokens::{Tokens, tokens};

/// What every rprim lists; meshes and basis curves add their own container.
const GPRIM: [Name; 7] = [
    Name::Xform,
    Name::Visibility,
    Name::Purpose,
    Name::Extent,
    Name::MaterialBindings,
    Name::InstancedBy,
    Name::Primvars,
];
const MESH: [Name; 8] = gprim_and(Name::Mesh);
const BASIS_CURVES: [Name; 8] = gprim_and(Name::BasisCurves);

const fn gprim_and(last: Name) -> [Name; 8] {
    let mut names = [last; 8];
    let mut i = 0;
    while i < GPRIM.len() {
        names[i] = GPRIM[i];
        i += 1;
    }
    names
}

/// A name a legacy prim can list.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Name {
    Xform,
    Visibility,
    Purpose,
    Extent,
    MaterialBindings,
    InstancedBy,
    Primvars,
    Mesh,
    BasisCurves,
    Camera,
    Light,
    Material,
    InstancerTopology,
}

impl Name {
    /// The name's token in `t` (taken as an argument: `get` compares against several names,
    /// and each `tokens()` call is a check of the lazily built table).
    pub(crate) fn token(self, t: &Tokens) -> Token {
        match self {
            Name::Xform => t.xform,
            Name::Visibility => t.visibility,
            Name::Purpose => t.purpose,
            Name::Extent => t.extent,
            Name::MaterialBindings => t.material_bindings,
            Name::InstancedBy => t.instanced_by,
            Name::Primvars => t.primvars,
            Name::Mesh => t.mesh,
            Name::BasisCurves => t.basis_curves,
            Name::Camera => t.camera,
            Name::Light => t.light,
            Name::Material => t.material,
            Name::InstancerTopology => t.instancer_topology,
        }
    }
}

const CAMERA: [Name; 2] = [Name::Camera, Name::Xform];
const LIGHT: [Name; 3] = [Name::Light, Name::Xform, Name::Material];
const MATERIAL: [Name; 1] = [Name::Material];
const INSTANCER: [Name; 4] = [
    Name::Xform,
    Name::Primvars,
    Name::InstancerTopology,
    Name::InstancedBy,
];

/// What a prim lists, decided by its class and type once, when it is inserted (every `get`
/// and locator-addressed read consults it).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Listing {
    Mesh,
    BasisCurves,
    Gprim,
    Camera,
    Light,
    Material,
    Instancer,
    Nothing,
}

impl Listing {
    /// The listing of a prim of `class` and type `ty`.
    pub(crate) fn of(class: PrimClass, ty: Token) -> Listing {
        let t = tokens();
        match class {
            PrimClass::Rprim if ty == t.mesh => Listing::Mesh,
            PrimClass::Rprim if ty == t.basis_curves => Listing::BasisCurves,
            PrimClass::Rprim => Listing::Gprim,
            PrimClass::Sprim if ty == t.camera => Listing::Camera,
            PrimClass::Sprim if light_types().contains(&ty) => Listing::Light,
            PrimClass::Sprim if ty == t.material => Listing::Material,
            PrimClass::Instancer => Listing::Instancer,
            PrimClass::Sprim | PrimClass::Bprim => Listing::Nothing,
        }
    }

    /// The names, in listing order.
    pub(crate) const fn names(self) -> &'static [Name] {
        match self {
            Listing::Mesh => &MESH,
            Listing::BasisCurves => &BASIS_CURVES,
            Listing::Gprim => &GPRIM,
            Listing::Camera => &CAMERA,
            Listing::Light => &LIGHT,
            Listing::Material => &MATERIAL,
            Listing::Instancer => &INSTANCER,
            Listing::Nothing => &[],
        }
    }

    /// True if `name` is listed: one bit test (every read by locator asks, several times a
    /// sync, and a search of the list was some 30 instructions each).
    pub(crate) fn has(self, name: Name) -> bool {
        const MASKS: [u16; 8] = [
            Listing::Mesh.mask(),
            Listing::BasisCurves.mask(),
            Listing::Gprim.mask(),
            Listing::Camera.mask(),
            Listing::Light.mask(),
            Listing::Material.mask(),
            Listing::Instancer.mask(),
            Listing::Nothing.mask(),
        ];
        MASKS[self as usize] & (1 << name as u16) != 0
    }

    /// The names as bits, bit `n` for the name whose discriminant is `n`.
    const fn mask(self) -> u16 {
        let names = self.names();
        let mut mask = 0;
        let mut i = 0;
        while i < names.len() {
            mask |= 1 << names[i] as u16;
            i += 1;
        }
        mask
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn has_is_membership_in_the_names() {
        let listings = [
            Listing::Mesh,
            Listing::BasisCurves,
            Listing::Gprim,
            Listing::Camera,
            Listing::Light,
            Listing::Material,
            Listing::Instancer,
            Listing::Nothing,
        ];
        let names = [
            Name::Xform,
            Name::Visibility,
            Name::Purpose,
            Name::Extent,
            Name::MaterialBindings,
            Name::InstancedBy,
            Name::Primvars,
            Name::Mesh,
            Name::BasisCurves,
            Name::Camera,
            Name::Light,
            Name::Material,
            Name::InstancerTopology,
        ];
        for listing in listings {
            for name in names {
                assert_eq!(
                    listing.has(name),
                    listing.names().contains(&name),
                    "{listing:?} {name:?}"
                );
            }
        }
    }
}
