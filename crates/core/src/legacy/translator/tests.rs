//! Tests of the dirty-bits translator: per-bit tables, the fixed Hydra bugs, and laws.

use std::fmt::Write;

use proptest::prelude::*;

use super::*;
use crate::testing::t;

fn set(items: &[&str]) -> LocatorSet {
    items.iter().map(|i| Locator::parse(i).unwrap()).collect()
}

fn single_bits() -> impl Iterator<Item = RprimDirtyBits> {
    (0..31).map(|n| RprimDirtyBits::from_bits_retain(1 << n))
}

/// The module docs' table states each expansion of [`RPRIM_EXPANSIONS`], in Hydra's bit
/// names: the data is the one source, the docs must say what it says.
#[test]
fn the_documented_expansions_are_the_table() {
    let docs = include_str!("../translator.rs");
    for (bit, expanded) in RPRIM_EXPANSIONS {
        let short = |bits: RprimDirtyBits| -> Vec<String> {
            super::super::dirty_bits::names(bits)
                .into_iter()
                .map(|name| name.trim_start_matches("Dirty").to_owned())
                .collect()
        };
        // The bit itself first, then what it brings along, lowest bit first.
        let mut listed = short(bit);
        listed.extend(short(expanded.difference(bit)));
        let row = format!("**expands** to {}", listed.join(" \\| "));
        assert!(
            docs.contains(&row),
            "the docs state {:?}: {row}",
            short(bit)
        );
    }
}

/// The tests below iterate `rprim_types()`; this pins it to Hydra's built-in rprims.
#[test]
fn rprim_types_are_hydras_built_in_rprims() {
    let names: Vec<&str> = rprim_types().iter().map(|t| t.as_str()).collect();
    assert_eq!(
        names,
        [
            "mesh",
            "basisCurves",
            "points",
            "volume",
            "cube",
            "sphere",
            "cylinder",
            "cone",
            "capsule"
        ]
    );
}

#[test]
fn every_rprim_bit_round_trips_as_documented() {
    let translator = DirtyBitsTranslator::new();
    for ty in rprim_types() {
        for bit in single_bits() {
            let locators = translator.rprim_bits_to_locators(ty, bit);
            let back = translator.rprim_locators_to_bits(ty, &locators);
            assert_eq!(
                back,
                rprim_round_trip(bit),
                "{ty} {:?} via {locators}",
                super::super::dirty_bits::names(bit)
            );
        }
    }
}

#[test]
fn the_reference_bugs_are_fixed() {
    let translator = DirtyBitsTranslator::new();
    use RprimDirtyBits as B;
    // B1: an ancestor counts for every rule below it.
    assert_eq!(
        translator.rprim_locators_to_bits(t("mesh"), &set(&["mesh"])),
        B::TOPOLOGY | B::DOUBLE_SIDED | B::SUBDIV_TAGS
    );
    assert_eq!(
        translator.locators_to_bits(
            PrimClass::Bprim,
            t("renderSettings"),
            &set(&["renderSettings"])
        ),
        RenderSettingsDirtyBits::ALL_DIRTY.bits()
    );
    // B2: rule order never matters ('C' < 'e').
    assert_eq!(
        translator.rprim_locators_to_bits(t("mesh"), &set(&["extComputationPrimvars"])),
        B::PRIMVAR
    );
    assert_eq!(
        translator.locators_to_bits(
            PrimClass::Bprim,
            t("renderSettings"),
            &set(&[
                "renderSettings/includedPurposes",
                "renderSettings/materialBindingPurposes"
            ])
        ),
        (RenderSettingsDirtyBits::INCLUDED_PURPOSES
            | RenderSettingsDirtyBits::MATERIAL_BINDING_PURPOSES)
            .bits()
    );
    // The universal set gives the type's all-dirty, for sprims too.
    for light in light_types() {
        assert_eq!(
            translator.locators_to_bits(PrimClass::Sprim, light, &LocatorSet::universal()),
            LightDirtyBits::ALL_DIRTY.bits()
        );
    }
    assert_eq!(
        translator.locators_to_bits(PrimClass::Sprim, t("camera"), &LocatorSet::universal()),
        CameraDirtyBits::ALL_DIRTY.bits()
    );
    assert_eq!(
        translator.locators_to_bits(PrimClass::Sprim, t("coordSys"), &LocatorSet::universal()),
        CoordSysDirtyBits::ALL_DIRTY.bits()
    );
    assert_eq!(
        translator.rprim_locators_to_bits(t("mesh"), &LocatorSet::universal()),
        B::ALL_DIRTY
    );
    // The empty set is clean.
    assert_eq!(
        translator.rprim_locators_to_bits(t("mesh"), &LocatorSet::new()),
        B::empty()
    );
    assert_eq!(
        translator.locators_to_bits(PrimClass::Sprim, t("sphereLight"), &LocatorSet::new()),
        0
    );
}

