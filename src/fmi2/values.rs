//! fmi2Get* and fmi2Set*: every reference, type, causality and value is
//! checked before anything is read or written, so a refused call changes
//! nothing.

use super::ffi::*;
use super::instance::{with, Instance, MASK_GET, MASK_SET};
use super::model::{Model, Value, VarType};
use super::raw::{cstr, input, instance, output};
use std::ffi::CString;
use std::mem::MaybeUninit;
use std::os::raw::c_int;

/// The indices of `vrs` in the variable table, all of a type in `want`.
fn lookup_all<M: Model>(inst: &Instance<M>, fname: &str, vrs: &[u32], want: &[VarType]) -> Result<Vec<usize>, String> {
    vrs.iter().map(|vr| inst.lookup(fname, *vr, want)).collect()
}

/// Look all up, then write all: a refused call writes nothing.
fn get_values<M: Model, T>(
    inst: Option<&mut Instance<M>>,
    fname: &'static str,
    vrs: Option<&[u32]>,
    out: Option<&mut [MaybeUninit<T>]>,
    want: VarType,
    conv: fn(&Value) -> T,
) -> Fmi2Status {
    with(inst, fname, MASK_GET, |inst| {
        let (Some(vrs), Some(out)) = (vrs, out) else {
            return inst.error(&format!("{fname}: NULL array"));
        };
        let idx = match lookup_all(inst, fname, vrs, &[want]) {
            Ok(idx) => idx,
            Err(e) => return inst.error(&e),
        };
        for (o, i) in out.iter_mut().zip(idx) {
            o.write(conv(&inst.values.values[i]));
        }
        OK
    })
}

/// fmi2GetReal.
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running; `vr` and `v` are NULL or arrays of `n` elements
/// that do not overlap.
pub unsafe fn get_real<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *mut f64) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    // SAFETY: `vr` is NULL or n value references (# Safety).
    let vrs = unsafe { input(vr, n) };
    // SAFETY: `v` is NULL or n writable reals apart from `vr` (# Safety).
    let out = unsafe { output(v, n) };
    get_values(inst, "fmi2GetReal", vrs, out, VarType::Real, |v| match v {
        Value::Real(x) => *x,
        _ => unreachable!(),
    })
}

/// fmi2GetInteger (also enumerations).
///
/// # Safety
///
/// As for [`get_real`].
pub unsafe fn get_integer<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *mut c_int) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    // SAFETY: `vr` is NULL or n value references (# Safety).
    let vrs = unsafe { input(vr, n) };
    // SAFETY: `v` is NULL or n writable integers apart from `vr` (# Safety).
    let out = unsafe { output(v, n) };
    get_values(inst, "fmi2GetInteger", vrs, out, VarType::Integer, |v| match v {
        Value::Integer(x) => *x,
        _ => unreachable!(),
    })
}

/// fmi2GetBoolean.
///
/// # Safety
///
/// As for [`get_real`].
pub unsafe fn get_boolean<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *mut Fmi2Boolean) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    // SAFETY: `vr` is NULL or n value references (# Safety).
    let vrs = unsafe { input(vr, n) };
    // SAFETY: `v` is NULL or n writable booleans apart from `vr` (# Safety).
    let out = unsafe { output(v, n) };
    get_values(inst, "fmi2GetBoolean", vrs, out, VarType::Boolean, |v| match v {
        Value::Boolean(x) => *x as c_int,
        _ => unreachable!(),
    })
}

/// fmi2GetString: the strings stay valid until the next fmi2GetString call.
///
/// # Safety
///
/// As for [`get_real`].
pub unsafe fn get_string<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *mut Fmi2String) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    // SAFETY: `vr` is NULL or n value references (# Safety).
    let vrs = unsafe { input(vr, n) };
    // SAFETY: `v` is NULL or n writable string pointers apart from `vr` (# Safety).
    let out = unsafe { output(v, n) };
    with(inst, "fmi2GetString", MASK_GET, |inst| {
        let (Some(vrs), Some(out)) = (vrs, out) else {
            return inst.error("fmi2GetString: NULL array");
        };
        let idx = match lookup_all(inst, "fmi2GetString", vrs, &[VarType::String]) {
            Ok(idx) => idx,
            Err(e) => return inst.error(&e),
        };
        inst.string_out.clear();
        for i in &idx {
            let Value::String(s) = &inst.values.values[*i] else { unreachable!() };
            inst.string_out.push(CString::new(s.replace('\0', " ")).unwrap());
        }
        for (o, s) in out.iter_mut().zip(&inst.string_out) {
            o.write(s.as_ptr());
        }
        OK
    })
}

