//! The instance, its call-sequence state machine and the generic entry points.

use super::ffi::*;
use super::state::Snapshot;
use super::model::{Causality, LogCategory, Model, Value, Values, VarType, Variable};
use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// Call-sequence states, as bits for the allowed-state masks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Machine {
    /// Before instantiation / after free (never observed on a live instance).
    StartAndEnd = 1 << 0,
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 1 << 1,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 1 << 2,
    /// Ready for fmi2DoStep.
    StepComplete = 1 << 5,
    /// An asynchronous step runs (never: steps are synchronous).
    StepInProgress = 1 << 6,
    /// A step returned fmi2Discard.
    StepFailed = 1 << 7,
    /// A step was cancelled (never).
    StepCanceled = 1 << 8,
    /// After fmi2Terminate.
    Terminated = 1 << 9,
    /// After an error the instance cannot recover from by itself.
    Error = 1 << 10,
}

impl Machine {
    fn from_bits(b: u32) -> Option<Machine> {
        use Machine::*;
        [StartAndEnd, Instantiated, InitializationMode, StepComplete, StepInProgress, StepFailed,
         StepCanceled, Terminated, Error]
            .into_iter()
            .find(|m| *m as u32 == b)
    }
    fn index(self) -> u8 {
        (self as u32).trailing_zeros() as u8
    }
    fn from_index(i: u8) -> Option<Machine> {
        if i >= 32 {
            return None;
        }
        Machine::from_bits(1u32 << i)
    }
    /// The state a restored FMU state may put an instance in: one of the live
    /// states an FMU state can be taken in (not StartAndEnd, not StepInProgress,
    /// which would leave an instance where no call, not even fmi2Reset, is allowed).
    fn restorable_from_index(i: u8) -> Option<Machine> {
        Machine::from_index(i).filter(|m| *m as u32 & MASK_FMU_STATE != 0)
    }
}

use Machine as S;
const ANY_LIVE: u32 = S::Instantiated as u32
    | S::InitializationMode as u32
    | S::StepComplete as u32
    | S::StepFailed as u32
    | S::StepCanceled as u32
    | S::Terminated as u32
    | S::Error as u32;
/// Allowed states of fmi2SetDebugLogging.
pub const MASK_SET_DEBUG_LOGGING: u32 = ANY_LIVE | S::StepInProgress as u32;
/// Allowed states of fmi2SetupExperiment.
pub const MASK_SETUP_EXPERIMENT: u32 = S::Instantiated as u32;
/// Allowed states of fmi2EnterInitializationMode.
pub const MASK_ENTER_INIT: u32 = S::Instantiated as u32;
/// Allowed states of fmi2ExitInitializationMode.
pub const MASK_EXIT_INIT: u32 = S::InitializationMode as u32;
/// Allowed states of fmi2Terminate.
pub const MASK_TERMINATE: u32 = S::StepComplete as u32 | S::StepFailed as u32;
/// Allowed states of fmi2Reset.
pub const MASK_RESET: u32 = ANY_LIVE;
/// Allowed states of fmi2Get{Real,Integer,Boolean,String}.
pub const MASK_GET: u32 = S::InitializationMode as u32
    | S::StepComplete as u32
    | S::StepFailed as u32
    | S::StepCanceled as u32
    | S::Terminated as u32
    | S::Error as u32;
/// Allowed states of fmi2Set{Real,Integer,Boolean,String}.
pub const MASK_SET: u32 =
    S::Instantiated as u32 | S::InitializationMode as u32 | S::StepComplete as u32;
/// Allowed states of the FMU-state functions.
pub const MASK_FMU_STATE: u32 = ANY_LIVE;
/// Allowed states of fmi2GetDirectionalDerivative.
pub const MASK_GET_DIRECTIONAL_DERIVATIVE: u32 = MASK_GET;
/// Allowed states of fmi2SetRealInputDerivatives.
pub const MASK_SET_REAL_INPUT_DERIVATIVES: u32 =
    S::Instantiated as u32 | S::InitializationMode as u32 | S::StepComplete as u32;
/// Allowed states of fmi2GetRealOutputDerivatives.
pub const MASK_GET_REAL_OUTPUT_DERIVATIVES: u32 = S::StepComplete as u32
    | S::StepFailed as u32
    | S::StepCanceled as u32
    | S::Terminated as u32
    | S::Error as u32;
/// Allowed states of fmi2DoStep.
pub const MASK_DO_STEP: u32 = S::StepComplete as u32;
/// Allowed states of fmi2CancelStep.
pub const MASK_CANCEL_STEP: u32 = S::StepInProgress as u32;
/// Allowed states of fmi2Get*Status.
pub const MASK_GET_STATUS: u32 = S::StepComplete as u32
    | S::StepInProgress as u32
    | S::StepFailed as u32
    | S::Terminated as u32;

