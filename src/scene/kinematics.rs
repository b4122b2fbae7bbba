//! Wheel kinematics shared by both soil models: the drive modes and the
//! slip ratio (eq. 14 projected on the heading; docs/conventions.md).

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

#[cfg(test)]
mod tests {
    use super::*;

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
