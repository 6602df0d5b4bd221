//! The revolving door (MODEL 2): a bar through the pivot that turns only while both robots
//! press on it with torques of the environment's sign, and is otherwise a fixed obstacle.

use crate::config::Config;
use crate::geometry::{CentredSegment, Vec2};
use crate::sim::arena::Rotation;

/// The two halves of the bar, named by where they lie when the door is closed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arm {
    /// Negative positions along the bar (x < 0 when closed).
    West,
    /// Positive positions along the bar (x > 0 when closed).
    East,
}

impl Arm {
    pub fn bit(self) -> u8 {
        match self {
            Arm::West => 1,
            Arm::East => 2,
        }
    }
}

/// A robot pressing on the bar this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Press {
    /// Sign of the torque about the pivot (+1 anticlockwise).
    torque_sign: f64,
    /// Commanded displacement along the bar's normal, magnitude (cm).
    normal_push: f64,
    /// Position of the contact point along the bar, from the pivot (cm, east positive).
    along: f64,
    /// Distance of the contact point from the pivot, at least `min_lever` (cm).
    lever: f64,
}

impl Press {
    /// Sign of the torque about the pivot (+1 anticlockwise).
    pub fn torque_sign(&self) -> f64 {
        self.torque_sign
    }

    /// The arm pressed on.
    pub fn arm(&self) -> Arm {
        if self.along > 0.0 {
            Arm::East
        } else {
            Arm::West
        }
    }
}

/// Fixed door geometry and rules, derived once from the config.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Door {
    pub half_length: f64,
    pub half_thickness: f64,
    /// A robot's centre can come no closer to the axis than this (radius + half-thickness).
    pub clearance: f64,
    /// A robot's centre within this distance of the axis touches the bar.
    pub touch_distance: f64,
    pub max_angle: f64,
    pub(crate) min_lever: f64,
    pub(crate) sweep_halvings: u32,
    /// The two pushers' distances from the pivot must add up to this for the door to turn.
    pub(crate) min_lever_sum: f64,
    /// Robot-bar contact friction coefficient.
    pub(crate) friction: f64,
}

impl Door {
    pub fn new(c: &Config) -> Self {
        let clearance = c.robot.radius + c.door.half_thickness;
        Self {
            half_length: c.door.half_length,
            half_thickness: c.door.half_thickness,
            clearance,
            touch_distance: clearance + c.door.touch_margin,
            max_angle: c.door.max_angle_deg.to_radians(),
            min_lever: c.door.min_lever,
            sweep_halvings: c.door.sweep_halvings,
            min_lever_sum: c.door.min_lever_sum,
            friction: c.door.friction,
        }
    }

    /// Whether robots grip the bar they press on (`door.friction` > 0).
    #[inline(always)]
    pub fn has_friction(&self) -> bool {
        self.friction != 0.0
    }

    #[inline(always)]
    pub fn axis(&self, angle: f64) -> CentredSegment {
        CentredSegment::new(angle, self.half_length)
    }

    /// The arm a robot centred at `p` touches, if any (MODEL 5.4).
    pub fn touching_arm(&self, axis: &CentredSegment, p: Vec2) -> Option<Arm> {
        if self.clearly_apart(axis, p) {
            return None;
        }
        let s = axis.nearest_s(p);
        if (p - axis.point_at(s)).norm() > self.touch_distance {
            None
        } else if s > 0.0 {
            Some(Arm::East)
        } else if s < 0.0 {
            Some(Arm::West)
        } else {
            None
        }
    }

    /// Whether a centre at `p` is so far from the bar's line that it cannot touch the bar:
    /// a cheap test before the exact one (the distance to the bar is at least that to its line).
    #[inline]
    fn clearly_apart(&self, axis: &CentredSegment, p: Vec2) -> bool {
        p.dot(axis.dir.perp()).abs() > self.touch_distance + 1e-6
    }

