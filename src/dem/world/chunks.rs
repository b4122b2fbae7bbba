//! Fixed chunks of work and the writer that lets each chunk fill its own
//! slots: every parallel stage partitions its work this way, so results do
//! not depend on the thread count.

use super::workers::Team;
use crate::dem::balance;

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
    map_chunks(name, n.div_ceil(grain).max(1), |c| f(c * grain, ((c + 1) * grain).min(n)))
}

/// `f(c)` for every chunk `c` of `0..count`, in parallel on the current
/// pool, collected in chunk order; `name` labels the region for
/// [`crate::dem::balance`].
///
/// How the chunks are handed out: each of the T threads taking part owns a
/// contiguous block of `count / T` chunks and works through it from the
/// front; a thread whose block is done takes the back half of another
/// thread's untaken chunks as its new block (one chunk when one is left).
/// Why not rayon's splitting: rayon hands a thread a run of chunks and
/// splits it only when another thread steals, and a parallel iterator is a
/// tree of joins, so at the end of a region one thread often ran the last
/// run alone (on the FMU's default scene, five regions a step, two threads
/// ran 1.68× faster than one where a shared queue of the same chunks
/// predicts 1.86×). Here no thread waits while a chunk is left untaken, and
/// each thread's chunks come in ascending runs (its partners' slots,
/// written by the pair stage, mostly lie in its own run). Which thread runs
/// which chunk changes no result: chunk c's result is `f(c)` and the
/// results are kept in chunk order.
///
/// Who takes part: inside [`Workers::install_hot`](super::Workers::install_hot),
/// the hot pool's team (this thread and the spinners that join, see
/// [`Team`]); elsewhere, rayon's threads of the current pool, one task each.
pub(super) fn map_chunks<R: Send>(name: &'static str, count: usize, f: impl Fn(usize) -> R + Sync + Send) -> Vec<R> {
    use std::mem::MaybeUninit;
    use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
    let span = balance::open(name, count);
    let team = Team::current();
    let threads = team.map_or_else(|| rayon::current_num_threads().min(count), |t| t.1);
    if threads <= 1 || count <= 1 {
        let out = (0..count).map(|c| balance::chunk(&span, c, || f(c))).collect();
        balance::close(span);
        return out;
    }
    // Block t is chunks lo(t)..lo(t + 1); its cursor holds the untaken
    // chunks front..back, packed as front << 32 | back.
    let lo = |t: usize| t * count / threads;
    let cursors: Vec<Cursor> = (0..threads).map(|t| Cursor(AtomicU64::new(pack(lo(t), lo(t + 1))))).collect();
    let mut out: Vec<MaybeUninit<R>> = Vec::with_capacity(count);
    // SAFETY: MaybeUninit needs no initialisation.
    unsafe { out.set_len(count) };
    let slots = Disjoint::new(&mut out);
    let run = |c: usize| {
        let r = balance::chunk(&span, c, || f(c));
        // SAFETY: a cursor hands each chunk out once, so slot c is written
        // by this thread alone.
        unsafe { slots.at(c).write(r) };
    };
    let work = |t: usize| loop {
        while let Some(c) = cursors[t].take_front() {
            run(c);
        }
        // Own block done: take the back half of another thread's untaken
        // chunks as this thread's block, and go on with it.
        let stolen = (1..threads).map(|k| (t + k) % threads).find_map(|v| cursors[v].steal_half());
        match stolen {
            Some((a, b)) => cursors[t].0.store(pack(a, b), Relaxed),
            None => break,
        }
    };
    match team {
        Some((team, _)) => team.run(&work),
        None => rayon::scope(|s| {
            for t in 1..threads {
                let work = &work;
                s.spawn(move |_| work(t));
            }
            work(0);
        }),
    }
    balance::close(span);
    // SAFETY: the region has ended (the scope, or the team's run: every
    // participant is done) and the cursors handed out every chunk exactly
    // once, so all `count` slots were written. (Had `f` panicked, the region
    // would have raised it before this, leaking the written results.)
    let mut out = std::mem::ManuallyDrop::new(out);
    unsafe { Vec::from_raw_parts(out.as_mut_ptr() as *mut R, count, out.capacity()) }
}

/// A block's untaken chunks `a..b` as a cursor's word.
fn pack(a: usize, b: usize) -> u64 {
    debug_assert!(a <= b && b < 1 << 32);
    ((a as u64) << 32) | b as u64
}

