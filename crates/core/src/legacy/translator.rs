//! Dirty bits ↔ locators, both directions, per prim type.
//!
//! The frontend turns `mark_*_dirty(bits)` into Dirtied notices with these locators; the
//! backend turns Dirtied locators back into bits for `sync`. Unlike Hydra's
//! `HdDirtyBitsTranslator`, the locator → bits direction is **order-independent and
//! hierarchical**: every rule whose locator intersects the set fires, and a rule with
//! per-child refinements applies all of them when the set holds the rule's locator or an
//! ancestor of it. So `{mesh}` gives Topology | DoubleSided | SubdivTags (Hydra: DoubleSided
//! only, bug B1), `{extComputationPrimvars}` gives Primvar (Hydra: nothing, bug B2), the
//! universal set gives the type's all-dirty (Hydra: DirtyInstancer only for lights), the empty
//! set gives clean.
//!
//! # Rprims (mesh, basisCurves, points, volume, cube, sphere, cylinder, cone, capsule)
//!
//! | bit | locators (bits → locators) | back (locators → bits) |
//! |---|---|---|
//! | all of `ALL_DIRTY` | the universal set | `ALL_DIRTY` |
//! | Topology | mesh: `mesh/subdivisionScheme`, `mesh/topology`; basisCurves: `basisCurves/topology` | Topology (on points, volume and the shapes, which have no topology locator, it travels as `__dirtyBits/bit8`) |
//! | Primvar | `primvars`, `extComputationPrimvars`, and `<shape>` for a shape | **expands** to Primvar \| Points \| Normals \| Widths (`primvars` whole; deliberate, as Hydra) |
//! | Points / Normals / Widths | `primvars/points` / `primvars/normals` / `primvars/widths` (not emitted when Primvar is set: `primvars` covers them) | the same bit |
//! | DisplayStyle | `displayStyle` | **expands** to DisplayStyle \| CullStyle \| Repr |
//! | CullStyle / Repr | `displayStyle/cullStyle` / `displayStyle/reprSelector` (not emitted with DisplayStyle) | the same bit |
//! | Extent | `extent` | Extent |
//! | MaterialId | `materialBindings` | MaterialId |
//! | Transform | `xform` | Transform |
//! | Visibility | `visibility` | Visibility |
//! | DoubleSided | mesh: `mesh/doubleSided` | DoubleSided (other types: `__dirtyBits/bit12`) |
//! | SubdivTags | mesh: `mesh/subdivisionTags` | SubdivTags (other types: `__dirtyBits/bit14`) |
//! | Instancer | `instancedBy` | Instancer |
//! | InstanceIndex | `instancerTopology` | InstanceIndex |
//! | RenderTag | `purpose` | RenderTag |
//! | Categories | `categories` | Categories |
//! | VolumeField | `volumeFieldBinding` | VolumeField |
//! | InitRepr, Varying, PrimID, ComputationPrimvarDesc, NewRepr, custom bits ([`RprimDirtyBits::UNTRANSLATED`]) | `__dirtyBits/bit<N>`, one each: no scene-index consumer reads them, but they reach a legacy render delegate intact (Hydra drops PrimID and ComputationPrimvarDesc in emulation) | the same bit |
//!
//! Locators with no rule (`coordSysBinding`, `__dependencies`, `mesh/...` on a non-mesh, ...)
//! give no bits.
//!
//! # Sprims, bprims, instancers
//!
//! | type | bits → locators | locators → bits | round trip |
//! |---|---|---|---|
//! | camera | Params, ClipPlanes, WindowPolicy → `camera`; Transform → `xform` | `camera` → the three; `xform` → Transform | any one of the three **expands** to all three |
//! | every light type, `lightFilter`, `meshLight` | Params, ShadowParams, Collection → `light`; Params also → `primvars`, `visibility`; Collection also → `collections`; Resource → `material`; Transform → `xform`; Instancer → `instancedBy` | `light` → Params \| ShadowParams \| Collection \| Resource; `material` → Resource; `primvars`, `visibility` → Params; `collections` → Collection (Hydra: nothing); `xform` → Transform; `instancedBy` → Instancer | Params, ShadowParams, Collection **expand** to the four `light` bits |
//! | material | Params, Resource → `material` | `material` → both | either **expands** to both |
//! | coordSys | Name → `coordSys/name`; Transform → `xform` | the reverse | identity |
//! | instancer | Instancer → `instancedBy`; InstanceIndex → `instancerTopology`; Primvar → `primvars`; Transform → `xform`; Visibility → `visibility`; Categories → `instanceCategories`, `categories` | the reverse | identity |
//! | renderBuffer | Description ↔ `renderBuffer` | | identity |
//! | renderSettings | each bit ↔ `renderSettings/{active, frame, namespacedSettings, renderProducts, includedPurposes, materialBindingPurposes, renderingColorSpace, shutterInterval}` | `renderSettings` → all | identity |
//!
//! For every class, bits that contain the class's `ALL_DIRTY` give the universal set, and the
//! universal set gives `ALL_DIRTY`. Bits a class does not name travel as `__dirtyBits/bit<N>`
//! ([`pass_through_locator`]) and come back unchanged, so custom bits survive every translation.
//!
//! # Unknown and custom types
//!
//! A type that is neither built in nor registered translates to **all-dirty** in both
//! directions (the universal set; every bit), never to nothing. [`DirtyBitsTranslator::register`]
//! adds a translator for a custom type; for a built-in type, a registered translator is applied
//! in addition to the built-in rules (its results are unioned).

