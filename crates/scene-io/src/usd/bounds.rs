//! Refuses a crate file (`.usdc`, also inside a `.usdz`) whose counts promise more than its
//! bytes can hold, or whose values contain themselves, before openusd reads it. openusd sizes
//! its buffers by the counts it reads from the file and follows nested values by recursion, and
//! a failed allocation or a stack overflow aborts the process: one flipped byte in a count
//! asked for 442 PB in the fuzzing tests.
//!
//! Checked: every section lies inside the file; the leading count of each section and the
//! token table's sizes; and every value the fields hold, walked without recursion: arrays
//! stored out of line, list ops (each item list), vectors of paths, tokens, strings, doubles
//! and layer offsets, variant selections, dictionaries and time samples (whose entries are
//! values again; a value reached again while it is being walked is a cycle). An element takes
//! at least one byte uncompressed and, compressed (LZ4 over two-bit integer codes), at least
//! 1/1024 of one, so a count beyond that of the bytes that follow is refused. Counts inside
//! reference and payload lists are checked for their first list only (their items have no
//! fixed size); openusd bounds the rest by what it reads.

use super::crate_layout::{lz4_buffer, sections, u64_at, version};

/// Elements per byte that compression can reach, at most.
const PACKING: usize = 1024;

/// Why a crate file was refused, or nothing if its counts fit its bytes (or it is not a crate
/// file this check can read, which openusd then judges).
pub(super) fn check(bytes: &[u8]) -> Result<(), String> {
    let Some(file_version) = version(bytes) else {
        return Ok(());
    };
    let Some(sections) = sections(bytes) else {
        return Err("the crate file's table of sections lies outside the file".into());
    };
    let len = bytes.len();
    let mut fields = None;
    for (name, (start, size)) in &sections {
        let label = String::from_utf8_lossy(name);
        if start.checked_add(*size).is_none_or(|end| end > len) {
            return Err(format!("section {label} lies outside the file"));
        }
        let Some(count) = u64_at(bytes, *start) else {
            continue;
        };
        if count > (size.saturating_mul(PACKING)) as u64 {
            return Err(format!(
                "section {label} claims {count} entries in {size} bytes"
            ));
        }
        if name == b"TOKENS" {
            let sizes = (u64_at(bytes, start + 8), u64_at(bytes, start + 16));
            if let (Some(uncompressed), Some(compressed)) = sizes
                && (compressed > *size as u64
                    || uncompressed > compressed.saturating_mul(256).saturating_add(64))
            {
                return Err(format!(
                    "section TOKENS claims {uncompressed} bytes of tokens from {compressed} compressed"
                ));
            }
        }
        // The compressed blocks after the count: their sizes must fit the section.
        let blocks = match name.as_slice() {
            b"FIELDS" => Some((start + 8, 2)),
            b"FIELDSETS" => Some((start + 8, 1)),
            b"PATHS" => Some((start + 16, 3)),
            b"SPECS" => Some((start + 8, 3)),
            _ => None,
        };
        if let Some((at, blocks)) = blocks {
            compressed_blocks(&bytes[..start + size], at, blocks).map_err(|at| {
                format!("section {label}: a compressed block at byte {at} runs past it")
            })?;
        }
        if name == b"FIELDS" {
            fields = Some((*start, *size, count as usize));
        }
    }
    let Some((start, size, count)) = fields else {
        return Ok(());
    };
    let reps = value_reps(bytes, start, size, count).unwrap_or_default();
    Walk {
        bytes,
        version: file_version,
    }
    .values(reps)
}

/// Checks `blocks` compressed blocks in a row from `at` (each its size, then that many
/// bytes) fit in `bytes`; the error is where one does not.
fn compressed_blocks(bytes: &[u8], mut at: usize, blocks: usize) -> Result<usize, usize> {
    for _ in 0..blocks {
        let size = u64_at(bytes, at).ok_or(at)?;
        let room = bytes.len().saturating_sub(at + 8);
        if size > room as u64 {
            return Err(at);
        }
        at += 8 + size as usize;
    }
    Ok(at)
}

