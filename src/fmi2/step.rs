//! fmi2DoStep, and the FMU states that let a master go back before a step:
//! got, restored, freed, serialised and deserialised.

use super::ffi::*;
use super::instance::{with, Instance, Machine, MASK_DO_STEP, MASK_FMU_STATE};
use super::model::{Causality, LogCategory, Model, Value, Values};
use super::raw::{input, instance, output};
use super::state::Snapshot;
use std::os::raw::{c_char, c_void};

/// fmi2DoStep: `t` must be the current communication point, `h` finite and > 0.
/// A step the model refuses leaves the instance at `t` (non-fatal errors) or in
/// the error state (fatal ones).
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running.
pub unsafe fn do_step<M: Model>(c: Fmi2Component, t: f64, h: f64, no_prior: Fmi2Boolean) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2DoStep", MASK_DO_STEP, |inst| {
        if !(h.is_finite() && h > 0.0) {
            return inst.error(&format!("fmi2DoStep: communicationStepSize {h} must be finite and > 0"));
        }
        let tol = 1e-9 * inst.time.abs().max(1.0);
        if !t.is_finite() || (t - inst.time).abs() > tol {
            return inst
                .error(&format!("fmi2DoStep: currentCommunicationPoint {t} is not the FMU's time {}", inst.time));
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
        // A step the model completes with a warning returns fmi2Warning (FMI 2.0:
        // the computation goes on, and the logger has said what is not right).
        let mut warned = false;
        let mut log = |cat: LogCategory, m: &str| {
            warned |= cat == LogCategory::Warning;
            logger.log(cat, m)
        };
        let mut values = inst.values.clone();
        let result = inst.model.do_step(&mut values, t, h, &mut log);
        match result {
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
                if warned {
                    WARNING
                } else {
                    OK
                }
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
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running; `s` is NULL or points to an initialised
/// `fmi2FMUstate` the FMU may overwrite.
pub unsafe fn get_fmu_state<M: Model>(c: Fmi2Component, s: *mut *mut c_void) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2GetFMUstate", MASK_FMU_STATE, |inst| {
        // SAFETY: `s` is NULL or one initialised state pointer (# Safety).
        let Some(&[cur]) = (unsafe { input(s, 1) }) else {
            return inst.error("fmi2GetFMUstate: FMUstate pointer is NULL");
        };
        let snap = match inst.snapshot() {
            Ok(x) => x,
            Err(e) => return inst.error(&format!("fmi2GetFMUstate: {e}")),
        };
        let new = inst.store_state(cur, snap);
        // `*s` is written only when it changes, as the FMU always did.
        if new != cur {
            // SAFETY: `s` is not NULL (read above) and the master's writable
            // state pointer (# Safety).
            if let Some([slot]) = unsafe { output(s, 1) } {
                slot.write(new);
            }
        }
        OK
    })
}

/// fmi2SetFMUstate: only states of this instance. A state older than a point
/// the master promised not to go back past is restored all the same, with a
/// warning in the log.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running. `s` may be anything: it is compared with the
/// instance's states, never dereferenced.
pub unsafe fn set_fmu_state<M: Model>(c: Fmi2Component, s: *mut c_void) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2SetFMUstate", MASK_FMU_STATE, |inst| {
        let Some(snap) = inst.state_mut(s).map(|x| x.clone()) else {
            return inst.error("fmi2SetFMUstate: not an FMU state of this instance");
        };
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
        apply_snapshot(inst, snap, "fmi2SetFMUstate")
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
    let times =
        [("time", snap.time), ("start time", snap.start_time), ("last successful time", snap.last_successful_time)];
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
            (Value::Integer(x), Causality::Parameter | Causality::Input) => {
                Instance::<M>::check_range("state", i, *x as f64)
            }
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

/// fmi2FreeFMUstate: NULL, or a pointer to NULL, is nothing to free.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running; `s` is NULL or points to an initialised
/// `fmi2FMUstate` the FMU may overwrite.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi2Component, s: *mut *mut c_void) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2FreeFMUstate", MASK_FMU_STATE, |inst| {
        // SAFETY: `s` is NULL or one initialised state pointer (# Safety).
        let Some(&[cur]) = (unsafe { input(s, 1) }) else { return OK };
        if cur.is_null() {
            return OK;
        }
        match inst.state_index(cur) {
            Some(k) => {
                drop(inst.states.swap_remove(k));
                // SAFETY: `s` is not NULL (read above) and the master's
                // writable state pointer (# Safety).
                if let Some([slot]) = unsafe { output(s, 1) } {
                    slot.write(std::ptr::null_mut());
                }
                OK
            }
            None => inst.error("fmi2FreeFMUstate: not an FMU state of this instance"),
        }
    })
}

