//! Plane geometry: vectors and angles. The ray casts and the door's segment are worked out in
//! lanes in [`crate::engine`].

use std::ops::{Mul, Sub};

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vec2 {
    pub x: f64,
    pub y: f64,
}

impl Vec2 {
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// The unit vector at `angle` radians from +x, anticlockwise.
    pub fn from_angle(angle: f64) -> Self {
        let (s, c) = crate::trig::sin_cos(angle);
        Self { x: c, y: s }
    }

    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }

    pub fn norm(self) -> f64 {
        // plain sqrt: hypot's overflow guard costs much and values here are a few metres at most
        self.norm_sq().sqrt()
    }

    pub fn norm_sq(self) -> f64 {
        self.dot(self)
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}

/// Wraps any angle into (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let r = a.rem_euclid(TAU);
    if r > PI {
        r - TAU
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn vectors_measure_and_point_as_drawn() {
        assert!(close(Vec2::new(3.0, 4.0).norm(), 5.0));
        let up = Vec2::from_angle(std::f64::consts::FRAC_PI_2);
        assert!(close(up.x, 0.0) && close(up.y, 1.0));
        assert_eq!(
            Vec2::new(1.0, 2.0) - Vec2::new(0.5, 3.0) * 2.0,
            Vec2::new(0.0, -4.0)
        );
    }

    #[test]
    fn wrap_angle_stays_in_half_open_interval() {
        use std::f64::consts::PI;
        assert!(close(wrap_angle(3.0 * PI), PI));
        assert!(close(wrap_angle(-PI), PI));
        assert!(close(wrap_angle(0.5), 0.5));
        assert!(close(wrap_angle(-0.5 - 2.0 * PI), -0.5));
    }
}