/// The value reps of the FIELDS section (after the token indices: their compressed size,
/// then an LZ4 block of `count` 8-byte reps).
fn value_reps(bytes: &[u8], start: usize, size: usize, count: usize) -> Option<Vec<u64>> {
    let end = start.checked_add(size)?;
    let indices = start.checked_add(8)?;
    let after_indices = indices
        .checked_add(8)?
        .checked_add(usize::try_from(u64_at(bytes, indices)?).ok()?)?;
    let reps_size = usize::try_from(u64_at(bytes, after_indices)?).ok()?;
    let block_start = after_indices.checked_add(8)?;
    let block = bytes.get(block_start..block_start.checked_add(reps_size)?.min(end))?;
    let (&chunks, block) = block.split_first()?;
    if chunks != 0 {
        return None;
    }
    let mut decoded = lz4_buffer(block, count.checked_mul(8)?);
    let len = lz4_flex::block::decompress_into(block, &mut decoded).ok()?;
    Some(
        decoded[..len]
            .chunks_exact(8)
            .map(|rep| u64::from_le_bytes(rep.try_into().expect("8 bytes")))
            .collect(),
    )
}

/// The crate format's value types that hold counts (its `Type` enumeration).
mod ty {
    pub const HALF: u64 = 7;
    pub const FLOAT: u64 = 8;
    pub const DOUBLE: u64 = 9;
    pub const DICTIONARY: u64 = 31;
    pub const TOKEN_LIST_OP: u64 = 32;
    pub const STRING_LIST_OP: u64 = 33;
    pub const PATH_LIST_OP: u64 = 34;
    pub const REFERENCE_LIST_OP: u64 = 35;
    pub const INT_LIST_OP: u64 = 36;
    pub const INT64_LIST_OP: u64 = 37;
    pub const UINT_LIST_OP: u64 = 38;
    pub const UINT64_LIST_OP: u64 = 39;
    pub const PATH_VECTOR: u64 = 40;
    pub const TOKEN_VECTOR: u64 = 41;
    pub const VARIANT_SELECTION_MAP: u64 = 45;
    pub const TIME_SAMPLES: u64 = 46;
    pub const DOUBLE_VECTOR: u64 = 48;
    pub const LAYER_OFFSET_VECTOR: u64 = 49;
    pub const STRING_VECTOR: u64 = 50;
    pub const UNREGISTERED_VALUE_LIST_OP: u64 = 54;
    pub const PAYLOAD_LIST_OP: u64 = 55;
}

struct Walk<'a> {
    bytes: &'a [u8],
    version: (u8, u8),
}

