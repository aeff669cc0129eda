//! The few pieces of USD's crate format (`.usdc`) read before openusd reads a file: the
//! version, the table of sections, little-endian integers and the compressed integer arrays.
//! Every read is bounds-checked: `None` when the bytes do not hold what is asked for.

/// The file's version (major, minor), if it is a crate file.
pub(super) fn version(bytes: &[u8]) -> Option<(u8, u8)> {
    if bytes.get(..8)? != b"PXR-USDC" {
        return None;
    }
    Some((*bytes.get(8)?, *bytes.get(9)?))
}

/// A section of a crate file: its name, and its start and size in bytes.
pub(super) type Section = (Vec<u8>, (usize, usize));

/// The sections of a crate file.
pub(super) fn sections(bytes: &[u8]) -> Option<Vec<Section>> {
    let toc = usize::try_from(u64_at(bytes, 16)?).ok()?;
    let count = usize::try_from(u64_at(bytes, toc)?).ok()?;
    (0..count.min(64))
        .map(|k| {
            let at = toc.checked_add(8 + k * 32)?;
            let name = bytes.get(at..at.checked_add(16)?)?;
            let name = name[..name.iter().position(|&b| b == 0).unwrap_or(16)].to_vec();
            let start = usize::try_from(u64_at(bytes, at + 16)?).ok()?;
            let size = usize::try_from(u64_at(bytes, at + 24)?).ok()?;
            Some((name, (start, size)))
        })
        .collect()
}

pub(super) fn u64_at(bytes: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(
        bytes.get(at..at.checked_add(8)?)?.try_into().ok()?,
    ))
}

/// The most bytes an LZ4 block of `block_len` bytes decompresses to: a match's length grows by
/// at most 255 for each byte that encodes it, so no block expands more than 255 times (plus
/// the literals that end it).
fn lz4_output_bound(block_len: usize) -> usize {
    block_len.saturating_mul(255).saturating_add(16)
}

/// A zeroed buffer to decompress `block` into, `wanted` bytes at most: a count read from the
/// file sizes it only as far as the block could fill it, so a count that promises more than
/// the block holds allocates no more than the block can expand to (the decompression then
/// fails or comes up short, and the caller refuses the array).
pub(super) fn lz4_buffer(block: &[u8], wanted: usize) -> Vec<u8> {
    vec![0u8; wanted.min(lz4_output_bound(block.len()))]
}

/// Reads one compressed integer array of the crate format at `at`: its compressed size, an
/// LZ4 block behind a chunk count of 0, and the integer coding (a common delta, two-bit codes,
/// then 8-, 16- or 32-bit deltas). Returns the integers and the offset after the array.
pub(super) fn compressed_ints(bytes: &[u8], at: usize, count: usize) -> Option<(Vec<i64>, usize)> {
    let size = usize::try_from(u64_at(bytes, at)?).ok()?;
    let start = at.checked_add(8)?;
    let block = bytes.get(start..start.checked_add(size)?)?;
    let (&chunks, block) = block.split_first()?;
    if chunks != 0 {
        return None;
    }
    let code_bytes = count.checked_mul(2)?.div_ceil(8);
    let wanted = count
        .checked_mul(4)?
        .checked_add(code_bytes)?
        .checked_add(4)?;
    let mut decoded = lz4_buffer(block, wanted);
    let len = lz4_flex::block::decompress_into(block, &mut decoded).ok()?;
    let decoded = &decoded[..len];
    let common = i64::from(i32::from_le_bytes(decoded.get(..4)?.try_into().ok()?));
    let codes = decoded.get(4..4 + code_bytes)?;
    let mut deltas = decoded.get(4 + code_bytes..)?;
    let mut take = |n: usize| -> Option<i64> {
        let (value, rest) = deltas.split_at_checked(n)?;
        deltas = rest;
        Some(match n {
            1 => i64::from(value[0] as i8),
            2 => i64::from(i16::from_le_bytes(value.try_into().ok()?)),
            _ => i64::from(i32::from_le_bytes(value.try_into().ok()?)),
        })
    };
    let mut out = Vec::with_capacity(count);
    let mut previous = 0i64;
    for i in 0..count {
        let delta = match (codes[i / 4] >> (2 * (i % 4))) & 3 {
            0 => common,
            1 => take(1)?,
            2 => take(2)?,
            _ => take(4)?,
        };
        previous = previous.wrapping_add(delta);
        out.push(previous);
    }
    Some((out, start + size))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An array's compressed size and block: no chunks, then an LZ4 block of `literals` bytes.
    fn array(literals: &[u8]) -> Vec<u8> {
        let mut block = vec![0u8, (literals.len() as u8) << 4];
        block.extend_from_slice(literals);
        let mut bytes = (block.len() as u64).to_le_bytes().to_vec();
        bytes.extend(block);
        bytes
    }

    #[test]
    fn a_count_past_what_the_block_holds_is_refused_without_a_buffer_its_size() {
        // Common delta 1, then two-bit codes of 0: four integers, each one more.
        let bytes = array(&[1, 0, 0, 0, 0]);
        assert_eq!(
            compressed_ints(&bytes, 0, 4),
            Some((vec![1, 2, 3, 4], bytes.len()))
        );
        // Found by `cargo fuzz`: a count whose buffer would pass `isize::MAX` (a capacity
        // overflow panic); and one whose buffer, 4.4 TB, is past any machine's memory.
        for count in [usize::MAX / 5, 1 << 40] {
            assert_eq!(compressed_ints(&bytes, 0, count), None, "{count}");
        }
    }
}
