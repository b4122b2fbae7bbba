//! The FMU's C interface as a C master sees it, for the tests that drive the
//! exported `fmi2*` symbols directly (fuzzer, threads, leaks).
//!
//! The entry points are declared here as `extern "C"` and resolved by the
//! linker against the `#[no_mangle]` symbols of the `wheelsoil` rlib: the
//! Rust items themselves live in a private module of `wheelsoil::soil`, and
//! calling the symbols tests the ABI a master uses.
//!
//! The logger is variadic in C and stable Rust cannot define a variadic
//! function, so it is declared with the message as a sixth `char *`: the FMU
//! always logs with the format `"%s"`, and on x86-64 and AArch64 Linux the first
//! variadic pointer argument travels where a sixth fixed one does.

#![allow(dead_code)]

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int, c_void};
use std::sync::Mutex;
use wheelsoil::fmi2::model::{Causality, VarType, Variable};
use wheelsoil::soil::variables::VARIABLES;

pub type Comp = *mut c_void;
pub type Status = c_int;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;

pub type Logger6 =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, *const c_char);

/// `fmi2CallbackFunctions` with the six-argument logger.
#[repr(C)]
pub struct Callbacks {
    pub logger: Option<Logger6>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub component_environment: *mut c_void,
}

extern "C" {
    pub fn fmi2GetTypesPlatform() -> *const c_char;
    pub fn fmi2GetVersion() -> *const c_char;
    pub fn fmi2SetDebugLogging(c: Comp, on: c_int, n: usize, cats: *const *const c_char) -> Status;
    pub fn fmi2Instantiate(
        name: *const c_char,
        ty: c_int,
        guid: *const c_char,
        res: *const c_char,
        cb: *const Callbacks,
        visible: c_int,
        logging: c_int,
    ) -> Comp;
    pub fn fmi2FreeInstance(c: Comp);
    pub fn fmi2SetupExperiment(c: Comp, tol_def: c_int, tol: f64, start: f64, stop_def: c_int, stop: f64) -> Status;
    pub fn fmi2EnterInitializationMode(c: Comp) -> Status;
    pub fn fmi2ExitInitializationMode(c: Comp) -> Status;
    pub fn fmi2Terminate(c: Comp) -> Status;
    pub fn fmi2Reset(c: Comp) -> Status;
    pub fn fmi2GetReal(c: Comp, vr: *const u32, n: usize, v: *mut f64) -> Status;
    pub fn fmi2GetInteger(c: Comp, vr: *const u32, n: usize, v: *mut c_int) -> Status;
    pub fn fmi2GetBoolean(c: Comp, vr: *const u32, n: usize, v: *mut c_int) -> Status;
    pub fn fmi2GetString(c: Comp, vr: *const u32, n: usize, v: *mut *const c_char) -> Status;
    pub fn fmi2SetReal(c: Comp, vr: *const u32, n: usize, v: *const f64) -> Status;
    pub fn fmi2SetInteger(c: Comp, vr: *const u32, n: usize, v: *const c_int) -> Status;
    pub fn fmi2SetBoolean(c: Comp, vr: *const u32, n: usize, v: *const c_int) -> Status;
    pub fn fmi2SetString(c: Comp, vr: *const u32, n: usize, v: *const *const c_char) -> Status;
    pub fn fmi2GetFMUstate(c: Comp, s: *mut *mut c_void) -> Status;
    pub fn fmi2SetFMUstate(c: Comp, s: *mut c_void) -> Status;
    pub fn fmi2FreeFMUstate(c: Comp, s: *mut *mut c_void) -> Status;
    pub fn fmi2SerializedFMUstateSize(c: Comp, s: *mut c_void, size: *mut usize) -> Status;
    pub fn fmi2SerializeFMUstate(c: Comp, s: *mut c_void, bytes: *mut c_char, size: usize) -> Status;
    pub fn fmi2DeSerializeFMUstate(c: Comp, bytes: *const c_char, size: usize, s: *mut *mut c_void) -> Status;
    pub fn fmi2GetDirectionalDerivative(
        c: Comp,
        u: *const u32,
        nu: usize,
        z: *const u32,
        nz: usize,
        dv: *const f64,
        dz: *mut f64,
    ) -> Status;
    pub fn fmi2SetRealInputDerivatives(c: Comp, vr: *const u32, n: usize, o: *const c_int, v: *const f64) -> Status;
    pub fn fmi2GetRealOutputDerivatives(c: Comp, vr: *const u32, n: usize, o: *const c_int, v: *mut f64) -> Status;
    pub fn fmi2DoStep(c: Comp, t: f64, h: f64, no_prior: c_int) -> Status;
    pub fn fmi2CancelStep(c: Comp) -> Status;
    pub fn fmi2GetStatus(c: Comp, k: c_int, v: *mut c_int) -> Status;
    pub fn fmi2GetRealStatus(c: Comp, k: c_int, v: *mut f64) -> Status;
    pub fn fmi2GetIntegerStatus(c: Comp, k: c_int, v: *mut c_int) -> Status;
    pub fn fmi2GetBooleanStatus(c: Comp, k: c_int, v: *mut c_int) -> Status;
    pub fn fmi2GetStringStatus(c: Comp, k: c_int, v: *mut *const c_char) -> Status;
}

