//! How deep a USD file nests, found before openusd reads it: openusd's text parser recurses
//! once per level and it keeps every path as its full text (a chain `n` deep holds about
//! `n²` bytes of paths), so a file deeper than [`super::MAX_DEPTH`] is refused first.
//!
//! A `.usda` is measured by its `{ }` nesting; a `.usdc` by walking its path table (the
//! crate file's `PATHS` section: each path is one element below its parent, the tree laid out
//! by child and sibling jumps) without building a path; a `.usdz` by its first file, which is
//! the root layer. `None` means the file could not be measured (openusd then reports what is
//! wrong with it).

use super::crate_layout::{compressed_ints, sections, u64_at, version};

/// The deepest `{ }` nesting of a `.usda` text, outside strings and comments (an upper bound
/// of its prim nesting: dictionaries and time samples nest too).
pub(super) fn text_depth(text: &[u8]) -> usize {
    let (mut depth, mut deepest) = (0usize, 0usize);
    let mut bytes = text.iter();
    while let Some(&byte) = bytes.next() {
        match byte {
            b'{' => {
                depth += 1;
                deepest = deepest.max(depth);
            }
            b'}' => depth = depth.saturating_sub(1),
            b'#' => {
                for &b in bytes.by_ref() {
                    if b == b'\n' {
                        break;
                    }
                }
            }
            b'"' | b'\'' => {
                let mut escaped = false;
                for &b in bytes.by_ref() {
                    if escaped {
                        escaped = false;
                    } else if b == b'\\' {
                        escaped = true;
                    } else if b == byte {
                        break;
                    }
                }
            }
            _ => {}
        }
    }
    deepest
}

/// The deepest prim nesting of a crate file (`.usdc` bytes).
pub(super) fn crate_depth(bytes: &[u8]) -> Option<usize> {
    if version(bytes)? < (0, 4) {
        return None;
    }
    let (at, _) = sections(bytes)?
        .into_iter()
        .find(|(name, _)| name == b"PATHS")?
        .1;
    let count = usize::try_from(u64_at(bytes, at + 8)?).ok()?;
    if count == 0 {
        return Some(0);
    }
    // Path indexes, element tokens (negative for a property), jumps.
    let (_, after) = compressed_ints(bytes, at + 16, count)?;
    let (tokens, after) = compressed_ints(bytes, after, count)?;
    let (jumps, _) = compressed_ints(bytes, after, count)?;
    // The tree, walked as openusd and USD build it, with a stack instead of recursion:
    // a jump > 0 is the offset of the next sibling with the child next in line, 0 a sibling
    // next in line, -1 a child next in line, -2 neither.
    let mut deepest = 0usize;
    let mut visited = 0usize;
    let mut pending: Vec<(usize, Option<usize>)> = vec![(0, None)];
    while let Some((mut index, mut parent)) = pending.pop() {
        loop {
            let this = index;
            index += 1;
            visited += 1;
            if visited > count {
                return None;
            }
            let depth = parent.map_or(0, |d| d + 1);
            if *tokens.get(this)? >= 0 {
                deepest = deepest.max(depth);
            }
            let jump = *jumps.get(this)?;
            let has_child = jump > 0 || jump == -1;
            let has_sibling = jump >= 0;
            if has_child {
                if has_sibling {
                    pending.push((this.checked_add(usize::try_from(jump).ok()?)?, parent));
                }
                parent = Some(depth);
            }
            if !has_child && !has_sibling {
                break;
            }
        }
    }
    Some(deepest)
}

/// The first file of a `.usdz` (a zip whose entries are stored, not compressed): its name
/// and bytes.
pub(super) fn first_in_package(bytes: &[u8]) -> Option<(&str, &[u8])> {
    let u16_at = |at: usize| -> Option<usize> {
        Some(usize::from(u16::from_le_bytes(
            bytes.get(at..at + 2)?.try_into().ok()?,
        )))
    };
    let u32_at = |at: usize| -> Option<usize> {
        usize::try_from(u32::from_le_bytes(bytes.get(at..at + 4)?.try_into().ok()?)).ok()
    };
    if bytes.get(..4)? != b"PK\x03\x04" || u16_at(8)? != 0 {
        return None;
    }
    let (size, name_len, extra_len) = (u32_at(18)?, u16_at(26)?, u16_at(28)?);
    let name = std::str::from_utf8(bytes.get(30..30 + name_len)?).ok()?;
    let start = 30 + name_len + extra_len;
    Some((name, bytes.get(start..start.checked_add(size)?)?))
}