/// The serialised form of the state at `s`, if it is one of this instance's.
fn state_bytes<M: Model>(inst: &mut Instance<M>, s: *mut c_void, fname: &str) -> Result<Vec<u8>, Fmi2Status> {
    let Some(snap) = inst.state_mut(s) else {
        return Err(inst.error(&format!("{fname}: not an FMU state of this instance")));
    };
    snap.to_bytes(&super::guid_of(M::info())).map_err(|e| inst.error(&format!("{fname}: {e}")))
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running; `size` is NULL or writable. `s` may be anything
/// (compared, never dereferenced).
pub unsafe fn serialized_size<M: Model>(c: Fmi2Component, s: *mut c_void, size: *mut usize) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2SerializedFMUstateSize", MASK_FMU_STATE, |inst| {
        // SAFETY: `size` is NULL or one writable size (# Safety).
        let Some([size]) = (unsafe { output(size, 1) }) else {
            return inst.error("fmi2SerializedFMUstateSize: size pointer is NULL");
        };
        match state_bytes(inst, s, "fmi2SerializedFMUstateSize") {
            Ok(b) => {
                size.write(b.len());
                OK
            }
            Err(st) => st,
        }
    })
}

/// fmi2SerializeFMUstate: `size` must be what fmi2SerializedFMUstateSize gave.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running; `bytes` is NULL or `size` writable bytes. `s`
/// may be anything (compared, never dereferenced).
pub unsafe fn serialize<M: Model>(c: Fmi2Component, s: *mut c_void, bytes: *mut c_char, size: usize) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    // SAFETY: `bytes` is NULL or `size` writable bytes (# Safety).
    let buf = unsafe { output(bytes as *mut u8, size) };
    with(inst, "fmi2SerializeFMUstate", MASK_FMU_STATE, |inst| {
        let b = match state_bytes(inst, s, "fmi2SerializeFMUstate") {
            Ok(b) => b,
            Err(st) => return st,
        };
        match buf {
            Some(buf) if buf.len() == b.len() => {
                for (d, x) in buf.iter_mut().zip(&b) {
                    d.write(*x);
                }
                OK
            }
            _ => inst.error(&format!("fmi2SerializeFMUstate: buffer of {size} bytes, state needs {}", b.len())),
        }
    })
}

/// fmi2DeSerializeFMUstate: another format version, another FMU or garbage is
/// an error, never a crash.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running; `bytes` is NULL or `size` readable bytes; `s` is
/// NULL or points to an initialised `fmi2FMUstate` the FMU may overwrite.
pub unsafe fn deserialize<M: Model>(
    c: Fmi2Component,
    bytes: *const c_char,
    size: usize,
    s: *mut *mut c_void,
) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    with(inst, "fmi2DeSerializeFMUstate", MASK_FMU_STATE, |inst| {
        // SAFETY: `s` is NULL or one initialised state pointer (# Safety).
        let cur = unsafe { input(s, 1) };
        // SAFETY: `bytes` is NULL or `size` readable bytes (# Safety).
        let blob = unsafe { input(bytes as *const u8, size) };
        let (Some(&[cur]), Some(blob)) = (cur, blob) else {
            return inst.error("fmi2DeSerializeFMUstate: NULL pointer");
        };
        let snap = match Snapshot::from_bytes(blob, &super::guid_of(M::info())) {
            Ok(x) => x,
            Err(e) => return inst.error(&format!("fmi2DeSerializeFMUstate: {e}")),
        };
        if let Err(e) = check_snapshot::<M>(&snap) {
            return inst.error(&format!("fmi2DeSerializeFMUstate: {e}"));
        }
        let new = inst.store_state(cur, snap);
        if new != cur {
            // SAFETY: `s` is not NULL (read above) and the master's writable
            // state pointer (# Safety).
            if let Some([slot]) = unsafe { output(s, 1) } {
                slot.write(new);
            }
        }
        OK
    })
}