use rustc_hash::FxHashMap;

use super::dirty_bits::{
    CameraDirtyBits, CoordSysDirtyBits, InstancerDirtyBits, LightDirtyBits, MaterialDirtyBits,
    RPRIM_BIT_NAMES, RenderBufferDirtyBits, RenderSettingsDirtyBits, RprimDirtyBits,
};
use crate::locator::Locator;
use crate::locator_set::LocatorSet;
use crate::sync::{Arc, AtomicBool, LazyLock, Ordering, RwLock, read, write};
use crate::token::Token;
use crate::tokens::tokens;

impl RprimDirtyBits {
    /// The bits no schema locator carries: internal to the render delegate; they travel as
    /// `__dirtyBits/bit<N>` locators.
    pub const UNTRANSLATED: RprimDirtyBits = RprimDirtyBits::INIT_REPR
        .union(RprimDirtyBits::VARYING)
        .union(RprimDirtyBits::PRIM_ID)
        .union(RprimDirtyBits::COMPUTATION_PRIMVAR_DESC)
        .union(RprimDirtyBits::NEW_REPR)
        .union(RprimDirtyBits::CUSTOM_BITS)
        .union(RprimDirtyBits::from_bits_retain(1 << 31));
}

/// The class a prim type belongs to, for translation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PrimClass {
    /// Geometry synced by an `Rprim`.
    Rprim,
    /// State prims (camera, lights, materials, coordinate systems).
    Sprim,
    /// Buffer prims (render buffers, render settings).
    Bprim,
    /// Instancers.
    Instancer,
}

/// A custom translator: both directions on raw bits.
#[derive(Clone)]
pub struct CustomTranslator {
    /// Bits to locators.
    pub to_locators: Arc<dyn Fn(u32) -> LocatorSet + Send + Sync>,
    /// Locators to bits.
    pub to_bits: Arc<dyn Fn(&LocatorSet) -> u32 + Send + Sync>,
}

/// A locator → bits rule: `whole` when the set holds the locator or an ancestor (or, without
/// children, anything intersecting it); otherwise each generator below picks its child's bits.
struct Rule {
    locator: Locator,
    whole: u32,
    children: Vec<(Token, u32)>,
    other_child: u32,
}

fn rule(locator: Locator, whole: u32) -> Rule {
    Rule {
        locator,
        whole,
        children: Vec::new(),
        other_child: 0,
    }
}

fn loc(tokens: &[Token]) -> Locator {
    Locator::new(tokens)
}

/// Rules indexed by their (single-token) locator, and bit emissions in locator order: one hash
/// lookup per generator one way, one pass of `LocatorSet::append` (O(1) each) the other.
struct Compiled {
    all_dirty: u32,
    /// `(bits, locator, bits of earlier entries whose locator covers this one)`, sorted.
    emit: Vec<(u32, Locator, u32)>,
    /// For each bit, the emission entries (by position, as a bit mask) it turns on; only used
    /// when there are at most 64 entries, which every built-in table has.
    bit_entries: Option<[u64; 32]>,
    /// For each emission entry, the entries whose locator covers it.
    covering_entries: Vec<u64>,
    rules: Vec<Rule>,
    by_token: FxHashMap<Token, usize>,
}

/// `__dirtyBits/bit<N>` for each bit position: how bits with no schema locator travel.
static PASS_THROUGH: LazyLock<[Locator; 32]> = LazyLock::new(|| {
    std::array::from_fn(|n| {
        Locator::new(&[Token::new("__dirtyBits"), Token::new(&format!("bit{n}"))])
    })
});

/// The locator that carries bit `n` when no schema locator does.
pub fn pass_through_locator(n: u32) -> Locator {
    PASS_THROUGH[(n % 32) as usize].clone()
}