impl Walk<'_> {
    fn u64(&self, at: usize) -> Option<u64> {
        u64_at(self.bytes, at)
    }

    /// `at + offset` for a signed offset stored at `at` (openusd's recursive offsets).
    fn jump(&self, at: usize) -> Option<usize> {
        let offset = self.u64(at)? as i64;
        at.checked_add_signed(isize::try_from(offset).ok()?)
    }

    /// Refuses `count` elements of at least `size` bytes each starting at `at`.
    fn fits(&self, count: u64, size: usize, at: usize, what: &str) -> Result<(), String> {
        let room = self.bytes.len().saturating_sub(at) / size.max(1);
        if count > room as u64 {
            return Err(format!(
                "{what} at byte {at} claims {count} elements, more than the file holds"
            ));
        }
        Ok(())
    }

    /// Checks `reps` and every value inside them, depth first, with an explicit stack.
    fn values(&self, reps: Vec<u64>) -> Result<(), String> {
        let mut done = std::collections::HashSet::new();
        let mut walking = std::collections::HashSet::new();
        // Each frame: the composite value's position (None for the fields) and its children.
        let mut stack: Vec<(Option<usize>, std::vec::IntoIter<u64>)> =
            vec![(None, reps.into_iter())];
        while let Some((_, children)) = stack.last_mut() {
            let Some(rep) = children.next() else {
                if let Some((Some(at), _)) = stack.pop() {
                    walking.remove(&at);
                    done.insert(at);
                }
                continue;
            };
            let Some((at, inner)) = self.value(rep)? else {
                continue;
            };
            if walking.contains(&at) {
                return Err(format!("the value at byte {at} contains itself"));
            }
            if !done.contains(&at) {
                walking.insert(at);
                stack.push((Some(at), inner.into_iter()));
            }
        }
        Ok(())
    }

    /// Checks one value's counts; for a composite value, its position and the values inside.
    fn value(&self, rep: u64) -> Result<Option<(usize, Vec<u64>)>, String> {
        const ARRAY: u64 = 1 << 63;
        const INLINED: u64 = 1 << 62;
        const COMPRESSED: u64 = 1 << 61;
        let payload = rep & ((1 << 48) - 1);
        if rep & INLINED != 0 || payload == 0 {
            return Ok(None);
        }
        let Ok(at) = usize::try_from(payload) else {
            return Err(format!("a value starts at byte {payload}, beyond the file"));
        };
        if at >= self.bytes.len() {
            return Err(format!("a value starts at byte {payload}, beyond the file"));
        }
        if rep & ARRAY != 0 {
            let at = if self.version < (0, 5) { at + 4 } else { at };
            let (count, after) = if self.version >= (0, 7) {
                (self.u64(at), at + 8)
            } else {
                let count = self
                    .bytes
                    .get(at..at + 4)
                    .map(|b| u64::from(u32::from_le_bytes(b.try_into().expect("4 bytes"))));
                (count, at + 4)
            };
            let Some(count) = count else {
                return Err(format!("an array at byte {at} is cut off"));
            };
            if rep & COMPRESSED == 0 {
                self.fits(count, 1, after, "an array")?;
                return Ok(None);
            }
            self.fits(count / PACKING as u64, 1, after, "an array")?;
            // Compressed integers are one block; compressed floats a code byte, then one
            // block ('i': as integers) or a lookup table and a block ('t').
            let block = match (rep >> 48) & 0xff {
                ty::HALF | ty::FLOAT | ty::DOUBLE => {
                    let size = match (rep >> 48) & 0xff {
                        ty::HALF => 2,
                        ty::FLOAT => 4,
                        _ => 8,
                    };
                    match self.bytes.get(after) {
                        Some(b'i') => Some(after + 1),
                        Some(b't') => self.bytes.get(after + 1..after + 5).map(|lut| {
                            let lut = u32::from_le_bytes(lut.try_into().expect("4 bytes"));
                            after + 5 + lut as usize * size
                        }),
                        _ => None,
                    }
                }
                _ => Some(after),
            };
            if let Some(block) = block {
                if block > self.bytes.len() {
                    return Err(format!("an array at byte {at} is cut off"));
                }
                compressed_blocks(self.bytes, block, 1).map_err(|at| {
                    format!("a compressed array's block at byte {at} runs past the file")
                })?;
            }
            return Ok(None);
        }
        let count_at = |size: usize, what: &str| -> Result<(), String> {
            match self.u64(at) {
                Some(count) => self.fits(count, size, at + 8, what),
                None => Ok(()),
            }
        };
        match (rep >> 48) & 0xff {
            ty::PATH_VECTOR | ty::TOKEN_VECTOR | ty::STRING_VECTOR => count_at(4, "a vector")?,
            ty::DOUBLE_VECTOR => count_at(8, "a vector")?,
            ty::LAYER_OFFSET_VECTOR => count_at(16, "a vector")?,
            ty::VARIANT_SELECTION_MAP => count_at(8, "a variant selection")?,
            ty::REFERENCE_LIST_OP | ty::PAYLOAD_LIST_OP | ty::UNREGISTERED_VALUE_LIST_OP => {
                if let Some(count) = self.u64(at + 1) {
                    self.fits(count, 1, at + 9, "a list op")?;
                }
            }
            kind @ (ty::TOKEN_LIST_OP
            | ty::STRING_LIST_OP
            | ty::PATH_LIST_OP
            | ty::INT_LIST_OP
            | ty::INT64_LIST_OP
            | ty::UINT_LIST_OP
            | ty::UINT64_LIST_OP) => {
                let size = if matches!(kind, ty::INT64_LIST_OP | ty::UINT64_LIST_OP) {
                    8
                } else {
                    4
                };
                let header = self.bytes[at];
                let mut next = at + 1;
                // The item lists in the order openusd reads them: explicit, added, prepended,
                // appended, deleted, ordered.
                for bit in [1, 2, 5, 6, 3, 4] {
                    if header & (1 << bit) == 0 {
                        continue;
                    }
                    let Some(count) = self.u64(next) else {
                        break;
                    };
                    self.fits(count, size, next + 8, "a list op")?;
                    next += 8 + count as usize * size;
                }
            }
            ty::DICTIONARY => return Ok(self.dictionary(at).map(|inner| (at, inner))),
            ty::TIME_SAMPLES => {
                let Some(times) = self.jump(at) else {
                    return Ok(None);
                };
                let (Some(times_rep), Some(values)) = (self.u64(times), self.jump(times + 8))
                else {
                    return Ok(None);
                };
                let Some(count) = self.u64(values) else {
                    return Ok(None);
                };
                self.fits(count, 8, values + 8, "time samples")?;
                let mut inner = vec![times_rep];
                inner.extend((0..count as usize).filter_map(|k| self.u64(values + 8 + 8 * k)));
                return Ok(Some((at, inner)));
            }
            _ => {}
        }
        Ok(None)
    }

    /// The values of a dictionary at `at`: a count, then per entry a string index, a
    /// recursive offset and the value's rep where it points.
    fn dictionary(&self, at: usize) -> Option<Vec<u64>> {
        let count = self.u64(at)?;
        let mut next = at + 8;
        let mut inner = Vec::new();
        // Each entry takes 20 bytes at least: no more entries than that fit.
        for _ in 0..count.min((self.bytes.len() / 20) as u64) {
            let rep_at = self.jump(next + 4)?;
            inner.push(self.u64(rep_at)?);
            next = rep_at + 8;
        }
        Some(inner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(file: &str) -> Vec<u8> {
        std::fs::read(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../tests/data/scenes")
                .join(file),
        )
        .expect("a test scene")
    }

    #[test]
    fn a_valid_crate_file_passes() {
        assert_eq!(check(&scene("shading.usdc")), Ok(()));
        assert_eq!(
            check(b"#usda 1.0"),
            Ok(()),
            "not a crate file: openusd's to judge"
        );
    }

    #[test]
    fn a_count_beyond_the_bytes_is_refused() {
        let valid = scene("shading.usdc");
        let sections = sections(&valid).expect("sections");
        let (start, _) = sections
            .iter()
            .find(|(name, _)| name == b"FIELDS")
            .expect("a FIELDS section")
            .1;
        let mut broken = valid.clone();
        broken[start + 7] = 0x40;
        let refused = check(&broken).expect_err("a huge field count");
        assert!(refused.starts_with("section FIELDS claims"), "{refused}");
        let mut outside = valid;
        let toc = u64_at(&outside, 16).unwrap() as usize;
        outside[toc + 8 + 16 + 6] = 0x7f;
        let refused = check(&outside).expect_err("a section beyond the file");
        assert!(refused.contains("lies outside the file"), "{refused}");
        // The fuzzing tests' aborts: a compressed block's size (openusd allocates it).
        let mut block = scene("shading.usdc");
        block[start + 8 + 5] = 0x4c;
        let refused = check(&block).expect_err("a huge compressed block");
        assert!(refused.contains("runs past it"), "{refused}");
    }

    #[test]
    fn a_value_that_contains_itself_is_refused() {
        // A dictionary whose one entry's value is the dictionary: openusd would recurse until
        // its stack overflows.
        let mut bytes = b"PXR-USDC".to_vec();
        bytes.resize(64, 0);
        let at = bytes.len();
        bytes.extend(1u64.to_le_bytes());
        bytes.extend(0u32.to_le_bytes());
        bytes.extend(8i64.to_le_bytes());
        let dictionary = (ty::DICTIONARY << 48) | at as u64;
        bytes.extend(dictionary.to_le_bytes());
        let walk = Walk {
            bytes: &bytes,
            version: (0, 8),
        };
        let refused = walk.values(vec![dictionary]).expect_err("a cycle");
        assert_eq!(refused, format!("the value at byte {at} contains itself"));
    }
}
