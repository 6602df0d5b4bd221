//! Differential-drive kinematics (MODEL 3.1-3.2).

use crate::geometry::{wrap_angle, wrap_near, Vec2};

/// Where a robot is: its centre (cm) and heading (radians from +x, anticlockwise). The unit
/// vector of the heading is kept alongside, so that sensing and motion need no trigonometry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    pub position: Vec2,
    heading: f64,
    dir: Vec2,
}

impl Pose {
    pub fn new(x: f64, y: f64, heading: f64) -> Self {
        let heading = wrap_angle(heading);
        Self {
            position: Vec2::new(x, y),
            heading,
            dir: Vec2::from_angle(heading),
        }
    }

    /// A pose as the engine holds it, its direction already worked out from `heading`.
    pub(crate) fn from_parts(position: Vec2, heading: f64, dir: Vec2) -> Self {
        Self {
            position,
            heading,
            dir,
        }
    }

    pub fn heading(&self) -> f64 {
        self.heading
    }

    /// (cos heading, sin heading).
    pub fn dir(&self) -> Vec2 {
        self.dir
    }

    /// Turns by `delta` radians.
    pub fn turn(&mut self, delta: f64) {
        if delta != 0.0 {
            self.heading = wrap_near(self.heading + delta);
            self.dir = Vec2::from_angle(self.heading);
        }
    }

    /// [`Pose::turn`] of two poses, with the same bits; both sines and cosines at once.
    #[inline]
    pub fn turn_both(poses: &mut [Pose; 2], deltas: [f64; 2]) {
        if deltas[0] == 0.0 || deltas[1] == 0.0 {
            poses[0].turn(deltas[0]);
            poses[1].turn(deltas[1]);
            return;
        }
        let headings = [0, 1].map(|i| wrap_near(poses[i].heading + deltas[i]));
        let sin_cos = crate::trig::sin_cos_pair(headings);
        for i in 0..2 {
            poses[i].heading = headings[i];
            poses[i].dir = Vec2::new(sin_cos[i].1, sin_cos[i].0);
        }
    }
}

/// One forward-Euler step of a differential drive: the displacement of the centre and the
/// change of heading for wheel speeds (left, right) in cm/s over `dt` seconds.
/// `dir` is the heading's unit vector.
pub fn drive(dir: Vec2, left: f64, right: f64, wheel_separation: f64, dt: f64) -> (Vec2, f64) {
    let speed = 0.5 * (left + right);
    let turn_rate = (right - left) / wheel_separation;
    (dir * (speed * dt), turn_rate * dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turning_keeps_heading_and_direction_together() {
        let mut p = Pose::new(0.0, 0.0, 3.1);
        p.turn(0.1);
        assert!((p.heading() - (3.2 - std::f64::consts::TAU)).abs() < 1e-12);
        assert!((p.dir() - Vec2::from_angle(3.2)).norm() < 1e-12);
    }

    #[test]
    fn equal_wheels_drive_straight_along_the_heading() {
        let (d, dh) = drive(
            Vec2::from_angle(std::f64::consts::FRAC_PI_2),
            5.0,
            5.0,
            9.0,
            0.1,
        );
        assert!(d.x.abs() < 1e-12 && (d.y - 0.5).abs() < 1e-12 && dh == 0.0);
    }

    #[test]
    fn opposite_wheels_turn_in_place_anticlockwise_when_right_is_faster() {
        let (d, dh) = drive(Vec2::new(1.0, 0.0), -4.5, 4.5, 9.0, 0.1);
        assert_eq!(d, Vec2::ZERO);
        assert!((dh - 0.1).abs() < 1e-12);
    }

    #[test]
    fn one_wheel_moves_half_speed_and_turns() {
        let (d, dh) = drive(Vec2::new(1.0, 0.0), 6.0, 0.0, 9.0, 0.1);
        assert!((d.x - 0.3).abs() < 1e-12 && (dh + 6.0 / 9.0 * 0.1).abs() < 1e-12);
    }
}