impl Compiled {
    fn new(all_dirty: u32, mut emit: Vec<(u32, Locator)>, mut rules: Vec<Rule>) -> Compiled {
        // Bits no schema locator carries travel under `__dirtyBits`, one locator each.
        let covered = emit.iter().fold(0u32, |acc, (mask, _)| acc | mask);
        let pass_through = !covered;
        let bit_names: Vec<(Token, u32)> = (0..32)
            .filter(|n| pass_through & (1 << n) != 0)
            .map(|n| {
                emit.push((1 << n, PASS_THROUGH[n as usize].clone()));
                (PASS_THROUGH[n as usize].last(), 1u32 << n)
            })
            .collect();
        rules.push(Rule {
            locator: PASS_THROUGH[0].remove_last(),
            whole: pass_through,
            children: bit_names,
            other_child: 0,
        });
        // Sorted emission lets `append` drop a locator covered by an earlier one (Points under
        // Primvar's `primvars`, CullStyle under DisplayStyle's `displayStyle`).
        emit.sort_by(|a, b| a.1.cmp(&b.1));
        emit.dedup_by(|later, earlier| {
            let same = later.1 == earlier.1;
            if same {
                earlier.0 |= later.0;
            }
            same
        });
        let emit = emit
            .iter()
            .map(|(mask, locator)| {
                let covering = emit
                    .iter()
                    .filter(|(_, other)| other != locator && locator.has_prefix(other))
                    .fold(0, |acc, (m, _)| acc | m);
                (*mask, locator.clone(), covering)
            })
            .collect();
        let emit: Vec<(u32, Locator, u32)> = emit;
        let covering_entries = emit
            .iter()
            .map(|(_, locator, _)| {
                emit.iter()
                    .enumerate()
                    .filter(|(_, (_, other, _))| other != locator && locator.has_prefix(other))
                    .fold(0u64, |acc, (i, _)| acc | (1u64 << (i % 64)))
            })
            .collect();
        let bit_entries = (emit.len() <= 64).then(|| {
            std::array::from_fn(|n| {
                emit.iter()
                    .enumerate()
                    .filter(|(_, (mask, _, _))| mask & (1 << n) != 0)
                    .fold(0u64, |acc, (i, _)| acc | (1 << i))
            })
        });
        let by_token = rules
            .iter()
            .enumerate()
            .map(|(i, rule)| (rule.locator.first(), i))
            .collect();
        Compiled {
            all_dirty,
            emit,
            bit_entries,
            covering_entries,
            rules,
            by_token,
        }
    }

    fn to_locators(&self, bits: u32) -> LocatorSet {
        if bits & self.all_dirty == self.all_dirty {
            return LocatorSet::universal();
        }
        let Some(bit_entries) = &self.bit_entries else {
            let generators = self
                .emit
                .iter()
                .filter(|(mask, _, covering)| bits & mask != 0 && bits & covering == 0)
                .map(|(_, locator, _)| locator.clone())
                .collect();
            return LocatorSet::from_sorted_minimal(generators);
        };
        // Visit only the set bits, then the entries they turn on, in entry (= locator) order.
        let mut on = 0u64;
        let mut rest = bits;
        while rest != 0 {
            on |= bit_entries[rest.trailing_zeros() as usize];
            rest &= rest - 1;
        }
        // Sized once: a set of several locators spills, and growing it one push at a time
        // would reallocate on the way.
        let mut generators = smallvec::SmallVec::with_capacity(on.count_ones() as usize);
        let mut entries = on;
        while entries != 0 {
            let i = entries.trailing_zeros() as usize;
            if on & self.covering_entries[i] == 0 {
                generators.push(self.emit[i].1.clone());
            }
            entries &= entries - 1;
        }
        LocatorSet::from_sorted_minimal(generators)
    }

    fn to_bits(&self, set: &LocatorSet) -> u32 {
        if set.is_universal() {
            return self.all_dirty;
        }
        let mut bits = 0;
        for generator in set {
            let Some(&index) = self.by_token.get(&generator.first()) else {
                continue;
            };
            let rule = &self.rules[index];
            bits |= match generator.element(1) {
                Some(child) if !rule.children.is_empty() => rule
                    .children
                    .iter()
                    .find(|(name, _)| *name == child)
                    .map_or(rule.other_child, |(_, b)| *b),
                _ => rule.whole,
            };
        }
        bits
    }
}

/// The rprim kinds the rules distinguish.
#[derive(Clone, Copy, PartialEq, Eq)]
enum RprimKind {
    Mesh,
    BasisCurves,
    Points,
    Volume,
    Shape(Token),
}

fn rprim_kind(ty: Token) -> Option<RprimKind> {
    let t = tokens();
    Some(match ty {
        _ if ty == t.mesh => RprimKind::Mesh,
        _ if ty == t.basis_curves => RprimKind::BasisCurves,
        _ if ty == t.points => RprimKind::Points,
        _ if ty == t.volume => RprimKind::Volume,
        _ if [t.cube, t.sphere, t.cylinder, t.cone, t.capsule].contains(&ty) => {
            RprimKind::Shape(ty)
        }
        _ => return None,
    })
}