const INSTANCE_MAGIC: u64 = 0x5753_4f49_4c46_4d55;

/// Log categories as modelDescription.xml lists them, in [`LogCategory`] order.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    ("logStatusError", "Errors: bad input, illegal calls, failed steps"),
    ("logStatusWarning", "Warnings"),
    ("logEvents", "Initialization, mode changes, progress of long runs"),
    ("logDebug", "Debug detail of the FMI layer and the model"),
];

fn cat_index(c: LogCategory) -> usize {
    match c {
        LogCategory::Error => 0,
        LogCategory::Warning => 1,
        LogCategory::Event => 2,
        LogCategory::Debug => 3,
    }
}

/// The master's logger and what it wants to hear.
pub struct Logger {
    name: CString,
    env: *mut c_void,
    callback: Option<Fmi2CallbackLogger>,
    enabled: [bool; 4],
}

impl Logger {
    /// Log `msg`, if its category is enabled, always through a `"%s"` format so a
    /// `%` in the message is never read as a conversion.
    pub fn log(&self, cat: LogCategory, msg: &str) {
        if !self.is_enabled(cat) {
            return;
        }
        let Some(cb) = self.callback else { return };
        let status = match cat {
            LogCategory::Error => ERROR,
            LogCategory::Warning => WARNING,
            _ => OK,
        };
        let cname = CString::new(LOG_CATEGORIES[cat_index(cat)].0).unwrap();
        let cmsg = CString::new(msg.replace('\0', " ")).unwrap();
        unsafe {
            cb(self.env, self.name.as_ptr(), status, cname.as_ptr(), c"%s".as_ptr(), cmsg.as_ptr());
        }
    }
}

impl Logger {
    /// Whether messages of `cat` reach the master (check before formatting a
    /// costly message).
    pub fn is_enabled(&self, cat: LogCategory) -> bool {
        self.callback.is_some() && self.enabled[cat_index(cat)]
    }
}

/// One FMU instance. Instances share nothing, so several may be stepped from
/// different threads at once.
pub struct Instance<M: Model> {
    magic: u64,
    logger: Logger,
    resources: Option<PathBuf>,
    machine: Machine,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    last_successful_time: f64,
    terminate_requested: bool,
    /// After a doStep with noSetFMUStatePriorToCurrentPoint, states older than
    /// this may not be restored.
    no_restore_before: f64,
    values: Values,
    index_of: HashMap<u32, usize>,
    model: M,
    states: Vec<*mut Snapshot>,
    string_out: Vec<CString>,
}

impl<M: Model> Instance<M> {
    fn table() -> &'static [Variable] {
        M::info().variables
    }

    fn log(&self, cat: LogCategory, msg: &str) {
        self.logger.log(cat, msg);
    }

    fn error(&self, msg: &str) -> Fmi2Status {
        self.log(LogCategory::Error, msg);
        ERROR
    }

    fn check(&self, fname: &str, mask: u32) -> Result<(), Fmi2Status> {
        if self.machine as u32 & mask == 0 {
            Err(self.error(&format!("{fname}: Illegal call sequence.")))
        } else {
            Ok(())
        }
    }

    fn lookup(&self, fname: &str, vr: u32, want: &[VarType]) -> Result<usize, String> {
        let i = *self
            .index_of
            .get(&vr)
            .ok_or_else(|| format!("{fname}: unknown value reference {vr}"))?;
        let v = &Self::table()[i];
        let ok = want.iter().any(|w| match (w, v.ty) {
            (VarType::Integer, VarType::Enumeration(_)) => true,
            (a, b) => *a == b,
        });
        if ok {
            Ok(i)
        } else {
            Err(format!(
                "{fname}: value reference {vr} is {} of type {:?}",
                v.name, v.ty
            ))
        }
    }

    fn check_settable(&self, fname: &str, i: usize) -> Result<(), String> {
        let v = &Self::table()[i];
        match v.causality {
            Causality::Output => Err(format!("{fname}: {} is an output and cannot be set", v.name)),
            Causality::Parameter
                if !matches!(self.machine, Machine::Instantiated | Machine::InitializationMode) =>
            {
                Err(format!(
                    "{fname}: parameter {} is fixed and cannot be set after initialization",
                    v.name
                ))
            }
            _ => Ok(()),
        }
    }

    fn check_range(fname: &str, i: usize, x: f64) -> Result<(), String> {
        let v = &Self::table()[i];
        if !x.is_finite() {
            return Err(format!("{fname}: {} = {x} is not finite", v.name));
        }
        if let Some(lo) = v.min {
            if x < lo {
                return Err(format!("{fname}: {} = {x} is below its minimum {lo}", v.name));
            }
        }
        if let Some(hi) = v.max {
            if x > hi {
                return Err(format!("{fname}: {} = {x} is above its maximum {hi}", v.name));
            }
        }
        if let VarType::Enumeration(name) = v.ty {
            let e = M::info().enums.iter().find(|e| e.name == name).expect("enum declared");
            if !e.items.iter().any(|it| it.1 as f64 == x) {
                let names: Vec<String> =
                    e.items.iter().map(|it| format!("{}={}", it.1, it.0)).collect();
                return Err(format!(
                    "{fname}: {} = {x} is not one of {}",
                    v.name,
                    names.join(", ")
                ));
            }
        }
        Ok(())
    }

    fn snapshot(&self) -> Result<Snapshot, String> {
        Ok(Snapshot {
            time: self.time,
            machine: self.machine.index(),
            start_time: self.start_time,
            stop_time: self.stop_time,
            last_successful_time: self.last_successful_time,
            values: self.values.clone(),
            model: self.model.save_state()?,
        })
    }

    fn owns_state(&self, s: *mut c_void) -> bool {
        self.states.iter().any(|p| *p as *mut c_void == s)
    }
}

