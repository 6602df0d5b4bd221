//! Plane geometry: vectors, segments and the ray casts the IR sensors need.

use std::ops::{Add, Mul, Neg, Sub};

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

    /// z-component of the 3-D cross product: positive when `o` is anticlockwise from `self`.
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }

    pub fn norm(self) -> f64 {
        // plain sqrt: hypot's overflow guard costs much and values here are a few metres at most
        self.norm_sq().sqrt()
    }

    /// Rotated by the angle whose unit vector is `by` (cos, sin).
    pub fn rotated(self, by: Vec2) -> Vec2 {
        Vec2::new(self.x * by.x - self.y * by.y, self.x * by.y + self.y * by.x)
    }

    pub fn norm_sq(self) -> f64 {
        self.dot(self)
    }

    /// Rotated a quarter turn anticlockwise.
    pub fn perp(self) -> Vec2 {
        Vec2::new(-self.y, self.x)
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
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

impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

/// A segment through the origin from `-half_length * dir` to `+half_length * dir`: the
/// door's axis. `s` is the signed position along it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentredSegment {
    pub dir: Vec2,
    pub half_length: f64,
}

impl CentredSegment {
    pub fn new(angle: f64, half_length: f64) -> Self {
        Self {
            dir: Vec2::from_angle(angle),
            half_length,
        }
    }

    /// Distance from `p` to the segment, squared.
    pub fn distance_sq(&self, p: Vec2) -> f64 {
        (p - self.point_at(self.nearest_s(p))).norm_sq()
    }

    /// Signed position along the segment of the point nearest to `p`.
    pub fn nearest_s(&self, p: Vec2) -> f64 {
        clamp_symmetric(p.dot(self.dir), self.half_length)
    }

    pub fn point_at(&self, s: f64) -> Vec2 {
        self.dir * s
    }

    pub fn distance(&self, p: Vec2) -> f64 {
        (p - self.point_at(self.nearest_s(p))).norm()
    }
}

/// Distance along the ray `origin + t dir` (unit `dir`) to a circle, if it hits with t >= 0.
pub fn ray_circle(origin: Vec2, dir: Vec2, centre: Vec2, radius: f64) -> Option<f64> {
    let oc = origin - centre;
    ray_circle_from(oc, oc.norm_sq() - radius * radius, dir)
}

/// [`ray_circle`] with the parts that do not depend on the direction given: `oc` = origin -
/// centre and `c` = |oc|^2 - radius^2, so that several rays from one origin share them.
#[inline]
pub(crate) fn ray_circle_from(oc: Vec2, c: f64, dir: Vec2) -> Option<f64> {
    let b = oc.dot(dir);
    if b > 0.0 && c > 0.0 {
        return None; // outside and heading away
    }
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let near = -b - root;
    if near >= 0.0 {
        Some(near)
    } else if -b + root >= 0.0 {
        Some(0.0) // the origin is inside the circle
    } else {
        None
    }
}

/// Distance along a ray to a rectangle centred at the origin, its long axis along `axis`,
/// with half-extents `half_length` (along `axis`) and `half_width` (across it).
pub fn ray_centred_box(
    origin: Vec2,
    dir: Vec2,
    axis: Vec2,
    half_length: f64,
    half_width: f64,
) -> Option<f64> {
    let normal = axis.perp();
    let o = [origin.dot(axis), origin.dot(normal)];
    let d = [dir.dot(axis), dir.dot(normal)];
    box_hit_in_frame(o, d, [half_length, half_width], f64::INFINITY)
}

/// The slab test of [`ray_centred_box`] in the box's own frame: origin `o`, direction `d` and
/// half extents `half`, each as (along the long axis, across it); only a hit nearer than
/// `limit` is reported. The thin axis is tried first, since its entry distance alone often
/// exceeds `limit`.
#[inline]
pub fn box_hit_in_frame(o: [f64; 2], d: [f64; 2], half: [f64; 2], limit: f64) -> Option<f64> {
    if (o[1] > half[1] && d[1] >= 0.0) || (o[1] < -half[1] && d[1] <= 0.0) {
        return None; // beside the box's long face and heading away from it
    }
    let (mut t_in, mut t_out) = (0.0f64, f64::INFINITY);
    for k in [1, 0] {
        if d[k].abs() < 1e-12 {
            if o[k].abs() > half[k] {
                return None;
            }
        } else {
            let a = (-half[k] - o[k]) / d[k];
            let b = (half[k] - o[k]) / d[k];
            let (near, far) = if a < b { (a, b) } else { (b, a) };
            if near > t_in {
                t_in = near;
            }
            if far < t_out {
                t_out = far;
            }
        }
        if t_in >= limit {
            return None;
        }
    }
    (t_in <= t_out).then_some(t_in)
}

/// Distance along a ray from inside the axis-aligned box |x| <= hx, |y| <= hy to its boundary.
pub fn ray_inner_box(origin: Vec2, dir: Vec2, hx: f64, hy: f64) -> f64 {
    let along = |o: f64, d: f64, h: f64| {
        if d > 1e-12 {
            (h - o) / d
        } else if d < -1e-12 {
            (-h - o) / d
        } else {
            f64::INFINITY
        }
    };
    let (tx, ty) = (along(origin.x, dir.x, hx), along(origin.y, dir.y, hy));
    let t = if tx < ty { tx } else { ty };
    if t > 0.0 {
        t
    } else {
        0.0
    }
}

