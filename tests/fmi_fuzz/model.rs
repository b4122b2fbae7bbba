//! The reference model: the FMI 2.0 Co-Simulation state machine as the
//! standard tables it, and this FMU's documented rules (README, "FMI
//! behaviour") for what an instance holds and which values the soil model
//! must accept.

use crate::fmi_c::{var, Fmu, Status};
use std::collections::{BTreeMap, HashMap};
use wheelsoil::fmi2::model::{Causality, Start, VarType, Variable};
use wheelsoil::soil::variables::VARIABLES;

/// The log categories, in the FMU's order (modelDescription.xml).
pub(crate) const CATEGORIES: [&str; 4] = ["logStatusError", "logStatusWarning", "logEvents", "logDebug"];

/// Call-sequence states an instance can be in (StepInProgress never: steps
/// are synchronous). StepFailed and StepCanceled are reached only through
/// restored FMU states whose call-sequence byte was rewritten.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum St {
    Instantiated,
    Init,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
}

impl St {
    /// The index the FMU's serialised state stores (bit number of its mask).
    pub(crate) fn index(self) -> u8 {
        match self {
            St::Instantiated => 1,
            St::Init => 2,
            St::StepComplete => 5,
            St::StepFailed => 7,
            St::StepCanceled => 8,
            St::Terminated => 9,
            St::Error => 10,
        }
    }
    pub(crate) fn from_index(i: u8) -> Option<St> {
        [St::Instantiated, St::Init, St::StepComplete, St::StepFailed, St::StepCanceled, St::Terminated, St::Error]
            .into_iter()
            .find(|s| s.index() == i)
    }
}

