//! The fuzzer: its random numbers, the instances it drives with what the
//! model says of each, the checks of every status and log line against the
//! model, and the loop that picks the calls.

use crate::common::Lcg;
use crate::fmi_c::*;
use crate::model::{Inst, Snap, St, Stats, Want, CATEGORIES};
use std::collections::VecDeque;
use std::io::Write;
use std::sync::{Arc, Mutex};

const MAX_INSTANCES: usize = 3;

pub(crate) struct Rng(pub(crate) Lcg);

impl Rng {
    pub(crate) fn f(&mut self) -> f64 {
        self.0.next()
    }
    pub(crate) fn below(&mut self, n: usize) -> usize {
        ((self.f() * n as f64) as usize).min(n - 1)
    }
    pub(crate) fn chance(&mut self, p: f64) -> bool {
        self.f() < p
    }
    pub(crate) fn pick<T: Clone>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())].clone()
    }
    pub(crate) fn byte(&mut self) -> u8 {
        (self.f() * 256.0) as u8
    }
    pub(crate) fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.byte()).collect()
    }
}

pub(crate) struct Fuzz {
    pub(crate) seed: u64,
    pub(crate) rng: Rng,
    pub(crate) insts: Vec<Inst>,
    /// Serialised states with the snapshot each one holds.
    pub(crate) blobs: Vec<(Vec<u8>, Snap)>,
    /// Addresses of freed states: the FMU must not take them for its own
    /// unless an allocation reuses the address (the model looks addresses up
    /// in the instance's own table, so reuse is modelled right).
    pub(crate) dead: Vec<usize>,
    /// A zeroed block the size of an instance: not an instance.
    pub(crate) fake: Vec<u64>,
    pub(crate) call: usize,
    pub(crate) history: VecDeque<String>,
    pub(crate) stats: Stats,
    pub(crate) trace: bool,
    pub(crate) progress: Arc<Mutex<String>>,
    pub(crate) created: usize,
}

pub(crate) fn status_name(s: Status) -> String {
    match s {
        OK => "OK".into(),
        WARNING => "Warning".into(),
        DISCARD => "Discard".into(),
        ERROR => "Error".into(),
        FATAL => "Fatal".into(),
        x => format!("status {x}"),
    }
}

impl Fuzz {
    pub(crate) fn new(seed: u64, progress: Arc<Mutex<String>>) -> Fuzz {
        let words = std::mem::size_of::<wheelsoil::fmi2::Instance<wheelsoil::soil::WheelSoil>>() / 8 + 2;
        Fuzz {
            seed,
            rng: Rng(Lcg(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x5eed)),
            insts: Vec::new(),
            blobs: Vec::new(),
            dead: Vec::new(),
            fake: vec![0; words],
            call: 0,
            history: VecDeque::new(),
            stats: Stats::default(),
            trace: std::env::var_os("WHEELSOIL_FUZZ_TRACE").is_some(),
            progress,
            created: 0,
        }
    }

    pub(crate) fn fail(&self, msg: String) -> ! {
        let hist: Vec<&String> = self.history.iter().collect();
        panic!(
            "fuzz seed {} (rerun with WHEELSOIL_FUZZ_SEEDS={}), call #{}: {msg}\nlast calls, oldest first:\n  {}",
            self.seed,
            self.seed,
            self.call,
            hist.iter().map(|s| s.as_str()).collect::<Vec<_>>().join("\n  ")
        );
    }

    /// Before every call: a fresh log and a line for the history.
    pub(crate) fn begin(&mut self, target: Option<usize>, desc: String) {
        for inst in &self.insts {
            inst.fmu.sink.clear();
        }
        self.call += 1;
        let st = target.map(|i| format!("{:?}", self.insts[i].m.st)).unwrap_or_default();
        let line = match target {
            Some(i) => format!("#{} [{} {st}] {desc}", self.call, self.insts[i].name),
            None => format!("#{} {desc}", self.call),
        };
        if self.trace {
            let _ = writeln!(std::io::stderr(), "seed {} {line}", self.seed);
        }
        *self.progress.lock().unwrap() = format!("seed {} {line}", self.seed);
        self.history.push_back(line);
        if self.history.len() > 25 {
            self.history.pop_front();
        }
        if let Some(i) = target {
            *self.stats.states.entry(self.insts[i].m.st).or_default() += 1;
        }
        self.stats.total += 1;
    }

