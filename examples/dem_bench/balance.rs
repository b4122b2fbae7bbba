//! `dem_bench --balance` (issue 10 item 2): the work balance of every
//! parallel region, the speed-up it predicts on more cores, and two threads
//! measured beside it.

use super::{median, Args, Obj};
use std::time::Instant;
use wheelsoil::dem::balance::{self, Schedule};
use wheelsoil::dem::{World, WorldSnapshot};

/// Per region name: (name, instances, chunks, work ns, makespans per worker
/// count for the shared queue and the blocks).
type RegionSum = (&'static str, usize, usize, u64, Vec<(u64, u64)>);

/// The log of one recorded block, summed per region name; the serial
/// remainder (the block's wall time outside every region); and the regions'
/// own cost beyond their chunks (starting and joining them, on one thread),
/// which a prediction keeps as it is.
fn summarise(regions: &[balance::Region], wall_ns: u64, workers: &[usize]) -> (Vec<RegionSum>, u64, u64) {
    let mut sums: Vec<RegionSum> = Vec::new();
    let (mut inside, mut fork) = (0, 0);
    for r in regions {
        inside += r.wall_ns;
        fork += r.wall_ns.saturating_sub(r.work_ns());
        let k = match sums.iter().position(|s| s.0 == r.name) {
            Some(k) => k,
            None => {
                sums.push((r.name, 0, 0, 0, vec![(0, 0); workers.len()]));
                sums.len() - 1
            }
        };
        let s = &mut sums[k];
        s.1 += 1;
        s.2 += r.chunks.len();
        s.3 += r.work_ns();
        for (m, &p) in s.4.iter_mut().zip(workers) {
            m.0 += balance::makespan(&r.chunks, p, Schedule::Shared);
            m.1 += balance::makespan(&r.chunks, p, Schedule::Blocks);
        }
    }
    sums.sort_by_key(|s| std::cmp::Reverse(s.3));
    (sums, wall_ns.saturating_sub(inside), fork)
}

/// The three worlds of a balance measurement, on one bed: recorded on one
/// thread, plain on one thread, plain on two (kept awake). `make` builds the
/// bed on a pool; `from` (the settled bed) is restored into each, else each
/// steps `warmup` steps on its own.
pub(super) fn balance_worlds(
    make: &dyn Fn(Option<(usize, bool)>) -> World,
    from: Option<&WorldSnapshot>,
    warmup: usize,
) -> Vec<World> {
    [(1, false), (1, false), (2, true)]
        .iter()
        .map(|&p| {
            let mut w = make(Some(p));
            match from {
                Some(s) => w.restore(s).expect("the settled bed restores into its own scene"),
                None => w.step_n(warmup),
            }
            w
        })
        .collect()
}

/// The speed-ups on each of `workers` cores that the regions of one block
/// predict (shared queue, fixed blocks): the serial remainder and the
/// regions' own cost stay, each region takes its makespan.
fn predict(regions: &[balance::Region], wall_ns: u64, workers: &[usize]) -> (Vec<f64>, Vec<f64>) {
    let (sums, serial, fork) = summarise(regions, wall_ns, workers);
    let t = |pick: fn(&(u64, u64)) -> u64| -> Vec<f64> {
        (0..workers.len())
            .map(|i| {
                let spans: u64 = sums.iter().map(|s| pick(&s.4[i])).sum();
                wall_ns as f64 / (serial + fork + spans).max(1) as f64
            })
            .collect()
    };
    (t(|m| m.0), t(|m| m.1))
}

/// Issue 10 item 2's work-balance measurement on `worlds` ([`balance_worlds`]);
/// returns its JSON row.
pub(super) fn balance_point(kind: &str, mut worlds: Vec<World>, a: &Args, json: bool) -> String {
    let ns = worlds[0].particles().n_spheres();
    let k = a.balance_steps;
    let mut walls = [Vec::new(), Vec::new(), Vec::new()];
    let mut logs = Vec::new();
    for round in 0..a.balance_rounds {
        for which in (0..3).map(|j| (j + round) % 3) {
            balance::record(which == 0);
            worlds[which].reset_timers();
            let t0 = Instant::now();
            worlds[which].step_n(k);
            let wall = t0.elapsed();
            balance::record(false);
            walls[which].push(wall.as_secs_f64());
            if which == 0 {
                logs.push((balance::take(), wall.as_nanos() as u64, *worlds[0].timers()));
            }
        }
    }
    // The same steps on any thread count, recorded or not: the same state to the bit.
    for w in &worlds[1..] {
        assert!(w.particles().s_pos == worlds[0].particles().s_pos, "the balance's worlds diverged");
    }
    let [rec, plain, par] = walls;
    let paired: Vec<f64> = plain.iter().zip(&par).map(|(a, b)| a / b).collect();
    let (lo2, hi2) = paired.iter().fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
    let measured2 = median(paired);
    let overhead = median(rec.iter().zip(&plain).map(|(a, b)| a / b).collect());
    let ws = &a.balance_workers;
    // All recorded blocks together (a list build falls in some blocks and
    // not in others, so one block's serial part is not representative).
    let mut regions = Vec::new();
    let (mut wall_ns, mut timers) = (0u64, wheelsoil::dem::StageTimers::default());
    for (r, w, t) in &logs {
        regions.extend(r.iter().cloned());
        wall_ns += w;
        timers += *t;
    }
    let (regions, wall_ns, timers) = (&regions, &wall_ns, &timers);
    let block = k;
    let k = k * a.balance_rounds;
    let (sums, serial, fork) = summarise(regions, *wall_ns, ws);
    let per_step = |ns: u64| ns as f64 / 1e3 / k as f64;
    say!(
        json,
        "{kind}: {} bodies, {ns} spheres; one thread {:.2} ms/step ({block} steps per block, median of {} rounds; the regions summed over all)",
        worlds[0].particles().n_bodies(),
        1e3 * median(plain.clone()) / block as f64,
        a.balance_rounds
    );
    say!(
        json,
        "  {:<24} {:>9} {:>7} {:>9} {:>6}  {}",
        "region",
        "per step",
        "chunks",
        "us/step",
        "share",
        ws.iter().map(|p| format!("eff@{p} q/b")).collect::<Vec<_>>().join("  ")
    );
    let mut rows = Vec::new();
    for (name, inst, chunks, work, mk) in &sums {
        let eff: Vec<(f64, f64)> = mk
            .iter()
            .zip(ws)
            .map(|(m, &p)| {
                (*work as f64 / (p as f64 * m.0.max(1) as f64), *work as f64 / (p as f64 * m.1.max(1) as f64))
            })
            .collect();
        say!(
            json,
            "  {:<24} {:>9.2} {:>7} {:>9.1} {:>5.1}%  {}",
            name,
            *inst as f64 / k as f64,
            chunks / inst.max(&1),
            per_step(*work),
            100.0 * *work as f64 / *wall_ns as f64,
            eff.iter().map(|e| format!("{:.3}/{:.3}", e.0, e.1)).collect::<Vec<_>>().join("  ")
        );
        rows.push(
            Obj::default()
                .str("region", name)
                .num("per_step", *inst as f64 / k as f64)
                .int("chunks", chunks / inst.max(&1))
                .num("work_us_per_step", per_step(*work))
                .raw(
                    "efficiency_queue",
                    format!("[{}]", eff.iter().map(|e| format!("{:.4}", e.0)).collect::<Vec<_>>().join(", ")),
                )
                .raw(
                    "efficiency_blocks",
                    format!("[{}]", eff.iter().map(|e| format!("{:.4}", e.1)).collect::<Vec<_>>().join(", ")),
                )
                .text(),
        );
    }
    // Each stage's wall time outside its regions: where the serial part is.
    let stage_us = |d: std::time::Duration| d.as_secs_f64() * 1e6 / k as f64;
    let mut serial_split = Vec::new();
    for (stage, d) in [
        ("neighbors", timers.neighbors),
        ("pair_forces", timers.pair_forces),
        ("geometry", timers.geometry),
        ("gather", timers.gather),
        ("integrate", timers.integrate),
    ] {
        let inside: u64 = regions.iter().filter(|r| r.stage() == stage).map(|r| r.wall_ns).sum();
        serial_split.push(format!("{stage} {:.0}", stage_us(d) - per_step(inside)));
    }
    let outside = *wall_ns as f64 / 1e3 / k as f64 - stage_us(timers.total());
    say!(json, "  serial per stage, us/step: {}, between stages {outside:.0}", serial_split.join(", "));
    say!(
        json,
        "  {:<24} {:>9} {:>7} {:>9.1} {:>5.1}%",
        "serial (outside regions)",
        "",
        "",
        per_step(serial),
        100.0 * serial as f64 / *wall_ns as f64
    );
    say!(
        json,
        "  {:<24} {:>9} {:>7} {:>9.1} {:>5.1}%",
        "regions beyond chunks",
        "",
        "",
        per_step(fork),
        100.0 * fork as f64 / *wall_ns as f64
    );
    // One prediction per recorded block, and their medians: a chunk that the
    // system preempted counts its wait as work, and one such block must not
    // set the figure.
    let per_block: Vec<_> = logs.iter().map(|(r, w, _)| predict(r, *w, ws)).collect();
    let sq: Vec<f64> = (0..ws.len()).map(|i| median(per_block.iter().map(|b| b.0[i]).collect())).collect();
    let sb: Vec<f64> = (0..ws.len()).map(|i| median(per_block.iter().map(|b| b.1[i]).collect())).collect();
    let amdahl = *wall_ns as f64 / (serial + fork).max(1) as f64;
    for (i, p) in ws.iter().enumerate() {
        let (q, b) = (sq[i], sb[i]);
        say!(json, "  predicted on {p:>2} cores (median of the blocks): {q:.2}x (shared queue), {b:.2}x (fixed blocks); bound of the serial and region costs {amdahl:.1}x");
    }
    let cost = 100.0 * (overhead - 1.0);
    say!(json, "  measured on this machine: two threads {measured2:.3}x one (median of {} paired blocks, {lo2:.3} to {hi2:.3}); recording cost {cost:.1} %", a.balance_rounds);
    let at = |p: usize| ws.iter().position(|&w| w == p).map_or(f64::NAN, |i| sq[i]);
    let (p2, p8, p16) = (at(2), at(8), at(16));
    say!(json, "RESULT kind=balance_{kind} spheres={ns} predicted_2={p2:.3} predicted_8={p8:.3} predicted_16={p16:.3} measured_2={measured2:.3}");
    let list = |v: &[f64]| format!("[{}]", v.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(", "));
    Obj::default()
        .str("kind", kind)
        .int("bodies", worlds[0].particles().n_bodies())
        .int("spheres", ns)
        .int("steps", block)
        .int("rounds", a.balance_rounds)
        .num("ms_per_step_1t", 1e3 * median(plain) / block as f64)
        .num("serial_us_per_step", per_step(serial))
        .num("region_cost_us_per_step", per_step(fork))
        .raw("workers", format!("[{}]", ws.iter().map(|p| p.to_string()).collect::<Vec<_>>().join(", ")))
        .raw("predicted_queue", list(&sq))
        .raw("predicted_blocks", list(&sb))
        .num("measured_2t", measured2)
        .raw("measured_2t_range", format!("[{lo2:.4}, {hi2:.4}]"))
        .num("recording_cost", overhead - 1.0)
        .raw("regions", format!("[{}]", rows.join(", ")))
        .text()
}