impl<M: Model> Drop for Instance<M> {
    fn drop(&mut self) {
        for p in self.states.drain(..) {
            drop(unsafe { Box::from_raw(p) });
        }
        self.magic = 0;
    }
}

/// Run `f` on the instance behind `c` after the state check, catching panics.
unsafe fn with<M: Model>(
    c: Fmi2Component,
    fname: &str,
    mask: u32,
    f: impl FnOnce(&mut Instance<M>) -> Fmi2Status,
) -> Fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    let inst = &mut *(c as *mut Instance<M>);
    if inst.magic != INSTANCE_MAGIC {
        return ERROR;
    }
    if let Err(s) = inst.check(fname, mask) {
        return s;
    }
    let inst_ptr = inst as *mut Instance<M>;
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst_ptr))) {
        Ok(s) => s,
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            let inst = &mut *inst_ptr;
            inst.machine = Machine::Error;
            inst.log(LogCategory::Error, &format!("{fname}: internal error (panic): {msg}"));
            FATAL
        }
    }
}

fn guard<T>(default: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(default)
}

unsafe fn cstr<'a>(p: Fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

/// fmi2GetTypesPlatform.
pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate: NULL (with the reason logged where a logger exists) for
/// Model Exchange, a wrong GUID, missing callbacks or an empty name.
pub unsafe fn instantiate<M: Model>(
    name: Fmi2String,
    ty: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    callbacks: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    guard(std::ptr::null_mut(), || {
        if callbacks.is_null() {
            return std::ptr::null_mut();
        }
        let cb = *callbacks;
        let Some(logger_fn) = cb.logger else { return std::ptr::null_mut() };
        let name_s = cstr(name).unwrap_or("").to_string();
        let on = logging_on != 0;
        let logger = Logger {
            name: CString::new(name_s.clone()).unwrap_or_default(),
            env: cb.component_environment,
            callback: Some(logger_fn),
            enabled: [true, on, on, on],
        };
        let fail = |msg: String| {
            logger.log(LogCategory::Error, &format!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        };
        if name_s.is_empty() {
            return fail("instanceName is NULL or empty".into());
        }
        if ty != CO_SIMULATION {
            return fail(format!(
                "this FMU supports Co-Simulation only (fmuType = {ty}, 1 is fmi2CoSimulation)"
            ));
        }
        let expected = super::guid_of(M::info());
        match cstr(guid) {
            Some(g) if g == expected => {}
            g => return fail(format!("GUID {g:?} does not match this FMU's {expected}")),
        }
        let resources = match cstr(resource_location) {
            None | Some("") => {
                logger.log(LogCategory::Warning, "fmi2Instantiate: no fmuResourceLocation given; using built-in resources");
                None
            }
            Some(u) => match super::uri::file_uri_to_path(u) {
                Ok(p) if p.is_dir() => Some(p),
                Ok(p) => {
                    logger.log(LogCategory::Warning, &format!(
                        "fmi2Instantiate: fmuResourceLocation `{u}` names {}, which is not a folder; using built-in resources",
                        p.display()
                    ));
                    None
                }
                Err(e) => {
                    logger.log(LogCategory::Warning, &format!("fmi2Instantiate: {e}; using built-in resources"));
                    None
                }
            },
        };
        let table = M::info().variables;
        let index_of = table.iter().enumerate().map(|(i, v)| (v.vr, i)).collect();
        let inst = Box::new(Instance::<M> {
            magic: INSTANCE_MAGIC,
            model: M::new(resources.clone()),
            resources,
            logger,
            machine: Machine::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            terminate_requested: false,
            no_restore_before: f64::NEG_INFINITY,
            values: Values::from_table(table),
            index_of,
            states: Vec::new(),
            string_out: Vec::new(),
        });
        inst.log(LogCategory::Event, &format!("fmi2Instantiate: instance {name_s} created"));
        Box::into_raw(inst) as Fmi2Component
    })
}

/// fmi2FreeInstance: frees the instance and every FMU state it handed out.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component) {
    guard((), || {
        if c.is_null() {
            return;
        }
        let p = c as *mut Instance<M>;
        if (*p).magic != INSTANCE_MAGIC {
            return;
        }
        drop(Box::from_raw(p));
    })
}

