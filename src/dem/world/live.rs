//! Which fixed chunks of the bed's arrays hold work this step, so that the
//! per-step stages hand out only those (issue 10 item 3: frozen soil that no
//! active particle touches should cost nothing).
//!
//! Why: the pair stage's rows, the integration and the gather ran over every
//! chunk of the bed and skipped frozen items one at a time. On the paper's
//! bed with the zone knobs some 85 % of the bodies are frozen, and those
//! passes read a flag per body and a position and row bounds per sphere of
//! soil that nothing moves. A chunk is kept exactly when its pass could do
//! anything: the integration and the gather act on active bodies only, and a
//! row of the pair stage on an active sphere (it zeroes the sphere's sums) or
//! on a listed pair (a frozen sphere's pair with an active partner acts on
//! the partner). The chunks themselves are the same fixed chunks as before,
//! so every result is bitwise the same with or without this
//! ([`World::set_live_chunks`]).

use super::chunks::{map_chunks, map_grains, GRAIN};
use super::World;

/// The live chunks of [`GRAIN`] items, each list ascending; `None` where
/// every chunk is live (then the stages run over all of them as before).
#[derive(Debug, Default)]
pub(super) struct LiveChunks {
    /// Body chunks with an active body (integration, gather).
    pub(super) bodies: Option<Vec<u32>>,
    /// Sphere chunks with an active sphere or a listed pair (pair rows).
    pub(super) rows: Option<Vec<u32>>,
    /// What the lists were made for: bodies, spheres, list builds.
    stamp: Option<(usize, usize, u64)>,
}

/// What [`World::live_chunk_counts`] reports: (handed out, of) chunks.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LiveCounts {
    /// Body chunks (integration, gather).
    pub bodies: (usize, usize),
    /// Sphere chunks of the pair stage's rows.
    pub rows: (usize, usize),
    /// Row chunks handed out only for their listed pairs (no active sphere).
    pub frozen_rows_with_pairs: usize,
}

impl LiveChunks {
    /// Forget the lists: activity may have changed (a body frozen or woken,
    /// a state restored).
    pub(super) fn invalidate(&mut self) {
        self.stamp = None;
    }
}

/// Chunks `c` of `0..count` for which `live(c)`, or `None` if all are.
fn live_list(count: usize, live: impl Fn(usize) -> bool) -> Option<Vec<u32>> {
    let v: Vec<u32> = (0..count).filter(|&c| live(c)).map(|c| c as u32).collect();
    (v.len() < count).then_some(v)
}

/// `f(start, end)` over the chunks of `grain` items of `0..n` listed in
/// `live` (all of them for `None`), collected in chunk order.
pub(super) fn map_live<R: Send>(
    name: &'static str,
    live: Option<&[u32]>,
    n: usize,
    f: impl Fn(usize, usize) -> R + Sync + Send,
) -> Vec<R> {
    match live {
        None => map_grains(name, n, GRAIN, f),
        Some(l) => map_chunks(name, l.len(), |k| {
            let c = l[k] as usize;
            f(c * GRAIN, ((c + 1) * GRAIN).min(n))
        }),
    }
}

impl World {
    /// Hand out only the chunks that hold work (the default), or every chunk
    /// of the bed as before. The state is bitwise the same either way; for
    /// tests and measurement.
    #[doc(hidden)]
    pub fn set_live_chunks(&mut self, on: bool) {
        self.live_on = on;
        self.live.invalidate();
    }

    /// How many chunks the stages hand out now, for tests (that frozen soil
    /// is in fact skipped, and that a row chunk of frozen spheres with pairs
    /// to active ones is not).
    #[doc(hidden)]
    pub fn live_chunk_counts(&mut self) -> LiveCounts {
        self.refresh_live();
        let p = &self.st.particles;
        let (nb, ns) = (p.n_bodies().div_ceil(GRAIN), p.n_spheres().div_ceil(GRAIN));
        let count = |l: &Option<Vec<u32>>, all: usize| l.as_ref().map_or(all, |v| v.len());
        let rs = &self.st.list.row_start;
        let n = p.n_spheres();
        let frozen_with_pairs = match &self.live.rows {
            Some(l) if rs.len() == n + 1 => l
                .iter()
                .map(|&c| c as usize * GRAIN..((c as usize + 1) * GRAIN).min(n))
                .filter(|r| !p.s_active[r.clone()].iter().any(|&a| a) && rs[r.start] < rs[r.end])
                .count(),
            _ => 0,
        };
        LiveCounts {
            bodies: (count(&self.live.bodies, nb), nb),
            rows: (count(&self.live.rows, ns), ns),
            frozen_rows_with_pairs: frozen_with_pairs,
        }
    }

    /// Make the live lists for the current activity and list, unless they
    /// are made already. Called before the stages that use them: the counts
    /// and the list's build count catch a new body, a removal, a reorder and
    /// a rebuild; `set_active` and `restore` invalidate the lists themselves.
    pub(super) fn refresh_live(&mut self) {
        let st = &self.st;
        let p = &st.particles;
        let stamp = (p.n_bodies(), p.n_spheres(), st.list.builds);
        if self.live.stamp == Some(stamp) {
            return;
        }
        let (nb, ns) = (stamp.0, stamp.1);
        if !self.live_on {
            self.live.bodies = None;
            self.live.rows = None;
        } else {
            let chunk = |c: usize, n: usize| c * GRAIN..((c + 1) * GRAIN).min(n);
            self.live.bodies = live_list(nb.div_ceil(GRAIN), |c| p.body_active[chunk(c, nb)].iter().any(|&a| a));
            // The list's rows exist only once it is built; before, every row.
            let rs = &st.list.row_start;
            self.live.rows = if rs.len() == ns + 1 {
                live_list(ns.div_ceil(GRAIN), |c| {
                    let r = chunk(c, ns);
                    rs[r.start] < rs[r.end] || p.s_active[r].iter().any(|&a| a)
                })
            } else {
                None
            };
        }
        self.live.stamp = Some(stamp);
    }
}

#[cfg(test)]
mod tests {
    use super::live_list;

    #[test]
    fn a_chunk_list_names_the_live_chunks_or_none_when_all_are() {
        assert_eq!(live_list(5, |c| c != 2), Some(vec![0, 1, 3, 4]));
        assert_eq!(live_list(3, |_| true), None);
        assert_eq!(live_list(3, |_| false), Some(vec![]));
        assert_eq!(live_list(0, |_| false), None);
    }
}
