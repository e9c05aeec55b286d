//! A growable array in fixed-size pages, for the map's Gaussians.
//!
//! A `Vec` doubles when it fills: at 500 k Gaussians that is a 50 MB copy into freshly faulted
//! memory in the middle of a frame (measured: a sixth of the frame's time in the benchmark, whose
//! map is a fresh clone and so always full). Pages never move: growing allocates one more page,
//! and a clone keeps each page's full capacity so the next push does not reallocate either.

use std::ops::{Index, IndexMut};

/// Elements per page.
const PAGE: usize = 1 << 15;

/// The paged array.
#[derive(Debug, Default)]
pub struct Paged<T> {
    pages: Vec<Vec<T>>,
    len: usize,
}

impl<T: Clone> Clone for Paged<T> {
    fn clone(&self) -> Self {
        let pages = self
            .pages
            .iter()
            .map(|p| {
                let mut q = Vec::with_capacity(PAGE);
                q.extend_from_slice(p);
                q
            })
            .collect();
        Paged {
            pages,
            len: self.len,
        }
    }
}

impl<T> Paged<T> {
    /// An empty array.
    pub fn new() -> Self {
        Paged {
            pages: Vec::new(),
            len: 0,
        }
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether it is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Appends an element.
    pub fn push(&mut self, v: T) {
        if self.len % PAGE == 0 {
            self.pages.push(Vec::with_capacity(PAGE));
        }
        self.pages
            .last_mut()
            .expect("a page was just ensured")
            .push(v);
        self.len += 1;
    }

    /// The element at `i`, if any.
    pub fn get(&self, i: usize) -> Option<&T> {
        self.pages.get(i / PAGE).and_then(|p| p.get(i % PAGE))
    }

    /// The element at `i`, mutably, if any.
    pub fn get_mut(&mut self, i: usize) -> Option<&mut T> {
        self.pages
            .get_mut(i / PAGE)
            .and_then(|p| p.get_mut(i % PAGE))
    }

    /// The elements in order.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &T> + Clone {
        self.pages.iter().flat_map(|p| p.iter())
    }

    /// The elements in order, mutably.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = &mut T> {
        self.pages.iter_mut().flat_map(|p| p.iter_mut())
    }

    /// The elements `from..to` with their indices, in order.
    pub fn range(&self, from: usize, to: usize) -> impl Iterator<Item = (usize, &T)> {
        let to = to.min(self.len);
        (from / PAGE..to.div_ceil(PAGE)).flat_map(move |pi| {
            let base = pi * PAGE;
            let (a, b) = (from.max(base) - base, to.min(base + PAGE) - base);
            self.pages[pi][a..b]
                .iter()
                .enumerate()
                .map(move |(k, v)| (base + a + k, v))
        })
    }
}

impl<T> Index<usize> for Paged<T> {
    type Output = T;
    fn index(&self, i: usize) -> &T {
        &self.pages[i / PAGE][i % PAGE]
    }
}

impl<T> IndexMut<usize> for Paged<T> {
    fn index_mut(&mut self, i: usize) -> &mut T {
        &mut self.pages[i / PAGE][i % PAGE]
    }
}

impl<'a, T> IntoIterator for &'a Paged<T> {
    type Item = &'a T;
    type IntoIter = Box<dyn Iterator<Item = &'a T> + 'a>;
    fn into_iter(self) -> Self::IntoIter {
        Box::new(self.iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn behaves_as_a_vec_across_pages() {
        let mut p = Paged::new();
        let mut v = Vec::new();
        for i in 0..(PAGE * 2 + 17) {
            p.push(i);
            v.push(i);
        }
        assert_eq!(p.len(), v.len());
        assert!(p.iter().copied().eq(v.iter().copied()));
        for (from, to) in [(0, 5), (PAGE - 3, PAGE + 4), (10, PAGE * 2 + 17), (7, 7)] {
            let got: Vec<(usize, usize)> = p.range(from, to).map(|(i, &x)| (i, x)).collect();
            let want: Vec<(usize, usize)> = (from..to).map(|i| (i, v[i])).collect();
            assert_eq!(got, want, "{from}..{to}");
        }
        p[PAGE + 1] = 0;
        assert_eq!(p.get(PAGE + 1), Some(&0));
        assert_eq!(p.get(PAGE * 3), None);
        let q = p.clone();
        assert!(q.iter().eq(p.iter()));
        for x in p.iter_mut() {
            *x += 1;
        }
        assert_eq!(p[0], 1);
    }
}