/// fmi2SetDebugLogging: no categories = all of them.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi2Component,
    on: Fmi2Boolean,
    n: usize,
    cats: *const Fmi2String,
) -> Fmi2Status {
    with::<M>(c, "fmi2SetDebugLogging", MASK_SET_DEBUG_LOGGING, |inst| {
        let on = on != 0;
        if n == 0 {
            inst.logger.enabled = [on; 4];
            return OK;
        }
        if cats.is_null() {
            return inst.error("fmi2SetDebugLogging: categories is NULL");
        }
        let mut idx = Vec::new();
        for k in 0..n {
            let s = cstr(*cats.add(k)).unwrap_or("");
            match LOG_CATEGORIES.iter().position(|c| c.0 == s) {
                Some(i) => idx.push(i),
                None => {
                    return inst.error(&format!("fmi2SetDebugLogging: unknown log category `{s}`"))
                }
            }
        }
        for i in idx {
            inst.logger.enabled[i] = on;
        }
        OK
    })
}

/// fmi2SetupExperiment.
pub unsafe fn setup_experiment<M: Model>(
    c: Fmi2Component,
    _tol_def: Fmi2Boolean,
    _tol: f64,
    start: f64,
    stop_def: Fmi2Boolean,
    stop: f64,
) -> Fmi2Status {
    with::<M>(c, "fmi2SetupExperiment", MASK_SETUP_EXPERIMENT, |inst| {
        if !start.is_finite() {
            return inst.error(&format!("fmi2SetupExperiment: startTime {start} is not finite"));
        }
        if stop_def != 0 && !(stop.is_finite() && stop >= start) {
            return inst.error(&format!(
                "fmi2SetupExperiment: stopTime {stop} must be finite and >= startTime {start}"
            ));
        }
        inst.start_time = start;
        inst.time = start;
        inst.last_successful_time = start;
        inst.stop_time = (stop_def != 0).then_some(stop);
        OK
    })
}

/// fmi2EnterInitializationMode.
pub unsafe fn enter_initialization_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with::<M>(c, "fmi2EnterInitializationMode", MASK_ENTER_INIT, |inst| {
        inst.machine = Machine::InitializationMode;
        OK
    })
}

/// fmi2ExitInitializationMode: the model reads its parameters here; a bad set
/// of parameters is an error that leaves the instance in initialization mode,
/// so the master can correct it and try again.
pub unsafe fn exit_initialization_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with::<M>(c, "fmi2ExitInitializationMode", MASK_EXIT_INIT, |inst| {
        let logger = &inst.logger;
        let mut log = |cat: LogCategory, m: &str| logger.log(cat, m);
        let mut values = inst.values.clone();
        match inst.model.initialize(&mut values, inst.start_time, &mut log) {
            Ok(()) => {
                inst.values = values;
                inst.time = inst.start_time;
                inst.last_successful_time = inst.start_time;
                inst.machine = Machine::StepComplete;
                inst.log(LogCategory::Event, "fmi2ExitInitializationMode: initialized");
                OK
            }
            Err(e) => inst.error(&format!("fmi2ExitInitializationMode: {e}")),
        }
    })
}

/// fmi2Terminate.
pub unsafe fn terminate<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with::<M>(c, "fmi2Terminate", MASK_TERMINATE, |inst| {
        inst.machine = Machine::Terminated;
        OK
    })
}

/// fmi2Reset: back to the state right after fmi2Instantiate. FMU states handed
/// out before stay valid.
pub unsafe fn reset<M: Model>(c: Fmi2Component) -> Fmi2Status {
    with::<M>(c, "fmi2Reset", MASK_RESET, |inst| {
        inst.model = M::new(inst.resources.clone());
        inst.values = Values::from_table(Instance::<M>::table());
        inst.machine = Machine::Instantiated;
        inst.time = 0.0;
        inst.start_time = 0.0;
        inst.stop_time = None;
        inst.last_successful_time = 0.0;
        inst.terminate_requested = false;
        inst.no_restore_before = f64::NEG_INFINITY;
        OK
    })
}