    /// Checks the status against the model and the log against the rules:
    /// every message through "%s", from the right instance, in an enabled
    /// category with the matching status; an fmi2Error says why (when errors
    /// are logged), an illegal call says exactly that, fmi2OK logs no error;
    /// no other instance hears anything.
    pub(crate) fn judge(
        &mut self,
        i: usize,
        fname: &'static str,
        got: Status,
        want: Want,
        illegal: bool,
        enabled: [bool; 4],
    ) {
        *self.stats.calls.entry((fname, got)).or_default() += 1;
        let ok = match want {
            Want::Ok => got == OK,
            Want::Err => got == ERROR,
            Want::OkOrErr => got == OK || got == ERROR,
        };
        let recs = self.insts[i].fmu.sink.take();
        if !ok {
            self.fail(format!("{fname} returned {}, the model expects {want:?}; log: {recs:?}", status_name(got)));
        }
        for (k, other) in self.insts.iter().enumerate() {
            if k != i {
                let r = other.fmu.sink.take();
                if !r.is_empty() {
                    self.fail(format!("{fname} on {} logged to {}: {r:?}", self.insts[i].name, other.name));
                }
            }
        }
        let name = self.insts[i].name.clone();
        for r in &recs {
            if r.format.as_deref() != Some("%s") {
                self.fail(format!("{fname} logged with format {:?}", r.format));
            }
            if r.instance.as_deref() != Some(name.as_str()) {
                self.fail(format!("{fname} logged as instance {:?}, not {name:?}", r.instance));
            }
            let Some(cat) = CATEGORIES.iter().position(|c| Some(*c) == r.category.as_deref()) else {
                self.fail(format!("{fname} logged in an unknown category: {r:?}"));
            };
            if !enabled[cat] {
                self.fail(format!("{fname} logged in {} which is switched off: {r:?}", CATEGORIES[cat]));
            }
            let want_status = match cat {
                0 => ERROR,
                1 => WARNING,
                _ => OK,
            };
            if r.status != want_status {
                self.fail(format!("{fname} logged {r:?} with status {}", r.status));
            }
            if r.message.as_deref().unwrap_or("").is_empty() {
                self.fail(format!("{fname} logged an empty message: {r:?}"));
            }
        }
        let errors: Vec<&str> =
            recs.iter().filter(|r| r.status == ERROR).map(|r| r.message.as_deref().unwrap_or("")).collect();
        if got == OK && !errors.is_empty() {
            self.fail(format!("{fname} returned fmi2OK but logged errors: {errors:?}"));
        }
        if got == ERROR && enabled[0] && errors.is_empty() {
            self.fail(format!("{fname} returned fmi2Error without saying why"));
        }
        let illegal_msg = format!("{fname}: Illegal call sequence.");
        if illegal && enabled[0] && errors != [illegal_msg.as_str()] {
            self.fail(format!(
                "{fname} in state {:?}: expected exactly {illegal_msg:?}, logged {errors:?}",
                self.insts[i].m.st
            ));
        }
        if !illegal && errors.iter().any(|e| e.contains("Illegal call sequence")) {
            self.fail(format!("{fname} in state {:?} is allowed, but logged {errors:?}", self.insts[i].m.st));
        }
    }

    /// A null or fake component: fmi2Error, nothing logged anywhere.
    pub(crate) fn judge_no_instance(&mut self, fname: &'static str, got: Status) {
        *self.stats.calls.entry((fname, got)).or_default() += 1;
        if got != ERROR {
            self.fail(format!("{fname} without an instance returned {}", status_name(got)));
        }
        for inst in &self.insts {
            let r = inst.fmu.sink.take();
            if !r.is_empty() {
                self.fail(format!("{fname} without an instance logged to {}: {r:?}", inst.name));
            }
        }
    }

    pub(crate) fn c(&self, i: usize) -> Comp {
        self.insts[i].fmu.c
    }

    // ------------------------------------------------------------ the run

    pub(crate) fn run(&mut self, calls: usize) {
        while self.call < calls {
            if self.insts.is_empty() || (self.insts.len() < MAX_INSTANCES && self.rng.chance(0.005)) {
                self.op_instantiate();
                continue;
            }
            let i = self.rng.below(self.insts.len());
            // Random calls alone rarely get an instance far along (most calls
            // in the early states are illegal), so a third of the calls are
            // the next call of an ordinary simulation in the current state.
            if self.rng.chance(0.35) {
                match self.insts[i].m.st {
                    St::Instantiated if self.rng.chance(0.3) => self.op_setup(i),
                    St::Instantiated => self.op_enter_init(i),
                    St::Init if self.rng.chance(0.5) => self.op_set(i),
                    St::Init => self.op_exit_init(i),
                    St::StepComplete if self.rng.chance(0.3) => self.op_set(i),
                    St::StepComplete => self.op_do_step(i),
                    St::Terminated | St::Error if self.rng.chance(0.3) => self.op_set_state(i),
                    _ => self.op_reset(i),
                }
                continue;
            }
            match self.rng.below(100) {
                0..=14 => self.op_set(i),
                15..=24 => self.op_get(i),
                25..=39 => self.op_do_step(i),
                40..=44 => self.op_get_state(i),
                45..=48 => self.op_set_state(i),
                49..=51 => self.op_free_state(i),
                52..=53 => self.op_size(i),
                54..=57 => self.op_serialize(i),
                58..=63 => self.op_deserialize(i),
                64..=66 => self.op_setup(i),
                67..=71 => self.op_enter_init(i),
                72..=77 => self.op_exit_init(i),
                78..=79 => self.op_terminate(i),
                80..=81 => self.op_reset(i),
                82..=84 => self.op_debug_logging(i),
                85..=87 => self.op_unsupported(i),
                88..=91 => self.op_status(i),
                92..=94 => self.op_no_instance(),
                95 => self.op_platform(),
                96 if self.rng.chance(0.3) => self.op_free_instance(i),
                _ if self.insts.len() < MAX_INSTANCES => self.op_instantiate(),
                _ => self.op_platform(),
            }
        }
    }
    pub(crate) fn into_instances(self) -> (Vec<Inst>, Stats) {
        (self.insts, self.stats)
    }
}

pub(crate) fn nul(b: bool) -> &'static str {
    if b {
        " as NULL"
    } else {
        ""
    }
}