fn rprim_rules(kind: RprimKind) -> Vec<Rule> {
    let t = tokens();
    let b = |bits: RprimDirtyBits| bits.bits();
    let mut rules = vec![
        rule(loc(&[t.categories]), b(RprimDirtyBits::CATEGORIES)),
        Rule {
            locator: loc(&[t.display_style]),
            whole: b(RprimDirtyBits::DISPLAY_STYLE
                | RprimDirtyBits::CULL_STYLE
                | RprimDirtyBits::REPR),
            children: vec![
                (t.cull_style, b(RprimDirtyBits::CULL_STYLE)),
                (t.repr_selector, b(RprimDirtyBits::REPR)),
            ],
            other_child: b(RprimDirtyBits::DISPLAY_STYLE),
        },
        rule(loc(&[t.extent]), b(RprimDirtyBits::EXTENT)),
        rule(
            loc(&[t.ext_computation_primvars]),
            b(RprimDirtyBits::PRIMVAR),
        ),
        rule(loc(&[t.instanced_by]), b(RprimDirtyBits::INSTANCER)),
        rule(
            loc(&[t.instancer_topology]),
            b(RprimDirtyBits::INSTANCE_INDEX),
        ),
        rule(loc(&[t.material_bindings]), b(RprimDirtyBits::MATERIAL_ID)),
        Rule {
            locator: loc(&[t.primvars]),
            whole: b(RprimDirtyBits::PRIMVAR
                | RprimDirtyBits::POINTS
                | RprimDirtyBits::NORMALS
                | RprimDirtyBits::WIDTHS),
            children: vec![
                (t.points, b(RprimDirtyBits::POINTS)),
                (t.normals, b(RprimDirtyBits::NORMALS)),
                (t.widths, b(RprimDirtyBits::WIDTHS)),
            ],
            other_child: b(RprimDirtyBits::PRIMVAR),
        },
        rule(loc(&[t.purpose]), b(RprimDirtyBits::RENDER_TAG)),
        rule(loc(&[t.visibility]), b(RprimDirtyBits::VISIBILITY)),
        rule(
            loc(&[t.volume_field_binding]),
            b(RprimDirtyBits::VOLUME_FIELD),
        ),
        rule(loc(&[t.xform]), b(RprimDirtyBits::TRANSFORM)),
    ];
    match kind {
        RprimKind::Mesh => rules.push(Rule {
            locator: loc(&[t.mesh]),
            whole: b(RprimDirtyBits::TOPOLOGY
                | RprimDirtyBits::DOUBLE_SIDED
                | RprimDirtyBits::SUBDIV_TAGS),
            children: vec![
                (t.topology, b(RprimDirtyBits::TOPOLOGY)),
                (t.subdivision_scheme, b(RprimDirtyBits::TOPOLOGY)),
                (t.double_sided, b(RprimDirtyBits::DOUBLE_SIDED)),
                (t.subdivision_tags, b(RprimDirtyBits::SUBDIV_TAGS)),
            ],
            other_child: 0,
        }),
        RprimKind::BasisCurves => rules.push(Rule {
            locator: loc(&[t.basis_curves]),
            whole: b(RprimDirtyBits::TOPOLOGY),
            children: vec![(t.topology, b(RprimDirtyBits::TOPOLOGY))],
            other_child: 0,
        }),
        RprimKind::Shape(shape) => rules.push(rule(loc(&[shape]), b(RprimDirtyBits::PRIMVAR))),
        RprimKind::Points | RprimKind::Volume => {}
    }
    rules
}

fn rprim_emit(kind: RprimKind) -> Vec<(u32, Locator)> {
    let t = tokens();
    let b = |bits: RprimDirtyBits| bits.bits();
    let mut emit = vec![
        (b(RprimDirtyBits::CATEGORIES), loc(&[t.categories])),
        (b(RprimDirtyBits::DISPLAY_STYLE), loc(&[t.display_style])),
        (
            b(RprimDirtyBits::CULL_STYLE),
            loc(&[t.display_style, t.cull_style]),
        ),
        (
            b(RprimDirtyBits::REPR),
            loc(&[t.display_style, t.repr_selector]),
        ),
        (b(RprimDirtyBits::EXTENT), loc(&[t.extent])),
        (
            b(RprimDirtyBits::PRIMVAR),
            loc(&[t.ext_computation_primvars]),
        ),
        (b(RprimDirtyBits::INSTANCER), loc(&[t.instanced_by])),
        (
            b(RprimDirtyBits::INSTANCE_INDEX),
            loc(&[t.instancer_topology]),
        ),
        (b(RprimDirtyBits::MATERIAL_ID), loc(&[t.material_bindings])),
        (b(RprimDirtyBits::PRIMVAR), loc(&[t.primvars])),
        (b(RprimDirtyBits::POINTS), loc(&[t.primvars, t.points])),
        (b(RprimDirtyBits::NORMALS), loc(&[t.primvars, t.normals])),
        (b(RprimDirtyBits::WIDTHS), loc(&[t.primvars, t.widths])),
        (b(RprimDirtyBits::RENDER_TAG), loc(&[t.purpose])),
        (b(RprimDirtyBits::VISIBILITY), loc(&[t.visibility])),
        (
            b(RprimDirtyBits::VOLUME_FIELD),
            loc(&[t.volume_field_binding]),
        ),
        (b(RprimDirtyBits::TRANSFORM), loc(&[t.xform])),
    ];
    match kind {
        RprimKind::Mesh => emit.extend([
            (b(RprimDirtyBits::TOPOLOGY), loc(&[t.mesh, t.topology])),
            (
                b(RprimDirtyBits::TOPOLOGY),
                loc(&[t.mesh, t.subdivision_scheme]),
            ),
            (
                b(RprimDirtyBits::DOUBLE_SIDED),
                loc(&[t.mesh, t.double_sided]),
            ),
            (
                b(RprimDirtyBits::SUBDIV_TAGS),
                loc(&[t.mesh, t.subdivision_tags]),
            ),
        ]),
        RprimKind::BasisCurves => emit.push((
            b(RprimDirtyBits::TOPOLOGY),
            loc(&[t.basis_curves, t.topology]),
        )),
        RprimKind::Shape(shape) => emit.push((b(RprimDirtyBits::PRIMVAR), loc(&[shape]))),
        RprimKind::Points | RprimKind::Volume => {}
    }
    emit
}

