//! Per-chunk timing of the parallel regions of a step, and what it predicts
//! for more cores than this machine has (issue 10 item 2).
//!
//! Every parallel region of the engine splits its work into fixed chunks
//! (cells' spheres, bodies, list rows) that write only their own slots, so
//! how well a step would spread over P cores depends on two things this
//! module measures on one core: how unequal the chunks of each region are,
//! and how much of the step runs outside any region (serial). [`record`]
//! turns the recording on for the whole process; each region then logs its
//! wall time and each chunk's, and [`take`] hands the log over. Off (the
//! default), a region costs one relaxed atomic load.
//!
//! [`makespan`] schedules a region's chunks on P workers, two ways:
//! [`Schedule::Shared`], each free worker taking the next chunk in order (a
//! shared queue: what the engine's hand-out of chunks, contiguous blocks
//! whose untaken chunks idle threads take, approaches), and
//! [`Schedule::Blocks`], P contiguous runs of equal chunk counts (threads that own fixed spatial tiles). Neither
//! model knows that the cores share the memory bus and the last-level
//! cache, so a prediction is an upper bound; comparing it with a measured
//! two-thread run shows how far it is from one.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

static ON: AtomicBool = AtomicBool::new(false);
static LOG: Mutex<Vec<Region>> = Mutex::new(Vec::new());

/// One parallel region as it ran: its name (`stage/part`), its wall time
/// and each chunk's time, in nanoseconds.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// `stage/part`, the stage as [`StageTimers`](crate::dem::StageTimers) names it.
    pub name: &'static str,
    /// Wall time from the region's start to the end of its last chunk.
    pub wall_ns: u64,
    /// Time of each chunk, in chunk order (0 for a chunk that never ran,
    /// as when a search stops at its first hit).
    pub chunks: Vec<u64>,
}

impl Region {
    /// Sum of the chunks' times: the region's work.
    pub fn work_ns(&self) -> u64 {
        self.chunks.iter().sum()
    }

    /// The stage part of the name (before the `/`).
    pub fn stage(&self) -> &'static str {
        self.name.split('/').next().unwrap_or(self.name)
    }
}

/// Turn the recording on (clearing any earlier log) or off (keeping the log
/// for [`take`]), for every world of the process: a benchmark's switch, not
/// a model setting. The results of a step are the same either way.
pub fn record(on: bool) {
    if on {
        LOG.lock().unwrap_or_else(|e| e.into_inner()).clear();
    }
    ON.store(on, Ordering::Relaxed);
}

/// The regions logged since the last [`record`] or [`take`], in the order
/// they ended; the log is left empty.
pub fn take() -> Vec<Region> {
    std::mem::take(&mut *LOG.lock().unwrap_or_else(|e| e.into_inner()))
}

/// An open region: its chunks' clocks.
pub(crate) struct Span {
    name: &'static str,
    t0: Instant,
    chunks: Vec<AtomicU64>,
}

/// Open region `name` of `n_chunks` chunks; `None` (at the cost of one
/// load) when recording is off.
#[inline]
pub(crate) fn open(name: &'static str, n_chunks: usize) -> Option<Span> {
    if !ON.load(Ordering::Relaxed) {
        return None;
    }
    Some(Span { name, t0: Instant::now(), chunks: (0..n_chunks).map(|_| AtomicU64::new(0)).collect() })
}

/// Run chunk `c` of an open region, timing it when the region records.
#[inline(always)]
pub(crate) fn chunk<R>(span: &Option<Span>, c: usize, f: impl FnOnce() -> R) -> R {
    match span {
        None => f(),
        Some(s) => {
            let t = Instant::now();
            let r = f();
            if let Some(slot) = s.chunks.get(c) {
                slot.fetch_add(t.elapsed().as_nanos() as u64, Ordering::Relaxed);
            }
            r
        }
    }
}

/// Close a region and log it.
pub(crate) fn close(span: Option<Span>) {
    if let Some(s) = span {
        let wall_ns = s.t0.elapsed().as_nanos() as u64;
        let chunks = s.chunks.into_iter().map(AtomicU64::into_inner).collect();
        LOG.lock().unwrap_or_else(|e| e.into_inner()).push(Region { name: s.name, wall_ns, chunks });
    }
}

/// How a region's chunks are dealt to the workers (module comment).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Schedule {
    /// Each worker that falls free takes the next chunk in order.
    Shared,
    /// Worker k gets the k-th of P contiguous runs of (nearly) equal chunk counts.
    Blocks,
}

/// The time `workers` workers need for chunks of times `chunks` dealt as
/// `schedule` says: the latest finishing worker's sum.
pub fn makespan(chunks: &[u64], workers: usize, schedule: Schedule) -> u64 {
    let p = workers.max(1);
    match schedule {
        Schedule::Blocks => {
            let n = chunks.len();
            (0..p).map(|k| chunks[k * n / p..(k + 1) * n / p].iter().sum::<u64>()).max().unwrap_or(0)
        }
        Schedule::Shared => {
            let mut free = vec![0u64; p];
            for &c in chunks {
                // The earliest free worker (the lowest index on a tie).
                let k = (0..p).min_by_key(|&k| (free[k], k)).unwrap_or(0);
                free[k] += c;
            }
            free.into_iter().max().unwrap_or(0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{makespan, Schedule};

    #[test]
    fn equal_chunks_take_the_ceiling_of_their_share() {
        // 10 chunks of 7 ns on 4 workers: 3 rounds for the shared queue; the
        // blocks 2, 3, 2, 3 chunks long.
        let c = [7u64; 10];
        assert_eq!(makespan(&c, 4, Schedule::Shared), 21);
        assert_eq!(makespan(&c, 4, Schedule::Blocks), 21);
        assert_eq!(makespan(&c, 1, Schedule::Shared), 70);
        assert_eq!(makespan(&c, 1, Schedule::Blocks), 70);
        // More workers than chunks: one chunk each.
        assert_eq!(makespan(&c, 16, Schedule::Shared), 7);
        assert_eq!(makespan(&c, 16, Schedule::Blocks), 7);
        assert_eq!(makespan(&[], 8, Schedule::Shared), 0);
    }

    #[test]
    fn a_shared_queue_evens_out_what_fixed_blocks_cannot() {
        // The work all at one end: blocks of 4 chunks give one worker 4 × 10;
        // the queue hands the small chunks to the others meanwhile.
        let c = [10u64, 10, 10, 10, 1, 1, 1, 1];
        assert_eq!(makespan(&c, 2, Schedule::Blocks), 40);
        // Queue: w0 10, w1 10, w0 20, w1 20, then the ones alternate: 22, 22.
        assert_eq!(makespan(&c, 2, Schedule::Shared), 22);
        // One chunk longer than all others together bounds either.
        let c = [100u64, 1, 1, 1];
        assert_eq!(makespan(&c, 4, Schedule::Shared), 100);
        assert_eq!(makespan(&c, 2, Schedule::Blocks), 101);
    }
}
