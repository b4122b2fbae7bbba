//! The per-wheel variables of several wheels on one soil (`wheels` = 1–4):
//! `wheel[k].wheel_state.*` in, `wheel[k].wheel_load.*` and the derived
//! slip ratio, slip angle, camber and sinkage out. FMI 2.0 has no arrays, so
//! all four wheels are declared and the first `wheels` used. Wheel 1's rows
//! are aliases (the same value reference) of the unprefixed `wheel_state.*`,
//! `wheel_load.*`, `slip_ratio`, `slip_angle_wheel`, `camber` and `sinkage`;
//! wheel k ≥ 2 has value references 300 + 100·(k − 2) + offset (README,
//! "Several wheels").

use super::variables::*;
use crate::fmi2::model::{RealVar, Variable};

/// Rows per wheel.
pub const PER_WHEEL: usize = 23;
/// Most wheels.
pub const MAX_WHEELS: usize = 4;

/// Offset of each per-wheel row in its wheel's block of value references.
const OFFSET: [u32; PER_WHEEL] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 20, 21, 22, 23, 24, 25, 30, 31, 32, 33];

/// The unprefixed row each per-wheel row is (wheel 1) or copies (type, start, unit).
const TEMPLATE: [RealVar; PER_WHEEL] = [
    WHEEL_STATE_POS_X,
    WHEEL_STATE_POS_Y,
    WHEEL_STATE_POS_Z,
    WHEEL_STATE_ROT_E0,
    WHEEL_STATE_ROT_E1,
    WHEEL_STATE_ROT_E2,
    WHEEL_STATE_ROT_E3,
    WHEEL_STATE_LIN_VEL_X,
    WHEEL_STATE_LIN_VEL_Y,
    WHEEL_STATE_LIN_VEL_Z,
    WHEEL_STATE_ANG_VEL_X,
    WHEEL_STATE_ANG_VEL_Y,
    WHEEL_STATE_ANG_VEL_Z,
    WHEEL_LOAD_FORCE_X,
    WHEEL_LOAD_FORCE_Y,
    WHEEL_LOAD_FORCE_Z,
    WHEEL_LOAD_MOMENT_X,
    WHEEL_LOAD_MOMENT_Y,
    WHEEL_LOAD_MOMENT_Z,
    SLIP_RATIO,
    SLIP_ANGLE_WHEEL,
    CAMBER,
    SINKAGE,
];

/// Names and descriptions of the per-wheel rows, from (suffix, unprefixed name) pairs.
macro_rules! per_wheel {
    ($(($s:literal, $base:literal)),* $(,)?) => {
        const NAMES: [[&str; PER_WHEEL]; MAX_WHEELS] = [
            [$(concat!("wheel[1].", $s)),*],
            [$(concat!("wheel[2].", $s)),*],
            [$(concat!("wheel[3].", $s)),*],
            [$(concat!("wheel[4].", $s)),*],
        ];
        const DESCRIPTIONS: [[&str; PER_WHEEL]; MAX_WHEELS] = [
            [$(concat!("Wheel 1: alias of ", $base, " (the same value reference)")),*],
            [$(concat!("Wheel 2 (used when wheels >= 2): as ", $base, " of wheel 1")),*],
            [$(concat!("Wheel 3 (used when wheels >= 3): as ", $base, " of wheel 1")),*],
            [$(concat!("Wheel 4 (used when wheels = 4): as ", $base, " of wheel 1")),*],
        ];
    };
}

per_wheel! {
    ("wheel_state.pos.x", "wheel_state.pos.x"),
    ("wheel_state.pos.y", "wheel_state.pos.y"),
    ("wheel_state.pos.z", "wheel_state.pos.z"),
    ("wheel_state.rot.e0", "wheel_state.rot.e0"),
    ("wheel_state.rot.e1", "wheel_state.rot.e1"),
    ("wheel_state.rot.e2", "wheel_state.rot.e2"),
    ("wheel_state.rot.e3", "wheel_state.rot.e3"),
    ("wheel_state.lin_vel.x", "wheel_state.lin_vel.x"),
    ("wheel_state.lin_vel.y", "wheel_state.lin_vel.y"),
    ("wheel_state.lin_vel.z", "wheel_state.lin_vel.z"),
    ("wheel_state.ang_vel.x", "wheel_state.ang_vel.x"),
    ("wheel_state.ang_vel.y", "wheel_state.ang_vel.y"),
    ("wheel_state.ang_vel.z", "wheel_state.ang_vel.z"),
    ("wheel_load.force.x", "wheel_load.force.x"),
    ("wheel_load.force.y", "wheel_load.force.y"),
    ("wheel_load.force.z", "wheel_load.force.z"),
    ("wheel_load.moment.x", "wheel_load.moment.x"),
    ("wheel_load.moment.y", "wheel_load.moment.y"),
    ("wheel_load.moment.z", "wheel_load.moment.z"),
    ("slip_ratio", "slip_ratio"),
    ("slip_angle", "slip_angle_wheel"),
    ("camber", "camber"),
    ("sinkage", "sinkage"),
}