fn camera_table() -> Compiled {
    let t = tokens();
    let params =
        (CameraDirtyBits::PARAMS | CameraDirtyBits::CLIP_PLANES | CameraDirtyBits::WINDOW_POLICY)
            .bits();
    Compiled::new(
        CameraDirtyBits::ALL_DIRTY.bits(),
        vec![
            (params, loc(&[t.camera])),
            (CameraDirtyBits::TRANSFORM.bits(), loc(&[t.xform])),
        ],
        vec![
            rule(loc(&[t.camera]), params),
            rule(loc(&[t.xform]), CameraDirtyBits::TRANSFORM.bits()),
        ],
    )
}

fn light_table() -> Compiled {
    let t = tokens();
    let l = |b: LightDirtyBits| b.bits();
    Compiled::new(
        l(LightDirtyBits::ALL_DIRTY),
        vec![
            (
                l(LightDirtyBits::PARAMS
                    | LightDirtyBits::SHADOW_PARAMS
                    | LightDirtyBits::COLLECTION),
                loc(&[t.light]),
            ),
            (l(LightDirtyBits::PARAMS), loc(&[t.primvars])),
            (l(LightDirtyBits::PARAMS), loc(&[t.visibility])),
            (l(LightDirtyBits::COLLECTION), loc(&[t.collections])),
            (l(LightDirtyBits::RESOURCE), loc(&[t.material])),
            (l(LightDirtyBits::TRANSFORM), loc(&[t.xform])),
            (l(LightDirtyBits::INSTANCER), loc(&[t.instanced_by])),
        ],
        vec![
            rule(loc(&[t.collections]), l(LightDirtyBits::COLLECTION)),
            rule(loc(&[t.instanced_by]), l(LightDirtyBits::INSTANCER)),
            rule(
                loc(&[t.light]),
                l(LightDirtyBits::PARAMS
                    | LightDirtyBits::RESOURCE
                    | LightDirtyBits::SHADOW_PARAMS
                    | LightDirtyBits::COLLECTION),
            ),
            rule(loc(&[t.material]), l(LightDirtyBits::RESOURCE)),
            rule(loc(&[t.primvars]), l(LightDirtyBits::PARAMS)),
            rule(loc(&[t.visibility]), l(LightDirtyBits::PARAMS)),
            rule(loc(&[t.xform]), l(LightDirtyBits::TRANSFORM)),
        ],
    )
}

fn material_table() -> Compiled {
    let all = MaterialDirtyBits::ALL_DIRTY.bits();
    Compiled::new(
        all,
        vec![(all, loc(&[tokens().material]))],
        vec![rule(loc(&[tokens().material]), all)],
    )
}

fn coord_sys_table() -> Compiled {
    let t = tokens();
    let (name, transform) = (
        CoordSysDirtyBits::NAME.bits(),
        CoordSysDirtyBits::TRANSFORM.bits(),
    );
    Compiled::new(
        CoordSysDirtyBits::ALL_DIRTY.bits(),
        vec![
            (name, loc(&[t.coord_sys, t.name])),
            (transform, loc(&[t.xform])),
        ],
        vec![
            rule(loc(&[t.coord_sys]), name),
            rule(loc(&[t.xform]), transform),
        ],
    )
}

fn instancer_table() -> Compiled {
    let t = tokens();
    let i = |b: InstancerDirtyBits| b.bits();
    Compiled::new(
        i(InstancerDirtyBits::ALL_DIRTY),
        vec![
            (i(InstancerDirtyBits::CATEGORIES), loc(&[t.categories])),
            (i(InstancerDirtyBits::INSTANCER), loc(&[t.instanced_by])),
            (
                i(InstancerDirtyBits::CATEGORIES),
                loc(&[t.instance_categories]),
            ),
            (
                i(InstancerDirtyBits::INSTANCE_INDEX),
                loc(&[t.instancer_topology]),
            ),
            (i(InstancerDirtyBits::PRIMVAR), loc(&[t.primvars])),
            (i(InstancerDirtyBits::VISIBILITY), loc(&[t.visibility])),
            (i(InstancerDirtyBits::TRANSFORM), loc(&[t.xform])),
        ],
        vec![
            rule(loc(&[t.categories]), i(InstancerDirtyBits::CATEGORIES)),
            rule(loc(&[t.instanced_by]), i(InstancerDirtyBits::INSTANCER)),
            rule(
                loc(&[t.instance_categories]),
                i(InstancerDirtyBits::CATEGORIES),
            ),
            rule(
                loc(&[t.instancer_topology]),
                i(InstancerDirtyBits::INSTANCE_INDEX),
            ),
            rule(loc(&[t.primvars]), i(InstancerDirtyBits::PRIMVAR)),
            rule(loc(&[t.visibility]), i(InstancerDirtyBits::VISIBILITY)),
            rule(loc(&[t.xform]), i(InstancerDirtyBits::TRANSFORM)),
        ],
    )
}