macro_rules! getter {
    ($fn:ident, $name:literal, $t:ty, $want:expr, $conv:expr) => {
        #[doc = concat!($name, ".")]
        pub unsafe fn $fn<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, out: *mut $t) -> Fmi2Status {
            with::<M>(c, $name, MASK_GET, |inst| {
                if n > 0 && (vr.is_null() || out.is_null()) {
                    return inst.error(concat!($name, ": NULL array"));
                }
                let mut idx = Vec::with_capacity(n);
                for k in 0..n {
                    match inst.lookup($name, *vr.add(k), &$want) {
                        Ok(i) => idx.push(i),
                        Err(e) => return inst.error(&e),
                    }
                }
                #[allow(clippy::redundant_closure_call)]
                for (k, i) in idx.into_iter().enumerate() {
                    *out.add(k) = ($conv)(&inst.values.values[i]);
                }
                OK
            })
        }
    };
}

getter!(get_real, "fmi2GetReal", f64, [VarType::Real], |v: &Value| match v {
    Value::Real(x) => *x,
    _ => unreachable!(),
});
getter!(get_integer, "fmi2GetInteger", c_int, [VarType::Integer], |v: &Value| match v {
    Value::Integer(x) => *x,
    _ => unreachable!(),
});
getter!(get_boolean, "fmi2GetBoolean", Fmi2Boolean, [VarType::Boolean], |v: &Value| match v {
    Value::Boolean(x) => *x as c_int,
    _ => unreachable!(),
});

/// fmi2GetString: the strings stay valid until the next fmi2GetString call.
pub unsafe fn get_string<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, out: *mut Fmi2String) -> Fmi2Status {
    with::<M>(c, "fmi2GetString", MASK_GET, |inst| {
        if n > 0 && (vr.is_null() || out.is_null()) {
            return inst.error("fmi2GetString: NULL array");
        }
        let mut idx = Vec::with_capacity(n);
        for k in 0..n {
            match inst.lookup("fmi2GetString", *vr.add(k), &[VarType::String]) {
                Ok(i) => idx.push(i),
                Err(e) => return inst.error(&e),
            }
        }
        inst.string_out.clear();
        for i in &idx {
            let Value::String(s) = &inst.values.values[*i] else { unreachable!() };
            inst.string_out.push(CString::new(s.replace('\0', " ")).unwrap());
        }
        for (k, s) in inst.string_out.iter().enumerate() {
            *out.add(k) = s.as_ptr();
        }
        OK
    })
}

/// Validate all, then apply all: a refused call changes nothing.
unsafe fn set_values<M: Model>(
    c: Fmi2Component,
    fname: &'static str,
    vr: *const u32,
    n: usize,
    values_null: bool,
    want: VarType,
    read: impl Fn(usize) -> Result<Value, String>,
) -> Fmi2Status {
    // The state check comes first, so that a call in the wrong state always
    // says so; a NULL array is then an error that says which one.
    with::<M>(c, fname, MASK_SET, |inst| {
        if n > 0 && vr.is_null() {
            return inst.error(&format!("{fname}: NULL array of value references"));
        }
        if n > 0 && values_null {
            return inst.error(&format!("{fname}: NULL array of values"));
        }
        let mut staged = Vec::with_capacity(n);
        for k in 0..n {
            let r = (|| {
                let i = inst.lookup(fname, *vr.add(k), &[want])?;
                inst.check_settable(fname, i)?;
                let v = read(k).map_err(|e| format!("{fname}: {}: {e}", Instance::<M>::table()[i].name))?;
                match &v {
                    Value::Real(x) => Instance::<M>::check_range(fname, i, *x)?,
                    Value::Integer(x) => Instance::<M>::check_range(fname, i, *x as f64)?,
                    _ => {}
                }
                Ok::<_, String>((i, v))
            })();
            match r {
                Ok(iv) => staged.push(iv),
                Err(e) => return inst.error(&e),
            }
        }
        for (i, v) in staged {
            inst.values.values[i] = v;
            inst.values.set_by_user[i] = true;
        }
        OK
    })
}

/// fmi2SetReal: NaN/Inf, out-of-range values, outputs, unknown references and
/// parameters after initialization are refused.
pub unsafe fn set_real<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *const f64) -> Fmi2Status {
    set_values::<M>(c, "fmi2SetReal", vr, n, v.is_null(), VarType::Real, |k| Ok(Value::Real(*v.add(k))))
}

/// fmi2SetInteger (also enumerations).
pub unsafe fn set_integer<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *const c_int) -> Fmi2Status {
    set_values::<M>(c, "fmi2SetInteger", vr, n, v.is_null(), VarType::Integer, |k| Ok(Value::Integer(*v.add(k))))
}

/// fmi2SetBoolean.
pub unsafe fn set_boolean<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *const Fmi2Boolean) -> Fmi2Status {
    set_values::<M>(c, "fmi2SetBoolean", vr, n, v.is_null(), VarType::Boolean, |k| Ok(Value::Boolean(*v.add(k) != 0)))
}

