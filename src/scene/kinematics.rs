//! Wheel kinematics shared by both soil models: the drive modes, the
//! slip ratio (eq. 14 projected on the heading; docs/conventions.md), and the
//! slip kinematics derived from a multibody wheel state (position, orientation
//! quaternion, linear and angular velocity; docs/conventions.md, "Wheel state").

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Which of the wheel's velocities are given; the others are free.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Drive {
    /// v_travel and omega given (prescribed slip).
    Prescribed,
    /// omega free, no driving torque.
    Towed,
    /// v_travel free, no drawbar load.
    SelfPropelled,
}

/// Largest |v·cos(beta)/(omega·r)| the slip ratio resolves: a wheel whose rim
/// turns slower than a millionth of its travel speed counts as locked.
pub const SLIP_SPEED_RATIO_CAP: f64 = 1e6;

/// Slip ratio `i = 1 − v·cos(beta)/(omega·r)` for travel speed `v`, spin
/// `omega`, side slip `beta`, radius `r` (eq. 14 projected on the heading).
///
/// Convention where eq. 14 has no value: a wheel at rest (both speeds 0) has
/// i = 0; a locked wheel (omega·r = 0 while it travels, forward or backward)
/// has i = 1 − 10⁶, the limit of eq. 14 as the rim speed falls to a
/// millionth of the travel speed. The speed ratio is capped at ±10⁶, so i
/// is finite and continuous in omega up to the lock.
pub fn slip_ratio(v: f64, omega: f64, beta: f64, r: f64) -> f64 {
    let rim = omega * r;
    let along = v * beta.cos();
    if along.abs() < 1e-12 {
        return if rim.abs() < 1e-12 { 0.0 } else { 1.0 };
    }
    let q = if rim.abs() < 1e-12 {
        SLIP_SPEED_RATIO_CAP
    } else {
        (along / rim).clamp(-SLIP_SPEED_RATIO_CAP, SLIP_SPEED_RATIO_CAP)
    };
    1.0 - q
}

/// Whether the wheel is locked: it travels while its rim turns slower than
/// [`SLIP_SPEED_RATIO_CAP`] allows (see [`slip_ratio`]).
pub fn is_locked(v: f64, omega: f64, beta: f64, r: f64) -> bool {
    let along = (v * beta.cos()).abs();
    along >= 1e-12 && (omega * r).abs() * SLIP_SPEED_RATIO_CAP <= along
}

/// A wheel's state as a multibody code hands it over: world frame (ISO 8855,
/// z up), SI units. `rot` is the unit quaternion (e0 scalar) of the wheel body
/// frame → world; the body's y axis is the spin axis. The rotation about the
/// spin axis (the wheel's angle of roll) does not matter: a master may spin
/// the body frame with the wheel or not.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelState {
    /// Wheel centre [m].
    pub pos: [f64; 3],
    /// Orientation quaternion (e0, e1, e2, e3), e0 the scalar part.
    pub rot: [f64; 4],
    /// Velocity of the wheel centre [m/s].
    pub lin_vel: [f64; 3],
    /// Angular velocity of the wheel body [rad/s].
    pub ang_vel: [f64; 3],
}

/// The slip kinematics of a [`WheelState`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipKinematics {
    /// Yaw of the heading from world x [rad]: the heading is the spin axis
    /// crossed with world z (the body x axis projected on the ground plane
    /// when the body frame is not pitched).
    pub heading: f64,
    /// Camber γ [rad]: the spin axis' tilt out of the ground plane,
    /// γ = asin(y_body · z), positive by the right hand about the heading
    /// (the wheel's top leans to its right, −y).
    pub camber: f64,
    /// Spin ω = ang_vel · y_body [rad/s], positive rolling forward.
    pub omega: f64,
    /// Signed travel speed in the ground plane [m/s]: positive when the
    /// wheel moves within 90° of its heading, negative when reversing.
    pub v_travel: f64,
    /// Side slip β [rad] as the slip interface's `slip_angle`: the yaw of
    /// the heading from the travel direction (from the reversed travel
    /// direction when reversing), positive to the left; |β| ≤ 90°.
    pub beta: f64,
    /// Yaw of the slip interface's ground x axis in the world [rad]: the
    /// travel direction, reversed when reversing (heading − β).
    pub travel_yaw: f64,
    /// Rate of the heading [rad/s], from the angular velocity.
    pub heading_rate: f64,
    /// Rate of the camber [rad/s], from the angular velocity.
    pub camber_rate: f64,
}

