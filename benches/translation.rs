//! Dirty-bit translation throughput, both directions, on typical sets (1 to 6 bits; 1 to 6
//! locators) of a mesh ([`hydra::bench::translation`], as `hydra-emu bench` measures it).
//! Run: `cargo bench --bench translation`.

fn main() {
    let rounds = 200_000;
    let (to_locators, to_bits) = hydra::bench::translation::throughput(rounds, 5);
    println!(
        "bits -> locators: {:.1} M sets/s ({:.0} ns per set)   (aim: at least 20 M/s)",
        to_locators / 1e6,
        1e9 / to_locators
    );
    println!(
        "locators -> bits: {:.1} M sets/s ({:.0} ns per set)   (aim: at least 10 M/s)",
        to_bits / 1e6,
        1e9 / to_bits
    );
}
