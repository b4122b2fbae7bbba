//! The world's worker threads: a private rayon pool, and the way a caller
//! keeps it awake over many short parallel stages.

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// A handle on a world's worker threads (see [`World::workers`](super::World::workers)).
#[derive(Clone)]
pub struct Workers(pub(super) Option<Arc<rayon::ThreadPool>>, pub(super) bool);

impl Workers {
    /// [`Workers::install`], with the pool's other threads kept awake for
    /// the whole of `f` (when the world has a private pool of 2 or more
    /// threads and [`World::set_hot_workers`](super::World::set_hot_workers) is on): each spins,
    /// polling for the regions `f`'s stages open on them as a team and
    /// for rayon's jobs, so a parallel stage's work is taken at once instead
    /// of a futex wake per stage. A step opens several parallel
    /// stages, thousands of times per simulated second on a small scene,
    /// and a sleeping worker wakes in microseconds (issue 10 item 4). The
    /// cost: those threads keep their cores busy between stages (they yield
    /// them to any other runnable thread), which is why only a private pool
    /// (`WorldConfig::threads`) does it. Which thread
    /// runs which chunk does not change any result.
    pub fn install_hot<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        let pool = match &self.0 {
            Some(pool) if self.1 && pool.current_num_threads() > 1 => pool,
            _ => return self.install(f),
        };
        if pool.current_thread_index().is_some() {
            // Already inside (a nested call): the outer call keeps them awake.
            return f();
        }
        let team = Team::new(pool.current_num_threads() - 1);
        /// Ends the spinning however `f` returns, a panic included.
        struct Done<'a>(&'a Team);
        impl Drop for Done<'_> {
            fn drop(&mut self) {
                self.0.stop.store(true, Ordering::Release);
                TEAM.set(std::ptr::null());
            }
        }
        pool.install(|| {
            rayon::scope(|s| {
                for _ in 0..team.spinners {
                    s.spawn(|_| team.spin());
                }
                let _done = Done(&team);
                // This thread must not take a spinner itself (it would spin
                // on a flag only it can set): wait until the others hold them.
                while team.started.load(Ordering::Acquire) < team.spinners {
                    std::thread::yield_now();
                }
                TEAM.set(&team);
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

/// A parallel region's work, `work(t)` for participant t (0 is the thread
/// that opened the region).
pub(super) type TeamJob<'a> = &'a (dyn Fn(usize) + Sync);

thread_local! {
    // The team whose region this thread may open: set on the thread running
    // `install_hot`'s `f`, for the length of `f`, and null while one of its
    // regions runs (so a region opened inside another one takes rayon's way).
    static TEAM: Cell<*const Team> = const { Cell::new(std::ptr::null()) };
}

/// The spinning threads of [`Workers::install_hot`] as a team that runs a
/// region with a few atomic operations, instead of a rayon job per region.
///
/// Why: a step opens about five parallel regions, and on this 2-core VM
/// handing a region to a spinning rayon worker and joining it again cost
/// 2–3 µs (rayon's job deque, latch and wake-ups, each a line moved between
/// cores, and a `sched_yield` of about 1 µs in the spinner's loop), against
/// 0.5–1 µs for a generation counter that the spinners poll (measured with
/// a stand-alone loop, not in the repo: two halves of 10 µs of work,
/// 200,000 regions).
///
/// Joining is optional: a spinner joins a region only while it is open, and
/// the opener, once no chunk is left untaken, closes it and waits only for
/// those that joined. So a spinner busy elsewhere (running a rayon job, or
/// descheduled) never holds a region up, and its block of chunks is taken
/// by the others ([`super::chunks::map_chunks`]).
pub(super) struct Team {
    /// Threads that spin (participants 1..=spinners).
    spinners: usize,
    started: AtomicUsize,
    stop: AtomicBool,
    gen: Padded,
    /// [`OPEN`] while the current region takes participants, plus the
    /// number of spinners inside it.
    state: Padded,
    /// The current region's job, as a pointer to a [`TeamJob`] on the
    /// opener's stack (valid until the region is closed and empty).
    job: AtomicPtr<()>,
    panic: Mutex<Option<Box<dyn std::any::Any + Send>>>,
}

const OPEN: usize = 1 << (usize::BITS - 1);

/// A counter on a cache line of its own.
#[repr(align(128))]
struct Padded(AtomicUsize);

impl Team {
    fn new(spinners: usize) -> Self {
        Team {
            spinners,
            started: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            gen: Padded(AtomicUsize::new(0)),
            state: Padded(AtomicUsize::new(0)),
            job: AtomicPtr::new(std::ptr::null_mut()),
            panic: Mutex::new(None),
        }
    }

    /// A spinner's loop: join each new region while it is open, serve
    /// rayon's jobs (the stages that are still rayon iterators) meanwhile,
    /// and give the core to any other runnable thread now and then (more
    /// threads than cores: a sweep's workers, say).
    fn spin(&self) {
        let me = 1 + self.started.fetch_add(1, Ordering::AcqRel);
        let mut seen = 0;
        let mut idle = 0u32;
        while !self.stop.load(Ordering::Acquire) {
            let g = self.gen.0.load(Ordering::Acquire);
            if g != seen {
                seen = g;
                idle = 0;
                if self.join() {
                    // SAFETY: the opener stored the job before opening the
                    // region and keeps it alive until the region is closed
                    // and every spinner inside has left.
                    let job = unsafe { *(self.job.load(Ordering::Acquire) as *const TeamJob<'_>) };
                    if let Err(p) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(me))) {
                        *self.panic.lock().unwrap_or_else(|e| e.into_inner()) = Some(p);
                    }
                    self.state.0.fetch_sub(1, Ordering::AcqRel);
                }
                continue;
            }
            idle = idle.wrapping_add(1);
            if idle.is_multiple_of(16) && rayon::yield_now() == Some(rayon::Yield::Executed) {
                idle = 0;
            } else {
                pause(idle);
            }
        }
    }

    /// Enter the current region if it is still open.
    fn join(&self) -> bool {
        let mut w = self.state.0.load(Ordering::Acquire);
        while w & OPEN != 0 {
            match self.state.0.compare_exchange_weak(w, w + 1, Ordering::AcqRel, Ordering::Acquire) {
                Ok(_) => return true,
                Err(x) => w = x,
            }
        }
        false
    }

    /// The team of the thread asking, if it may open a region on one, and
    /// its participant count.
    pub(super) fn current() -> Option<(&'static Team, usize)> {
        let t = TEAM.get();
        // SAFETY: a non-null pointer is set only for the length of
        // `install_hot`'s `f`, on its thread, and the team outlives `f`.
        (!t.is_null()).then(|| unsafe { (&*t, (*t).spinners + 1) })
    }

    /// Run `job(0)` on this thread and `job(t)` on each spinner t that joins
    /// while this thread runs its own; return when all who joined have
    /// finished. `job` must leave nothing undone when its participant 0
    /// returns (the others are optional). A panic in any participant is
    /// raised here after all have finished.
    pub(super) fn run(&self, job: TeamJob<'_>) {
        self.job.store(&job as *const TeamJob<'_> as *mut (), Ordering::Release);
        TEAM.set(std::ptr::null());
        self.state.0.store(OPEN, Ordering::Release);
        self.gen.0.fetch_add(1, Ordering::AcqRel);
        let mine = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(0)));
        self.state.0.fetch_and(!OPEN, Ordering::AcqRel);
        let mut spins = 0u32;
        while self.state.0.load(Ordering::Acquire) != 0 {
            spins = spins.wrapping_add(1);
            pause(spins);
        }
        TEAM.set(self);
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
        }
        if let Some(p) = self.panic.lock().unwrap_or_else(|e| e.into_inner()).take() {
            std::panic::resume_unwind(p);
        }
    }
}

/// One poll's pause in a spinning wait (`polls` so far): a spin-loop hint,
/// and every 512th poll the core handed to any other runnable thread (more
/// threads than cores: a sweep's workers, say).
#[inline]
fn pause(polls: u32) {
    if polls.is_multiple_of(512) {
        std::thread::yield_now();
    } else {
        std::hint::spin_loop();
    }
}
