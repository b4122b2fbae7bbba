//! A random-call fuzzer of the FMI layer, in process, deterministic.
//!
//! Each seed drives up to three instances with thousands of calls: any of the
//! 34 functions, in any state, with random value references (valid and not),
//! random values (NaN, ±Inf, out of range, unknown enumeration items), NULL
//! arrays, strings and components, FMU states got, set, freed, serialised and
//! deserialised from real, truncated, bit-flipped, re-checksummed and random
//! blobs. A reference model of the FMI 2.0 Co-Simulation state machine (the
//! standard's table of allowed calls per state) and of this FMU's documented
//! rules (README, "FMI behaviour") predicts every status, every value read
//! back, and what the logger must hear. After each seed, every instance left
//! is reset and must then run a valid sequence bitwise equal to a fresh
//! instance's, and so must a new instance.
//!
//! On a failure the message names the seed, the call number and the last
//! calls. `WHEELSOIL_FUZZ_SEEDS=a,b,..` picks seeds, `WHEELSOIL_FUZZ_CALLS=n`
//! the calls per seed, and `WHEELSOIL_FUZZ_TRACE=1` writes every call to
//! stderr before it is made (for a crash, which leaves no panic message).

mod common;
mod fmi_c;

use common::Lcg;
use fmi_c::*;
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::ffi::{CStr, CString};
use std::io::Write;
use std::os::raw::{c_char, c_int, c_void};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};
use wheelsoil::fmi2::model::{Causality, Start, VarType, Variable};
use wheelsoil::soil::variables::{ENUMS, VARIABLES};

const DEFAULT_SEEDS: [u64; 16] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16];
const DEFAULT_CALLS: usize = 40_000;
/// A seed that takes longer than this is reported as a hang.
const HANG: Duration = Duration::from_secs(120);
const MAX_INSTANCES: usize = 3;
const CATEGORIES: [&str; 4] = [
    "logStatusError",
    "logStatusWarning",
    "logEvents",
    "logDebug",
];

// ---------------------------------------------------------------- random numbers

struct Rng(Lcg);

impl Rng {
    fn f(&mut self) -> f64 {
        self.0.next()
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.f() * n as f64) as usize).min(n - 1)
    }
    fn chance(&mut self, p: f64) -> bool {
        self.f() < p
    }
    fn pick<T: Clone>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())].clone()
    }
    fn byte(&mut self) -> u8 {
        (self.f() * 256.0) as u8
    }
    fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.byte()).collect()
    }
}

// ---------------------------------------------------------------- the reference model

/// Call-sequence states an instance can be in (StepInProgress never: steps
/// are synchronous). StepFailed and StepCanceled are reached only through
/// restored FMU states whose call-sequence byte was rewritten.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum St {
    Instantiated,
    Init,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
}

impl St {
    /// The index the FMU's serialised state stores (bit number of its mask).
    fn index(self) -> u8 {
        match self {
            St::Instantiated => 1,
            St::Init => 2,
            St::StepComplete => 5,
            St::StepFailed => 7,
            St::StepCanceled => 8,
            St::Terminated => 9,
            St::Error => 10,
        }
    }
    fn from_index(i: u8) -> Option<St> {
        [
            St::Instantiated,
            St::Init,
            St::StepComplete,
            St::StepFailed,
            St::StepCanceled,
            St::Terminated,
            St::Error,
        ]
        .into_iter()
        .find(|s| s.index() == i)
    }
}

