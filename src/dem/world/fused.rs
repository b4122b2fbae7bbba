//! The fused pass (issue 10 items 1 and 2): the pair law and the gather, tile
//! by tile, so a tile's pair slots are summed while they are still in cache
//! instead of in a second sweep over every slot of the list.
//!
//! Why it is exact: the list is a half list with `i < j` in every pair, and
//! sphere `s` receives contributions only from its own row and from rows
//! `i < s`. The bodies are split into contiguous ranges, one task each; a
//! task evaluates its rows tile by tile and gathers each tile's bodies right
//! after the tile's rows, except the bodies at the head of its range that
//! rows of an earlier range still reach (`i` before the range, `j` in it).
//! Those heads are gathered once every range is done. The gather never
//! writes what the pair law reads (it writes body slots; the law reads
//! sphere arrays), so the order changes nothing: each sphere's sum runs in
//! pair order and each body's in sphere order whatever the partition, and
//! the result is bitwise that of the staged pass for any thread count
//! (tested).

use super::chunks::GRAIN;
use crate::dem::balance;
const TILE: usize = 4 * GRAIN;
use super::gather::{gather_bodies, GatherCtx};
use super::pairs::{pair_rows, PairCtx, PairStats};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// What one fused pass measured: pair and gather time summed over the
/// tasks (CPU time, not wall time), and the pair summary.
#[derive(Default)]
pub(super) struct FusedOut {
    pub(super) stats: PairStats,
    pub(super) pair_cpu: Duration,
    pub(super) gather_cpu: Duration,
}

/// Spheres per range at least: a range's head (the bodies an earlier range
/// reaches, about one layer of cells) must stay a small part of it.
const MIN_RANGE_SPHERES: usize = 2048;

/// The fused pass over every row and body. `rows` is the list's
/// `row_start`, `pair_j` its partners, `ss` the bodies' `sphere_start`;
/// `ranges` overrides the number of ranges.
pub(super) fn fused_pass<const D: bool, const R: bool, const J: bool>(
    pctx: &PairCtx<'_>,
    gctx: &GatherCtx<'_>,
    (rows, pair_j, ss): (&[u32], &[u32], &[u32]),
    ranges: Option<usize>,
) -> FusedOut {
    let nb = ss.len() - 1;
    let ns = ss[nb] as usize;
    // Two ranges per thread, so a thread that finishes early takes another.
    let nr = ranges.unwrap_or((2 * rayon::current_num_threads()).min(ns / MIN_RANGE_SPHERES).max(1));
    let bounds: Vec<usize> = (0..=nr).map(|r| ss.partition_point(|&s| (s as usize) < r * ns / nr).min(nb)).collect();
    // heads[r]: one past the last sphere that a row before range r reaches.
    let mut heads = vec![0usize; nr];
    let mut reach = 0usize;
    let mut r = 1;
    for i in 0..ns {
        while r < nr && i == ss[bounds[r]] as usize {
            heads[r] = reach;
            r += 1;
        }
        let (q0, q1) = (rows[i] as usize, rows[i + 1] as usize);
        if q1 > q0 {
            reach = reach.max(pair_j[q1 - 1] as usize + 1);
        }
    }
    while r < nr {
        heads[r] = reach;
        r += 1;
    }
    // The first body of each range that no earlier range reaches.
    let deferred_end: Vec<usize> = (0..nr)
        .map(|r| {
            let (b0, b1) = (bounds[r], bounds[r + 1]);
            b0 + ss[b0..b1].partition_point(|&s| (s as usize) < heads[r])
        })
        .collect();
    let span = balance::open("fused/rows", nr);
    let parts: Vec<FusedOut> = (0..nr)
        .into_par_iter()
        .map(|r| {
            balance::chunk(&span, r, || {
                let mut out = FusedOut::default();
                let mut sel = Vec::new();
                let (b0, b1, bd) = (bounds[r], bounds[r + 1], deferred_end[r]);
                let mut t = b0;
                while t < b1 {
                    let te = (t + TILE).min(b1);
                    let c0 = Instant::now();
                    // SAFETY: rows of bodies t..te belong to this task only.
                    let st = unsafe { pair_rows::<D, R, J>(pctx, ss[t] as usize, ss[te] as usize, &mut sel) };
                    out.stats = PairStats::merge(out.stats, st);
                    let c1 = Instant::now();
                    out.pair_cpu += c1 - c0;
                    if te > bd {
                        // SAFETY: these bodies belong to this task, and every row
                        // reaching them is done (module comment).
                        unsafe { gather_bodies(gctx, t.max(bd), te) };
                        out.gather_cpu += c1.elapsed();
                    }
                    t = te;
                }
                out
            })
        })
        .collect();
    balance::close(span);
    // The heads, now that every row is done.
    let span = balance::open("fused/heads", nr);
    let head_cpu: Vec<Duration> = (0..nr)
        .into_par_iter()
        .map(|r| {
            balance::chunk(&span, r, || {
                let c0 = Instant::now();
                let mut t = bounds[r];
                while t < deferred_end[r] {
                    let te = (t + GRAIN).min(deferred_end[r]);
                    // SAFETY: each head belongs to one task; all rows are done.
                    unsafe { gather_bodies(gctx, t, te) };
                    t = te;
                }
                c0.elapsed()
            })
        })
        .collect();
    balance::close(span);
    let mut out = FusedOut::default();
    for p in parts {
        out.stats = PairStats::merge(out.stats, p.stats);
        out.pair_cpu += p.pair_cpu;
        out.gather_cpu += p.gather_cpu;
    }
    out.gather_cpu += head_cpu.into_iter().sum::<Duration>();
    out
}