fn render_buffer_table() -> Compiled {
    let d = RenderBufferDirtyBits::DESCRIPTION.bits();
    Compiled::new(
        d,
        vec![(d, loc(&[tokens().render_buffer]))],
        vec![rule(loc(&[tokens().render_buffer]), d)],
    )
}

fn render_settings_table() -> Compiled {
    let t = tokens();
    let s = |b: RenderSettingsDirtyBits| b.bits();
    let fields = [
        (t.active, s(RenderSettingsDirtyBits::ACTIVE)),
        (t.frame, s(RenderSettingsDirtyBits::FRAME_NUMBER)),
        (
            t.included_purposes,
            s(RenderSettingsDirtyBits::INCLUDED_PURPOSES),
        ),
        (
            t.material_binding_purposes,
            s(RenderSettingsDirtyBits::MATERIAL_BINDING_PURPOSES),
        ),
        (
            t.namespaced_settings,
            s(RenderSettingsDirtyBits::NAMESPACED_SETTINGS),
        ),
        (
            t.render_products,
            s(RenderSettingsDirtyBits::RENDER_PRODUCTS),
        ),
        (
            t.rendering_color_space,
            s(RenderSettingsDirtyBits::RENDERING_COLOR_SPACE),
        ),
        (
            t.shutter_interval,
            s(RenderSettingsDirtyBits::SHUTTER_INTERVAL),
        ),
    ];
    Compiled::new(
        s(RenderSettingsDirtyBits::ALL_DIRTY),
        fields
            .iter()
            .map(|&(name, bit)| (bit, loc(&[t.render_settings, name])))
            .collect(),
        vec![Rule {
            locator: loc(&[t.render_settings]),
            whole: s(RenderSettingsDirtyBits::ALL_DIRTY),
            children: fields.to_vec(),
            other_child: 0,
        }],
    )
}

struct BuiltIn {
    rprims: FxHashMap<Token, Compiled>,
    tables: FxHashMap<(PrimClass, Token), Compiled>,
}

static BUILT_IN: LazyLock<BuiltIn> = LazyLock::new(|| {
    let t = tokens();
    let mut rules_by_type = FxHashMap::default();
    for ty in rprim_types() {
        if let Some(kind) = rprim_kind(ty) {
            rules_by_type.insert(
                ty,
                Compiled::new(
                    RprimDirtyBits::ALL_DIRTY.bits(),
                    rprim_emit(kind),
                    rprim_rules(kind),
                ),
            );
        }
    }
    let mut tables = FxHashMap::default();
    tables.insert((PrimClass::Sprim, t.camera), camera_table());
    for light in light_types() {
        tables.insert((PrimClass::Sprim, light), light_table());
    }
    tables.insert((PrimClass::Sprim, t.material), material_table());
    tables.insert((PrimClass::Sprim, t.coord_sys), coord_sys_table());
    tables.insert((PrimClass::Instancer, t.instancer), instancer_table());
    tables.insert((PrimClass::Bprim, t.render_buffer), render_buffer_table());
    tables.insert(
        (PrimClass::Bprim, t.render_settings),
        render_settings_table(),
    );
    BuiltIn {
        rprims: rules_by_type,
        tables,
    }
});

/// The single-bit flags a `bitflags` type names, as Hydra spells them (`TRANSFORM` →
/// `DirtyTransform`).
fn hydra_names<F: bitflags::Flags<Bits = u32>>() -> Vec<(u32, String)> {
    F::FLAGS
        .iter()
        .filter(|flag| flag.value().bits().count_ones() == 1 && !flag.name().is_empty())
        .map(|flag| {
            let pascal: String = flag
                .name()
                .split('_')
                .map(|word| {
                    let mut chars = word.chars();
                    chars.next().map_or_else(String::new, |first| {
                        first.to_string() + &chars.as_str().to_lowercase()
                    })
                })
                .collect();
            (flag.value().bits(), format!("Dirty{pascal}"))
        })
        .collect()
}