/// Validate all, then apply all: a refused call changes nothing.
fn set_values<M: Model, T>(
    inst: Option<&mut Instance<M>>,
    fname: &'static str,
    vrs: Option<&[u32]>,
    values: Option<&[T]>,
    want: VarType,
    read: impl Fn(&T) -> Result<Value, String>,
) -> Fmi2Status {
    // The state check comes first, so that a call in the wrong state always
    // says so; a NULL array is then an error that says which one.
    with(inst, fname, MASK_SET, |inst| {
        let Some(vrs) = vrs else {
            return inst.error(&format!("{fname}: NULL array of value references"));
        };
        let Some(values) = values else {
            return inst.error(&format!("{fname}: NULL array of values"));
        };
        let mut staged = Vec::with_capacity(vrs.len());
        for (vr, x) in vrs.iter().zip(values) {
            let r = (|| {
                let i = inst.lookup(fname, *vr, &[want])?;
                inst.check_settable(fname, i)?;
                let v = read(x).map_err(|e| format!("{fname}: {}: {e}", Instance::<M>::table()[i].name))?;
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
///
/// # Safety
///
/// `c` is NULL or a live instance of this `M` from fmi2Instantiate, with no
/// other call on it running; `vr` and `v` are NULL or arrays of `n` elements.
pub unsafe fn set_real<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *const f64) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    // SAFETY: `vr` is NULL or n value references (# Safety).
    let vrs = unsafe { input(vr, n) };
    // SAFETY: `v` is NULL or n reals (# Safety).
    let values = unsafe { input(v, n) };
    set_values(inst, "fmi2SetReal", vrs, values, VarType::Real, |x| Ok(Value::Real(*x)))
}

/// fmi2SetInteger (also enumerations).
///
/// # Safety
///
/// As for [`set_real`].
pub unsafe fn set_integer<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *const c_int) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    // SAFETY: `vr` is NULL or n value references (# Safety).
    let vrs = unsafe { input(vr, n) };
    // SAFETY: `v` is NULL or n integers (# Safety).
    let values = unsafe { input(v, n) };
    set_values(inst, "fmi2SetInteger", vrs, values, VarType::Integer, |x| Ok(Value::Integer(*x)))
}

/// fmi2SetBoolean.
///
/// # Safety
///
/// As for [`set_real`].
pub unsafe fn set_boolean<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *const Fmi2Boolean) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    // SAFETY: `vr` is NULL or n value references (# Safety).
    let vrs = unsafe { input(vr, n) };
    // SAFETY: `v` is NULL or n booleans (# Safety).
    let values = unsafe { input(v, n) };
    set_values(inst, "fmi2SetBoolean", vrs, values, VarType::Boolean, |x| Ok(Value::Boolean(*x != 0)))
}

/// fmi2SetString: a NULL string or one that is not UTF-8 is refused.
///
/// # Safety
///
/// As for [`set_real`], and each element of `v` is NULL or a NUL-terminated
/// string.
pub unsafe fn set_string<M: Model>(c: Fmi2Component, vr: *const u32, n: usize, v: *const Fmi2String) -> Fmi2Status {
    // SAFETY: `c` is NULL or a live instance of `M` (# Safety).
    let inst = unsafe { instance::<M>(c) };
    // SAFETY: `vr` is NULL or n value references (# Safety).
    let vrs = unsafe { input(vr, n) };
    // SAFETY: `v` is NULL or n string pointers (# Safety).
    let values = unsafe { input(v, n) };
    set_values(inst, "fmi2SetString", vrs, values, VarType::String, |p| {
        if p.is_null() {
            return Err("NULL string".into());
        }
        // SAFETY: not NULL, so a NUL-terminated string (# Safety).
        unsafe { cstr(*p) }.map(|s| Value::String(s.to_string())).ok_or_else(|| "string is not UTF-8".into())
    })
}