/// Function groups of the FMI 2.0 CS state table (section 4.2.4 of the standard).
#[derive(Clone, Copy, Debug)]
pub(crate) enum F {
    SetDebugLogging,
    SetupExperiment,
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    Get,
    Set,
    FmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

/// The standard's table, written from the standard (not from the FMU's masks).
pub(crate) fn allowed(f: F, s: St) -> bool {
    use St::*;
    match f {
        F::SetDebugLogging | F::Reset | F::FmuState => true,
        F::SetupExperiment | F::EnterInit => s == Instantiated,
        F::ExitInit => s == Init,
        F::Terminate => matches!(s, StepComplete | StepFailed),
        F::Get | F::GetDirectionalDerivative => s != Instantiated,
        F::Set | F::SetRealInputDerivatives => matches!(s, Instantiated | Init | StepComplete),
        F::GetRealOutputDerivatives => matches!(s, StepComplete | StepFailed | StepCanceled | Terminated | Error),
        F::DoStep => s == StepComplete,
        F::CancelStep => false,
        F::GetStatus => matches!(s, StepComplete | StepFailed | Terminated),
    }
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Mv {
    R(f64),
    I(i32),
    S(String),
    B(bool),
}

pub(crate) fn start_values() -> Vec<Mv> {
    VARIABLES
        .iter()
        .map(|v| match (v.ty, v.start) {
            (_, Start::Real(x)) => Mv::R(x),
            (_, Start::Integer(i)) => Mv::I(i),
            (_, Start::Boolean(b)) => Mv::B(b),
            (_, Start::String(s)) => Mv::S(s.into()),
            (VarType::Real, Start::None) => Mv::R(0.0),
            (VarType::String, Start::None) => Mv::S(String::new()),
            (VarType::Boolean, Start::None) => Mv::B(false),
            (_, Start::None) => Mv::I(0),
        })
        .collect()
}

/// What the FMU must hold: also what an FMU state holds.
#[derive(Clone, Debug)]
pub(crate) struct Snap {
    pub(crate) st: St,
    pub(crate) time: f64,
    pub(crate) start: f64,
    pub(crate) stop: Option<f64>,
    pub(crate) last_successful: f64,
    /// Parameters and inputs (outputs are not predicted, only checked finite).
    pub(crate) vals: Vec<Mv>,
    /// fmi2ExitInitializationMode succeeded since instantiation or reset.
    pub(crate) initialized: bool,
}

impl Snap {
    pub(crate) fn fresh() -> Snap {
        Snap {
            st: St::Instantiated,
            time: 0.0,
            start: 0.0,
            stop: None,
            last_successful: 0.0,
            vals: start_values(),
            initialized: false,
        }
    }
}

pub(crate) fn index_of(vr: u32) -> Option<usize> {
    VARIABLES.iter().position(|v| v.vr == vr)
}

pub(crate) fn is_dem(v: &Variable) -> bool {
    v.name.starts_with("dem.")
}

/// Values known to give a Bekker/Janosi model that initialises and steps.
/// With only these set, fmi2ExitInitializationMode and fmi2DoStep must return
/// fmi2OK; anything else in range may be refused by the soil model (fmi2Error,
/// nothing changed).
pub(crate) fn safe_reals(v: &Variable) -> Vec<f64> {
    let start = match v.start {
        Start::Real(x) => x,
        _ => 0.0,
    };
    let extra: &[f64] = match v.name {
        "wheel.diameter" => &[0.4],
        "wheel.width" => &[0.2],
        "wheel.load" => &[500.0],
        "output.filter_window" => &[0.05],
        "v_travel" => &[0.05, 0.1],
        "omega" => &[0.3, 0.5],
        "slip_angle" => &[0.1, -0.2],
        "z" => &[0.3, 0.2],
        _ => &[],
    };
    std::iter::once(start).chain(extra.iter().copied()).collect()
}

/// Whether the values are all from the safe sets, so that the soil model must
/// accept them. The DEM parameters are ignored by the Bekker/Janosi model.
pub(crate) fn physics_safe(vals: &[Mv]) -> bool {
    let get = |name: &str| &vals[index_of(var(name).vr).unwrap()];
    let int = |name: &str| match get(name) {
        Mv::I(i) => *i,
        _ => unreachable!(),
    };
    if int("soil_model") != 1 {
        return false;
    }
    if !matches!(get("material"), Mv::S(s) if s == "1311" || s == "1111") {
        return false;
    }
    if int("vertical_mode") == 2 && int("drive_mode") != 1 {
        return false;
    }
    // The wheel-state interface refuses states that jump or are not unit
    // quaternions: random inputs are not safe there. The slip interface
    // ignores the wheel_state.* inputs.
    if int("kinematics") != 1 {
        return false;
    }
    let from_parameters = int("bekker.source") == 2;
    for (i, v) in VARIABLES.iter().enumerate() {
        if v.ty != VarType::Real || v.causality == Causality::Output || is_dem(v) {
            continue;
        }
        if v.name.starts_with("bekker.") && !from_parameters {
            continue;
        }
        if v.name.starts_with("wheel_state.") {
            continue;
        }
        let Mv::R(x) = vals[i] else { unreachable!() };
        let safe = if v.name.starts_with("bekker.") { &safe_reals(v)[..1] } else { &safe_reals(v)[..] };
        if !safe.iter().any(|s| s.to_bits() == x.to_bits()) {
            return false;
        }
    }
    true
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Want {
    Ok,
    Err,
    OkOrErr,
}

/// One live instance and what the model says of it.
pub(crate) struct Inst {
    pub(crate) fmu: Fmu,
    pub(crate) name: String,
    pub(crate) m: Snap,
    pub(crate) log_on: [bool; 4],
    /// After a doStep with noSetFMUStatePriorToCurrentPoint = true.
    pub(crate) no_restore_before: f64,
    /// FMU states this instance handed out, by address.
    pub(crate) states: HashMap<usize, Snap>,
}

#[derive(Default)]
pub(crate) struct Stats {
    /// (function, status) → count.
    pub(crate) calls: BTreeMap<(&'static str, Status), usize>,
    /// States calls were made in.
    pub(crate) states: BTreeMap<St, usize>,
    pub(crate) total: usize,
}