    /// How a robot at `p` commanding `displacement` presses on the bar, if it does (MODEL 2.4).
    #[inline(always)]
    fn press(&self, axis: &CentredSegment, p: Vec2, displacement: Vec2) -> Option<Press> {
        if self.clearly_apart(axis, p) {
            return None;
        }
        let s = axis.nearest_s(p);
        let contact = axis.point_at(s);
        let towards = contact - p;
        let dist = towards.norm();
        if dist > self.touch_distance || dist == 0.0 || displacement.dot(towards) <= 0.0 {
            return None;
        }
        let torque = contact.cross(displacement);
        if torque == 0.0 {
            return None;
        }
        Some(Press {
            torque_sign: torque.signum(),
            normal_push: displacement.dot(axis.dir.perp()).abs(),
            along: s,
            lever: s.abs().max(self.min_lever),
        })
    }

    /// How each robot presses on the bar this cycle, if it does.
    #[inline(always)]
    pub fn presses(
        &self,
        axis: &CentredSegment,
        centres: [Vec2; 2],
        displacements: [Vec2; 2],
    ) -> [Option<Press>; 2] {
        // written out: `map` over the pair went through an out-of-line, portable `try_map`
        [
            self.press(axis, centres[0], displacements[0]),
            self.press(axis, centres[1], displacements[1]),
        ]
    }

    /// The door's angle after this cycle's pushes (see [`Door::turn`]).
    pub fn turned(
        &self,
        angle: f64,
        axis: &CentredSegment,
        rotation: Rotation,
        centres: [Vec2; 2],
        displacements: [Vec2; 2],
    ) -> f64 {
        let presses = self.presses(axis, centres, displacements);
        self.turn(angle, axis, rotation, centres, presses)
    }

    /// The door's angle after this cycle's `presses`. It turns only when both robots press
    /// with the torque sign `rotation` allows and, with a hinge threshold, far enough from the
    /// pivot together; as far as the slower contact point goes, never past `max_angle` and
    /// never sweeping into a robot's body.
    #[inline(always)]
    pub fn turn(
        &self,
        angle: f64,
        axis: &CentredSegment,
        rotation: Rotation,
        centres: [Vec2; 2],
        presses: [Option<Press>; 2],
    ) -> f64 {
        let sign = rotation.sign();
        let [Some(a), Some(b)] = presses else {
            return angle;
        };
        if a.torque_sign != sign || b.torque_sign != sign || angle * sign >= self.max_angle {
            return angle;
        }
        // the hinge holds against two pushes too close to the pivot (MODEL 2.9)
        if a.along.abs() + b.along.abs() < self.min_lever_sum {
            return angle;
        }
        let limit = sign * self.max_angle;
        let mut step = (a.normal_push / a.lever).min(b.normal_push / b.lever);
        for _ in 0..=self.sweep_halvings {
            let candidate = if sign > 0.0 {
                (angle + step).min(limit)
            } else {
                (angle - step).max(limit)
            };
            if self.clear_of(axis, &self.axis(candidate), &centres) {
                return candidate;
            }
            step *= 0.5;
        }
        angle
    }

    /// Whether turning from `from` to `to` keeps every robot's body off the bar.
    fn clear_of(&self, old: &CentredSegment, new: &CentredSegment, centres: &[Vec2; 2]) -> bool {
        centres.iter().all(|&p| {
            let d = new.distance(p);
            d >= self.clearance - 1e-9 || d >= old.distance(p)
        })
    }

    /// A pressing robot's displacement after contact friction (MODEL 2.9): its motion along the
    /// bar is cut by `friction` times its motion into the bar, so that within the friction cone
    /// it does not slide. Without friction, or without a press, the displacement is unchanged.
    #[inline(always)]
    pub fn with_friction(&self, axis: &CentredSegment, press: Option<Press>, d: Vec2) -> Vec2 {
        let Some(press) = press else {
            return d;
        };
        let along = d.dot(axis.dir);
        let grip = self.friction * press.normal_push;
        let kept = if along.abs() <= grip {
            0.0
        } else {
            along - grip.copysign(along)
        };
        d - axis.dir * (along - kept)
    }

