//! Products of object priors by table lookup, for the search's bounds.
//!
//! The bounds of `search.rs` ask, in their innermost loops, for the probability that every
//! object of a set is passable: a product of priors. Multiplied bit by bit that was a third of
//! the search's time; here it is one lookup per byte of the object mask (3 for 24 objects).

/// Per byte of the object mask, the product of the priors of every subset of its 8 objects
/// (2 KiB a byte of objects).
pub(crate) struct Products {
    bytes: Box<[[f64; 256]]>,
}

impl Products {
    /// The tables of `priors`.
    pub(crate) fn new(priors: &[f64]) -> Products {
        let groups = priors.len().div_ceil(8);
        let mut bytes = vec![[1.0f64; 256]; groups].into_boxed_slice();
        for (g, table) in bytes.iter_mut().enumerate() {
            for b in 1..256usize {
                let low = b.trailing_zeros() as usize;
                let p = priors.get(8 * g + low).copied().unwrap_or(1.0);
                table[b] = table[b & (b - 1)] * p;
            }
        }
        Products { bytes }
    }

    /// Π p_o over the objects of `m` (objects past the priors count as certain).
    #[inline]
    pub(crate) fn of(&self, m: u64) -> f64 {
        let mut v = 1.0;
        for (g, table) in self.bytes.iter().enumerate() {
            let b = (m >> (8 * g)) as u8;
            if b != 0 {
                v *= table[b as usize];
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_match_the_bit_by_bit_product() {
        let mut rng = crate::random::SplitMix64::new(11);
        for n in [1usize, 7, 8, 9, 16, 24, 63] {
            let priors: Vec<f64> = (0..n).map(|_| rng.unit()).collect();
            let products = Products::new(&priors);
            let all = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
            for _ in 0..200 {
                let m = rng.next_u64() & all;
                let (got, want) = (
                    products.of(m),
                    (0..n)
                        .filter(|o| m >> o & 1 == 1)
                        .map(|o| priors[o])
                        .product::<f64>(),
                );
                assert!(
                    (got - want).abs() <= 1e-12 * want.max(1e-300),
                    "{m:b}: {got} vs {want}"
                );
            }
            assert_eq!(products.of(0), 1.0);
        }
    }
}
