//! The generic FMI 2.0 Co-Simulation layer. It knows no physics: any
//! [`Model`](model::Model) plugs in through [`export_fmi2!`](crate::export_fmi2).
//!
//! What lives here: the C types, the instance with its call-sequence state
//! machine (allowed-state masks after modelica/Reference-FMUs), value access with
//! all checks, FMU state snapshots and their serialised form, logging through the
//! master's callback (always with a `"%s"` format), and panic containment: every
//! entry point catches panics, so nothing unwinds into C.
//!
//! The master's raw pointers are turned into references in one file,
//! `raw.rs` (the instance behind an `fmi2Component`, input arrays, output
//! arrays, C strings); every entry point goes through it, and every `unsafe`
//! block says why what it relies on holds.

#![deny(unsafe_op_in_unsafe_fn)]
#![warn(clippy::undocumented_unsafe_blocks)]

pub mod ffi;
mod instance;
mod lifecycle;
pub mod model;
pub mod model_description;
mod raw;
mod state;
mod status;
mod step;
pub mod uri;
mod values;

pub use instance::*;
pub use lifecycle::*;
pub use state::{Snapshot, FORMAT_VERSION, KIND};
pub use status::*;
pub use step::*;
pub use values::*;

use crate::io::checksum::Fnv;

/// Hash of the variable table: the GUID changes whenever the interface does.
pub fn guid_of(info: &model::ModelInfo) -> String {
    let mut h = Fnv::new();
    h.write(info.model_identifier.as_bytes());
    h.write(info.version.as_bytes());
    for v in info.variables {
        h.write(v.name.as_bytes());
        h.write(&v.vr.to_le_bytes());
        h.write(format!("{:?}{:?}{:?}", v.ty, v.causality, v.start).as_bytes());
    }
    let a = h.finish();
    h.write(b"second half");
    let b = h.finish();
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        (a >> 32) as u32,
        (a >> 16) as u16,
        a as u16,
        (b >> 48) as u16,
        b & 0xffff_ffff_ffff
    )
}

