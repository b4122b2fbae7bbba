//! The instance, its call-sequence state machine, its logger and the checks
//! every entry point shares. The entry points themselves live beside this
//! file, grouped as the standard groups them; they reach the master's
//! pointers only through the helpers of `raw.rs`.

use super::ffi::*;
use super::model::{Causality, LogCategory, Model, Values, VarType, Variable};
use super::state::Snapshot;
use std::collections::HashMap;
use std::ffi::CString;
use std::os::raw::c_void;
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
        [
            StartAndEnd,
            Instantiated,
            InitializationMode,
            StepComplete,
            StepInProgress,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ]
        .into_iter()
        .find(|m| *m as u32 == b)
    }
    pub(super) fn index(self) -> u8 {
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
    pub(super) fn restorable_from_index(i: u8) -> Option<Machine> {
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
pub const MASK_SET: u32 = S::Instantiated as u32 | S::InitializationMode as u32 | S::StepComplete as u32;
/// Allowed states of the FMU-state functions.
pub const MASK_FMU_STATE: u32 = ANY_LIVE;
/// Allowed states of fmi2GetDirectionalDerivative.
pub const MASK_GET_DIRECTIONAL_DERIVATIVE: u32 = MASK_GET;
/// Allowed states of fmi2SetRealInputDerivatives.
pub const MASK_SET_REAL_INPUT_DERIVATIVES: u32 =
    S::Instantiated as u32 | S::InitializationMode as u32 | S::StepComplete as u32;
/// Allowed states of fmi2GetRealOutputDerivatives.
pub const MASK_GET_REAL_OUTPUT_DERIVATIVES: u32 =
    S::StepComplete as u32 | S::StepFailed as u32 | S::StepCanceled as u32 | S::Terminated as u32 | S::Error as u32;
/// Allowed states of fmi2DoStep.
pub const MASK_DO_STEP: u32 = S::StepComplete as u32;
/// Allowed states of fmi2CancelStep.
pub const MASK_CANCEL_STEP: u32 = S::StepInProgress as u32;
/// Allowed states of fmi2Get*Status.
pub const MASK_GET_STATUS: u32 =
    S::StepComplete as u32 | S::StepInProgress as u32 | S::StepFailed as u32 | S::Terminated as u32;

/// The first word of every live instance: how a pointer that is not one is
/// told apart (best effort: the standard makes any other pointer undefined).
pub(super) const INSTANCE_MAGIC: u64 = 0x5753_4f49_4c46_4d55;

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
    pub(super) name: CString,
    pub(super) env: *mut c_void,
    pub(super) callback: Option<Fmi2CallbackLogger>,
    pub(super) enabled: [bool; 4],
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
        // SAFETY: `cb` and `env` are what the master passed to fmi2Instantiate,
        // which the standard has it keep valid for the instance's life; the
        // strings are NUL-terminated and outlive the call; the one variadic
        // argument is the one string the format "%s" reads.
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
///
/// `repr(C)` with the magic first, so that the check of an `fmi2Component`
/// tells a pointer that is not an instance apart by reading its first word only.
#[repr(C)]
pub struct Instance<M: Model> {
    pub(super) magic: u64,
    pub(super) logger: Logger,
    pub(super) resources: Option<PathBuf>,
    pub(super) machine: Machine,
    pub(super) time: f64,
    pub(super) start_time: f64,
    pub(super) stop_time: Option<f64>,
    pub(super) last_successful_time: f64,
    pub(super) terminate_requested: bool,
    /// After a doStep with noSetFMUStatePriorToCurrentPoint, states older than
    /// this may not be restored.
    pub(super) no_restore_before: f64,
    pub(super) values: Values,
    pub(super) index_of: HashMap<u32, usize>,
    pub(super) model: M,
    /// The FMU states handed out: the master holds the address of a boxed
    /// snapshot, which stays put when the Vec grows, and the FMU only ever
    /// compares that address with these, never dereferences it.
    #[allow(clippy::vec_box, reason = "the master holds addresses, which must not move with the Vec")]
    pub(super) states: Vec<Box<Snapshot>>,
    /// The strings of the last fmi2GetString, which the master may read
    /// until the next one.
    pub(super) string_out: Vec<CString>,
}

impl<M: Model> Instance<M> {
    pub(super) fn table() -> &'static [Variable] {
        M::info().variables
    }

    pub(super) fn log(&self, cat: LogCategory, msg: &str) {
        self.logger.log(cat, msg);
    }

    pub(super) fn error(&self, msg: &str) -> Fmi2Status {
        self.log(LogCategory::Error, msg);
        ERROR
    }

    pub(super) fn check(&self, fname: &str, mask: u32) -> Result<(), Fmi2Status> {
        if self.machine as u32 & mask == 0 {
            Err(self.error(&format!("{fname}: Illegal call sequence.")))
        } else {
            Ok(())
        }
    }

    pub(super) fn lookup(&self, fname: &str, vr: u32, want: &[VarType]) -> Result<usize, String> {
        let i = *self.index_of.get(&vr).ok_or_else(|| format!("{fname}: unknown value reference {vr}"))?;
        let v = &Self::table()[i];
        let ok = want.iter().any(|w| match (w, v.ty) {
            (VarType::Integer, VarType::Enumeration(_)) => true,
            (a, b) => *a == b,
        });
        if ok {
            Ok(i)
        } else {
            Err(format!("{fname}: value reference {vr} is {} of type {:?}", v.name, v.ty))
        }
    }

    pub(super) fn check_settable(&self, fname: &str, i: usize) -> Result<(), String> {
        let v = &Self::table()[i];
        match v.causality {
            Causality::Output => Err(format!("{fname}: {} is an output and cannot be set", v.name)),
            Causality::Parameter if !matches!(self.machine, Machine::Instantiated | Machine::InitializationMode) => {
                Err(format!("{fname}: parameter {} is fixed and cannot be set after initialization", v.name))
            }
            _ => Ok(()),
        }
    }

    pub(super) fn check_range(fname: &str, i: usize, x: f64) -> Result<(), String> {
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
                let names: Vec<String> = e.items.iter().map(|it| format!("{}={}", it.1, it.0)).collect();
                return Err(format!("{fname}: {} = {x} is not one of {}", v.name, names.join(", ")));
            }
        }
        Ok(())
    }

    pub(super) fn snapshot(&self) -> Result<Snapshot, String> {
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

    /// Where in `states` the FMU state at address `s` is, if it is
    /// one of this instance's (the address is compared, not dereferenced).
    pub(super) fn state_index(&self, s: *mut c_void) -> Option<usize> {
        self.states.iter().position(|b| std::ptr::eq(&**b, s as *const Snapshot))
    }

    /// The FMU state at address `s`, if it is one of this instance's.
    pub(super) fn state_mut(&mut self, s: *mut c_void) -> Option<&mut Snapshot> {
        let k = self.state_index(s)?;
        Some(&mut self.states[k])
    }

    /// Keeps `snap` as an FMU state and returns the address the master gets.
    pub(super) fn keep_state(&mut self, snap: Snapshot) -> *mut c_void {
        let mut b = Box::new(snap);
        let p = &mut *b as *mut Snapshot as *mut c_void;
        self.states.push(b);
        p
    }

    /// Where a state got or deserialised goes: over `cur` if that is one of
    /// ours (the standard lets the master pass a state back to be updated),
    /// else into a new one. Returns the address the master is to hold.
    pub(super) fn store_state(&mut self, cur: *mut c_void, snap: Snapshot) -> *mut c_void {
        match self.state_mut(cur) {
            Some(old) => {
                *old = snap;
                cur
            }
            None => self.keep_state(snap),
        }
    }
}

