//! The wheel-state interface (`kinematics = wheel_state`): the wheel's
//! multibody state in (`wheel_state.pos`, `.rot`, `.lin_vel`, `.ang_vel`,
//! world frame), checked, turned into the slip kinematics both soil models
//! run on ([`crate::scene::kinematics::derive`]), and the load out in the
//! world frame (`wheel_load.force`, `.moment`). README, "Wheel-state
//! interface"; docs/conventions.md, "Wheel state".

use super::variables::*;
use super::StepOutputs;
use crate::fmi2::model::Values;
use crate::scene::kinematics::{self, quaternion_norm, SlipKinematics, WheelState};
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Largest |‖q‖ − 1| of `wheel_state.rot` accepted.
pub const QUATERNION_TOLERANCE: f64 = 1e-6;
/// A step's position change may differ from the trapezoidal prediction
/// (v0 + v1)/2·Δt by at most `JUMP_ABS + JUMP_REL·(|v0| + |v1|)·Δt +
/// |v1 − v0|·Δt/2` [m]: the last term is the most a velocity that moves
/// monotonically from v0 to v1 within the step (a step change included) can
/// take the position off the trapezoid, the middle one room for any smooth
/// motion. A position that stands still while both velocities say 1 m/s is
/// refused once (|v|·Δt)/2 exceeds 1 mm.
pub const JUMP_ABS: f64 = 1e-3;
/// See [`JUMP_ABS`].
pub const JUMP_REL: f64 = 0.25;
/// Camber above which Bekker/Janosi logs (once) that it ignores it [rad].
pub const BEKKER_CAMBER_WARN: f64 = 1e-3;
/// Camber above which Bekker/Janosi refuses the state [rad] (30°): its
/// upright contact patch is then no model of the wheel.
pub const BEKKER_CAMBER_MAX: f64 = std::f64::consts::FRAC_PI_6;

use super::wheel_vars::{WheelVars, WHEEL};

/// The name prefix of wheel `k`'s (0-based) inputs: none for wheel 1 (its
/// `wheel[1].*` are aliases of the unprefixed names), `wheel[k].` otherwise.
pub fn prefix(k: usize) -> String {
    if k == 0 {
        String::new()
    } else {
        format!("wheel[{}].", k + 1)
    }
}

/// The wheel state as set (wheel 1).
pub fn read(values: &Values) -> WheelState {
    read_wheel(values, &WHEEL[0])
}

/// Wheel `w`'s state as set.
pub fn read_wheel(values: &Values, w: &WheelVars) -> WheelState {
    WheelState {
        pos: w.pos.map(|h| values.real(h)),
        rot: w.rot.map(|h| values.real(h)),
        lin_vel: w.lin_vel.map(|h| values.real(h)),
        ang_vel: w.ang_vel.map(|h| values.real(h)),
    }
}

/// The wheel state as set (wheel 1), checked (finite, unit quaternion, a heading), and its slip kinematics.
pub fn read_checked(values: &Values) -> Result<(WheelState, SlipKinematics), String> {
    read_checked_wheel(values, 0)
}

/// Wheel `k`'s (0-based) state as set, checked, and its slip kinematics.
pub fn read_checked_wheel(values: &Values, k: usize) -> Result<(WheelState, SlipKinematics), String> {
    let w = &WHEEL[k];
    let pre = prefix(k);
    let st = read_wheel(values, w);
    for (group, hs, xs) in [
        ("pos", &w.pos[..], &st.pos[..]),
        ("rot", &w.rot[..], &st.rot[..]),
        ("lin_vel", &w.lin_vel[..], &st.lin_vel[..]),
        ("ang_vel", &w.ang_vel[..], &st.ang_vel[..]),
    ] {
        if let Some((h, x)) = hs.iter().zip(xs).find(|(_, x)| !x.is_finite()) {
            return Err(format!(
                "{} = {x} is not finite ({pre}wheel_state.{group}). Remedy: set every {pre}wheel_state input to a finite number",
                VARIABLES[h.row()].name
            ));
        }
    }
    let n = quaternion_norm(&st.rot);
    if (n - 1.0).abs() > QUATERNION_TOLERANCE {
        return Err(format!(
            "{pre}wheel_state.rot.{{e0,e1,e2,e3}} = ({}, {}, {}, {}) has norm {n}, not 1 (tolerance {QUATERNION_TOLERANCE}): it is no rotation. \
             Remedy: pass the wheel body's unit orientation quaternion (e0 the scalar part), normalised",
            st.rot[0], st.rot[1], st.rot[2], st.rot[3]
        ));
    }
    let kin = kinematics::derive(&st).map_err(|e| {
        format!("{pre}wheel_state.rot: {e}. Remedy: an orientation whose spin axis (body y) is not vertical")
    })?;
    Ok((st, kin))
}

/// What the model remembers of the wheel state between steps: the last
/// state (for the jump check) and whether the camber warning was given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Track {
    /// Time of the last state [s].
    t: f64,
    /// Its position [m].
    pos: [f64; 3],
    /// Its velocity [m/s].
    vel: [f64; 3],
    /// Bekker/Janosi has logged that it ignores the camber.
    pub camber_warned: bool,
}

impl Track {
    /// The track of the state at time `t`.
    pub fn new(t: f64, st: &WheelState) -> Track {
        Track { t, pos: st.pos, vel: st.lin_vel, camber_warned: false }
    }

