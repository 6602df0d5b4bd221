//! Where a robot is, and the constants of its differential drive (MODEL 3.1-3.2); the drive
//! itself moves the robots in [`crate::engine`].

use crate::config::{Config, NoiseForm};
use crate::geometry::{wrap_angle, Vec2};

/// Where a robot is: its centre (cm) and heading (radians from +x, anticlockwise). The unit
/// vector of the heading is kept alongside.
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
}

/// Wheel speeds (left, right) in cm/s for each robot.
pub type Wheels = [[f64; 2]; 2];

/// Motion constants, derived once from the config.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Motion {
    pub(crate) wheel_separation: f64,
    pub(crate) max_wheel_speed: f64,
    pub(crate) dt: f64,
    pub(crate) motor_noise: f64,
    pub(crate) position_noise: f64,
    pub(crate) noisy: bool,
    /// Motor noise added (as a fraction of the wheels' full range) rather than multiplied.
    pub(crate) additive_motor_noise: bool,
}

impl Motion {
    pub(crate) fn new(config: &Config) -> Self {
        Self {
            wheel_separation: config.robot.wheel_separation,
            max_wheel_speed: config.robot.max_wheel_speed,
            dt: config.trial.dt,
            motor_noise: config.noise.motor,
            position_noise: config.noise.position,
            noisy: config.noise.enabled,
            additive_motor_noise: NoiseForm::parse(&config.noise.form) == Ok(NoiseForm::Additive),
        }
    }
}
