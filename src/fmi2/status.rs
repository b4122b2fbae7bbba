//! fmi2Get*Status, and the entry points this FMU does not support. Steps are
//! synchronous, so of the statuses only fmi2LastSuccessfulTime and
//! fmi2Terminated have anything to say.

use super::ffi::*;
use super::instance::{with, MASK_GET_STATUS};
use super::model::Model;
use super::raw::{instance, output};
use std::os::raw::c_int;

/// An entry point this FMU does not support: fmi2Error with a log line.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running.
pub unsafe fn unsupported<M: Model>(c: Fmi2Component, fname: &str, mask: u32) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, fname, mask, |inst| {
        inst.error(&format!("{fname}: not supported by this FMU (see modelDescription.xml capabilities)"))
    })
}

/// fmi2GetStatus: steps are synchronous, so there is never a pending step.
///
/// # Safety
///
/// As for [`unsupported`]; `_v` is not touched.
pub unsafe fn get_status<M: Model>(c: Fmi2Component, kind: c_int, _v: *mut c_int) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2GetStatus", MASK_GET_STATUS, |inst| {
        inst.error(&format!(
            "fmi2GetStatus: status kind {kind} is not available: fmi2DoStep never returns fmi2Pending here"
        ))
    })
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime.
///
/// # Safety
///
/// As for [`unsupported`]; `v` is NULL or writable.
pub unsafe fn get_real_status<M: Model>(c: Fmi2Component, kind: c_int, v: *mut f64) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    // SAFETY: `v` is NULL or one writable real (# Safety).
    let out = unsafe { output(v, 1) };
    with(inst, "fmi2GetRealStatus", MASK_GET_STATUS, |inst| {
        let Some([v]) = out else {
            return inst.error("fmi2GetRealStatus: NULL value pointer");
        };
        if kind != LAST_SUCCESSFUL_TIME {
            return inst.error(&format!(
                "fmi2GetRealStatus: status kind {kind} is not a real status; use fmi2LastSuccessfulTime (2)"
            ));
        }
        v.write(inst.last_successful_time);
        OK
    })
}

/// fmi2GetIntegerStatus: FMI 2.0 defines no integer status.
///
/// # Safety
///
/// As for [`unsupported`]; `_v` is not touched.
pub unsafe fn get_integer_status<M: Model>(c: Fmi2Component, kind: c_int, _v: *mut c_int) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2GetIntegerStatus", MASK_GET_STATUS, |inst| {
        inst.error(&format!("fmi2GetIntegerStatus: status kind {kind}: FMI 2.0 defines no integer status"))
    })
}

/// fmi2GetBooleanStatus: fmi2Terminated.
///
/// # Safety
///
/// As for [`unsupported`]; `v` is NULL or writable.
pub unsafe fn get_boolean_status<M: Model>(c: Fmi2Component, kind: c_int, v: *mut Fmi2Boolean) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    // SAFETY: `v` is NULL or one writable boolean (# Safety).
    let out = unsafe { output(v, 1) };
    with(inst, "fmi2GetBooleanStatus", MASK_GET_STATUS, |inst| {
        let Some([v]) = out else {
            return inst.error("fmi2GetBooleanStatus: NULL value pointer");
        };
        if kind != TERMINATED {
            return inst.error(&format!(
                "fmi2GetBooleanStatus: status kind {kind} is not a boolean status; use fmi2Terminated (3)"
            ));
        }
        v.write(inst.terminate_requested as c_int);
        OK
    })
}

/// fmi2GetStringStatus: there is never a pending step to describe.
///
/// # Safety
///
/// As for [`unsupported`]; `_v` is not touched.
pub unsafe fn get_string_status<M: Model>(c: Fmi2Component, kind: c_int, _v: *mut Fmi2String) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2GetStringStatus", MASK_GET_STATUS, |inst| {
        inst.error(&format!("fmi2GetStringStatus: status kind {kind}: no asynchronous step is pending"))
    })
}