/// One logger call.
#[derive(Debug, Clone)]
pub struct Record {
    pub instance: Option<String>,
    pub status: Status,
    pub category: Option<String>,
    pub format: Option<String>,
    pub message: Option<String>,
}

/// Where one instance's logger calls go (its `componentEnvironment`).
#[derive(Default)]
pub struct Sink {
    pub records: Mutex<Vec<Record>>,
}

impl Sink {
    pub fn take(&self) -> Vec<Record> {
        std::mem::take(&mut *self.records.lock().unwrap())
    }
    pub fn clear(&self) {
        self.records.lock().unwrap().clear();
    }
}

unsafe fn opt(p: *const c_char) -> Option<String> {
    (!p.is_null()).then(|| CStr::from_ptr(p).to_string_lossy().into_owned())
}

/// Records every call in the [`Sink`] behind `env`. Must not unwind: it is
/// called from C.
pub unsafe extern "C" fn record_logger(
    env: *mut c_void,
    name: *const c_char,
    status: Status,
    category: *const c_char,
    format: *const c_char,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    let sink = &*(env as *const Sink);
    let r = Record { instance: opt(name), status, category: opt(category), format: opt(format), message: opt(message) };
    if let Ok(mut v) = sink.records.lock() {
        v.push(r);
    }
}

/// A logger that drops everything (for tests that count allocations).
pub unsafe extern "C" fn null_logger(
    _env: *mut c_void,
    _name: *const c_char,
    _status: Status,
    _category: *const c_char,
    _format: *const c_char,
    _message: *const c_char,
) {
}

pub fn guid() -> CString {
    CString::new(wheelsoil::fmi2::guid_of(&wheelsoil::soil::variables::INFO)).unwrap()
}

pub fn var(name: &str) -> &'static Variable {
    VARIABLES.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}"))
}

pub fn vr(name: &str) -> u32 {
    var(name).vr
}

/// Value references of all real outputs, in table order.
pub fn real_outputs() -> Vec<u32> {
    VARIABLES.iter().filter(|v| v.causality == Causality::Output && v.ty == VarType::Real).map(|v| v.vr).collect()
}

/// Value references of all integer outputs, in table order.
pub fn integer_outputs() -> Vec<u32> {
    VARIABLES.iter().filter(|v| v.causality == Causality::Output && v.ty == VarType::Integer).map(|v| v.vr).collect()
}

/// An instance owned by a test: its callbacks and log sink live as long as it
/// does, and it is freed on drop.
pub struct Fmu {
    pub c: Comp,
    pub sink: Box<Sink>,
    pub callbacks: Box<Callbacks>,
}