/// A thread's untaken chunks, `front << 32 | back`, on a cache line of its
/// own. The owner takes them from the front; a thread out of work takes the
/// back half at once, as a block of its own (so each thread runs contiguous
/// chunks in ascending order, as the prefetchers and the partners' slots
/// like, and the owners' bumps through a region move no shared line between
/// cores). Only the owner writes its cursor while it is empty.
#[repr(align(128))]
struct Cursor(std::sync::atomic::AtomicU64);

impl Cursor {
    /// The next chunk from the front, if any is left.
    #[inline]
    fn take_front(&self) -> Option<usize> {
        self.update(|a, b| (a + 1, b, a..a + 1)).map(|r| r.start)
    }

    /// The back half of the untaken chunks (the larger half, so a single
    /// chunk left is taken), if any is left.
    #[inline]
    fn steal_half(&self) -> Option<(usize, usize)> {
        self.update(|a, b| {
            let mid = b - (b - a).div_ceil(2);
            (a, mid, mid..b)
        })
        .map(|r| (r.start, r.end))
    }

    /// Apply `f(front, back) -> (front', back', taken)` atomically while
    /// some chunk is left.
    #[inline]
    fn update(
        &self,
        f: impl Fn(usize, usize) -> (usize, usize, std::ops::Range<usize>),
    ) -> Option<std::ops::Range<usize>> {
        use std::sync::atomic::Ordering::Relaxed;
        let mut cur = self.0.load(Relaxed);
        loop {
            let (a, b) = ((cur >> 32) as usize, (cur & 0xffff_ffff) as usize);
            if a >= b {
                return None;
            }
            let (na, nb, taken) = f(a, b);
            match self.0.compare_exchange_weak(cur, pack(na, nb), Relaxed, Relaxed) {
                Ok(_) => return Some(taken),
                Err(x) => cur = x,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::map_chunks;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// The same on a hot pool's team ([`super::super::workers::Team`]), which
    /// runs every region of `install_hot`: also a region opened inside a
    /// chunk (it takes rayon's way), and a chunk that panics (the panic
    /// reaches the caller and the team runs the next region).
    #[test]
    fn a_hot_pools_team_runs_every_chunk_once_and_survives_a_panic() {
        use super::super::workers::Workers;
        for threads in [2, 3, 5] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let w = Workers(Some(std::sync::Arc::new(pool)), true);
            w.install_hot(|| {
                for count in [1, 2, 3, 7, 64, 301] {
                    for _ in 0..20 {
                        let runs: Vec<AtomicUsize> = (0..count).map(|_| AtomicUsize::new(0)).collect();
                        let out = map_chunks("test", count, |c| {
                            runs[c].fetch_add(1, Ordering::Relaxed);
                            let inner = map_chunks("inner", c % 4, |k| k);
                            vec![c; inner.len()]
                        });
                        let want: Vec<Vec<usize>> = (0..count).map(|c| vec![c; c % 4]).collect();
                        assert_eq!(out, want, "{threads} threads, {count} chunks");
                        assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 1));
                    }
                }
                let hit = std::panic::catch_unwind(|| {
                    map_chunks("test", 40, |c| {
                        if c == 29 {
                            panic!("chunk 29");
                        }
                    })
                });
                assert!(hit.is_err(), "the chunk's panic reaches the caller");
                assert_eq!(map_chunks("test", 40, |c| c * 2), (0..40).map(|c| c * 2).collect::<Vec<_>>());
            });
        }
    }

    /// Every chunk runs exactly once and its result lands in its own place,
    /// whatever the thread count and however uneven the chunks (slow chunks
    /// at a block's front make the other threads take its back).
    #[test]
    fn every_chunk_runs_once_and_results_keep_chunk_order() {
        for threads in [1, 2, 3, 5] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            for count in [1, 2, 3, 7, 64, 301] {
                let runs: Vec<AtomicUsize> = (0..count).map(|_| AtomicUsize::new(0)).collect();
                let out = pool.install(|| {
                    map_chunks("test", count, |c| {
                        runs[c].fetch_add(1, Ordering::Relaxed);
                        if c % 16 == 0 {
                            std::thread::sleep(std::time::Duration::from_millis(2));
                        }
                        vec![c; c % 3]
                    })
                });
                let want: Vec<Vec<usize>> = (0..count).map(|c| vec![c; c % 3]).collect();
                assert_eq!(out, want, "{threads} threads, {count} chunks");
                assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 1), "{threads} threads, {count} chunks");
            }
        }
    }
}