#[test]
fn single_locators_on_a_mesh() {
    let translator = DirtyBitsTranslator::new();
    use RprimDirtyBits as B;
    let cases: [(&str, B); 10] = [
        ("mesh/topology/faceVertexCounts", B::TOPOLOGY),
        ("mesh/doubleSided", B::DOUBLE_SIDED),
        ("primvars", B::PRIMVAR | B::POINTS | B::NORMALS | B::WIDTHS),
        ("primvars/points/primvarValue", B::POINTS),
        ("primvars/displayColor", B::PRIMVAR),
        ("displayStyle/refineLevel", B::DISPLAY_STYLE),
        ("displayStyle/cullStyle", B::CULL_STYLE),
        ("xform/matrix", B::TRANSFORM),
        ("coordSysBinding", B::empty()),
        ("__dependencies", B::empty()),
    ];
    for (locator, bits) in cases {
        assert_eq!(
            translator.rprim_locators_to_bits(t("mesh"), &set(&[locator])),
            bits,
            "{locator}"
        );
    }
    assert_eq!(
        translator.rprim_locators_to_bits(t("points"), &set(&["mesh"])),
        B::empty(),
        "mesh/* means nothing on points"
    );
    assert_eq!(
        translator.rprim_locators_to_bits(t("basisCurves"), &set(&["basisCurves"])),
        B::TOPOLOGY
    );
    assert_eq!(
        translator.rprim_locators_to_bits(t("cube"), &set(&["cube/size"])),
        B::PRIMVAR
    );
}