/// fmi2SetString.
pub unsafe fn set_string<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *const Fmi2String) -> Fmi2Status {
    set_values::<M>(c, "fmi2SetString", vr, n, v.is_null(), VarType::String, |k| {
        let p = *v.add(k);
        if p.is_null() {
            return Err("NULL string".into());
        }
        CStr::from_ptr(p)
            .to_str()
            .map(|s| Value::String(s.to_string()))
            .map_err(|_| "string is not UTF-8".into())
    })
}

/// fmi2DoStep: `t` must be the current communication point, `h` finite and > 0.
/// A step the model refuses leaves the instance at `t` (non-fatal errors) or in
/// the error state (fatal ones).
pub unsafe fn do_step<M: Model>(c: Fmi2Component, t: f64, h: f64, no_prior: Fmi2Boolean) -> Fmi2Status {
    with::<M>(c, "fmi2DoStep", MASK_DO_STEP, |inst| {
        if !(h.is_finite() && h > 0.0) {
            return inst.error(&format!("fmi2DoStep: communicationStepSize {h} must be finite and > 0"));
        }
        let tol = 1e-9 * inst.time.abs().max(1.0);
        if !t.is_finite() || (t - inst.time).abs() > tol {
            return inst.error(&format!(
                "fmi2DoStep: currentCommunicationPoint {t} is not the FMU's time {}",
                inst.time
            ));
        }
        // Else the time becomes infinite, and every finite t is then within
        // the tolerance of it.
        if !(t + h).is_finite() {
            return inst.error(&format!("fmi2DoStep: the step from {t} by {h} ends at {}, not a finite time", t + h));
        }
        if let Some(stop) = inst.stop_time {
            if t + h > stop + 1e-9 * stop.abs().max(1.0) {
                return inst.error(&format!("fmi2DoStep: step to {} passes stopTime {stop}", t + h));
            }
        }
        let logger = &inst.logger;
        let mut log = |cat: LogCategory, m: &str| logger.log(cat, m);
        let mut values = inst.values.clone();
        match inst.model.do_step(&mut values, t, h, &mut log) {
            Ok(()) => {
                inst.values = values;
                inst.time = t + h;
                inst.last_successful_time = inst.time;
                if no_prior != 0 {
                    inst.no_restore_before = t;
                }
                if inst.logger.is_enabled(LogCategory::Debug) {
                    inst.log(LogCategory::Debug, &format!("fmi2DoStep: stepped from t = {t} by h = {h}"));
                }
                OK
            }
            Err(e) => {
                if e.fatal {
                    inst.machine = Machine::Error;
                }
                inst.error(&format!("fmi2DoStep at t = {t}: {}", e.message))
            }
        }
    })
}

/// fmi2GetFMUstate: a new snapshot, or an update of `*s` if it is one of ours.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi2Component, s: *mut *mut c_void) -> Fmi2Status {
    with::<M>(c, "fmi2GetFMUstate", MASK_FMU_STATE, |inst| {
        if s.is_null() {
            return inst.error("fmi2GetFMUstate: FMUstate pointer is NULL");
        }
        let snap = match inst.snapshot() {
            Ok(x) => x,
            Err(e) => return inst.error(&format!("fmi2GetFMUstate: {e}")),
        };
        if !(*s).is_null() && inst.owns_state(*s) {
            *(*s as *mut Snapshot) = snap;
        } else {
            let p = Box::into_raw(Box::new(snap));
            inst.states.push(p);
            *s = p as *mut c_void;
        }
        OK
    })
}

/// fmi2SetFMUstate: only states of this instance. A state older than a point
/// the master promised not to go back past is restored all the same, with a
/// warning in the log.
pub unsafe fn set_fmu_state<M: Model>(c: Fmi2Component, s: *mut c_void) -> Fmi2Status {
    with::<M>(c, "fmi2SetFMUstate", MASK_FMU_STATE, |inst| {
        if s.is_null() || !inst.owns_state(s) {
            return inst.error("fmi2SetFMUstate: not an FMU state of this instance");
        }
        let snap = &*(s as *const Snapshot);
        // Lenient, as most FMUs are: fmpy's doStep passes the promise by default,
        // so refusing would break every get/step/set rollback that does not know
        // the flag. The state is complete, so the restore is exact all the same.
        if snap.time < inst.no_restore_before {
            inst.log(LogCategory::Warning, &format!(
                "fmi2SetFMUstate: restoring the state at t = {} although fmi2DoStep at t = {} was told noSetFMUStatePriorToCurrentPoint = true; \
                 restored exactly (pass noSetFMUStatePriorToCurrentPoint = false to fmi2DoStep to silence this)",
                snap.time, inst.no_restore_before
            ));
        }
        apply_snapshot(inst, snap.clone(), "fmi2SetFMUstate")
    })
}

