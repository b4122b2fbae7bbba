//! Several wheels on one soil (`wheels` = 1–4, kinematics = wheel_state):
//! what the model keeps per wheel beyond the first, the count's checks, and
//! the per-wheel outputs (src/soil/wheel_vars.rs declares the variables).

use super::bekker::rut::Ground;
use super::filter::Filter;
use super::variables::*;
use super::wheel_state::{self, Track};
use super::wheel_vars::{MAX_WHEELS, WHEEL};
use super::{StepOutputs, N_FORCES};
use crate::fmi2::model::Values;
use crate::scene::kinematics::{SlipKinematics, WheelState};
use serde::{Deserialize, Serialize};

/// A wheel after the first: its track and its output filter.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct Extra {
    pub track: Track,
    pub filter: Filter,
}

/// Wheels 2.. and, in Bekker/Janosi with the wheel-state interface, the
/// ground's rut memory.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(super) struct Many {
    pub more: Vec<Extra>,
    pub ground: Option<Ground>,
}

impl Many {
    /// Wheels 2.. at their start states, each with a fresh filter like `filter`; no ground yet.
    pub fn new(more: &[(WheelState, SlipKinematics)], t: f64, filter: &Filter) -> Many {
        let more = more.iter().map(|(st, _)| Extra { track: Track::new(t, st), filter: filter.clone() }).collect();
        Many { more, ground: None }
    }

    /// Whether a restored record is one the model could have made (`tracked`: wheel 1 has a track).
    pub fn check(&self, tracked: bool) -> Result<(), String> {
        if self.more.len() >= MAX_WHEELS || (!tracked && !self.more.is_empty()) {
            return Err(format!(
                "model state is corrupt: it holds {} wheels beyond the first (at most {} with kinematics = wheel_state)",
                self.more.len(),
                MAX_WHEELS - 1
            ));
        }
        for e in &self.more {
            e.track.check()?;
            e.filter.check()?;
        }
        self.ground.as_ref().map_or(Ok(()), |g| g.check())
    }
}

/// The `wheels` parameter, checked against the kinematics.
pub(super) fn wheels(values: &Values, kinematics: Kinematics) -> Result<usize, String> {
    let n = values.int(WHEELS);
    if !(1..=MAX_WHEELS as i32).contains(&n) {
        return Err(format!(
            "wheels = {n} is outside 1 to {MAX_WHEELS}: the FMU declares the variables of four wheels (wheel[1] to wheel[4]). \
             Remedy: wheels between 1 and {MAX_WHEELS}, or one FMU instance per group of four wheels"
        ));
    }
    if n > 1 && kinematics != Kinematics::WheelState {
        return Err(format!(
            "wheels = {n} needs kinematics = wheel_state (2): the slip interface (v_travel, omega, slip_angle, z) drives one wheel \
             along ground x and has no place for a second. Remedy: kinematics = 2 with wheel[k].wheel_state.* for each wheel, or wheels = 1"
        ));
    }
    Ok(n as usize)
}

/// Wheel `k`'s (0-based) message, naming the wheel for k ≥ 1.
pub(super) fn of_wheel(k: usize, m: String) -> String {
    if k == 0 {
        m
    } else {
        format!("wheel[{}]: {m}", k + 1)
    }
}

/// The states of the first `n` wheels, checked, with their kinematics.
pub(super) fn read_all(values: &Values, n: usize) -> Result<Vec<(WheelState, SlipKinematics)>, String> {
    (0..n).map(|k| wheel_state::read_checked_wheel(values, k)).collect()
}

/// The rut memory the Bekker/Janosi ground starts with.
pub(super) fn new_ground(values: &Values, wheels: usize) -> Result<Ground, String> {
    let cell = match values.real(BEKKER_RUT_CELL) {
        0.0 => values.real(WHEEL_WIDTH) / 10.0,
        c => c,
    };
    Ground::new(cell, values.real(BEKKER_RUT_K0), values.real(BEKKER_RUT_AU), values.real(BEKKER_RUT_KEEP), wheels).map_err(|e| {
        format!("{e}. Remedy: bekker.rut_cell > 0 (0 for wheel.width/10), bekker.rut_k0, bekker.rut_au and bekker.rut_keep >= 0")
    })
}

/// Write wheel `k`'s (0-based, k ≥ 1) outputs: the world-frame load as
/// filtered (`forces`, [`super::FILTERED`] order) and the derived kinematics.
/// Wheel 1's are the unprefixed outputs ([`super::write_outputs`]).
pub(super) fn write_wheel(values: &mut Values, k: usize, o: &StepOutputs, forces: &[f64; N_FORCES]) {
    let w = &WHEEL[k];
    for (h, x) in w.force.iter().chain(&w.moment).zip(&forces[10..16]) {
        values.set_real(*h, *x);
    }
    values.set_real(w.slip_ratio, o.slip);
    values.set_real(w.slip_angle, o.beta);
    values.set_real(w.camber, o.camber);
    values.set_real(w.sinkage, o.sinkage);
}

/// Zero the outputs of the wheels past the first `n`: every output is the
/// step's own, none a value left from before (a restored FMU state included).
pub(super) fn clear_unused(values: &mut Values, n: usize) {
    let zero = StepOutputs::default();
    for k in n.max(1)..MAX_WHEELS {
        write_wheel(values, k, &zero, &zero.forces);
    }
}