/// Function groups of the FMI 2.0 CS state table (section 4.2.4 of the standard).
#[derive(Clone, Copy, Debug)]
enum F {
    SetDebugLogging,
    SetupExperiment,
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    Get,
    Set,
    FmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

/// The standard's table, written from the standard (not from the FMU's masks).
fn allowed(f: F, s: St) -> bool {
    use St::*;
    match f {
        F::SetDebugLogging | F::Reset | F::FmuState => true,
        F::SetupExperiment | F::EnterInit => s == Instantiated,
        F::ExitInit => s == Init,
        F::Terminate => matches!(s, StepComplete | StepFailed),
        F::Get | F::GetDirectionalDerivative => s != Instantiated,
        F::Set | F::SetRealInputDerivatives => matches!(s, Instantiated | Init | StepComplete),
        F::GetRealOutputDerivatives => matches!(
            s,
            StepComplete | StepFailed | StepCanceled | Terminated | Error
        ),
        F::DoStep => s == StepComplete,
        F::CancelStep => false,
        F::GetStatus => matches!(s, StepComplete | StepFailed | Terminated),
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Mv {
    R(f64),
    I(i32),
    S(String),
    B(bool),
}

fn start_values() -> Vec<Mv> {
    VARIABLES
        .iter()
        .map(|v| match (v.ty, v.start) {
            (_, Start::Real(x)) => Mv::R(x),
            (_, Start::Integer(i)) => Mv::I(i),
            (_, Start::Boolean(b)) => Mv::B(b),
            (_, Start::String(s)) => Mv::S(s.into()),
            (VarType::Real, Start::None) => Mv::R(0.0),
            (VarType::String, Start::None) => Mv::S(String::new()),
            (VarType::Boolean, Start::None) => Mv::B(false),
            (_, Start::None) => Mv::I(0),
        })
        .collect()
}

/// What the FMU must hold: also what an FMU state holds.
#[derive(Clone, Debug)]
struct Snap {
    st: St,
    time: f64,
    start: f64,
    stop: Option<f64>,
    last_successful: f64,
    /// Parameters and inputs (outputs are not predicted, only checked finite).
    vals: Vec<Mv>,
    /// fmi2ExitInitializationMode succeeded since instantiation or reset.
    initialized: bool,
}

impl Snap {
    fn fresh() -> Snap {
        Snap {
            st: St::Instantiated,
            time: 0.0,
            start: 0.0,
            stop: None,
            last_successful: 0.0,
            vals: start_values(),
            initialized: false,
        }
    }
}

fn index_of(vr: u32) -> Option<usize> {
    VARIABLES.iter().position(|v| v.vr == vr)
}

fn is_dem(v: &Variable) -> bool {
    v.name.starts_with("dem.")
}

/// Values known to give a Bekker/Janosi model that initialises and steps.
/// With only these set, fmi2ExitInitializationMode and fmi2DoStep must return
/// fmi2OK; anything else in range may be refused by the soil model (fmi2Error,
/// nothing changed).
fn safe_reals(v: &Variable) -> Vec<f64> {
    let start = match v.start {
        Start::Real(x) => x,
        _ => 0.0,
    };
    let extra: &[f64] = match v.name {
        "wheel.diameter" => &[0.4],
        "wheel.width" => &[0.2],
        "wheel.load" => &[500.0],
        "output.filter_window" => &[0.05],
        "v_travel" => &[0.05, 0.1],
        "omega" => &[0.3, 0.5],
        "slip_angle" => &[0.1, -0.2],
        "z" => &[0.3, 0.2],
        _ => &[],
    };
    std::iter::once(start)
        .chain(extra.iter().copied())
        .collect()
}

/// Whether the values are all from the safe sets, so that the soil model must
/// accept them. The DEM parameters are ignored by the Bekker/Janosi model.
fn physics_safe(vals: &[Mv]) -> bool {
    let get = |name: &str| &vals[index_of(var(name).vr).unwrap()];
    let int = |name: &str| match get(name) {
        Mv::I(i) => *i,
        _ => unreachable!(),
    };
    if int("soil_model") != 1 {
        return false;
    }
    if !matches!(get("material"), Mv::S(s) if s == "1311" || s == "1111") {
        return false;
    }
    if int("vertical_mode") == 2 && int("drive_mode") != 1 {
        return false;
    }
    let from_parameters = int("bekker.source") == 2;
    for (i, v) in VARIABLES.iter().enumerate() {
        if v.ty != VarType::Real || v.causality == Causality::Output || is_dem(v) {
            continue;
        }
        if v.name.starts_with("bekker.") && !from_parameters {
            continue;
        }
        let Mv::R(x) = vals[i] else { unreachable!() };
        let safe = if v.name.starts_with("bekker.") {
            &safe_reals(v)[..1]
        } else {
            &safe_reals(v)[..]
        };
        if !safe.iter().any(|s| s.to_bits() == x.to_bits()) {
            return false;
        }
    }
    true
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Want {
    Ok,
    Err,
    OkOrErr,
}

/// One live instance and what the model says of it.
struct Inst {
    fmu: Fmu,
    name: String,
    m: Snap,
    log_on: [bool; 4],
    /// After a doStep with noSetFMUStatePriorToCurrentPoint = true.
    no_restore_before: f64,
    /// FMU states this instance handed out, by address.
    states: HashMap<usize, Snap>,
}

#[derive(Default)]
struct Stats {
    /// (function, status) → count.
    calls: BTreeMap<(&'static str, Status), usize>,
    /// States calls were made in.
    states: BTreeMap<St, usize>,
    total: usize,
}

// ---------------------------------------------------------------- blobs

const MAGIC: &[u8; 8] = b"WSOILBIN";
const KIND: &[u8; 8] = b"FMUSTATE";

/// (offset of the payload, payload length) of a serialised state, from the
/// container layout (src/io/container.rs).
fn layout(b: &[u8]) -> (usize, usize) {
    let klen = u32::from_le_bytes(b[20..24].try_into().unwrap()) as usize;
    let at = 24 + klen;
    let plen = u64::from_le_bytes(b[at..at + 8].try_into().unwrap()) as usize;
    (at + 8, plen)
}

/// Offset of the call-sequence byte: the payload is bincode of the Snapshot,
/// whose first field is the time (8 bytes), then the state index (1 byte).
fn machine_offset(b: &[u8]) -> usize {
    layout(b).0 + 8
}

fn rechecksum(b: &mut [u8]) {
    let end = b.len() - 8;
    let mut h = wheelsoil::io::checksum::Fnv::new();
    h.write(&b[..end]);
    b[end..].copy_from_slice(&h.finish().to_le_bytes());
}

// ---------------------------------------------------------------- the fuzzer

struct Fuzz {
    seed: u64,
    rng: Rng,
    insts: Vec<Inst>,
    /// Serialised states with the snapshot each one holds.
    blobs: Vec<(Vec<u8>, Snap)>,
    /// Addresses of freed states: the FMU must not take them for its own
    /// unless an allocation reuses the address (the model looks addresses up
    /// in the instance's own table, so reuse is modelled right).
    dead: Vec<usize>,
    /// A zeroed block the size of an instance: not an instance.
    fake: Vec<u64>,
    call: usize,
    history: VecDeque<String>,
    stats: Stats,
    trace: bool,
    progress: Arc<Mutex<String>>,
    created: usize,
}

fn status_name(s: Status) -> String {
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
    fn new(seed: u64, progress: Arc<Mutex<String>>) -> Fuzz {
        let words =
            std::mem::size_of::<wheelsoil::fmi2::Instance<wheelsoil::soil::WheelSoil>>() / 8 + 2;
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

    fn fail(&self, msg: String) -> ! {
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
    fn begin(&mut self, target: Option<usize>, desc: String) {
        for inst in &self.insts {
            inst.fmu.sink.clear();
        }
        self.call += 1;
        let st = target
            .map(|i| format!("{:?}", self.insts[i].m.st))
            .unwrap_or_default();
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
    fn judge(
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
            self.fail(format!(
                "{fname} returned {}, the model expects {want:?}; log: {recs:?}",
                status_name(got)
            ));
        }
        for (k, other) in self.insts.iter().enumerate() {
            if k != i {
                let r = other.fmu.sink.take();
                if !r.is_empty() {
                    self.fail(format!(
                        "{fname} on {} logged to {}: {r:?}",
                        self.insts[i].name, other.name
                    ));
                }
            }
        }
        let name = self.insts[i].name.clone();
        for r in &recs {
            if r.format.as_deref() != Some("%s") {
                self.fail(format!("{fname} logged with format {:?}", r.format));
            }
            if r.instance.as_deref() != Some(name.as_str()) {
                self.fail(format!(
                    "{fname} logged as instance {:?}, not {name:?}",
                    r.instance
                ));
            }
            let Some(cat) = CATEGORIES
                .iter()
                .position(|c| Some(*c) == r.category.as_deref())
            else {
                self.fail(format!("{fname} logged in an unknown category: {r:?}"));
            };
            if !enabled[cat] {
                self.fail(format!(
                    "{fname} logged in {} which is switched off: {r:?}",
                    CATEGORIES[cat]
                ));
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
        let errors: Vec<&str> = recs
            .iter()
            .filter(|r| r.status == ERROR)
            .map(|r| r.message.as_deref().unwrap_or(""))
            .collect();
        if got == OK && !errors.is_empty() {
            self.fail(format!(
                "{fname} returned fmi2OK but logged errors: {errors:?}"
            ));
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
            self.fail(format!(
                "{fname} in state {:?} is allowed, but logged {errors:?}",
                self.insts[i].m.st
            ));
        }
    }

    /// A null or fake component: fmi2Error, nothing logged anywhere.
    fn judge_no_instance(&mut self, fname: &'static str, got: Status) {
        *self.stats.calls.entry((fname, got)).or_default() += 1;
        if got != ERROR {
            self.fail(format!(
                "{fname} without an instance returned {}",
                status_name(got)
            ));
        }
        for inst in &self.insts {
            let r = inst.fmu.sink.take();
            if !r.is_empty() {
                self.fail(format!(
                    "{fname} without an instance logged to {}: {r:?}",
                    inst.name
                ));
            }
        }
    }

    fn c(&self, i: usize) -> Comp {
        self.insts[i].fmu.c
    }

    // ------------------------------------------------------------ the run

    fn run(&mut self, calls: usize) {
        while self.call < calls {
            if self.insts.is_empty() || (self.insts.len() < MAX_INSTANCES && self.rng.chance(0.005))
            {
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

    // ------------------------------------------------------------ instances

    fn op_instantiate(&mut self) {
        let r = &mut self.rng;
        let valid_name = format!("fuzz{}", self.created);
        let (name, name_ok): (Option<Vec<u8>>, bool) = match r.below(10) {
            0 => (None, false),
            1 => (Some(vec![]), false),
            2 => (Some(vec![0xff, 0xfe, b'x']), false),
            3 => (Some(format!("%s%n{}", self.created).into_bytes()), true),
            _ => (Some(valid_name.into_bytes()), true),
        };
        let guid = guid();
        let (guid_s, guid_ok): (Option<Vec<u8>>, bool) = match r.below(12) {
            0 => (None, false),
            1 => (Some(vec![]), false),
            2 => {
                let mut g = guid.as_bytes().to_vec();
                let k = 1 + r.below(g.len() - 2);
                g[k] = if g[k] == b'0' { b'1' } else { b'0' };
                (Some(g), false)
            }
            _ => (Some(guid.as_bytes().to_vec()), true),
        };
        let ty = if r.chance(0.85) {
            1
        } else {
            r.pick(&[0, 2, -1, 1 << 20])
        };
        let resources_dir = concat!(env!("CARGO_MANIFEST_DIR"), "/resources");
        let res: Option<Vec<u8>> = match r.below(10) {
            0 => None,
            1 => Some(vec![]),
            2 => Some(b"file:///nonexistent/wheelsoil".to_vec()),
            3 => Some(format!("file://{resources_dir}").into_bytes()),
            4 => Some(format!("file:{resources_dir}").into_bytes()),
            5 => Some(b"http://example.com/resources".to_vec()),
            6 => Some(b"file://hostonly".to_vec()),
            7 => Some(b"file:///%zz/%E2%82".to_vec()),
            8 => Some(vec![b'f', b'i', b'l', b'e', b':', 0xc3, 0x28]),
            _ => Some(b"file:relative/path%s%n".to_vec()),
        };
        let callbacks_kind = if r.chance(0.9) { 0 } else { 1 + r.below(2) };
        let visible = r.pick(&[0, 1, 7]);
        let logging_on = r.chance(0.5);

        let sink = Box::new(Sink::default());
        let callbacks = Box::new(Callbacks {
            logger: if callbacks_kind == 2 {
                None
            } else {
                Some(record_logger)
            },
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*sink as *const Sink as *mut c_void,
        });
        let cs = |b: &Option<Vec<u8>>| b.as_ref().map(|b| CString::new(b.clone()).unwrap());
        let (name_c, guid_c, res_c) = (cs(&name), cs(&guid_s), cs(&res));
        let p = |c: &Option<CString>| c.as_ref().map_or(std::ptr::null(), |c| c.as_ptr());
        let cb_ptr: *const Callbacks = if callbacks_kind == 1 {
            std::ptr::null()
        } else {
            &*callbacks
        };
        let expect = callbacks_kind == 0 && name_ok && guid_ok && ty == 1;
        self.begin(
            None,
            format!(
                "fmi2Instantiate(name {:?}, type {ty}, guid {:?}, resources {:?}, callbacks {}, visible {visible}, loggingOn {logging_on})",
                name.as_ref().map(|b| String::from_utf8_lossy(b).into_owned()),
                guid_s.as_ref().map(|b| String::from_utf8_lossy(b).into_owned()),
                res.as_ref().map(|b| String::from_utf8_lossy(b).into_owned()),
                ["ok", "NULL", "no logger"][callbacks_kind]
            ),
        );
        let c = unsafe {
            fmi2Instantiate(
                p(&name_c),
                ty,
                p(&guid_c),
                p(&res_c),
                cb_ptr,
                visible,
                logging_on as c_int,
            )
        };
        *self
            .stats
            .calls
            .entry(("fmi2Instantiate", if c.is_null() { ERROR } else { OK }))
            .or_default() += 1;
        let recs = sink.take();
        if c.is_null() {
            if expect {
                self.fail(format!("fmi2Instantiate returned NULL; log {recs:?}"));
            }
            if callbacks_kind == 0 && !recs.iter().any(|r| r.status == ERROR) {
                self.fail(format!(
                    "fmi2Instantiate returned NULL without saying why: {recs:?}"
                ));
            }
            return;
        }
        if !expect {
            unsafe { fmi2FreeInstance(c) };
            self.fail("fmi2Instantiate returned an instance where it must refuse".into());
        }
        if recs.iter().any(|r| r.status == ERROR) {
            self.fail(format!(
                "fmi2Instantiate succeeded but logged errors: {recs:?}"
            ));
        }
        if recs.iter().any(|r| r.format.as_deref() != Some("%s"))
            || (!logging_on && !recs.is_empty())
        {
            self.fail(format!(
                "fmi2Instantiate with loggingOn = {logging_on} logged {recs:?}"
            ));
        }
        self.created += 1;
        let name = String::from_utf8(name.unwrap()).unwrap();
        self.insts.push(Inst {
            fmu: Fmu { c, sink, callbacks },
            name,
            m: Snap::fresh(),
            log_on: [true, logging_on, logging_on, logging_on],
            no_restore_before: f64::NEG_INFINITY,
            states: HashMap::new(),
        });
    }

    fn op_free_instance(&mut self, i: usize) {
        self.begin(Some(i), "fmi2FreeInstance()".into());
        let inst = self.insts.swap_remove(i);
        self.dead.extend(inst.states.keys());
        drop(inst);
    }

    /// Any function with a NULL component or with a block that is not an instance.
    fn op_no_instance(&mut self) {
        let c: Comp = if self.rng.chance(0.5) {
            std::ptr::null_mut()
        } else {
            self.fake.as_mut_ptr() as Comp
        };
        let which = self.rng.below(31);
        self.begin(None, format!("function {which} with component {c:?}"));
        let mut vr = [1u32];
        let mut r = [0.0f64];
        let mut k = [0 as c_int];
        let mut s: [*const c_char; 1] = [std::ptr::null()];
        let mut st: *mut c_void = std::ptr::null_mut();
        let mut size = 0usize;
        let mut buf = [0 as c_char; 16];
        let (name, got): (&'static str, Status) = unsafe {
            match which {
                0 => (
                    "fmi2SetDebugLogging",
                    fmi2SetDebugLogging(c, 1, 0, std::ptr::null()),
                ),
                1 => (
                    "fmi2SetupExperiment",
                    fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
                ),
                2 => (
                    "fmi2EnterInitializationMode",
                    fmi2EnterInitializationMode(c),
                ),
                3 => ("fmi2ExitInitializationMode", fmi2ExitInitializationMode(c)),
                4 => ("fmi2Terminate", fmi2Terminate(c)),
                5 => ("fmi2Reset", fmi2Reset(c)),
                6 => (
                    "fmi2GetReal",
                    fmi2GetReal(c, vr.as_ptr(), 1, r.as_mut_ptr()),
                ),
                7 => (
                    "fmi2GetInteger",
                    fmi2GetInteger(c, vr.as_ptr(), 1, k.as_mut_ptr()),
                ),
                8 => (
                    "fmi2GetBoolean",
                    fmi2GetBoolean(c, vr.as_ptr(), 1, k.as_mut_ptr()),
                ),
                9 => (
                    "fmi2GetString",
                    fmi2GetString(c, vr.as_ptr(), 1, s.as_mut_ptr()),
                ),
                10 => ("fmi2SetReal", fmi2SetReal(c, vr.as_ptr(), 1, r.as_ptr())),
                11 => (
                    "fmi2SetInteger",
                    fmi2SetInteger(c, vr.as_ptr(), 1, k.as_ptr()),
                ),
                12 => (
                    "fmi2SetBoolean",
                    fmi2SetBoolean(c, vr.as_ptr(), 1, k.as_ptr()),
                ),
                13 => (
                    "fmi2SetString",
                    fmi2SetString(c, vr.as_mut_ptr(), 1, s.as_ptr()),
                ),
                14 => ("fmi2GetFMUstate", fmi2GetFMUstate(c, &mut st)),
                15 => ("fmi2SetFMUstate", fmi2SetFMUstate(c, st)),
                16 => ("fmi2FreeFMUstate", fmi2FreeFMUstate(c, &mut st)),
                17 => (
                    "fmi2SerializedFMUstateSize",
                    fmi2SerializedFMUstateSize(c, st, &mut size),
                ),
                18 => (
                    "fmi2SerializeFMUstate",
                    fmi2SerializeFMUstate(c, st, buf.as_mut_ptr(), 16),
                ),
                19 => (
                    "fmi2DeSerializeFMUstate",
                    fmi2DeSerializeFMUstate(c, buf.as_ptr(), 16, &mut st),
                ),
                20 => (
                    "fmi2GetDirectionalDerivative",
                    fmi2GetDirectionalDerivative(
                        c,
                        vr.as_ptr(),
                        1,
                        vr.as_ptr(),
                        1,
                        r.as_ptr(),
                        r.as_mut_ptr(),
                    ),
                ),
                21 => (
                    "fmi2SetRealInputDerivatives",
                    fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, k.as_ptr(), r.as_ptr()),
                ),
                22 => (
                    "fmi2GetRealOutputDerivatives",
                    fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, k.as_ptr(), r.as_mut_ptr()),
                ),
                23 => ("fmi2DoStep", fmi2DoStep(c, 0.0, 0.01, 0)),
                24 => ("fmi2CancelStep", fmi2CancelStep(c)),
                25 => ("fmi2GetStatus", fmi2GetStatus(c, 0, k.as_mut_ptr())),
                26 => ("fmi2GetRealStatus", fmi2GetRealStatus(c, 2, r.as_mut_ptr())),
                27 => (
                    "fmi2GetIntegerStatus",
                    fmi2GetIntegerStatus(c, 0, k.as_mut_ptr()),
                ),
                28 => (
                    "fmi2GetBooleanStatus",
                    fmi2GetBooleanStatus(c, 3, k.as_mut_ptr()),
                ),
                29 => (
                    "fmi2GetStringStatus",
                    fmi2GetStringStatus(c, 0, s.as_mut_ptr()),
                ),
                _ => {
                    fmi2FreeInstance(c);
                    ("fmi2FreeInstance", ERROR)
                }
            }
        };
        self.judge_no_instance(name, got);
        if self.fake.iter().any(|w| *w != 0) {
            self.fail(format!("{name} wrote into a block that is not an instance"));
        }
        if !st.is_null() || r[0] != 0.0 || k[0] != 0 || !s[0].is_null() || size != 0 {
            self.fail(format!("{name} without an instance wrote an output"));
        }
    }

    fn op_platform(&mut self) {
        self.begin(None, "fmi2GetTypesPlatform / fmi2GetVersion".into());
        let (p, v) = unsafe {
            (
                CStr::from_ptr(fmi2GetTypesPlatform()),
                CStr::from_ptr(fmi2GetVersion()),
            )
        };
        if p.to_bytes() != b"default" || v.to_bytes() != b"2.0" {
            self.fail(format!("platform {p:?}, version {v:?}"));
        }
    }

    // ------------------------------------------------------------ lifecycle

    fn op_setup(&mut self, i: usize) {
        let r = &mut self.rng;
        let any = r.f() * 10.0;
        let start = if r.chance(0.6) {
            0.0
        } else {
            r.pick(&[1.5, -2.0, 1e6, -0.0, f64::NAN, f64::INFINITY, any])
        };
        let stop_def = r.pick(&[0, 1, 1, 5]);
        let stop = r.pick(&[
            start + 100.0,
            start + 0.05,
            start,
            start - 1.0,
            f64::NAN,
            f64::INFINITY,
            start + 1e9,
        ]);
        let tol_def = r.pick(&[0, 1]);
        let tol = r.pick(&[1e-6, -1.0, f64::NAN]);
        let m = self.insts[i].m.clone();
        let illegal = !allowed(F::SetupExperiment, m.st);
        let valid = start.is_finite() && (stop_def == 0 || (stop.is_finite() && stop >= start));
        let want = if !illegal && valid {
            Want::Ok
        } else {
            Want::Err
        };
        self.begin(
            Some(i),
            format!(
                "fmi2SetupExperiment(tol {tol_def} {tol}, start {start}, stop {stop_def} {stop})"
            ),
        );
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2SetupExperiment(self.c(i), tol_def, tol, start, stop_def, stop) };
        self.judge(i, "fmi2SetupExperiment", got, want, illegal, en);
        if got == OK {
            let m = &mut self.insts[i].m;
            m.start = start;
            m.time = start;
            m.last_successful = start;
            m.stop = (stop_def != 0).then_some(stop);
        }
    }

    fn op_enter_init(&mut self, i: usize) {
        let illegal = !allowed(F::EnterInit, self.insts[i].m.st);
        self.begin(Some(i), "fmi2EnterInitializationMode()".into());
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2EnterInitializationMode(self.c(i)) };
        self.judge(
            i,
            "fmi2EnterInitializationMode",
            got,
            if illegal { Want::Err } else { Want::Ok },
            illegal,
            en,
        );
        if got == OK {
            self.insts[i].m.st = St::Init;
        }
    }

    fn op_exit_init(&mut self, i: usize) {
        let m = self.insts[i].m.clone();
        let illegal = !allowed(F::ExitInit, m.st);
        let want = if illegal {
            Want::Err
        } else if physics_safe(&m.vals) {
            Want::Ok
        } else {
            Want::OkOrErr
        };
        self.begin(
            Some(i),
            format!(
                "fmi2ExitInitializationMode() (safe values: {})",
                physics_safe(&m.vals)
            ),
        );
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2ExitInitializationMode(self.c(i)) };
        self.judge(i, "fmi2ExitInitializationMode", got, want, illegal, en);
        if got == OK {
            let m = &mut self.insts[i].m;
            m.st = St::StepComplete;
            m.time = m.start;
            m.last_successful = m.start;
            m.initialized = true;
            self.check_outputs_finite(i);
        }
    }

    fn op_terminate(&mut self, i: usize) {
        let illegal = !allowed(F::Terminate, self.insts[i].m.st);
        self.begin(Some(i), "fmi2Terminate()".into());
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2Terminate(self.c(i)) };
        self.judge(
            i,
            "fmi2Terminate",
            got,
            if illegal { Want::Err } else { Want::Ok },
            illegal,
            en,
        );
        if got == OK {
            self.insts[i].m.st = St::Terminated;
        }
    }

    fn op_reset(&mut self, i: usize) {
        let illegal = !allowed(F::Reset, self.insts[i].m.st);
        self.begin(Some(i), "fmi2Reset()".into());
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2Reset(self.c(i)) };
        self.judge(
            i,
            "fmi2Reset",
            got,
            if illegal { Want::Err } else { Want::Ok },
            illegal,
            en,
        );
        if got == OK {
            self.insts[i].m = Snap::fresh();
            self.insts[i].no_restore_before = f64::NEG_INFINITY;
        }
    }

    fn op_debug_logging(&mut self, i: usize) {
        let r = &mut self.rng;
        let on = r.pick(&[0, 1, 1, 3]);
        let n = if r.chance(0.3) { 0 } else { 1 + r.below(4) };
        let names: Vec<Option<Vec<u8>>> = (0..n)
            .map(|_| match r.below(12) {
                0 => None,
                1 => Some(b"bogus".to_vec()),
                2 => Some(b"logstatuserror".to_vec()),
                3 => Some(vec![0xff, b'l']),
                k => Some(CATEGORIES[k % 4].as_bytes().to_vec()),
            })
            .collect();
        let null_array = n > 0 && r.chance(0.1);
        let owned: Vec<Option<CString>> = names
            .iter()
            .map(|b| b.as_ref().map(|b| CString::new(b.clone()).unwrap()))
            .collect();
        let ptrs: Vec<*const c_char> = owned
            .iter()
            .map(|c| c.as_ref().map_or(std::ptr::null(), |c| c.as_ptr()))
            .collect();
        let inst = &self.insts[i];
        let illegal = !allowed(F::SetDebugLogging, inst.m.st);
        let idx: Vec<Option<usize>> = names
            .iter()
            .map(|b| {
                b.as_ref()
                    .and_then(|b| CATEGORIES.iter().position(|c| c.as_bytes() == &b[..]))
            })
            .collect();
        let valid = n == 0 || (!null_array && idx.iter().all(|x| x.is_some()));
        let want = if !illegal && valid {
            Want::Ok
        } else {
            Want::Err
        };
        let en = inst.log_on;
        self.begin(
            Some(i),
            format!(
                "fmi2SetDebugLogging({on}, {n}, {})",
                if null_array {
                    "NULL".into()
                } else {
                    format!(
                        "{:?}",
                        names
                            .iter()
                            .map(|b| b.as_ref().map(|b| String::from_utf8_lossy(b).into_owned()))
                            .collect::<Vec<_>>()
                    )
                }
            ),
        );
        let arr = if null_array || n == 0 && self.rng.chance(0.5) {
            std::ptr::null()
        } else {
            ptrs.as_ptr()
        };
        let got = unsafe { fmi2SetDebugLogging(self.c(i), on, n, arr) };
        self.judge(i, "fmi2SetDebugLogging", got, want, illegal, en);
        if got == OK {
            let l = &mut self.insts[i].log_on;
            if n == 0 {
                *l = [on != 0; 4];
            } else {
                for k in idx.into_iter().flatten() {
                    l[k] = on != 0;
                }
            }
        }
    }

    // ------------------------------------------------------------ values

    fn gen_vr(&mut self) -> u32 {
        if self.rng.chance(0.87) {
            self.rng.pick(VARIABLES).vr
        } else {
            self.rng
                .pick(&[0, 9, 31, 58, 99, 104, 216, 225, 300, 1 << 31, u32::MAX])
        }
    }

    fn gen_real(&mut self, vr: u32) -> f64 {
        let r = &mut self.rng;
        let v = index_of(vr).map(|i| &VARIABLES[i]);
        let lo = v.and_then(|v| v.min);
        let hi = v.and_then(|v| v.max);
        match r.below(20) {
            0..=7 => v.map_or(1.0, |v| r.pick(&safe_reals(v))),
            8..=12 => {
                let a = lo.unwrap_or(-100.0);
                let b = hi.unwrap_or(a.max(0.0) + 100.0);
                a + (b - a) * r.f()
            }
            13..=14 => match (lo, hi) {
                (Some(a), _) if r.chance(0.5) => a - 1e-9 * a.abs().max(1.0) - r.f(),
                (_, Some(b)) => b + 1e-9 * b.abs().max(1.0) + r.f(),
                (Some(a), None) => a - 1.0,
                (None, None) => r.f() * 1e3 - 500.0,
            },
            15 => f64::NAN,
            16 => r.pick(&[f64::INFINITY, f64::NEG_INFINITY]),
            _ => r.pick(&[
                0.0,
                -0.0,
                1e300,
                -1e300,
                5e-324,
                f64::MAX,
                f64::MIN_POSITIVE,
                -1.0,
            ]),
        }
    }

    fn gen_int(&mut self, vr: u32) -> i32 {
        let r = &mut self.rng;
        let v = index_of(vr).map(|i| &VARIABLES[i]);
        // soil_model = 2 (the DEM) is kept out: the fuzzer runs the fast Bekker/Janosi model.
        let x = match (v.map(|v| v.ty), r.below(10)) {
            (Some(VarType::Enumeration(e)), 0..=5) => r.pick(
                &ENUMS
                    .iter()
                    .find(|t| t.name == e)
                    .unwrap()
                    .items
                    .iter()
                    .map(|it| it.1)
                    .collect::<Vec<_>>(),
            ),
            (Some(_), 0..=3) => match v.unwrap().start {
                Start::Integer(s) => s,
                _ => 1,
            },
            (_, 6..=7) => r.pick(&[i32::MIN, i32::MAX, -1, 0, 1025, 1_000_000]),
            _ => (r.f() * 2000.0) as i32 - 5,
        };
        if vr == 1 && x == 2 {
            1
        } else {
            x
        }
    }

    fn gen_string(&mut self) -> Option<Vec<u8>> {
        match self.rng.below(14) {
            0 => None,
            1 => Some(vec![]),
            2 => Some(b"nonsense".to_vec()),
            3 => Some(b"%s%s%n%x".to_vec()),
            4 => Some(b"resources/materials.txt#1311".to_vec()),
            5 => Some(vec![b'x'; 3000]),
            6 => Some(vec![0xff, 0xfe, b'1']),
            7 => Some(b"/nonexistent/file.txt#1311".to_vec()),
            8..=10 => Some(b"1311".to_vec()),
            _ => Some(b"1111".to_vec()),
        }
    }

    /// What the set call must do: Err(()) for a refusal, else the values to apply.
    fn predict_set(
        &self,
        i: usize,
        ty: VarType,
        vrs: &[u32],
        vals: &[Mv],
    ) -> Result<Vec<(usize, Mv)>, ()> {
        let st = self.insts[i].m.st;
        let mut staged = Vec::new();
        for (vr, x) in vrs.iter().zip(vals) {
            let k = index_of(*vr).ok_or(())?;
            let v = &VARIABLES[k];
            let type_ok = match (ty, v.ty) {
                (VarType::Integer, VarType::Enumeration(_)) => true,
                (a, b) => a == b,
            };
            if !type_ok || v.causality == Causality::Output {
                return Err(());
            }
            if v.causality == Causality::Parameter && !matches!(st, St::Instantiated | St::Init) {
                return Err(());
            }
            let num = match x {
                Mv::R(x) => Some(*x),
                Mv::I(x) => Some(*x as f64),
                _ => None,
            };
            if let Some(x) = num {
                if !x.is_finite()
                    || v.min.is_some_and(|lo| x < lo)
                    || v.max.is_some_and(|hi| x > hi)
                {
                    return Err(());
                }
                if let VarType::Enumeration(e) = v.ty {
                    if !ENUMS
                        .iter()
                        .find(|t| t.name == e)
                        .unwrap()
                        .items
                        .iter()
                        .any(|it| it.1 as f64 == x)
                    {
                        return Err(());
                    }
                }
            }
            staged.push((k, x.clone()));
        }
        Ok(staged)
    }

    fn op_set(&mut self, i: usize) {
        let kind = self.rng.pick(&[0, 0, 0, 1, 1, 2, 3, 3]);
        let n = self.rng.pick(&[0, 1, 1, 1, 2, 3, 4]);
        let vrs: Vec<u32> = (0..n).map(|_| self.gen_vr()).collect();
        let null_vr = n > 0 && self.rng.chance(0.04);
        let null_v = n > 0 && self.rng.chance(0.04);
        let empty_null = n == 0 && self.rng.chance(0.5);
        let vr_ptr = if null_vr || empty_null {
            std::ptr::null()
        } else {
            vrs.as_ptr()
        };
        let st = self.insts[i].m.st;
        let illegal = !allowed(F::Set, st);
        let en = self.insts[i].log_on;
        let (fname, ty, got, vals): (&'static str, VarType, Status, Result<Vec<Mv>, ()>);
        match kind {
            0 => {
                let v: Vec<f64> = vrs.iter().map(|vr| self.gen_real(*vr)).collect();
                self.begin(
                    Some(i),
                    format!("fmi2SetReal({vrs:?}{}, {v:?}{})", nul(null_vr), nul(null_v)),
                );
                let p = if null_v || empty_null {
                    std::ptr::null()
                } else {
                    v.as_ptr()
                };
                fname = "fmi2SetReal";
                ty = VarType::Real;
                got = unsafe { fmi2SetReal(self.c(i), vr_ptr, n, p) };
                vals = Ok(v.into_iter().map(Mv::R).collect());
            }
            1 => {
                let v: Vec<i32> = vrs.iter().map(|vr| self.gen_int(*vr)).collect();
                self.begin(
                    Some(i),
                    format!(
                        "fmi2SetInteger({vrs:?}{}, {v:?}{})",
                        nul(null_vr),
                        nul(null_v)
                    ),
                );
                let p = if null_v || empty_null {
                    std::ptr::null()
                } else {
                    v.as_ptr()
                };
                fname = "fmi2SetInteger";
                ty = VarType::Integer;
                got = unsafe { fmi2SetInteger(self.c(i), vr_ptr, n, p) };
                vals = Ok(v.into_iter().map(Mv::I).collect());
            }
            2 => {
                let v: Vec<c_int> = (0..n).map(|_| self.rng.pick(&[0, 1, 2, -1])).collect();
                self.begin(
                    Some(i),
                    format!(
                        "fmi2SetBoolean({vrs:?}{}, {v:?}{})",
                        nul(null_vr),
                        nul(null_v)
                    ),
                );
                let p = if null_v || empty_null {
                    std::ptr::null()
                } else {
                    v.as_ptr()
                };
                fname = "fmi2SetBoolean";
                ty = VarType::Boolean;
                got = unsafe { fmi2SetBoolean(self.c(i), vr_ptr, n, p) };
                vals = Ok(v.into_iter().map(|b| Mv::B(b != 0)).collect());
            }
            _ => {
                let v: Vec<Option<Vec<u8>>> = (0..n).map(|_| self.gen_string()).collect();
                let owned: Vec<Option<CString>> = v
                    .iter()
                    .map(|b| b.as_ref().map(|b| CString::new(b.clone()).unwrap()))
                    .collect();
                let ptrs: Vec<*const c_char> = owned
                    .iter()
                    .map(|c| c.as_ref().map_or(std::ptr::null(), |c| c.as_ptr()))
                    .collect();
                let shown: Vec<Option<String>> = v
                    .iter()
                    .map(|b| {
                        b.as_ref()
                            .map(|b| String::from_utf8_lossy(&b[..b.len().min(40)]).into_owned())
                    })
                    .collect();
                self.begin(
                    Some(i),
                    format!(
                        "fmi2SetString({vrs:?}{}, {shown:?}{})",
                        nul(null_vr),
                        nul(null_v)
                    ),
                );
                let p = if null_v || empty_null {
                    std::ptr::null()
                } else {
                    ptrs.as_ptr()
                };
                fname = "fmi2SetString";
                ty = VarType::String;
                got = unsafe { fmi2SetString(self.c(i), vr_ptr, n, p) };
                vals = v
                    .into_iter()
                    .map(|b| {
                        b.ok_or(())
                            .and_then(|b| String::from_utf8(b).map_err(|_| ()))
                            .map(Mv::S)
                    })
                    .collect();
            }
        }
        let predicted = if illegal || null_vr || null_v {
            Err(())
        } else {
            vals.and_then(|vals| self.predict_set(i, ty, &vrs, &vals))
        };
        let want = if predicted.is_ok() {
            Want::Ok
        } else {
            Want::Err
        };
        self.judge(i, fname, got, want, illegal, en);
        if let Ok(staged) = predicted {
            for (k, x) in staged {
                self.insts[i].m.vals[k] = x;
            }
        }
    }

    fn op_get(&mut self, i: usize) {
        let kind = self.rng.below(4);
        let n = self.rng.pick(&[0, 1, 1, 2, 3, 5, 8]);
        let vrs: Vec<u32> = (0..n).map(|_| self.gen_vr()).collect();
        let null_vr = n > 0 && self.rng.chance(0.04);
        let null_out = n > 0 && self.rng.chance(0.04);
        let vr_ptr = if null_vr {
            std::ptr::null()
        } else {
            vrs.as_ptr()
        };
        let m = self.insts[i].m.clone();
        let illegal = !allowed(F::Get, m.st);
        let en = self.insts[i].log_on;
        let want_ty = [
            VarType::Real,
            VarType::Integer,
            VarType::Boolean,
            VarType::String,
        ][kind];
        let idx: Option<Vec<usize>> = vrs
            .iter()
            .map(|vr| {
                index_of(*vr).filter(|k| match (want_ty, VARIABLES[*k].ty) {
                    (VarType::Integer, VarType::Enumeration(_)) => true,
                    (a, b) => a == b,
                })
            })
            .collect();
        let ok = !illegal && !null_vr && !null_out && idx.is_some();
        let want = if ok { Want::Ok } else { Want::Err };
        let fname = [
            "fmi2GetReal",
            "fmi2GetInteger",
            "fmi2GetBoolean",
            "fmi2GetString",
        ][kind];
        self.begin(
            Some(i),
            format!(
                "{fname}({vrs:?}{}{})",
                nul(null_vr),
                if null_out { ", NULL out" } else { "" }
            ),
        );
        const SENTINEL: u64 = 0x7ff4_dead_beef_0001;
        let got: Status;
        let mut read: Vec<Mv> = Vec::new();
        let untouched;
        unsafe {
            match kind {
                0 => {
                    let mut out = vec![f64::from_bits(SENTINEL); n];
                    let p = if null_out {
                        std::ptr::null_mut()
                    } else {
                        out.as_mut_ptr()
                    };
                    got = fmi2GetReal(self.c(i), vr_ptr, n, p);
                    untouched = out.iter().all(|x| x.to_bits() == SENTINEL);
                    read = out.into_iter().map(Mv::R).collect();
                }
                1 | 2 => {
                    let mut out = vec![i32::MIN + 7; n];
                    let p = if null_out {
                        std::ptr::null_mut()
                    } else {
                        out.as_mut_ptr()
                    };
                    got = if kind == 1 {
                        fmi2GetInteger(self.c(i), vr_ptr, n, p)
                    } else {
                        fmi2GetBoolean(self.c(i), vr_ptr, n, p)
                    };
                    untouched = out.iter().all(|x| *x == i32::MIN + 7);
                    read = out.into_iter().map(Mv::I).collect();
                }
                _ => {
                    let marker = c"sentinel".as_ptr();
                    let mut out = vec![marker; n];
                    let p = if null_out {
                        std::ptr::null_mut()
                    } else {
                        out.as_mut_ptr()
                    };
                    got = fmi2GetString(self.c(i), vr_ptr, n, p);
                    untouched = out.iter().all(|x| *x == marker);
                    if got == OK {
                        for q in &out {
                            if q.is_null() {
                                self.fail("fmi2GetString returned a NULL string".into());
                            }
                            read.push(Mv::S(
                                CStr::from_ptr(*q)
                                    .to_str()
                                    .unwrap_or("<not UTF-8>")
                                    .to_string(),
                            ));
                        }
                    }
                }
            }
        }
        self.judge(i, fname, got, want, illegal, en);
        if got != OK {
            if !untouched {
                self.fail(format!(
                    "{fname} returned an error but wrote into the output array"
                ));
            }
            return;
        }
        for (k, x) in idx.unwrap().into_iter().zip(read) {
            let v = &VARIABLES[k];
            if v.causality == Causality::Output {
                if let Mv::R(x) = x {
                    if !x.is_finite() {
                        self.fail(format!("{fname}: output {} = {x}", v.name));
                    }
                }
                continue;
            }
            let expect = &m.vals[k];
            let same = match (expect, &x) {
                (Mv::R(a), Mv::R(b)) => a.to_bits() == b.to_bits(),
                (Mv::I(a), Mv::I(b)) => a == b,
                (Mv::S(a), Mv::S(b)) => a == b,
                _ => false,
            };
            if !same {
                self.fail(format!(
                    "{fname}: {} reads {x:?}, the model holds {expect:?}",
                    v.name
                ));
            }
        }
    }

    fn check_outputs_finite(&mut self, i: usize) {
        let vrs = real_outputs();
        let mut out = vec![0.0; vrs.len()];
        let st = unsafe { fmi2GetReal(self.c(i), vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.insts[i].fmu.sink.clear();
        if st != OK {
            self.fail(format!("reading the outputs returned {}", status_name(st)));
        }
        if let Some((k, x)) = out.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            self.fail(format!("output vr {} = {x}", vrs[k]));
        }
    }

    fn raw_outputs(&mut self, i: usize) -> Vec<u64> {
        let vrs = real_outputs();
        let mut out = vec![0.0; vrs.len()];
        unsafe { fmi2GetReal(self.c(i), vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.insts[i].fmu.sink.clear();
        out.iter().map(|x| x.to_bits()).collect()
    }

    fn op_do_step(&mut self, i: usize) {
        let m = self.insts[i].m.clone();
        let tol = 1e-9 * m.time.abs().max(1.0);
        let r = &mut self.rng;
        let t = match r.below(20) {
            0..=12 => m.time,
            13 => m.time + tol * r.pick(&[0.01, -0.01, 0.5]),
            14 => m.time + tol * r.pick(&[100.0, -100.0, 1e6]),
            15 => r.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
            16 => 0.0,
            17 => m.time - 0.01,
            _ => r.f() * 3.0,
        };
        let h = match r.below(20) {
            0..=11 => r.pick(&[1e-3, 0.01, 0.01, 0.05]),
            12 => 0.0,
            13 => r.pick(&[-0.01, -0.0]),
            14 => r.pick(&[f64::NAN, f64::INFINITY]),
            15 => r.pick(&[1e-300, 5e-324]),
            16 => r.pick(&[1e9, f64::MAX]),
            _ => r.f(),
        };
        let no_prior = r.pick(&[0, 0, 1, 2]);
        let illegal = !allowed(F::DoStep, m.st);
        let args_ok = h.is_finite()
            && h > 0.0
            && t.is_finite()
            && (t - m.time).abs() <= tol
            && (t + h).is_finite()
            && m.stop
                .map_or(true, |stop| t + h <= stop + 1e-9 * stop.abs().max(1.0));
        let safe = physics_safe(&m.vals);
        let want = if illegal || !args_ok || !m.initialized {
            Want::Err
        } else if safe {
            Want::Ok
        } else {
            Want::OkOrErr
        };
        let before = (want == Want::OkOrErr).then(|| self.raw_outputs(i));
        self.begin(
            Some(i),
            format!(
                "fmi2DoStep({t:e}, {h:e}, {no_prior}) at time {:e}, safe values: {safe}",
                m.time
            ),
        );
        let en = self.insts[i].log_on;
        let got = unsafe { fmi2DoStep(self.c(i), t, h, no_prior) };
        self.judge(i, "fmi2DoStep", got, want, illegal, en);
        if got == OK {
            let inst = &mut self.insts[i];
            inst.m.time = t + h;
            inst.m.last_successful = t + h;
            if no_prior != 0 {
                inst.no_restore_before = t;
            }
            self.check_outputs_finite(i);
        } else if !illegal && args_ok && !m.initialized {
            // The model was never initialised (a state restored with its
            // call-sequence byte rewritten): the documented fatal step error.
            self.insts[i].m.st = St::Error;
        } else if let Some(before) = before {
            if self.raw_outputs(i) != before {
                self.fail("a refused step changed the outputs".into());
            }
        }
    }

    // ------------------------------------------------------------ FMU states

    /// A state pointer for a call: one of this instance's (most often), NULL,
    /// a freed one, another instance's, or an address that is no state at all.
    fn gen_handle(&mut self, i: usize, p_own: f64) -> *mut c_void {
        let own: Vec<usize> = self.insts[i].states.keys().copied().collect();
        if !own.is_empty() && self.rng.chance(p_own) {
            let mut own = own;
            own.sort_unstable();
            return self.rng.pick(&own) as *mut c_void;
        }
        match self.rng.below(4) {
            0 => std::ptr::null_mut(),
            1 if !self.dead.is_empty() => self.rng.pick(&self.dead) as *mut c_void,
            2 => {
                let mut others: Vec<usize> = self
                    .insts
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| *k != i)
                    .flat_map(|(_, x)| x.states.keys().copied())
                    .collect();
                others.sort_unstable();
                if others.is_empty() {
                    std::ptr::null_mut()
                } else {
                    self.rng.pick(&others) as *mut c_void
                }
            }
            _ => self.fake.as_mut_ptr() as *mut c_void,
        }
    }

    fn op_get_state(&mut self, i: usize) {
        let null_s = self.rng.chance(0.05);
        let init = if self.rng.chance(0.5) {
            std::ptr::null_mut()
        } else {
            self.gen_handle(i, 0.6)
        };
        let m = self.insts[i].m.clone();
        let illegal = !allowed(F::FmuState, m.st);
        let want = if illegal || null_s {
            Want::Err
        } else {
            Want::Ok
        };
        self.begin(
            Some(i),
            format!(
                "fmi2GetFMUstate({})",
                if null_s {
                    "NULL".into()
                } else {
                    format!("&{init:?}")
                }
            ),
        );
        let en = self.insts[i].log_on;
        let mut s = init;
        let got = unsafe {
            fmi2GetFMUstate(
                self.c(i),
                if null_s { std::ptr::null_mut() } else { &mut s },
            )
        };
        self.judge(i, "fmi2GetFMUstate", got, want, illegal, en);
        if got != OK {
            if s != init {
                self.fail("a refused fmi2GetFMUstate changed the state pointer".into());
            }
            return;
        }
        let owned = self.insts[i].states.contains_key(&(init as usize));
        if owned && s != init {
            self.fail(
                "fmi2GetFMUstate with one of its own states did not update it in place".into(),
            );
        }
        if !owned && (s.is_null() || self.insts[i].states.contains_key(&(s as usize))) {
            self.fail(format!(
                "fmi2GetFMUstate gave {s:?}, which is NULL or already a live state"
            ));
        }
        self.insts[i].states.insert(s as usize, m);
    }

    fn op_set_state(&mut self, i: usize) {
        let s = self.gen_handle(i, 0.85);
        let inst = &self.insts[i];
        let illegal = !allowed(F::FmuState, inst.m.st);
        let snap = inst.states.get(&(s as usize)).cloned();
        let want = if !illegal && snap.is_some() {
            Want::Ok
        } else {
            Want::Err
        };
        let en = inst.log_on;
        let nrb = inst.no_restore_before;
        self.begin(
            Some(i),
            format!(
                "fmi2SetFMUstate({s:?}) -> {:?}",
                snap.as_ref().map(|s| (s.st, s.time))
            ),
        );
        let got = unsafe { fmi2SetFMUstate(self.c(i), s) };
        let recs = self.insts[i].fmu.sink.take();
        let warned = recs.iter().any(|r| {
            r.status == WARNING
                && r.message
                    .as_deref()
                    .unwrap_or("")
                    .contains("noSetFMUStatePriorToCurrentPoint")
        });
        self.insts[i].fmu.sink.records.lock().unwrap().extend(recs);
        self.judge(i, "fmi2SetFMUstate", got, want, illegal, en);
        if let (OK, Some(snap)) = (got, snap) {
            let older = snap.time < nrb;
            if warned != (older && en[1]) {
                self.fail(format!(
                    "restoring t = {} after a promise at t = {nrb}: warning logged {warned}, expected {}",
                    snap.time,
                    older && en[1]
                ));
            }
            self.insts[i].m = snap;
            self.insts[i].no_restore_before = f64::NEG_INFINITY;
        }
    }

    fn op_free_state(&mut self, i: usize) {
        let null_s = self.rng.chance(0.05);
        let init = self.gen_handle(i, 0.8);
        let inst = &self.insts[i];
        let illegal = !allowed(F::FmuState, inst.m.st);
        let owned = inst.states.contains_key(&(init as usize));
        let want = if illegal || !(null_s || init.is_null() || owned) {
            Want::Err
        } else {
            Want::Ok
        };
        let en = inst.log_on;
        self.begin(
            Some(i),
            format!(
                "fmi2FreeFMUstate({})",
                if null_s {
                    "NULL".into()
                } else {
                    format!("&{init:?}")
                }
            ),
        );
        let mut s = init;
        let got = unsafe {
            fmi2FreeFMUstate(
                self.c(i),
                if null_s { std::ptr::null_mut() } else { &mut s },
            )
        };
        self.judge(i, "fmi2FreeFMUstate", got, want, illegal, en);
        if got == OK && owned && !null_s {
            if !s.is_null() {
                self.fail("fmi2FreeFMUstate did not set the pointer to NULL".into());
            }
            self.insts[i].states.remove(&(init as usize));
            self.dead.push(init as usize);
        } else if s != init {
            self.fail("fmi2FreeFMUstate changed a pointer it did not free".into());
        }
    }

    /// The serialised size of one of our states, asked quietly.
    fn true_size(&mut self, i: usize, s: *mut c_void) -> Option<usize> {
        let inst = &self.insts[i];
        if !inst.states.contains_key(&(s as usize)) {
            return None;
        }
        let mut n = 0usize;
        let st = unsafe { fmi2SerializedFMUstateSize(inst.fmu.c, s, &mut n) };
        inst.fmu.sink.clear();
        if st != OK || n == 0 {
            self.fail(format!(
                "fmi2SerializedFMUstateSize of a live state returned {} and {n}",
                status_name(st)
            ));
        }
        Some(n)
    }

    fn op_size(&mut self, i: usize) {
        let s = self.gen_handle(i, 0.8);
        let null_size = self.rng.chance(0.1);
        let inst = &self.insts[i];
        let illegal = !allowed(F::FmuState, inst.m.st);
        let owned = inst.states.contains_key(&(s as usize));
        let want = if !illegal && owned && !null_size {
            Want::Ok
        } else {
            Want::Err
        };
        let en = inst.log_on;
        self.begin(
            Some(i),
            format!(
                "fmi2SerializedFMUstateSize({s:?}, {})",
                if null_size { "NULL" } else { "&n" }
            ),
        );
        let mut n = usize::MAX;
        let got = unsafe {
            fmi2SerializedFMUstateSize(
                self.c(i),
                s,
                if null_size {
                    std::ptr::null_mut()
                } else {
                    &mut n
                },
            )
        };
        self.judge(i, "fmi2SerializedFMUstateSize", got, want, illegal, en);
        if (got == OK) != (n != usize::MAX) || (got == OK && n < 48) {
            self.fail(format!(
                "fmi2SerializedFMUstateSize returned {} with size {n}",
                status_name(got)
            ));
        }
    }

    fn op_serialize(&mut self, i: usize) {
        let s = self.gen_handle(i, 0.85);
        let size = self.true_size(i, s);
        let n = size.unwrap_or(64);
        let (len, null_buf) = match self.rng.below(10) {
            0 => (n + 1, false),
            1 => (n - 1, false),
            2 => (0, true),
            3 => (n, true),
            _ => (n, false),
        };
        let inst = &self.insts[i];
        let illegal = !allowed(F::FmuState, inst.m.st);
        let snap = inst.states.get(&(s as usize)).cloned();
        let want = if !illegal && snap.is_some() && !null_buf && len == n {
            Want::Ok
        } else {
            Want::Err
        };
        let en = inst.log_on;
        self.begin(
            Some(i),
            format!(
                "fmi2SerializeFMUstate({s:?}, {}, {len}) (needs {size:?})",
                if null_buf { "NULL" } else { "buf" }
            ),
        );
        let mut buf = vec![0xa5u8; len.max(1)];
        let p = if null_buf {
            std::ptr::null_mut()
        } else {
            buf.as_mut_ptr() as *mut c_char
        };
        let got = unsafe { fmi2SerializeFMUstate(self.c(i), s, p, len) };
        self.judge(i, "fmi2SerializeFMUstate", got, want, illegal, en);
        if got != OK {
            if buf.iter().any(|b| *b != 0xa5) {
                self.fail("a refused fmi2SerializeFMUstate wrote into the buffer".into());
            }
            return;
        }
        let snap = snap.unwrap();
        buf.truncate(len);
        if &buf[..8] != MAGIC || &buf[8..16] != KIND {
            self.fail(format!("serialised state starts with {:?}", &buf[..16]));
        }
        let (at, plen) = layout(&buf);
        if at + plen + 8 != buf.len() || buf[machine_offset(&buf)] != snap.st.index() {
            self.fail("serialised state does not have the layout this fuzzer rewrites".into());
        }
        self.blobs.push((buf, snap));
        if self.blobs.len() > 12 {
            let k = self.rng.below(self.blobs.len());
            self.blobs.swap_remove(k);
        }
    }

    /// A blob for fmi2DeSerializeFMUstate and the snapshot it must give (None:
    /// it must be refused).
    fn gen_blob(&mut self) -> (String, Vec<u8>, Option<Snap>) {
        let r = &mut self.rng;
        if self.blobs.is_empty() || r.chance(0.1) {
            let n = r.pick(&[0, 1, 7, 24, 100, 1000]);
            let mut b = r.bytes(n);
            if n >= 16 && r.chance(0.5) {
                b[..8].copy_from_slice(MAGIC);
                b[8..16].copy_from_slice(KIND);
            }
            return (format!("{n} random bytes"), b, None);
        }
        let (blob, snap) = r.pick(&self.blobs);
        let mut b = blob.clone();
        let (at, plen) = layout(&b);
        match r.below(16) {
            0..=4 => ("a real blob".into(), b, Some(snap)),
            5 => {
                let k = r.below(b.len());
                b.truncate(k);
                (format!("truncated to {k}"), b, None)
            }
            6 => {
                let k = r.below(b.len());
                let bit = r.below(8);
                b[k] ^= 1 << bit;
                (format!("bit {bit} of byte {k} flipped"), b, None)
            }
            7 => {
                b.push(r.byte());
                ("one byte appended".into(), b, None)
            }
            // Reaches the states no call sequence of this FMU leads to
            // (StepFailed, StepCanceled, Error) and pairs a state with a model
            // that does not match it (StepComplete, never initialised).
            8..=11 => {
                let x = if r.chance(0.6) {
                    r.pick(&[1, 2, 5, 7, 8, 9, 10])
                } else {
                    r.below(256) as u8
                };
                let k = machine_offset(&b);
                b[k] = x;
                rechecksum(&mut b);
                let st = St::from_index(x);
                let snap = st.map(|st| Snap { st, ..snap });
                (
                    format!("call-sequence byte set to {x}, checksum fixed"),
                    b,
                    snap,
                )
            }
            12 => {
                b[16] = b[16].wrapping_add(1);
                rechecksum(&mut b);
                ("format version changed, checksum fixed".into(), b, None)
            }
            13 => {
                let k = 24 + r.below(at - 8 - 24);
                b[k] = if b[k] == b'a' { b'b' } else { b'a' };
                rechecksum(&mut b);
                ("another FMU's GUID, checksum fixed".into(), b, None)
            }
            14 => {
                b[8] = b'X';
                rechecksum(&mut b);
                ("another kind, checksum fixed".into(), b, None)
            }
            _ => {
                let k = at - 8;
                let wrong = (plen as u64).wrapping_add(r.pick(&[1u64, u64::MAX, 1 << 40]));
                b[k..k + 8].copy_from_slice(&wrong.to_le_bytes());
                rechecksum(&mut b);
                ("payload length changed, checksum fixed".into(), b, None)
            }
        }
    }

    fn op_deserialize(&mut self, i: usize) {
        let (what, blob, snap) = self.gen_blob();
        let null_s = self.rng.chance(0.04);
        let null_bytes = self.rng.chance(0.04);
        let init = if self.rng.chance(0.5) {
            std::ptr::null_mut()
        } else {
            self.gen_handle(i, 0.6)
        };
        let inst = &self.insts[i];
        let illegal = !allowed(F::FmuState, inst.m.st);
        let ok = !illegal && !null_s && !null_bytes && snap.is_some();
        let want = if ok { Want::Ok } else { Want::Err };
        let en = inst.log_on;
        self.begin(
            Some(i),
            format!(
                "fmi2DeSerializeFMUstate({what}{}, {} bytes, {})",
                if null_bytes { " as NULL" } else { "" },
                blob.len(),
                if null_s {
                    "NULL".into()
                } else {
                    format!("&{init:?}")
                }
            ),
        );
        let mut s = init;
        let bp = if null_bytes || blob.is_empty() && self.rng.chance(0.5) {
            std::ptr::null()
        } else {
            blob.as_ptr() as *const c_char
        };
        let got = unsafe {
            fmi2DeSerializeFMUstate(
                self.c(i),
                bp,
                blob.len(),
                if null_s { std::ptr::null_mut() } else { &mut s },
            )
        };
        self.judge(i, "fmi2DeSerializeFMUstate", got, want, illegal, en);
        if got != OK {
            if s != init {
                self.fail("a refused fmi2DeSerializeFMUstate changed the state pointer".into());
            }
            return;
        }
        let owned = self.insts[i].states.contains_key(&(init as usize));
        if owned && s != init {
            self.fail(
                "fmi2DeSerializeFMUstate into one of its own states did not update it in place"
                    .into(),
            );
        }
        if !owned && (s.is_null() || self.insts[i].states.contains_key(&(s as usize))) {
            self.fail(format!(
                "fmi2DeSerializeFMUstate gave {s:?}, which is NULL or already a live state"
            ));
        }
        self.insts[i].states.insert(s as usize, snap.unwrap());
    }

    // ------------------------------------------------------------ the rest

    fn op_unsupported(&mut self, i: usize) {
        let which = self.rng.below(4);
        let st = self.insts[i].m.st;
        let en = self.insts[i].log_on;
        let (f, name) = [
            (F::GetDirectionalDerivative, "fmi2GetDirectionalDerivative"),
            (F::SetRealInputDerivatives, "fmi2SetRealInputDerivatives"),
            (F::GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives"),
            (F::CancelStep, "fmi2CancelStep"),
        ][which];
        let illegal = !allowed(f, st);
        let vr = [self.gen_vr(), self.gen_vr()];
        let order = [1 as c_int, 0];
        let mut r = [1.0f64, 2.0];
        let null = self.rng.chance(0.5);
        let (pv, po, pr) = if null {
            (std::ptr::null(), std::ptr::null(), std::ptr::null_mut())
        } else {
            (vr.as_ptr(), order.as_ptr(), r.as_mut_ptr())
        };
        self.begin(
            Some(i),
            format!("{name}({vr:?}{})", if null { " as NULL" } else { "" }),
        );
        let got = unsafe {
            match which {
                0 => fmi2GetDirectionalDerivative(self.c(i), pv, 2, pv, 2, pr, pr),
                1 => fmi2SetRealInputDerivatives(self.c(i), pv, 2, po, pr),
                2 => fmi2GetRealOutputDerivatives(self.c(i), pv, 2, po, pr),
                _ => fmi2CancelStep(self.c(i)),
            }
        };
        self.judge(i, name, got, Want::Err, illegal, en);
        if r != [1.0, 2.0] {
            self.fail(format!("{name} wrote into its arguments"));
        }
    }

    fn op_status(&mut self, i: usize) {
        let which = self.rng.below(5);
        let kind = self.rng.pick(&[0, 1, 2, 3, 2, 3, -1, 99]);
        let null = self.rng.chance(0.1);
        let m = self.insts[i].m.clone();
        let en = self.insts[i].log_on;
        let illegal = !allowed(F::GetStatus, m.st);
        let name = [
            "fmi2GetStatus",
            "fmi2GetRealStatus",
            "fmi2GetIntegerStatus",
            "fmi2GetBooleanStatus",
            "fmi2GetStringStatus",
        ][which];
        let ok = !illegal && !null && ((which == 1 && kind == 2) || (which == 3 && kind == 3));
        self.begin(
            Some(i),
            format!("{name}({kind}{})", if null { ", NULL" } else { "" }),
        );
        let mut k: c_int = -77;
        let mut x = -77.0f64;
        let mut s: *const c_char = std::ptr::null();
        let got = unsafe {
            let c = self.c(i);
            match which {
                0 => fmi2GetStatus(c, kind, if null { std::ptr::null_mut() } else { &mut k }),
                1 => fmi2GetRealStatus(c, kind, if null { std::ptr::null_mut() } else { &mut x }),
                2 => {
                    fmi2GetIntegerStatus(c, kind, if null { std::ptr::null_mut() } else { &mut k })
                }
                3 => {
                    fmi2GetBooleanStatus(c, kind, if null { std::ptr::null_mut() } else { &mut k })
                }
                _ => fmi2GetStringStatus(c, kind, if null { std::ptr::null_mut() } else { &mut s }),
            }
        };
        self.judge(
            i,
            name,
            got,
            if ok { Want::Ok } else { Want::Err },
            illegal,
            en,
        );
        match (got, which) {
            (OK, 1) if x.to_bits() != m.last_successful.to_bits() => self.fail(format!(
                "fmi2LastSuccessfulTime = {x}, the model says {}",
                m.last_successful
            )),
            (OK, 3) if k != 0 => self.fail(format!(
                "fmi2Terminated = {k}: this FMU never asks to terminate"
            )),
            (OK, _) => {}
            _ if k != -77 || x != -77.0 || !s.is_null() => {
                self.fail(format!("a refused {name} wrote its output"))
            }
            _ => {}
        }
    }

    fn into_instances(self) -> (Vec<Inst>, Stats) {
        (self.insts, self.stats)
    }
}

fn nul(b: bool) -> &'static str {
    if b {
        " as NULL"
    } else {
        ""
    }
}

// ---------------------------------------------------------------- the valid sequence

/// Instantiated instance → setup, init with the Bekker/Janosi model, 30 steps
/// with varying slip and side slip, a rollback to step 10 and a replay;
/// returns every output after every step.
fn valid_sequence(f: &Fmu) -> Trace {
    let vin = [vr("v_travel"), vr("omega"), vr("slip_angle")];
    f.setup(0.0);
    f.enter_init();
    f.set_integer(&[vr("soil_model"), vr("drive_mode")], &[1, 1]);
    f.set_string(&[vr("material")], &["1311"]);
    f.set_real(&vin, &[0.08, 0.365, 0.0]);
    f.exit_init();
    let h = 0.01;
    let mut trace = Vec::new();
    let mut state: *mut c_void = std::ptr::null_mut();
    let input = |k: usize| [0.09 - 0.002 * k as f64, 0.365, 0.01 * (k % 7) as f64];
    for k in 0..30 {
        if k == 10 {
            assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut state) }, OK);
        }
        f.set_real(&vin, &input(k));
        f.do_step(k as f64 * h, h);
        let out = outputs_bits(f);
        for x in f.get_real(&real_outputs()) {
            assert!(x.is_finite(), "valid sequence: output {x}");
        }
        trace.push(out);
    }
    assert_eq!(
        unsafe { fmi2SetFMUstate(f.c, state) },
        OK,
        "{:?}",
        f.sink.take()
    );
    for k in 10..30 {
        f.set_real(&vin, &input(k));
        f.do_step(k as f64 * h, h);
        assert_eq!(
            outputs_bits(f),
            trace[k],
            "replay after a rollback differs at step {k}"
        );
    }
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut state) }, OK);
    f.terminate();
    trace
}

// ---------------------------------------------------------------- driver

fn seeds() -> Vec<u64> {
    match std::env::var("WHEELSOIL_FUZZ_SEEDS") {
        Ok(s) => s
            .split(',')
            .map(|x| {
                x.trim()
                    .parse()
                    .expect("WHEELSOIL_FUZZ_SEEDS: comma-separated integers")
            })
            .collect(),
        Err(_) => DEFAULT_SEEDS.to_vec(),
    }
}

fn calls() -> usize {
    std::env::var("WHEELSOIL_FUZZ_CALLS").map_or(DEFAULT_CALLS, |s| {
        s.parse().expect("WHEELSOIL_FUZZ_CALLS: an integer")
    })
}

/// One seed on its own thread, so that a hang is reported (with the call it
/// hangs in) instead of stalling the test run.
fn fuzz_seed(seed: u64, calls: usize, reference: Arc<Trace>) -> Stats {
    let progress = Arc::new(Mutex::new(String::new()));
    let (tx, rx) = mpsc::channel();
    let p = progress.clone();
    let worker = std::thread::Builder::new()
        .name(format!("fuzz-seed-{seed}"))
        .spawn(move || {
            let mut fz = Fuzz::new(seed, p);
            fz.run(calls);
            let seed = fz.seed;
            let (insts, stats) = fz.into_instances();
            // A valid sequence works afterwards, on every fuzzed instance once
            // reset (whatever state it was left in) and on a new one.
            for inst in insts {
                let st = unsafe { fmi2Reset(inst.fmu.c) };
                assert_eq!(
                    st, OK,
                    "seed {seed}: fmi2Reset of {} left in {:?}",
                    inst.name, inst.m.st
                );
                inst.fmu.sink.clear();
                let trace = valid_sequence(&inst.fmu);
                assert!(
                    trace == *reference,
                    "seed {seed}: the valid sequence on the reset {} differs from a fresh instance",
                    inst.name
                );
            }
            let fresh = Fmu::new("after", false);
            assert!(
                valid_sequence(&fresh) == *reference,
                "seed {seed}: the valid sequence on a new instance differs"
            );
            let _ = tx.send(stats);
        })
        .unwrap();
    match rx.recv_timeout(HANG) {
        Ok(stats) => {
            worker.join().unwrap();
            stats
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => match worker.join() {
            Err(e) => std::panic::resume_unwind(e),
            Ok(()) => unreachable!(),
        },
        Err(mpsc::RecvTimeoutError::Timeout) => {
            panic!(
                "fuzz seed {seed} hangs (over {HANG:?}) in: {}",
                progress.lock().unwrap()
            )
        }
    }
}

fn count(stats: &Stats, f: &str, st: Status) -> usize {
    stats.calls.get(&(f, st)).copied().unwrap_or(0)
}

#[test]
fn random_calls_agree_with_the_state_machine_and_a_valid_sequence_works_afterwards() {
    let reference = Arc::new(valid_sequence(&Fmu::new("reference", false)));
    let t0 = Instant::now();
    let mut total = Stats::default();
    let seeds = seeds();
    let n = calls();
    for &seed in &seeds {
        let s = fuzz_seed(seed, n, reference.clone());
        for (k, v) in s.calls {
            *total.calls.entry(k).or_default() += v;
        }
        for (k, v) in s.states {
            *total.states.entry(k).or_default() += v;
        }
        total.total += s.total;
    }
    eprintln!(
        "{} calls over {} seeds in {:.1} s; calls per state {:?}",
        total.total,
        seeds.len(),
        t0.elapsed().as_secs_f64(),
        total.states
    );
    for ((f, st), k) in &total.calls {
        eprintln!("  {f} {}: {k}", status_name(*st));
    }
    // The fuzzer must reach what it is meant to test; with the default seeds
    // and calls it does by a wide margin. A fuzzer that stopped reaching a
    // state or a path would otherwise pass vacuously.
    if seeds.len() * n >= 20_000 {
        for st in [
            St::Instantiated,
            St::Init,
            St::StepComplete,
            St::StepFailed,
            St::StepCanceled,
            St::Terminated,
            St::Error,
        ] {
            assert!(
                total.states.get(&st).copied().unwrap_or(0) >= 20,
                "only {:?} calls in {st:?}",
                total.states.get(&st)
            );
        }
        for (f, st, min) in [
            ("fmi2DoStep", OK, 1000),
            ("fmi2DoStep", ERROR, 500),
            ("fmi2ExitInitializationMode", OK, 100),
            ("fmi2ExitInitializationMode", ERROR, 50),
            ("fmi2SetReal", OK, 300),
            ("fmi2SetReal", ERROR, 300),
            ("fmi2SetInteger", OK, 50),
            ("fmi2SetString", OK, 50),
            ("fmi2GetReal", OK, 200),
            ("fmi2GetString", OK, 20),
            ("fmi2SetFMUstate", OK, 100),
            ("fmi2SerializeFMUstate", OK, 100),
            ("fmi2DeSerializeFMUstate", OK, 100),
            ("fmi2DeSerializeFMUstate", ERROR, 100),
            ("fmi2FreeFMUstate", OK, 50),
            ("fmi2Instantiate", OK, 20),
            ("fmi2Instantiate", ERROR, 10),
            ("fmi2GetRealStatus", OK, 20),
            ("fmi2Reset", OK, 50),
        ] {
            assert!(
                count(&total, f, st) >= min,
                "{f} returned {} only {} times",
                status_name(st),
                count(&total, f, st)
            );
        }
    }
}

// ---------------------------------------------------------------- crafted payloads

/// A serialised Bekker/Janosi state after a few filtered steps.
fn a_real_blob() -> Vec<u8> {
    let src = Fmu::new("source", false);
    src.setup(0.0);
    src.enter_init();
    src.set_real(&[vr("output.filter_window")], &[0.05]);
    src.exit_init();
    for k in 0..8 {
        src.do_step(k as f64 * 0.01, 0.01);
    }
    let mut s: *mut c_void = std::ptr::null_mut();
    let mut size = 0usize;
    unsafe {
        assert_eq!(fmi2GetFMUstate(src.c, &mut s), OK);
        assert_eq!(fmi2SerializedFMUstateSize(src.c, s, &mut size), OK);
        let mut b = vec![0u8; size];
        assert_eq!(
            fmi2SerializeFMUstate(src.c, s, b.as_mut_ptr() as *mut c_char, size),
            OK
        );
        b
    }
}

/// Whether a parameter or input value is one the setters accept.
fn acceptable(v: &Variable, x: f64) -> bool {
    let in_enum = match v.ty {
        VarType::Enumeration(e) => ENUMS
            .iter()
            .find(|t| t.name == e)
            .unwrap()
            .items
            .iter()
            .any(|it| it.1 as f64 == x),
        _ => true,
    };
    x.is_finite() && v.min.map_or(true, |m| x >= m) && v.max.map_or(true, |m| x <= m) && in_enum
}

/// Rewrites the payload of a real serialised state behind a fixed checksum,
/// 4000 times, and drives each one that decodes: deserialise, restore, read
/// every variable, step, exit initialization, terminate, free, reset. Returns
/// (decoded, restored, stepped) and, if `outputs_finite`, asserts that a
/// successful step gives finite outputs.
fn rewritten_payloads(outputs_finite: bool) -> (usize, usize, usize) {
    let blob = a_real_blob();
    let (at, plen) = layout(&blob);
    let mut rng = Rng(Lcg(0xb10b));
    let f = Fmu::new("target", true);
    let (mut decoded, mut restored, mut stepped) = (0, 0, 0);
    for iter in 0..4000 {
        let mut b = blob.clone();
        let what = match rng.below(4) {
            0 => {
                let k = at + rng.below(plen);
                b[k] = rng.byte();
                format!("byte {k} set to {}", b[k])
            }
            1 => {
                let k = at + rng.below(plen - 8);
                let x = rng.pick(&[f64::NAN, f64::INFINITY, -1e300, 1e300, -1.0, 0.0, 5e-324]);
                b[k..k + 8].copy_from_slice(&x.to_le_bytes());
                format!("bytes {k}.. set to {x:e}")
            }
            2 => {
                let k = at + rng.below(plen - 8);
                b[k..k + 8].copy_from_slice(&(u64::MAX - rng.below(4) as u64).to_le_bytes());
                format!("bytes {k}.. set to a huge length")
            }
            _ => {
                let n = 1 + rng.below(6);
                for _ in 0..n {
                    let k = at + rng.below(plen);
                    b[k] ^= 1 << rng.below(8);
                }
                format!("{n} bits flipped")
            }
        };
        rechecksum(&mut b);
        let ctx = format!("payload iteration {iter} ({what})");
        let mut st: *mut c_void = std::ptr::null_mut();
        let fatal = |name: &str, x: Status| {
            assert_ne!(
                x,
                FATAL,
                "{ctx}: {name} returned fmi2Fatal; log {:?}",
                f.sink.take()
            );
            x
        };
        unsafe {
            let got = fmi2DeSerializeFMUstate(f.c, b.as_ptr() as *const c_char, b.len(), &mut st);
            if fatal("fmi2DeSerializeFMUstate", got) != OK {
                continue;
            }
            decoded += 1;
            if fatal("fmi2SetFMUstate", fmi2SetFMUstate(f.c, st)) == OK {
                restored += 1;
                for v in VARIABLES {
                    let (mut x, mut i, mut p) = (0.0, 0, std::ptr::null());
                    let r = fatal("fmi2GetReal", fmi2GetReal(f.c, &v.vr, 1, &mut x));
                    let n = fatal("fmi2GetInteger", fmi2GetInteger(f.c, &v.vr, 1, &mut i));
                    fatal("fmi2GetString", fmi2GetString(f.c, &v.vr, 1, &mut p));
                    let value = if r == OK {
                        Some(x)
                    } else {
                        (n == OK).then_some(i as f64)
                    };
                    if let (Some(x), false) = (value, v.causality == Causality::Output) {
                        assert!(
                            acceptable(v, x),
                            "{ctx}: restored {} = {x}, which fmi2Set* refuses",
                            v.name
                        );
                    }
                }
                let mut t = 0.0;
                if fatal("fmi2GetRealStatus", fmi2GetRealStatus(f.c, 2, &mut t)) == OK
                    && fatal("fmi2DoStep", fmi2DoStep(f.c, t, 0.01, 0)) == OK
                {
                    stepped += 1;
                    let outs = real_outputs();
                    let mut x = vec![0.0; outs.len()];
                    fatal(
                        "fmi2GetReal",
                        fmi2GetReal(f.c, outs.as_ptr(), outs.len(), x.as_mut_ptr()),
                    );
                    if outputs_finite {
                        assert!(
                            x.iter().all(|x| x.is_finite()),
                            "{ctx}: outputs after a step {x:?}"
                        );
                    }
                }
                fatal(
                    "fmi2ExitInitializationMode",
                    fmi2ExitInitializationMode(f.c),
                );
                fatal("fmi2Terminate", fmi2Terminate(f.c));
            }
            fatal("fmi2FreeFMUstate", fmi2FreeFMUstate(f.c, &mut st));
            assert_eq!(fmi2Reset(f.c), OK, "{ctx}: fmi2Reset");
        }
        f.sink.clear();
    }
    f.sink.clear();
    assert!(
        valid_sequence(&f) == valid_sequence(&Fmu::new("reference", false)),
        "the valid sequence after the rewritten payloads differs"
    );
    (decoded, restored, stepped)
}

/// A state payload changed behind a valid checksum reaches the decoder:
/// whatever it decodes to, no call returns fmi2Fatal, hangs or crashes; a
/// state restored holds only parameter and input values fmi2Set* accepts
/// (the FMI layer checks them, regression: a NaN bekker.c, a negative
/// wheel.load were restored as they came); and a valid sequence works after
/// fmi2Reset.
#[test]
fn state_payloads_rewritten_behind_a_valid_checksum_never_crash_or_restore_refused_values() {
    let t0 = Instant::now();
    let (decoded, restored, stepped) = rewritten_payloads(false);
    eprintln!(
        "4000 rewritten payloads in {:.1} s: {decoded} decoded, {restored} restored, {stepped} stepped",
        t0.elapsed().as_secs_f64()
    );
    assert!(
        decoded > 500 && restored > 500 && stepped > 200,
        "{decoded} decoded, {restored} restored, {stepped} stepped"
    );
}

/// Regression (src/soil/mod.rs `restore_state` took any filter history and
/// scene that decoded, e.g. a NaN in the filter's history): NaN outputs after
/// restoring such a state and stepping. The model now checks what it restores.
#[test]
fn model_state_rewritten_behind_a_valid_checksum_gives_finite_outputs() {
    rewritten_payloads(true);
}

// ---------------------------------------------------------------- regressions

fn in_state(name: &str, st: St) -> Fmu {
    let f = Fmu::new(name, true);
    if st == St::Instantiated {
        return f;
    }
    f.setup(0.0);
    f.enter_init();
    if st == St::Init {
        return f;
    }
    f.exit_init();
    if st == St::Terminated {
        f.terminate();
    }
    f
}

fn errors(f: &Fmu) -> Vec<String> {
    f.sink
        .take()
        .into_iter()
        .filter(|r| r.status == ERROR)
        .filter_map(|r| r.message)
        .collect()
}

/// Regression: fmi2Set* with n > 0 and a NULL value array returned fmi2Error
/// before the state check and said nothing; now the wrong state is reported
/// as such, and in a right state the error names the NULL array.
#[test]
fn set_with_a_null_value_array_says_why() {
    let real = [vr("v_travel")];
    let int = [vr("drive_mode")];
    let string = [vr("material")];
    for st in [St::Init, St::StepComplete, St::Terminated] {
        let f = in_state("nullset", st);
        f.sink.clear();
        let calls: [(&str, Status); 4] = unsafe {
            [
                (
                    "fmi2SetReal",
                    fmi2SetReal(f.c, real.as_ptr(), 1, std::ptr::null()),
                ),
                (
                    "fmi2SetInteger",
                    fmi2SetInteger(f.c, int.as_ptr(), 1, std::ptr::null()),
                ),
                (
                    "fmi2SetBoolean",
                    fmi2SetBoolean(f.c, real.as_ptr(), 1, std::ptr::null()),
                ),
                (
                    "fmi2SetString",
                    fmi2SetString(f.c, string.as_ptr(), 1, std::ptr::null()),
                ),
            ]
        };
        let log = errors(&f);
        for (k, (name, got)) in calls.iter().enumerate() {
            assert_eq!(*got, ERROR, "{name} with NULL values in {st:?}");
            let want = if st == St::Terminated {
                format!("{name}: Illegal call sequence.")
            } else {
                format!("{name}: NULL array of values")
            };
            assert_eq!(log.get(k), Some(&want), "{name} in {st:?}: log {log:?}");
        }
        assert_eq!(log.len(), 4, "{log:?}");
        // Nothing changed: the next valid call works.
        if st != St::Terminated {
            f.set_real(&real, &[0.05]);
            assert_eq!(f.get_real(&real), [0.05]);
        }
    }
}

/// Regression: a step from a finite t by a finite h whose end overflowed to
/// +Inf was accepted; the FMU's time became infinite, and then every finite
/// communication point was "within the tolerance" of it.
#[test]
fn a_step_that_would_end_at_an_infinite_time_is_refused() {
    let f = in_state("overflow", St::StepComplete);
    f.do_step(0.0, f64::MAX);
    f.sink.clear();
    assert_eq!(unsafe { fmi2DoStep(f.c, f64::MAX, f64::MAX, 0) }, ERROR);
    let log = errors(&f);
    assert!(
        log.len() == 1 && log[0].contains("not a finite time"),
        "{log:?}"
    );
    let mut t = 0.0;
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, 2, &mut t) }, OK);
    assert_eq!(t, f64::MAX, "the refused step changed the time");
    assert_eq!(
        unsafe { fmi2DoStep(f.c, 1.0, 0.01, 0) },
        ERROR,
        "a step from t = 1 at time {t}"
    );
    // The instance is still usable at its time.
    f.do_step(f64::MAX, 1.0);
}

/// Regression (src/soil/mod.rs: `dem.wall_per_sim` = wall time / h): +Inf
/// after a step with a subnormal h, which is > 0 and so a valid step.
#[test]
fn wall_per_sim_is_finite_after_a_subnormal_step() {
    let f = in_state("subnormal", St::StepComplete);
    f.do_step(0.0, 5e-324);
    let x = f.get_real(&[vr("dem.wall_per_sim")])[0];
    assert!(x.is_finite(), "dem.wall_per_sim = {x}");
}

/// Regression (src/soil/mod.rs `Filter::push`): with a filter window, a
/// step ending at a time so large that end − window rounds to end dropped its
/// own sample and divided 0 by 0: NaN in the ten filtered outputs.
#[test]
fn filtered_outputs_are_finite_at_a_huge_time() {
    let f = Fmu::new("huge", true);
    f.setup(1e17);
    f.enter_init();
    f.set_real(&[vr("output.filter_window")], &[0.05]);
    f.exit_init();
    f.do_step(1e17, 0.01);
    let x = f.get_real(&deterministic_real_outputs());
    assert!(
        x.iter().all(|x| x.is_finite()),
        "outputs at t = 1e17 with a 0.05 s filter: {x:?}"
    );
}