#[test]
fn locators_round_trip_for_the_locators_each_type_uses() {
    let translator = DirtyBitsTranslator::new();
    let mesh_locators = [
        "categories",
        "displayStyle",
        "displayStyle/cullStyle",
        "displayStyle/reprSelector",
        "extent",
        "instancedBy",
        "instancerTopology",
        "materialBindings",
        "mesh/doubleSided",
        "mesh/subdivisionTags",
        "primvars/points",
        "primvars/normals",
        "primvars/widths",
        "purpose",
        "visibility",
        "volumeFieldBinding",
        "xform",
    ];
    for locator in mesh_locators {
        let bits = translator.rprim_locators_to_bits(t("mesh"), &set(&[locator]));
        let back = translator.rprim_bits_to_locators(t("mesh"), bits);
        assert!(
            back.contains(&Locator::parse(locator).unwrap()),
            "mesh {locator} -> {bits:?} -> {back}"
        );
    }
    // Topology comes back as both of its locators; primvars as primvars and extComputationPrimvars.
    let topology = translator.rprim_locators_to_bits(t("mesh"), &set(&["mesh/topology"]));
    assert_eq!(
        translator.rprim_bits_to_locators(t("mesh"), topology),
        set(&["mesh/subdivisionScheme", "mesh/topology"])
    );
    let sprims: [(PrimClass, &str, &[&str]); 7] = [
        (PrimClass::Sprim, "camera", &["camera", "xform"]),
        (
            PrimClass::Sprim,
            "rectLight",
            &[
                "light",
                "material",
                "xform",
                "instancedBy",
                "collections",
                "primvars",
                "visibility",
            ],
        ),
        (PrimClass::Sprim, "material", &["material"]),
        (PrimClass::Sprim, "coordSys", &["coordSys/name", "xform"]),
        (
            PrimClass::Instancer,
            "instancer",
            &[
                "instancedBy",
                "instancerTopology",
                "primvars",
                "xform",
                "visibility",
                "categories",
                "instanceCategories",
            ],
        ),
        (PrimClass::Bprim, "renderBuffer", &["renderBuffer"]),
        (
            PrimClass::Bprim,
            "renderSettings",
            &[
                "renderSettings/active",
                "renderSettings/frame",
                "renderSettings/shutterInterval",
                "renderSettings/renderProducts",
            ],
        ),
    ];
    for (class, ty, locators) in sprims {
        for locator in locators {
            let bits = translator.locators_to_bits(class, t(ty), &set(&[locator]));
            assert_ne!(bits, 0, "{ty} {locator} gives bits");
            let back = translator.bits_to_locators(class, t(ty), bits);
            assert!(
                back.contains(&Locator::parse(locator).unwrap()),
                "{ty} {locator} -> {bits:#x} -> {back}"
            );
        }
    }
}

#[test]
fn sprim_single_bits_round_trip_as_documented() {
    let translator = DirtyBitsTranslator::new();
    let camera_params =
        (CameraDirtyBits::PARAMS | CameraDirtyBits::CLIP_PLANES | CameraDirtyBits::WINDOW_POLICY)
            .bits();
    let light_four = (LightDirtyBits::PARAMS
        | LightDirtyBits::SHADOW_PARAMS
        | LightDirtyBits::COLLECTION
        | LightDirtyBits::RESOURCE)
        .bits();
    let cases: Vec<(PrimClass, &str, u32, u32)> = vec![
        (
            PrimClass::Sprim,
            "camera",
            CameraDirtyBits::TRANSFORM.bits(),
            CameraDirtyBits::TRANSFORM.bits(),
        ),
        (
            PrimClass::Sprim,
            "camera",
            CameraDirtyBits::CLIP_PLANES.bits(),
            camera_params,
        ),
        (
            PrimClass::Sprim,
            "distantLight",
            LightDirtyBits::PARAMS.bits(),
            light_four,
        ),
        (
            PrimClass::Sprim,
            "distantLight",
            LightDirtyBits::SHADOW_PARAMS.bits(),
            light_four,
        ),
        (
            PrimClass::Sprim,
            "distantLight",
            LightDirtyBits::COLLECTION.bits(),
            light_four,
        ),
        (
            PrimClass::Sprim,
            "distantLight",
            LightDirtyBits::RESOURCE.bits(),
            LightDirtyBits::RESOURCE.bits(),
        ),
        (
            PrimClass::Sprim,
            "distantLight",
            LightDirtyBits::TRANSFORM.bits(),
            LightDirtyBits::TRANSFORM.bits(),
        ),
        (
            PrimClass::Sprim,
            "distantLight",
            LightDirtyBits::INSTANCER.bits(),
            LightDirtyBits::INSTANCER.bits(),
        ),
        (
            PrimClass::Sprim,
            "material",
            MaterialDirtyBits::PARAMS.bits(),
            MaterialDirtyBits::ALL_DIRTY.bits(),
        ),
        (
            PrimClass::Sprim,
            "coordSys",
            CoordSysDirtyBits::NAME.bits(),
            CoordSysDirtyBits::NAME.bits(),
        ),
        (
            PrimClass::Sprim,
            "coordSys",
            CoordSysDirtyBits::TRANSFORM.bits(),
            CoordSysDirtyBits::TRANSFORM.bits(),
        ),
        (
            PrimClass::Bprim,
            "renderBuffer",
            RenderBufferDirtyBits::DESCRIPTION.bits(),
            RenderBufferDirtyBits::DESCRIPTION.bits(),
        ),
    ];
    for (class, ty, bit, expected) in cases {
        let back = translator.locators_to_bits(
            class,
            t(ty),
            &translator.bits_to_locators(class, t(ty), bit),
        );
        assert_eq!(back, expected, "{ty} {bit:#x}");
    }
    let named = InstancerDirtyBits::PRIMVAR
        | InstancerDirtyBits::TRANSFORM
        | InstancerDirtyBits::VISIBILITY
        | InstancerDirtyBits::INSTANCER
        | InstancerDirtyBits::INSTANCE_INDEX
        | InstancerDirtyBits::CATEGORIES;
    for n in 0..31 {
        let bit = 1u32 << n;
        let locators = translator.bits_to_locators(PrimClass::Instancer, t("instancer"), bit);
        let back = translator.locators_to_bits(PrimClass::Instancer, t("instancer"), &locators);
        assert_eq!(back, bit, "instancer bit {bit:#x} round-trips");
        let passes_through = locators.contains(&pass_through_locator(n));
        assert_eq!(
            passes_through,
            named.bits() & bit == 0,
            "unnamed instancer bits travel under __dirtyBits"
        );
    }
    for n in 1..9 {
        let bit = 1u32 << n;
        let locators = translator.bits_to_locators(PrimClass::Bprim, t("renderSettings"), bit);
        assert_eq!(
            translator.locators_to_bits(PrimClass::Bprim, t("renderSettings"), &locators),
            bit,
            "renderSettings bit {bit:#x}"
        );
    }
}

