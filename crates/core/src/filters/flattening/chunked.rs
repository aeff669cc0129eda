//! A vector in fixed-size chunks, indexed by `u32`: growing it allocates one chunk and never
//! moves an element, so a cache that grows one prim at a time neither copies what it holds
//! nor keeps up to twice its size in spare capacity, as a doubling vector does.

/// Elements in chunks of `N`; see the module docs.
pub(super) struct Chunked<T, const N: usize> {
    chunks: Vec<Vec<T>>,
}

impl<T, const N: usize> Default for Chunked<T, N> {
    fn default() -> Self {
        Chunked { chunks: Vec::new() }
    }
}

impl<T, const N: usize> Chunked<T, N> {
    pub(super) fn len(&self) -> usize {
        let full = self.chunks.len().saturating_sub(1) * N;
        full + self.chunks.last().map_or(0, Vec::len)
    }

    pub(super) fn get(&self, index: u32) -> Option<&T> {
        let index = index as usize;
        self.chunks.get(index / N)?.get(index % N)
    }

    pub(super) fn get_mut(&mut self, index: u32) -> Option<&mut T> {
        let index = index as usize;
        self.chunks.get_mut(index / N)?.get_mut(index % N)
    }

    /// Appends `value` and returns its index; `None` (and `value` dropped) when the index would
    /// be `limit` or more.
    pub(super) fn push(&mut self, value: T, limit: u32) -> Option<u32> {
        let index = u32::try_from(self.len())
            .ok()
            .filter(|&index| index < limit)?;
        match self.chunks.last_mut() {
            Some(chunk) if chunk.len() < N => chunk.push(value),
            _ => {
                let mut chunk = Vec::with_capacity(N);
                chunk.push(value);
                self.chunks.push(chunk);
            }
        }
        Some(index)
    }

    pub(super) fn iter(&self) -> impl Iterator<Item = &T> {
        self.chunks.iter().flatten()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_run_on_across_chunks_up_to_the_limit() {
        let mut chunked: Chunked<u32, 4> = Chunked::default();
        for i in 0..10 {
            assert_eq!(chunked.push(i * 10, 10), Some(i));
        }
        assert_eq!(chunked.push(100, 10), None, "the limit");
        assert_eq!(chunked.len(), 10);
        assert_eq!(chunked.get(9), Some(&90));
        assert_eq!(chunked.get(10), None);
        if let Some(value) = chunked.get_mut(5) {
            *value = 55;
        }
        assert_eq!(
            chunked.iter().copied().collect::<Vec<_>>(),
            [0, 10, 20, 30, 40, 55, 60, 70, 80, 90]
        );
    }
}
