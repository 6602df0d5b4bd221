//! The revolving door's constants (MODEL 2): a bar through the pivot that turns only while
//! both robots press on it with torques of the environment's sign, and is otherwise a fixed
//! obstacle. The rule itself (presses, the turn, sliding) is in [`crate::engine`].

use crate::config::Config;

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
}