/// The named bits of a class and type (rprims by Hydra's own table, with its irregular names).
fn named_bits(class: PrimClass, prim_type: Token) -> Vec<(u32, String)> {
    let t = tokens();
    match class {
        PrimClass::Rprim => RPRIM_BIT_NAMES
            .iter()
            .map(|(bit, name)| (bit.bits(), (*name).to_owned()))
            .collect(),
        PrimClass::Instancer => hydra_names::<InstancerDirtyBits>(),
        PrimClass::Sprim if prim_type == t.camera => hydra_names::<CameraDirtyBits>(),
        PrimClass::Sprim if light_types().contains(&prim_type) => hydra_names::<LightDirtyBits>(),
        PrimClass::Sprim if prim_type == t.material => hydra_names::<MaterialDirtyBits>(),
        PrimClass::Sprim if prim_type == t.coord_sys => hydra_names::<CoordSysDirtyBits>(),
        PrimClass::Bprim if prim_type == t.render_buffer => hydra_names::<RenderBufferDirtyBits>(),
        PrimClass::Bprim if prim_type == t.render_settings => {
            hydra_names::<RenderSettingsDirtyBits>()
        }
        PrimClass::Sprim | PrimClass::Bprim => Vec::new(),
    }
}

/// The rprim bits a round trip (bits → locators → bits) gives back as more than themselves,
/// with what they come back as: the only expansions of the rprim rules, the same on every
/// rprim type (every other bit comes back as itself). The module docs' table lists them; a
/// test checks it against this one source.
pub const RPRIM_EXPANSIONS: [(RprimDirtyBits, RprimDirtyBits); 2] = [
    (
        RprimDirtyBits::PRIMVAR,
        RprimDirtyBits::PRIMVAR
            .union(RprimDirtyBits::POINTS)
            .union(RprimDirtyBits::NORMALS)
            .union(RprimDirtyBits::WIDTHS),
    ),
    (
        RprimDirtyBits::DISPLAY_STYLE,
        RprimDirtyBits::DISPLAY_STYLE
            .union(RprimDirtyBits::CULL_STYLE)
            .union(RprimDirtyBits::REPR),
    ),
];

/// What rprim `bits` come back as after bits → locators → bits ([`RPRIM_EXPANSIONS`] applied).
pub fn rprim_round_trip(bits: RprimDirtyBits) -> RprimDirtyBits {
    RPRIM_EXPANSIONS
        .iter()
        .filter(|(bit, _)| bits.contains(*bit))
        .fold(bits, |out, (_, expanded)| out | *expanded)
}

/// The rprim types with built-in rules.
pub fn rprim_types() -> [Token; 9] {
    let t = tokens();
    [
        t.mesh,
        t.basis_curves,
        t.points,
        t.volume,
        t.cube,
        t.sphere,
        t.cylinder,
        t.cone,
        t.capsule,
    ]
}

/// The sprim types translated as lights.
pub fn light_types() -> [Token; 11] {
    let t = tokens();
    [
        t.distant_light,
        t.sphere_light,
        t.rect_light,
        t.disk_light,
        t.cylinder_light,
        t.dome_light,
        t.simple_light,
        t.portal_light,
        t.mesh_light,
        t.light_filter,
        t.light,
    ]
}

/// Translates dirty bits and locator sets per prim type; see the module docs. Cheap to share
/// (`Arc`); registration may happen from any thread.
#[derive(Default)]
pub struct DirtyBitsTranslator {
    custom: RwLock<FxHashMap<(PrimClass, Token), CustomTranslator>>,
    /// Lets translation skip the lock until something is registered.
    has_custom: AtomicBool,
}

impl DirtyBitsTranslator {
    /// A translator with the built-in rules.
    pub fn new() -> DirtyBitsTranslator {
        DirtyBitsTranslator::default()
    }

    /// Registers `translator` for `prim_type` of `class` (replacing an earlier registration).
    pub fn register(&self, class: PrimClass, prim_type: Token, translator: CustomTranslator) {
        write(&self.custom).insert((class, prim_type), translator);
        self.has_custom.store(true, Ordering::Release);
    }

    fn custom(&self, class: PrimClass, prim_type: Token) -> Option<CustomTranslator> {
        if !self.has_custom.load(Ordering::Acquire) {
            return None;
        }
        read(&self.custom).get(&(class, prim_type)).cloned()
    }

    /// True if `prim_type` of `class` has built-in or registered rules.
    pub fn is_known(&self, class: PrimClass, prim_type: Token) -> bool {
        let built_in = match class {
            PrimClass::Rprim => BUILT_IN.rprims.contains_key(&prim_type),
            _ => BUILT_IN.tables.contains_key(&(class, prim_type)),
        };
        built_in || self.custom(class, prim_type).is_some()
    }

    /// The class of a built-in prim type (the nine rprims, camera, the lights, material,
    /// coordSys, instancer, renderBuffer, renderSettings); `None` for any other type.
    pub fn built_in_class_of(prim_type: Token) -> Option<PrimClass> {
        if BUILT_IN.rprims.contains_key(&prim_type) {
            return Some(PrimClass::Rprim);
        }
        [PrimClass::Sprim, PrimClass::Instancer, PrimClass::Bprim]
            .into_iter()
            .find(|class| BUILT_IN.tables.contains_key(&(*class, prim_type)))
    }

    /// The class of a prim type: built in (the nine rprims, camera, the lights, material,
    /// coordSys, instancer, renderBuffer, renderSettings) or registered; `None` if unknown.
    pub fn class_of(&self, prim_type: Token) -> Option<PrimClass> {
        DirtyBitsTranslator::built_in_class_of(prim_type).or_else(|| {
            read(&self.custom)
                .keys()
                .find(|(_, ty)| *ty == prim_type)
                .map(|(class, _)| *class)
        })
    }

