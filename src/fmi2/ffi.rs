//! The C types of the FMI 2.0 API.

use std::os::raw::{c_char, c_int, c_void};

/// `fmi2Component`: the instance pointer.
pub type Fmi2Component = *mut c_void;
/// `fmi2String`.
pub type Fmi2String = *const c_char;
/// `fmi2Boolean` (0 = false).
pub type Fmi2Boolean = c_int;
/// `fmi2Status` as a C int.
pub type Fmi2Status = c_int;

/// `fmi2OK`.
pub const OK: Fmi2Status = 0;
/// `fmi2Warning`.
pub const WARNING: Fmi2Status = 1;
/// `fmi2Discard`.
pub const DISCARD: Fmi2Status = 2;
/// `fmi2Error`.
pub const ERROR: Fmi2Status = 3;
/// `fmi2Fatal`.
pub const FATAL: Fmi2Status = 4;
/// `fmi2Pending`.
pub const PENDING: Fmi2Status = 5;

/// `fmi2ModelExchange`.
pub const MODEL_EXCHANGE: c_int = 0;
/// `fmi2CoSimulation`.
pub const CO_SIMULATION: c_int = 1;

/// `fmi2DoStepStatus`.
pub const DO_STEP_STATUS: c_int = 0;
/// `fmi2PendingStatus`.
pub const PENDING_STATUS: c_int = 1;
/// `fmi2LastSuccessfulTime`.
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
/// `fmi2Terminated`.
pub const TERMINATED: c_int = 3;

/// `fmi2CallbackLogger`: variadic, always called with a `"%s"` format here.
pub type Fmi2CallbackLogger = unsafe extern "C" fn(
    env: *mut c_void,
    instance_name: Fmi2String,
    status: Fmi2Status,
    category: Fmi2String,
    message: Fmi2String,
    ...
);

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct Fmi2CallbackFunctions {
    /// The master's logger.
    pub logger: Option<Fmi2CallbackLogger>,
    /// Memory allocation (unused: the FMU allocates its own memory).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// Memory release (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// Asynchronous step notification (unused).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Fmi2Status)>,
    /// Passed back to the logger.
    pub component_environment: *mut c_void,
}
