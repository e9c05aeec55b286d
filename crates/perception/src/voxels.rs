//! The map's voxel index: which Gaussian, if any, holds each voxel.
//!
//! Voxels are grouped in blocks of 8 × 8 × 8 (the voxel hashing of Nießner et al. and voxblox):
//! a hash table finds a block, and the voxel's slot in it is plain arithmetic. A flat hash table
//! of voxels misses the cache on every lookup once the map is large (it held 500 k voxels in 16
//! MB, and a frame made 80 k lookups and 46 k inserts into it, a quarter of the frame's time); the
//! table of blocks is 64 times smaller, and neighbouring pixels fall into the same block, so its
//! lookups mostly hit. The price is memory for the empty slots of a block: 2 KiB a block, about
//! 30 bytes per voxel for surfaces (a plane through a block fills an eighth of it), which is what
//! the flat table spent per entry at its load factor.

use rustc_hash::FxHashMap;

/// Voxels per block edge (a power of two).
const EDGE: i32 = 8;
const SHIFT: u32 = EDGE.trailing_zeros();
const SLOTS: usize = (EDGE * EDGE * EDGE) as usize;
/// An empty slot.
const EMPTY: u32 = u32::MAX;

/// A voxel's integer coordinates (its index along x, y and z).
pub type Key = (i32, i32, i32);

/// The index.
#[derive(Debug, Clone, Default)]
pub struct VoxelIndex {
    blocks: FxHashMap<Key, u32>,
    // Boxed so that growing the list moves pointers, not 2 KiB blocks.
    #[allow(clippy::vec_box)]
    slots: Vec<Box<[u32; SLOTS]>>,
    len: usize,
}

/// A key's block and its slot there (arithmetic shift and mask are floor division and modulo,
/// negative coordinates included).
#[inline]
fn split(k: Key) -> (Key, usize) {
    let m = EDGE - 1;
    let slot = (k.0 & m) + EDGE * (k.1 & m) + EDGE * EDGE * (k.2 & m);
    ((k.0 >> SHIFT, k.1 >> SHIFT, k.2 >> SHIFT), slot as usize)
}

impl VoxelIndex {
    /// An empty index.
    pub fn new() -> Self {
        Self::default()
    }

    /// Voxels held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no voxel is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The value at voxel `k`, if any.
    #[inline]
    pub fn get(&self, k: Key) -> Option<u32> {
        let (b, s) = split(k);
        let block = *self.blocks.get(&b)?;
        match self.slots[block as usize][s] {
            EMPTY => None,
            v => Some(v),
        }
    }

    /// The value at voxel `k`, set to `value` first if the voxel had none; whether it was set.
    /// `value` must not be `u32::MAX` (that marks an empty slot).
    pub fn get_or_insert(&mut self, k: Key, value: u32) -> (u32, bool) {
        debug_assert_ne!(value, EMPTY, "u32::MAX marks an empty slot");
        let (b, s) = split(k);
        let next = self.slots.len() as u32;
        let block = *self.blocks.entry(b).or_insert(next);
        if block == next {
            self.slots.push(Box::new([EMPTY; SLOTS]));
        }
        let slot = &mut self.slots[block as usize][s];
        if *slot == EMPTY {
            *slot = value;
            self.len += 1;
            (value, true)
        } else {
            (*slot, false)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::collections::BTreeMap;

    proptest! {
        /// Against a map of voxels: every insert and lookup agree, negative coordinates and
        /// block edges included.
        #[test]
        fn behaves_as_a_map_of_voxels(
            ops in prop::collection::vec(((-20i32..20, -20i32..20, -3i32..3), any::<bool>()), 1..400)
        ) {
            let mut index = VoxelIndex::new();
            let mut reference: BTreeMap<Key, u32> = BTreeMap::new();
            for (i, (k, insert)) in ops.into_iter().enumerate() {
                if insert {
                    let want = *reference.entry(k).or_insert(i as u32);
                    let (got, new) = index.get_or_insert(k, i as u32);
                    prop_assert_eq!(got, want);
                    prop_assert_eq!(new, want == i as u32);
                } else {
                    prop_assert_eq!(index.get(k), reference.get(&k).copied());
                }
                prop_assert_eq!(index.len(), reference.len());
            }
            for (&k, &v) in &reference {
                prop_assert_eq!(index.get(k), Some(v));
            }
        }
    }

    #[test]
    fn neighbouring_voxels_across_a_block_edge_are_distinct() {
        let mut index = VoxelIndex::new();
        for (i, k) in [
            (-1, 0, 0),
            (0, 0, 0),
            (7, 7, 7),
            (8, 7, 7),
            (-8, -8, -8),
            (-9, -8, -8),
        ]
        .into_iter()
        .enumerate()
        {
            assert_eq!(index.get_or_insert(k, i as u32), (i as u32, true));
        }
        assert_eq!(index.get((8, 7, 7)), Some(3));
        assert_eq!(index.get((-9, -8, -8)), Some(5));
        assert_eq!(index.get((1, 0, 0)), None);
        assert_eq!(index.len(), 6);
    }
}
