//! A scenario file (`hydra-emu-scenario/1`) from arbitrary text: parsed, and when it parses,
//! replayed (an edit of a prim that is not there is a typed error).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    let file = std::path::Path::new("fuzz.json");
    if let Ok(scenario) = hydra::scene_io::scenario::parse(text, file) {
        let _ = hydra::transcript::replay(&scenario, &["terminal"]);
    }
});
