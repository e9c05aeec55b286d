//! Hypothesis sets: which uncertain objects a path assumes passable.
//!
//! The paper's hypothesis-augmented A* carries a set H of uncertain objects along every search
//! state. Sets are compared (subset tests) in the hot loop, so they are a fixed-width bit set
//! over the scene's uncertain objects, not a set of names; names are attached at the edges.

use std::fmt;

/// A set of uncertain objects, as bits over their index (at most 128 objects).
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[repr(transparent)]
pub struct Hyp(pub u128);

impl Hyp {
    /// The empty set.
    pub const EMPTY: Hyp = Hyp(0);

    /// The set holding only object `i`.
    pub fn single(i: usize) -> Hyp {
        Hyp(1u128 << i)
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Whether `self ⊆ other`.
    pub fn is_subset(self, other: Hyp) -> bool {
        self.0 & !other.0 == 0
    }

    /// The union.
    pub fn union(self, other: Hyp) -> Hyp {
        Hyp(self.0 | other.0)
    }

    /// Whether object `i` is in the set.
    pub fn contains(self, i: usize) -> bool {
        self.0 >> i & 1 == 1
    }

    /// Number of objects in the set.
    pub fn len(self) -> u32 {
        self.0.count_ones()
    }

    /// The object indices, ascending.
    pub fn iter(self) -> impl Iterator<Item = usize> {
        let mut bits = self.0;
        std::iter::from_fn(move || {
            if bits == 0 {
                None
            } else {
                let i = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                Some(i)
            }
        })
    }
}

impl fmt::Debug for Hyp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_set().entries(self.iter()).finish()
    }
}

impl FromIterator<usize> for Hyp {
    fn from_iter<I: IntoIterator<Item = usize>>(iter: I) -> Self {
        Hyp(iter.into_iter().fold(0u128, |acc, i| acc | 1u128 << i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subset_and_iter() {
        let a: Hyp = [1, 5, 100].into_iter().collect();
        let b: Hyp = [1, 100].into_iter().collect();
        assert!(b.is_subset(a));
        assert!(!a.is_subset(b));
        assert!(Hyp::EMPTY.is_subset(b));
        assert_eq!(a.iter().collect::<Vec<_>>(), vec![1, 5, 100]);
        assert_eq!(a.len(), 3);
        assert!(a.contains(100) && !a.contains(2));
    }
}