#[test]
fn unknown_types_are_all_dirty_and_custom_types_can_register() {
    let translator = DirtyBitsTranslator::new();
    assert!(
        translator
            .rprim_bits_to_locators(t("tetMesh"), RprimDirtyBits::POINTS)
            .is_universal()
    );
    assert_eq!(
        translator.rprim_locators_to_bits(t("tetMesh"), &set(&["primvars/points"])),
        RprimDirtyBits::ALL_DIRTY
    );
    assert!(
        translator
            .bits_to_locators(PrimClass::Sprim, t("myShader"), 1)
            .is_universal()
    );
    // For sprims and bprims bit 1 is a real bit (DirtyParams, DirtyActive): an unknown one is
    // dirty in every bit, so a render delegate's first sync pulls its params. Instancers are
    // like rprims: every bit but Varying.
    for (class, all) in [
        (PrimClass::Sprim, u32::MAX),
        (PrimClass::Bprim, u32::MAX),
        (PrimClass::Instancer, !(1 << 1)),
    ] {
        for ty in ["openvdbAsset", "myShader"] {
            assert_eq!(
                translator.locators_to_bits(class, t(ty), &LocatorSet::universal()),
                all,
                "{class:?} {ty}"
            );
        }
    }
    assert!(
        translator
            .rprim_bits_to_locators(t("tetMesh"), RprimDirtyBits::empty())
            .is_empty(),
        "no bits, no locators"
    );
    assert!(!translator.is_known(PrimClass::Rprim, t("tetMesh")));
    translator.register(
        PrimClass::Rprim,
        t("tetMesh"),
        CustomTranslator {
            to_locators: Arc::new(|bits| {
                let mut set = LocatorSet::new();
                if bits & RprimDirtyBits::TOPOLOGY.bits() != 0 {
                    set.insert(Locator::from_token(Token::new("tetMesh")));
                }
                set
            }),
            to_bits: Arc::new(|set| {
                if set.intersects(&Locator::from_token(Token::new("tetMesh"))) {
                    RprimDirtyBits::TOPOLOGY.bits()
                } else {
                    0
                }
            }),
        },
    );
    assert!(translator.is_known(PrimClass::Rprim, t("tetMesh")));
    assert_eq!(
        translator.rprim_bits_to_locators(t("tetMesh"), RprimDirtyBits::TOPOLOGY),
        set(&["tetMesh"])
    );
    assert_eq!(
        translator.rprim_locators_to_bits(t("tetMesh"), &set(&["tetMesh/cells"])),
        RprimDirtyBits::TOPOLOGY
    );
}