/// Largest tilt of the spin axis from the vertical at which a heading is
/// still defined: |y_body · z| must stay below 1 − this.
pub const VERTICAL_AXIS_TOLERANCE: f64 = 1e-9;

/// The norm of a quaternion (e0, e1, e2, e3).
pub fn quaternion_norm(q: &[f64; 4]) -> f64 {
    Quaternion::new(q[0], q[1], q[2], q[3]).norm()
}

/// The rotation of a wheel state's quaternion, normalised (the caller checks the norm).
pub fn rotation_of(q: &[f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// The slip kinematics of a wheel state: heading, camber, spin, travel
/// speed and side slip (docs/conventions.md, "Wheel state"). Fails only
/// where no heading exists (the spin axis vertical) or on non-finite input.
pub fn derive(state: &WheelState) -> Result<SlipKinematics, String> {
    let finite = state.pos.iter().chain(&state.rot).chain(&state.lin_vel).chain(&state.ang_vel).all(|x| x.is_finite());
    if !finite {
        return Err("the wheel state holds a non-finite number".into());
    }
    let y = rotation_of(&state.rot) * Vector3::y();
    let w = Vector3::from(state.ang_vel);
    // heading = y × z, of length cos γ
    let h = Vector3::new(y.y, -y.x, 0.0);
    let hn = h.norm();
    if hn <= VERTICAL_AXIS_TOLERANCE {
        return Err(format!(
            "the spin axis (body y = ({:.6}, {:.6}, {:.6})) is vertical: the wheel lies flat and has no heading",
            y.x, y.y, y.z
        ));
    }
    let heading = h.y.atan2(h.x) + 0.0;
    // + 0.0 here and below: a zero angle is 0, not −0 (signed zeros of the rotation).
    let camber = y.z.clamp(-1.0, 1.0).asin() + 0.0;
    let omega = w.dot(&y);
    // Rates: y turns with the angular velocity (its spin part drops out).
    let dy = w.cross(&y);
    let dh = Vector3::new(dy.y, -dy.x, 0.0);
    let heading_rate = (h.x * dh.y - h.y * dh.x) / (hn * hn);
    let camber_rate = dy.z / hn;
    let (xh, yh) = (h / hn, Vector3::new(-h.y, h.x, 0.0) / hn);
    let v = Vector3::new(state.lin_vel[0], state.lin_vel[1], 0.0);
    let (along, across) = (v.dot(&xh), v.dot(&yh));
    let speed = along.hypot(across);
    if speed == 0.0 {
        return Ok(SlipKinematics {
            heading,
            camber,
            omega,
            v_travel: 0.0,
            beta: 0.0,
            travel_yaw: heading,
            heading_rate,
            camber_rate,
        });
    }
    // Travel direction = heading turned by −β (docs/conventions.md); when
    // reversing, the slip interface's x axis is the reversed travel direction.
    let s = if along < 0.0 { -1.0 } else { 1.0 };
    let beta = (-s * across).atan2(s * along) + 0.0;
    Ok(SlipKinematics {
        heading,
        camber,
        omega,
        v_travel: s * speed,
        beta,
        travel_yaw: heading - beta,
        heading_rate,
        camber_rate,
    })
}

/// The wheel frame (TYDEX C axes) of a heading and camber: x along the
/// heading in the ground plane, y along the spin axis, z = x × y; equal to
/// the yaw about z when the camber is 0.
pub fn wheel_frame(heading: f64, camber: f64) -> UnitQuaternion<f64> {
    let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), heading);
    if camber == 0.0 {
        yaw
    } else {
        yaw * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), camber)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(q: UnitQuaternion<f64>, v: [f64; 3], w: [f64; 3]) -> WheelState {
        let q = q.into_inner();
        WheelState { pos: [0.0, 0.0, 0.25], rot: [q.w, q.i, q.j, q.k], lin_vel: v, ang_vel: w }
    }

    #[test]
    fn identity_orientation_rolling_along_x_is_the_slip_interface() {
        let r = 0.26745;
        let k = derive(&state(UnitQuaternion::identity(), [0.3, 0.0, 0.0], [0.0, 1.4, 0.0])).unwrap();
        assert_eq!((k.heading, k.camber, k.beta, k.travel_yaw), (0.0, 0.0, 0.0, 0.0));
        assert_eq!((k.v_travel, k.omega), (0.3, 1.4));
        assert_eq!(slip_ratio(k.v_travel, k.omega, k.beta, r), slip_ratio(0.3, 1.4, 0.0, r));
    }

    #[test]
    fn yawed_wheel_with_side_slip_gives_heading_beta_and_slip() {
        // heading 40°, travel at 30°: the heading is 10° left of the travel (β = +10°)
        let r = 0.26745;
        let (psi, trav) = (40f64.to_radians(), 30f64.to_radians());
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), psi);
        let y = q * Vector3::y();
        let (v, w) = (0.5, 1.6);
        let st = state(q, [v * trav.cos(), v * trav.sin(), 0.0], [w * y.x, w * y.y, w * y.z]);
        let k = derive(&st).unwrap();
        assert!((k.heading - psi).abs() < 1e-12, "{k:?}");
        assert!((k.beta - 10f64.to_radians()).abs() < 1e-12, "{k:?}");
        assert!((k.travel_yaw - trav).abs() < 1e-12);
        assert!((k.v_travel - v).abs() < 1e-12 && (k.omega - w).abs() < 1e-12);
        assert_eq!(k.camber, 0.0);
        let i = slip_ratio(k.v_travel, k.omega, k.beta, r);
        assert!((i - (1.0 - v * 10f64.to_radians().cos() / (w * r))).abs() < 1e-12);
        // the heading turned right of the travel: β < 0
        let st = WheelState { lin_vel: [v * 50f64.to_radians().cos(), v * 50f64.to_radians().sin(), 0.0], ..st };
        assert!((derive(&st).unwrap().beta + 10f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn the_spin_angle_about_the_axle_does_not_change_the_kinematics() {
        // a master that spins the body frame with the wheel (as Chrono does)
        let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.3);
        let a = derive(&state(yaw, [0.2, 0.1, 0.0], [0.0, 0.0, 0.0])).unwrap();
        for roll in [0.5, 2.0, -3.0] {
            let q = yaw * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), roll);
            let b = derive(&state(q, [0.2, 0.1, 0.0], [0.0, 0.0, 0.0])).unwrap();
            assert!((a.heading - b.heading).abs() < 1e-12 && (a.beta - b.beta).abs() < 1e-12, "{a:?} {b:?}");
            assert!(b.camber.abs() < 1e-12);
        }
    }

    #[test]
    fn camber_is_the_spin_axis_tilt_positive_top_to_the_right() {
        let g = 5f64.to_radians();
        // rotation about the heading x by +γ lifts the spin axis: the top leans to −y
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), g);
        let k = derive(&state(q, [0.0; 3], [0.0; 3])).unwrap();
        assert!((k.camber - g).abs() < 1e-12 && (k.heading - 0.7).abs() < 1e-12, "{k:?}");
        assert!(
            (q * Vector3::z()).dot(&(UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7) * Vector3::y())) < 0.0
        );
        // the wheel frame of that heading and camber is the body frame
        assert!(wheel_frame(k.heading, k.camber).angle_to(&q) < 1e-12);
    }

    #[test]
    fn reversing_wheel_has_negative_speed_and_the_side_slip_of_the_mirror() {
        let psi = 0.4;
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), psi);
        // moving backward, 5° to the left of straight back
        let back = psi + std::f64::consts::PI + 5f64.to_radians();
        let k = derive(&state(q, [0.3 * back.cos(), 0.3 * back.sin(), 0.0], [0.0; 3])).unwrap();
        assert!((k.v_travel + 0.3).abs() < 1e-12, "{k:?}");
        // the slip interface at v_travel < 0: the heading is at β from ground x, the wheel moves along −x
        let x = k.travel_yaw;
        let v = [k.v_travel * x.cos(), k.v_travel * x.sin()];
        assert!((v[0] - 0.3 * back.cos()).abs() < 1e-12 && (v[1] - 0.3 * back.sin()).abs() < 1e-12);
        assert!(((x + k.beta) - psi).abs() < 1e-12);
        // its ground x is 5° left of the heading: the heading is 5° right of it
        assert!((k.beta + 5f64.to_radians()).abs() < 1e-12, "{k:?}");
    }

    #[test]
    fn heading_and_camber_rates_follow_the_angular_velocity() {
        let (psi, g) = (0.3, 0.1);
        let q = wheel_frame(psi, g);
        let w = [0.05, 1.5, 0.2]; // a yaw rate, a spin and a tilt rate, mixed
        let k0 = derive(&state(q, [0.0; 3], w)).unwrap();
        let dt = 1e-6;
        let q1 = UnitQuaternion::from_scaled_axis(Vector3::from(w) * dt) * q;
        let k1 = derive(&state(q1, [0.0; 3], w)).unwrap();
        assert!(((k1.heading - k0.heading) / dt - k0.heading_rate).abs() < 1e-5, "{k0:?}");
        assert!(((k1.camber - k0.camber) / dt - k0.camber_rate).abs() < 1e-5, "{k0:?}");
        assert!((k0.omega - Vector3::from(w).dot(&(q * Vector3::y()))).abs() < 1e-15);
    }

    #[test]
    fn a_vertical_spin_axis_has_no_heading() {
        let q = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
        let e = derive(&state(q, [0.0; 3], [0.0; 3])).unwrap_err();
        assert!(e.contains("vertical"), "{e}");
        assert!(derive(&WheelState { rot: [f64::NAN, 0.0, 0.0, 0.0], ..Default::default() }).is_err());
        assert!((quaternion_norm(&[1.0, 1.0, 1.0, 1.0]) - 2.0).abs() < 1e-15);
    }

    #[test]
    fn slip_ratio_follows_eq14_projected_on_the_heading() {
        let r = 0.26745;
        let w = 0.0976 / r;
        assert!((slip_ratio(0.0976 * (1.0 - 0.216), w, 0.0, r) - 0.216).abs() < 1e-12);
        let b = 12f64.to_radians();
        assert!((slip_ratio(0.0976 / b.cos(), w, b, r)).abs() < 1e-12);
        assert_eq!(slip_ratio(0.0, 0.0, 0.0, r), 0.0);
        // reversing: the same slip as forward with both speeds mirrored
        assert_eq!(slip_ratio(-0.0976 * (1.0 - 0.216), -w, 0.0, r), slip_ratio(0.0976 * (1.0 - 0.216), w, 0.0, r));
        // spinning in place: 100 % slip
        assert_eq!(slip_ratio(0.0, w, 0.0, r), 1.0);
    }

    #[test]
    fn locked_wheel_slip_ratio_is_eq14_saturated_not_zero() {
        let r = 0.26745;
        // issue 11: the DEM reported slip_ratio = 0 for a locked wheel
        for v in [0.1, -0.1, 1e-6] {
            let i = slip_ratio(v, 0.0, 0.0, r);
            assert_eq!(i, 1.0 - SLIP_SPEED_RATIO_CAP, "v = {v}");
            assert!(is_locked(v, 0.0, 0.0, r));
        }
        // continuous up to the lock: a rim at a millionth of the travel speed is locked too
        let v = 0.2;
        assert_eq!(slip_ratio(v, v / r * 1e-7, 0.0, r), 1.0 - SLIP_SPEED_RATIO_CAP);
        assert!((slip_ratio(v, v / r * 1e-3, 0.0, r) - (1.0 - 1e3)).abs() < 1e-6);
        assert!(!is_locked(v, v / r * 1e-3, 0.0, r));
        assert!(!is_locked(0.0, 0.0, 0.0, r));
    }
}
