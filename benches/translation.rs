//! Dirty-bit translation throughput, both directions, on typical sets (1 to 6 bits; 1 to 6
//! locators) of a mesh. Run: `cargo bench --bench translation`.

use std::hint::black_box;
use std::time::Instant;

use hydra::core::legacy::{DirtyBitsTranslator, RprimDirtyBits};
use hydra::core::locator::Locator;
use hydra::core::locator_set::LocatorSet;
use hydra::core::token::Token;

fn main() {
    let translator = DirtyBitsTranslator::new();
    let mesh = Token::new("mesh");
    use RprimDirtyBits as B;
    let bit_sets: Vec<RprimDirtyBits> = vec![
        B::TRANSFORM,
        B::POINTS | B::TRANSFORM,
        B::POINTS | B::NORMALS | B::VISIBILITY,
        B::TOPOLOGY | B::POINTS | B::PRIMVAR | B::MATERIAL_ID,
        B::EXTENT | B::POINTS | B::TRANSFORM | B::VISIBILITY | B::RENDER_TAG,
        B::TOPOLOGY | B::POINTS | B::NORMALS | B::TRANSFORM | B::VISIBILITY | B::DOUBLE_SIDED,
    ];
    let locator_sets: Vec<LocatorSet> = [
        vec!["xform"],
        vec!["primvars/points", "xform"],
        vec!["primvars/points", "primvars/normals", "visibility"],
        vec!["mesh/topology", "primvars", "materialBindings", "extent"],
        vec![
            "extent",
            "primvars/points",
            "xform",
            "visibility",
            "purpose",
        ],
        vec![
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
            .map(|l| Locator::parse(l).expect("locator"))
            .collect()
    })
    .collect();

    let rounds = 200_000;
    let best = |f: &mut dyn FnMut()| {
        (0..5)
            .map(|_| {
                let s = Instant::now();
                f();
                s.elapsed()
            })
            .min()
            .expect("runs")
    };
    let to_locators = best(&mut || {
        for _ in 0..rounds {
            for bits in &bit_sets {
                black_box(translator.rprim_bits_to_locators(mesh, *black_box(bits)));
            }
        }
    });
    let to_bits = best(&mut || {
        for _ in 0..rounds {
            for set in &locator_sets {
                black_box(translator.rprim_locators_to_bits(mesh, black_box(set)));
            }
        }
    });
    let count = (rounds * bit_sets.len()) as f64;
    println!(
        "bits -> locators: {:.1} M sets/s ({:.0} ns per set)   (aim: at least 20 M/s)",
        count / to_locators.as_secs_f64() / 1e6,
        to_locators.as_nanos() as f64 / count
    );
    println!(
        "locators -> bits: {:.1} M sets/s ({:.0} ns per set)   (aim: at least 10 M/s)",
        count / to_bits.as_secs_f64() / 1e6,
        to_bits.as_nanos() as f64 / count
    );
}
