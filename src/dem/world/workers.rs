//! The world's worker threads: a private rayon pool, and the way a caller
//! keeps it awake over many short parallel stages.

use std::sync::Arc;

/// A handle on a world's worker threads (see [`World::workers`](super::World::workers)).
#[derive(Clone)]
pub struct Workers(pub(super) Option<Arc<rayon::ThreadPool>>, pub(super) bool);

impl Workers {
    /// [`Workers::install`], with the pool's other threads kept awake for
    /// the whole of `f` (when the world has a private pool of 2 or more
    /// threads and [`World::set_hot_workers`](super::World::set_hot_workers) is on): each spins on
    /// `rayon::yield_now`, so the jobs of a parallel stage are taken at once
    /// instead of a futex wake per stage. A step opens several parallel
    /// stages, thousands of times per simulated second on a small scene,
    /// and a sleeping worker wakes in microseconds (issue 10 item 4). The
    /// cost: those threads keep their cores busy between stages (they yield
    /// them to any other runnable thread), which is why only a private pool
    /// (`WorldConfig::threads`) does it. Which thread
    /// runs which chunk does not change any result.
    pub fn install_hot<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
        let pool = match &self.0 {
            Some(pool) if self.1 && pool.current_num_threads() > 1 => pool,
            _ => return self.install(f),
        };
        if pool.current_thread_index().is_some() {
            // Already inside (a nested call): the outer call keeps them awake.
            return f();
        }
        let others = pool.current_num_threads() - 1;
        let done = AtomicBool::new(false);
        let started = AtomicUsize::new(0);
        /// Ends the spinning however `f` returns, a panic included.
        struct Done<'a>(&'a AtomicBool);
        impl Drop for Done<'_> {
            fn drop(&mut self) {
                self.0.store(true, Ordering::Release);
            }
        }
        pool.install(|| {
            rayon::scope(|s| {
                for _ in 0..others {
                    s.spawn(|_| {
                        started.fetch_add(1, Ordering::AcqRel);
                        while !done.load(Ordering::Acquire) {
                            if rayon::yield_now() != Some(rayon::Yield::Executed) {
                                // Awake, but giving the core to any other
                                // thread that wants it (more threads than
                                // cores: a sweep's workers, say).
                                std::thread::yield_now();
                            }
                        }
                    });
                }
                let _done = Done(&done);
                // This thread must not take a spinner itself (it would spin
                // on a flag only it can set): wait until the others hold them.
                while started.load(Ordering::Acquire) < others {
                    std::thread::yield_now();
                }
                f()
            })
        })
    }

    /// Run `f` on one of the workers (at once when already on one), so the
    /// parallel stages it starts need no cross-thread hand-off.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.0 {
            Some(pool) => pool.install(f),
            // Without a private pool, a worker of the global pool.
            None if rayon::current_thread_index().is_none() => rayon::scope(|_| f()),
            None => f(),
        }
    }
}