/// The depth of a file's bytes by its extension (`usda`, `usdc`, `usdz`).
pub(super) fn depth_of(extension: &str, bytes: &[u8]) -> Option<usize> {
    match extension {
        "usda" => Some(text_depth(bytes)),
        "usdc" => crate_depth(bytes),
        "usdz" => {
            let (name, inner) = first_in_package(bytes)?;
            let inner_extension = name.rsplit_once('.')?.1;
            (inner_extension != "usdz").then(|| depth_of(inner_extension, inner))?
        }
        // `.usd` may be either format.
        "usd" if bytes.starts_with(b"PXR-USDC") => crate_depth(bytes),
        "usd" => Some(text_depth(bytes)),
        _ => None,
    }
}

/// A crate file whose path table is a chain `depth` prims deep, and nothing else: what
/// [`crate_depth`] reads of a file, for tests of files too deep to write with a USD library
/// (openusd and USD keep paths as text, a chain 100,000 deep as about 50 GB of it).
#[cfg(test)]
pub(super) fn deep_crate(depth: usize) -> Vec<u8> {
    let encode = |deltas: &[i64]| -> Vec<u8> {
        // Common delta 0; a delta of 0 is code 0, any other a 32-bit one (code 3).
        let mut codes = vec![0u8; (deltas.len() * 2).div_ceil(8)];
        let mut wide = Vec::new();
        for (i, &delta) in deltas.iter().enumerate() {
            if delta != 0 {
                codes[i / 4] |= 3 << (2 * (i % 4));
                wide.extend_from_slice(&(delta as i32).to_le_bytes());
            }
        }
        let mut raw = 0i32.to_le_bytes().to_vec();
        raw.extend(codes);
        raw.extend(wide);
        let mut block = vec![0u8];
        block.extend(lz4_flex::block::compress(&raw));
        let mut out = (block.len() as u64).to_le_bytes().to_vec();
        out.extend(block);
        out
    };
    let count = depth + 1;
    let steps = |first: i64, step: i64, last: Option<i64>| -> Vec<i64> {
        let mut values: Vec<i64> = (0..count)
            .map(|i| if i == 0 { first } else { step })
            .collect();
        if let Some(last) = last {
            values[count - 1] = last;
        }
        values
    };
    let mut paths = (count as u64).to_le_bytes().to_vec();
    paths.extend((count as u64).to_le_bytes());
    paths.extend(encode(&steps(0, 1, None)));
    paths.extend(encode(&steps(0, 0, None)));
    // Jumps: -1 (a child next) down the chain, -2 (nothing) at the leaf: deltas -1, 0, ..., -1.
    paths.extend(encode(&steps(-1, 0, Some(-1))));
    let mut file = b"PXR-USDC".to_vec();
    file.extend([0, 8, 0, 0, 0, 0, 0, 0]);
    let toc = 32 + paths.len() as u64;
    file.extend(toc.to_le_bytes());
    file.extend([0u8; 8]);
    file.extend(&paths);
    file.extend(1u64.to_le_bytes());
    let mut name = [0u8; 16];
    name[..5].copy_from_slice(b"PATHS");
    file.extend(name);
    file.extend(32u64.to_le_bytes());
    file.extend((paths.len() as u64).to_le_bytes());
    file
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_generated_path_table_is_measured() {
        assert_eq!(crate_depth(&deep_crate(7)), Some(7));
        assert_eq!(crate_depth(&deep_crate(100_000)), Some(100_000));
    }

    fn scene(file: &str) -> Vec<u8> {
        let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
        std::fs::read(data.join(file)).expect("scene file")
    }

    #[test]
    fn nesting_ignores_braces_in_strings_and_comments() {
        let text = b"def \"A\" { # { {\n string s = \"{ \\\" {\" def \"B\" { } }";
        assert_eq!(text_depth(text), 2);
    }

    #[test]
    fn binary_files_are_measured_from_their_path_tables() {
        // The composition's deepest is /Shot/Crate{size=large}Lid (the variant selection
        // counts as a level: the depth is an upper bound), the shading scene's
        // /Looks/Textured/Graph/Wear.
        assert_eq!(
            depth_of("usdc", &scene("scenes/composition/root.usdc")),
            Some(4)
        );
        assert_eq!(depth_of("usdc", &scene("scenes/shading.usdc")), Some(4));
        assert_eq!(
            depth_of("usdz", &scene("scenes/shading.usdz")),
            Some(text_depth(&scene("scenes/shading.usda")))
        );
        assert_eq!(depth_of("usdc", b"PXR-USDC garbage"), None);
        assert_eq!(depth_of("usdz", b"not a zip"), None);
    }
}
