//! The only places that turn the master's raw pointers into references: the
//! instance behind an `fmi2Component`, input arrays, output arrays (and C
//! strings). Every entry point goes through these, so what each one must be
//! able to trust of its pointers is written once, here, and the entry points
//! hold no pointer arithmetic of their own.
//!
//! A NULL array with n > 0 is `None` here and an error the entry point reports
//! (after the state check, so that a call in the wrong state always says so);
//! n = 0 gives an empty slice whatever the pointer, as the standard lets the
//! master pass NULL for an empty array.

use super::ffi::{Fmi2Component, Fmi2String};
use super::instance::{Instance, INSTANCE_MAGIC};
use super::model::Model;
use std::ffi::CStr;
use std::mem::MaybeUninit;

/// The instance behind `c`, or `None` for NULL or for a pointer whose first
/// word is not the instance magic.
///
/// # Safety
///
/// `c` is NULL, or a pointer [`Instance::into_component`] returned for this
/// `M` that [`free_instance`] has not freed, used by one call at a time for
/// `'a` (the standard forbids concurrent calls on one instance). The magic
/// check refuses other pointers as a best effort only: it reads the first 8
/// bytes, which must then be readable and 8-aligned.
pub(super) unsafe fn instance<'a, M: Model>(c: Fmi2Component) -> Option<&'a mut Instance<M>> {
    if c.is_null() {
        return None;
    }
    let p = c as *mut Instance<M>;
    // SAFETY: `Instance` is `repr(C)` with the magic first, so this reads
    // the first word only, which the caller promises is readable and aligned;
    // a raw read makes no reference to what may not be an instance.
    let magic = unsafe { std::ptr::addr_of!((*p).magic).read() };
    if magic != INSTANCE_MAGIC {
        return None;
    }
    // SAFETY: with the magic in place, `c` is a live instance made by
    // `into_component` (caller's promise), which nothing else references
    // while this call runs.
    Some(unsafe { &mut *p })
}

impl<M: Model> Instance<M> {
    /// The instance as the `fmi2Component` the master holds; [`free_instance`]
    /// takes it back.
    pub(super) fn into_component(self: Box<Self>) -> Fmi2Component {
        Box::into_raw(self) as Fmi2Component
    }
}

/// Drops the instance behind `c` with every FMU state it handed out; NULL and
/// pointers that fail the magic check are left alone.
///
/// # Safety
///
/// As for [`instance`]; `c` is not used again after this call.
pub(super) unsafe fn free_instance<M: Model>(c: Fmi2Component) {
    // SAFETY: the caller's promise on `c` is what `instance` asks for.
    if let Some(inst) = unsafe { instance::<M>(c) } {
        // SAFETY: `inst` came from `Box::into_raw` in `into_component` (the
        // magic says it is an instance), and the master does not use `c`
        // again, so the box is taken back exactly once.
        drop(unsafe { Box::from_raw(inst as *mut Instance<M>) });
    }
}

/// The `n` elements at `p`: `None` for NULL with n > 0, empty for n = 0.
///
/// # Safety
///
/// If `p` is not NULL and n > 0, it points to `n` initialised, aligned `T`
/// that are not written during `'a` (the master keeps its arrays for the
/// call; arrays of one call do not overlap).
pub(super) unsafe fn input<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    match (n, p.is_null()) {
        (0, _) => Some(&[]),
        (_, true) => None,
        // SAFETY: non-NULL with n > 0: the caller promises n readable,
        // initialised, aligned elements that stay unchanged for 'a.
        (_, false) => Some(unsafe { std::slice::from_raw_parts(p, n) }),
    }
}

/// The `n` elements at `p` to write: `None` for NULL with n > 0, empty for
/// n = 0. `MaybeUninit`, as the master's output arrays need not be
/// initialised; the FMU only writes them.
///
/// # Safety
///
/// If `p` is not NULL and n > 0, it points to `n` aligned `T` the FMU may
/// write, which nothing else reads or writes during `'a` and which overlap no
/// other array of the call.
pub(super) unsafe fn output<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [MaybeUninit<T>]> {
    match (n, p.is_null()) {
        (0, _) => Some(&mut []),
        (_, true) => None,
        // SAFETY: non-NULL with n > 0: the caller promises n writable,
        // aligned elements no one else touches for 'a; `MaybeUninit<T>` has
        // the layout of `T` and asks nothing of their contents.
        (_, false) => Some(unsafe { std::slice::from_raw_parts_mut(p as *mut MaybeUninit<T>, n) }),
    }
}

/// The C string at `p` as UTF-8: `None` for NULL or for bytes that are not
/// UTF-8.
///
/// # Safety
///
/// `p` is NULL or points to a NUL-terminated string that is not written
/// during `'a`.
pub(super) unsafe fn cstr<'a>(p: Fmi2String) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: not NULL, so the caller promises a NUL-terminated string that
    // stays unchanged for 'a.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}