/// What a state must hold to be restored: a live call-sequence state, finite
/// times, and parameter and input values the setters would accept. A blob
/// with a valid checksum can still hold anything (rewritten on purpose, or
/// from a buggy master), and a NaN parameter restored would reach the model,
/// which trusts the FMI layer's checks. Outputs are the model's and are not
/// judged here. Checked where a state is deserialised and again where it is
/// restored.
fn check_snapshot<M: Model>(snap: &Snapshot) -> Result<(Machine, Values), String> {
    let machine = Machine::restorable_from_index(snap.machine)
        .ok_or_else(|| "state has an invalid call-sequence state".to_string())?;
    let times = [("time", snap.time), ("start time", snap.start_time), ("last successful time", snap.last_successful_time)];
    for (name, t) in times.into_iter().chain(snap.stop_time.map(|t| ("stop time", t))) {
        if !t.is_finite() {
            return Err(format!("state has a {name} of {t}"));
        }
    }
    let mut values = snap.values.clone();
    values.attach(Instance::<M>::table())?;
    for (i, (v, x)) in Instance::<M>::table().iter().zip(&values.values).enumerate() {
        let r = match (x, v.causality) {
            (Value::Real(x), Causality::Parameter | Causality::Input) => Instance::<M>::check_range("state", i, *x),
            (Value::Integer(x), Causality::Parameter | Causality::Input) => Instance::<M>::check_range("state", i, *x as f64),
            _ => Ok(()),
        };
        r.map_err(|e| format!("state holds a value the FMU would refuse ({e})"))?;
    }
    Ok((machine, values))
}

fn apply_snapshot<M: Model>(inst: &mut Instance<M>, snap: Snapshot, fname: &str) -> Fmi2Status {
    let (machine, values) = match check_snapshot::<M>(&snap) {
        Ok(x) => x,
        Err(e) => return inst.error(&format!("{fname}: {e}")),
    };
    if let Err(e) = inst.model.restore_state(&snap.model) {
        return inst.error(&format!("{fname}: {e}"));
    }
    inst.values = values;
    inst.machine = machine;
    inst.time = snap.time;
    inst.start_time = snap.start_time;
    inst.stop_time = snap.stop_time;
    inst.last_successful_time = snap.last_successful_time;
    inst.no_restore_before = f64::NEG_INFINITY;
    OK
}

/// fmi2FreeFMUstate.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi2Component, s: *mut *mut c_void) -> Fmi2Status {
    with::<M>(c, "fmi2FreeFMUstate", MASK_FMU_STATE, |inst| {
        if s.is_null() || (*s).is_null() {
            return OK;
        }
        match inst.states.iter().position(|p| *p as *mut c_void == *s) {
            Some(k) => {
                drop(Box::from_raw(inst.states.swap_remove(k)));
                *s = std::ptr::null_mut();
                OK
            }
            None => inst.error("fmi2FreeFMUstate: not an FMU state of this instance"),
        }
    })
}

unsafe fn state_bytes<M: Model>(inst: &Instance<M>, s: *mut c_void, fname: &str) -> Result<Vec<u8>, Fmi2Status> {
    if s.is_null() || !inst.owns_state(s) {
        return Err(inst.error(&format!("{fname}: not an FMU state of this instance")));
    }
    (*(s as *const Snapshot))
        .to_bytes(&super::guid_of(M::info()))
        .map_err(|e| inst.error(&format!("{fname}: {e}")))
}

/// fmi2SerializedFMUstateSize.
pub unsafe fn serialized_size<M: Model>(c: Fmi2Component, s: *mut c_void, size: *mut usize) -> Fmi2Status {
    with::<M>(c, "fmi2SerializedFMUstateSize", MASK_FMU_STATE, |inst| {
        if size.is_null() {
            return inst.error("fmi2SerializedFMUstateSize: size pointer is NULL");
        }
        match state_bytes(inst, s, "fmi2SerializedFMUstateSize") {
            Ok(b) => {
                *size = b.len();
                OK
            }
            Err(st) => st,
        }
    })
}

/// fmi2SerializeFMUstate: `size` must be what fmi2SerializedFMUstateSize gave.
pub unsafe fn serialize<M: Model>(c: Fmi2Component, s: *mut c_void, bytes: *mut c_char, size: usize) -> Fmi2Status {
    with::<M>(c, "fmi2SerializeFMUstate", MASK_FMU_STATE, |inst| {
        let b = match state_bytes(inst, s, "fmi2SerializeFMUstate") {
            Ok(b) => b,
            Err(st) => return st,
        };
        if bytes.is_null() || size != b.len() {
            return inst.error(&format!(
                "fmi2SerializeFMUstate: buffer of {size} bytes, state needs {}",
                b.len()
            ));
        }
        std::ptr::copy_nonoverlapping(b.as_ptr(), bytes as *mut u8, b.len());
        OK
    })
}