    /// Hydra's names of the bits of `class` and `prim_type` (`DirtyPoints`, `DirtyParams`),
    /// lowest bit first; each bit the type does not name is `Custom(1<<N)`.
    pub fn bit_names(&self, class: PrimClass, prim_type: Token, bits: u32) -> Vec<String> {
        let named = named_bits(class, prim_type);
        (0..32)
            .map(|n| 1u32 << n)
            .filter(|bit| bits & bit != 0)
            .map(|bit| match named.iter().find(|(b, _)| *b == bit) {
                Some((_, name)) => name.clone(),
                None => format!("Custom(1<<{})", bit.trailing_zeros()),
            })
            .collect()
    }

    /// The bit Hydra calls `name` for `class` and `prim_type` (`Custom(1<<N)` too), if any.
    pub fn bit_from_name(&self, class: PrimClass, prim_type: Token, name: &str) -> Option<u32> {
        if let Some(n) = name
            .strip_prefix("Custom(1<<")
            .and_then(|rest| rest.strip_suffix(')'))
            .and_then(|n| n.parse::<u32>().ok())
        {
            return (n < 32).then(|| 1 << n);
        }
        named_bits(class, prim_type)
            .into_iter()
            .find(|(_, known)| known == name)
            .map(|(bit, _)| bit)
    }

    /// Rprim bits → locators.
    pub fn rprim_bits_to_locators(&self, prim_type: Token, bits: RprimDirtyBits) -> LocatorSet {
        let built_in = BUILT_IN
            .rprims
            .get(&prim_type)
            .map(|table| table.to_locators(bits.bits()));
        self.combine_locators(PrimClass::Rprim, prim_type, bits.bits(), built_in)
    }

    /// Rprim locators → bits.
    pub fn rprim_locators_to_bits(
        &self,
        prim_type: Token,
        locators: &LocatorSet,
    ) -> RprimDirtyBits {
        let built_in = BUILT_IN
            .rprims
            .get(&prim_type)
            .map(|table| table.to_bits(locators));
        let bits = self.combine_bits(
            PrimClass::Rprim,
            prim_type,
            locators,
            built_in,
            RprimDirtyBits::ALL_DIRTY.bits(),
        );
        RprimDirtyBits::from_bits_retain(bits)
    }

    /// Sprim, bprim or instancer bits → locators.
    pub fn bits_to_locators(&self, class: PrimClass, prim_type: Token, bits: u32) -> LocatorSet {
        if class == PrimClass::Rprim {
            return self.rprim_bits_to_locators(prim_type, RprimDirtyBits::from_bits_retain(bits));
        }
        let built_in = BUILT_IN
            .tables
            .get(&(class, prim_type))
            .map(|table| table.to_locators(bits));
        self.combine_locators(class, prim_type, bits, built_in)
    }

    /// Sprim, bprim or instancer locators → bits.
    pub fn locators_to_bits(
        &self,
        class: PrimClass,
        prim_type: Token,
        locators: &LocatorSet,
    ) -> u32 {
        if class == PrimClass::Rprim {
            return self.rprim_locators_to_bits(prim_type, locators).bits();
        }
        let built_in = BUILT_IN
            .tables
            .get(&(class, prim_type))
            .map(|table| table.to_bits(locators));
        // Unknown types are all-dirty: for instancers, as for rprims, that is every bit but
        // Varying (bit 1); for sprims and bprims bit 1 is a real bit (a camera's, light's or
        // field's DirtyParams, render settings' DirtyActive), so every bit.
        let all = match class {
            PrimClass::Instancer => !(1 << 1),
            _ => u32::MAX,
        };
        self.combine_bits(class, prim_type, locators, built_in, all)
    }

    fn combine_locators(
        &self,
        class: PrimClass,
        prim_type: Token,
        bits: u32,
        built_in: Option<LocatorSet>,
    ) -> LocatorSet {
        match (built_in, self.custom(class, prim_type)) {
            (Some(set), None) => set,
            (Some(set), Some(custom)) => set.union(&(custom.to_locators)(bits)),
            (None, Some(custom)) => (custom.to_locators)(bits),
            (None, None) if bits == 0 => LocatorSet::new(),
            (None, None) => LocatorSet::universal(),
        }
    }

    fn combine_bits(
        &self,
        class: PrimClass,
        prim_type: Token,
        locators: &LocatorSet,
        built_in: Option<u32>,
        all: u32,
    ) -> u32 {
        match (built_in, self.custom(class, prim_type)) {
            (Some(bits), None) => bits,
            (Some(bits), Some(custom)) => bits | (custom.to_bits)(locators),
            (None, Some(custom)) => (custom.to_bits)(locators),
            (None, None) if locators.is_empty() => 0,
            (None, None) => all,
        }
    }
}

#[cfg(test)]
mod tests;