#[test]
fn custom_bits_survive_every_class() {
    let translator = DirtyBitsTranslator::new();
    let custom = 1u32 << 27;
    for (class, ty) in [
        (PrimClass::Sprim, "camera"),
        (PrimClass::Sprim, "domeLight"),
        (PrimClass::Sprim, "material"),
        (PrimClass::Bprim, "renderBuffer"),
        (PrimClass::Instancer, "instancer"),
    ] {
        let locators = translator.bits_to_locators(class, t(ty), custom);
        assert_eq!(locators, LocatorSet::from(pass_through_locator(27)));
        assert_eq!(
            translator.locators_to_bits(class, t(ty), &locators),
            custom,
            "{ty}"
        );
    }
    let mesh_bits = RprimDirtyBits::from_bits_retain(custom) | RprimDirtyBits::POINTS;
    let back = translator.rprim_locators_to_bits(
        t("mesh"),
        &translator.rprim_bits_to_locators(t("mesh"), mesh_bits),
    );
    assert_eq!(back, mesh_bits);
}

#[test]
fn mesh_translation_table_snapshot() {
    let translator = DirtyBitsTranslator::new();
    let mut out = String::new();
    for (bit, name) in super::super::dirty_bits::RPRIM_BIT_NAMES {
        let locators = translator.rprim_bits_to_locators(t("mesh"), bit);
        let back = translator.rprim_locators_to_bits(t("mesh"), &locators);
        let _ = writeln!(
            out,
            "{name:<28} -> {locators} -> {}",
            super::super::dirty_bits::names(back).join("|")
        );
    }
    insta::assert_snapshot!("mesh_translation_table", out);
}

fn bits_strategy() -> impl Strategy<Value = RprimDirtyBits> {
    any::<u32>().prop_map(|b| {
        RprimDirtyBits::from_bits_retain(
            b & !RprimDirtyBits::ALL_DIRTY.bits() | (b & 0x7fffff & !(1 << 1)),
        )
    })
}

fn locator_strategy() -> impl Strategy<Value = Locator> {
    let first = prop_oneof![
        Just("primvars"),
        Just("mesh"),
        Just("displayStyle"),
        Just("xform"),
        Just("visibility"),
        Just("extComputationPrimvars"),
        Just("extent"),
        Just("materialBindings"),
        Just("purpose"),
        Just("coordSysBinding"),
        Just("basisCurves"),
        Just("cube")
    ];
    let second = prop_oneof![
        Just(None),
        Just(Some("points")),
        Just(Some("topology")),
        Just(Some("cullStyle")),
        Just(Some("doubleSided")),
        Just(Some("other"))
    ];
    (first, second).prop_map(|(a, b)| {
        let mut elements = vec![Token::new(a)];
        elements.extend(b.map(Token::new));
        Locator::new(&elements)
    })
}

fn set_strategy() -> impl Strategy<Value = LocatorSet> {
    prop::collection::vec(locator_strategy(), 0..5).prop_map(|v| v.into_iter().collect())
}