/// Defines the 34 `fmi2*` Co-Simulation entry points for one model type.
/// Invoke once per shared library.
#[macro_export]
macro_rules! export_fmi2 {
    // One entry point that hands its arguments on unchanged.
    (@entry $name:ident($($a:ident: $t:ty),*) $(-> $r:ty)? = $body:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name($($a: $t),*) $(-> $r)? {
            // SAFETY: the arguments go on unchanged, and what the function
            // called asks of them (its `# Safety`) is what the standard has
            // the master promise for this entry point.
            unsafe { $body }
        }
    };
    ($model:ty) => {
        #[deny(unsafe_op_in_unsafe_fn)]
        mod __fmi2_exports {
            use $crate::fmi2::ffi::*;
            use $crate::fmi2 as f;
            use std::os::raw::{c_char, c_int, c_void};
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char { f::types_platform() }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char { f::version() }
            $crate::export_fmi2!(@entry fmi2SetDebugLogging(c: Fmi2Component, on: Fmi2Boolean, n: usize, cats: *const Fmi2String) -> Fmi2Status = f::set_debug_logging::<M>(c, on, n, cats));
            $crate::export_fmi2!(@entry fmi2Instantiate(name: Fmi2String, ty: c_int, guid: Fmi2String, res: Fmi2String, cb: *const Fmi2CallbackFunctions, visible: Fmi2Boolean, logging: Fmi2Boolean) -> Fmi2Component = f::instantiate::<M>(name, ty, guid, res, cb, visible, logging));
            $crate::export_fmi2!(@entry fmi2FreeInstance(c: Fmi2Component) = f::free_instance::<M>(c));
            $crate::export_fmi2!(@entry fmi2SetupExperiment(c: Fmi2Component, tol_def: Fmi2Boolean, tol: f64, start: f64, stop_def: Fmi2Boolean, stop: f64) -> Fmi2Status = f::setup_experiment::<M>(c, tol_def, tol, start, stop_def, stop));
            $crate::export_fmi2!(@entry fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status = f::enter_initialization_mode::<M>(c));
            $crate::export_fmi2!(@entry fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status = f::exit_initialization_mode::<M>(c));
            $crate::export_fmi2!(@entry fmi2Terminate(c: Fmi2Component) -> Fmi2Status = f::terminate::<M>(c));
            $crate::export_fmi2!(@entry fmi2Reset(c: Fmi2Component) -> Fmi2Status = f::reset::<M>(c));
            $crate::export_fmi2!(@entry fmi2GetReal(c: Fmi2Component, vr: *const u32, n: usize, v: *mut f64) -> Fmi2Status = f::get_real::<M>(c, vr, n, v));
            $crate::export_fmi2!(@entry fmi2GetInteger(c: Fmi2Component, vr: *const u32, n: usize, v: *mut c_int) -> Fmi2Status = f::get_integer::<M>(c, vr, n, v));
            $crate::export_fmi2!(@entry fmi2GetBoolean(c: Fmi2Component, vr: *const u32, n: usize, v: *mut Fmi2Boolean) -> Fmi2Status = f::get_boolean::<M>(c, vr, n, v));
            $crate::export_fmi2!(@entry fmi2GetString(c: Fmi2Component, vr: *const u32, n: usize, v: *mut Fmi2String) -> Fmi2Status = f::get_string::<M>(c, vr, n, v));
            $crate::export_fmi2!(@entry fmi2SetReal(c: Fmi2Component, vr: *const u32, n: usize, v: *const f64) -> Fmi2Status = f::set_real::<M>(c, vr, n, v));
            $crate::export_fmi2!(@entry fmi2SetInteger(c: Fmi2Component, vr: *const u32, n: usize, v: *const c_int) -> Fmi2Status = f::set_integer::<M>(c, vr, n, v));
            $crate::export_fmi2!(@entry fmi2SetBoolean(c: Fmi2Component, vr: *const u32, n: usize, v: *const Fmi2Boolean) -> Fmi2Status = f::set_boolean::<M>(c, vr, n, v));
            $crate::export_fmi2!(@entry fmi2SetString(c: Fmi2Component, vr: *const u32, n: usize, v: *const Fmi2String) -> Fmi2Status = f::set_string::<M>(c, vr, n, v));
            $crate::export_fmi2!(@entry fmi2GetFMUstate(c: Fmi2Component, s: *mut *mut c_void) -> Fmi2Status = f::get_fmu_state::<M>(c, s));
            $crate::export_fmi2!(@entry fmi2SetFMUstate(c: Fmi2Component, s: *mut c_void) -> Fmi2Status = f::set_fmu_state::<M>(c, s));
            $crate::export_fmi2!(@entry fmi2FreeFMUstate(c: Fmi2Component, s: *mut *mut c_void) -> Fmi2Status = f::free_fmu_state::<M>(c, s));
            $crate::export_fmi2!(@entry fmi2SerializedFMUstateSize(c: Fmi2Component, s: *mut c_void, size: *mut usize) -> Fmi2Status = f::serialized_size::<M>(c, s, size));
            $crate::export_fmi2!(@entry fmi2SerializeFMUstate(c: Fmi2Component, s: *mut c_void, bytes: *mut c_char, size: usize) -> Fmi2Status = f::serialize::<M>(c, s, bytes, size));
            $crate::export_fmi2!(@entry fmi2DeSerializeFMUstate(c: Fmi2Component, bytes: *const c_char, size: usize, s: *mut *mut c_void) -> Fmi2Status = f::deserialize::<M>(c, bytes, size, s));
            $crate::export_fmi2!(@entry fmi2GetDirectionalDerivative(c: Fmi2Component, _u: *const u32, _nu: usize, _z: *const u32, _nz: usize, _dv: *const f64, _dz: *mut f64) -> Fmi2Status = f::unsupported::<M>(c, "fmi2GetDirectionalDerivative", f::MASK_GET_DIRECTIONAL_DERIVATIVE));
            $crate::export_fmi2!(@entry fmi2SetRealInputDerivatives(c: Fmi2Component, _vr: *const u32, _n: usize, _o: *const c_int, _v: *const f64) -> Fmi2Status = f::unsupported::<M>(c, "fmi2SetRealInputDerivatives", f::MASK_SET_REAL_INPUT_DERIVATIVES));
            $crate::export_fmi2!(@entry fmi2GetRealOutputDerivatives(c: Fmi2Component, _vr: *const u32, _n: usize, _o: *const c_int, _v: *mut f64) -> Fmi2Status = f::unsupported::<M>(c, "fmi2GetRealOutputDerivatives", f::MASK_GET_REAL_OUTPUT_DERIVATIVES));
            $crate::export_fmi2!(@entry fmi2DoStep(c: Fmi2Component, t: f64, h: f64, no_prior: Fmi2Boolean) -> Fmi2Status = f::do_step::<M>(c, t, h, no_prior));
            $crate::export_fmi2!(@entry fmi2CancelStep(c: Fmi2Component) -> Fmi2Status = f::unsupported::<M>(c, "fmi2CancelStep", f::MASK_CANCEL_STEP));
            $crate::export_fmi2!(@entry fmi2GetStatus(c: Fmi2Component, k: c_int, v: *mut c_int) -> Fmi2Status = f::get_status::<M>(c, k, v));
            $crate::export_fmi2!(@entry fmi2GetRealStatus(c: Fmi2Component, k: c_int, v: *mut f64) -> Fmi2Status = f::get_real_status::<M>(c, k, v));
            $crate::export_fmi2!(@entry fmi2GetIntegerStatus(c: Fmi2Component, k: c_int, v: *mut c_int) -> Fmi2Status = f::get_integer_status::<M>(c, k, v));
            $crate::export_fmi2!(@entry fmi2GetBooleanStatus(c: Fmi2Component, k: c_int, v: *mut Fmi2Boolean) -> Fmi2Status = f::get_boolean_status::<M>(c, k, v));
            $crate::export_fmi2!(@entry fmi2GetStringStatus(c: Fmi2Component, k: c_int, v: *mut Fmi2String) -> Fmi2Status = f::get_string_status::<M>(c, k, v));
        }
    };
}
