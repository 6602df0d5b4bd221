//! Differential-drive kinematics (MODEL 3.1-3.2).

use crate::geometry::{wrap_angle, Vec2};

/// Where a robot is: its centre (cm) and heading (radians from +x, anticlockwise).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    pub position: Vec2,
    pub heading: f64,
}

impl Pose {
    pub fn new(x: f64, y: f64, heading: f64) -> Self {
        Self { position: Vec2::new(x, y), heading: wrap_angle(heading) }
    }
}

/// One forward-Euler step of a differential drive: the displacement of the centre and the
/// change of heading for wheel speeds (left, right) in cm/s over `dt` seconds.
pub fn drive(heading: f64, left: f64, right: f64, wheel_separation: f64, dt: f64) -> (Vec2, f64) {
    let speed = 0.5 * (left + right);
    let turn_rate = (right - left) / wheel_separation;
    (Vec2::from_angle(heading) * (speed * dt), turn_rate * dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_wheels_drive_straight_along_the_heading() {
        let (d, dh) = drive(std::f64::consts::FRAC_PI_2, 5.0, 5.0, 9.0, 0.1);
        assert!(d.x.abs() < 1e-12 && (d.y - 0.5).abs() < 1e-12 && dh == 0.0);
    }

    #[test]
    fn opposite_wheels_turn_in_place_anticlockwise_when_right_is_faster() {
        let (d, dh) = drive(0.0, -4.5, 4.5, 9.0, 0.1);
        assert_eq!(d, Vec2::ZERO);
        assert!((dh - 0.1).abs() < 1e-12);
    }

    #[test]
    fn one_wheel_moves_half_speed_and_turns() {
        let (d, dh) = drive(0.0, 6.0, 0.0, 9.0, 0.1);
        assert!((d.x - 0.3).abs() < 1e-12 && (dh + 6.0 / 9.0 * 0.1).abs() < 1e-12);
    }
}
