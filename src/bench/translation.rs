//! Dirty-bit translation throughput, both directions, over typical sets of a mesh (1 to 6
//! bits; 1 to 6 locators).

use std::hint::black_box;
use std::time::{Duration, Instant};

use hydra_core::legacy::{DirtyBitsTranslator, RprimDirtyBits};
use hydra_core::locator::Locator;
use hydra_core::locator_set::LocatorSet;
use hydra_core::tokens::tokens;

/// Typical bit sets of a mesh edit.
pub fn bit_sets() -> Vec<RprimDirtyBits> {
    use RprimDirtyBits as B;
    vec![
        B::TRANSFORM,
        B::POINTS | B::TRANSFORM,
        B::POINTS | B::NORMALS | B::VISIBILITY,
        B::TOPOLOGY | B::POINTS | B::PRIMVAR | B::MATERIAL_ID,
        B::EXTENT | B::POINTS | B::TRANSFORM | B::VISIBILITY | B::RENDER_TAG,
        B::TOPOLOGY | B::POINTS | B::NORMALS | B::TRANSFORM | B::VISIBILITY | B::DOUBLE_SIDED,
    ]
}

/// Typical locator sets of a mesh edit.
pub fn locator_sets() -> Vec<LocatorSet> {
    [
        &["xform"][..],
        &["primvars/points", "xform"],
        &["primvars/points", "primvars/normals", "visibility"],
        &["mesh/topology", "primvars", "materialBindings", "extent"],
        &[
            "extent",
            "primvars/points",
            "xform",
            "visibility",
            "purpose",
        ],
        &[
            "mesh/topology",
            "mesh/subdivisionScheme",
            "primvars/points",
            "primvars/normals",
            "xform",
            "visibility",
        ],
    ]
    .iter()
    .map(|items| {
        items
            .iter()
            .map(|l| Locator::parse(l).expect("a locator"))
            .collect()
    })
    .collect()
}

/// Sets translated per second, bits to locators and locators to bits, best of `repeats`
/// runs of `rounds` rounds over the typical sets.
pub fn throughput(rounds: usize, repeats: usize) -> (f64, f64) {
    let translator = DirtyBitsTranslator::new();
    let mesh = tokens().mesh;
    let (bits, locators) = (bit_sets(), locator_sets());
    let best = |f: &mut dyn FnMut()| -> Duration {
        (0..repeats.max(1))
            .map(|_| {
                let start = Instant::now();
                f();
                start.elapsed()
            })
            .min()
            .unwrap_or_default()
    };
    let to_locators = best(&mut || {
        for _ in 0..rounds {
            for set in &bits {
                black_box(translator.rprim_bits_to_locators(mesh, *black_box(set)));
            }
        }
    });
    let to_bits = best(&mut || {
        for _ in 0..rounds {
            for set in &locators {
                black_box(translator.rprim_locators_to_bits(mesh, black_box(set)));
            }
        }
    });
    let per_s = |count: usize, time: Duration| count as f64 / time.as_secs_f64().max(1e-12);
    (
        per_s(rounds * bits.len(), to_locators),
        per_s(rounds * locators.len(), to_bits),
    )
}
