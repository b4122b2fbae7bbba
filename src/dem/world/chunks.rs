//! Fixed chunks of work and the writer that lets each chunk fill its own
//! slots: every parallel stage partitions its work this way, so results do
//! not depend on the thread count.

use crate::dem::balance;
use rayon::prelude::*;

/// Whether this CPU can run the kernels compiled a second time for AVX2 (the
/// integration stage's first half and the pair stage's batched law).
pub(super) fn wide_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// A hint to bring `p`'s line into the cache; never faults, changes no result.
#[inline(always)]
pub(super) fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch of any address is a hint that cannot fault.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p as *const i8)
    };
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// Write access to distinct elements of a slice from several workers.
/// Invariant: every index is written by at most one chunk of a stage.
pub(super) struct Disjoint<T>(*mut T, usize);
unsafe impl<T: Send> Sync for Disjoint<T> {}
unsafe impl<T: Send> Send for Disjoint<T> {}
impl<T> Clone for Disjoint<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Disjoint<T> {}
impl<T> Disjoint<T> {
    /// The borrow of `v` ends here: the caller keeps `v` alive and unmoved
    /// while the writer is used (a stage's buffers, for one stage).
    pub(super) fn new(v: &mut [T]) -> Self {
        Disjoint(v.as_mut_ptr(), v.len())
    }
    /// The first element's address, for prefetch hints (never dereferenced).
    #[inline(always)]
    pub(super) fn ptr(&self) -> *const T {
        self.0
    }
    /// Read elements `a..b`.
    /// # Safety
    /// In bounds, and no worker writes them while the slice lives.
    #[inline(always)]
    pub(super) unsafe fn slice(&self, a: usize, b: usize) -> &[T] {
        debug_assert!(a <= b && b <= self.1);
        std::slice::from_raw_parts(self.0.add(a), b - a)
    }
    /// Read element `i`.
    /// # Safety
    /// As [`Disjoint::slice`].
    #[inline(always)]
    pub(super) unsafe fn get(&self, i: usize) -> &T {
        debug_assert!(i < self.1);
        &*self.0.add(i)
    }
    /// # Safety
    /// `i` in bounds and not accessed by any other worker during the stage.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub(super) unsafe fn at(&self, i: usize) -> &mut T {
        debug_assert!(i < self.1);
        &mut *self.0.add(i)
    }
    /// Elements `a..b`, to write.
    /// # Safety
    /// In bounds, and no other worker accesses them during the stage.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub(super) unsafe fn range(&self, a: usize, b: usize) -> &mut [T] {
        debug_assert!(a <= b && b <= self.1);
        std::slice::from_raw_parts_mut(self.0.add(a), b - a)
    }
}

/// Items per work item of the stages whose items are independent (each body
/// or sphere reads shared inputs and writes only its own slots, with no sum
/// across items): their results do not depend on the partition at all, so
/// it can be finer than the neighbour list's [`crate::dem::neighbor::CHUNK`]. On a small bed
/// that left three work
/// items for two threads (issue 10 item 4).
pub(super) const GRAIN: usize = 128;

/// At most this many chunks in one of rayon's leaves (the runs it hands a
/// thread without splitting further unless another thread steals). Why:
/// rayon splits a range only about as often as there are threads until a
/// thread runs dry, so on a bed whose active soil lies in one stretch of
/// the arrays (the zone around the wheel, in cell order) one thread was
/// handed a quarter of the chunks holding most of the work and ran it
/// alone while the other waited: on the paper's scene two threads ran the
/// pair stage 1.5× faster than one. Results do not depend on how chunks are
/// handed out.
pub(super) const LEAF: usize = 8;

/// Run `f(start, end)` over fixed chunks of `grain` items of `0..n`, in
/// parallel when there are several; `name` labels the region for
/// [`crate::dem::balance`].
pub(super) fn for_grains(name: &'static str, n: usize, grain: usize, f: impl Fn(usize, usize) + Sync + Send) {
    // A vector of `()` holds nothing and allocates nothing.
    map_grains(name, n, grain, f);
}

/// Like [`for_grains`], collecting one result per chunk in chunk order.
pub(super) fn map_grains<R: Send>(
    name: &'static str,
    n: usize,
    grain: usize,
    f: impl Fn(usize, usize) -> R + Sync + Send,
) -> Vec<R> {
    let span = balance::open(name, n.div_ceil(grain).max(1));
    let out = if n <= grain {
        vec![balance::chunk(&span, 0, || f(0, n))]
    } else {
        (0..n.div_ceil(grain))
            .into_par_iter()
            .with_max_len(LEAF)
            .map(|c| balance::chunk(&span, c, || f(c * grain, ((c + 1) * grain).min(n))))
            .collect()
    };
    balance::close(span);
    out
}
