//! The pair stage timed by its parts (issue 10): the whole stage, the stage
//! with its contact law replaced by a stand-in, and its selection pass
//! alone. Their differences say what the law costs, what moving the
//! contacts' data costs, and what finding the touching pairs costs, on the
//! world's own state.

use super::World;
use std::time::Instant;

/// Which part of the pair stage [`World::time_pair_stage`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairProbe {
    /// The stage as a step runs it (the staged pass).
    Full,
    /// The same data movement, with the batched law replaced by a stand-in
    /// of a few additions per value: every touching pair's inputs are still
    /// gathered and its outputs stored, so the time left is the stage without
    /// its law. Its forces are not physics.
    LawStandIn,
    /// Only the selection pass: each listed pair's distance, the zeroing of
    /// the sums, no contact evaluated.
    SelectionOnly,
}

/// What [`World::time_pair_stage`] measured.
#[derive(Debug, Clone, Copy)]
pub struct PairTiming {
    /// Wall seconds per call of the stage (median over the calls).
    pub seconds: f64,
    /// Contacts the stage evaluated (0 for [`PairProbe::SelectionOnly`]).
    pub contacts: usize,
    /// Pairs in the neighbour list.
    pub listed: usize,
}

impl World {
    /// Time `calls` calls of the pair stage (or of `probe`'s part of it) on
    /// the current state, on this world's threads, and leave the world as it
    /// was: the state is restored afterwards (a step then continues bitwise
    /// as if nothing had run; until that step [`World::stability`] reports no
    /// pair contacts, as after [`World::restore`]).
    ///
    /// The world must have stepped at least once (the stage reads the list and
    /// the chunks a step makes); [`PairProbe::LawStandIn`] replaces the
    /// batched law, which cohesive (JKR) contacts do not take. What is timed
    /// is the staged pass, also for a world that steps the fused one
    /// ([`WorldConfig::fused`](super::WorldConfig::fused)).
    pub fn time_pair_stage(&mut self, probe: PairProbe, calls: usize) -> Result<PairTiming, String> {
        if calls == 0 {
            return Err("time_pair_stage: calls = 0 (time at least one call)".into());
        }
        if !self.st.list.valid || !self.st.forces_ready {
            return Err("time_pair_stage: the world has not stepped since it was built or changed: step it once".into());
        }
        if probe == PairProbe::LawStandIn && self.st.pp.parts.jkr {
            return Err("time_pair_stage: the law's stand-in replaces the batched law, and this material's \
                 cohesive (JKR) contacts take the scalar law: time PairProbe::Full or SelectionOnly"
                .into());
        }
        let saved = self.snapshot();
        self.probe = probe;
        let mut times = Vec::with_capacity(calls);
        self.workers().install_hot(|| {
            for _ in 0..calls {
                let t = Instant::now();
                self.pair_forces();
                times.push(t.elapsed().as_secs_f64());
            }
        });
        let (contacts, listed) = (self.stats.contacts, self.st.list.pair_i.len());
        self.probe = PairProbe::Full;
        self.restore(&saved)?;
        Ok(PairTiming { seconds: median(&mut times), contacts, listed })
    }
}

/// The pair stage split into its parts by [`PairParts::measure`]: the whole
/// stage, the stage without its law and the selection pass alone, each the
/// median over rounds in which the three run in turn (a spell of load on a
/// shared machine then slows all three alike).
#[derive(Debug, Clone, Copy)]
pub struct PairParts {
    /// The whole stage [s per call].
    pub full: f64,
    /// With the law's stand-in ([`PairProbe::LawStandIn`]) [s per call].
    pub stand_in: f64,
    /// The selection pass alone [s per call].
    pub selection: f64,
    /// Contacts the whole stage evaluated.
    pub contacts: usize,
    /// Pairs in the neighbour list.
    pub listed: usize,
}

impl PairParts {
    /// Time the three parts on `w`'s current state, `calls` calls each per
    /// round, `rounds` rounds (their order rotating); `w` is left as it was.
    pub fn measure(w: &mut World, calls: usize, rounds: usize) -> Result<PairParts, String> {
        if rounds == 0 {
            return Err("pair parts: rounds = 0 (time at least one round)".into());
        }
        let probes = [PairProbe::Full, PairProbe::LawStandIn, PairProbe::SelectionOnly];
        let mut t = [Vec::new(), Vec::new(), Vec::new()];
        let (mut contacts, mut listed) = (0, 0);
        for r in 0..rounds {
            for k in 0..3 {
                let i = (k + r) % 3;
                let m = w.time_pair_stage(probes[i], calls)?;
                t[i].push(m.seconds);
                if i == 0 {
                    (contacts, listed) = (m.contacts, m.listed);
                }
            }
        }
        let [mut a, mut b, mut c] = t;
        Ok(PairParts { full: median(&mut a), stand_in: median(&mut b), selection: median(&mut c), contacts, listed })
    }

    /// What the law costs: the whole stage less the stage without it, in seconds.
    pub fn law(&self) -> f64 {
        self.full - self.stand_in
    }

    /// What gathering the touching pairs' inputs and storing their results
    /// costs: the stage without its law less the selection, in seconds.
    pub fn data(&self) -> f64 {
        self.stand_in - self.selection
    }

    /// The report, one line a part: wall µs per call on the world's threads,
    /// and the same in ns per contact or listed pair (`indent` before each
    /// line). On several threads a part's share is its wall time, idle waits
    /// included; the differences of two parts carry both parts' noise.
    pub fn lines(&self, indent: &str) -> Vec<String> {
        let per = |s: f64, n: usize| if n > 0 { 1e9 * s / n as f64 } else { f64::NAN };
        let (c, l) = (self.contacts, self.listed);
        let line =
            |label: &str, s: f64, per_what: String| format!("{indent}{label:<20} {:9.1} µs  {per_what}", 1e6 * s);
        vec![
            line("whole stage", self.full, format!("({c} contacts of {l} listed pairs)")),
            line("  the law", self.law(), format!("{:6.2} ns per contact", per(self.law(), c))),
            line("  the contacts' data", self.data(), format!("{:6.2} ns per contact", per(self.data(), c))),
            line("  the selection", self.selection, format!("{:6.2} ns per listed pair", per(self.selection, l))),
        ]
    }
}

/// The middle value of `v` (the upper one of an even count); `v` is sorted.
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