proptest! {
    #[test]
    fn bits_to_locators_is_monotone_and_union_preserving(a in bits_strategy(), b in bits_strategy(), ty in 0..rprim_types().len()) {
        let translator = DirtyBitsTranslator::new();
        let ty = rprim_types()[ty];
        let (la, lb, lab) = (translator.rprim_bits_to_locators(ty, a), translator.rprim_bits_to_locators(ty, b), translator.rprim_bits_to_locators(ty, a | b));
        prop_assert_eq!(lab.union(&la), lab.clone(), "monotone");
        if !(a | b).contains(RprimDirtyBits::ALL_DIRTY) {
            prop_assert_eq!(lab, la.union(&lb));
        }
    }

    #[test]
    fn locators_to_bits_is_monotone_and_union_preserving(a in set_strategy(), b in set_strategy(), ty in 0..rprim_types().len()) {
        let translator = DirtyBitsTranslator::new();
        let ty = rprim_types()[ty];
        let (ba, bb, bab) = (translator.rprim_locators_to_bits(ty, &a), translator.rprim_locators_to_bits(ty, &b), translator.rprim_locators_to_bits(ty, &a.union(&b)));
        prop_assert!(bab.contains(ba) && bab.contains(bb), "monotone");
        prop_assert_eq!(bab, ba | bb);
    }

    #[test]
    fn round_trips_change_only_what_the_table_lists(bits in bits_strategy(), ty in 0..rprim_types().len()) {
        let translator = DirtyBitsTranslator::new();
        let ty = rprim_types()[ty];
        prop_assume!(!bits.contains(RprimDirtyBits::ALL_DIRTY));
        let back = translator.rprim_locators_to_bits(ty, &translator.rprim_bits_to_locators(ty, bits));
        let expected = bits.iter().fold(RprimDirtyBits::empty(), |acc, bit| acc | rprim_round_trip(bit));
        prop_assert_eq!(back, expected);
    }
}

#[test]
fn classes_and_bit_names_of_every_class() {
    let translator = DirtyBitsTranslator::new();
    let tk = tokens();
    for (ty, class) in [
        (tk.mesh, Some(PrimClass::Rprim)),
        (tk.capsule, Some(PrimClass::Rprim)),
        (tk.camera, Some(PrimClass::Sprim)),
        (tk.dome_light, Some(PrimClass::Sprim)),
        (tk.material, Some(PrimClass::Sprim)),
        (tk.instancer, Some(PrimClass::Instancer)),
        (tk.render_settings, Some(PrimClass::Bprim)),
        (t("openvdbAsset"), None),
    ] {
        assert_eq!(translator.class_of(ty), class, "{ty}");
    }
    assert_eq!(
        translator.bit_names(
            PrimClass::Sprim,
            tk.camera,
            CameraDirtyBits::PARAMS.bits() | (1 << 20)
        ),
        ["DirtyParams", "Custom(1<<20)"]
    );
    assert_eq!(
        translator.bit_names(PrimClass::Rprim, tk.mesh, RprimDirtyBits::PRIM_ID.bits()),
        ["DirtyPrimID"]
    );
    assert_eq!(
        translator.bit_names(
            PrimClass::Bprim,
            tk.render_settings,
            RenderSettingsDirtyBits::ACTIVE.bits()
        ),
        ["DirtyActive"]
    );
    // Every bit of every class and type comes back from its name.
    for (class, ty) in [
        (PrimClass::Rprim, tk.mesh),
        (PrimClass::Sprim, tk.camera),
        (PrimClass::Sprim, tk.rect_light),
        (PrimClass::Sprim, tk.material),
        (PrimClass::Sprim, tk.coord_sys),
        (PrimClass::Instancer, tk.instancer),
        (PrimClass::Bprim, tk.render_buffer),
        (PrimClass::Bprim, tk.render_settings),
        (PrimClass::Sprim, t("myShader")),
    ] {
        for n in 0..32 {
            let names = translator.bit_names(class, ty, 1 << n);
            assert_eq!(names.len(), 1);
            assert_eq!(
                translator.bit_from_name(class, ty, &names[0]),
                Some(1 << n),
                "{class:?} {ty} {}",
                names[0]
            );
        }
    }
    assert_eq!(
        translator.bit_from_name(PrimClass::Rprim, tk.mesh, "DirtyNothing"),
        None
    );
}
