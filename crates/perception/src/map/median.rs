//! The in-mask median filter eight pixels at a time: each pixel's window is gathered into one
//! lane of a block of short vectors (a neighbour outside the centre's mask, or without a valid
//! depth, becomes +∞) and the block is sorted by a fixed sorting network, whose compare-and-swap
//! steps are element-wise minima and maxima that the compiler turns into vector instructions on
//! the baseline target. The median of a lane is then the element at half its valid count.
//!
//! Why: the sliding window before it spent most of its time in data-dependent branches (which
//! pixels leave and enter, where each merges in), about a fifth of a noisy frame's fusion. A
//! network has no branch on the data, and the same comparisons serve eight pixels.
//!
//! The result is exactly the simple filter's: a valid depth is positive and finite, so the
//! minimum and maximum of two are one of them, and the sorted lane holds the window's valid
//! depths in order, then +∞.

/// Pixels per block: eight `f32` lanes are two baseline SSE registers, enough independent work
/// per compare-and-swap to hide its latency.
pub(super) const LANES: usize = 8;

/// The most window values a network is built for (a radius up to 3); wider windows keep the
/// sliding filter.
const MAX_SLOTS: usize = 64;

type Block = [f32; LANES];

/// A positive, finite depth (NaN fails both comparisons).
#[inline]
fn valid(z: f32) -> bool {
    z > 0.0 && z < f32::INFINITY
}

/// Batcher's odd–even merge sort for the next power of two at or above `n`, with every
/// comparator that touches an index at or past `n` dropped: those inputs are +∞ and stay put, so
/// the pruned network sorts `n` values.
fn network(n: usize) -> Vec<(u8, u8)> {
    let size = n.next_power_of_two();
    let mut net = Vec::new();
    let mut p = 1;
    while p < size {
        let mut k = p;
        while k >= 1 {
            let mut j = k % p;
            while j + k < size {
                for i in 0..k.min(size - j - k) {
                    let (a, b) = (i + j, i + j + k);
                    if a / (2 * p) == b / (2 * p) && b < n {
                        net.push((a as u8, b as u8));
                    }
                }
                j += 2 * k;
            }
            k /= 2;
        }
        p *= 2;
    }
    net
}

/// A median filter of one radius over blocks of [`LANES`] pixels in a row.
pub(super) struct Median {
    r: usize,
    net: Vec<(u8, u8)>,
    /// The block's slots (the first `slots` used); a fixed length lets the compiler drop the
    /// bounds checks on the network's indices.
    block: Box<[Block; MAX_SLOTS]>,
}

/// What a block reads: the depth and each pixel's mask owner (`u16::MAX`: none), row-major.
pub(super) struct Image<'a> {
    pub depth: &'a [f32],
    pub owner: &'a [u16],
    pub w: usize,
    pub h: usize,
}

impl Median {
    /// The filter of radius `r`, or `None` when its window is too wide for a network.
    pub fn new(r: usize) -> Option<Median> {
        let slots = (2 * r + 1) * (2 * r + 1);
        (slots <= MAX_SLOTS).then(|| Median {
            r,
            net: network(slots),
            block: Box::new([[f32::INFINITY; LANES]; MAX_SLOTS]),
        })
    }

    /// Whether a block at column `x0` lies inside the image with its whole window's columns.
    pub fn fits(&self, x0: usize, w: usize) -> bool {
        x0 >= self.r && x0 + LANES + self.r <= w
    }

    /// The medians of pixels `x0 .. x0 + LANES` of row `y` (each within its own mask), written
    /// into `out` where the pixel is in a mask and holds a valid depth; other lanes are left.
    /// The block must [`fits`](Median::fits).
    pub fn block(&mut self, img: &Image, y: usize, x0: usize, out: &mut [f32]) {
        let (r, w) = (self.r, img.w);
        let centre = y * w + x0;
        let own: [u16; LANES] = std::array::from_fn(|l| img.owner[centre + l]);
        let active: [bool; LANES] =
            std::array::from_fn(|l| own[l] != u16::MAX && valid(img.depth[centre + l]));
        if !active.iter().any(|&a| a) {
            return;
        }
        let mut count = [0u32; LANES];
        let side = 2 * r + 1;
        for dy in 0..side {
            let ny = (y + dy).wrapping_sub(r);
            for dx in 0..side {
                let lane = &mut self.block[dy * side + dx];
                if ny >= img.h {
                    *lane = [f32::INFINITY; LANES];
                    continue;
                }
                let base = ny * w + x0 + dx - r;
                let d: &[f32; LANES] = img.depth[base..base + LANES].try_into().expect("a block");
                let o: &[u16; LANES] = img.owner[base..base + LANES].try_into().expect("a block");
                for l in 0..LANES {
                    let ok = (o[l] == own[l]) & (d[l] > 0.0) & (d[l] < f32::INFINITY);
                    lane[l] = if ok { d[l] } else { f32::INFINITY };
                    count[l] += ok as u32;
                }
            }
        }
        self.sort();
        for l in 0..LANES {
            if active[l] {
                out[l] = self.block[count[l] as usize / 2][l];
            }
        }
    }

    /// Sorts every lane of the block through the network.
    fn sort(&mut self) {
        let block = &mut *self.block;
        for &(a, b) in &self.net {
            let (a, b) = (a as usize % MAX_SLOTS, b as usize % MAX_SLOTS);
            let (lo, hi) = (block[a], block[b]);
            let mut min = lo;
            let mut max = hi;
            for l in 0..LANES {
                // `x < y ? x : y`, the form that maps onto one vector minimum.
                min[l] = if hi[l] < lo[l] { hi[l] } else { lo[l] };
                max[l] = if hi[l] < lo[l] { lo[l] } else { hi[l] };
            }
            block[a] = min;
            block[b] = max;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pruned network sorts every 0/1 input of its size (the 0–1 principle), checked
    /// exhaustively up to 16 values and on a seeded sample above.
    #[test]
    fn the_pruned_networks_sort() {
        use coplan_core::random::SplitMix64;
        let mut rng = SplitMix64::new(3);
        for n in 1..=MAX_SLOTS {
            let net = network(n);
            let cases: Vec<u64> = if n <= 16 {
                (0..1u64 << n).collect()
            } else {
                (0..20_000).map(|_| rng.next_u64()).collect()
            };
            for bits in cases {
                let mut v: Vec<u8> = (0..n).map(|i| (bits >> i & 1) as u8).collect();
                for &(a, b) in &net {
                    if v[a as usize] > v[b as usize] {
                        v.swap(a as usize, b as usize);
                    }
                }
                assert!(
                    v.windows(2).all(|p| p[0] <= p[1]),
                    "n = {n}, input {bits:b}"
                );
            }
        }
    }
}
