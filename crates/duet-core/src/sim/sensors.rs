//! The nine sensor readings of a robot (MODEL 3.3-3.4): five IR rays, two ambient-light
//! sensors, the floor sensor and the microphone; their indices and constants. The robots read
//! them in [`crate::engine`].

use crate::config::{Config, NoiseForm};
use crate::geometry::Vec2;

/// Number of readings per robot.
pub const READINGS: usize = 9;
/// Indices into [`Readings`].
pub const IR1: usize = 0;
pub const IR3: usize = 2;
pub const IR5: usize = 4;
pub const AL1: usize = 5;
pub const AL2: usize = 6;
pub const FS: usize = 7;
pub const SI: usize = 8;

/// IR1..IR5, AL1, AL2, FS, SI.
pub type Readings = [f64; READINGS];

/// Sensor geometry, derived once from the config.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Unit vectors of the IR directions relative to the heading, and of the light sensors'.
    pub(crate) ir_offsets: [Vec2; 5],
    pub(crate) light_offsets: [Vec2; 2],
    pub(crate) ir_range: f64,
    pub(crate) light_range: f64,
    pub(crate) ir_noise: f64,
    pub(crate) light_noise: f64,
    pub(crate) noisy: bool,
    /// Noise added to every reading rather than multiplied into the non-zero ones.
    pub(crate) additive: bool,
    pub(crate) hear_own_voice: bool,
}

impl Sensors {
    pub fn new(c: &Config) -> Self {
        Self {
            ir_offsets: c
                .sensors
                .ir_angles_deg
                .map(|a| Vec2::from_angle(a.to_radians())),
            light_offsets: c
                .sensors
                .light_angles_deg
                .map(|a| Vec2::from_angle(a.to_radians())),
            ir_range: c.sensors.ir_range,
            light_range: c.sensors.light_range,
            ir_noise: c.noise.ir,
            light_noise: c.noise.light,
            noisy: c.noise.enabled,
            additive: NoiseForm::parse(&c.noise.form) == Ok(NoiseForm::Additive),
            hear_own_voice: c.sensors.hear_own_voice,
        }
    }
}