    /// Where a robot heading from `from` to `target` ends up when the bar blocks it: the part
    /// of its motion into the bar is removed, so it slides along (MODEL 2.6).
    pub fn slide(&self, axis: &CentredSegment, target: Vec2) -> Vec2 {
        let nearest = axis.point_at(axis.nearest_s(target));
        let out = target - nearest;
        let d = out.norm();
        if d >= self.clearance || d == 0.0 {
            target
        } else {
            nearest + out * (self.clearance / d)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn door() -> Door {
        Door::new(&Config::default())
    }

    const UP: Vec2 = Vec2::new(0.0, 0.5);
    const DOWN: Vec2 = Vec2::new(0.0, -0.5);

    #[test]
    fn touching_assigns_the_arm_by_the_nearest_point() {
        let d = door();
        assert_eq!(
            d.touching_arm(&d.axis(0.0), Vec2::new(12.0, -6.39)),
            Some(Arm::East)
        );
        assert_eq!(
            d.touching_arm(&d.axis(0.0), Vec2::new(-3.0, 6.3)),
            Some(Arm::West)
        );
        assert_eq!(d.touching_arm(&d.axis(0.0), Vec2::new(12.0, -6.5)), None);
        assert_eq!(
            d.touching_arm(&d.axis(FRAC_PI_2), Vec2::new(6.3, 10.0)),
            Some(Arm::East)
        );
    }

    #[test]
    fn both_pushing_the_allowed_way_turn_it_as_far_as_the_slower_contact() {
        let d = door();
        // lower robot on the east arm pushing up, upper robot on the west arm pushing down
        let centres = [Vec2::new(12.0, -6.3), Vec2::new(-10.0, 6.3)];
        let angle = d.turned(
            0.0,
            &d.axis(0.0),
            Rotation::Anticlockwise,
            centres,
            [UP, DOWN],
        );
        assert!((angle - 0.5 / 12.0).abs() < 1e-12, "{angle}");
        // the same pushes in a clockwise environment leave it shut
        assert_eq!(
            d.turned(0.0, &d.axis(0.0), Rotation::Clockwise, centres, [UP, DOWN]),
            0.0
        );
    }

    #[test]
    fn one_robot_alone_never_turns_it() {
        let d = door();
        let centres = [Vec2::new(12.0, -6.3), Vec2::new(-10.0, 20.0)];
        assert_eq!(
            d.turned(
                0.0,
                &d.axis(0.0),
                Rotation::Anticlockwise,
                centres,
                [UP, DOWN]
            ),
            0.0
        );
    }

    #[test]
    fn clockwise_pair_turns_it_clockwise_and_it_stops_at_ninety_degrees() {
        let d = door();
        let centres = [Vec2::new(-12.0, -6.3), Vec2::new(12.0, 6.3)];
        let angle = d.turned(0.0, &d.axis(0.0), Rotation::Clockwise, centres, [UP, DOWN]);
        assert!(angle < 0.0);
        let near_open = -d.max_angle + 0.01;
        // by now the lower robot's arm points up and the upper robot's points down
        let centres = [Vec2::new(-6.3, 12.0), Vec2::new(6.3, -12.0)];
        let pushes = [Vec2::new(0.6, 0.0), Vec2::new(-0.6, 0.0)];
        assert_eq!(
            d.turned(
                near_open,
                &d.axis(near_open),
                Rotation::Clockwise,
                centres,
                pushes
            ),
            -d.max_angle
        );
    }

    #[test]
    fn it_never_sweeps_into_a_robot() {
        let d = door();
        // a third body is not possible, so block with the second pusher on the far side of its arm
        let centres = [Vec2::new(12.0, -6.3), Vec2::new(-10.0, -6.31)];
        let pushes = [UP, Vec2::new(0.0, 0.5)];
        // robot 1 presses up on the west arm: clockwise torque, so the pair disagrees anyway
        assert_eq!(
            d.turned(0.0, &d.axis(0.0), Rotation::Anticlockwise, centres, pushes),
            0.0
        );
        assert!(!d.clear_of(
            &d.axis(0.0),
            &d.axis(0.1),
            &[Vec2::new(-10.0, -6.3), Vec2::new(0.0, 40.0)]
        ));
    }

    fn door_with(min_lever_sum: f64, friction: f64) -> Door {
        let mut c = Config::default();
        c.door.min_lever_sum = min_lever_sum;
        c.door.friction = friction;
        Door::new(&c)
    }

    #[test]
    fn a_hinge_threshold_holds_pushes_too_close_to_the_pivot() {
        let d = door_with(20.0, 0.0);
        let axis = d.axis(0.0);
        let near = [Vec2::new(8.0, -6.3), Vec2::new(-8.0, 6.3)];
        assert_eq!(
            d.turned(0.0, &axis, Rotation::Anticlockwise, near, [UP, DOWN]),
            0.0,
            "8 + 8 cm is below the 20 cm threshold"
        );
        let far = [Vec2::new(12.0, -6.3), Vec2::new(-9.0, 6.3)];
        let angle = d.turned(0.0, &axis, Rotation::Anticlockwise, far, [UP, DOWN]);
        assert!((angle - 0.5 / 12.0).abs() < 1e-12, "{angle}");
        // at zero the threshold is today's rule, to the bit
        let free = door_with(0.0, 0.0);
        assert_eq!(
            free.turned(0.0, &axis, Rotation::Anticlockwise, near, [UP, DOWN]),
            door().turned(0.0, &axis, Rotation::Anticlockwise, near, [UP, DOWN])
        );
    }

    #[test]
    fn friction_holds_a_press_within_its_cone_and_cuts_the_slide_beyond() {
        let d = door_with(0.0, 0.5);
        let axis = d.axis(0.0);
        let p = Vec2::new(10.0, -6.3);
        let press = |disp: Vec2| d.presses(&axis, [p, Vec2::new(0.0, 40.0)], [disp, UP])[0];
        // along the bar 0.2, into it 0.5: within mu * n = 0.25, so no slide at all
        let inside = Vec2::new(0.2, 0.5);
        assert_eq!(
            d.with_friction(&axis, press(inside), inside),
            Vec2::new(0.0, 0.5)
        );
        // along 0.4: slides by the excess 0.4 - 0.25
        let beyond = Vec2::new(-0.4, 0.5);
        let out = d.with_friction(&axis, press(beyond), beyond);
        assert!((out.x + 0.15).abs() < 1e-12 && out.y == 0.5, "{out:?}");
        // moving away from the bar is not a press: nothing held
        let away = Vec2::new(0.4, -0.5);
        assert_eq!(press(away), None);
        assert_eq!(d.with_friction(&axis, press(away), away), away);
        // without friction nothing changes
        let free = door();
        assert!(!free.has_friction());
        assert_eq!(free.with_friction(&axis, press(inside), inside), inside);
    }

    #[test]
    fn a_press_names_the_arm_it_is_on() {
        let d = door();
        let axis = d.axis(0.0);
        let [east, west] = d.presses(
            &axis,
            [Vec2::new(12.0, -6.3), Vec2::new(-3.0, 6.3)],
            [UP, DOWN],
        );
        assert_eq!(east.map(|p| p.arm()), Some(Arm::East));
        assert_eq!(west.map(|p| p.arm()), Some(Arm::West));
    }

    #[test]
    fn slide_removes_the_motion_into_the_bar() {
        let d = door();
        let p = d.slide(&d.axis(0.0), Vec2::new(5.0, -6.0));
        assert!((p.y + 6.3).abs() < 1e-12 && (p.x - 5.0).abs() < 1e-12);
        assert_eq!(
            d.slide(&d.axis(0.0), Vec2::new(5.0, -8.0)),
            Vec2::new(5.0, -8.0)
        );
    }
}
