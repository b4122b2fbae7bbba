//! The life of an instance: fmi2Instantiate to fmi2FreeInstance, the mode
//! changes in between, fmi2Reset and fmi2SetDebugLogging.

use super::ffi::*;
use super::instance::{guard, with, Instance, Logger, Machine, INSTANCE_MAGIC, LOG_CATEGORIES};
use super::instance::{MASK_ENTER_INIT, MASK_EXIT_INIT, MASK_RESET, MASK_SETUP_EXPERIMENT};
use super::instance::{MASK_SET_DEBUG_LOGGING, MASK_TERMINATE};
use super::model::{LogCategory, Model, Values};
use super::raw::{cstr, input, instance};
use std::ffi::CString;
use std::os::raw::{c_char, c_int};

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
///
/// # Safety
///
/// `name`, `guid` and `resource_location` are NULL or NUL-terminated strings;
/// `callbacks` is NULL or points to an `fmi2CallbackFunctions` whose logger
/// and environment stay valid until fmi2FreeInstance, as the standard asks.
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
        // SAFETY: `callbacks` is NULL or one readable struct (# Safety).
        let Some(&[cb]) = (unsafe { input(callbacks, 1) }) else { return std::ptr::null_mut() };
        let Some(logger_fn) = cb.logger else { return std::ptr::null_mut() };
        // SAFETY: `name` is NULL or a C string (# Safety).
        let name_s = unsafe { cstr(name) }.unwrap_or("").to_string();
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
            return fail(format!("this FMU supports Co-Simulation only (fmuType = {ty}, 1 is fmi2CoSimulation)"));
        }
        let expected = super::guid_of(M::info());
        // SAFETY: `guid` is NULL or a C string (# Safety).
        match unsafe { cstr(guid) } {
            Some(g) if g == expected => {}
            g => return fail(format!("GUID {g:?} does not match this FMU's {expected}")),
        }
        // SAFETY: `resource_location` is NULL or a C string (# Safety).
        let resources = match unsafe { cstr(resource_location) } {
            None | Some("") => {
                logger.log(
                    LogCategory::Warning,
                    "fmi2Instantiate: no fmuResourceLocation given; using built-in resources",
                );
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
        // An alias (a value reference declared twice, FMI 2.0 2.2.7) reaches its first row.
        let mut index_of = std::collections::HashMap::new();
        for (i, v) in table.iter().enumerate() {
            index_of.entry(v.vr).or_insert(i);
        }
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
        inst.into_component()
    })
}

/// fmi2FreeInstance: frees the instance and every FMU state it handed out.
///
/// # Safety
///
/// `c` is NULL or an instance of this `M` from fmi2Instantiate, not yet
/// freed, with no other call on it running; the master does not use `c` or
/// the instance's FMU states afterwards.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component) {
    // SAFETY: the caller's promise on `c` (# Safety) is what `free_instance`
    // asks for.
    guard((), || unsafe { super::raw::free_instance::<M>(c) })
}

/// fmi2SetDebugLogging: no categories = all of them.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running; `cats` is NULL or an array of `n` pointers, each
/// NULL or a NUL-terminated string.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi2Component,
    on: Fmi2Boolean,
    n: usize,
    cats: *const Fmi2String,
) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2SetDebugLogging", MASK_SET_DEBUG_LOGGING, |inst| {
        let on = on != 0;
        if n == 0 {
            inst.logger.enabled = [on; 4];
            return OK;
        }
        // SAFETY: `cats` is NULL or an array of n pointers (# Safety).
        let Some(cats) = (unsafe { input(cats, n) }) else {
            return inst.error("fmi2SetDebugLogging: categories is NULL");
        };
        let mut idx = Vec::new();
        for &p in cats {
            // SAFETY: each element is NULL or a C string (# Safety).
            let s = unsafe { cstr(p) }.unwrap_or("");
            match LOG_CATEGORIES.iter().position(|c| c.0 == s) {
                Some(i) => idx.push(i),
                None => return inst.error(&format!("fmi2SetDebugLogging: unknown log category `{s}`")),
            }
        }
        for i in idx {
            inst.logger.enabled[i] = on;
        }
        OK
    })
}

/// fmi2SetupExperiment.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running.
pub unsafe fn setup_experiment<M: Model>(
    c: Fmi2Component,
    _tol_def: Fmi2Boolean,
    _tol: f64,
    start: f64,
    stop_def: Fmi2Boolean,
    stop: f64,
) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2SetupExperiment", MASK_SETUP_EXPERIMENT, |inst| {
        if !start.is_finite() {
            return inst.error(&format!("fmi2SetupExperiment: startTime {start} is not finite"));
        }
        if stop_def != 0 && !(stop.is_finite() && stop >= start) {
            return inst
                .error(&format!("fmi2SetupExperiment: stopTime {stop} must be finite and >= startTime {start}"));
        }
        inst.start_time = start;
        inst.time = start;
        inst.last_successful_time = start;
        inst.stop_time = (stop_def != 0).then_some(stop);
        OK
    })
}

/// fmi2EnterInitializationMode.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running.
pub unsafe fn enter_initialization_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2EnterInitializationMode", MASK_ENTER_INIT, |inst| {
        inst.machine = Machine::InitializationMode;
        OK
    })
}

/// fmi2ExitInitializationMode: the model reads its parameters here; a bad set
/// of parameters is an error that leaves the instance in initialization mode,
/// so the master can correct it and try again.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running.
pub unsafe fn exit_initialization_mode<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2ExitInitializationMode", MASK_EXIT_INIT, |inst| {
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
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running.
pub unsafe fn terminate<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2Terminate", MASK_TERMINATE, |inst| {
        inst.machine = Machine::Terminated;
        OK
    })
}

/// fmi2Reset: back to the state right after fmi2Instantiate. FMU states handed
/// out before stay valid.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running.
pub unsafe fn reset<M: Model>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2Reset", MASK_RESET, |inst| {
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