impl<M: Model> Drop for Instance<M> {
    fn drop(&mut self) {
        // A stale pointer passed after fmi2FreeInstance then fails the magic
        // check, at least until the memory is reused.
        self.magic = 0;
    }
}

/// Run `f` on the instance after the state check, catching panics; NULL or
/// not an instance (`None`) is fmi2Error with nothing logged, as there is no
/// logger to log to.
pub(super) fn with<M: Model>(
    inst: Option<&mut Instance<M>>,
    fname: &str,
    mask: u32,
    f: impl FnOnce(&mut Instance<M>) -> Fmi2Status,
) -> Fmi2Status {
    let Some(inst) = inst else { return ERROR };
    if let Err(s) = inst.check(fname, mask) {
        return s;
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(s) => s,
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            inst.machine = Machine::Error;
            inst.log(LogCategory::Error, &format!("{fname}: internal error (panic): {msg}"));
            FATAL
        }
    }
}

/// `f`, or `default` if it panics: for the entry points without an instance.
pub(super) fn guard<T>(default: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(default)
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
        for m in [
            S::Instantiated,
            S::InitializationMode,
            S::StepComplete,
            S::StepFailed,
            S::StepCanceled,
            S::Terminated,
            S::Error,
        ] {
            assert_eq!(Machine::restorable_from_index(m.index()), Some(m));
        }
    }
}
