//! Fixed chunks of work and the writer that lets each chunk fill its own
//! slots: every parallel stage partitions its work this way, so results do
//! not depend on the thread count.

use crate::dem::neighbor::CHUNK;
use rayon::prelude::*;

/// Write access to distinct elements of a slice from several workers.
/// Invariant: every index is written by at most one chunk of a stage.
pub(super) struct Disjoint<T>(*mut T, usize);
unsafe impl<T: Send> Sync for Disjoint<T> {}
unsafe impl<T: Send> Send for Disjoint<T> {}
impl<T> Disjoint<T> {
    pub(super) fn new(v: &mut [T]) -> Self {
        Disjoint(v.as_mut_ptr(), v.len())
    }
    /// # Safety
    /// `i` in bounds and not accessed by any other worker during the stage.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub(super) unsafe fn at(&self, i: usize) -> &mut T {
        debug_assert!(i < self.1);
        &mut *self.0.add(i)
    }
}

/// Run `f(start, end)` over fixed chunks of `0..n`, in parallel when large.
pub(super) fn for_ranges(n: usize, f: impl Fn(usize, usize) + Sync + Send) {
    if n <= CHUNK {
        f(0, n);
    } else {
        (0..n.div_ceil(CHUNK)).into_par_iter().for_each(|c| f(c * CHUNK, ((c + 1) * CHUNK).min(n)));
    }
}

/// Like [`for_ranges`], collecting one result per chunk in chunk order.
pub(super) fn map_ranges<R: Send>(n: usize, f: impl Fn(usize, usize) -> R + Sync + Send) -> Vec<R> {
    if n <= CHUNK {
        vec![f(0, n)]
    } else {
        (0..n.div_ceil(CHUNK)).into_par_iter().map(|c| f(c * CHUNK, ((c + 1) * CHUNK).min(n))).collect()
    }
}