    /// Refuse a state at time `t` whose position did not follow from the
    /// last one and the two velocities (see [`JUMP_ABS`]).
    pub fn check_jump(&self, t: f64, st: &WheelState) -> Result<(), String> {
        let dt = t - self.t;
        let (p0, p1) = (Vector3::from(self.pos), Vector3::from(st.pos));
        let (v0, v1) = (Vector3::from(self.vel), Vector3::from(st.lin_vel));
        let moved = p1 - p0;
        let predicted = (v0 + v1) * (0.5 * dt);
        let off = (moved - predicted).norm();
        let allowed = JUMP_ABS + (JUMP_REL * (v0.norm() + v1.norm()) + 0.5 * (v1 - v0).norm()) * dt.abs();
        if off > allowed {
            return Err(format!(
                "wheel_state.pos jumped: from ({:.6}, {:.6}, {:.6}) m at t = {} s to ({:.6}, {:.6}, {:.6}) m at t = {t} s, a change of \
                 {:.6} m, while wheel_state.lin_vel ({:.4}, {:.4}, {:.4}) -> ({:.4}, {:.4}, {:.4}) m/s accounts for {:.6} m (trapezoidal \
                 rule): {off:.6} m apart, more than the {allowed:.6} m allowed ({JUMP_ABS} m + ({JUMP_REL} x (|v0| + |v1|) + |v1 - v0|/2) x step). \
                 Remedy: send positions and velocities of one consistent motion, in metres and m/s, every communication step",
                p0.x,
                p0.y,
                p0.z,
                self.t,
                p1.x,
                p1.y,
                p1.z,
                moved.norm(),
                v0.x,
                v0.y,
                v0.z,
                v1.x,
                v1.y,
                v1.z,
                predicted.norm()
            ));
        }
        Ok(())
    }

    /// The position of the last state [m].
    pub fn pos(&self) -> [f64; 3] {
        self.pos
    }

    /// Move on to the state at `t`.
    pub fn advance(&mut self, t: f64, st: &WheelState) {
        self.t = t;
        self.pos = st.pos;
        self.vel = st.lin_vel;
    }

    /// Whether a restored track is one this model could have made.
    pub fn check(&self) -> Result<(), String> {
        if [self.t].iter().chain(&self.pos).chain(&self.vel).all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err("model state is corrupt: its wheel-state track holds a non-finite number".into())
        }
    }
}

/// The yaw rotation about world z.
pub fn yaw(angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle)
}

/// Rotate the load outputs (`wheel_load.*`, indices 10–15) of `o` from the
/// slip interface's ground frame into the world, whose x is at `travel_yaw`.
/// The wheel-frame (Fx … Mz) and travel-frame (drawbar pull, side force)
/// outputs stay as they are.
pub fn slip_frame_to_world(o: &mut StepOutputs, travel_yaw: f64) {
    if travel_yaw == 0.0 {
        return;
    }
    let q = yaw(travel_yaw);
    for at in [10, 13] {
        let v = q * Vector3::new(o.forces[at], o.forces[at + 1], o.forces[at + 2]);
        o.forces[at..at + 3].copy_from_slice(v.as_slice());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values_with(rot: [f64; 4]) -> Values {
        let mut v = Values::from_table(VARIABLES);
        for (h, x) in WHEEL[0].rot.iter().zip(rot) {
            v.set_real(*h, x);
        }
        v
    }

    #[test]
    fn a_quaternion_off_unit_norm_is_refused_naming_the_variable_and_the_norm() {
        let e = read_checked(&values_with([1.001, 0.0, 0.0, 0.0])).unwrap_err();
        assert!(e.contains("wheel_state.rot") && e.contains("norm 1.001"), "{e}");
        // within the tolerance it is taken (normalised)
        let (_, k) = read_checked(&values_with([1.0 + 0.5e-6, 0.0, 0.0, 0.0])).unwrap();
        assert_eq!(k.heading, 0.0);
        let e = read_checked(&values_with([0.0; 4])).unwrap_err();
        assert!(e.contains("norm 0"), "{e}");
        let mut v = values_with([1.0, 0.0, 0.0, 0.0]);
        v.set_real(WHEEL_STATE_LIN_VEL_Y, f64::NAN);
        let e = read_checked(&v).unwrap_err();
        assert!(e.contains("wheel_state.lin_vel.y = NaN"), "{e}");
    }

    #[test]
    fn the_start_values_are_the_slip_interfaces_default_kinematics() {
        let v = Values::from_table(VARIABLES);
        let (_, k) = read_checked(&v).unwrap();
        assert_eq!((k.v_travel, k.omega, k.beta), (v.real(V_TRAVEL), v.real(OMEGA), v.real(SLIP_ANGLE)));
    }

    #[test]
    fn a_position_that_jumps_is_refused_and_smooth_motion_is_not() {
        let st = |x: f64, v: f64| WheelState {
            pos: [x, 0.0, 0.25],
            rot: [1.0, 0.0, 0.0, 0.0],
            lin_vel: [v, 0.0, 0.0],
            ..Default::default()
        };
        let h = 0.01;
        let tr = Track::new(0.0, &st(0.4, 1.0));
        // constant speed, a velocity step from rest, uniform acceleration: accepted
        assert!(tr.check_jump(h, &st(0.4 + h, 1.0)).is_ok());
        assert!(Track::new(0.0, &st(0.4, 0.0)).check_jump(h, &st(0.4 + 1.0 * h, 1.0)).is_ok());
        assert!(tr.check_jump(h, &st(0.4 + 1.0 * h + 0.5 * 20.0 * h * h, 1.2)).is_ok());
        // a position that stands still while the velocity says 1 m/s
        let e = tr.check_jump(h, &st(0.4, 1.0)).unwrap_err();
        assert!(e.contains("wheel_state.pos jumped") && e.contains("0.400000") && e.contains("0.010000"), "{e}");
        // a position sent in millimetres
        assert!(tr.check_jump(h, &st(410.0, 1.0)).is_err());
        // a step backward against the velocity
        assert!(tr.check_jump(h, &st(0.4 - h, 1.0)).is_err());
    }
}