/// Wraps an angle that is at most one turn outside (-pi, pi] back into it (cheap; for headings
/// that change by small steps).
pub fn wrap_near(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > PI {
        a - TAU
    } else if a <= -PI {
        a + TAU
    } else {
        a
    }
}

/// `x` clamped to [lo, hi] for lo <= hi: above hi gives hi, below lo gives lo, anything else
/// (NaN too) itself. Written as a min and then a max in the operand order of x86's
/// minsd/maxsd, so that LLVM emits those two instructions rather than branches.
#[inline]
pub fn clamp_between(x: f64, lo: f64, hi: f64) -> f64 {
    let below = if hi < x { hi } else { x };
    if lo > below {
        lo
    } else {
        below
    }
}

/// `x` clamped to [-h, h] for h >= 0 ([`clamp_between`]).
#[inline]
pub fn clamp_symmetric(x: f64, h: f64) -> f64 {
    clamp_between(x, -h, h)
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
    use std::f64::consts::FRAC_PI_2;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn cross_sign_is_anticlockwise_positive() {
        assert!(Vec2::new(1.0, 0.0).cross(Vec2::new(0.0, 1.0)) > 0.0);
        assert!(close(Vec2::new(3.0, 4.0).norm(), 5.0));
        assert_eq!(Vec2::new(1.0, 0.0).perp(), Vec2::new(0.0, 1.0));
    }

    #[test]
    fn segment_distance_inside_and_past_the_tips() {
        let seg = CentredSegment::new(0.0, 24.0);
        assert!(close(seg.distance(Vec2::new(10.0, 3.0)), 3.0));
        assert!(close(seg.distance(Vec2::new(27.0, 4.0)), 5.0));
        assert!(close(seg.nearest_s(Vec2::new(-30.0, 1.0)), -24.0));
        let vertical = CentredSegment::new(FRAC_PI_2, 24.0);
        assert!(close(vertical.distance(Vec2::new(2.0, 10.0)), 2.0));
    }

    #[test]
    fn ray_hits_circle_at_its_near_surface() {
        let t = ray_circle(Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(10.0, 0.0), 2.0).unwrap();
        assert!(close(t, 8.0));
        assert!(ray_circle(Vec2::ZERO, Vec2::new(-1.0, 0.0), Vec2::new(10.0, 0.0), 2.0).is_none());
        assert!(ray_circle(Vec2::ZERO, Vec2::new(0.0, 1.0), Vec2::new(10.0, 0.0), 2.0).is_none());
    }

    #[test]
    fn ray_hits_thin_box_from_above_and_along() {
        let up = Vec2::new(0.0, 1.0);
        let t = ray_centred_box(Vec2::new(5.0, -10.0), up, Vec2::new(1.0, 0.0), 24.0, 0.5).unwrap();
        assert!(close(t, 9.5));
        assert!(
            ray_centred_box(Vec2::new(30.0, -10.0), up, Vec2::new(1.0, 0.0), 24.0, 0.5).is_none()
        );
        let t = ray_centred_box(
            Vec2::new(-30.0, 0.2),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 0.0),
            24.0,
            0.5,
        )
        .unwrap();
        assert!(close(t, 6.0));
        // a 45-degree box seen along -x from (10, 10) is hit where its axis passes (10, 10)'s row
        let diag = Vec2::from_angle(std::f64::consts::FRAC_PI_4);
        let t =
            ray_centred_box(Vec2::new(20.0, 10.0), Vec2::new(-1.0, 0.0), diag, 24.0, 0.5).unwrap();
        assert!(close(t, 10.0 - 0.5 * 2f64.sqrt()), "{t}");
    }

    #[test]
    fn ray_leaves_inner_box_at_nearest_wall() {
        let t = ray_inner_box(Vec2::new(10.0, 0.0), Vec2::new(1.0, 0.0), 25.0, 60.0);
        assert!(close(t, 15.0));
        let d = Vec2::from_angle(std::f64::consts::FRAC_PI_4);
        let t = ray_inner_box(Vec2::new(20.0, 50.0), d, 25.0, 60.0);
        assert!(close(t, 5.0 * 2f64.sqrt()));
    }

    #[test]
    fn wrap_angle_stays_in_half_open_interval() {
        use std::f64::consts::PI;
        assert!(close(wrap_angle(3.0 * PI), PI));
        assert!(close(wrap_angle(-PI), PI));
        assert!(close(wrap_angle(0.5), 0.5));
        assert!(close(wrap_angle(-0.5 - 2.0 * PI), -0.5));
    }

    #[test]
    fn symmetric_clamp_is_the_plain_comparisons_bit_for_bit() {
        let plain = |x: f64, h: f64| {
            if x > h {
                h
            } else if x < -h {
                -h
            } else {
                x
            }
        };
        for x in [
            3.5,
            -3.5,
            2.0,
            -2.0,
            1.25,
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert_eq!(
                clamp_symmetric(x, 2.0).to_bits(),
                plain(x, 2.0).to_bits(),
                "{x}"
            );
        }
        assert!(clamp_symmetric(f64::NAN, 2.0).is_nan());
        assert_eq!(clamp_symmetric(-1.0, 0.0).to_bits(), (-0.0f64).to_bits());
    }
}