/// fmi2DeSerializeFMUstate: another format version, another FMU or garbage is
/// an error, never a crash.
pub unsafe fn deserialize<M: Model>(c: Fmi2Component, bytes: *const c_char, size: usize, s: *mut *mut c_void) -> Fmi2Status {
    with::<M>(c, "fmi2DeSerializeFMUstate", MASK_FMU_STATE, |inst| {
        if s.is_null() || (bytes.is_null() && size > 0) {
            return inst.error("fmi2DeSerializeFMUstate: NULL pointer");
        }
        let slice: &[u8] = if size == 0 { &[] } else { std::slice::from_raw_parts(bytes as *const u8, size) };
        let snap = match Snapshot::from_bytes(slice, &super::guid_of(M::info())) {
            Ok(x) => x,
            Err(e) => return inst.error(&format!("fmi2DeSerializeFMUstate: {e}")),
        };
        if let Err(e) = check_snapshot::<M>(&snap) {
            return inst.error(&format!("fmi2DeSerializeFMUstate: {e}"));
        }
        if !(*s).is_null() && inst.owns_state(*s) {
            *(*s as *mut Snapshot) = snap;
        } else {
            let p = Box::into_raw(Box::new(snap));
            inst.states.push(p);
            *s = p as *mut c_void;
        }
        OK
    })
}

/// An entry point this FMU does not support: fmi2Error with a log line.
pub unsafe fn unsupported<M: Model>(c: Fmi2Component, fname: &str, mask: u32) -> Fmi2Status {
    with::<M>(c, fname, mask, |inst| {
        inst.error(&format!("{fname}: not supported by this FMU (see modelDescription.xml capabilities)"))
    })
}

/// fmi2GetStatus: steps are synchronous, so there is never a pending step.
pub unsafe fn get_status<M: Model>(c: Fmi2Component, kind: c_int, _v: *mut c_int) -> Fmi2Status {
    with::<M>(c, "fmi2GetStatus", MASK_GET_STATUS, |inst| {
        inst.error(&format!(
            "fmi2GetStatus: status kind {kind} is not available: fmi2DoStep never returns fmi2Pending here"
        ))
    })
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime.
pub unsafe fn get_real_status<M: Model>(c: Fmi2Component, kind: c_int, v: *mut f64) -> Fmi2Status {
    with::<M>(c, "fmi2GetRealStatus", MASK_GET_STATUS, |inst| {
        if v.is_null() {
            return inst.error("fmi2GetRealStatus: NULL value pointer");
        }
        if kind != LAST_SUCCESSFUL_TIME {
            return inst.error(&format!("fmi2GetRealStatus: status kind {kind} is not a real status; use fmi2LastSuccessfulTime (2)"));
        }
        *v = inst.last_successful_time;
        OK
    })
}

/// fmi2GetIntegerStatus: FMI 2.0 defines no integer status.
pub unsafe fn get_integer_status<M: Model>(c: Fmi2Component, kind: c_int, _v: *mut c_int) -> Fmi2Status {
    with::<M>(c, "fmi2GetIntegerStatus", MASK_GET_STATUS, |inst| {
        inst.error(&format!("fmi2GetIntegerStatus: status kind {kind}: FMI 2.0 defines no integer status"))
    })
}

/// fmi2GetBooleanStatus: fmi2Terminated.
pub unsafe fn get_boolean_status<M: Model>(c: Fmi2Component, kind: c_int, v: *mut Fmi2Boolean) -> Fmi2Status {
    with::<M>(c, "fmi2GetBooleanStatus", MASK_GET_STATUS, |inst| {
        if v.is_null() {
            return inst.error("fmi2GetBooleanStatus: NULL value pointer");
        }
        if kind != TERMINATED {
            return inst.error(&format!("fmi2GetBooleanStatus: status kind {kind} is not a boolean status; use fmi2Terminated (3)"));
        }
        *v = inst.terminate_requested as c_int;
        OK
    })
}

/// fmi2GetStringStatus: there is never a pending step to describe.
pub unsafe fn get_string_status<M: Model>(c: Fmi2Component, kind: c_int, _v: *mut Fmi2String) -> Fmi2Status {
    with::<M>(c, "fmi2GetStringStatus", MASK_GET_STATUS, |inst| {
        inst.error(&format!("fmi2GetStringStatus: status kind {kind}: no asynchronous step is pending"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restored_state_cannot_be_start_and_end_or_step_in_progress() {
        assert_eq!(Machine::restorable_from_index(Machine::StartAndEnd.index()), None);
        assert_eq!(Machine::restorable_from_index(Machine::StepInProgress.index()), None);
        assert_eq!(Machine::restorable_from_index(11), None);
        assert_eq!(Machine::restorable_from_index(200), None);
        for m in [S::Instantiated, S::InitializationMode, S::StepComplete, S::StepFailed,
                  S::StepCanceled, S::Terminated, S::Error] {
            assert_eq!(Machine::restorable_from_index(m.index()), Some(m));
        }
    }
}