// Instances share nothing (README, "FMI behaviour"): one may move to another thread.
unsafe impl Send for Fmu {}

impl Fmu {
    /// A Co-Simulation instance with the recording logger, no resource location.
    pub fn new(name: &str, logging_on: bool) -> Fmu {
        Fmu::with_logger(name, logging_on, record_logger)
    }

    pub fn with_logger(name: &str, logging_on: bool, logger: Logger6) -> Fmu {
        let sink = Box::new(Sink::default());
        let callbacks = Box::new(Callbacks {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*sink as *const Sink as *mut c_void,
        });
        let name = CString::new(name).unwrap();
        let c = unsafe {
            fmi2Instantiate(name.as_ptr(), 1, guid().as_ptr(), std::ptr::null(), &*callbacks, 0, logging_on as c_int)
        };
        assert!(!c.is_null(), "fmi2Instantiate failed: {:?}", sink.take());
        Fmu { c, sink, callbacks }
    }

    fn ok(&self, what: &str, st: Status) {
        assert_eq!(st, OK, "{what} returned {st}; log: {:?}", self.sink.take());
    }

    pub fn setup(&self, start: f64) {
        self.ok("fmi2SetupExperiment", unsafe { fmi2SetupExperiment(self.c, 0, 0.0, start, 0, 0.0) });
    }
    pub fn enter_init(&self) {
        self.ok("fmi2EnterInitializationMode", unsafe { fmi2EnterInitializationMode(self.c) });
    }
    pub fn exit_init(&self) {
        self.ok("fmi2ExitInitializationMode", unsafe { fmi2ExitInitializationMode(self.c) });
    }
    pub fn set_real(&self, vrs: &[u32], v: &[f64]) {
        assert_eq!(vrs.len(), v.len());
        self.ok("fmi2SetReal", unsafe { fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) });
    }
    pub fn set_integer(&self, vrs: &[u32], v: &[i32]) {
        assert_eq!(vrs.len(), v.len());
        self.ok("fmi2SetInteger", unsafe { fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) });
    }
    pub fn set_string(&self, vrs: &[u32], v: &[&str]) {
        assert_eq!(vrs.len(), v.len());
        let owned: Vec<CString> = v.iter().map(|s| CString::new(*s).unwrap()).collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
        self.ok("fmi2SetString", unsafe { fmi2SetString(self.c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) });
    }
    pub fn get_real(&self, vrs: &[u32]) -> Vec<f64> {
        let mut out = vec![0.0; vrs.len()];
        self.ok("fmi2GetReal", unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) });
        out
    }
    pub fn get_integer(&self, vrs: &[u32]) -> Vec<i32> {
        let mut out = vec![0; vrs.len()];
        self.ok("fmi2GetInteger", unsafe { fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) });
        out
    }
    pub fn do_step(&self, t: f64, h: f64) {
        let st = unsafe { fmi2DoStep(self.c, t, h, 0) };
        self.ok(&format!("fmi2DoStep({t}, {h})"), st);
    }
    pub fn terminate(&self) {
        self.ok("fmi2Terminate", unsafe { fmi2Terminate(self.c) });
    }
    pub fn reset(&self) {
        self.ok("fmi2Reset", unsafe { fmi2Reset(self.c) });
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// Every output after each step, as bit patterns.
pub type Trace = Vec<Vec<u64>>;

/// The real outputs that depend on the inputs only (not `dem.wall_per_sim`,
/// which is wall-clock time).
pub fn deterministic_real_outputs() -> Vec<u32> {
    let wall = vr("dem.wall_per_sim");
    real_outputs().into_iter().filter(|v| *v != wall).collect()
}

/// All outputs but the wall-clock one, as bit patterns.
pub fn outputs_bits(f: &Fmu) -> Vec<u64> {
    let mut bits: Vec<u64> = f.get_real(&deterministic_real_outputs()).iter().map(|x| x.to_bits()).collect();
    bits.extend(f.get_integer(&integer_outputs()).iter().map(|i| *i as u32 as u64));
    bits
}