const N_BASE: usize = BASE.len();
const N_ALL: usize = N_BASE + MAX_WHEELS * PER_WHEEL;

/// The value reference of row `j` of wheel `k` (0-based).
const fn vr_of(k: usize, j: usize) -> u32 {
    if k == 0 {
        BASE[TEMPLATE[j].row()].vr
    } else {
        300 + 100 * (k as u32 - 1) + OFFSET[j]
    }
}

const fn build() -> [Variable; N_ALL] {
    let mut out = [BASE[0]; N_ALL];
    let mut i = 0;
    while i < N_BASE {
        out[i] = BASE[i];
        i += 1;
    }
    let mut k = 0;
    while k < MAX_WHEELS {
        let mut j = 0;
        while j < PER_WHEEL {
            let b = BASE[TEMPLATE[j].row()];
            out[N_BASE + k * PER_WHEEL + j] =
                Variable { name: NAMES[k][j], vr: vr_of(k, j), description: DESCRIPTIONS[k][j], ..b };
            j += 1;
        }
        k += 1;
    }
    out
}

/// Every row: the unprefixed ones, then wheel 1's aliases, then wheels 2–4.
pub static ALL: [Variable; N_ALL] = build();

/// The handles of one wheel's variables.
#[derive(Debug, Clone, Copy)]
pub struct WheelVars {
    /// wheel_state.pos.{x,y,z}.
    pub pos: [RealVar; 3],
    /// wheel_state.rot.{e0,e1,e2,e3}.
    pub rot: [RealVar; 4],
    /// wheel_state.lin_vel.{x,y,z}.
    pub lin_vel: [RealVar; 3],
    /// wheel_state.ang_vel.{x,y,z}.
    pub ang_vel: [RealVar; 3],
    /// wheel_load.force.{x,y,z}.
    pub force: [RealVar; 3],
    /// wheel_load.moment.{x,y,z}.
    pub moment: [RealVar; 3],
    /// Slip ratio.
    pub slip_ratio: RealVar,
    /// Slip angle.
    pub slip_angle: RealVar,
    /// Camber.
    pub camber: RealVar,
    /// Sinkage.
    pub sinkage: RealVar,
}

/// Handle of row `j` of wheel `k`: wheel 1 reads and writes the unprefixed
/// rows (the FMI layer maps an alias's value reference to its first row).
const fn h(k: usize, j: usize) -> RealVar {
    if k == 0 {
        TEMPLATE[j]
    } else {
        RealVar::at(N_BASE + k * PER_WHEEL + j)
    }
}

const fn wheel(k: usize) -> WheelVars {
    WheelVars {
        pos: [h(k, 0), h(k, 1), h(k, 2)],
        rot: [h(k, 3), h(k, 4), h(k, 5), h(k, 6)],
        lin_vel: [h(k, 7), h(k, 8), h(k, 9)],
        ang_vel: [h(k, 10), h(k, 11), h(k, 12)],
        force: [h(k, 13), h(k, 14), h(k, 15)],
        moment: [h(k, 16), h(k, 17), h(k, 18)],
        slip_ratio: h(k, 19),
        slip_angle: h(k, 20),
        camber: h(k, 21),
        sinkage: h(k, 22),
    }
}

/// The handles of wheels 1–4.
pub const WHEEL: [WheelVars; MAX_WHEELS] = [wheel(0), wheel(1), wheel(2), wheel(3)];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::model::{Causality, Start};

    #[test]
    fn per_wheel_rows_are_named_numbered_and_typed_as_wheel_1s() {
        for (k, w) in WHEEL.iter().enumerate() {
            let all: Vec<RealVar> = w
                .pos
                .iter()
                .chain(&w.rot)
                .chain(&w.lin_vel)
                .chain(&w.ang_vel)
                .chain(&w.force)
                .chain(&w.moment)
                .chain(&[w.slip_ratio, w.slip_angle, w.camber, w.sinkage])
                .copied()
                .collect();
            for (j, hd) in all.iter().enumerate() {
                let row = &VARIABLES[N_BASE + k * PER_WHEEL + j];
                let used = &VARIABLES[hd.row()];
                assert_eq!(row.vr, used.vr, "{}", row.name);
                assert!(row.name.starts_with(&format!("wheel[{}].", k + 1)));
                let base = &VARIABLES[TEMPLATE[j].row()];
                assert_eq!((row.ty, row.causality, row.declared_type), (base.ty, base.causality, base.declared_type));
                assert_eq!(row.causality == Causality::Input, j < 13, "{}", row.name);
                assert_eq!(row.start, base.start, "{}", row.name);
                if k > 0 {
                    assert!((300..700).contains(&row.vr), "{} {}", row.name, row.vr);
                    let stem = row.name.split_once('.').unwrap().1;
                    let base_name = if stem == "slip_angle" { "slip_angle_wheel" } else { stem };
                    assert_eq!(base.name, base_name);
                }
            }
        }
        assert!(matches!(VARIABLES[WHEEL[3].pos[0].row()].start, Start::Real(_)));
    }
}
